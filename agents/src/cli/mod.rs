//! The `bottlegym` command line: run single episodes and the paper's experiments. The binary
//! `bottlegym` and Python's `python -m bottlegym` both run [`main_from`]; Python first runs a
//! reproduction's sweeps on Ray when asked to ([`ray_plan`]).
//!
//! | module | what it holds |
//! |---|---|
//! | [`noise_args`] | `--noise` and the fixed errors |
//! | [`video_args`] | `--video`, `--camera`, `--video-fps` |
//! | [`reproduce_args`] | `reproduce`'s arguments and its summary |
//! | [`executor`] | `--executor` and the Ray options of `reproduce`, and the plan Python runs on Ray |

mod executor;
mod noise_args;
mod reproduce_args;
mod video_args;

use std::ffi::OsString;
use std::path::PathBuf;

use bottlegym_env::peg_in_hole::{PHI_PIH_RANGE_RAD, X_PIH_RANGE_M};
use bottlegym_env::{Env, PegInHole, PegInHoleConfig, PickUp, PickUpConfig, Preset};
use clap::builder::TypedValueParser;
use clap::{Parser, Subcommand, ValueEnum};

pub use executor::{PlannedSweep, RayPlan};
use noise_args::{PegInHoleNoiseArgs, PickUpNoiseArgs};
use reproduce_args::ReproduceArgs;
use video_args::VideoArgs;

use crate::cli_table::{demo_table, episode_report};

/// Who runs the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Host {
    /// The `bottlegym` binary: `reproduce --executor ray` is refused (it needs Python and Ray).
    Binary,
    /// `python -m bottlegym`, which has already run the sweeps of [`ray_plan`] on Ray when
    /// `--executor ray` was given: the reproduction resumes them.
    Python,
}

/// Runs the command line `args` (the program name first) and returns the process's exit code:
/// 0, 1 after an error (printed to stderr) or clap's code for a usage error (`--help` and
/// `--version` print and return 0). Never exits the process itself.
pub fn main_from<I, T>(args: I, host: Host) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout, usage errors to stderr, as `Cli::parse` would.
            let _ = e.print();
            return e.exit_code();
        }
    };
    match run(cli, host) {
        Ok(()) => 0,
        Err(msg) => {
            eprintln!("Error: {msg}");
            1
        }
    }
}

/// The sweeps that `args` asks to run on Ray before the reproduction (`reproduce --executor
/// ray`), for Python to share out; `None` for any other command line, including one that does not
/// parse (then [`main_from`] prints the usage error).
///
/// # Errors
/// A configuration file that cannot be read or is invalid, naming the file.
pub fn ray_plan<I, T>(args: I) -> Result<Option<RayPlan>, String>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match Cli::try_parse_from(args) {
        Ok(Cli {
            command: Command::Reproduce(args),
        }) => args.ray_plan(),
        _ => Ok(None),
    }
}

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
    Reproduce(ReproduceArgs),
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
    /// Peg-in-Hole: insert the held bottle into a crate cell (paper §3.2). `pih` is the same
    /// command, its earlier name.
    #[command(alias = "pih")]
    PegInHole {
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

/// The names of the presets, for `--preset`, with their help listed.
pub(super) fn preset_parser() -> impl TypedValueParser<Value = Preset> {
    clap::builder::PossibleValuesParser::new(Preset::NAMES).map(|name| name.parse().expect("a listed preset name"))
}

/// `--kde-domain`'s parser: one of [`KdeDomain::NAMES`](crate::kde_agent::KdeDomain::NAMES).
pub(super) fn kde_domain_parser() -> impl TypedValueParser<Value = crate::kde_agent::KdeDomain> {
    clap::builder::PossibleValuesParser::new(crate::kde_agent::KdeDomain::NAMES)
        .map(|name| name.parse().expect("a listed domain name"))
}

/// The configuration of `preset` with the (partial) TOML file at `path` merged over it (`parse`
/// is `from_toml_str_over`); the preset's own without a file.
pub(super) fn read_config<T>(
    path: Option<&PathBuf>,
    preset: Preset,
    parse: impl Fn(&str, Preset) -> bottlegym_env::Result<T>,
) -> Result<T, String> {
    let text = config_text(path)?;
    parse(&text, preset).map_err(|e| match path {
        Some(p) => format!("in '{}': {e}", p.display()),
        None => e.to_string(),
    })
}

/// The text of the (partial) TOML file at `path`; empty without a file.
pub(super) fn config_text(path: Option<&PathBuf>) -> Result<String, String> {
    path.map_or(Ok(String::new()), |p| {
        std::fs::read_to_string(p).map_err(|e| format!("cannot read configuration '{}': {e}", p.display()))
    })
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

pub(crate) fn check_flag(flag: &str, value: f64, [lo, hi]: [f64; 2], unit: &str) -> Result<(), String> {
    if value.is_finite() && value >= lo - 1e-9 && value <= hi + 1e-9 {
        Ok(())
    } else {
        Err(format!(
            "{flag} = {value} is outside the accepted range [{lo}, {hi}] {unit}"
        ))
    }
}

fn run(cli: Cli, host: Host) -> Result<(), String> {
    if let Some(msg) = bottlegym_env::cpu::missing_features() {
        return Err(msg);
    }
    match cli.command {
        Command::Episode {
            task:
                EpisodeTask::PegInHole {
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
        Command::Reproduce(args) => args.run(host),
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
