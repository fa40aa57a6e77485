//! The bottle deposit in closed loop: [`PickUpControl`](crate::PickUpControl), the carry and
//! [`PegInHoleControl`](crate::PegInHoleControl) as one episode of TCP deltas.
//!
//! ## Description
//!
//! The episode starts as `PickUpControl`'s episode of its seed and runs it step by step (the
//! same draws, start, rules and physics). On the step the Pick-Up succeeds (the bottle 0.15 m up,
//! held 0.2 s), the bottle is carried to the crate as in [`BottleDeposit`](super::BottleDeposit):
//! from where *this* episode's physics left it in the fork and the fork's tilt at that moment,
//! the fork turns back to level, the bottle settles in the slot and the fingers close on it. The
//! same step then starts `PegInHoleControl`'s episode with that bottle, perceived through its
//! marker (`peg_in_hole.noise.bottle`), and returns its first observation. The insertion runs to
//! its own end.
//!
//! ## Action space
//!
//! The control environments' six TCP deltas ([`crate::control`]), in both stages.
//!
//! ## Observation space
//!
//! | components | names | unit |
//! |---|---|---|
//! | 1 | `stage` | 0 during the Pick-Up, 1 during the insertion |
//! | 6 | `target_x_m` … `target_rz_rad` | m, rad: the perceived bottle, then the perceived hole, in the TCP command's frame |
//! | 6 | `held_x_m` … `held_rz_rad` | m, rad: zeros, then the perceived bottle in the TCP frame (its marker) |
//! | 6 | `prev_dx` … `prev_rz` | the previous action, normalized (0 at each stage's start) |
//! | 1 | `elapsed_fraction` | the stage's simulated time over `control.time_limit_s` (0 at each stage's start) |
//! | 6 (`obs_mode = "state+ft"`) | `ft_fx_n` … `ft_tz_nm` | N, N·m: the wrist's reading |
//!
//! This is each stage's own observation with the `stage` flag in front and the Pick-Up's
//! missing `held_*` block as zeros. `info["privileged"]` is laid out alike (`true_target_*`,
//! `true_held_*`, the noiseless wrist, the step's largest force).
//!
//! ## Reward
//!
//! The stage's own control reward (`control.reward_mode`), the Pick-Up's scaled by
//! `reward.pick_up_weight` (default 0: the episode's return is the insertion's). With the dense
//! reward, a Pick-Up that ends the episode without a carried bottle (failed, timed out, or
//! dropped on the carry) also costs the insertion's worst step for every step of the insertion's
//! time limit: the control environments' rule that ending early by failing never pays, applied
//! to the stage the failure skips. Not when the physics diverged: that step's reward is 0, as in
//! the control environments.
//!
//! ## Episode end
//!
//! * The Pick-Up's stage ends as `PickUpControl`'s episode would, and a failure there (or a
//!   bottle dropped on the carry: `info["carry_dropped"]`, `failure_cause = "carry_dropped"`,
//!   `success` false) ends the deposit: `terminated`, or
//!   `truncated` at its time limit or when the physics diverged.
//! * The insertion's stage ends the deposit as `PegInHoleControl`'s episode would.
//! * Each stage has its own clock (`control.time_limit_s`): the episode lasts at most twice it.
//! * A step after the end is [`EnvError::ResetNeeded`].
//!
//! ## Info
//!
//! `stage` (the step's: `"pick_up"` or `"peg_in_hole"`), the stage's control info
//! ([`ControlInfo`]: `success` is the stage's), and `deposit_success`, true only on the step
//! the insertion succeeds. On the step that hands over, the observation and `info["privileged"]`
//! are the insertion's first state (what the policy and a critic see next); the rest of the
//! info is the Pick-Up's last step. On the step the Pick-Up succeeds, also `carry_dropped`, and after a
//! carry `carried_bottle_in_gripper` (the truth) and the insertion's perception (as
//! `PegInHoleControl`'s reset info: `seed`, `true_hole`, `perceived_hole`, ...). At the
//! episode's end `success` (and `is_success`) is the deposit's.
//!
//! ## Seeds
//!
//! Episode seed `s` runs `PickUpControl`'s episode `s`, and the insertion is
//! `PegInHoleControl`'s episode `derive_seed(s, 1)` with the carried bottle, as in the one-step
//! deposit.
//!
//! ## Version history
//!
//! * v0: the first version.

use crate::control::{ControlConfig, ControlEnv, ControlInfo, DIVERGED, RewardMode};
use crate::env_api::{Env, Step};
use crate::episode::Snapshot;
use crate::error::{EnvError, Result};
use crate::math::{PoseRecord, pose_names};
use crate::param_env::ParamTask;
use crate::peg_in_hole::{PegInHolePerception, PegInHoleTask};
use crate::pick_up::PickUpTask;
use crate::record::{Record, ToRecord};
use crate::render::{Scene, ViewTarget};
use crate::rng::{EpisodeSeeds, derive_seed};
use crate::spaces::BoxSpace;

use super::{DepositConfig, DepositStart, Stage};

/// The closed-loop deposit's configuration: the deposit's tables and the `[control]` table of
/// both stages. Its TOML parser ([`ControlConfig::from_toml_str`]) takes the deposit's tables as
/// they are (`[pick_up.scene]`, `[peg_in_hole.scene]`); a document with shared top-level
/// `scene`, `robot` or `noise` tables goes through [`route_shared`](super::route_shared) first,
/// as the Python keywords do.
pub type DepositControlConfig = ControlConfig<DepositConfig>;

/// What the carry did, reported on the step the Pick-Up succeeded.
#[derive(Debug, Clone, PartialEq)]
pub enum CarryReport {
    /// The bottle left the fork on the way.
    Dropped,
    /// The bottle arrived in the fingers.
    Carried {
        /// Its rest in the gripper's TCP frame after the carry.
        bottle_in_gripper: PoseRecord,
        /// The insertion's perception, as `PegInHoleControl`'s reset reports it.
        peg_in_hole: Box<PegInHolePerception>,
    },
}

/// What a closed-loop deposit's step reports.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositControlInfo {
    /// The stage the step ran.
    pub stage: Stage,
    /// The stage's control info.
    pub control: ControlInfo,
    /// The carry, on the step the Pick-Up succeeded.
    pub carry: Option<CarryReport>,
}

impl DepositControlInfo {
    /// The whole deposit succeeded at this step: the insertion did.
    pub fn deposit_success(&self) -> bool {
        self.stage == Stage::PegInHole && self.control.success
    }
}

impl ToRecord for DepositControlInfo {
    fn write_record(&self, r: &mut Record) {
        r.text("stage", self.stage.as_str()).part(&self.control);
        match &self.carry {
            None => {}
            Some(CarryReport::Dropped) => {
                r.bool("carry_dropped", true);
            }
            Some(CarryReport::Carried {
                bottle_in_gripper,
                peg_in_hole,
            }) => {
                r.bool("carry_dropped", false)
                    .pose("carried_bottle_in_gripper", bottle_in_gripper)
                    .part(peg_in_hole.as_ref());
            }
        }
        r.bool("deposit_success", self.deposit_success());
    }
}

crate::record::serialize_as_record!(DepositControlInfo);

/// Where a closed-loop deposit stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// No episode: reset first.
    Idle,
    /// The Pick-Up runs (episode seed `seed`).
    PickUp { seed: u64 },
    /// The insertion runs.
    PegInHole,
    /// The episode ended in `stage` (what the renderer shows): reset first.
    Done(Stage),
}

/// The bottle deposit in closed loop (module docs).
pub struct BottleDepositControl {
    config: DepositControlConfig,
    pick_up: ControlEnv<PickUpTask>,
    peg_in_hole: ControlEnv<PegInHoleTask>,
    observation_space: BoxSpace,
    /// The one-step deposit's action, which the primitive takes.
    params_space: BoxSpace,
    privileged_names: Vec<&'static str>,
    seeds: EpisodeSeeds,
    phase: Phase,
}

/// The failure cause of a deposit whose bottle left the fork on the carry.
pub const CARRY_DROPPED: &str = "carry_dropped";

/// The Pick-Up's missing `held_*` block.
const NOTHING_HELD: [f64; 6] = [0.0; 6];

impl BottleDepositControl {
    /// Builds the deposit: validates the deposit's tables (as [`BottleDeposit`](super::BottleDeposit)
    /// does) and the loop's, and builds both stages.
    pub fn new(config: DepositControlConfig) -> Result<Self> {
        config.task.validate()?;
        let control = config.control;
        let pick_up = ControlEnv::<PickUpTask>::new(ControlConfig {
            task: config.task.pick_up.clone(),
            control,
        })?;
        let peg_in_hole = ControlEnv::<PegInHoleTask>::new(ControlConfig {
            task: config.task.peg_in_hole.clone(),
            control,
        })?;
        // The insertion's observation is `target` (the hole), `held` (the bottle) and the loop's
        // own components, which both stages share.
        let own = peg_in_hole.observation_space();
        let mut names = vec!["stage"];
        names.extend(pose_names!("target", "held"));
        names.extend(&own.names[12..]);
        let observation_space = BoxSpace {
            names,
            low: [&[0.0][..], &own.low].concat(),
            high: [&[1.0][..], &own.high].concat(),
        };
        let mut privileged_names = pose_names!("true_target", "true_held").to_vec();
        privileged_names.extend(&peg_in_hole.privileged_names()[12..]);
        // `layout` puts the Pick-Up's own components after its target where the insertion has them.
        debug_assert_eq!(pick_up.observation_space().names[6..], own.names[12..]);
        let params_space = super::params_space(pick_up.task(), peg_in_hole.task());
        Ok(Self {
            config,
            pick_up,
            peg_in_hole,
            observation_space,
            params_space,
            privileged_names,
            seeds: EpisodeSeeds::default(),
            phase: Phase::Idle,
        })
    }

    /// The configuration in force.
    pub fn config(&self) -> &DepositControlConfig {
        &self.config
    }

    /// The Pick-Up's stage (its task and live episode).
    pub fn pick_up(&self) -> &ControlEnv<PickUpTask> {
        &self.pick_up
    }

    /// The insertion's stage.
    pub fn peg_in_hole(&self) -> &ControlEnv<PegInHoleTask> {
        &self.peg_in_hole
    }

    /// The stage the running episode is in (`None`: reset first).
    pub fn stage(&self) -> Option<Stage> {
        match self.phase {
            Phase::PickUp { .. } => Some(Stage::PickUp),
            Phase::PegInHole => Some(Stage::PegInHole),
            Phase::Idle | Phase::Done(_) => None,
        }
    }

    /// The stage whose world there is to show: the running one, else the one the episode ended
    /// in (the Pick-Up's idle scene before the first reset).
    fn shown(&self) -> Stage {
        match self.phase {
            Phase::Idle | Phase::PickUp { .. } => Stage::PickUp,
            Phase::PegInHole => Stage::PegInHole,
            Phase::Done(stage) => stage,
        }
    }

    /// The names of `info["privileged"]`'s components.
    pub fn privileged_names(&self) -> &[&'static str] {
        &self.privileged_names
    }

    /// The physical actions with which the paper's primitive runs the current stage from its
    /// start, `params` the deposit's whole one-step action (`[h_pu_m, x_pu_m, phi_pu_rad,
    /// x_pih_m, phi_pih_rad]`, as [`BottleDeposit`](super::BottleDeposit)'s) of which the stage
    /// reads its own part.
    ///
    /// # Errors
    /// [`EnvError::ResetNeeded`] unless a stage has just started, [`EnvError::ActionShape`]
    /// when `params` is not five components, [`EnvError::InvalidAction`] when one is outside
    /// the one-step action space.
    pub fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>> {
        self.params_space.check(params)?;
        let at = ParamTask::action_space(self.pick_up.task()).dim();
        match self.phase {
            Phase::PickUp { .. } => self.pick_up.primitive_actions(&params[..at]),
            Phase::PegInHole => self.peg_in_hole.primitive_actions(&params[at..]),
            Phase::Idle | Phase::Done(_) => Err(EnvError::ResetNeeded),
        }
    }

    /// A stage's observation (or privileged vector) in the deposit's layout: the `stage` flag
    /// (observations only), then for the Pick-Up its target, zeros for `held`, and the rest.
    fn layout(stage: Stage, flag: bool, own: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(own.len() + 7);
        if flag {
            out.push(if stage == Stage::PickUp { 0.0 } else { 1.0 });
        }
        match stage {
            Stage::PickUp => {
                out.extend(&own[..6]);
                out.extend(NOTHING_HELD);
                out.extend(&own[6..]);
            }
            Stage::PegInHole => out.extend(own),
        }
        out
    }

    /// `step` of `stage` in the deposit's layout.
    fn relayout(stage: Stage, mut step: Step<ControlInfo>, carry: Option<CarryReport>) -> Step<DepositControlInfo> {
        step.info.privileged = Self::layout(stage, false, &step.info.privileged);
        Step {
            observation: Self::layout(stage, true, &step.observation),
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            info: DepositControlInfo {
                stage,
                control: step.info,
                carry,
            },
        }
    }

    /// A Pick-Up's step: the stage's own, and on its success the carry and the insertion's start.
    fn step_pick_up(&mut self, seed: u64, action: &[f64]) -> Result<Step<DepositControlInfo>> {
        let mut step = self.pick_up.step(action)?;
        step.reward *= self.config.task.reward.pick_up_weight;
        if !(step.terminated || step.truncated) {
            return Ok(Self::relayout(Stage::PickUp, step, None));
        }
        let mut carry = None;
        if step.info.success {
            let world = self.pick_up.episode().expect("a running Pick-Up").world();
            let (held, tilt) = self.pick_up.task().held_in_fork(world);
            if let Some(carried) = self.peg_in_hole.task().carry(&held, &tilt) {
                let pose = PoseRecord::from(carried.bottle_in_gripper());
                let insertion = derive_seed(seed, 1);
                let (_, perception, draw) = self.peg_in_hole.task().draw_carried(insertion, carried);
                let (observation, perception, privileged) = self.peg_in_hole.start(insertion, perception, draw);
                self.phase = Phase::PegInHole;
                let mut out = Self::relayout(
                    Stage::PickUp,
                    step,
                    Some(CarryReport::Carried {
                        bottle_in_gripper: pose,
                        peg_in_hole: Box::new(perception),
                    }),
                );
                // What the policy and a critic see next: the insertion's first state.
                out.observation = Self::layout(Stage::PegInHole, true, &observation);
                out.info.control.privileged = privileged;
                out.terminated = false;
                return Ok(out);
            }
            carry = Some(CarryReport::Dropped);
            // The Pick-Up succeeded, the deposit did not: the episode ends as a failure.
            step.info.success = false;
            step.info.failure_cause = CARRY_DROPPED;
            step.terminated = true;
        }
        self.phase = Phase::Done(Stage::PickUp);
        let s = &self.config.control;
        if s.reward_mode == RewardMode::Dense && step.info.failure_cause != DIVERGED {
            // The insertion never runs: its whole time limit at the worst cost (module docs).
            let insertion_steps = (s.time_limit_s * s.control_hz).round();
            step.reward -= s.dense.max_cost() * insertion_steps;
        }
        Ok(Self::relayout(Stage::PickUp, step, carry))
    }
}

impl crate::control::PrimitiveActions for BottleDepositControl {
    fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>> {
        BottleDepositControl::primitive_actions(self, params)
    }
}

impl Env for BottleDepositControl {
    type ResetInfo = DepositStart;
    type StepInfo = DepositControlInfo;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, DepositStart)> {
        let seed = self.seeds.next(seed);
        self.peg_in_hole.end_episode();
        let (_, perception, draw) = self.pick_up.task().draw(seed);
        let (observation, perception, _) = self.pick_up.start(seed, perception, draw);
        self.phase = Phase::PickUp { seed };
        Ok((
            Self::layout(Stage::PickUp, true, &observation),
            DepositStart { pick_up: perception },
        ))
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<DepositControlInfo>> {
        match self.phase {
            Phase::Idle | Phase::Done(_) => {
                // The action is checked first, as in every environment.
                self.pick_up.action_space().check(action)?;
                Err(EnvError::ResetNeeded)
            }
            Phase::PickUp { seed } => self.step_pick_up(seed, action),
            Phase::PegInHole => {
                let step = self.peg_in_hole.step(action)?;
                if step.terminated || step.truncated {
                    self.phase = Phase::Done(Stage::PegInHole);
                }
                Ok(Self::relayout(Stage::PegInHole, step, None))
            }
        }
    }

    fn action_space(&self) -> &BoxSpace {
        self.pick_up.action_space()
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
}

impl crate::stream::Resumable for BottleDepositControl {
    fn stream_state(&self) -> crate::stream::StreamState {
        // As the control environments: an episode is running from its reset, ended or not.
        self.seeds.state(self.phase != Phase::Idle)
    }

    /// Between episodes, as the control environments: a running episode's physics is not part
    /// of the state, so the restored deposit needs a reset, which draws the stream's next one.
    fn restore_stream(&mut self, state: crate::stream::StreamState) -> Result<Option<Vec<f64>>> {
        self.pick_up.end_episode();
        self.peg_in_hole.end_episode();
        self.phase = Phase::Idle;
        self.seeds = EpisodeSeeds::at((state.base, state.next_index));
        Ok(None)
    }
}

impl Scene for BottleDepositControl {
    fn frames(&self) -> Vec<Snapshot> {
        match self.shown() {
            Stage::PickUp => self.pick_up.frames(),
            Stage::PegInHole => self.peg_in_hole.frames(),
        }
    }

    fn view_target(&self) -> ViewTarget {
        match self.shown() {
            Stage::PickUp => self.pick_up.view_target(),
            Stage::PegInHole => self.peg_in_hole.view_target(),
        }
    }

    fn set_frame_rate(&mut self, fps: Option<f64>) -> Result<Option<f64>> {
        self.pick_up.set_frame_rate(fps)?;
        self.peg_in_hole.set_frame_rate(fps)
    }
}
