//! Evaluation of fixed parameter sets on common random numbers.
//!
//! A learner's recommendation is judged by its *true* success rate: the parameter set run on
//! fresh episodes it never saw. [`evaluate`] runs every given set on the same episodes (episode
//! `e` resets with [`evaluation_seed`]`(base_seed, e)` = `base_seed + e`, the one rule of every
//! evaluator, Python's policy evaluator included), so that two sets — or two learners'
//! recommendations — meet exactly the same perception noise and their difference is not the luck
//! of the draw (common random numbers). The results do not depend on the thread count.

pub use crate::run_sets::evaluation_seed;
use crate::run_sets::{ParamSet, RunControl, SeedStream, run_sets};
use crate::set_summary::SetSummary;
use crate::sweep_error::Result;
use crate::sweep_task::SweepTask;

/// Runs each of `params` (one parameter set each, SI units, in the task's lattice-axis order) on
/// `episodes` episodes, episode `e` reset with [`evaluation_seed`]`(base_seed, e)`, and summarises
/// each set.
///
/// `threads = 0` uses one worker per core. The summaries come back in the order of `params`,
/// with `index` the position in `params`.
///
/// # Errors
/// [`SweepError::InvalidArgument`](crate::sweep_error::SweepError::InvalidArgument) for `episodes = 0` or a set of the wrong length, the
/// environment's error for a value outside its action range.
///
/// # Example
///
/// ```
/// use bottlegym_agents::evaluate::evaluate;
/// use bottlegym_agents::sweep_task::PegInHoleTask;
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
    let sets = ParamSet::numbered(params, |_| SeedStream::Evaluation { base: base_seed });
    // Nothing cancels an evaluation, so every set comes back.
    Ok(run_sets(task, &sets, episodes, RunControl::threads(threads))?
        .into_iter()
        .flatten()
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_sets::run_episodes;
    use crate::sweep_task::PickUpTask;
    use bottlegym_env::{Env, PickUp};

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
        let seeds = [3, 4, 3];
        let records = run_episodes(&task, &rows, &seeds, 2).unwrap();
        // evaluate runs set 0 on reset seeds 3 + 0..2: the first two rows.
        let summaries = evaluate(&task, &s[..1], 2, 3, 1).unwrap();
        assert_eq!(
            summaries[0].mean_grasp_score,
            (records[0].grasp_score + records[1].grasp_score) / 2.0
        );
        // A row alone meets the same episode as in company.
        let alone = run_episodes(&task, &[&s[2]], &[3], 1).unwrap();
        assert_eq!(alone[0], records[2]);
        let err = run_episodes(&task, &rows, &[1], 1).unwrap_err().to_string();
        assert!(err.contains("1 seeds for 3 parameter sets"), "{err}");
    }

    #[test]
    fn episode_e_is_a_fresh_environment_reset_with_base_plus_e() {
        let task = PickUpTask {
            config: Default::default(),
        };
        let set = sets()[0].clone();
        let summary = evaluate(&task, std::slice::from_ref(&set), 3, u64::MAX - 1, 1).unwrap();
        // By hand, as a gymnasium user would: reset(seed=base + e) for e = 0, 1, 2 (wrapping).
        let mut env = PickUp::new(Default::default()).unwrap();
        let scores: Vec<f64> = [u64::MAX - 1, u64::MAX, 0]
            .into_iter()
            .map(|seed| {
                env.reset(Some(seed)).unwrap();
                env.step(&set).unwrap().info.outcome.grasp_score
            })
            .collect();
        assert_eq!(summary[0].mean_grasp_score, scores.iter().sum::<f64>() / 3.0);
        assert!(scores[0] != scores[1], "distinct episodes: {scores:?}");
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
