//! The `bottlegym` command line: run single episodes and the paper's experiments.

use std::path::PathBuf;
use std::process::ExitCode;

use bottlegym_agents::cli_table::{demo_table, episode_report};
use bottlegym_agents::reproduce::{ReproduceOptions, reproduce};
use bottlegym_agents::scale::Scale;
use bottlegym_agents::video;
use bottlegym_env::noise::{MAX_FIXED_POSITION_M, MAX_FIXED_ROTATION_DEG};
use bottlegym_env::peg_in_hole::{PHI_PIH_RANGE_RAD, X_PIH_RANGE_M};
use bottlegym_env::render::{CameraKind, RenderConfig, Scene};
use bottlegym_env::{Env, FrameNoise, NoiseModel, PegInHole, PegInHoleConfig, PickUp, PickUpConfig, Preset};
use clap::builder::TypedValueParser;
use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(
    name = "bottlegym",
    version,
    about = "Deposit-bottle Pick-Up and Peg-in-Hole on rapier physics"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one episode of an action and print its outcome.
    Episode {
        #[command(subcommand)]
        task: EpisodeTask,
    },
    /// Reproduce the paper: both sweeps, both KDEs, the robot's parameter sets, figures and reports.
    Reproduce {
        /// `quick` (coarser Pick-Up lattice, 3 repetitions: about a minute), `full` (the paper's
        /// lattices and repetitions) or `smoke` (a check that everything runs).
        #[arg(long, value_enum, default_value_t = ScaleArg::Quick)]
        scale: ScaleArg,
        /// Output directory for the sweep CSVs, figures, report.md and report.json. A sweep killed
        /// part-way resumes when started again with the same arguments.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        /// Worker threads (0: one per core). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Base seed of every episode.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The base configuration that `--pick-up-config` and `--peg-in-hole-config` override: `paper` (the paper's simulation),
        /// `robot` (the real robot's trials) or `v0` (the original scene).
        #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
        preset: Preset,
        /// TOML file overriding parts of the Pick-Up configuration.
        #[arg(long)]
        pick_up_config: Option<PathBuf>,
        /// TOML file overriding parts of the Peg-in-Hole configuration.
        #[arg(long)]
        peg_in_hole_config: Option<PathBuf>,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Run the Peg-in-Hole action over a handful of parameter sets and print a table of outcomes.
    Demo {
        /// Episodes (noise draws) per parameter set.
        #[arg(long, default_value_t = 10)]
        repetitions: u64,
        /// Base seed of the noise draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The base configuration that `--config` overrides: `paper` (the paper's simulation),
        /// `robot` (the real robot's trials) or `v0` (the original scene).
        #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
        preset: Preset,
        #[command(flatten)]
        noise: PegInHoleNoiseArgs,
        /// A TOML file overriding parts of the Peg-in-Hole configuration.
        #[arg(long)]
        config: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum EpisodeTask {
    /// Peg-in-Hole: insert the held bottle into a crate cell (paper §3.2).
    Pih {
        /// Xpih: height of the bottle's bottom centre above the hole plane after the first motion, in m, in [-0.03, 0.03].
        #[arg(long, allow_negative_numbers = true)]
        x: f64,
        /// Φpih: initial tilt of the bottle about the hole's y axis, in degrees, in [-45, 45].
        #[arg(long, allow_negative_numbers = true)]
        phi_deg: f64,
        /// Seed of the episode's noise draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The base configuration that `--config` overrides: `paper` (the paper's simulation),
        /// `robot` (the real robot's trials) or `v0` (the original scene).
        #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
        preset: Preset,
        #[command(flatten)]
        noise: PegInHoleNoiseArgs,
        /// A TOML file overriding parts of the Peg-in-Hole configuration.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The arm that executes the path: `none` (the TCP moves freely) or `ur5` (the paper's
        /// UR5 through differential IK; the `[robot]` table of `--config` sets its base and limits).
        #[arg(long, value_enum)]
        robot: Option<RobotArg>,
        #[command(flatten)]
        video: VideoArgs,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Pick-Up: lift a standing bottle by its neck with the fork (paper §3.2).
    PickUp {
        /// Hpu: height of the TCP above the neck plane, in m, in [-0.02, 0.02].
        #[arg(long, allow_negative_numbers = true)]
        h: f64,
        /// Xpu: motion of the TCP towards the bottle along its x axis, in m, in [-0.06, 0].
        #[arg(long, allow_negative_numbers = true)]
        x: f64,
        /// Φpu: pitch of the gripper during the lift, in degrees, in [-45, 45] (> 0 lowers the tips).
        #[arg(long, allow_negative_numbers = true)]
        phi_deg: f64,
        /// Seed of the episode's noise draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The base configuration that `--config` overrides: `paper` (the paper's simulation),
        /// `robot` (the real robot's trials) or `v0` (the original scene).
        #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
        preset: Preset,
        #[command(flatten)]
        noise: PickUpNoiseArgs,
        /// A TOML file overriding parts of the Pick-Up configuration.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The arm that executes the path: `none` (the TCP moves freely) or `ur5` (the paper's
        /// UR5 through differential IK; the `[robot]` table of `--config` sets its base and limits).
        #[arg(long, value_enum)]
        robot: Option<RobotArg>,
        #[command(flatten)]
        video: VideoArgs,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Writing the episode as a video.
#[derive(Args)]
struct VideoArgs {
    /// Write the episode as a video from `--camera`, the contact force drawn as a yellow line and
    /// bar: `.mp4` (needs ffmpeg: on PATH or in IMAGEIO_FFMPEG_EXE; without one, a `.gif` is
    /// written beside it) or `.gif`.
    #[arg(long, value_name = "PATH")]
    video: Option<PathBuf>,
    /// The camera of `--video`: `side` (orbiting the hole or the bottle) or `wrist` (on the
    /// gripper).
    #[arg(long, value_enum, default_value_t = CameraArg::Side)]
    camera: CameraArg,
    /// Frames per simulated second of `--video`, in (0, 240] (rounded to whole physics steps).
    #[arg(long, default_value_t = 30.0)]
    video_fps: f64,
}

/// The camera, as typed on the command line (`bottlegym_env::render::CameraKind`).
#[derive(Clone, Copy, ValueEnum)]
enum CameraArg {
    /// Orbits the task's focus.
    Side,
    /// Rides on the gripper.
    Wrist,
}

impl VideoArgs {
    /// Starts recording `env`'s episode when a video is asked for; returns the frame rate
    /// recorded (a whole number of physics steps per frame).
    fn prepare(&self, env: &mut dyn Scene) -> Result<Option<f64>, String> {
        let Some(path) = &self.video else {
            return Ok(None);
        };
        video::check_path(path).map_err(|e| e.to_string())?;
        env.set_frame_rate(Some(self.video_fps))
            .map_err(|e| format!("--video-fps: {e}"))
    }

    /// Writes the episode recorded at `fps`, and says where to stderr (stdout stays the report).
    fn write(&self, env: &dyn Scene, fps: Option<f64>) -> Result<(), String> {
        let (Some(path), Some(fps)) = (&self.video, fps) else {
            return Ok(());
        };
        let config = RenderConfig {
            camera: match self.camera {
                CameraArg::Side => CameraKind::Side,
                CameraArg::Wrist => CameraKind::Wrist,
            },
            fps,
            ..RenderConfig::default()
        };
        let frames = video::episode_frames(env, config).map_err(|e| e.to_string())?;
        let written = video::write_video(path, &frames, fps).map_err(|e| e.to_string())?;
        eprintln!("video: {} ({} frames at {fps:.1} fps)", written.display(), frames.len());
        Ok(())
    }
}

/// The arm, as typed on the command line (`bottlegym_env::robot::RobotModel`).
#[derive(Clone, Copy, ValueEnum)]
enum RobotArg {
    /// No arm: the TCP moves freely along the path.
    None,
    /// The paper's UR5.
    Ur5,
}

impl From<RobotArg> for bottlegym_env::robot::RobotModel {
    fn from(r: RobotArg) -> Self {
        match r {
            RobotArg::None => Self::None,
            RobotArg::Ur5 => Self::Ur5,
        }
    }
}

/// Scale of a reproduction, as typed on the command line.
#[derive(Clone, Copy, ValueEnum)]
enum ScaleArg {
    /// Coarser Pick-Up lattice, 3 repetitions per set.
    Quick,
    /// The paper's lattices and repetitions.
    Full,
    /// A very coarse lattice with one repetition: checks that the pipeline runs.
    Smoke,
}

/// The names of the presets, for `--preset`, with their help listed.
fn preset_parser() -> impl TypedValueParser<Value = Preset> {
    clap::builder::PossibleValuesParser::new(Preset::NAMES).map(|name| name.parse().expect("a listed preset name"))
}

/// Perception noise model, as typed on the command line.
#[derive(Clone, Copy, ValueEnum)]
enum Noise {
    /// One random axis per frame (paper §3.3).
    Paper,
    /// Gaussian along all three axes.
    Isotropic,
    /// Exact perception.
    None,
    /// The same error in every episode, given with the `--*-error` flags (zero without them).
    Fixed,
}

impl From<Noise> for NoiseModel {
    fn from(n: Noise) -> Self {
        match n {
            Noise::Paper => NoiseModel::Paper,
            Noise::Isotropic => NoiseModel::Isotropic,
            Noise::None => NoiseModel::None,
            Noise::Fixed => NoiseModel::Fixed,
        }
    }
}

/// The perception noise of a Peg-in-Hole run.
#[derive(Args)]
struct PegInHoleNoiseArgs {
    /// Perception noise model.
    #[arg(long, value_enum, default_value_t = Noise::Paper)]
    noise: Noise,
    /// With `--noise fixed`: the error of the perceived hole frame, X,Y,Z,RX,RY,RZ: an offset in m
    /// and a rotation vector in degrees, both in the hole frame's own axes.
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    hole_error: Option<String>,
    /// With `--noise fixed`: the error of the perceived bottle-in-gripper frame (m, degrees).
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    bottle_error: Option<String>,
}

impl PegInHoleNoiseArgs {
    /// Sets the noise model and the fixed errors of `cfg`.
    fn apply(&self, cfg: &mut PegInHoleConfig) -> Result<(), String> {
        let n = &mut cfg.noise;
        n.model = self.noise.into();
        set_fixed_errors(
            self.noise,
            [
                ("--hole-error", &self.hole_error, &mut n.hole),
                ("--bottle-error", &self.bottle_error, &mut n.bottle),
            ],
        )
    }
}

/// The perception noise of a Pick-Up run.
#[derive(Args)]
struct PickUpNoiseArgs {
    /// Perception noise model.
    #[arg(long, value_enum, default_value_t = Noise::Paper)]
    noise: Noise,
    /// With `--noise fixed`: the error of the gripper's TCP (the true TCP is the commanded one
    /// moved by it), X,Y,Z,RX,RY,RZ in m and degrees, in the TCP frame's own axes.
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    gripper_error: Option<String>,
    /// With `--noise fixed`: the error of the perceived bottle frame (m, degrees).
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    bottle_error: Option<String>,
}

impl PickUpNoiseArgs {
    /// Sets the noise model and the fixed errors of `cfg`.
    fn apply(&self, cfg: &mut PickUpConfig) -> Result<(), String> {
        let n = &mut cfg.noise;
        n.model = self.noise.into();
        set_fixed_errors(
            self.noise,
            [
                ("--gripper-error", &self.gripper_error, &mut n.gripper),
                ("--bottle-error", &self.bottle_error, &mut n.bottle),
            ],
        )
    }
}

/// The value of a `--*-error` flag.
const FIXED_ERROR: &str = "X,Y,Z,RX,RY,RZ";

/// Sets the fixed error of each frame whose flag was given (`(flag, text, frame)`).
fn set_fixed_errors(noise: Noise, frames: [(&str, &Option<String>, &mut FrameNoise); 2]) -> Result<(), String> {
    for (flag, text, frame) in frames {
        set_fixed_error(flag, text.as_deref(), noise, frame)?;
    }
    Ok(())
}

/// Sets `frame`'s fixed error from the text of `flag`, if given; only `--noise fixed` uses it.
fn set_fixed_error(flag: &str, text: Option<&str>, noise: Noise, frame: &mut FrameNoise) -> Result<(), String> {
    let Some(text) = text else { return Ok(()) };
    if !matches!(noise, Noise::Fixed) {
        return Err(format!(
            "{flag} needs --noise fixed: only the fixed noise model uses a given error"
        ));
    }
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 6 {
        return Err(format!(
            "{flag} takes 6 comma-separated numbers X,Y,Z,RX,RY,RZ (m and degrees), got {} in '{text}'",
            parts.len()
        ));
    }
    for (i, part) in parts.iter().enumerate() {
        let value: f64 = part
            .parse()
            .map_err(|_| format!("{flag}: '{part}' is not a number (X,Y,Z,RX,RY,RZ in m and degrees)"))?;
        let (max, unit) = if i < 3 {
            (MAX_FIXED_POSITION_M, "m")
        } else {
            (MAX_FIXED_ROTATION_DEG, "°")
        };
        check_flag(&format!("{flag} component {}", i + 1), value, [-max, max], unit)?;
        frame.fixed_error[i] = value;
    }
    Ok(())
}

/// The configuration of `preset` with the (partial) TOML file at `path` merged over it (`parse`
/// is `from_toml_str_over`); the preset's own without a file.
fn read_config<T>(
    path: Option<&PathBuf>,
    preset: Preset,
    parse: impl Fn(&str, Preset) -> bottlegym_env::Result<T>,
) -> Result<T, String> {
    let Some(p) = path else {
        return parse("", preset).map_err(|e| e.to_string());
    };
    let text = std::fs::read_to_string(p).map_err(|e| format!("cannot read configuration '{}': {e}", p.display()))?;
    parse(&text, preset).map_err(|e| format!("in '{}': {e}", p.display()))
}

fn load_config(path: Option<&PathBuf>, preset: Preset, noise: &PegInHoleNoiseArgs) -> Result<PegInHoleConfig, String> {
    let mut cfg = read_config(path, preset, PegInHoleConfig::from_toml_str_over)?;
    noise.apply(&mut cfg)?;
    Ok(cfg)
}

fn load_pick_up_config(
    path: Option<&PathBuf>,
    preset: Preset,
    noise: &PickUpNoiseArgs,
) -> Result<PickUpConfig, String> {
    let mut cfg = read_config(path, preset, PickUpConfig::from_toml_str_over)?;
    noise.apply(&mut cfg)?;
    Ok(cfg)
}

fn check_flag(flag: &str, value: f64, [lo, hi]: [f64; 2], unit: &str) -> Result<(), String> {
    if value.is_finite() && value >= lo - 1e-9 && value <= hi + 1e-9 {
        Ok(())
    } else {
        Err(format!(
            "{flag} = {value} is outside the accepted range [{lo}, {hi}] {unit}"
        ))
    }
}

fn run(cli: Cli) -> Result<(), String> {
    if let Some(msg) = bottlegym_env::cpu::missing_features() {
        return Err(msg);
    }
    match cli.command {
        Command::Episode {
            task:
                EpisodeTask::Pih {
                    x,
                    phi_deg,
                    seed,
                    preset,
                    noise,
                    config,
                    robot,
                    video: video_args,
                    json,
                },
        } => {
            let mut cfg = load_config(config.as_ref(), preset, &noise)?;
            if let Some(r) = robot {
                cfg.robot.model = r.into();
            }
            let mut env = PegInHole::new(cfg).map_err(|e| e.to_string())?;
            let video_fps = video_args.prepare(&mut env)?;
            env.reset(Some(seed)).map_err(|e| e.to_string())?;
            // Check in the units the user typed, and name their flags.
            check_flag("--x", x, X_PIH_RANGE_M, "m")?;
            check_flag("--phi-deg", phi_deg, PHI_PIH_RANGE_RAD.map(f64::to_degrees), "°")?;
            let step = env.step(&[x, phi_deg.to_radians()]).map_err(|e| e.to_string())?;
            if json {
                println!(
                    "{}",
                    episode_report::peg_in_hole_json(&step).map_err(|e| e.to_string())?
                );
            } else {
                print!("{}", episode_report::peg_in_hole_table(&step));
            }
            video_args.write(&env, video_fps)
        }
        Command::Episode {
            task:
                EpisodeTask::PickUp {
                    h,
                    x,
                    phi_deg,
                    seed,
                    preset,
                    noise,
                    config,
                    robot,
                    video: video_args,
                    json,
                },
        } => {
            let mut cfg = load_pick_up_config(config.as_ref(), preset, &noise)?;
            if let Some(r) = robot {
                cfg.robot.model = r.into();
            }
            let b = cfg.action_bounds;
            check_flag("--h", h, b.h_pu_m, "m")?;
            check_flag("--x", x, b.x_pu_m, "m")?;
            check_flag("--phi-deg", phi_deg, b.phi_pu_deg, "°")?;
            let mut env = PickUp::new(cfg).map_err(|e| e.to_string())?;
            let video_fps = video_args.prepare(&mut env)?;
            env.reset(Some(seed)).map_err(|e| e.to_string())?;
            let step = env.step(&[h, x, phi_deg.to_radians()]).map_err(|e| e.to_string())?;
            if json {
                println!("{}", episode_report::pick_up_json(&step).map_err(|e| e.to_string())?);
            } else {
                print!("{}", episode_report::pick_up_table(&step));
            }
            video_args.write(&env, video_fps)
        }
        Command::Reproduce {
            scale,
            out,
            threads,
            seed,
            preset,
            pick_up_config,
            peg_in_hole_config,
            quiet,
        } => {
            let opts = ReproduceOptions {
                scale: match scale {
                    ScaleArg::Quick => Scale::Quick,
                    ScaleArg::Full => Scale::Full,
                    ScaleArg::Smoke => Scale::Smoke,
                },
                out: out.clone(),
                threads,
                seed,
                progress: !quiet,
                preset,
                pick_up: read_config(pick_up_config.as_ref(), preset, PickUpConfig::from_toml_str_over)?,
                peg_in_hole: read_config(peg_in_hole_config.as_ref(), preset, PegInHoleConfig::from_toml_str_over)?,
            };
            let r = reproduce(&opts).map_err(|e| e.to_string())?;
            let pu = &r.pick_up.optimum;
            let pih = &r.peg_in_hole.optimum;
            println!(
                "{} episodes in {:.1} s on {} threads",
                r.episodes, r.wall_time_s, r.threads
            );
            let (pu_paper, pih_paper) = (&r.pick_up.paper_optimum, &r.peg_in_hole.paper_optimum);
            println!(
                "Pick-Up optimum [Xpu, Hpu, Φpu] = [{:.4} m, {:.4} m, {:.1}°] (paper [{:.4} m, {:.4} m, {:.1}°])",
                pu.x_pu_m, pu.h_pu_m, pu.phi_pu_deg, pu_paper.x_pu_m, pu_paper.h_pu_m, pu_paper.phi_pu_deg
            );
            println!(
                "Peg-in-Hole optimum [Xpih, Φpih] = [{:.4} m, {:.1}°] (paper [{:.4} m, {}°])",
                pih.x_pih_m, pih.phi_pih_deg, pih_paper.x_pih_m, pih_paper.phi_pih_deg
            );
            for set in &r.real_robot_sets {
                println!(
                    "  {} {}: simulated success {:.0} %",
                    set.task,
                    set.params,
                    100.0 * set.simulated_success
                );
            }
            let met = r.targets.iter().filter(|t| t.met).count();
            println!(
                "{} preset's fidelity targets met: {met} of {}",
                r.preset,
                r.targets.len()
            );
            for t in r.targets.iter().filter(|t| !t.met) {
                println!("  not met: {} (this run: {})", t.target, t.found);
            }
            println!("report: {}", out.join("report.md").display());
            Ok(())
        }
        Command::Demo {
            repetitions,
            seed,
            preset,
            noise,
            config,
        } => {
            let cfg = load_config(config.as_ref(), preset, &noise)?;
            let repetitions = u32::try_from(repetitions).ok().filter(|&r| r >= 1).ok_or_else(|| {
                format!(
                    "--repetitions = {repetitions} is outside the accepted range [1, {}]",
                    u32::MAX
                )
            })?;
            let table = demo_table(cfg, repetitions, seed).map_err(|e| e.to_string())?;
            print!("{table}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("Error: {msg}");
            ExitCode::FAILURE
        }
    }
}
