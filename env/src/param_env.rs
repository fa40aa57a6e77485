//! The parameterised environment: one step executes one whole parameterised action of a
//! [`ParamTask`] (the paper's primitives), the episode's perception drawn at reset.
//!
//! [`PegInHole`](crate::PegInHole) and [`PickUp`](crate::PickUp) are this environment over their
//! tasks; everything they share (seeding, the reset/step cycle, the action check, the reward's
//! divergence rule, the spaces) lives here once.

use rapier3d::prelude::RigidBodyHandle;

use crate::env_api::{Env, Step};
use crate::episode::{BodyRole, Recording, Snapshot, WorldView};
use crate::error::{EnvError, Result};
use crate::math::{Iso, PoseRecord};
use crate::render::{Scene, ViewTarget};
use crate::rng::{EpisodeRng, EpisodeSeeds};
use crate::robot::RobotConfig;
use crate::scene_config::SceneConfig;
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use crate::start_pose::StartPoseSpread;

/// One parameterised action on a scene: what it perceives at reset, how it executes and what its
/// outcome is worth.
pub trait ParamTask {
    /// The task's configuration.
    type Config;
    /// What the robot perceived, and the truth, for one episode (reported by reset and step).
    type Perception: Clone;
    /// The drawn episode's frames the execution needs, beyond the perception record.
    type Draw;
    /// The physical result of one executed action.
    type Outcome;
    /// Everything a step reports besides observation and reward.
    type Info;

    /// Builds the task (validating `config`).
    fn build(config: Self::Config) -> Result<Self>
    where
        Self: Sized;
    /// The configuration.
    fn config(&self) -> &Self::Config;
    /// What the task holds like every task: the accessors below read it.
    fn parts(&self) -> &TaskParts;
    /// The same, to set the recording's stride.
    fn parts_mut(&mut self) -> &mut TaskParts;
    /// The valid actions, SI units.
    fn action_space(&self) -> &BoxSpace {
        self.parts().action_space()
    }
    /// The observations' space.
    fn observation_space(&self) -> &BoxSpace {
        self.parts().observation_space()
    }
    /// Draws episode `seed`'s perception: the observation, its record and the frames to plan from.
    fn draw(&self, seed: u64) -> (Vec<f64>, Self::Perception, Self::Draw);
    /// Executes the (checked) `action` in a fresh world.
    fn execute(&mut self, action: &[f64], draw: &Self::Draw) -> Self::Outcome;
    /// Whether the physics diverged: the step is then truncated with reward 0.
    fn diverged(outcome: &Self::Outcome) -> bool;
    /// The reward of an outcome that did not diverge.
    fn reward(&self, outcome: &Self::Outcome) -> f64;
    /// The step's info.
    fn info(action: &[f64], perception: Self::Perception, outcome: Self::Outcome) -> Self::Info;
    /// The physics step, s.
    fn dt_s(&self) -> f64 {
        self.parts().dt_s()
    }
    /// What it records of its executed actions (nothing by default).
    fn recording(&self) -> &Recording {
        self.parts().recording()
    }
    /// The same, to set the stride.
    fn recording_mut(&mut self) -> &mut Recording {
        self.parts_mut().recording_mut()
    }
    /// The scene as it waits for an action: the bodies already in place.
    fn idle_snapshot(&self) -> Snapshot;
    /// Where cameras aim and which force an overlay draws.
    fn view_target(&self) -> ViewTarget;
}

/// What every [`ParamTask`] holds the same way: its spaces, its physics step and the recording
/// of its executed actions. The spaces and the step are fixed when the task is built, so only the
/// recording is handed out mutably.
#[derive(Debug, Clone)]
pub struct TaskParts {
    action_space: BoxSpace,
    observation_space: BoxSpace,
    dt_s: f64,
    recording: Recording,
}

impl TaskParts {
    /// The parts of a task with these spaces and physics step `dt_s`, recording nothing.
    pub fn new(action_space: BoxSpace, observation_space: BoxSpace, dt_s: f64) -> Self {
        Self {
            action_space,
            observation_space,
            dt_s,
            recording: Recording::default(),
        }
    }

    /// The valid actions, SI units.
    pub fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    /// The observations' space.
    pub fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    /// The physics step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// What the task records of its executed actions.
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// The same, to set the stride or keep an episode's frames.
    pub fn recording_mut(&mut self) -> &mut Recording {
        &mut self.recording
    }
}

/// The [`ParamTask`] methods every task writes the same way, for a task with the fields `config`
/// and `parts` and a `new(config)` that builds it (a macro, as the two tasks are distinct types
/// with the same fields).
macro_rules! task_accessors {
    () => {
        fn build(config: Self::Config) -> crate::error::Result<Self> {
            Self::new(config)
        }

        fn config(&self) -> &Self::Config {
            &self.config
        }

        fn parts(&self) -> &crate::param_env::TaskParts {
            &self.parts
        }

        fn parts_mut(&mut self) -> &mut crate::param_env::TaskParts {
            &mut self.parts
        }
    };
}
pub(crate) use task_accessors;

/// The inherent `from_toml_str` and `validate` of a task's configuration, a type with the fields
/// `scene`, `start_pose` and `robot` and a `validate_own` for the rest (see
/// [`validate_task_config`]).
macro_rules! task_config_checks {
    ($config:ty) => {
        impl $config {
            /// Parses a (partial) TOML document and validates it.
            pub fn from_toml_str(text: &str) -> crate::error::Result<Self> {
                crate::error::from_toml_validated(text, Self::validate)
            }

            /// Checks every field.
            pub fn validate(&self) -> crate::error::Result<()> {
                crate::param_env::validate_task_config(
                    &self.scene,
                    || self.validate_own(),
                    &self.start_pose,
                    &self.robot,
                )
            }
        }
    };
}
pub(crate) use task_config_checks;

/// Draws the gripper's start pose of an episode around `nominal` and returns it with the
/// episode's observation: the perceived `target` (world) in the start pose's frame.
pub(crate) fn observe_from_start(
    spread: &StartPoseSpread,
    nominal: &Iso,
    target: &Iso,
    rng: &mut EpisodeRng,
) -> (Iso, Vec<f64>) {
    let gripper_start = spread.sample(nominal, rng);
    let observation = PoseRecord::from(&(gripper_start.inverse() * target))
        .to_array()
        .to_vec();
    (gripper_start, observation)
}

/// The scene as it waits for an action: `world`'s bodies in `roles`, at rest.
pub(crate) fn idle_snapshot(world: &SimWorld, roles: &[(RigidBodyHandle, BodyRole)]) -> Snapshot {
    Snapshot::of(&WorldView::of(world, roles), 0.0, None)
}

/// Checks a task's configuration: its scene first, as the task's own bounds refer to it (the
/// bottle's neck, the crate's dividers), then the task's own fields (`own`), then the start pose's
/// spread and the arm, which every task has too.
pub(crate) fn validate_task_config(
    scene: &SceneConfig,
    own: impl FnOnce() -> Result<()>,
    start_pose: &StartPoseSpread,
    robot: &RobotConfig,
) -> Result<()> {
    scene.validate()?;
    own()?;
    start_pose.validate("start_pose")?;
    robot.validate_at("robot")
}

/// The physics steps per recorded frame for `fps` frames per simulated second, at least 1;
/// errors on a rate that is not finite or not in `(0, 1/dt]`.
pub(crate) fn frame_stride(fps: f64, dt_s: f64) -> Result<u32> {
    let max = 1.0 / dt_s;
    if !(fps.is_finite() && fps > 0.0 && fps <= max * (1.0 + 1e-9)) {
        return Err(EnvError::InvalidConfig {
            field: "render.fps".into(),
            value: crate::error::short_number(fps),
            expected: format!(
                "must be a finite number in (0, {}] (the physics rate)",
                crate::error::short_number(max)
            ),
        });
    }
    Ok(((max / fps).round() as u32).max(1))
}

/// A drawn episode waiting for its one step.
struct Drawn<T: ParamTask> {
    observation: Vec<f64>,
    perception: T::Perception,
    draw: T::Draw,
}

/// The environment of a [`ParamTask`]: `reset` draws the episode's perception, `step` executes
/// the action and ends the episode (`terminated`, or `truncated` when the physics diverged).
pub struct ParamEnv<T: ParamTask> {
    task: T,
    seeds: EpisodeSeeds,
    episode: Option<Drawn<T>>,
    /// An action ran since the last reset: its recording is what there is to show.
    stepped: bool,
}

impl<T: ParamTask> ParamEnv<T> {
    /// Builds the environment: validates `config` and builds the task's scene (see the task's
    /// `new`).
    pub fn new(config: T::Config) -> Result<Self> {
        Ok(Self::with_task(T::build(config)?))
    }

    /// The environment of `task`, with no episode running.
    pub fn with_task(task: T) -> Self {
        Self {
            task,
            seeds: EpisodeSeeds::default(),
            episode: None,
            stepped: false,
        }
    }

    /// The task (its scene, truth and what-if tools).
    pub fn task(&self) -> &T {
        &self.task
    }

    /// The task, mutably (to simulate actions outside the reset/step cycle).
    pub fn task_mut(&mut self) -> &mut T {
        &mut self.task
    }

    /// The configuration the environment was built from.
    pub fn config(&self) -> &T::Config {
        self.task.config()
    }
}

impl<T: ParamTask> crate::stream::Resumable for ParamEnv<T> {
    fn stream_state(&self) -> crate::stream::StreamState {
        self.seeds.state(self.episode.is_some())
    }

    fn restore_stream(&mut self, state: crate::stream::StreamState) -> Result<Option<Vec<f64>>> {
        self.episode = None;
        self.stepped = false;
        // The running episode is the stream's last draw: drawing it again gives the same
        // perception, start pose and outcome.
        let redraw;
        (self.seeds, redraw) = EpisodeSeeds::resume(state);
        Ok(if redraw { Some(self.reset(None)?.0) } else { None })
    }
}

impl<T: ParamTask> Env for ParamEnv<T> {
    type ResetInfo = T::Perception;
    type StepInfo = T::Info;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, T::Perception)> {
        let (observation, perception, draw) = self.task.draw(self.seeds.next(seed));
        let out = (observation.clone(), perception.clone());
        self.episode = Some(Drawn {
            observation,
            perception,
            draw,
        });
        self.stepped = false;
        Ok(out)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<T::Info>> {
        self.task.action_space().check(action)?;
        let ep = self.episode.take().ok_or(EnvError::ResetNeeded)?;
        let outcome = self.task.execute(action, &ep.draw);
        self.stepped = true;
        let diverged = T::diverged(&outcome);
        let reward = if diverged { 0.0 } else { self.task.reward(&outcome) };
        Ok(Step {
            observation: ep.observation,
            reward,
            terminated: !diverged,
            truncated: diverged,
            info: T::info(action, ep.perception, outcome),
        })
    }

    fn action_space(&self) -> &BoxSpace {
        self.task.action_space()
    }

    fn observation_space(&self) -> &BoxSpace {
        self.task.observation_space()
    }
}

impl<T: ParamTask> Scene for ParamEnv<T> {
    fn frames(&self) -> Vec<Snapshot> {
        match self.task.recording().frames() {
            frames if self.stepped && !frames.is_empty() => frames.to_vec(),
            _ => vec![self.task.idle_snapshot()],
        }
    }

    fn view_target(&self) -> ViewTarget {
        self.task.view_target()
    }

    fn set_frame_rate(&mut self, fps: Option<f64>) -> Result<Option<f64>> {
        let dt = self.task.dt_s();
        let every = fps.map(|f| frame_stride(f, dt)).transpose()?;
        self.task.recording_mut().set_every(every);
        Ok(every.map(|e| 1.0 / (f64::from(e) * dt)))
    }
}
