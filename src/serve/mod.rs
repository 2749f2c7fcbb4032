//! The geometry playground (`serve`): one page, embedded in the binary, and a small JSON API over
//! the library: the examples, validation and the drawing of a config as `render` makes it, and
//! live runs streamed as Server-Sent Events.
//!
//! Safety: it binds 127.0.0.1 unless told otherwise (and then says so loudly on stderr); every
//! request body is bounded in size and in the time it may take to arrive, connections in number
//! and in the time they may sit idle; a request must be addressed to the server's own address and
//! a state-changing one must come from its own page, as JSON (`guard`); runs are capped in number
//! and in disks, and their ids are random; a run is started by the client that watches it and
//! stops when that client goes away or sends DELETE; no endpoint takes a path or touches a file
//! (the examples are compiled in).

pub mod api;
pub mod guard;
pub mod live;

pub mod page;
pub mod runs;

use anyhow::Context;
use axum::extract::DefaultBodyLimit;
use axum::routing::{delete, get, post};
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;
use tower_http::timeout::RequestBodyDeadlineLayer;

/// What the server allows one client to ask for.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Runs going at once (pending ones included); more are refused with 429.
    pub max_runs: usize,
    /// Disks of an interactive run (and of a drawing, which places them); more are refused with 422.
    pub max_disks: u32,
    /// Size of a request body [bytes]; more are refused with 413.
    pub max_body_bytes: usize,
    /// Connections open at once; the next one waits, unanswered, until one closes.
    pub max_connections: usize,
    /// How long a connection may take to send a complete request head, from its opening or from
    /// the end of its last answer; then it is closed. A streamed answer (SSE) is not bounded.
    pub idle_timeout: Duration,
    /// How long a request's body may take to arrive in full, from its head; then it gets 408 and
    /// its connection is closed.
    pub read_timeout: Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            // The machine this was built on has two cores; a third run would only slow the others.
            max_runs: 2,
            max_disks: 3000,
            // The largest example config is under 1 KiB; a hand-drawn barrier of many walls fits.
            max_body_bytes: 256 * 1024,
            // The page needs a handful (browsers open up to 6 per server, one held by each run's
            // event stream); 32 leave room for several tabs and bound the worst case, each one
            // filling hyper's read buffer (408 KiB) and a body of the largest size, to 21 MiB.
            max_connections: 32,
            // Browsers send the head of a request at once; a keep-alive connection the page has
            // left is closed after this and reopened when needed.
            idle_timeout: Duration::from_secs(10),
            // The largest body allowed takes milliseconds on loopback and well under a second on
            // a slow network; a client still sending after this is stalled or hostile.
            read_timeout: Duration::from_secs(30),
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

/// The routes of the playground, for a server listening on `bound`: requests addressed elsewhere
/// are refused (`guard`).
pub fn router(limits: Limits, bound: SocketAddr) -> Router {
    let state = Arc::new(AppState {
        limits,
        runs: runs::Runs::default(),
        packs: crate::protocol::PackCache::bounded(KEPT_PACKS),
    });
    let own = Arc::new(guard::Own { bound });
    let routes = Router::new()
        .route("/", get(page::index))
        .route("/app.js", get(page::script))
        .route("/style.css", get(page::style))
        .route("/api/examples", get(api::examples))
        .route("/api/validate", post(api::validate))
        .route("/api/render", post(api::render))
        .route("/api/runs", post(runs::create))
        .route("/api/runs/{id}/events", get(runs::events))
        .route("/api/runs/{id}", delete(runs::stop))
        .fallback(guard::not_found)
        .layer(DefaultBodyLimit::max(limits.max_body_bytes))
        // A deadline on the body alone: the handlers' work and the answer, a run's event stream
        // above all, are not bounded by it.
        .layer(RequestBodyDeadlineLayer::new(limits.read_timeout))
        .with_state(state);
    // The guard wraps the routes from outside, so that it sees their answers whole: a 405 gets
    // its Allow header only on the way out of the routes.
    Router::new()
        .fallback_service(routes)
        .layer(axum::middleware::from_fn_with_state(own, guard::guard))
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
            "limits: {} runs at once, {} disks per run, {} KiB per request body, \
             {} connections at once, idle timeout {} s, read timeout {} s",
            limits.max_runs,
            limits.max_disks,
            limits.max_body_bytes / 1024,
            limits.max_connections,
            limits.idle_timeout.as_secs_f64(),
            limits.read_timeout.as_secs_f64()
        );
        accept(listener, router(limits, bound), &limits).await
    })
}

/// Serves each connection on its own task, with hyper's timer on the request heads and at most
/// `max_connections` at once. (`axum::serve` would do the same loop, but sets no timer: a client
/// that opened a connection and sent nothing kept it for ever.)
async fn accept(
    listener: tokio::net::TcpListener,
    app: Router,
    limits: &Limits,
) -> anyhow::Result<()> {
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.idle_timeout);
    let slots = Arc::new(Semaphore::new(limits.max_connections));
    loop {
        // The slot is taken before the accept: past the cap, a connection waits in the kernel's
        // queue, costing this process nothing, until another closes.
        let slot = slots
            .clone()
            .acquire_owned()
            .await
            .context("the connection slots were closed")?;
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            Err(e) => {
                wait_after_accept_error(e).await;
                continue;
            }
        };
        let conn =
            http.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()));
        tokio::spawn(async move {
            // A connection timed out or reset by its client ends here; that is no server error.
            let _ = conn.await;
            drop(slot);
        });
    }
}

/// A connection reset before it was accepted is the client's; anything else (out of file
/// descriptors) would fail again at once, so the loop pauses instead of spinning.
async fn wait_after_accept_error(e: std::io::Error) {
    use std::io::ErrorKind::{ConnectionAborted, ConnectionRefused, ConnectionReset};
    if !matches!(
        e.kind(),
        ConnectionAborted | ConnectionRefused | ConnectionReset
    ) {
        eprintln!("serve: cannot accept a connection ({e}); trying again in 1 s");
        tokio::time::sleep(Duration::from_secs(1)).await;
    }
}
