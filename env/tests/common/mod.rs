//! Helpers the integration tests share. Each test binary that wants them declares `mod common;`,
//! and not every one uses every helper.
#![allow(dead_code)]

use std::fmt::Debug;

use bottlegym_env::{Env, EnvError, Step};

/// Episode `seed`'s one step at `action`: its info.
pub fn step_seed<E: Env>(env: &mut E, seed: u64, action: &[f64]) -> E::StepInfo {
    env.reset(Some(seed)).unwrap();
    env.step(action).unwrap().info
}

/// The steps of `actions`, one an episode, from the seed stream that starts at `seed`: the first
/// episode is `seed`'s, each one after it the stream's next (`reset(None)`).
pub fn stream_steps<E: Env>(
    env: &mut E,
    seed: u64,
    actions: impl IntoIterator<Item = Vec<f64>>,
) -> Vec<Step<E::StepInfo>> {
    env.reset(Some(seed)).unwrap();
    actions
        .into_iter()
        .enumerate()
        .map(|(k, action)| {
            if k > 0 {
                env.reset(None).unwrap();
            }
            env.step(&action).unwrap()
        })
        .collect()
}

/// Seeds 1 and 2, and the stream's episode after 2 (`reset(None)`), observe three different draws,
/// and reseeding with 1 observes its draw again: their reset infos in that order, for the task's
/// own checks.
pub fn distinct_draws<E: Env>(env: &mut E) -> [E::ResetInfo; 3] {
    let (obs_a, a) = env.reset(Some(1)).unwrap();
    let (obs_b, b) = env.reset(Some(2)).unwrap();
    let (obs_c, c) = env.reset(None).unwrap();
    assert_ne!(obs_a, obs_b);
    assert_ne!(obs_b, obs_c);
    assert_eq!(env.reset(Some(1)).unwrap().0, obs_a, "reseeding repeats the draw");
    [a, b, c]
}

/// The steps of `actions` from seed `seed`'s stream (see [`stream_steps`]) in a fresh `make()`
/// are the same in two runs and once more on another thread, to the last bit of every number
/// (compared in their `Debug` form, which writes each float exactly).
pub fn assert_repeatable<E: Env + 'static>(make: fn() -> E, seed: u64, actions: Vec<Vec<f64>>)
where
    E::StepInfo: Debug,
{
    let run = move || -> Vec<String> {
        let mut env = make();
        stream_steps(&mut env, seed, actions.clone())
            .iter()
            .map(|step| format!("{step:?}"))
            .collect()
    };
    let a = run();
    assert_eq!(a, run());
    assert_eq!(a, std::thread::spawn(run).join().unwrap());
}

/// Two paired success records (the same episodes, two ways): the per-episode differences
/// (1, 0 or -1), their mean and the mean's standard error.
pub struct PairedDifference {
    pub diffs: Vec<f64>,
    pub mean: f64,
    pub se: f64,
}

impl PairedDifference {
    pub fn of(a: &[bool], b: &[bool]) -> Self {
        let n = a.len() as f64;
        let diffs: Vec<f64> = a
            .iter()
            .zip(b)
            .map(|(x, y)| f64::from(u8::from(*x)) - f64::from(u8::from(*y)))
            .collect();
        let mean = diffs.iter().sum::<f64>() / n;
        let var = diffs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let se = (var / n).sqrt();
        Self { diffs, mean, se }
    }
}

/// How many of `record` succeeded.
pub fn successes(record: &[bool]) -> usize {
    record.iter().filter(|x| **x).count()
}

/// Each `(text, field)`: `parse(text)` fails with an error that names `field`.
pub fn assert_each_names_field<T: Debug>(parse: impl Fn(&str) -> Result<T, EnvError>, cases: &[(&str, &str)]) {
    for (text, field) in cases {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(field), "{text}: {e}");
    }
}
