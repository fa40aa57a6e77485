//! The `bottlegym` command line: run single episodes and the paper's experiments. The binary
//! `bottlegym` and Python's `python -m bottlegym` both run [`main_from`]; Python first runs a
//! reproduction's sweeps on Ray when asked to ([`ray_plan`]).
//!
//! | module | what it holds |
//! |---|---|
//! | `noise_args` | `--noise` and the fixed errors |
//! | `video_args` | `--video`, `--camera`, `--video-fps` |
//! | `reproduce_args` | `reproduce`'s arguments and its summary |
//! | `executor` | `--executor` and the Ray options of `reproduce`, and the plan Python runs on Ray |

mod executor;
mod noise_args;
mod reproduce_args;
mod video_args;

use std::ffi::OsString;
use std::path::PathBuf;

use bottlegym_env::options::{Keywords, Spelling};
use bottlegym_env::peg_in_hole::{PHI_PIH_RANGE_RAD, X_PIH_RANGE_M};
use bottlegym_env::preset::merge_tables;
use bottlegym_env::record::ToRecord;
use bottlegym_env::render::Scene;
use bottlegym_env::{
    BottleDeposit, DepositConfig, Env, PegInHole, PegInHoleConfig, PickUp, PickUpConfig, Preset, Step,
};
use clap::builder::TypedValueParser;
use clap::{Args, Parser, Subcommand, ValueEnum};

pub use executor::{PlannedSweep, RayPlan};
use noise_args::{DepositNoiseArgs, PegInHoleNoiseArgs, PickUpNoiseArgs};
use reproduce_args::ReproduceArgs;
use video_args::VideoArgs;

use crate::cli_table::{demo_table, episode_report};
use crate::task_kind::TaskKind;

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
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        noise: PegInHoleNoiseArgs,
    },
}

/// The scene of a command: a preset and a file over it.
#[derive(Args)]
struct SceneArgs {
    /// The base configuration that `--config` overrides: `paper` (the paper's simulation),
    /// `robot` (the real robot's trials) or `v0` (the original scene).
    #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
    preset: Preset,
    /// A TOML file overriding parts of the task's configuration.
    #[arg(long)]
    config: Option<PathBuf>,
}

impl SceneArgs {
    /// The preset's configuration, the file over it and the keywords' layer over both
    /// (`parse` is the task's `from_toml_str_over`).
    fn load<T>(
        &self,
        keywords: &Keywords,
        parse: impl Fn(&str, Preset) -> bottlegym_env::Result<T>,
    ) -> Result<T, String> {
        self.load_routed(Ok, keywords, parse)
    }

    /// [`SceneArgs::load`] with the keywords' layer passed through `route` first (the
    /// deposit's [`route_shared`](bottlegym_env::deposit::route_shared), which gives it to both
    /// actions).
    fn load_routed<T>(
        &self,
        route: fn(toml::Table) -> bottlegym_env::Result<toml::Table>,
        keywords: &Keywords,
        parse: impl Fn(&str, Preset) -> bottlegym_env::Result<T>,
    ) -> Result<T, String> {
        let layer = keywords.layer(Spelling::Cli).map_err(|e| e.to_string())?;
        let layer = route(layer).map_err(|e| e.to_string())?;
        let path = self.config.as_ref();
        let mut text = config_text(path)?;
        if !layer.is_empty() {
            let mut table: toml::Table = text.parse().map_err(|e| in_file(path, &e))?;
            merge_tables(&mut table, layer);
            text = toml::to_string(&table).map_err(|e| e.to_string())?;
        }
        parse(&text, self.preset).map_err(|e| in_file(path, &e))
    }
}

/// One episode's common arguments: its seed, scene, arm and output.
#[derive(Args)]
struct EpisodeArgs {
    /// Seed of the episode's noise draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    scene: SceneArgs,
    /// The arm that executes the path: `none` (the TCP moves freely) or `ur5` (the paper's
    /// UR5 through differential IK; the `[robot]` table of `--config` sets its base and limits).
    #[arg(long, value_enum)]
    robot: Option<RobotArg>,
    #[command(flatten)]
    video: VideoArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

impl EpisodeArgs {
    /// The keywords of the noise flags with `--robot`.
    fn keywords(&self, noise: Keywords) -> Keywords {
        noise.robot(self.robot.map(Into::into))
    }

    /// Runs one episode of `action` in `env`, a `task` episode, and prints its report: as JSON
    /// or as `table` writes it.
    fn run<E: Env + Scene>(
        &self,
        mut env: E,
        action: &[f64],
        task: TaskKind,
        table: impl Fn(&Step<E::StepInfo>) -> String,
    ) -> Result<(), String>
    where
        E::StepInfo: ToRecord,
    {
        let video_fps = self.video.prepare(&mut env)?;
        env.reset(Some(self.seed)).map_err(|e| e.to_string())?;
        let step = env.step(action).map_err(|e| e.to_string())?;
        if self.json {
            println!(
                "{}",
                episode_report::episode_json(task, &step).map_err(|e| e.to_string())?
            );
        } else {
            print!("{}", table(&step));
        }
        self.video.write(&env, video_fps)
    }

    /// Runs one deposit with `action` (both steps' parameters; the second step only if the
    /// first did not end the episode) and prints its report; a video shows the last step run.
    fn run_deposit(&self, mut env: BottleDeposit, action: &[f64]) -> Result<(), String> {
        let video_fps = self.video.prepare(&mut env)?;
        env.reset(Some(self.seed)).map_err(|e| e.to_string())?;
        let mut steps = vec![env.step(action).map_err(|e| e.to_string())?];
        if !(steps[0].terminated || steps[0].truncated) {
            steps.push(env.step(action).map_err(|e| e.to_string())?);
        }
        if self.json {
            println!("{}", episode_report::deposit_json(&steps).map_err(|e| e.to_string())?);
        } else {
            print!("{}", episode_report::deposit_table(&steps));
        }
        self.video.write(&env, video_fps)
    }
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
        #[command(flatten)]
        noise: PegInHoleNoiseArgs,
        #[command(flatten)]
        episode: EpisodeArgs,
    },
    /// The deposit: Pick-Up, the carry to the crate and Peg-in-Hole as one episode, the bottle
    /// inserted where the Pick-Up left it in the fork (paper §3, Fig. 1).
    Deposit {
        /// Hpu: height of the TCP above the neck plane, in m, in [-0.02, 0.02].
        #[arg(long, allow_negative_numbers = true)]
        h: f64,
        /// Xpu: motion of the TCP towards the bottle along its x axis, in m, in [-0.06, 0].
        #[arg(long, allow_negative_numbers = true)]
        x_pu: f64,
        /// Φpu: pitch of the gripper during the lift, in degrees, in [-45, 45] (> 0 lowers the tips).
        #[arg(long, allow_negative_numbers = true)]
        phi_pu_deg: f64,
        /// Xpih: height of the bottle's bottom centre above the hole plane after the first motion, in m, in [-0.03, 0.03].
        #[arg(long, allow_negative_numbers = true)]
        x_pih: f64,
        /// Φpih: initial tilt of the bottle about the hole's y axis, in degrees, in [-45, 45].
        #[arg(long, allow_negative_numbers = true)]
        phi_pih_deg: f64,
        #[command(flatten)]
        noise: DepositNoiseArgs,
        #[command(flatten)]
        episode: EpisodeArgs,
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
        #[command(flatten)]
        noise: PickUpNoiseArgs,
        #[command(flatten)]
        episode: EpisodeArgs,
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
    parse(&text, preset).map_err(|e| in_file(path, &e))
}

/// `error` of the configuration file at `path`, naming the file; as it is without a file.
fn in_file(path: Option<&PathBuf>, error: &dyn std::fmt::Display) -> String {
    match path {
        Some(p) => format!("in '{}': {error}", p.display()),
        None => error.to_string(),
    }
}

/// The text of the (partial) TOML file at `path`; empty without a file.
pub(super) fn config_text(path: Option<&PathBuf>) -> Result<String, String> {
    path.map_or(Ok(String::new()), |p| {
        std::fs::read_to_string(p).map_err(|e| format!("cannot read configuration '{}': {e}", p.display()))
    })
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
                    noise,
                    episode,
                },
        } => {
            let cfg = episode.scene.load(
                &episode.keywords(noise.keywords()?),
                PegInHoleConfig::from_toml_str_over,
            )?;
            let env = PegInHole::new(cfg).map_err(|e| e.to_string())?;
            // Check in the units the user typed, and name their flags.
            check_flag("--x", x, X_PIH_RANGE_M, "m")?;
            check_flag("--phi-deg", phi_deg, PHI_PIH_RANGE_RAD.map(f64::to_degrees), "°")?;
            episode.run(
                env,
                &[x, phi_deg.to_radians()],
                TaskKind::PegInHole,
                episode_report::peg_in_hole_table,
            )
        }
        Command::Episode {
            task:
                EpisodeTask::PickUp {
                    h,
                    x,
                    phi_deg,
                    noise,
                    episode,
                },
        } => {
            let cfg = episode
                .scene
                .load(&episode.keywords(noise.keywords()?), PickUpConfig::from_toml_str_over)?;
            let b = cfg.action_bounds;
            check_flag("--h", h, b.h_pu_m, "m")?;
            check_flag("--x", x, b.x_pu_m, "m")?;
            check_flag("--phi-deg", phi_deg, b.phi_pu_deg, "°")?;
            let env = PickUp::new(cfg).map_err(|e| e.to_string())?;
            episode.run(
                env,
                &[h, x, phi_deg.to_radians()],
                TaskKind::PickUp,
                episode_report::pick_up_table,
            )
        }
        Command::Episode {
            task:
                EpisodeTask::Deposit {
                    h,
                    x_pu,
                    phi_pu_deg,
                    x_pih,
                    phi_pih_deg,
                    noise,
                    episode,
                },
        } => {
            let cfg = episode.scene.load_routed(
                bottlegym_env::deposit::route_shared,
                &episode.keywords(noise.keywords()),
                DepositConfig::from_toml_str_over,
            )?;
            let b = cfg.pick_up.action_bounds;
            check_flag("--h", h, b.h_pu_m, "m")?;
            check_flag("--x-pu", x_pu, b.x_pu_m, "m")?;
            check_flag("--phi-pu-deg", phi_pu_deg, b.phi_pu_deg, "°")?;
            check_flag("--x-pih", x_pih, X_PIH_RANGE_M, "m")?;
            check_flag(
                "--phi-pih-deg",
                phi_pih_deg,
                PHI_PIH_RANGE_RAD.map(f64::to_degrees),
                "°",
            )?;
            let env = BottleDeposit::new(cfg).map_err(|e| e.to_string())?;
            let action = [h, x_pu, phi_pu_deg.to_radians(), x_pih, phi_pih_deg.to_radians()];
            episode.run_deposit(env, &action)
        }
        Command::Reproduce(args) => args.run(host),
        Command::Demo {
            repetitions,
            seed,
            scene,
            noise,
        } => {
            let cfg = scene.load(&noise.keywords()?, PegInHoleConfig::from_toml_str_over)?;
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
