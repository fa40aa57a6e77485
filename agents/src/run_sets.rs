//! The one engine that runs episodes at parameter sets: sweeps, evaluations, the robot's sets
//! and the demo table all go through [`run_sets`], with one seeding rule; online learners' single
//! episodes through [`run_episodes`]. Both run on [`thread_pool`] with one environment per job.
//!
//! **Seeds.** Episode `r` of a set resets with the seed its [`SeedStream`] gives. A sweep gives
//! set `i` of its lattice `derive_seed(base, i · R + r)` (R episodes per set), so that every
//! episode of the sweep has a seed of its own; an evaluation gives every set the same seeds,
//! [`evaluation_seed`]`(base, r)`, so that all sets meet the same episodes (common random
//! numbers). No result depends on the thread
//! count or on which thread ran what: each episode resets its environment with its own seed.

use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use bottlegym_env::rng::derive_seed;
use rayon::prelude::*;

use crate::pool::{thread_pool, worker_count};
use crate::set_summary::EpisodeRecord;
use crate::set_summary::SetSummary;
use crate::sweep_error::{Result, SweepError};
use crate::sweep_task::SweepTask;

/// The seeds of one set's episodes: the seed each episode resets its environment with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeedStream {
    /// A sweep's: episode `r` gets `derive_seed(base, first + r)`, so that every episode of the
    /// sweep has a seed of its own.
    Derived {
        /// The base seed.
        base: u64,
        /// The stream index of the set's first episode.
        first: u64,
    },
    /// An evaluation's: episode `r` gets [`evaluation_seed`]`(base, r)`, the rule every
    /// evaluator of policies and parameter sets follows.
    Evaluation {
        /// The evaluation's base seed.
        base: u64,
    },
}

impl SeedStream {
    /// The stream of set `index` of a sweep with base seed `base` and `repetitions` episodes per
    /// set: episode `r` gets `derive_seed(base, index · repetitions + r)`.
    pub fn sweep(base: u64, index: usize, repetitions: u32) -> Self {
        Self::Derived {
            base,
            first: index as u64 * u64::from(repetitions),
        }
    }

    /// The seed of episode `r`.
    pub fn seed(&self, r: u64) -> u64 {
        match *self {
            Self::Derived { base, first } => derive_seed(base, first + r),
            Self::Evaluation { base } => evaluation_seed(base, r),
        }
    }
}

/// The reset seed of episode `episode` of an evaluation with base seed `base`: `base + episode`
/// (wrapping). Episode `e` is a fresh environment's `reset(seed=base + e)`, whatever the number
/// of environments stepped together or the order episodes end in, so that every evaluator (the
/// parameter sets' here, Python's `bottlegym.evaluation` for policies) meets the same episodes,
/// and a vector environment reset with `seed=base` (sub-environment `i` gets `base + i`, as in
/// gymnasium) starts exactly the first ones.
pub fn evaluation_seed(base: u64, episode: u64) -> u64 {
    base.wrapping_add(episode)
}

/// One parameter set to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet<'a> {
    /// The number its [`SetSummary::index`] carries (the lattice index in a sweep).
    pub index: usize,
    /// The parameters, SI units, in the task's lattice-axis order.
    pub params: &'a [f64],
    /// The seeds of its episodes.
    pub seeds: SeedStream,
}

impl<'a> ParamSet<'a> {
    /// `points` as sets numbered by their position, set `i` on the stream `seeds(i)`.
    pub fn numbered<P: AsRef<[f64]>>(points: &'a [P], seeds: impl Fn(usize) -> SeedStream) -> Vec<Self> {
        points
            .iter()
            .enumerate()
            .map(|(index, point)| ParamSet {
                index,
                params: point.as_ref(),
                seeds: seeds(index),
            })
            .collect()
    }
}

/// How a [`run_sets`] is run besides its sets.
#[derive(Clone, Copy)]
pub struct RunControl<'a> {
    /// Worker threads (`0`: one per core).
    pub threads: usize,
    /// Once cancelled, no set starts and the sets in flight finish.
    pub cancel: Option<&'a CancelToken>,
    /// Called with each set's summary as soon as its last episode finished (in any order), e.g.
    /// to stream it to disk; an error stops the run.
    pub on_set: &'a (dyn Fn(&SetSummary) -> Result<()> + Sync),
}

impl RunControl<'static> {
    /// `threads` workers, not cancellable, nothing done per finished set.
    pub fn threads(threads: usize) -> Self {
        Self {
            threads,
            cancel: None,
            on_set: &|_| Ok(()),
        }
    }
}

const NOT_STARTED: u8 = 0;
const STARTED: u8 = 1;
const SKIPPED: u8 = 2;

/// Runs `episodes` episodes of every set and summarises each (parameters in CSV units). The
/// summaries come back in the order of `sets`; `None` for a set skipped after a cancel.
///
/// # Errors
/// [`SweepError::InvalidArgument`] for `episodes = 0` or a set of the wrong length,
/// [`SweepError::Threads`], the environment's error (e.g. for a value outside its action range)
/// or the first error of `on_set`.
pub fn run_sets<T: SweepTask>(
    task: &T,
    sets: &[ParamSet<'_>],
    episodes: u32,
    control: RunControl<'_>,
) -> Result<Vec<Option<SetSummary>>> {
    if episodes == 0 {
        return Err(SweepError::InvalidArgument {
            field: "episodes",
            value: "0".into(),
            expected: "must be at least 1",
        });
    }
    check_lengths(task, sets.iter().map(|s| s.params))?;
    let per_set = episodes as usize;
    let records: Vec<Mutex<Vec<Option<EpisodeRecord>>>> =
        sets.iter().map(|_| Mutex::new(vec![None; per_set])).collect();
    let left: Vec<AtomicUsize> = sets.iter().map(|_| AtomicUsize::new(per_set)).collect();
    let state: Vec<AtomicU8> = sets.iter().map(|_| AtomicU8::new(NOT_STARTED)).collect();
    let done: Vec<OnceLock<SetSummary>> = sets.iter().map(|_| OnceLock::new()).collect();
    // A set starts with whichever of its episodes comes first; after a cancel only started sets
    // go on, so that every set is either complete or not run at all.
    let runs = |j: usize| {
        let cancelled = control.cancel.is_some_and(CancelToken::is_cancelled);
        let to = if cancelled { SKIPPED } else { STARTED };
        match state[j].compare_exchange(NOT_STARTED, to, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => !cancelled,
            Err(now) => now == STARTED,
        }
    };
    parallel_episodes(task, sets.len() * per_set, control.threads, |env, k| {
        let (j, r) = (k / per_set, k % per_set);
        if !runs(j) {
            return Ok(());
        }
        let set = &sets[j];
        let record = task.run_episode(env, set.params, set.seeds.seed(r as u64))?;
        lock(&records[j])[r] = Some(record);
        if left[j].fetch_sub(1, Ordering::AcqRel) == 1 {
            let recs: Vec<EpisodeRecord> = lock(&records[j]).iter().flatten().copied().collect();
            let columns = set
                .params
                .iter()
                .enumerate()
                .map(|(a, &v)| task.to_column_value(a, v))
                .collect();
            let summary = SetSummary::from_records(set.index, columns, &recs, task.summary_columns().causes.len());
            (control.on_set)(&summary)?;
            let _ = done[j].set(summary);
        }
        Ok(())
    })?;
    Ok(done.into_iter().map(OnceLock::into_inner).collect())
}

/// Runs one episode per row: `params[k]` (SI units, lattice-axis order) seeded `seeds[k]`. The
/// training-episode oracle of online learners; the records come back in row order and do not
/// depend on the thread count (`0`: one worker per core).
///
/// # Errors
/// [`SweepError::InvalidArgument`] when the lengths differ or a row has the wrong length, the
/// environment's error for a value outside its action range.
pub fn run_episodes<T: SweepTask, P: AsRef<[f64]> + Sync>(
    task: &T,
    params: &[P],
    seeds: &[u64],
    threads: usize,
) -> Result<Vec<EpisodeRecord>> {
    if params.len() != seeds.len() {
        return Err(SweepError::InvalidArgument {
            field: "seeds",
            value: format!("{} seeds for {} parameter sets", seeds.len(), params.len()),
            expected: "must give one seed per parameter set",
        });
    }
    check_lengths(task, params.iter().map(AsRef::as_ref))?;
    let records: Vec<OnceLock<EpisodeRecord>> = params.iter().map(|_| OnceLock::new()).collect();
    parallel_episodes(task, params.len(), threads, |env, k| {
        let _ = records[k].set(task.run_episode(env, params[k].as_ref(), seeds[k])?);
        Ok(())
    })?;
    Ok(records.into_iter().flat_map(OnceLock::into_inner).collect())
}

/// Calls `episode(env, k)` for `k` in `0..count` on `threads` workers, each job with an
/// environment of its own; stops at the first error.
fn parallel_episodes<T: SweepTask>(
    task: &T,
    count: usize,
    threads: usize,
    episode: impl Fn(&mut T::Env, usize) -> Result<()> + Sync,
) -> Result<()> {
    // Build one environment before starting threads, for a clear error; the work then runs on it
    // rather than build its own.
    let mut checked = task.make_env()?;
    let pool = thread_pool(threads)?;
    if worker_count(threads) == 1 {
        // One worker (a Ray task's chunk, by default): rayon would still split the range and
        // build an environment per piece; one serves every episode.
        return pool.install(|| (0..count).try_for_each(|k| episode(&mut checked, k)));
    }
    let first = Mutex::new(Some(checked));
    pool.install(|| {
        (0..count).into_par_iter().try_for_each_init(
            || lock(&first).take().map_or_else(|| task.make_env(), Ok),
            |env, k| episode(env.as_mut().map_err(|e| SweepError::Env(e.clone()))?, k),
        )
    })
}

/// The data stay consistent when another worker panicked holding the lock: each slot is written
/// once, whole.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Every parameter set has one value per parameter of the task.
fn check_lengths<'a, T: SweepTask>(task: &T, params: impl Iterator<Item = &'a [f64]>) -> Result<()> {
    let dim = task.parameter_columns().len();
    for (bad, p) in params.enumerate() {
        if p.len() != dim {
            return Err(SweepError::InvalidArgument {
                field: "params",
                value: format!("set {bad} has {} values", p.len()),
                expected: "every parameter set needs one value per parameter of the task",
            });
        }
    }
    Ok(())
}

/// A flag that cancels a running [`run_sets`] (cloned handles share it).
#[derive(Debug, Clone, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// Asks the sweep to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Two tokens are equal when they are handles of the same flag.
impl PartialEq for CancelToken {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep_task::PegInHoleTask;

    #[test]
    fn each_set_runs_on_its_seed_stream_and_a_cancelled_run_starts_no_set() {
        let task = PegInHoleTask {
            config: Default::default(),
        };
        let (a, b) = ([0.0035, 0.1], [-0.01, -0.5]);
        let streams = [
            SeedStream::Derived { base: 9, first: 0 },
            SeedStream::Derived { base: 9, first: 2 },
        ];
        let sets = [
            ParamSet {
                index: 4,
                params: &a,
                seeds: streams[0],
            },
            ParamSet {
                index: 7,
                params: &b,
                seeds: streams[1],
            },
        ];
        let summaries: Vec<SetSummary> = run_sets(&task, &sets, 2, RunControl::threads(2))
            .unwrap()
            .into_iter()
            .flatten()
            .collect();
        let seeds: Vec<u64> = streams.iter().flat_map(|s| [s.seed(0), s.seed(1)]).collect();
        let one_by_one = run_episodes(&task, &[&a[..], &a, &b, &b], &seeds, 1).unwrap();
        assert_eq!(
            summaries[0],
            SetSummary::from_records(
                4,
                vec![0.0035, 0.1f64.to_degrees()],
                &one_by_one[..2],
                crate::set_summary::PEG_IN_HOLE_COLUMNS.causes.len()
            )
        );
        assert_eq!(summaries[1].index, 7);
        assert_eq!(
            summaries[1].mean_max_force_n,
            SetSummary::from_records(
                7,
                vec![],
                &one_by_one[2..],
                crate::set_summary::PEG_IN_HOLE_COLUMNS.causes.len()
            )
            .mean_max_force_n
        );

        let cancel = CancelToken::default();
        cancel.cancel();
        let control = RunControl {
            threads: 1,
            cancel: Some(&cancel),
            on_set: &|_| Ok(()),
        };
        assert_eq!(run_sets(&task, &sets, 2, control).unwrap(), [None, None]);
    }
}
