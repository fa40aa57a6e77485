//! The `bottlegym` command line: JSON output and errors.

use std::process::Command;

fn bottlegym(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bottlegym"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = bottlegym(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn a_peg_in_hole_episode_prints_its_outcome_as_json() {
    let v = json_of(&[
        "episode",
        "pih",
        "--x",
        "0",
        "--phi-deg",
        "0",
        "--noise",
        "none",
        "--json",
    ]);
    assert_eq!(v["success"], true);
    assert!(v["max_force_n"].as_f64().unwrap() < 3.0);
    assert!(v["crate_displacement_m"].as_f64().unwrap() < 1e-3);
    assert_eq!(v["diverged"], false);
    // The same seed gives the same document; another seed other noise.
    let a = episode_json(&PIH, &["--seed", "4"]);
    let b = episode_json(&PIH, &["--seed", "4"]);
    let c = episode_json(&PIH, &["--seed", "5"]);
    assert_eq!(a, b);
    assert_ne!(a["perceived_hole"], c["perceived_hole"]);
}

#[test]
fn a_pick_up_episode_prints_its_outcome_as_json() {
    let v = json_of(&[
        "episode",
        "pick-up",
        "--h",
        "0.0025",
        "--x",
        "0",
        "--phi-deg",
        "0",
        "--noise",
        "none",
        "--json",
    ]);
    assert_eq!(v["success"], false);
    assert_eq!(v["failure_cause"], "missed");
    assert_eq!(v["grasp_score"], 0.0);
    let v = episode_json(&PICK_UP, &["--noise", "none"]);
    assert_eq!(v["success"], true);
    assert!(v["grasp_score"].as_f64().unwrap() > 0.5);
}

#[test]
fn bad_flags_name_the_flag_and_the_range() {
    for (args, flag) in [
        (vec!["episode", "pih", "--x", "0.05", "--phi-deg", "0"], "--x"),
        (vec!["episode", "pih", "--x", "0", "--phi-deg", "-50"], "--phi-deg"),
        (
            vec!["episode", "pick-up", "--h", "nan", "--x", "-0.03", "--phi-deg", "0"],
            "--h",
        ),
    ] {
        let out = bottlegym(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("Error: ") && err.contains(flag) && err.contains('['),
            "{err}"
        );
    }
    let out = bottlegym(&[
        "episode",
        "pih",
        "--x",
        "0",
        "--phi-deg",
        "0",
        "--config",
        "/nonexistent.toml",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent.toml"));
}

/// `args` followed by `extra`, as JSON.
fn episode_json(args: &[&str], extra: &[&str]) -> serde_json::Value {
    json_of(&[args, extra].concat())
}

/// A Pick-Up episode that lifts the bottle without noise.
const PICK_UP: [&str; 9] = [
    "episode",
    "pick-up",
    "--h",
    "0.0025",
    "--x",
    "-0.036",
    "--phi-deg",
    "-5",
    "--json",
];

/// A Peg-in-Hole episode near the paper's optimum.
const PIH: [&str; 7] = ["episode", "pih", "--x", "0.0035", "--phi-deg", "5", "--json"];

#[test]
fn a_fixed_perception_error_is_applied_as_given() {
    let none = episode_json(&PIH, &["--seed", "3", "--noise", "none"]);
    let zero = episode_json(
        &PIH,
        &["--seed", "3", "--noise", "fixed", "--hole-error", "0,0,0,0,0,0"],
    );
    assert_eq!(zero, none, "a zero fixed error is exact perception");
    assert_eq!(
        episode_json(&PIH, &["--seed", "3", "--noise", "fixed"]),
        none,
        "no error flag: zero"
    );
    // 10 mm along the hole's x axis: four times the clearance, so the outcome changes.
    let off = episode_json(
        &PIH,
        &["--seed", "3", "--noise", "fixed", "--hole-error", "0.01,0,0,0,0,0"],
    );
    // Poses are [x, y, z, rx, ry, rz] (m, rad), as in the Python info.
    let (p, t) = (&off["perceived_hole"], &off["true_hole"]);
    let d: f64 = (0..3)
        .map(|i| p[i].as_f64().unwrap() - t[i].as_f64().unwrap())
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt();
    assert!((d - 0.01).abs() < 1e-9, "perceived hole {d} m from the true one");
    for field in ["max_force_n", "bottle_lateral_m", "crate_displacement_m"] {
        assert_ne!(off[field], none[field], "{field}");
    }
    // Pick-Up takes a gripper and a bottle error.
    let zeros = "0,0,0,0,0,0";
    let fixed = episode_json(
        &PICK_UP,
        &["--noise", "fixed", "--gripper-error", zeros, "--bottle-error", zeros],
    );
    assert_eq!(fixed, episode_json(&PICK_UP, &["--noise", "none"]));
}

#[test]
fn bad_fixed_errors_name_the_flag() {
    let base = ["episode", "pih", "--x", "0", "--phi-deg", "0"];
    for (extra, expected) in [
        (
            vec!["--hole-error", "0.01,0,0,0,0,0"],
            "--hole-error needs --noise fixed",
        ),
        (
            vec!["--noise", "paper", "--bottle-error", "0,0,0,0,0,0"],
            "--bottle-error needs --noise fixed",
        ),
        (
            vec!["--noise", "fixed", "--hole-error", "0,0,0"],
            "--hole-error takes 6",
        ),
        (
            vec!["--noise", "fixed", "--hole-error", "0,0,x,0,0,0"],
            "--hole-error: 'x' is not a number",
        ),
        (
            vec!["--noise", "fixed", "--hole-error", "0,0,0,90,0,0"],
            "--hole-error component 4",
        ),
    ] {
        let mut args = base.to_vec();
        args.extend_from_slice(&extra);
        let out = bottlegym(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("Error: ") && err.contains(expected), "{args:?}: {err}");
    }
    let out = bottlegym(&[&PICK_UP[..], &["--gripper-error", "0,0,0,0,0,0"]].concat());
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gripper-error needs --noise fixed"));
}

#[test]
fn presets_are_chosen_by_name_and_a_config_file_overrides_them() {
    let paper = episode_json(&PIH, &["--seed", "1"]);
    assert_eq!(
        episode_json(&PIH, &["--seed", "1", "--preset", "paper"]),
        paper,
        "paper is the default"
    );
    for preset in ["v0", "robot"] {
        assert_eq!(
            episode_json(&PIH, &["--seed", "1", "--preset", preset])["task"],
            "peg_in_hole"
        );
    }
    let toml = std::env::temp_dir().join(format!("bottlegym-cli-preset-{}.toml", std::process::id()));
    std::fs::write(&toml, "[noise]\nmodel = 'none'\n").unwrap();
    let from_file = episode_json(
        &PIH,
        &["--preset", "v0", "--noise", "none", "--config", toml.to_str().unwrap()],
    );
    assert_eq!(from_file, episode_json(&PIH, &["--preset", "v0", "--noise", "none"]));
    let _ = std::fs::remove_file(&toml);
    let out = bottlegym(&[&PICK_UP[..], &["--preset", "v2"]].concat());
    assert_ne!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--preset") && err.contains("v0") && err.contains("robot"),
        "{err}"
    );
}

#[test]
fn the_paper_preset_stops_at_150_newtons_and_v0_does_not() {
    // 6 mm off along the hole's x, at the paper's optimum: the heel lands on a divider.
    let args = |preset: &'static str| {
        vec![
            "episode",
            "pih",
            "--x",
            "0.0035",
            "--phi-deg",
            "5",
            "--preset",
            preset,
            "--noise",
            "fixed",
            "--hole-error",
            "-0.006,0,0,0,0,0",
            "--json",
        ]
    };
    let paper = json_of(&args("paper"));
    assert_eq!(paper["stopped"], true, "{paper}");
    assert_eq!(paper["success"], false);
    assert!(paper["max_force_uncapped_n"].as_f64().unwrap() > 150.0);
    let v0 = json_of(&args("v0"));
    assert_eq!(v0["stopped"], false, "{v0}");
}
