//! The geometry playground (`serve`): one page, embedded in the binary, and a small JSON API over
//! the library: the examples, validation and the drawing of a config as `render` makes it, and
//! live runs streamed as Server-Sent Events.
//!
//! Safety: it binds 127.0.0.1 unless told otherwise (and then says so loudly on stderr); every
//! request body is bounded; runs are capped in number and in disks; a run is started by the client
//! that watches it and stops when that client goes away or sends DELETE (once the aperture has
//! opened: the protocol's settling has no observer to stop it); no endpoint takes a path or
//! touches a file (the examples are compiled in).

pub mod api;
pub mod live;

pub mod page;
pub mod runs;

use anyhow::Context;
use axum::extract::DefaultBodyLimit;
use axum::routing::{delete, get, post};
use axum::Router;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

/// What the server allows one client to ask for.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Runs going at once (pending ones included); more are refused with 429.
    pub max_runs: usize,
    /// Disks of an interactive run (and of a drawing, which places them); more are refused with 422.
    pub max_disks: u32,
    /// Size of a request body [bytes]; more are refused with 413.
    pub max_body_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            // The machine this was built on has two cores; a third run would only slow the others.
            max_runs: 2,
            max_disks: 3000,
            // The largest example config is under 1 KiB; a hand-drawn barrier of many walls fits.
            max_body_bytes: 256 * 1024,
        }
    }
}

/// Packs the playground keeps in memory between runs, at most (a pack of 3000 disks is about
/// 150 kB): trying another belt velocity starts from the same pack at once.
const KEPT_PACKS: usize = 16;

/// What every handler shares.
pub struct AppState {
    pub limits: Limits,
    pub runs: runs::Runs,
    pub packs: crate::protocol::PackCache,
}

/// The routes of the playground.
pub fn router(limits: Limits) -> Router {
    let state = Arc::new(AppState {
        limits,
        runs: runs::Runs::default(),
        packs: crate::protocol::PackCache::bounded(KEPT_PACKS),
    });
    Router::new()
        .route("/", get(page::index))
        .route("/app.js", get(page::script))
        .route("/style.css", get(page::style))
        .route("/api/examples", get(api::examples))
        .route("/api/validate", post(api::validate))
        .route("/api/render", post(api::render))
        .route("/api/runs", post(runs::create))
        .route("/api/runs/{id}/events", get(runs::events))
        .route("/api/runs/{id}", delete(runs::stop))
        .layer(DefaultBodyLimit::max(limits.max_body_bytes))
        .with_state(state)
}

/// Binds `host:port` (port 0: any free port), prints the URL on stdout and serves until killed.
pub fn serve(host: IpAddr, port: u16, limits: Limits) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the server's runtime")?;
    rt.block_on(async move {
        let addr = SocketAddr::new(host, port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .with_context(|| format!("cannot listen on {addr} (--host, --port)"))?;
        let bound = listener.local_addr()?;
        if !host.is_loopback() {
            eprintln!(
                "WARNING: serving on {bound}, not on loopback: anyone who can reach this address \
                 can start runs on this machine (up to {} at once, {} disks each). \
                 Leave out --host to serve on 127.0.0.1 only.",
                limits.max_runs, limits.max_disks
            );
        }
        println!("playground: http://{bound}/");
        println!(
            "limits: {} runs at once, {} disks per run, {} KiB per request body",
            limits.max_runs,
            limits.max_disks,
            limits.max_body_bytes / 1024
        );
        axum::serve(listener, router(limits))
            .await
            .context("the server stopped")
    })
}
