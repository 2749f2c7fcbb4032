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
