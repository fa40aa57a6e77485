//! The bottle deposit (paper §3, Fig. 1): Pick-Up, the carry to the crate and Peg-in-Hole as one
//! two-step episode, the bottle's pose in the fingers carried from the first action's physics
//! into the second.
//!
//! ## Description
//!
//! Step 1 executes a whole Pick-Up ([`crate::pick_up`]) from its parameters. If the bottle is in
//! the fork at the end, the arm carries it to the crate: the fork turns back to level from the
//! pitch Φpu left it at (minimum-jerk, 1 s, fingers open), the bottle slides and settles in the
//! slot under its weight (0.5 s), and the fingers close on it where it hangs. Step 2 executes a
//! whole Peg-in-Hole ([`crate::peg_in_hole`]) with the bottle **where the carry left it**: the
//! truth the insertion runs with is the physics' result, and the robot perceives it through the
//! bottle's marker, off by `peg_in_hole.noise.bottle`. A Pick-Up that left the neck at the slot's
//! mouth instead of against the palm hands the insertion a bottle 2-3 cm off where a fresh grasp
//! would hang, so the question the paper's two separate searches cannot ask can be asked here:
//! does the Pick-Up that maximises S·G make the insertion succeed?
//!
//! The transfer to the crate itself is collision-free and not simulated (as each action's own
//! transfer to its start is not); the carry's turn and settling are.
//!
//! [`control`] has the deposit in closed loop ([`BottleDepositControl`],
//! `bottlegym/BottleDepositControl-v0`): the control environments' episodes with this carry
//! between them.
//!
//! ## Action space
//!
//! One box for both steps; step 1 reads components 0-2, step 2 components 3-4, and the others
//! are ignored (they must still lie in the box).
//!
//! | index | name | unit | step | min | max |
//! |---|---|---|---|---|---|
//! | 0 | `h_pu_m` (Hpu) | m | 1 | -0.02 | 0.02 |
//! | 1 | `x_pu_m` (Xpu) | m | 1 | -0.06 | 0 |
//! | 2 | `phi_pu_rad` (Φpu) | rad | 1 | -π/4 | π/4 |
//! | 3 | `x_pih_m` (Xpih) | m | 2 | -0.03 | 0.03 |
//! | 4 | `phi_pih_rad` (Φpih) | rad | 2 | -π/4 | π/4 |
//!
//! (The Pick-Up's bounds follow `pick_up.action_bounds`.)
//!
//! ## Observation space
//!
//! 13 values: `stage` (0 before the Pick-Up, 1 before the insertion), the perceived target in
//! the gripper's TCP frame (`target_*`: the standing bottle, then the hole), and the perceived
//! bottle in the gripper's TCP frame (`held_*`: zeros before the Pick-Up, then the bottle as its
//! marker shows it after the carry). Poses are `[x, y, z]` in m and a rotation vector in rad.
//!
//! ## Reward
//!
//! Step 1: `reward.pick_up_weight` times the Pick-Up's own reward (default weight 0). Step 2:
//! the Peg-in-Hole's reward (1 for an insertion, minus its force penalty if configured).
//!
//! ## Episode end
//!
//! * Step 1 ends the episode (`terminated`) when the Pick-Up fails or the bottle leaves the fork
//!   during the carry (`info["carry_dropped"]`; then `success` is false and `failure_cause` is
//!   `carry_dropped`, the Pick-Up's own verdict left out); `truncated` when the physics diverged.
//! * Step 2 always ends it (`truncated` when the physics diverged).
//! * A step after the end is [`EnvError::ResetNeeded`]; [`BottleDeposit::step_stage`] names the
//!   stage it expects ([`EnvError::StageOrder`]).
//!
//! ## Info
//!
//! `stage` (`"pick_up"` or `"peg_in_hole"`: the step's), `params` (the whole physical action,
//! five components, in both steps), the step's action's own record (as `PickUp-v1`'s or
//! `PegInHole-v1`'s info: its `success`/`is_success`, failure cause, forces, perception and
//! truth), and `deposit_success`, true only once the insertion succeeded. After
//! step 1, `carry_dropped` and `carried_bottle_in_gripper` (the truth after the carry, the pose
//! step 2's `true_bottle_in_gripper` reports). At the episode's end `success` is the deposit's.
//!
//! ## Seeds
//!
//! Episode seed `s` (as in the one-step environments) draws the Pick-Up's perception exactly as
//! `PickUp` draws episode `s`, so step 1 is that environment's episode; the insertion's
//! perception comes from `derive_seed(s, 1)`.
//!
//! ## Version history
//!
//! * v0: the first version (presets `paper`, default, and `robot`).

mod config;
pub mod control;

pub use config::{DepositConfig, DepositReward, SECTIONS, route_shared};
pub use control::{BottleDepositControl, CarryReport, DepositControlConfig, DepositControlInfo};

use crate::env_api::{Env, Step};
use crate::episode::Snapshot;
use crate::error::{EnvError, Result};
use crate::math::{POSE_HIGH, POSE_LOW, PoseRecord, pose_names};
use crate::param_env::{ParamTask, frame_stride};
use crate::peg_in_hole::{PegInHoleDraw, PegInHoleInfo, PegInHolePerception, PegInHoleTask};
use crate::pick_up::{PickUpDraw, PickUpInfo, PickUpPerception, PickUpTask};
use crate::record::{Record, ToRecord};
use crate::render::{Scene, ViewTarget};
use crate::rng::{EpisodeSeeds, derive_seed};
use crate::spaces::BoxSpace;

/// The deposit's two steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Step 1: the Pick-Up.
    PickUp,
    /// Step 2: the Peg-in-Hole.
    PegInHole,
}

impl Stage {
    /// The name in infos and errors.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::PickUp => "pick_up",
            Self::PegInHole => "peg_in_hole",
        }
    }
}

/// Where a deposit episode stands.
enum State {
    /// No episode running: reset first.
    Idle,
    /// Waiting for the Pick-Up.
    PickUp {
        seed: u64,
        observation: Vec<f64>,
        perception: PickUpPerception,
        draw: PickUpDraw,
    },
    /// Waiting for the insertion, the bottle carried.
    PegInHole {
        observation: Vec<f64>,
        perception: PegInHolePerception,
        draw: PegInHoleDraw,
    },
}

impl State {
    fn stage(&self) -> Option<Stage> {
        match self {
            Self::Idle => None,
            Self::PickUp { .. } => Some(Stage::PickUp),
            Self::PegInHole { .. } => Some(Stage::PegInHole),
        }
    }
}

/// What a deposit's reset reports: the Pick-Up's perception and truth.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositStart {
    /// The Pick-Up's perception (as `PickUp`'s reset info).
    pub pick_up: PickUpPerception,
}

/// What a deposit's step reports.
#[derive(Debug, Clone, PartialEq)]
pub enum DepositInfo {
    /// Step 1: the Pick-Up's info, and the carry's result when the bottle was held.
    PickUp {
        /// The whole physical action the step was given (five components).
        action: Vec<f64>,
        /// The Pick-Up's own info.
        info: PickUpInfo,
        /// The bottle left the fork during the carry.
        carry_dropped: bool,
        /// Where the bottle rests in the gripper's TCP frame after the carry (`None` when the
        /// Pick-Up failed or the bottle dropped).
        carried_bottle_in_gripper: Option<PoseRecord>,
    },
    /// Step 2: the Peg-in-Hole's info.
    PegInHole {
        /// The whole physical action the step was given (five components).
        action: Vec<f64>,
        /// The Peg-in-Hole's own info.
        info: PegInHoleInfo,
    },
}

impl DepositInfo {
    /// The whole deposit succeeded: the insertion did.
    pub fn deposit_success(&self) -> bool {
        matches!(self, Self::PegInHole { info, .. } if info.outcome.success)
    }
}

impl ToRecord for DepositStart {
    fn write_record(&self, r: &mut Record) {
        r.text("stage", Stage::PickUp.as_str()).part(&self.pick_up);
    }
}

/// `params` is the whole five-component action in both steps (not the step's own part, as the
/// actions' own infos have it), so that a vector environment's sub-environments at different
/// stages report one shape.
impl ToRecord for DepositInfo {
    fn write_record(&self, r: &mut Record) {
        let (stage, action, own) = match self {
            Self::PickUp { action, info, .. } => (Stage::PickUp, action, info.to_record()),
            Self::PegInHole { action, info } => (Stage::PegInHole, action, info.to_record()),
        };
        // A bottle dropped on the carry ends the deposit as a failure, whatever the Pick-Up was.
        let dropped = matches!(
            self,
            Self::PickUp {
                carry_dropped: true,
                ..
            }
        );
        let verdict: &[&str] = if dropped {
            &["params", "success", "is_success", "failure_cause"]
        } else {
            &["params"]
        };
        r.text("stage", stage.as_str())
            .vector("params", action)
            .extend_except(&own, verdict);
        if dropped {
            r.success(false).text("failure_cause", control::CARRY_DROPPED);
        }
        if let Self::PickUp {
            carry_dropped,
            carried_bottle_in_gripper,
            ..
        } = self
        {
            r.bool("carry_dropped", *carry_dropped);
            if let Some(pose) = carried_bottle_in_gripper {
                r.pose("carried_bottle_in_gripper", pose);
            }
        }
        r.bool("deposit_success", self.deposit_success());
    }
}

crate::record::serialize_as_record!(DepositStart, DepositInfo);

/// The bottle deposit: Pick-Up, carry and Peg-in-Hole as one two-step episode (module docs).
pub struct BottleDeposit {
    config: DepositConfig,
    pick_up: PickUpTask,
    peg_in_hole: PegInHoleTask,
    action_space: BoxSpace,
    observation_space: BoxSpace,
    seeds: EpisodeSeeds,
    state: State,
    /// The stage whose action ran last since the reset: its recording is what there is to show.
    shown: Option<Stage>,
}

/// The deposit's one-step action: the Pick-Up's parameters, then the Peg-in-Hole's.
fn params_space(pick_up: &PickUpTask, peg_in_hole: &PegInHoleTask) -> BoxSpace {
    let (a, b) = (ParamTask::action_space(pick_up), ParamTask::action_space(peg_in_hole));
    BoxSpace {
        names: [a.names.as_slice(), b.names.as_slice()].concat(),
        low: [a.low.as_slice(), b.low.as_slice()].concat(),
        high: [a.high.as_slice(), b.high.as_slice()].concat(),
    }
}

/// The observation's `held_*` block before anything is held.
const NOTHING_HELD: [f64; 6] = [0.0; 6];

impl BottleDeposit {
    /// Builds the deposit: validates `config` and builds both actions' scenes.
    pub fn new(config: DepositConfig) -> Result<Self> {
        config.validate()?;
        let pick_up = PickUpTask::new(config.pick_up.clone())?;
        let peg_in_hole = PegInHoleTask::new(config.peg_in_hole.clone())?;
        let action_space = params_space(&pick_up, &peg_in_hole);
        let mut names = vec!["stage"];
        names.extend(pose_names!("target", "held"));
        let pose = |v: [f64; 6]| [v, v].concat();
        let observation_space = BoxSpace {
            names,
            low: [vec![0.0], pose(POSE_LOW)].concat(),
            high: [vec![1.0], pose(POSE_HIGH)].concat(),
        };
        Ok(Self {
            config,
            pick_up,
            peg_in_hole,
            action_space,
            observation_space,
            seeds: EpisodeSeeds::default(),
            state: State::Idle,
            shown: None,
        })
    }

    /// The configuration the deposit was built from.
    pub fn config(&self) -> &DepositConfig {
        &self.config
    }

    /// The Pick-Up's task (its scene, truth and what-if tools).
    pub fn pick_up(&self) -> &PickUpTask {
        &self.pick_up
    }

    /// The Peg-in-Hole's task.
    pub fn peg_in_hole(&self) -> &PegInHoleTask {
        &self.peg_in_hole
    }

    /// The stage the running episode waits for (`None`: reset first).
    pub fn stage(&self) -> Option<Stage> {
        self.state.stage()
    }

    /// Runs `stage`'s own parameters (`[h_pu_m, x_pu_m, phi_pu_rad]` or `[x_pih_m, phi_pih_rad]`):
    /// [`Env::step`] with the other stage's components left out. Errors with
    /// [`EnvError::StageOrder`] when the episode waits for the other stage (or for a reset).
    pub fn step_stage(&mut self, stage: Stage, params: &[f64]) -> Result<Step<DepositInfo>> {
        let waiting = self.state.stage();
        if waiting != Some(stage) {
            return Err(EnvError::StageOrder {
                got: stage.as_str(),
                expected: waiting.map_or("a reset", Stage::as_str),
            });
        }
        let (at, space) = match stage {
            Stage::PickUp => (0, ParamTask::action_space(&self.pick_up)),
            Stage::PegInHole => (3, ParamTask::action_space(&self.peg_in_hole)),
        };
        space.check(params)?;
        // The other stage's components at the box's centre: valid, and unread.
        let a = &self.action_space;
        let mut action: Vec<f64> = a.low.iter().zip(&a.high).map(|(l, h)| 0.5 * (l + h)).collect();
        action[at..at + params.len()].copy_from_slice(params);
        self.step(&action)
    }

    fn observation(stage: Stage, target: &[f64], held: &[f64]) -> Vec<f64> {
        let flag = if stage == Stage::PickUp { 0.0 } else { 1.0 };
        [&[flag][..], target, held].concat()
    }

    /// Step 1: the Pick-Up, then the carry.
    fn run_pick_up(
        &mut self,
        action: &[f64],
        seed: u64,
        observation: Vec<f64>,
        perception: PickUpPerception,
        draw: &PickUpDraw,
    ) -> Step<DepositInfo> {
        let params = &action[..3];
        let (outcome, held, tilt) = self.pick_up.execute_holding(params, draw);
        self.shown = Some(Stage::PickUp);
        let diverged = outcome.diverged;
        let reward = if diverged {
            0.0
        } else {
            self.config.reward.pick_up_weight * self.pick_up.reward(&outcome)
        };
        let held_ok = outcome.success;
        let info = PickUpTask::info(params, perception, outcome);
        let carried = if held_ok {
            self.peg_in_hole.carry(&held, &tilt)
        } else {
            None
        };
        let Some(carried) = carried else {
            return Step {
                observation,
                reward,
                terminated: !diverged,
                truncated: diverged,
                info: DepositInfo::PickUp {
                    action: action.to_vec(),
                    info,
                    carry_dropped: held_ok,
                    carried_bottle_in_gripper: None,
                },
            };
        };
        let carried_pose = PoseRecord::from(carried.bottle_in_gripper());
        let (target, perception, draw) = self.peg_in_hole.draw_carried(derive_seed(seed, 1), carried);
        let observation = Self::observation(
            Stage::PegInHole,
            &target,
            &perception.perceived_bottle_in_gripper.to_array(),
        );
        self.state = State::PegInHole {
            observation: observation.clone(),
            perception,
            draw,
        };
        Step {
            observation,
            reward,
            terminated: false,
            truncated: false,
            info: DepositInfo::PickUp {
                action: action.to_vec(),
                info,
                carry_dropped: false,
                carried_bottle_in_gripper: Some(carried_pose),
            },
        }
    }
}

impl Env for BottleDeposit {
    type ResetInfo = DepositStart;
    type StepInfo = DepositInfo;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, DepositStart)> {
        let seed = self.seeds.next(seed);
        let (target, perception, draw) = self.pick_up.draw(seed);
        let observation = Self::observation(Stage::PickUp, &target, &NOTHING_HELD);
        let start = DepositStart {
            pick_up: perception.clone(),
        };
        self.state = State::PickUp {
            seed,
            observation: observation.clone(),
            perception,
            draw,
        };
        self.shown = None;
        Ok((observation, start))
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<DepositInfo>> {
        self.action_space.check(action)?;
        match std::mem::replace(&mut self.state, State::Idle) {
            State::Idle => Err(EnvError::ResetNeeded),
            State::PickUp {
                seed,
                observation,
                perception,
                draw,
            } => Ok(self.run_pick_up(action, seed, observation, perception, &draw)),
            State::PegInHole {
                observation,
                perception,
                draw,
            } => {
                let params = &action[3..];
                let outcome = self.peg_in_hole.execute(params, &draw);
                self.shown = Some(Stage::PegInHole);
                let diverged = PegInHoleTask::diverged(&outcome);
                let reward = if diverged {
                    0.0
                } else {
                    self.peg_in_hole.reward(&outcome)
                };
                Ok(Step {
                    observation,
                    reward,
                    terminated: !diverged,
                    truncated: diverged,
                    info: DepositInfo::PegInHole {
                        action: action.to_vec(),
                        info: PegInHoleTask::info(params, perception, outcome),
                    },
                })
            }
        }
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
}

impl crate::stream::Resumable for BottleDeposit {
    fn stream_state(&self) -> crate::stream::StreamState {
        self.seeds.state(!matches!(self.state, State::Idle))
    }

    /// A running deposit comes back at its Pick-Up: the same episode, drawn again (its
    /// insertion's world is the physics' result of a step a copy has not taken).
    fn restore_stream(&mut self, state: crate::stream::StreamState) -> Result<Option<Vec<f64>>> {
        self.state = State::Idle;
        self.shown = None;
        let redraw;
        (self.seeds, redraw) = EpisodeSeeds::resume(state);
        Ok(if redraw { Some(self.reset(None)?.0) } else { None })
    }
}

impl Scene for BottleDeposit {
    fn frames(&self) -> Vec<Snapshot> {
        let recorded: &[Snapshot] = match self.shown {
            Some(Stage::PickUp) => self.pick_up.recording().frames(),
            Some(Stage::PegInHole) => self.peg_in_hole.recording().frames(),
            None => &[],
        };
        if !recorded.is_empty() {
            return recorded.to_vec();
        }
        match self.state.stage() {
            Some(Stage::PegInHole) => vec![self.peg_in_hole.idle_snapshot()],
            _ => vec![self.pick_up.idle_snapshot()],
        }
    }

    fn view_target(&self) -> ViewTarget {
        // The view follows what `frames` shows: the stage that ran last, else the one waiting.
        match self.shown.or(self.state.stage()) {
            Some(Stage::PegInHole) => self.peg_in_hole.view_target(),
            _ => self.pick_up.view_target(),
        }
    }

    fn set_frame_rate(&mut self, fps: Option<f64>) -> Result<Option<f64>> {
        // Both actions run on the same physics step (one scene).
        let dt = self.pick_up.dt_s();
        let every = fps.map(|f| frame_stride(f, dt)).transpose()?;
        self.pick_up.recording_mut().set_every(every);
        self.peg_in_hole.recording_mut().set_every(every);
        Ok(every.map(|e| 1.0 / (f64::from(e) * dt)))
    }
}
