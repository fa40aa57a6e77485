//! The worker threads of every parallel run (sweeps, evaluations, the robot's sets, the demo).

use rayon::ThreadPool;

/// The thread pool could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("could not start {threads} worker threads: {reason}")]
pub struct PoolError {
    /// Threads asked for.
    pub threads: usize,
    /// Why not.
    pub reason: String,
}

/// A pool of `threads` workers (`0`: one per core, or `RAYON_NUM_THREADS`).
///
/// # Errors
/// [`PoolError`] when the operating system refuses the threads.
pub fn thread_pool(threads: usize) -> Result<ThreadPool, PoolError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PoolError {
            threads,
            reason: e.to_string(),
        })
}

/// The number of workers [`thread_pool`] starts for `threads`.
pub fn worker_count(threads: usize) -> usize {
    if threads == 0 {
        rayon::current_num_threads()
    } else {
        threads
    }
}
