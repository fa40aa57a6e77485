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
    let a = json_of(&[
        "episode",
        "pih",
        "--x",
        "0.0035",
        "--phi-deg",
        "5",
        "--seed",
        "4",
        "--json",
    ]);
    let b = json_of(&[
        "episode",
        "pih",
        "--x",
        "0.0035",
        "--phi-deg",
        "5",
        "--seed",
        "4",
        "--json",
    ]);
    let c = json_of(&[
        "episode",
        "pih",
        "--x",
        "0.0035",
        "--phi-deg",
        "5",
        "--seed",
        "5",
        "--json",
    ]);
    assert_eq!(a, b);
    assert_ne!(a["perception"]["perceived_hole"], c["perception"]["perceived_hole"]);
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
    assert_eq!(v["failure"], "missed");
    assert_eq!(v["grasp_score"], 0.0);
    let v = json_of(&[
        "episode",
        "pick-up",
        "--h",
        "0.0025",
        "--x",
        "-0.036",
        "--phi-deg",
        "-5",
        "--noise",
        "none",
        "--json",
    ]);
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
