//! Evaluation of fixed parameter sets on common random numbers.
//!
//! A learner's recommendation is judged by its *true* success rate: the parameter set run on
//! fresh episodes it never saw. [`evaluate`] runs every given set on the same episode seeds
//! (`derive_seed(base_seed, e)` for episode `e`), so that two sets — or two learners'
//! recommendations — meet exactly the same perception noise and their difference is not the luck
//! of the draw (common random numbers). The results do not depend on the thread count.

use bottlegym_env::rng::derive_seed;
use rayon::prelude::*;

use crate::sweep::{EpisodeRecord, Result, SetSummary, SweepError, SweepTask};

/// Runs each of `params` (one parameter set each, SI units, in the task's lattice-axis order) on
/// `episodes` episodes seeded `derive_seed(base_seed, 0..episodes)` and summarises each set.
///
/// `threads = 0` uses one worker per core. The summaries come back in the order of `params`,
/// with `index` the position in `params`.
///
/// # Errors
/// [`SweepError::InvalidArgument`] for `episodes = 0` or a set of the wrong length, the
/// environment's error for a value outside its action range.
///
/// # Example
///
/// ```
/// use bottlegym_agents::evaluate::evaluate;
/// use bottlegym_agents::sweep::PegInHoleTask;
///
/// let task = PegInHoleTask { config: Default::default() };
/// let sets = vec![vec![0.0035, 5f64.to_radians()], vec![0.03, 45f64.to_radians()]];
/// let summaries = evaluate(&task, &sets, 4, 7, 1).unwrap();
/// assert_eq!(summaries.len(), 2);
/// assert!(summaries.iter().all(|s| s.episodes == 4));
/// ```
pub fn evaluate<T: SweepTask>(
    task: &T,
    params: &[Vec<f64>],
    episodes: u32,
    base_seed: u64,
    threads: usize,
) -> Result<Vec<SetSummary>> {
    if episodes == 0 {
        return Err(SweepError::InvalidArgument {
            field: "episodes",
            value: "0".into(),
            expected: "must be at least 1",
        });
    }
    check_lengths(task, params)?;
    let per_set = episodes as usize;
    let seeds: Vec<u64> = (0..per_set as u64).map(|e| derive_seed(base_seed, e)).collect();
    let rows: Vec<&[f64]> = params
        .iter()
        .flat_map(|p| std::iter::repeat_n(p.as_slice(), per_set))
        .collect();
    let all_seeds: Vec<u64> = params.iter().flat_map(|_| seeds.iter().copied()).collect();
    let records = run_episodes(task, &rows, &all_seeds, threads)?;
    Ok(params
        .iter()
        .zip(records.chunks(per_set))
        .enumerate()
        .map(|(i, (p, recs))| {
            let columns = p.iter().enumerate().map(|(a, &v)| task.to_column_value(a, v)).collect();
            SetSummary::from_records(i, columns, recs)
        })
        .collect())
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
    check_lengths(task, params)?;
    task.make_env()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    pool.install(|| {
        params
            .par_iter()
            .zip(seeds)
            .map_init(
                || task.make_env(),
                |env, (p, &seed)| -> Result<EpisodeRecord> {
                    let env = env.as_mut().map_err(|e| SweepError::Env(e.clone()))?;
                    Ok(task.run_episode(env, p.as_ref(), seed)?)
                },
            )
            .collect()
    })
}

/// Every parameter set has one value per parameter of the task.
fn check_lengths<T: SweepTask, P: AsRef<[f64]>>(task: &T, params: &[P]) -> Result<()> {
    let dim = task.parameter_columns().len();
    match params.iter().position(|p| p.as_ref().len() != dim) {
        Some(bad) => Err(SweepError::InvalidArgument {
            field: "params",
            value: format!("set {bad} has {} values", params[bad].as_ref().len()),
            expected: "every parameter set needs one value per parameter of the task",
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::PickUpTask;

    fn sets() -> Vec<Vec<f64>> {
        vec![
            vec![0.0025, -0.0275, (-7.5f64).to_radians()],
            vec![-0.02, 0.0, 45f64.to_radians()],
            vec![0.01, -0.03, 0.0],
        ]
    }

    #[test]
    fn common_random_numbers_give_each_set_the_same_episodes_whatever_the_threads() {
        let task = PickUpTask {
            config: Default::default(),
        };
        let one = evaluate(&task, &sets(), 3, 11, 1).unwrap();
        let two = evaluate(&task, &sets(), 3, 11, 2).unwrap();
        assert_eq!(one, two);
        // A set evaluated alone meets the same episodes as in company.
        let alone = evaluate(&task, &sets()[2..], 3, 11, 2).unwrap();
        assert_eq!(alone[0].success_rate, one[2].success_rate);
        assert_eq!(alone[0].mean_grasp_score, one[2].mean_grasp_score);
    }

    #[test]
    fn run_episodes_gives_each_row_its_own_seed() {
        let task = PickUpTask {
            config: Default::default(),
        };
        let s = sets();
        let rows = [&s[0], &s[0], &s[2]];
        let seeds = [derive_seed(3, 0), derive_seed(3, 1), derive_seed(3, 0)];
        let records = run_episodes(&task, &rows, &seeds, 2).unwrap();
        // evaluate runs set 0 on seeds derive_seed(3, 0..2): the first two rows.
        let summaries = evaluate(&task, &s[..1], 2, 3, 1).unwrap();
        assert_eq!(
            summaries[0].mean_grasp_score,
            (records[0].grasp_score + records[1].grasp_score) / 2.0
        );
        // A row alone meets the same episode as in company.
        let alone = run_episodes(&task, &[&s[2]], &[derive_seed(3, 0)], 1).unwrap();
        assert_eq!(alone[0], records[2]);
        let err = run_episodes(&task, &rows, &[1], 1).unwrap_err().to_string();
        assert!(err.contains("1 seeds for 3 parameter sets"), "{err}");
    }

    #[test]
    fn rejects_zero_episodes_and_sets_of_the_wrong_length() {
        let task = PickUpTask {
            config: Default::default(),
        };
        let err = evaluate(&task, &sets(), 0, 0, 1).unwrap_err().to_string();
        assert!(err.contains("episodes"), "{err}");
        let err = evaluate(&task, &[vec![0.0, 0.0]], 1, 0, 1).unwrap_err().to_string();
        assert!(err.contains("params") && err.contains("set 0 has 2 values"), "{err}");
    }
}
