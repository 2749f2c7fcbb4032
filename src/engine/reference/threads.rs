//! How many threads the reference engine's step uses: those of the global rayon pool, sized by
//! `--threads`, or of the pool `bench` installs (inside a sweep, one: the sweep's pool runs
//! points, not steps). The result does not depend on the count (see `parallel`), so this is a
//! choice of speed only.

/// Below this many disks per thread a step is too short to share: the fork and join of a
/// parallel pass (a few microseconds) would cost more than the pass.
pub const MIN_DISKS_PER_THREAD: usize = 2000;

/// [`MIN_DISKS_PER_THREAD`], or `BELTSIM_MIN_DISKS_PER_THREAD` when set (so that a test can
/// take the threaded pass on a small system).
fn min_disks_per_thread() -> usize {
    static MIN: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *MIN.get_or_init(|| {
        std::env::var("BELTSIM_MIN_DISKS_PER_THREAD")
            .ok()
            .and_then(|v| v.parse().ok())
            .filter(|&m| m > 0)
            .unwrap_or(MIN_DISKS_PER_THREAD)
    })
}

/// Threads per core at most: a few more threads than cores still measure oversubscription;
/// thousands only wait for each other (100 000 made no progress in minutes and could not be
/// stopped).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// The cores this process may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Checks a thread count given as `option` (`--threads`, `--jobs`): in [1, 4 x the cores].
pub fn check_count(option: &str, n: usize) -> Result<usize, String> {
    let (cores, max) = (cores(), MAX_THREADS_PER_CORE * cores());
    if (1..=max).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{option} = {n}: out of range, allowed [1, {max}] ({MAX_THREADS_PER_CORE} x the \
             {cores} cores of this machine; more threads only wait for each other)"
        ))
    }
}

/// Sizes the global pool to `threads` (None: all cores). Once per process, before any step.
pub fn use_threads(threads: Option<usize>) -> Result<usize, String> {
    let n = match threads {
        Some(n) => check_count("--threads", n)?,
        None => cores(),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| format!("--threads = {n}: cannot start the thread pool: {e}"))?;
    Ok(n)
}

thread_local! {
    static POINTS_THREAD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Marks this thread as one of a pool that runs several simulations at once (a sweep's): its
/// steps stay serial. The threaded step occupies every thread of its pool for the whole step
/// (`rayon::broadcast`), and there the other threads are busy with other points, so it would
/// wait for them; the points share the cores instead.
pub fn run_points_here() {
    POINTS_THREAD.with(|p| p.set(true));
}

/// The threads a step of `disks` disks shares its work with (1: the serial pass).
pub fn for_disks(disks: usize) -> usize {
    if POINTS_THREAD.with(|p| p.get()) {
        return 1;
    }
    rayon::current_num_threads()
        .min(disks / min_disks_per_thread())
        .max(1)
}
