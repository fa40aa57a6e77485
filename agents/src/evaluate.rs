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
    let dim = task.parameter_columns().len();
    if let Some(bad) = params.iter().position(|p| p.len() != dim) {
        return Err(SweepError::InvalidArgument {
            field: "params",
            value: format!("set {bad} has {} values", params[bad].len()),
            expected: "every parameter set needs one value per parameter of the task",
        });
    }
    task.make_env()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    let per_set = episodes as usize;
    let records: Vec<EpisodeRecord> = pool.install(|| {
        (0..params.len() * per_set)
            .into_par_iter()
            .map_init(
                || task.make_env(),
                |env, k| -> Result<EpisodeRecord> {
                    let env = env.as_mut().map_err(|e| SweepError::Env(e.clone()))?;
                    let (set, episode) = (k / per_set, k % per_set);
                    Ok(task.run_episode(env, &params[set], derive_seed(base_seed, episode as u64))?)
                },
            )
            .collect::<Result<Vec<_>>>()
    })?;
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
