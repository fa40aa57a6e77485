//! What the UR5 costs and where it reaches (issue #17): episodes per second of both tasks with
//! and without the arm, side by side in one run; the QP's share of an episode with the arm; and
//! the reachable share of the paper's lattices from the default base pose, as a figure.
//!
//! * **Speed.** `--episodes` episodes per task at the paper's optimum (preset `paper`, its
//!   noise), seeds 0.., one thread, alternating the two variants episode by episode so that a
//!   load on the machine slows both alike. Pick-Up without the arm stops its simulation once a
//!   failure is settled; with the arm it always runs the whole path (the settling rules do not
//!   know the links), which is part of the arm's cost.
//! * **QP share.** The IK steps of the arm's episodes (`arm_ik_steps`, one per physics step)
//!   times the median wall time of one `DiffIk::step` measured in the same run, tracking the
//!   Peg-in-Hole's descent from its start pose (the arm's own start), over the episodes' time.
//! * **Reach.** Every set of the paper's Peg-in-Hole lattice (5 mm × 2°) and of the quick
//!   Pick-Up lattice (5 mm, 5 mm, 5°: the full one has 15,725 sets) run once without noise, with
//!   the arm: the share that the arm follows to the end (not `unreachable`), and which joint
//!   limited the others. Figure: `--out`/arm_reach.png; figures and the command also in
//!   `--out`/arm_cost.md.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin arm_cost [-- --episodes 40 --out benchmarks/results/ur5]`

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use bottlegym_agents::figures::{Heatmap, draw_panels};
use bottlegym_agents::lattice::Lattice;
use bottlegym_agents::paper::{PAPER_PIH_OPTIMUM, PAPER_PU_OPTIMUM, grids};
use bottlegym_agents::scale::Scale;
use bottlegym_benchmarks::flag_or;
use bottlegym_env::math::{Iso, Vec3};
use bottlegym_env::prelude::*;
use bottlegym_env::robot::{ArmOutcome, RobotConfig, RobotModel, best_closed_form_ik};

const UR5: &str = "[robot]\nmodel = \"ur5\"\n";

/// One episode of seed `u64`, with the arm or not (`bool`): its success and the arm's outcome.
type EpisodeFn = dyn FnMut(u64, bool) -> (bool, Option<ArmOutcome>);

/// Time and outcome of one variant's episodes.
#[derive(Default)]
struct Tally {
    seconds: f64,
    successes: u32,
    episodes: u32,
    ik_steps: u64,
    unreachable: u32,
}

impl Tally {
    fn add(&mut self, seconds: f64, success: bool, arm: Option<&ArmOutcome>) {
        self.seconds += seconds;
        self.episodes += 1;
        self.successes += u32::from(success);
        if let Some(a) = arm {
            self.ik_steps += u64::from(a.ik_steps);
            self.unreachable += u32::from(a.unreachable.is_some());
        }
    }
    fn per_s(&self) -> f64 {
        f64::from(self.episodes) / self.seconds
    }
}

/// Median wall time (µs) of one IK step tracking Peg-in-Hole's descent at the paper's speed from
/// the arm's start configuration.
fn median_ik_step_us(steps: usize) -> f64 {
    let cfg = RobotConfig {
        model: RobotModel::Ur5,
        ..RobotConfig::default()
    };
    let (arm, ik) = cfg.build().expect("default robot").expect("a UR5");
    let assets = bottlegym_env::scene::SceneAssets::build(SceneConfig::default()).expect("scene");
    let start = assets.nominal_hole_pose() * Iso::translation(0.0125, 0.0, 0.255);
    let mut q = best_closed_form_ik(&arm, &start).expect("the start is reachable");
    let dt = 1.0 / 240.0;
    let mut times = Vec::with_capacity(steps);
    for k in 1..=steps {
        // Down at 0.1 m/s and back up, 5 cm each way, turning about the hole's y axis at 20°/s.
        let phase = (k as f64 * dt * 0.1 / 0.05).rem_euclid(2.0);
        let z = if phase < 1.0 {
            -0.05 * phase
        } else {
            -0.05 * (2.0 - phase)
        };
        let turn = Vec3::new(0.0, 20f64.to_radians() * z / 0.05, 0.0);
        let target = Iso::translation(0.0, 0.0, z) * Iso::rotation(turn) * start;
        let t = Instant::now();
        let step = ik.step(&arm, &q, &target, dt);
        times.push(t.elapsed().as_secs_f64() * 1e6);
        q = match step {
            Ok(s) => s.q,
            Err(_) => q,
        };
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The episodes of `action` on `[without the arm, with it]`: `result` reads an episode's success
/// and the arm's outcome from its step info.
fn episodes_of<E: Env + 'static>(
    [mut free, mut arm]: [E; 2],
    action: Vec<f64>,
    result: fn(E::StepInfo) -> (bool, Option<ArmOutcome>),
) -> Box<EpisodeFn> {
    Box::new(move |seed, with_arm| {
        let env = if with_arm { &mut arm } else { &mut free };
        env.reset(Some(seed)).expect("reset");
        result(env.step(&action).expect("step").info)
    })
}

fn speed(episodes: u64) -> (String, f64) {
    let mut lines = Vec::new();
    let mut shares = Vec::new();
    let median_us = median_ik_step_us(4000);
    lines.push(format!(
        "Median IK step (clarabel QP, tracking the descent, this run): {median_us:.1} µs\n"
    ));
    lines.push("| task | episodes/s without the arm | with the UR5 | ratio | successes without / with | IK steps per episode | QP share of the arm's episode | unreachable |".into());
    lines.push("|---|---|---|---|---|---|---|---|".into());
    let pih_free = PegInHoleConfig::preset(Preset::Paper);
    let pih_arm = PegInHoleConfig::from_toml_str_over(UR5, Preset::Paper).expect("config");
    let pu_free = PickUpConfig::preset(Preset::Paper);
    let pu_arm = PickUpConfig::from_toml_str_over(UR5, Preset::Paper).expect("config");
    let runs: [(&str, Box<EpisodeFn>); 2] = [
        (
            "Peg-in-Hole",
            episodes_of(
                [pih_free, pih_arm].map(|c| PegInHole::new(c).expect("env")),
                PAPER_PIH_OPTIMUM.point().to_vec(),
                |i| (i.outcome.success, i.outcome.arm),
            ),
        ),
        (
            "Pick-Up",
            episodes_of(
                [pu_free, pu_arm].map(|c| PickUp::new(c).expect("env")),
                PAPER_PU_OPTIMUM.point().to_vec(),
                |i| (i.outcome.success, i.outcome.arm),
            ),
        ),
    ];
    for (name, mut run) in runs {
        let (mut free, mut arm) = (Tally::default(), Tally::default());
        for seed in 0..episodes {
            for with_arm in [seed % 2 == 0, seed % 2 == 1] {
                let t = Instant::now();
                let (success, outcome) = run(seed, with_arm);
                let s = t.elapsed().as_secs_f64();
                if with_arm { &mut arm } else { &mut free }.add(s, success, outcome.as_ref());
            }
        }
        let ik_per_ep = arm.ik_steps as f64 / f64::from(arm.episodes);
        let share = arm.ik_steps as f64 * median_us * 1e-6 / arm.seconds;
        shares.push(share);
        lines.push(format!(
            "| {name} | {:.1} | {:.1} | {:.2}× | {}/{} vs {}/{} | {ik_per_ep:.0} | {:.0} % | {} |",
            free.per_s(),
            arm.per_s(),
            free.per_s() / arm.per_s(),
            free.successes,
            free.episodes,
            arm.successes,
            arm.episodes,
            100.0 * share,
            arm.unreachable
        ));
        eprintln!("{}", lines.last().expect("a row"));
    }
    (lines.join("\n"), shares.iter().sum::<f64>() / shares.len() as f64)
}

/// The arm's verdict on every set of `lattice`: 1 when it followed the whole path, 0 when not;
/// and the limiting joints' counts.
fn reach<E: Env>(
    env: &mut E,
    lattice: &Lattice,
    arm_of: impl Fn(&E::StepInfo) -> Option<ArmOutcome>,
) -> (Vec<f64>, BTreeMap<String, u32>) {
    let mut followed = Vec::with_capacity(lattice.len());
    let mut joints = BTreeMap::new();
    for i in 0..lattice.len() {
        env.reset(Some(i as u64)).expect("reset");
        let info = env.step(&lattice.point(i)).expect("step").info;
        let a = arm_of(&info).expect("an arm");
        followed.push(f64::from(u8::from(a.unreachable.is_none())));
        if let Some(u) = a.unreachable {
            let name = u
                .limiting_joint
                .map_or("none (out of reach)".to_owned(), |l| l.to_string());
            *joints.entry(name).or_insert(0) += 1;
        }
    }
    (followed, joints)
}

fn main() {
    let episodes: u64 = flag_or("--episodes", 40);
    let out: PathBuf = flag_or("--out", PathBuf::from("benchmarks/results/ur5"));
    std::fs::create_dir_all(&out).expect("--out");
    let started = Instant::now();
    let (speed_table, _) = speed(episodes);

    let quiet = "[noise]\nmodel = \"none\"\n[robot]\nmodel = \"ur5\"\n";
    let g = grids(Scale::Full);
    let pih_lattice = Lattice::from_ranges(&g.peg_in_hole).expect("lattice");
    let mut pih =
        PegInHole::new(PegInHoleConfig::from_toml_str_over(quiet, Preset::Paper).expect("config")).expect("env");
    let (pih_reach, pih_joints) = reach(&mut pih, &pih_lattice, |i| i.outcome.arm);
    let q = grids(Scale::Quick);
    let pu_lattice = Lattice::from_ranges(&q.pick_up).expect("lattice");
    let mut pu = PickUp::new(PickUpConfig::from_toml_str_over(quiet, Preset::Paper).expect("config")).expect("env");
    let (pu_reach, pu_joints) = reach(&mut pu, &pu_lattice, |i| i.outcome.arm);

    // Peg-in-Hole: X (mm) × Φ (deg). Pick-Up: X × Φ, the share over H.
    let mm = |v: Vec<f64>| v.into_iter().map(|x| x * 1e3).collect::<Vec<_>>();
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let (pih_x, pih_phi) = (mm(pih_lattice.axis(0)), deg(pih_lattice.axis(1)));
    let (pu_h, pu_x, pu_phi) = (pu_lattice.axis(0), mm(pu_lattice.axis(1)), deg(pu_lattice.axis(2)));
    let mut pu_share = vec![0.0; pu_x.len() * pu_phi.len()];
    for (i, v) in pu_reach.iter().enumerate() {
        let idx = pu_lattice.multi_index(i);
        pu_share[idx[1] * pu_phi.len() + idx[2]] += v / pu_h.len() as f64;
    }
    let panels = [
        Heatmap::new(
            "(a) Peg-in-Hole: the UR5 follows the whole path (1) or not (0)",
            ("Xpih (mm)", &pih_x),
            ("Φpih (°)", &pih_phi),
            ("followed", &pih_reach),
        )
        .with_range(0.0, 1.0),
        Heatmap::new(
            "(b) Pick-Up: share of the Hpu values the UR5 follows",
            ("Xpu (mm)", &pu_x),
            ("Φpu (°)", &pu_phi),
            ("share followed", &pu_share),
        )
        .with_range(0.0, 1.0),
    ];
    let figure = out.join("arm_reach.png");
    draw_panels(
        &figure,
        "Where the UR5 on its default base reaches (no noise)",
        &panels,
        2,
    )
    .expect("figure");
    let share = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let base = RobotConfig::default().base;
    let md = format!(
        "# The UR5: cost and reach (issue #17)\n\n\
         Command: `cargo run --release -p bottlegym-benchmarks --bin arm_cost -- --episodes {episodes}` \
         ({:.0} s in all, one thread)\n\n## Speed, side by side in one run\n\n{speed_table}\n\n\
         ## Reach from the default base ({:?} m, rpy {:?}°), preset paper without noise\n\n\
         | lattice | sets | followed to the end | limiting joints of the others |\n|---|---|---|---|\n\
         | Peg-in-Hole, the paper's (5 mm × 2°) | {} | {:.1} % | {:?} |\n\
         | Pick-Up, quick (5 mm × 5 mm × 5°) | {} | {:.1} % | {:?} |\n\n![reach](arm_reach.png)\n",
        started.elapsed().as_secs_f64(),
        base.position_m,
        base.rpy_deg,
        pih_reach.len(),
        100.0 * share(&pih_reach),
        pih_joints,
        pu_reach.len(),
        100.0 * share(&pu_reach),
        pu_joints,
    );
    std::fs::write(out.join("arm_cost.md"), &md).expect("write");
    println!("{md}");
}
