//! The vector environment against gymnasium's `SyncVectorEnv` algorithm run over single
//! environments, its seeding, its errors and its threads.

use super::*;
use crate::{PegInHole, PegInHoleConfig};

/// A cheap environment with episodes of `length` steps: the observation is `[base seed,
/// episode, t]`, the reward the action, the reset info the episode's seed pair and the step info
/// `t`. Panics on an action of exactly 1.5.
#[derive(Clone)]
struct Counter {
    length: u32,
    base: u64,
    episode: u64,
    t: u32,
    running: bool,
    action_space: BoxSpace,
    observation_space: BoxSpace,
}

impl Counter {
    fn new(length: u32) -> Self {
        Self {
            length,
            base: 0,
            episode: 0,
            t: 0,
            running: false,
            action_space: BoxSpace {
                names: vec!["a"],
                low: vec![-2.0],
                high: vec![2.0],
            },
            observation_space: BoxSpace {
                names: vec!["base", "episode", "t"],
                low: vec![f64::NEG_INFINITY; 3],
                high: vec![f64::INFINITY; 3],
            },
        }
    }

    fn observation(&self) -> Vec<f64> {
        vec![self.base as f64, self.episode as f64, f64::from(self.t)]
    }
}

impl Env for Counter {
    type ResetInfo = (u64, u64);
    type StepInfo = u32;

    fn reset(&mut self, seed: Option<u64>) -> crate::Result<(Vec<f64>, (u64, u64))> {
        match seed {
            Some(s) => (self.base, self.episode) = (s, 0),
            None => self.episode += 1,
        }
        self.t = 0;
        self.running = true;
        Ok((self.observation(), (self.base, self.episode)))
    }

    fn step(&mut self, action: &[f64]) -> crate::Result<Step<u32>> {
        self.action_space.check(action)?;
        if !self.running {
            return Err(EnvError::ResetNeeded);
        }
        assert!(action[0] != 1.5, "boom at {}", self.base);
        self.t += 1;
        let terminated = self.t == self.length;
        self.running = !terminated;
        Ok(Step {
            observation: self.observation(),
            reward: action[0],
            terminated,
            truncated: false,
            info: self.t,
        })
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
}

/// Sub-environment i has episodes of i + 1 steps, so that they end at different times.
fn counters(n: usize) -> Vec<Counter> {
    (0..n).map(|i| Counter::new(i as u32 + 1)).collect()
}

/// gymnasium 1.x's `SyncVectorEnv.step`, transcribed over single environments.
struct Reference {
    envs: Vec<Counter>,
    mode: AutoresetMode,
    autoreset: Vec<bool>,
}

impl Reference {
    fn reset(&mut self, base: u64) -> Vec<f64> {
        self.autoreset = vec![false; self.envs.len()];
        let mut observations = Vec::new();
        for (i, env) in self.envs.iter_mut().enumerate() {
            observations.extend(env.reset(Some(base + i as u64)).unwrap().0);
        }
        observations
    }

    fn step(&mut self, actions: &[f64]) -> VectorStep<(u64, u64), u32> {
        let mut out = VectorStep {
            observations: Vec::new(),
            rewards: Vec::new(),
            terminated: Vec::new(),
            truncated: Vec::new(),
            infos: Vec::new(),
            finals: Vec::new(),
        };
        for (i, env) in self.envs.iter_mut().enumerate() {
            let mut last = None;
            let (obs, reward, term, trunc, info) = if self.mode == AutoresetMode::NextStep && self.autoreset[i] {
                let (obs, info) = env.reset(None).unwrap();
                (obs, 0.0, false, false, SubInfo::Reset(info))
            } else {
                let s = env.step(&actions[i..=i]).unwrap();
                if self.mode == AutoresetMode::SameStep && (s.terminated || s.truncated) {
                    last = Some(Final {
                        observation: s.observation,
                        info: s.info,
                    });
                    let (obs, info) = env.reset(None).unwrap();
                    (obs, s.reward, s.terminated, s.truncated, SubInfo::Reset(info))
                } else {
                    (
                        s.observation,
                        s.reward,
                        s.terminated,
                        s.truncated,
                        SubInfo::Step(s.info),
                    )
                }
            };
            self.autoreset[i] = term || trunc;
            out.observations.extend(obs);
            out.rewards.push(reward);
            out.terminated.push(term);
            out.truncated.push(trunc);
            out.infos.push(info);
            out.finals.push(last);
        }
        out
    }
}

fn actions(call: usize, n: usize) -> Vec<f64> {
    (0..n).map(|i| ((call * 7 + i * 3) % 9) as f64 / 4.0 - 1.0).collect()
}

#[test]
fn next_step_and_same_step_match_gymnasiums_sync_vector_env() {
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let n = 3;
        let mut envs = VectorEnv::new(counters(n), mode, None).unwrap();
        let mut reference = Reference {
            envs: counters(n),
            mode,
            autoreset: Vec::new(),
        };
        let reset = envs.reset(&Seeds::Base(40), None).unwrap();
        assert_eq!(reset.observations, reference.reset(40));
        assert_eq!(reset.infos, vec![Some((40, 0)), Some((41, 0)), Some((42, 0))]);
        let mut autoresets = 0;
        for call in 0..12 {
            let a = actions(call, n);
            let got = envs.step(&a).unwrap();
            assert_eq!(got, reference.step(&a), "{mode:?}, call {call}");
            autoresets += got.infos.iter().filter(|i| matches!(i, SubInfo::Reset(_))).count();
        }
        // Episodes of 1, 2 and 3 steps over 12 calls: many autoresets, at different times.
        assert!(autoresets >= 12, "{mode:?}: {autoresets}");
    }
}

#[test]
fn next_step_ignores_the_action_of_the_sub_environment_it_resets() {
    let mut envs = VectorEnv::new(counters(1), AutoresetMode::NextStep, None).unwrap();
    envs.reset(&Seeds::Base(0), None).unwrap();
    envs.step_normalized(&[0.0]).unwrap(); // ends the one-step episode
    let step = envs.step_normalized(&[7.0]).unwrap(); // not checked: this step resets
    assert_eq!((step.rewards[0], step.terminated[0]), (0.0, false));
    assert_eq!(step.infos[0], SubInfo::Reset((0, 1)));
    assert!(envs.step_normalized(&[7.0]).is_err(), "now it is checked");
}

#[test]
fn disabled_needs_a_masked_reset_of_the_ended_ones() {
    let mut envs = VectorEnv::new(counters(2), AutoresetMode::Disabled, None).unwrap();
    assert_eq!(
        envs.step(&[0.0, 0.0]).unwrap_err(),
        VectorEnvError::ResetNeeded { indices: vec![0, 1] }
    );
    envs.reset(&Seeds::Base(5), None).unwrap();
    envs.step(&[0.0, 0.0]).unwrap(); // sub-environment 0's episode (1 step) ends
    assert_eq!(
        envs.step(&[0.0, 0.0]).unwrap_err(),
        VectorEnvError::ResetNeeded { indices: vec![0] }
    );
    let reset = envs.reset(&Seeds::Continue, Some(&[true, false])).unwrap();
    assert_eq!(reset.infos, vec![Some((5, 1)), None]);
    assert_eq!(
        &reset.observations[3..],
        &[6.0, 0.0, 1.0],
        "not reset: its last observation"
    );
    let step = envs.step(&[0.0, 0.0]).unwrap();
    assert_eq!(step.terminated, vec![true, true]);
}

#[test]
fn seeds_are_base_plus_index_or_one_each() {
    let mut envs = VectorEnv::new(counters(3), AutoresetMode::NextStep, None).unwrap();
    let infos = envs.reset(&Seeds::Base(u64::MAX - 2), None).unwrap().infos;
    assert_eq!(infos[2], Some((u64::MAX, 0)));
    assert_eq!(
        envs.reset(&Seeds::Base(u64::MAX - 1), None).unwrap_err(),
        VectorEnvError::SeedOverflow {
            seed: u64::MAX - 1,
            num_envs: 3
        }
    );
    let text = VectorEnvError::SeedOverflow { seed: 9, num_envs: 3 }.to_string();
    assert!(text.contains(&format!("[0, {}]", u64::MAX - 2)), "{text}");
    let infos = envs
        .reset(&Seeds::Each(vec![Some(9), None, Some(1)]), None)
        .unwrap()
        .infos;
    // Sub-environment 1 continues base MAX - 1: the overflowing reset ran nothing.
    assert_eq!(infos, vec![Some((9, 0)), Some((u64::MAX - 1, 1)), Some((1, 0))]);
    assert_eq!(
        envs.reset(&Seeds::Each(vec![Some(1)]), None).unwrap_err(),
        VectorEnvError::SeedCount { expected: 3, got: 1 }
    );
    assert_eq!(
        envs.reset(&Seeds::Continue, Some(&[true])).unwrap_err(),
        VectorEnvError::MaskLength { expected: 3, got: 1 }
    );
    assert_eq!(base_seeds(10, 3).unwrap(), vec![10, 11, 12]);
}

#[test]
fn a_bad_action_names_the_sub_environment_and_steps_nothing() {
    let mut envs = VectorEnv::new(counters(3), AutoresetMode::SameStep, None).unwrap();
    envs.reset(&Seeds::Base(0), None).unwrap();
    let err = envs.step_normalized(&[0.0, 0.0, f64::NAN]).unwrap_err();
    assert!(
        matches!(
            &err,
            VectorEnvError::SubEnv {
                index: 2,
                source: EnvError::NormalizedAction { component: 0, .. }
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with("sub-environment 2: action[0] (a) is NaN"),
        "{err}"
    );
    assert!(matches!(
        envs.step(&[0.0, 3.0, 0.0]).unwrap_err(),
        VectorEnvError::SubEnv {
            index: 1,
            source: EnvError::InvalidAction { .. }
        }
    ));
    assert!(matches!(
        envs.step(&[0.0]).unwrap_err(),
        VectorEnvError::ActionsShape {
            num_envs: 3,
            dim: 1,
            got: 1,
            ..
        }
    ));
    // Nothing was stepped: sub-environment 2 (episodes of 3 steps) is still at t = 0.
    let step = envs.step(&[0.0, 0.0, 0.0]).unwrap();
    assert_eq!(step.observations[6..], [2.0, 0.0, 1.0]);
}

#[test]
fn a_panicking_sub_environment_fails_alone() {
    let mut envs = VectorEnv::new(counters(3), AutoresetMode::NextStep, None).unwrap();
    envs.reset(&Seeds::Base(0), None).unwrap();
    // Sub-environment 1's action 0.75 normalized is 1.5 physical: it panics.
    let err = envs.step_normalized(&[0.0, 0.75, 0.0]).unwrap_err();
    assert_eq!(
        err,
        VectorEnvError::Panicked {
            index: 1,
            message: "boom at 1".into()
        }
    );
    // The others' steps counted; the panicked one needs a reset.
    assert_eq!(
        envs.step(&[0.0, 0.0, 0.0]).unwrap_err(),
        VectorEnvError::ResetNeeded { indices: vec![1] }
    );
    let reset = envs.reset(&Seeds::Continue, Some(&[false, true, false])).unwrap();
    assert_eq!(reset.observations[3..6], [1.0, 1.0, 0.0]);
    // Sub-environment 0 ended (1-step episodes) and is autoreset; 2 is at its second step.
    let step = envs.step(&[0.0, 0.0, 0.0]).unwrap();
    assert_eq!(step.infos[0], SubInfo::Reset((0, 1)));
    assert_eq!(step.infos[2], SubInfo::Step(2));
}

#[test]
fn build_reports_the_configuration_error_once() {
    let err = VectorEnv::<Counter>::build(3, AutoresetMode::NextStep, None, || Err(EnvError::ResetNeeded))
        .err()
        .unwrap();
    assert_eq!(err, VectorEnvError::Build(EnvError::ResetNeeded));
    assert_eq!(
        VectorEnv::<Counter>::build(0, AutoresetMode::NextStep, None, || Ok(Counter::new(1)))
            .err()
            .unwrap(),
        VectorEnvError::NoEnvs
    );
    let mixed = vec![Counter::new(1), {
        let mut c = Counter::new(1);
        c.action_space.high[0] = 3.0;
        c
    }];
    assert_eq!(
        VectorEnv::new(mixed, AutoresetMode::NextStep, None).err().unwrap(),
        VectorEnvError::SpacesDiffer { index: 1 }
    );
}

#[test]
fn modes_parse_from_gymnasiums_names() {
    for mode in AutoresetMode::ALL {
        assert_eq!(mode.as_str().parse::<AutoresetMode>().unwrap(), mode);
    }
    let err = "EveryStep".parse::<AutoresetMode>().unwrap_err().to_string();
    assert!(err.contains("\"EveryStep\"") && err.contains("SameStep"), "{err}");
}

/// A seeded vector Peg-in-Hole runs the episodes of single ones seeded `s + i`, bit for bit, on
/// any number of threads.
#[test]
fn peg_in_hole_sub_environment_i_is_a_single_env_seeded_s_plus_i() {
    let (n, seed) = (3, 11);
    let make = || PegInHole::new(PegInHoleConfig::default());
    let mut singles: Vec<PegInHole> = (0..n).map(|_| make().unwrap()).collect();
    let mut expected = Vec::new();
    for (i, env) in singles.iter_mut().enumerate() {
        env.reset(Some(seed + i as u64)).unwrap();
        let mut episodes = Vec::new();
        for call in 0..2 {
            let action = env.action_space().to_physical(&actions(call + i, 2)).unwrap();
            let step = env.step(&action).unwrap();
            let (obs, perception) = env.reset(None).unwrap();
            episodes.push((step, obs, perception));
        }
        expected.push(episodes);
    }
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut envs = VectorEnv::build(n, AutoresetMode::SameStep, Some(pool), make).unwrap();
        assert_eq!(envs.num_threads(), threads);
        envs.reset(&Seeds::Base(seed), None).unwrap();
        for call in 0..2 {
            let a: Vec<f64> = (0..n).flat_map(|i| actions(call + i, 2)).collect();
            let got = envs.step_normalized(&a).unwrap();
            for (i, episodes) in expected.iter().enumerate() {
                let (step, obs, perception) = &episodes[call];
                let last = got.finals[i].as_ref().unwrap();
                assert_eq!(last.observation, step.observation, "{threads} threads, env {i}");
                assert_eq!(&last.info, &step.info);
                assert_eq!(got.rewards[i].to_bits(), step.reward.to_bits());
                assert_eq!(&got.observations[i * 6..(i + 1) * 6], obs.as_slice());
                assert_eq!(got.infos[i], SubInfo::Reset(perception.clone()));
            }
        }
    }
}
