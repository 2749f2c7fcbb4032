//! SIGINT and SIGTERM as a stop request: the handler only stores the signal's number, and the
//! run polls it between steps, so a checkpoint is never written from inside a handler.

use std::sync::atomic::{AtomicBool, AtomicUsize};
use std::sync::Arc;

/// The number of the last SIGINT or SIGTERM received (0: none yet). A second signal ends the
/// process at once (status 128 + its number), for a run stuck where it does not poll.
pub fn stop_request() -> std::io::Result<Arc<AtomicUsize>> {
    let flag = Arc::new(AtomicUsize::new(0));
    let seen = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // Registered first, so it sees `seen` as the previous signal left it.
        signal_hook::flag::register_conditional_shutdown(sig, exit_status(sig), Arc::clone(&seen))?;
        signal_hook::flag::register(sig, Arc::clone(&seen))?;
        signal_hook::flag::register_usize(sig, Arc::clone(&flag), sig as usize)?;
    }
    Ok(flag)
}

/// The shell's exit status of a process stopped by `signal`: 128 + its number (130 for
/// SIGINT, 143 for SIGTERM).
pub fn exit_status(signal: i32) -> i32 {
    128 + signal
}

/// The signal's name, for messages.
pub fn name(signal: i32) -> &'static str {
    match signal {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// A closed standard output (`beltsim-rapier analyze ... | head`) ends the process quietly with
/// the shell's status for SIGPIPE (141), as a Unix filter does, instead of a panic in `println!`.
/// Rust ignores SIGPIPE so that writes fail with EPIPE instead; this handler restores the
/// termination. Not for `serve`: a client that hangs up must cost its connection, not the server.
pub fn quiet_broken_pipe() {
    let pipe = signal_hook::consts::SIGPIPE;
    // SAFETY: the handler only calls `_exit` (signal_hook::low_level::exit), async-signal-safe.
    let _ = unsafe {
        signal_hook::low_level::register(pipe, move || {
            signal_hook::low_level::exit(exit_status(pipe))
        })
    };
}
