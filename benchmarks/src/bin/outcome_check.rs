//! Per-episode outcomes of both tasks over random parameter sets with the paper's noise, to check
//! that a speed optimisation leaves the physics' verdicts alone.
//!
//! ```text
//! outcome_check dump FILE [SETS] [--full] [--config TOML]  # one line per episode (default 2,000 sets per task)
//! outcome_check compare OLD NEW                             # count the episodes whose outcome changed
//! ```
//!
//! Dump with the code before a change, dump again after it, compare. `--full` turns Pick-Up's
//! `early_stop` off, so that `dump A --full; dump B; compare A B` checks that
//! deciding episodes early gives the outcomes of the whole paths. Parameter sets and episode
//! seeds are drawn from fixed seeds, so two dumps of the same code are identical byte for byte.
//! `--config` applies a TOML file over both tasks' default configurations, so it may hold only
//! what both have, the `[scene.*]` tables: e.g. a `[scene.physics]` table with another `dt_s` and
//! `substeps`, to compare solver settings.
//! `compare` exits with status 1 when a success or failure cause changed.

use std::collections::BTreeMap;
use std::io::{BufRead, BufWriter, Write};
use std::process::ExitCode;

use bottlegym_benchmarks::take_switch;
use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, PegInHole, PegInHoleConfig, PickUp, PickUpConfig};

/// A uniform draw in `[lo, hi)` from a seed (the top 53 bits of a splitmix64 output).
fn uniform(seed: u64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
}

/// Parameter set `i` of `task` (0 Pick-Up, 1 Peg-in-Hole), uniform in the action space.
fn params(task: u64, i: u64, low: &[f64], high: &[f64]) -> Vec<f64> {
    (0..low.len())
        .map(|a| uniform(derive_seed(1000 + task, i * 8 + a as u64), low[a], high[a]))
        .collect()
}

fn finite(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// One episode's outcome as the sweeps use it: the verdict and the figures the KDEs weigh.
#[derive(Debug, Clone, PartialEq)]
struct Record {
    success: bool,
    failure: String,
    /// Pick-Up's grasp score, Peg-in-Hole's capped peak force.
    figure: f64,
    /// Peg-in-Hole's crate displacement, Pick-Up's bottle displacement (0 if not finite).
    displacement: f64,
    steps: u32,
}

impl Record {
    fn line(&self, task: &str, i: u64, p: &[f64]) -> String {
        let p: Vec<String> = p.iter().map(|v| format!("{v:.6}")).collect();
        format!(
            "{task}\t{i}\t{}\t{}\t{}\t{:e}\t{:e}\t{}",
            p.join(","),
            self.success,
            self.failure,
            self.figure,
            self.displacement,
            self.steps
        )
    }

    fn parse(line: &str) -> Option<(String, Self)> {
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() != 8 {
            return None;
        }
        Some((
            format!("{}\t{}", f[0], f[1]),
            Self {
                success: f[3].parse().ok()?,
                failure: f[4].to_string(),
                figure: f[5].parse().ok()?,
                displacement: f[6].parse().ok()?,
                steps: f[7].parse().ok()?,
            },
        ))
    }
}

/// Runs `sets` episodes of `env` (task number `task`), each at its parameter set and seed, and
/// writes their records; returns the seconds taken.
fn run_task<E: Env>(
    env: &mut E,
    task: u64,
    name: &str,
    sets: u64,
    out: &mut impl Write,
    record: impl Fn(&E::StepInfo) -> Record,
) -> Result<f64, String> {
    let (lo, hi) = (env.action_space().low.clone(), env.action_space().high.clone());
    let start = std::time::Instant::now();
    for i in 0..sets {
        let p = params(task, i, &lo, &hi);
        env.reset(Some(derive_seed(7 + task, i))).map_err(|e| e.to_string())?;
        let r = record(&env.step(&p).map_err(|e| e.to_string())?.info);
        writeln!(out, "{}", r.line(name, i, &p)).map_err(|e| e.to_string())?;
    }
    Ok(start.elapsed().as_secs_f64())
}

/// `overrides`: TOML applied over both tasks' defaults (e.g. a `[scene.physics]` table); `full`
/// wins over an `early_stop` in it.
fn dump(path: &str, sets: u64, full: bool, overrides: Option<&str>) -> Result<(), String> {
    // Both configurations are checked before the file is created and the first episode run.
    let (pick_up_config, pih_config) = match overrides {
        Some(text) => (
            PickUpConfig::from_toml_str(text).map_err(|e| format!("--config, as a Pick-Up configuration: {e}"))?,
            PegInHoleConfig::from_toml_str(text)
                .map_err(|e| format!("--config, as a Peg-in-Hole configuration: {e}"))?,
        ),
        None => (PickUpConfig::default(), PegInHoleConfig::default()),
    };
    let mut pick_up = PickUp::new(PickUpConfig {
        early_stop: !full,
        ..pick_up_config
    })
    .map_err(|e| e.to_string())?;
    let mut pih = PegInHole::new(pih_config).map_err(|e| e.to_string())?;
    let file = std::fs::File::create(path).map_err(|e| format!("{path}: {e}"))?;
    let mut out = BufWriter::new(file);
    let pu_secs = run_task(&mut pick_up, 0, "pick_up", sets, &mut out, |info| Record {
        success: info.outcome.success,
        failure: info.outcome.failure.as_str().to_string(),
        figure: info.outcome.grasp_score,
        displacement: finite(info.outcome.bottle_displacement_m),
        steps: info.outcome.steps,
    })?;
    let pih_secs = run_task(&mut pih, 1, "peg_in_hole", sets, &mut out, |info| Record {
        success: info.outcome.success,
        failure: if info.outcome.diverged { "diverged" } else { "-" }.to_string(),
        figure: info.outcome.max_force_n,
        displacement: finite(info.outcome.crate_displacement_m),
        steps: info.outcome.steps,
    })?;
    out.flush().map_err(|e| e.to_string())?;
    println!("{sets} Pick-Up episodes in {pu_secs:.1} s, {sets} Peg-in-Hole episodes in {pih_secs:.1} s");
    Ok(())
}

fn read(path: &str) -> Result<BTreeMap<String, Record>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    std::io::BufReader::new(file)
        .lines()
        .map(|l| {
            let l = l.map_err(|e| e.to_string())?;
            Record::parse(&l).ok_or_else(|| format!("{path}: bad line {l:?}"))
        })
        .collect()
}

/// Differences of one task between two dumps.
#[derive(Default)]
struct Diff {
    episodes: u64,
    success_changed: u64,
    failure_changed: u64,
    figure_changed: u64,
    max_figure_delta: f64,
    max_displacement_delta: f64,
    old_steps: u64,
    new_steps: u64,
}

fn compare(old: &str, new: &str) -> Result<bool, String> {
    let (a, b) = (read(old)?, read(new)?);
    if a.len() != b.len() || a.keys().ne(b.keys()) {
        return Err("the two dumps hold different episodes".into());
    }
    let mut diffs = BTreeMap::<String, Diff>::new();
    for (key, ra) in &a {
        let rb = &b[key];
        let task = key.split('\t').next().unwrap_or_default().to_string();
        let d = diffs.entry(task).or_default();
        d.episodes += 1;
        d.success_changed += u64::from(ra.success != rb.success);
        d.failure_changed += u64::from(ra.failure != rb.failure);
        let delta = (ra.figure - rb.figure).abs();
        d.figure_changed += u64::from(ra.figure.to_bits() != rb.figure.to_bits());
        d.max_figure_delta = d.max_figure_delta.max(delta);
        d.max_displacement_delta = d.max_displacement_delta.max((ra.displacement - rb.displacement).abs());
        d.old_steps += u64::from(ra.steps);
        d.new_steps += u64::from(rb.steps);
    }
    let mut same = true;
    for (task, d) in &diffs {
        println!(
            "{task}: {} episodes, success changed in {}, failure cause in {}, figure (grasp score / \
             peak force) in {} (largest change {:.3e}), displacement (bottle / crate) by at most {:.3e} m; \
             steps simulated {} -> {} ({:.0} %)",
            d.episodes,
            d.success_changed,
            d.failure_changed,
            d.figure_changed,
            d.max_figure_delta,
            d.max_displacement_delta,
            d.old_steps,
            d.new_steps,
            100.0 * d.new_steps as f64 / d.old_steps.max(1) as f64
        );
        same &= d.success_changed == 0 && d.failure_changed == 0;
    }
    Ok(same)
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let full = take_switch(&mut args, "--full");
    let result = bottlegym_benchmarks::take_config_arg(&mut args).and_then(|overrides| {
        match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
            ["dump", path] => dump(path, 2000, full, overrides.as_deref()).map(|_| true),
            ["dump", path, sets] => match sets.parse() {
                Ok(n) => dump(path, n, full, overrides.as_deref()).map(|_| true),
                Err(_) => Err(format!("SETS = {sets:?} is not a count")),
            },
            ["compare", old, new] => compare(old, new),
            _ => Err(
                "usage: outcome_check dump FILE [SETS] [--full] [--config TOML] | outcome_check compare OLD NEW".into(),
            ),
        }
    });
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("Error: {e}");
            ExitCode::FAILURE
        }
    }
}
