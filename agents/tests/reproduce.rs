//! The reproduction pipeline end to end at the smoke scale.

use bottlegym_agents::reproduce::{ReproduceOptions, reproduce};
use bottlegym_agents::scale::Scale;
use bottlegym_env::Preset;

/// A smoke-scale reproduction of `preset` into a fresh temporary folder named after `name`.
fn smoke(name: &str, preset: Preset) -> (std::path::PathBuf, ReproduceOptions) {
    let out = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ReproduceOptions {
        scale: Scale::Smoke,
        out: out.clone(),
        threads: 2,
        seed: 5,
        progress: false,
        preset,
        pick_up: bottlegym_env::PickUpConfig::preset(preset),
        peg_in_hole: bottlegym_env::PegInHoleConfig::preset(preset),
        kde_domain: Default::default(),
    };
    (out, opts)
}

#[test]
fn the_smoke_reproduction_writes_every_report_field_and_figure() {
    let (out, opts) = smoke("bottlegym-reproduce", Preset::V0);
    let report = reproduce(&opts).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["preset"], "v0");
    assert!(
        std::fs::read_to_string(out.join("report.md"))
            .unwrap()
            .contains("preset `v0`")
    );
    for key in ["x_pu_m", "h_pu_m", "phi_pu_deg"] {
        assert!(json["pick_up"]["optimum"][key].is_number(), "pick_up.optimum.{key}");
    }
    for key in ["x_pih_m", "phi_pih_deg"] {
        assert!(
            json["peg_in_hole"]["optimum"][key].is_number(),
            "peg_in_hole.optimum.{key}"
        );
    }
    assert!(json["peg_in_hole"]["peaks"].is_array());
    assert!(json["episodes"].as_u64().unwrap() >= 245);
    assert!(json["wall_time_s"].as_f64().unwrap() > 0.0);
    let sets = json["real_robot_sets"].as_array().unwrap();
    assert_eq!(sets.len(), 5);
    assert!(
        sets.iter()
            .all(|s| (0.0..=1.0).contains(&s["simulated_success"].as_f64().unwrap()))
    );
    // The optimum lies on the swept lattice (Pick-Up) or inside its box (Peg-in-Hole).
    let pu = &report.pick_up.optimum;
    assert!((-0.06..=0.0).contains(&pu.x_pu_m) && (-0.02..=0.02).contains(&pu.h_pu_m));
    assert!((-0.03..=0.03).contains(&report.peg_in_hole.optimum.x_pih_m));
    for f in &report.figures {
        let bytes = std::fs::read(out.join(f)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{f}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("paper") && md.contains("fig11_peg_in_hole_kde.png"));
    // The targets, each with its verdict, in both reports; the markdown counts the met ones.
    let targets = json["targets"].as_array().unwrap();
    assert_eq!(targets.len(), 4);
    assert!(targets.iter().all(|t| t["met"].is_boolean() && t["found"].is_string()));
    let met = targets.iter().filter(|t| t["met"] == true).count();
    assert!(md.contains("## Targets of the `v0` preset"));
    assert!(md.contains(&format!("{met} of 4 targets are met")) || (met == 4 && md.contains("all 4 targets")));
    // The v0 scene has no fork to carry the bottle in: no deposit.
    assert!(json["deposit"].is_null() && report.deposit.is_none());
    // Running again over the finished sweeps reuses them and reaches the same optima.
    let again = reproduce(&opts).unwrap();
    assert_eq!(again.pick_up.optimum, report.pick_up.optimum);
    assert_eq!(again.peg_in_hole.optimum, report.peg_in_hole.optimum);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_paper_preset_s_reproduction_runs_the_whole_deposit_at_both_optima() {
    let (out, opts) = smoke("bottlegym-reproduce-deposit", Preset::Paper);
    let report = reproduce(&opts).unwrap();
    let d = report
        .deposit
        .as_ref()
        .expect("the paper preset's Peg-in-Hole holds the bottle in the fork");
    let [h, x, phi] = [
        report.pick_up.optimum.h_pu_m,
        report.pick_up.optimum.x_pu_m,
        report.pick_up.optimum.phi_pu_deg,
    ];
    assert!((d.params[0] - h).abs() < 1e-12 && (d.params[1] - x).abs() < 1e-12);
    assert!((d.params[2].to_degrees() - phi).abs() < 1e-9);
    assert!((d.params[3] - report.peg_in_hole.optimum.x_pih_m).abs() < 1e-12);
    assert_eq!(d.episodes, 4);
    assert!(d.successes + d.pick_up_failures + d.carry_drops <= d.episodes);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## The whole deposit at both optima") && md.contains(&format!("{} of 4 deposits", d.successes))
    );
    let _ = std::fs::remove_dir_all(&out);
}
