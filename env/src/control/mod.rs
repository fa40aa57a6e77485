//! Closed-loop control environments: the one-step tasks' scenes, presets and noise, stepped by
//! the policy at a control rate, with force feedback.
//!
//! [`PegInHoleControl`](crate::PegInHoleControl) and [`PickUpControl`](crate::PickUpControl)
//! (each defined beside its task) are [`ControlEnv`] over the one-step tasks
//! ([`PegInHoleTask`](crate::peg_in_hole::PegInHoleTask), [`PickUpTask`](crate::pick_up::PickUpTask)):
//! the same template worlds, perception draws (episode seed `s` perceives what the one-step
//! environment's episode `s` perceives) and evaluation rules. The task-specific parts (start,
//! targets, success, decided failures, the dense reward's distance) are documented with each task:
//! [`crate::peg_in_hole`] and [`crate::pick_up`], section *Control environment*.
//! [`crate::deposit::control`] runs the two, with the deposit's carry between them, as one
//! episode.
//!
//! ## The loop
//!
//! Every control step (`control.control_hz`, 20 Hz by default) the policy commands a change of
//! the TCP's pose; over the step's physics steps (12 at 240 Hz) the arm moves the TCP from the old
//! command to the new one, linearly in position and by slerp in rotation (a task-space
//! controller that tracks exactly, as the one-step environments' kinematic gripper does; with the
//! `robot` preset's compliant arm the command drives the flange and the hand follows on its
//! springs). The command is what the robot *believes* its TCP is: with a TCP error (Pick-Up's
//! `noise.gripper`) the true TCP is off by it.
//!
//! **Protective stop.** When the task's contact force (see the task) exceeds
//! `control.protective_stop_n` (150 N) during a physics step, the arm halts there and the episode
//! ends as a failure (`failure_cause = "stopped"`): a policy cannot push through the crate.
//!
//! ## Action space
//!
//! `Box(-1, 1, (6,))` in Python; in Rust the physical values:
//!
//! | index | name | unit | range | meaning |
//! |---|---|---|---|---|
//! | 0-2 | `dx_m`, `dy_m`, `dz_m` | m | ±`control.max_step_m` (2 cm) | translation of the TCP command along its own axes |
//! | 3-5 | `rx_rad`, `ry_rad`, `rz_rad` | rad | ±`control.max_step_deg` (6°) | then a rotation vector about its (translated) axes |
//!
//! ## Observation space
//!
//! | components | names | unit |
//! |---|---|---|
//! | 6 per target | e.g. `hole_x_m` … `hole_rz_rad` | m, rad: the perceived target in the TCP command's frame, `[x, y, z]` then a rotation vector; the episode's perception error (the paper's noise, a bias for the whole episode) and a per-step jitter (`control.jitter`, 0.2 mm and 0.1° per component) |
//! | 6 | `prev_dx` … `prev_rz` | 1 | the previous action, normalized to [-1, 1] (0 after a reset) |
//! | 1 | `elapsed_fraction` | 1 | simulated time over `control.time_limit_s` |
//! | 6 (`obs_mode = "state+ft"`) | `ft_fx_n` … `ft_tz_nm` | N, N·m | the wrist's force/torque reading in the TCP frame, torque about the TCP: the wrench the held bottle exerts on the hand, from its Newton–Euler balance ([`wrist`](self) module), mean over the control step, plus Gaussian sensor noise (`control.ft_noise`, 1 N and 0.05 N·m) |
//!
//! `info["privileged"]` (names: [`ControlEnv::privileged_names`]) holds the truth for asymmetric
//! critics: each target's true pose in the true TCP frame, the noiseless wrist reading, and the
//! step's largest contact force.
//!
//! ## Reward
//!
//! `control.reward_mode = "sparse"`: 1 on the step that succeeds, else 0. `"dense"`: per step
//! the bounded cost `−(w_d·tanh(d/1 cm) + w_a·tanh(θ/10°) + w_f·tanh(max(0, F − 20 N)/20 N))`
//! (weights 1, 0.5, 0.5; d and θ the task's distance and misalignment from its goal, F the
//! step's largest contact force), plus 50 on the step that succeeds; a decided failure costs
//! the worst step (2) for every step left until the time limit, so that ending an episode early
//! by failing never pays ([`DenseReward`] has the reasons and the fields).
//!
//! ## Episode end
//!
//! * `terminated` with `info["success"]` once the task's success conditions have held for
//!   `control.success_hold_s` (0.2 s);
//! * `terminated` with `info["failure_cause"]` on a failure nothing can undo: `stopped`, the
//!   task's own (`dropped`, `tipped`, `hit_table`), `out_of_reach` (the command left a 0.5 m
//!   sphere around its start), or, with `robot.model = "ur5"`, `unreachable` (the arm could not
//!   follow the command: a joint at its limit, `info["arm_limiting_joint"]`);
//! * `truncated` at `control.time_limit_s` (10 s), `failure_cause` then what the one-step
//!   evaluation would say of the state (e.g. `stuck`), or when the physics diverged (`diverged`,
//!   reward 0).
//!
//! At reset the world holds still for one control step before the clock starts, so that the first
//! wrist reading is a real one (the bottle's weight in the fingers).
//!
//! ## Version history
//!
//! * v0: this environment.

mod config;
mod primitive;
mod search;
pub(crate) mod wrist;

pub use config::{ControlConfig, ControlSettings, DenseReward, FtNoise, Jitter, ObsMode, RewardMode};
pub use primitive::{PaperPrimitive, Piece, PrimitiveActions, PrimitivePath};
pub use search::{SpiralSearch, SpiralSettings};

use rand_distr::{Distribution, Normal};
use rapier3d::prelude::RigidBodyHandle;

use crate::env_api::{Env, Step};
use crate::episode::Episode;
use crate::error::{EnvError, Result};
use crate::math::{Iso, PoseRecord, Vec3};
use crate::param_env::ParamTask;
use crate::record::{Record, ToRecord};
use crate::rng::{EpisodeRng, EpisodeSeeds, derive_seed, episode_rng};
use crate::robot::ArmOutcome;
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use primitive::{delta, follow};
use wrist::WristSensor;

/// The failure cause of an episode whose physics diverged (truncated, reward 0).
pub const DIVERGED: &str = "diverged";

/// How far the TCP command may go from its start before the episode ends (`out_of_reach`), in m:
/// the arm's useful reach around the crate or the bottle, far beyond anything the task needs.
const REACH_M: f64 = 0.5;

/// What a task's state is, judged after a control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judgement {
    /// The success conditions hold now.
    pub inside: bool,
    /// A failure that nothing can undo any more, if any.
    pub decided: Option<&'static str>,
    /// What the one-step evaluation would say now (`"none"` when inside).
    pub cause: &'static str,
    /// The dense reward's distance from the goal, in m.
    pub distance_m: f64,
    /// The dense reward's misalignment from the goal, in rad.
    pub misalignment_rad: f64,
    /// The world is no longer finite.
    pub diverged: bool,
}

impl Judgement {
    /// The judgement of a world that is no longer finite (`cause`: the task's name for it).
    pub fn diverged(cause: &'static str) -> Self {
        Self {
            inside: false,
            decided: None,
            cause,
            distance_m: 0.0,
            misalignment_rad: 0.0,
            diverged: true,
        }
    }
}

/// What a one-step task needs to also be a control task (implemented by the one-step tasks in
/// their `control` modules).
pub trait ControlTask: ParamTask + Sized {
    /// The observation's names of the perceived targets, 6 per target.
    const TARGET_NAMES: &'static [&'static str];
    /// The privileged vector's names of the true targets, 6 per target.
    const TRUE_TARGET_NAMES: &'static [&'static str];
    /// What the judge remembers over an episode (e.g. the highest lift so far).
    type Memory: Default;

    /// Where the primitive starts (the believed TCP), for an episode's draw.
    fn nominal_start(&self, draw: &Self::Draw) -> Iso;
    /// Records the episode's start pose in its perception.
    fn record_start(perception: &mut Self::Perception, start: &Iso);
    /// The true TCP when the robot believes it at `believed`.
    fn true_tcp(draw: &Self::Draw, believed: &Iso) -> Iso;
    /// A fresh world of episode `draw` with the true TCP at `tcp`.
    fn begin(&mut self, draw: &Self::Draw, tcp: &Iso) -> Episode;
    /// Takes the pipeline back from a finished episode.
    fn end(&mut self, episode: Episode);
    /// The perceived targets in the believed TCP's frame (without jitter).
    fn perceived_targets(&self, draw: &Self::Draw, believed: &Iso) -> Vec<Iso>;
    /// The true targets in the true TCP's frame.
    fn true_targets(&self, world: &SimWorld, draw: &Self::Draw, tcp: &Iso) -> Vec<Iso>;
    /// The contact force the protective stop watches, N.
    fn stop_force(&self, world: &SimWorld) -> f64;
    /// The held (or to be held) bottle and the hand that holds it.
    fn held(&self) -> (RigidBodyHandle, RigidBodyHandle);
    /// The state now.
    fn judge(&self, world: &SimWorld, tcp: &Iso, max_force_n: f64, steps: u32, memory: &mut Self::Memory) -> Judgement;
    /// The one-step action `params`'s path for the believed TCP, which starts at `start`.
    fn primitive_path(&self, params: &[f64], draw: &Self::Draw, start: &Iso) -> PrimitivePath;
}

/// A running control episode.
struct Running<T: ControlTask> {
    episode: Episode,
    draw: T::Draw,
    start: Iso,
    command: Iso,
    prev_action: [f64; 6],
    control_steps: u32,
    held_s: f64,
    rng: EpisodeRng,
    memory: T::Memory,
    done: bool,
}

/// What one control step's physics did.
#[derive(Debug, Clone, Copy, Default)]
struct Physics {
    /// The largest contact force the protective stop watches, N.
    max_force_n: f64,
    /// The wrist's noiseless reading (see [`wrist`]).
    wrist: [f64; 6],
    /// The protective stop halted the arm.
    stopped: bool,
    /// The physics diverged.
    diverged: bool,
}

/// Everything a control step reports besides observation and reward.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlInfo {
    /// The episode succeeded at this step.
    pub success: bool,
    /// Why the episode ended without success (`"none"` while it runs or when it succeeded).
    pub failure_cause: &'static str,
    /// What the one-step evaluation would say of the state now.
    pub state_cause: &'static str,
    /// The step's largest contact force of the task (the protective stop's), N.
    pub max_force_n: f64,
    /// Simulated time since the start, s.
    pub elapsed_s: f64,
    /// Control steps so far.
    pub control_steps: u32,
    /// Physics steps so far.
    pub physics_steps: u32,
    /// The truth for asymmetric critics ([`ControlEnv::privileged_names`]).
    pub privileged: Vec<f64>,
    /// What the arm did so far (`None` without one, `robot.model = "none"`).
    pub arm: Option<ArmOutcome>,
}

impl ToRecord for ControlInfo {
    fn write_record(&self, r: &mut Record) {
        r.success(self.success)
            .text("failure_cause", self.failure_cause)
            .text("state_cause", self.state_cause)
            .float("max_force_n", self.max_force_n)
            .float("elapsed_s", self.elapsed_s)
            .int("control_steps", i64::from(self.control_steps))
            .int("physics_steps", i64::from(self.physics_steps))
            .vector("privileged", &self.privileged)
            .part(&self.arm);
    }
}

crate::record::serialize_as_record!(ControlInfo);

const ACTION_NAMES: [&str; 6] = ["dx_m", "dy_m", "dz_m", "rx_rad", "ry_rad", "rz_rad"];
const PREV_NAMES: [&str; 6] = ["prev_dx", "prev_dy", "prev_dz", "prev_rx", "prev_ry", "prev_rz"];
const FT_NAMES: [&str; 6] = ["ft_fx_n", "ft_fy_n", "ft_fz_n", "ft_tx_nm", "ft_ty_nm", "ft_tz_nm"];
/// The wrist reading's bounds in the observation space, N and N·m: far beyond anything a step
/// that the protective stop ends can reach (the stop fires at 150 N; a reading this large means
/// the physics diverged, and the episode is truncated).
const FT_BOUNDS: [f64; 6] = [1e4, 1e4, 1e4, 1e3, 1e3, 1e3];
const WRIST_NAMES: [&str; 6] = [
    "wrist_fx_n",
    "wrist_fy_n",
    "wrist_fz_n",
    "wrist_tx_nm",
    "wrist_ty_nm",
    "wrist_tz_nm",
];

/// A closed-loop environment over task `T` (module docs).
pub struct ControlEnv<T: ControlTask> {
    task: T,
    task_config: T::Config,
    settings: ControlSettings,
    action_space: BoxSpace,
    observation_space: BoxSpace,
    privileged_names: Vec<&'static str>,
    seeds: EpisodeSeeds,
    running: Option<Running<T>>,
}

/// The seed stream of an episode's jitter and sensor noise, apart from its perception draws
/// (which are the one-step environment's).
const CONTROL_STREAM: u64 = 0x0C01_7801;

impl<T: ControlTask> ControlEnv<T>
where
    T::Config: Clone,
{
    /// Builds the environment from its configuration, validating both parts.
    pub fn new(config: ControlConfig<T::Config>) -> Result<Self> {
        let task = T::build(config.task.clone())?;
        let s = config.control;
        s.validate(task.dt_s())?;
        let rot = s.max_step_deg.to_radians();
        let action_space = BoxSpace {
            names: ACTION_NAMES.to_vec(),
            low: vec![-s.max_step_m, -s.max_step_m, -s.max_step_m, -rot, -rot, -rot],
            high: vec![s.max_step_m, s.max_step_m, s.max_step_m, rot, rot, rot],
        };
        let mut names = T::TARGET_NAMES.to_vec();
        let mut low: Vec<f64> = (0..names.len()).map(|i| crate::math::POSE_LOW[i % 6]).collect();
        names.extend(PREV_NAMES);
        low.extend([-1.0; 6]);
        names.push("elapsed_fraction");
        low.push(0.0);
        let mut high: Vec<f64> = low.iter().map(|v| -v).collect();
        *high.last_mut().expect("elapsed") = 1.0;
        if s.obs_mode == ObsMode::StateFt {
            names.extend(FT_NAMES);
            low.extend(FT_BOUNDS.map(|b| -b));
            high.extend(FT_BOUNDS);
        }
        let mut privileged_names = T::TRUE_TARGET_NAMES.to_vec();
        privileged_names.extend(WRIST_NAMES);
        privileged_names.push("max_force_n");
        Ok(Self {
            task,
            task_config: config.task,
            settings: s,
            action_space,
            observation_space: BoxSpace { names, low, high },
            privileged_names,
            seeds: EpisodeSeeds::default(),
            running: None,
        })
    }

    /// The configuration in force.
    pub fn config(&self) -> ControlConfig<T::Config> {
        ControlConfig {
            task: self.task_config.clone(),
            control: self.settings,
        }
    }
}

impl<T: ControlTask> ControlEnv<T> {
    /// The control loop's settings.
    pub fn settings(&self) -> &ControlSettings {
        &self.settings
    }

    /// The one-step task underneath (its scene and what-if tools).
    pub fn task(&self) -> &T {
        &self.task
    }

    /// The names of `info["privileged"]`'s components.
    pub fn privileged_names(&self) -> &[&'static str] {
        &self.privileged_names
    }

    /// The live episode, for renderers and loggers (`None` before the first reset).
    pub fn episode(&self) -> Option<&Episode> {
        self.running.as_ref().map(|r| &r.episode)
    }

    /// The control period, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.settings.control_hz
    }

    /// The physical actions with which the paper's primitive, with one-step action `params`,
    /// executes the current episode from its start ([`PaperPrimitive`]).
    ///
    /// # Errors
    /// [`EnvError::ResetNeeded`] without a fresh episode, [`EnvError::InvalidAction`] when
    /// `params` is outside the one-step action space.
    pub fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>> {
        self.task.action_space().check(params)?;
        let r = self.running.as_ref().ok_or(EnvError::ResetNeeded)?;
        if r.control_steps > 0 || r.done {
            return Err(EnvError::ResetNeeded);
        }
        let path = self.task.primitive_path(params, &r.draw, &r.start);
        Ok(follow(&path, &r.start, self.period_s(), &self.settings))
    }

    /// Starts episode `episode_seed` from its perception and draw (what [`Env::reset`] draws, or
    /// for the deposit's insertion the carried bottle's draw), the previous episode ended: the
    /// first observation, the perception with the start pose recorded, and the privileged vector
    /// of that first state (as a step's `info["privileged"]`).
    pub(crate) fn start(
        &mut self,
        episode_seed: u64,
        mut perception: T::Perception,
        draw: T::Draw,
    ) -> (Vec<f64>, T::Perception, Vec<f64>) {
        self.end_episode();
        let mut rng = episode_rng(derive_seed(episode_seed, CONTROL_STREAM));
        let start = self
            .settings
            .start_pose
            .sample(&self.task.nominal_start(&draw), &mut rng);
        T::record_start(&mut perception, &start);
        let episode = self.task.begin(&draw, &T::true_tcp(&draw, &start));
        self.running = Some(Running {
            episode,
            draw,
            start,
            command: start,
            prev_action: [0.0; 6],
            control_steps: 0,
            held_s: 0.0,
            rng,
            memory: T::Memory::default(),
            done: false,
        });
        // One still control step before the clock starts: the first wrist reading.
        let still = self.run_physics(&start);
        let mut r = self.running.take().expect("just started");
        let obs = self.observe(&mut r, &still.wrist);
        let privileged = self.privileged(&r, &still.wrist, still.max_force_n);
        self.running = Some(r);
        (obs, perception, privileged)
    }

    /// Ends the running episode, if any, giving its pipeline back to the task.
    pub(crate) fn end_episode(&mut self) {
        if let Some(old) = self.running.take() {
            self.task.end(old.episode);
        }
    }

    fn observe(&self, r: &mut Running<T>, ft: &[f64; 6]) -> Vec<f64> {
        let s = &self.settings;
        let std = Normal::new(0.0, 1.0).expect("unit normal");
        let mut obs = Vec::with_capacity(self.observation_space.dim());
        for target in self.task.perceived_targets(&r.draw, &r.command) {
            let mut draw = |sigma: f64| std.sample(&mut r.rng) * sigma;
            let sp = s.jitter.position_sigma_m;
            let sr = s.jitter.rotation_sigma_deg.to_radians();
            let t = Vec3::new(draw(sp), draw(sp), draw(sp));
            let rv = Vec3::new(draw(sr), draw(sr), draw(sr));
            let seen = target * Iso::new(t, rv);
            obs.extend(PoseRecord::from(&seen).to_array());
        }
        obs.extend(r.prev_action);
        let elapsed = f64::from(r.control_steps) * self.period_s() / s.time_limit_s;
        obs.push(elapsed.min(1.0));
        if s.obs_mode == ObsMode::StateFt {
            let n = &s.ft_noise;
            for (i, v) in ft.iter().enumerate() {
                let sigma = if i < 3 { n.force_sigma_n } else { n.torque_sigma_nm };
                obs.push(v + std.sample(&mut r.rng) * sigma);
            }
        }
        obs
    }

    /// Runs one control step's physics, moving the command to `next` (or as far as the
    /// protective stop lets it).
    fn run_physics(&mut self, next: &Iso) -> Physics {
        let n = self.settings.physics_steps_per_control(self.task.dt_s());
        let stop_n = self.settings.protective_stop_n;
        let (bottle, hand) = self.task.held();
        let r = self.running.as_mut().expect("a running episode");
        let mut sensor = WristSensor::begin(r.episode.world(), bottle);
        let (mut max_force, mut stopped, mut diverged) = (0.0f64, false, false);
        let from = r.command;
        let mut reached = from;
        for i in 1..=n {
            let believed = crate::trajectory::interpolate(&from, next, f64::from(i) / f64::from(n));
            diverged = r.episode.step(&T::true_tcp(&r.draw, &believed));
            reached = believed;
            let force = self.task.stop_force(r.episode.world());
            sensor.after_step(r.episode.world(), bottle, hand);
            if diverged || !force.is_finite() {
                diverged = true;
                break;
            }
            if r.episode.arm_stopped() {
                break;
            }
            max_force = max_force.max(force);
            if force > stop_n {
                stopped = true;
                break;
            }
        }
        r.command = reached;
        let tcp = T::true_tcp(&r.draw, &reached);
        Physics {
            max_force_n: max_force,
            wrist: sensor.read(r.episode.world(), bottle, &tcp),
            stopped,
            diverged,
        }
    }

    fn privileged(&self, r: &Running<T>, ft: &[f64; 6], max_force: f64) -> Vec<f64> {
        let tcp = T::true_tcp(&r.draw, &r.command);
        let mut out: Vec<f64> = self
            .task
            .true_targets(r.episode.world(), &r.draw, &tcp)
            .iter()
            .flat_map(|t| PoseRecord::from(t).to_array())
            .collect();
        out.extend(ft);
        out.push(max_force);
        out
    }
}

impl<T: ControlTask> crate::stream::Resumable for ControlEnv<T> {
    fn stream_state(&self) -> crate::stream::StreamState {
        self.seeds.state(self.running.is_some())
    }

    /// Between episodes: the physics of a running episode is not part of the state, so the
    /// restored environment needs a reset, which draws the next episode of the stream.
    fn restore_stream(&mut self, state: crate::stream::StreamState) -> Result<Option<Vec<f64>>> {
        self.end_episode();
        self.seeds = EpisodeSeeds::at((state.base, state.next_index));
        Ok(None)
    }
}

impl<T: ControlTask> Env for ControlEnv<T> {
    type ResetInfo = T::Perception;
    type StepInfo = ControlInfo;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, T::Perception)> {
        let episode_seed = self.seeds.next(seed);
        let (_, perception, draw) = self.task.draw(episode_seed);
        let (observation, perception, _) = self.start(episode_seed, perception, draw);
        Ok((observation, perception))
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<ControlInfo>> {
        self.action_space.check(action)?;
        match &self.running {
            Some(r) if !r.done => {}
            _ => return Err(EnvError::ResetNeeded),
        }
        let s = self.settings;
        let period = self.period_s();
        let (command, start) = {
            let r = self.running.as_ref().expect("checked");
            (r.command, r.start)
        };
        let next = command * delta(action);
        let out_of_reach = (next.translation.vector - start.translation.vector).norm() > REACH_M;
        let physics = if out_of_reach {
            Physics::default()
        } else {
            self.run_physics(&next)
        };
        let Physics {
            max_force_n: max_force,
            wrist: ft,
            stopped,
            diverged,
        } = physics;
        let mut r = self.running.take().expect("checked");
        r.control_steps += 1;
        for (p, (a, hi)) in r.prev_action.iter_mut().zip(action.iter().zip(&self.action_space.high)) {
            *p = a / hi;
        }
        let tcp = T::true_tcp(&r.draw, &r.command);
        let steps = r.episode.steps();
        let judged = self
            .task
            .judge(r.episode.world(), &tcp, max_force, steps, &mut r.memory);
        let diverged = diverged || judged.diverged || r.episode.diverged();
        let unreachable = r.episode.arm_stopped();
        let elapsed = f64::from(r.control_steps) * period;
        let mut success = false;
        let (failure, terminated, truncated) = if diverged {
            (DIVERGED, false, true)
        } else if stopped {
            ("stopped", true, false)
        } else if unreachable {
            ("unreachable", true, false)
        } else if out_of_reach {
            ("out_of_reach", true, false)
        } else if let Some(cause) = judged.decided {
            (cause, true, false)
        } else {
            r.held_s = if judged.inside { r.held_s + period } else { 0.0 };
            if judged.inside && r.held_s >= s.success_hold_s - 1e-9 {
                success = true;
                ("none", true, false)
            } else if elapsed >= s.time_limit_s - 1e-9 {
                (judged.cause, false, true)
            } else {
                ("none", false, false)
            }
        };
        r.done = terminated || truncated;
        let reward = if diverged {
            0.0
        } else {
            match s.reward_mode {
                RewardMode::Sparse => f64::from(u8::from(success)),
                RewardMode::Dense => {
                    let d = &s.dense;
                    let cost = d.cost(judged.distance_m, judged.misalignment_rad, max_force);
                    let steps_left = (s.time_limit_s - elapsed).max(0.0) / period;
                    let failed = terminated && !success;
                    -cost + if success { d.success_bonus } else { 0.0 }
                        - if failed { d.max_cost() * steps_left.round() } else { 0.0 }
                }
            }
        };
        let observation = self.observe(&mut r, &ft);
        let privileged = self.privileged(&r, &ft, max_force);
        let info = ControlInfo {
            success,
            failure_cause: failure,
            state_cause: judged.cause,
            max_force_n: max_force,
            elapsed_s: elapsed,
            control_steps: r.control_steps,
            physics_steps: steps,
            privileged,
            arm: r.episode.arm_outcome(),
        };
        self.running = Some(r);
        Ok(Step {
            observation,
            reward,
            terminated,
            truncated,
            info,
        })
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
}

impl<T: ControlTask> crate::render::Scene for ControlEnv<T> {
    fn frames(&self) -> Vec<crate::episode::Snapshot> {
        vec![match &self.running {
            Some(r) => r.episode.snapshot(Some(r.command)),
            None => self.task.idle_snapshot(),
        }]
    }

    fn view_target(&self) -> crate::render::ViewTarget {
        self.task.view_target()
    }

    fn set_frame_rate(&mut self, fps: Option<f64>) -> Result<Option<f64>> {
        // One frame per control step, whatever was asked: the state between steps is the
        // policy's to see, not the renderer's.
        if let Some(f) = fps {
            crate::param_env::frame_stride(f, self.task.dt_s())?;
        }
        Ok(Some(self.settings.control_hz))
    }
}
