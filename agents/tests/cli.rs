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
    let v = noiseless_episode("pih", &["--x", "0", "--phi-deg", "0"]);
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
    let v = noiseless_episode("pick-up", &["--h", "0.0025", "--x", "0", "--phi-deg", "0"]);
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
/// `episode TASK PARAMS --noise none --json`, as JSON.
fn noiseless_episode(task: &str, params: &[&str]) -> serde_json::Value {
    json_of(&[&["episode", task], params, &["--noise", "none", "--json"]].concat())
}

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
const PIH: [&str; 7] = ["episode", "peg-in-hole", "--x", "0.0035", "--phi-deg", "5", "--json"];

#[test]
fn pih_is_the_peg_in_hole_command_under_its_earlier_name() {
    let mut old = PIH;
    old[1] = "pih";
    assert_eq!(
        episode_json(&old, &["--seed", "5"]),
        episode_json(&PIH, &["--seed", "5"])
    );
}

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

#[test]
fn the_binary_refuses_ray_and_ray_flags_need_it() {
    let out = bottlegym(&[
        "reproduce",
        "--scale",
        "smoke",
        "--executor",
        "ray",
        "--out",
        "/nonexistent/x",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("python -m bottlegym reproduce --executor ray"), "{err}");
    for (flag, value) in [
        ("--address", "auto"),
        ("--chunk-size", "4"),
        ("--num-cpus", "2"),
        ("--max-retries", "1"),
    ] {
        let out = bottlegym(&["reproduce", "--scale", "smoke", flag, value, "--out", "/nonexistent/x"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{flag}: {err}");
        assert!(err.contains(&format!("{flag} needs --executor ray")), "{err}");
    }
    for (flag, value, range) in [
        ("--chunk-size", "0", "1.."),
        ("--num-cpus", "0", "(0, 1024]"),
        ("--max-retries", "101", "0..=100"),
    ] {
        let out = bottlegym(&["reproduce", "--executor", "ray", flag, value]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {err}");
        assert!(err.contains(flag) && err.contains(range), "{flag}: {err}");
    }
}

#[test]
fn the_kde_domain_is_chosen_by_name() {
    let out = bottlegym(&["reproduce", "--kde-domain", "box"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--kde-domain") && err.contains("data") && err.contains("lattice"),
        "{err}"
    );
}

mod ray_plan {
    use bottlegym_agents::cli::{Host, main_from, ray_plan};
    use bottlegym_agents::reproduce::{ReproduceOptions, sweeps};
    use bottlegym_agents::scale::Scale;
    use bottlegym_env::rng::derive_seed;
    use bottlegym_env::{PegInHoleConfig, PickUpConfig, Preset};

    #[test]
    fn is_the_reproductions_own_sweeps() {
        let dir = std::env::temp_dir().join(format!("bottlegym-plan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cfg = dir.join("pih.toml");
        std::fs::write(&cfg, "[reward]\nforce_cap_n = 120.0\n").unwrap();
        let out = dir.join("out");
        let (out_s, cfg_s) = (out.to_str().unwrap(), cfg.to_str().unwrap());
        let args = [
            "bottlegym",
            "reproduce",
            "--scale",
            "smoke",
            "--seed",
            "7",
            "--preset",
            "robot",
            "--out",
            out_s,
            "--peg-in-hole-config",
            cfg_s,
            "--executor",
            "ray",
            "--address",
            "auto",
            "--chunk-size",
            "5",
            "--quiet",
        ];
        let plan = ray_plan(args).unwrap().expect("a Ray plan");
        assert_eq!(plan.address.as_deref(), Some("auto"));
        assert_eq!(
            (plan.chunk_size, plan.num_cpus, plan.max_retries),
            (Some(5), None, None)
        );
        assert!(!plan.progress);
        let opts = ReproduceOptions {
            scale: Scale::Smoke,
            out: out.clone(),
            threads: 0,
            seed: 7,
            progress: false,
            preset: Preset::Robot,
            pick_up: PickUpConfig::preset(Preset::Robot),
            peg_in_hole: PegInHoleConfig::preset(Preset::Robot),
            kde_domain: Default::default(),
        };
        let expected = sweeps(&opts);
        assert_eq!(plan.sweeps.len(), 2);
        for (planned, want) in plan.sweeps.iter().zip(&expected) {
            assert_eq!(&planned.sweep, want);
            assert_eq!(planned.preset, "robot");
            assert_eq!(planned.sweep.grid, "smoke");
        }
        // The seeding rule, written out: sweep k of a run seeded s is seeded derive_seed(s, k).
        assert_eq!(plan.sweeps[0].sweep.base_seed, derive_seed(7, 1));
        assert_eq!(plan.sweeps[1].sweep.base_seed, derive_seed(7, 2));
        assert_eq!(plan.sweeps[0].sweep.results_path, out.join("pick_up_sweep.csv"));
        assert_eq!(plan.sweeps[1].sweep.results_path, out.join("peg_in_hole_sweep.csv"));
        assert_eq!(plan.sweeps[0].config_toml, "");
        assert_eq!(plan.sweeps[1].config_toml, "[reward]\nforce_cap_n = 120.0\n");

        // No plan without Ray, nor for another command or a command line that does not parse.
        assert_eq!(ray_plan(["bottlegym", "reproduce", "--scale", "smoke"]).unwrap(), None);
        assert_eq!(ray_plan(["bottlegym", "demo"]).unwrap(), None);
        assert_eq!(ray_plan(["bottlegym", "reproduce", "--scale", "huge"]).unwrap(), None);
        // A configuration file that cannot be read is an error naming it.
        let err = ray_plan([
            "bottlegym",
            "reproduce",
            "--executor",
            "ray",
            "--pick-up-config",
            "/no/such.toml",
        ])
        .unwrap_err();
        assert!(err.contains("/no/such.toml"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn main_from_returns_the_exit_code_instead_of_exiting() {
        assert_eq!(main_from(["bottlegym", "--version"], Host::Python), 0);
        assert_eq!(
            main_from(["bottlegym", "reproduce", "--scale", "huge"], Host::Python),
            2
        );
        assert_eq!(
            main_from(
                ["bottlegym", "episode", "pih", "--x", "1", "--phi-deg", "0"],
                Host::Binary
            ),
            1
        );
    }
}

/// A deposit that holds the bottle after its Pick-Up (seed 0, the paper preset).
const DEPOSIT: [&str; 14] = [
    "episode",
    "deposit",
    "--h",
    "0",
    "--x-pu",
    "-0.045",
    "--phi-pu-deg",
    "17",
    "--x-pih",
    "-0.0115",
    "--phi-pih-deg",
    "31.2",
    "--json",
    "--seed=0",
];

#[test]
fn a_deposit_prints_both_steps_and_carries_the_bottle_between_them() {
    let v = json_of(&DEPOSIT);
    assert_eq!(v["task"], "deposit");
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2, "{v}");
    assert_eq!(steps[0]["stage"], "pick_up");
    assert_eq!(steps[0]["success"], true);
    assert_eq!(steps[0]["terminated"], false);
    assert_eq!(steps[1]["stage"], "peg_in_hole");
    assert_eq!(steps[1]["terminated"], true);
    // The insertion's truth is where the carry left the bottle.
    assert_eq!(
        steps[1]["true_bottle_in_gripper"],
        steps[0]["carried_bottle_in_gripper"]
    );
    assert_eq!(v["deposit_success"], steps[1]["success"]);
    assert_eq!(json_of(&DEPOSIT), v);
    // A Pick-Up that misses ends the deposit at its first step.
    let mut missed = DEPOSIT;
    missed[5] = "0";
    let v = json_of(&missed);
    assert_eq!(v["steps"].as_array().unwrap().len(), 1);
    assert_eq!(v["deposit_success"], false);
}

#[test]
fn a_deposit_names_its_bad_flags_and_refuses_a_scene_without_the_fork() {
    let mut bad = DEPOSIT;
    bad[11] = "50";
    let out = bottlegym(&bad);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--phi-pih-deg = 50") && err.contains("[-45, 45]"), "{err}");
    let out = bottlegym(&[&DEPOSIT[..], &["--preset", "v0"]].concat());
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("peg_in_hole.scene.grasp.model"), "{err}");
}

/// `--noise` sets both actions' model: with `servo` both steps report their loop, with `none`
/// neither perceives an error; without it the preset's (`paper`) or `--config`'s model stands.
#[test]
fn a_deposits_noise_flag_reaches_both_actions() {
    let servo = json_of(&[&DEPOSIT[..], &["--noise", "servo"]].concat());
    let steps = servo["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2, "{servo}");
    assert!(
        steps.iter().all(|s| s["servo_iterations"].as_u64().unwrap() >= 1),
        "{servo}"
    );
    let none = json_of(&[&DEPOSIT[..], &["--noise", "none"]].concat());
    let first = &none["steps"][0];
    assert_eq!(first["perceived_bottle"], first["true_bottle"]);
    assert_eq!(
        json_of(&[&DEPOSIT[..], &["--noise", "paper"]].concat()),
        json_of(&DEPOSIT)
    );
    // Without `--noise`, a model set per action in `--config` stands.
    let toml = std::env::temp_dir().join(format!("bottlegym-cli-deposit-{}.toml", std::process::id()));
    std::fs::write(&toml, "[pick_up.noise]\nmodel = 'none'\n").unwrap();
    let configured = json_of(&[&DEPOSIT[..], &["--config", toml.to_str().unwrap()]].concat());
    std::fs::remove_file(&toml).unwrap();
    let first = &configured["steps"][0];
    assert_eq!(first["perceived_bottle"], first["true_bottle"], "{configured}");
}
