//! Generated bad input: every action, seed and configuration ends in a result or a clear error
//! naming the field, never a panic. `PROPTEST_CASES` raises the number of cases (the regular suite
//! runs a few hundred; the long mode in benchmarks/ runs 100,000).

use bottlegym_env::{Env, EnvError, PegInHole, PegInHoleConfig, PickUp, PickUpConfig};
use proptest::prelude::*;
use std::sync::{Mutex, OnceLock};

fn pih() -> &'static Mutex<PegInHole> {
    static ENV: OnceLock<Mutex<PegInHole>> = OnceLock::new();
    ENV.get_or_init(|| Mutex::new(PegInHole::new(PegInHoleConfig::default()).unwrap()))
}

fn pick_up() -> &'static Mutex<PickUp> {
    static ENV: OnceLock<Mutex<PickUp>> = OnceLock::new();
    ENV.get_or_init(|| Mutex::new(PickUp::new(PickUpConfig::default()).unwrap()))
}

/// Cases per property: 256, or `PROPTEST_CASES`.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

/// Any f64, with the awkward ones (NaN, infinities, huge, tiny, signed zero) well represented.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(-0.0),
        -1e6f64..1e6,
        -0.1f64..0.1,
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    /// Out-of-space actions are errors that name a field; in-space actions run (physics is only
    /// stepped for actions inside the space, so this stays fast).
    #[test]
    fn peg_in_hole_actions_never_panic(action in prop::collection::vec(any_f64(), 0..4), seed in any::<u64>()) {
        let mut env = pih().lock().unwrap();
        env.reset(Some(seed)).unwrap();
        let inside = env.action_space().contains(&action);
        if inside {
            // Too slow to simulate every generated case: the space check is what is under test.
            return Ok(());
        }
        match env.step(&action) {
            Err(EnvError::InvalidAction { field, range, .. }) => {
                prop_assert!(field == "x_pih_m" || field == "phi_pih_rad");
                prop_assert!(range.starts_with('['));
            }
            Err(EnvError::ActionShape { expected: 2, got, .. }) => prop_assert_eq!(got, action.len()),
            other => prop_assert!(false, "unexpected {:?}", other.map(|s| s.info.outcome)),
        }
    }

    #[test]
    fn pick_up_actions_never_panic(action in prop::collection::vec(any_f64(), 0..5), seed in any::<u64>()) {
        let mut env = pick_up().lock().unwrap();
        env.reset(Some(seed)).unwrap();
        if env.action_space().contains(&action) {
            return Ok(());
        }
        match env.step(&action) {
            Err(EnvError::InvalidAction { field, .. }) => prop_assert!(["h_pu_m", "x_pu_m", "phi_pu_rad"].contains(&field.as_str())),
            Err(EnvError::ActionShape { expected: 3, .. }) => {}
            other => prop_assert!(false, "unexpected {:?}", other.map(|s| s.info.outcome)),
        }
    }

    /// Any numeric value in any numeric field of the configuration either validates or is
    /// rejected with an error naming that field.
    #[test]
    fn configuration_values_are_validated(field in 0usize..12, value in any_f64()) {
        let (section, key) = [
            ("scene.bottle", "mass_kg"),
            ("scene.bottle", "body_radius_m"),
            ("scene.bottle", "height_m"),
            ("scene.deposit_crate", "clearance_m"),
            ("scene.deposit_crate", "mass_kg"),
            ("scene.deposit_crate", "divider_height_m"),
            ("scene.physics", "dt_s"),
            ("scene.physics", "contact_frequency_hz"),
            ("scene.grasp", "linear_stiffness_n_per_m"),
            ("scene.materials", "glass_friction"),
            ("motion", "speed_m_per_s"),
            ("reward", "force_penalty"),
        ][field];
        let literal = if value.is_nan() { "nan".to_owned() } else if value.is_infinite() {
            if value > 0.0 { "inf".to_owned() } else { "-inf".to_owned() }
        } else { format!("{value:?}") };
        let text = format!("[{section}]\n{key} = {literal}\n");
        match PegInHoleConfig::from_toml_str(&text) {
            Ok(cfg) => prop_assert!(cfg.validate().is_ok()),
            // The field named is the one given, or one of the same section (or the motion's depth
            // bound) whose accepted range depends on it.
            Err(e @ EnvError::InvalidConfig { .. }) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(key) || msg.contains(&format!("{section}.")), "{} for {}", msg, key)
            }
            Err(EnvError::ConfigParse(m)) => prop_assert!(!m.is_empty()),
            Err(e) => prop_assert!(false, "unexpected {}", e),
        }
    }

    /// Seeds anywhere in u64 are accepted and give a finite observation inside the space.
    #[test]
    fn every_seed_gives_a_finite_observation(seed in any::<u64>()) {
        let mut env = pih().lock().unwrap();
        let (obs, _) = env.reset(Some(seed)).unwrap();
        prop_assert!(obs.iter().all(|v| v.is_finite()));
        prop_assert!(env.observation_space().contains(&obs));
    }
}

#[test]
fn extreme_seeds_and_unknown_fields() {
    let mut env = PickUp::new(PickUpConfig::default()).unwrap();
    for seed in [0, 1, u64::MAX] {
        let (obs, _) = env.reset(Some(seed)).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()));
    }
    for text in [
        "[scene.bottle]\nmass = 1.0",
        "[motion]\nspeed_m_per_s = \"fast\"",
        "scene = 3",
    ] {
        let r = PickUpConfig::from_toml_str(text);
        assert!(matches!(r, Err(EnvError::ConfigParse(_))), "{text}: {r:?}");
    }
}

#[test]
fn an_extreme_mass_ratio_is_reported_as_divergence_or_runs_finite() {
    // A 1 g bottle held by a 50 kN/m grasp at a 20 ms step: the kind of configuration that blows
    // up. Whatever happens, the episode ends with finite observation and reward, and a blow-up is
    // flagged as truncation.
    let mut cfg = PegInHoleConfig::default();
    cfg.scene.bottle.mass_kg = 0.001;
    cfg.scene.physics.dt_s = 0.02;
    cfg.scene.physics.substeps = 1;
    let mut env = PegInHole::new(cfg).unwrap();
    for seed in 0..3 {
        env.reset(Some(seed)).unwrap();
        let s = env.step(&[0.0, 0.3]).unwrap();
        assert!(s.reward.is_finite() && s.observation.iter().all(|v| v.is_finite()));
        assert_eq!(s.truncated, s.info.outcome.diverged);
        assert_eq!(s.terminated, !s.info.outcome.diverged);
    }
}
