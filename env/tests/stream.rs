//! Saving and restoring an environment's random stream (`Resumable`): a restored copy draws the
//! same episodes as the original, whose stream it was given, and not those of a fresh one.

use bottlegym_env::{Env, PegInHole, PegInHoleConfig, PegInHoleControl, Preset, Resumable};

fn pih() -> PegInHole {
    PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).unwrap()
}

#[test]
fn a_restored_one_step_env_reruns_its_episode_then_follows_the_stream() {
    let mut original = pih();
    original.reset(Some(21)).unwrap();
    for _ in 0..3 {
        original.reset(None).unwrap();
    }
    let state = original.stream_state();
    assert!(state.episode_running && state.base == 21 && state.next_index == 4);
    let mut copy = pih();
    let observation = copy
        .restore_stream(state)
        .unwrap()
        .expect("the running episode runs again");
    assert_eq!(copy.stream_state(), state);
    let action = [0.001, 0.3];
    let (a, b) = (original.step(&action).unwrap(), copy.step(&action).unwrap());
    assert_eq!(a.reward, b.reward);
    assert_eq!(a.observation, b.observation);
    let (next_a, _) = original.reset(None).unwrap();
    let (next_b, _) = copy.reset(None).unwrap();
    assert_eq!(next_a, next_b);
    // The episode before restoring was really a later one of the stream, not its first.
    let (first, _) = pih().reset(Some(21)).unwrap();
    assert_ne!(first, observation);
}

#[test]
fn a_restored_control_env_needs_a_reset_and_draws_the_next_episode() {
    let config = bottlegym_env::control::ControlConfig::with_task(PegInHoleConfig::preset(Preset::Paper));
    let mut original = PegInHoleControl::new(config.clone()).unwrap();
    original.reset(Some(8)).unwrap();
    original.step(&[0.0; 6]).unwrap();
    let mut copy = PegInHoleControl::new(config).unwrap();
    assert_eq!(copy.restore_stream(original.stream_state()).unwrap(), None);
    assert!(copy.step(&[0.0; 6]).is_err(), "no episode runs in the copy");
    assert_eq!(original.reset(None).unwrap().0, copy.reset(None).unwrap().0);
}
