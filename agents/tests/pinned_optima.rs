//! A change detector, not a check of correctness: the reproduction's optima of a small seeded run
//! (smoke scale, seed 0) for every preset, pinned against the values this code recorded in
//! `benchmarks/results/pinned/smoke_optima.json`, so that a change of the physics or of the KDEs
//! that moves them fails here and is looked at. No independent source has these numbers (the
//! paper's optima are of its full grids and its own simulator); the pieces are checked against
//! independent ones elsewhere: the KDEs against scipy's `gaussian_kde` and Botev's kde2d
//! (`tests/kde/`), the physics against analytic cases and conservation laws (`env/tests/`).
//!
//! When the physics changes on purpose, record the new values (and say why in the commit):
//!
//! ```text
//! BOTTLEGYM_REPIN=1 cargo test --release -p bottlegym-agents --test integration pinned_optima::
//! ```

use bottlegym_agents::reproduce::{ReproduceOptions, reproduce};
use bottlegym_agents::scale::Scale;
use bottlegym_env::{PegInHoleConfig, PickUpConfig, Preset};

const PINNED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../benchmarks/results/pinned/smoke_optima.json"
);

fn optima(preset: Preset) -> serde_json::Value {
    let out = std::env::temp_dir().join(format!("bottlegym-pinned-{preset}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let report = reproduce(&ReproduceOptions {
        scale: Scale::Smoke,
        out: out.clone(),
        threads: 2,
        seed: 0,
        progress: false,
        preset,
        pick_up: PickUpConfig::preset(preset),
        peg_in_hole: PegInHoleConfig::preset(preset),
        kde_domain: Default::default(),
    })
    .unwrap();
    let _ = std::fs::remove_dir_all(&out);
    serde_json::json!({
        "pick_up": report.pick_up.optimum,
        "peg_in_hole": report.peg_in_hole.optimum,
        "peg_in_hole_peaks": report.peg_in_hole.peaks,
        "robot_sets_success": report.real_robot_sets.iter().map(|s| s.simulated_success).collect::<Vec<_>>(),
    })
}

#[test]
fn change_detector_the_smoke_reproduction_keeps_its_recorded_optima_for_every_preset() {
    let now: serde_json::Map<String, serde_json::Value> =
        Preset::ALL.iter().map(|&p| (p.to_string(), optima(p))).collect();
    let now = serde_json::Value::Object(now);
    if std::env::var_os("BOTTLEGYM_REPIN").is_some() {
        std::fs::write(PINNED, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
        return;
    }
    let recorded: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(PINNED).expect("the pinned optima (see the module docs to record them)"),
    )
    .unwrap();
    for p in Preset::NAMES {
        assert!(
            same(&now[p], &recorded[p]),
            "preset {p}: the optima moved (recorded in {PINNED}; BOTTLEGYM_REPIN=1 records them anew):\nnow {}\nrecorded {}",
            now[p],
            recorded[p]
        );
    }
}

/// Equal values, numbers to 1e-12 relative: serde_json's default parser does not round-trip
/// every float's last bit, while the results themselves are bit-reproducible.
fn same(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value::{Array, Number, Object};
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1e-300)
        }
        (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same(x, y)),
        (Object(x), Object(y)) => x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w))),
        _ => a == b,
    }
}
