//! Differential inverse kinematics as a QP per control step, after mink and pink (reference §3.1),
//! solved by clarabel.
//!
//! At configuration `q` with the TCP at `T(q)` and a target pose `T*` for the end of the step of
//! length `dt`, the joint displacement `Δq` minimises
//!
//! ```text
//! ½‖W (J Δq − e)‖²  +  ½ (damping + λ_LM ‖W e‖²) ‖Δq‖²  +  ½ w_post ‖Δq − (q_ref − q)‖²
//! subject to  max(−q̇_max dt, g (q_min − q))  ≤  Δq  ≤  min(q̇_max dt, g (q_max − q))
//! ```
//!
//! - `e = [p* − p; log(R* Rᵀ)]`, the TCP's position error and rotation vector in the world frame,
//!   is `v_des · dt`: the twist that reaches the target within the step (task gain 1, mink's
//!   default). `J` is [`Ur5::jacobian`], linear rows at the TCP point. mink's frame task uses the
//!   SE(3) logarithm instead; the two agree to first order, and this decoupled form is the one
//!   whose residual is the reported one.
//! - `W = diag(position_cost ×3, orientation_cost ×3)`: 1 m of position error weighs as much as
//!   1 rad of orientation error by default.
//! - `damping` (Tikhonov) keeps the Hessian positive definite at singularities (the stretched arm,
//!   wrist 2 at 0); `λ_LM ‖W e‖²` is mink's error-scaled Levenberg-Marquardt term: large steps are
//!   damped, converged ones are not. Neither biases the solution: they make a step fall short by
//!   `damping / σ²` of its motion (σ a singular value of `WJ`; a few per cent for a regular
//!   pose), which the next steps make up.
//! - The posture term pulls towards `q_ref`. With six joints and a six-dimensional task it has no
//!   null space to act in: at convergence `JᵀW²e = w_post (q − q_ref)`, a TCP bias of up to
//!   `w_post ‖q_ref − q‖ / σ_min` (millimetres for pink's 1e-3), which is why it is off by
//!   default ([`IkConfig::posture_cost`]).
//! - The bounds are mink's velocity limit and configuration limit with gain `g` (0.95 by
//!   default), so a joint approaches its position limit geometrically and `q + Δq` never crosses
//!   it.
//!
//! The QP's numerics (scaling, clarabel's settings, the active-set polish) are in `qp.rs`. A step
//! reports the residual between `T(q + Δq)` (exact forward kinematics, not the linearisation) and
//! the target; [`DiffIk::step`] turns a residual above [`IkConfig::max_residual_m`] or
//! [`IkConfig::max_residual_deg`] into [`IkError::Unreachable`], naming the joint whose limit
//! bound the step, if one did.
//!
//! ```
//! use bottlegym_env::robot::{DiffIk, IkConfig, JointVector, Ur5, Ur5Variant};
//! use bottlegym_env::math::Iso;
//! let arm = Ur5::new(Ur5Variant::Cb3);
//! let ik = DiffIk::new(&IkConfig::default()).unwrap();
//! let q = JointVector::new(0.3, -1.2, 1.5, -1.9, -1.57, 0.4);
//! // 1 mm up within a 4 ms control step.
//! let target = Iso::translation(0.0, 0.0, 0.001) * arm.tcp_pose(&q);
//! let step = ik.step(&arm, &q, &target, 0.004).unwrap();
//! assert!(step.residual_m < 3e-5); // the damping's lag: a few per cent of the step
//! let next = ik.step(&arm, &step.q, &target, 0.004).unwrap();
//! assert!(next.residual_m < 1e-6); // made up in the next step
//! assert!(step.dq.iter().all(|d| d.abs() <= std::f64::consts::PI * 0.004));
//! ```

use std::fmt;

use serde::{Deserialize, Serialize};

use super::qp::{Active, Hessian, solve_box_qp};
use super::ur5::{JOINT_NAMES, JointVector, N_JOINTS, Ur5};
use crate::error::{Result, check_positive, check_range, config_error};
use crate::math::{Iso, Vec3};

/// The IK's weights, damping, limit gain and residual thresholds (the `[robot.ik]` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct IkConfig {
    /// Weight of the TCP's position error (1/m). SRC: mink `arm_ur5e.py` and pink `arm_ur5.py`,
    /// `FrameTask(position_cost=1)`.
    pub position_cost: f64,
    /// Weight of the TCP's orientation error (1/rad). SRC: the same examples,
    /// `orientation_cost=1`.
    pub orientation_cost: f64,
    /// Levenberg-Marquardt damping, scaled by the squared weighted error. SRC: the same examples,
    /// `lm_damping=1`.
    pub lm_damping: f64,
    /// Tikhonov damping on `‖Δq‖²`; must be positive so that the Hessian is positive definite at
    /// singularities. SRC: mink `arm_ur5e.py`, `damping=1e-3`.
    pub damping: f64,
    /// Weight of the posture term. EST: 0 (off). pink's `arm_ur5.py` uses 1e-3, which with six
    /// joints and a six-dimensional task biases the TCP: measured 1.4 mm at 1e-3 and 1.5 µm at
    /// 1e-6 for a 5 cm move (see the module docs). Set it for a redundant chain, or to prefer a
    /// posture when the task is weighted down.
    pub posture_cost: f64,
    /// The posture the posture term pulls towards (deg per joint). EST: the elbow-up "ready" pose
    /// `[0, -90, 90, -90, -90, 0]`, mid-range on every joint and away from singularities.
    pub posture_deg: [f64; N_JOINTS],
    /// Fraction of the distance to a position limit a step may cover. SRC: mink
    /// `ConfigurationLimit(gain=0.95)` (pink uses 0.5).
    pub limit_gain: f64,
    /// The largest TCP position residual after a step, or after converging, that still counts as
    /// reached (m). EST: 1 mm, under half the crate's 2.5 mm clearance.
    pub max_residual_m: f64,
    /// The largest TCP orientation residual that still counts as reached (deg). EST: 0.5°, a
    /// sixteenth of Peg-in-Hole's 8° tilt tolerance.
    pub max_residual_deg: f64,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            position_cost: 1.0,
            orientation_cost: 1.0,
            lm_damping: 1.0,
            damping: 1e-3,
            posture_cost: 0.0,
            posture_deg: [0.0, -90.0, 90.0, -90.0, -90.0, 0.0],
            limit_gain: 0.95,
            max_residual_m: 1e-3,
            max_residual_deg: 0.5,
        }
    }
}

impl IkConfig {
    /// Checks every field; `path` is the table's dotted path (`robot.ik`).
    pub(crate) fn validate(&self, path: &str) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        check_range(&f("position_cost"), self.position_cost, 0.0, 1e3)?;
        check_range(&f("orientation_cost"), self.orientation_cost, 0.0, 1e3)?;
        if self.position_cost == 0.0 && self.orientation_cost == 0.0 {
            return Err(config_error(
                &f("orientation_cost"),
                0,
                "position_cost and orientation_cost cannot both be 0: the TCP would not be driven",
            ));
        }
        check_range(&f("lm_damping"), self.lm_damping, 0.0, 1e3)?;
        check_positive(&f("damping"), self.damping, 1.0)?;
        check_range(&f("posture_cost"), self.posture_cost, 0.0, 1.0)?;
        for (i, q) in self.posture_deg.iter().enumerate() {
            check_range(&format!("{path}.posture_deg[{i}]"), *q, -360.0, 360.0)?;
        }
        check_positive(&f("limit_gain"), self.limit_gain, 1.0)?;
        check_positive(&f("max_residual_m"), self.max_residual_m, 0.1)?;
        check_positive(&f("max_residual_deg"), self.max_residual_deg, 10.0)
    }
}

/// Which kind of limit bound a joint in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// The joint's position limit (through the configuration-limit gain).
    Position,
    /// The joint's speed limit over the step.
    Velocity,
}

/// Which side of its range a limited joint is pressed against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitSide {
    /// The lower limit (the joint wants to turn further negative).
    Lower,
    /// The upper limit.
    Upper,
}

/// A joint whose limit bound the QP: the step would have gone further without it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimitingJoint {
    /// The joint's index, 0 = shoulder pan ([`JOINT_NAMES`]).
    pub joint: usize,
    /// Position or speed limit.
    pub kind: LimitKind,
    /// Which side.
    pub side: LimitSide,
}

impl LimitingJoint {
    /// The joint's name, e.g. `elbow`.
    pub fn name(&self) -> &'static str {
        JOINT_NAMES[self.joint]
    }
}

impl fmt::Display for LimitingJoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let side = match self.side {
            LimitSide::Lower => "lower",
            LimitSide::Upper => "upper",
        };
        let kind = match self.kind {
            LimitKind::Position => "position",
            LimitKind::Velocity => "speed",
        };
        write!(f, "joint {} ({}) at its {side} {kind} limit", self.joint, self.name())
    }
}

/// Why an IK step or solve has no acceptable answer. Never a panic: every input is checked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// A configuration, target or step length is NaN, infinite or out of range.
    #[error("invalid IK input: {what}")]
    InvalidInput {
        /// What was wrong, e.g. `dt_s = 0 must be finite and > 0`.
        what: String,
    },
    /// The start configuration lies outside the joint limits.
    #[error(
        "joint {joint} ({}) at {value_rad} rad is outside its limits [{lower_rad}, {upper_rad}] rad",
        JOINT_NAMES[*joint]
    )]
    OutsideLimits {
        /// The joint's index.
        joint: usize,
        /// Its angle.
        value_rad: f64,
        /// Its lower limit.
        lower_rad: f64,
        /// Its upper limit.
        upper_rad: f64,
    },
    /// Clarabel returned no solution (its status, e.g. `MaxIterations`, `NumericalError`).
    #[error("the IK QP was not solved: clarabel status {status}")]
    SolverFailed {
        /// Clarabel's `SolverStatus`, as its name.
        status: String,
    },
    /// The TCP stays farther from the target than the configured thresholds.
    #[error(
        "target unreachable: the TCP stays {} mm and {}° from it{}",
        fmt_g(residual_m * 1e3), fmt_g(residual_rad.to_degrees()), limit_suffix(limiting_joint)
    )]
    Unreachable {
        /// Position residual (m).
        residual_m: f64,
        /// Orientation residual (rad).
        residual_rad: f64,
        /// The joint whose limit held the TCP back, if one did.
        limiting_joint: Option<LimitingJoint>,
        /// The closest configuration found: the step's end, or where convergence stopped.
        closest: JointVector,
    },
}

fn fmt_g(x: f64) -> String {
    format!("{x:.3}")
}

fn limit_suffix(l: &Option<LimitingJoint>) -> String {
    l.map(|l| format!(", held back by {l}")).unwrap_or_default()
}

/// The TCP's pose error towards `target` in the world frame: position difference (m), then the
/// rotation vector of `R* Rᵀ` (rad).
pub fn pose_error(tcp: &Iso, target: &Iso) -> (Vec3, Vec3) {
    let dp = target.translation.vector - tcp.translation.vector;
    let dr = (target.rotation * tcp.rotation.inverse()).scaled_axis();
    (dp, dr)
}

/// One control step's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct IkStep {
    /// The joint displacement over the step (rad); `dq / dt` is the commanded joint velocity.
    pub dq: JointVector,
    /// The configuration at the end of the step, `q + dq` (rad).
    pub q: JointVector,
    /// The TCP at the end of the step (exact forward kinematics).
    pub tcp: Iso,
    /// Distance from the TCP to the target at the end of the step (m).
    pub residual_m: f64,
    /// Angle from the TCP's orientation to the target's at the end of the step (rad).
    pub residual_rad: f64,
    /// The limit that bound the step, position limits first, then the largest multiplier.
    pub limiting_joint: Option<LimitingJoint>,
    /// Clarabel's interior-point iterations.
    pub qp_iterations: u32,
}

/// The result of [`DiffIk::converge`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The configuration reached (rad).
    pub q: JointVector,
    /// Its TCP.
    pub tcp: Iso,
    /// Remaining position error (m).
    pub residual_m: f64,
    /// Remaining orientation error (rad).
    pub residual_rad: f64,
    /// QP steps taken.
    pub iterations: usize,
}

/// How [`DiffIk::converge`] iterates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergeOptions {
    /// The step length of each iteration (s): with the speed limits it is the trust region,
    /// `q̇_max · dt` per joint and iteration. Default 0.05 s, 9° per iteration at 180°/s.
    pub dt_s: f64,
    /// The most QP steps. Default 2000.
    pub max_iterations: usize,
    /// Success once the position residual is below this (m). Default 1e-10.
    pub tolerance_m: f64,
    /// ... and the orientation residual below this (rad). Default 1e-10.
    pub tolerance_rad: f64,
    /// Stop once no joint moves more than this in a step (rad): a local optimum, the closest
    /// reachable pose. Default 1e-11.
    pub stall_rad: f64,
}

impl Default for ConvergeOptions {
    fn default() -> Self {
        Self {
            dt_s: 0.05,
            max_iterations: 2000,
            tolerance_m: 1e-10,
            tolerance_rad: 1e-10,
            stall_rad: 1e-11,
        }
    }
}

/// The differential IK of one arm configuration set (weights, damping, thresholds).
#[derive(Debug, Clone, PartialEq)]
pub struct DiffIk {
    config: IkConfig,
    weights: [f64; N_JOINTS],
    posture: JointVector,
}

impl DiffIk {
    /// The IK with `config`'s settings (validated, errors name `robot.ik.*`).
    pub fn new(config: &IkConfig) -> Result<Self> {
        config.validate("robot.ik")?;
        let (p, o) = (config.position_cost, config.orientation_cost);
        Ok(Self {
            config: config.clone(),
            weights: [p, p, p, o, o, o],
            posture: JointVector::from_iterator(config.posture_deg.iter().map(|d| d.to_radians())),
        })
    }

    /// The settings.
    pub fn config(&self) -> &IkConfig {
        &self.config
    }

    /// One control step towards `target` (the TCP pose wanted at the end of the step) from `q`
    /// over `dt_s` seconds: the QP's displacement and the residual it leaves, whatever its size.
    pub fn qp_step(&self, arm: &Ur5, q: &JointVector, target: &Iso, dt_s: f64) -> std::result::Result<IkStep, IkError> {
        check_inputs(arm, q, target, dt_s)?;
        let (tcp, jacobian) = arm.tcp_pose_and_jacobian(q);
        let (dp, dr) = pose_error(&tcp, target);
        let error = JointVector::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        let w = JointVector::from(self.weights);
        let we = error.component_mul(&w);
        let wj = Hessian::from_fn(|i, j| w[i] * jacobian[(i, j)]);
        let c = &self.config;
        let diagonal = c.damping + c.lm_damping * we.norm_squared() + c.posture_cost;
        let h = wj.transpose() * wj + Hessian::identity() * diagonal;
        let gradient = -(wj.transpose() * we) - (self.posture - q) * c.posture_cost;

        let limits = arm.limits();
        let reach = limits.max_speed() * dt_s;
        let to_upper = (limits.upper() - q) * c.limit_gain;
        let to_lower = (limits.lower() - q) * c.limit_gain;
        let upper = to_upper.zip_map(&reach, f64::min);
        let lower = to_lower.zip_map(&reach, |l, r| l.max(-r));
        let sol = solve_box_qp(&h, &gradient, &lower, &upper).map_err(|s| IkError::SolverFailed {
            status: format!("{s:?}"),
        })?;

        let limiting_joint = (0..N_JOINTS)
            .filter_map(|i| {
                let (side, kind) = match sol.active[i] {
                    Active::Free => return None,
                    Active::Upper => (LimitSide::Upper, kind_of(to_upper[i].abs(), reach[i])),
                    Active::Lower => (LimitSide::Lower, kind_of(to_lower[i].abs(), reach[i])),
                };
                Some((LimitingJoint { joint: i, kind, side }, sol.multiplier[i]))
            })
            .max_by(|(a, ma), (b, mb)| {
                let pa = a.kind == LimitKind::Position;
                let pb = b.kind == LimitKind::Position;
                pa.cmp(&pb).then(ma.total_cmp(mb))
            })
            .map(|(l, _)| l);
        let q_next = q + sol.x;
        let tcp_next = arm.tcp_pose(&q_next);
        let (dp, dr) = pose_error(&tcp_next, target);
        Ok(IkStep {
            dq: sol.x,
            q: q_next,
            tcp: tcp_next,
            residual_m: dp.norm(),
            residual_rad: dr.norm(),
            limiting_joint,
            qp_iterations: sol.iterations,
        })
    }

    /// [`Self::qp_step`], with a residual above the configured thresholds reported as
    /// [`IkError::Unreachable`] (its `closest` is the step's end).
    pub fn step(&self, arm: &Ur5, q: &JointVector, target: &Iso, dt_s: f64) -> std::result::Result<IkStep, IkError> {
        let step = self.qp_step(arm, q, target, dt_s)?;
        if self.within_thresholds(step.residual_m, step.residual_rad) {
            Ok(step)
        } else {
            Err(IkError::Unreachable {
                residual_m: step.residual_m,
                residual_rad: step.residual_rad,
                limiting_joint: step.limiting_joint,
                closest: step.q,
            })
        }
    }

    /// Iterates the QP from `q0` towards a fixed `target` until the TCP is there
    /// (`options.tolerance_*`), no joint moves any more (a local optimum: the closest reachable
    /// pose) or `options.max_iterations` steps are done. Ends short of the target but within the
    /// configured thresholds count as reached; otherwise the error is
    /// [`IkError::Unreachable`] with the configuration it stopped at and the joint whose position
    /// limit held it there, if one did.
    pub fn converge(
        &self,
        arm: &Ur5,
        q0: &JointVector,
        target: &Iso,
        options: &ConvergeOptions,
    ) -> std::result::Result<IkSolution, IkError> {
        let mut q = *q0;
        let mut last = None;
        for iteration in 1..=options.max_iterations {
            let step = self.qp_step(arm, &q, target, options.dt_s)?;
            q = step.q;
            let done = step.residual_m <= options.tolerance_m && step.residual_rad <= options.tolerance_rad;
            let stalled = step.dq.amax() <= options.stall_rad;
            last = Some((step, iteration));
            if done || stalled {
                break;
            }
        }
        let Some((step, iterations)) = last else {
            // No iteration at all: report the start as it is.
            check_inputs(arm, q0, target, options.dt_s)?;
            let tcp = arm.tcp_pose(q0);
            let (dp, dr) = pose_error(&tcp, target);
            return self.solution_or_unreachable(q, tcp, dp.norm(), dr.norm(), 0, None);
        };
        let limit = step.limiting_joint.filter(|l| l.kind == LimitKind::Position);
        self.solution_or_unreachable(q, step.tcp, step.residual_m, step.residual_rad, iterations, limit)
    }

    fn solution_or_unreachable(
        &self,
        q: JointVector,
        tcp: Iso,
        residual_m: f64,
        residual_rad: f64,
        iterations: usize,
        limiting_joint: Option<LimitingJoint>,
    ) -> std::result::Result<IkSolution, IkError> {
        if self.within_thresholds(residual_m, residual_rad) {
            Ok(IkSolution {
                q,
                tcp,
                residual_m,
                residual_rad,
                iterations,
            })
        } else {
            Err(IkError::Unreachable {
                residual_m,
                residual_rad,
                limiting_joint,
                closest: q,
            })
        }
    }

    fn within_thresholds(&self, residual_m: f64, residual_rad: f64) -> bool {
        residual_m <= self.config.max_residual_m && residual_rad <= self.config.max_residual_deg.to_radians()
    }
}

/// A bound is the position limit's when the gained distance to the limit is the tighter one.
fn kind_of(to_limit: f64, reach: f64) -> LimitKind {
    if to_limit <= reach {
        LimitKind::Position
    } else {
        LimitKind::Velocity
    }
}

fn check_inputs(arm: &Ur5, q: &JointVector, target: &Iso, dt_s: f64) -> std::result::Result<(), IkError> {
    if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= 10.0) {
        return Err(IkError::InvalidInput {
            what: format!("dt_s = {dt_s} must be finite and in (0, 10] s"),
        });
    }
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(IkError::InvalidInput {
            what: format!("joint {i} ({}) = {} is not finite", JOINT_NAMES[i], q[i]),
        });
    }
    let t = target.translation.vector;
    let r = target.rotation.coords;
    if !(t.iter().all(|v| v.is_finite()) && r.iter().all(|v| v.is_finite())) {
        return Err(IkError::InvalidInput {
            what: format!("the target pose is not finite: {target}"),
        });
    }
    if let Some(i) = arm.limits().violated(q) {
        return Err(IkError::OutsideLimits {
            joint: i,
            value_rad: q[i],
            lower_rad: arm.limits().lower()[i],
            upper_rad: arm.limits().upper()[i],
        });
    }
    Ok(())
}
