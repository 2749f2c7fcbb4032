//! Live runs: `POST /api/runs` books one (within the caps), `GET /api/runs/{id}/events` starts it
//! and streams it, `DELETE /api/runs/{id}` stops it.
//!
//! A run starts only when a client watches it and belongs to that client: the simulation thread
//! sends into a bounded channel whose receiving end is the SSE response, so when the client goes
//! away the response is dropped, the next frame finds the channel closed, and the observer's error
//! stops the run. Frames are offered with `try_send` and dropped when the channel is full: a slow
//! page never slows the simulation.

use super::api::{body_text, check_disks, scenario_of, ApiError};
use super::live::{Feed, Start};
use super::AppState;
use crate::checkpoint::StopError;
use crate::engine::EngineKind;
use crate::protocol::PackCache;
use crate::protocol::{self, Progress, RunError};
use crate::scenario::Scenario;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::Json;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::mpsc::{self, error::TrySendError};

/// A booked run nobody has started watching is given up after this long.
const PENDING_TIMEOUT: Duration = Duration::from_secs(30);
/// Events waiting for a slow client; past this, frames are dropped.
const CHANNEL_CAPACITY: usize = 4;

enum Slot {
    Pending {
        scenario: Box<Scenario>,
        engine: EngineKind,
        booked: Instant,
    },
    Running {
        stop: Arc<AtomicUsize>,
    },
}

/// The runs booked or going, by id: 128 random bits in hex, so that no one can start, watch or
/// stop a run whose id the server did not give them.
#[derive(Default)]
pub struct Runs {
    table: Mutex<HashMap<String, Slot>>,
}

/// A new run id: 128 bits of rand's thread generator (a CSPRNG seeded from the operating system),
/// 32 hex digits.
fn new_id() -> String {
    format!("{:032x}", rand::random::<u128>())
}

impl Runs {
    fn table(&self) -> std::sync::MutexGuard<'_, HashMap<String, Slot>> {
        // A handler that panicked while holding the lock left a consistent table behind.
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// `POST /api/runs` `{"engine": "reference" | "rapier", "config": {...}}`: 201 `{"id", "events"}`;
/// 422 for a bad config or engine, 429 when the cap on runs is reached.
pub async fn create(
    State(st): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<(StatusCode, Json<Value>), ApiError> {
    let text = body_text(body, &st.limits)?;
    let request: Value = serde_json::from_str(&text)
        .map_err(|e| ApiError::config(format!("malformed JSON in the request body: {e}")))?;
    let engine = match request.get("engine").and_then(Value::as_str) {
        Some("reference") => EngineKind::Reference,
        Some("rapier") => EngineKind::Rapier,
        other => {
            return Err(ApiError::config(format!(
                "request key `engine` = {}: allowed \"reference\" or \"rapier\"",
                other.map_or("(missing)".to_string(), |e| format!("\"{e}\""))
            )))
        }
    };
    let config = request.get("config").cloned().unwrap_or(json!({}));
    let scenario = scenario_of(&config.to_string())?;
    check_disks(&scenario, st.limits.max_disks)?;
    // A pile too small for the steady window to open is refused before it is placed.
    scenario.check_window_can_open().map_err(ApiError::config)?;
    let mut table = st.runs.table();
    table.retain(|_, slot| match slot {
        Slot::Pending { booked, .. } => booked.elapsed() < PENDING_TIMEOUT,
        Slot::Running { .. } => true,
    });
    if table.len() >= st.limits.max_runs {
        return Err(ApiError::new(
            StatusCode::TOO_MANY_REQUESTS,
            format!(
                "{} runs are going, the most this server allows (serve --max-runs = {}); \
                 stop one (DELETE /api/runs/ID) or wait for it to finish",
                table.len(),
                st.limits.max_runs
            ),
        ));
    }
    let id = new_id();
    table.insert(
        id.clone(),
        Slot::Pending {
            scenario: Box::new(scenario),
            engine,
            booked: Instant::now(),
        },
    );
    let events = format!("/api/runs/{id}/events");
    Ok((
        StatusCode::CREATED,
        Json(json!({ "id": id, "events": events })),
    ))
}

/// `GET /api/runs/{id}/events`: starts the run and streams it as Server-Sent Events: `start`
/// (walls, palette), `status` (while settling), `frame` (about 20 per second), then `summary`
/// (the JSON `run --json` prints) or `run_error` (why it stopped).
pub async fn events(
    State(st): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> Result<Sse<impl futures_util::Stream<Item = Result<Event, std::convert::Infallible>>>, ApiError>
{
    let stop = Arc::new(AtomicUsize::new(0));
    let (scenario, engine) = {
        let mut table = st.runs.table();
        match table.remove(&id) {
            Some(Slot::Pending {
                scenario, engine, ..
            }) => {
                table.insert(id.clone(), Slot::Running { stop: stop.clone() });
                (scenario, engine)
            }
            Some(running) => {
                let message = format!("run {id} is already being watched; a run has one watcher");
                table.insert(id, running);
                return Err(ApiError::new(StatusCode::CONFLICT, message));
            }
            None => return Err(no_run(&id)),
        }
    };
    let (tx, rx) = mpsc::channel(CHANNEL_CAPACITY);
    let state = st.clone();
    std::thread::spawn(move || {
        let last = simulate(&scenario, engine, &state.packs, &tx, &stop);
        // The slot is free before the client hears the run is over, so it may start another.
        state.runs.table().remove(&id);
        if let Some(last) = last {
            let _ = tx.blocking_send(last);
        }
    });
    let stream =
        futures_util::stream::unfold(
            rx,
            |mut rx| async move { rx.recv().await.map(|e| (Ok(e), rx)) },
        );
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

/// `DELETE /api/runs/{id}`: 204; the run's stream ends with a `run_error` event saying it was stopped.
pub async fn stop(
    State(st): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> Result<StatusCode, ApiError> {
    let mut table = st.runs.table();
    match table.get(&id) {
        Some(Slot::Running { stop }) => {
            stop.store(STOP_REQUESTED, Ordering::Relaxed);
            Ok(StatusCode::NO_CONTENT)
        }
        Some(Slot::Pending { .. }) => {
            table.remove(&id);
            Ok(StatusCode::NO_CONTENT)
        }
        None => Err(no_run(&id)),
    }
}

fn no_run(id: &str) -> ApiError {
    ApiError::new(
        StatusCode::NOT_FOUND,
        format!("no run {id:?}: it was never booked here, or it has finished, been stopped or been given up"),
    )
}

fn event(name: &str, data: &impl serde::Serialize) -> Event {
    Event::default()
        .event(name)
        .json_data(data)
        .unwrap_or_else(|e| {
            Event::default()
                .event("run_error")
                .data(json!({ "error": e.to_string() }).to_string())
        })
}

/// What the stop flag holds once DELETE arrives or the client is gone (0: keep going). The flag
/// is the protocol's stop request, where `run` keeps a signal's number.
const STOP_REQUESTED: usize = 1;

/// The run itself, on its own thread: the pack (kept from an earlier run, or settled now), then
/// the discharge with an observer that feeds the channel. Returns the last event (`summary` or
/// `run_error`), or None if the client has gone.
fn simulate(
    s: &Scenario,
    engine: EngineKind,
    packs: &PackCache,
    tx: &mpsc::Sender<Event>,
    stop: &AtomicUsize,
) -> Option<Event> {
    tx.blocking_send(event("start", &Start::new(s, engine.name())))
        .ok()?;
    let mut last_status: Option<Instant> = None;
    let mut progress = |p: Progress| {
        if p.settling && last_status.is_none_or(|l| l.elapsed() > Duration::from_millis(200)) {
            last_status = Some(Instant::now());
            let status = json!({ "phase": "settling", "t": p.time, "particle_steps_per_second": p.particle_steps_per_second });
            if let Err(TrySendError::Closed(_)) = tx.try_send(event("status", &status)) {
                stop.store(STOP_REQUESTED, Ordering::Relaxed);
            }
        }
    };
    // The settling polls the same flag a signal would set, so DELETE or a client gone stops
    // it too (at its next check, every 0.1 sqrt(d/g)), not only the discharge.
    if let Some(pack) = packs.kept(s) {
        let status = json!({ "phase": "pack reused", "t": pack.settle_time });
        let _ = tx.try_send(event("status", &status));
    }
    let pack = packs
        .get(s, engine, &mut progress, Some(stop))
        .map(|(pack, _)| pack);
    let mut feed = Feed::new(s);
    let record = pack.and_then(|pack| {
        let mut observe = |m: &protocol::Moment, e: &mut dyn crate::engine::Engine| {
            if stop.load(Ordering::Relaxed) != 0 {
                return Err("stopped by the client (DELETE)".into());
            }
            let Some(frame) = feed.observe(m, e.bodies()) else {
                return Ok(());
            };
            match tx.try_send(event("frame", &frame)) {
                Ok(()) => feed.delivered(&frame),
                Err(TrySendError::Full(_)) => feed.dropped(),
                Err(TrySendError::Closed(_)) => return Err("the client disconnected".into()),
            }
            Ok(())
        };
        let opts = protocol::RunOptions {
            progress: Some(&mut progress),
            observer: Some(&mut observe),
            control: None,
            pack: protocol::PackSource::Pack(&pack, None),
        };
        protocol::run(s, engine, opts)
    });
    Some(match record {
        Ok(r) => event("summary", &crate::output::summary::Summary::new(s, &r)),
        Err(RunError::Stopped(StopError::Interrupted(_))) => event(
            "run_error",
            &json!({ "error": "stopped by the client (DELETE, or the page closed) while settling" }),
        ),
        Err(e) => event("run_error", &json!({ "error": e.to_string() })),
    })
}
