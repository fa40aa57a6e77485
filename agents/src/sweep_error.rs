//! The errors of sweeps, evaluations and every other run of parameter sets.

use std::path::PathBuf;

/// What can go wrong in a sweep or another run of parameter sets.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The environment rejected its configuration or an action.
    #[error(transparent)]
    Env(#[from] bottlegym_env::EnvError),
    /// Reading or writing the results failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The results file exists but holds something else.
    #[error("{path}: {reason}; delete it or choose another output directory")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What does not match.
        reason: String,
    },
    /// A sweep argument is out of range.
    #[error("invalid sweep argument: {field} = {value}: {expected}")]
    InvalidArgument {
        /// The argument.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// The sweep was cancelled through [`SweepSpec::cancel`](crate::sweep::SweepSpec::cancel) (e.g. Ctrl-C in Python).
    #[error(
        "the sweep was cancelled after {done} of {total} parameter sets{}",
        if *saved { "; the finished sets are saved and a rerun with the same arguments resumes" } else { "" }
    )]
    Cancelled {
        /// Sets finished, counting those of earlier runs.
        done: usize,
        /// Sets in the lattice.
        total: usize,
        /// The finished sets were streamed to a results file.
        saved: bool,
    },
    /// The thread pool could not be built.
    #[error(transparent)]
    Threads(#[from] crate::pool::PoolError),
}

/// `Result` with [`SweepError`].
pub type Result<T> = std::result::Result<T, SweepError>;
