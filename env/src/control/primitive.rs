//! The paper's primitive as a scripted policy of a control environment: the one-step action's
//! path, planned from the episode's perception, followed by the TCP command.

use crate::control::ControlSettings;
use crate::math::{Iso, Vec3};
use crate::trajectory::Path;

/// A part of a primitive's path: `left * path.pose_at(t) * right`.
#[derive(Debug, Clone)]
pub struct Piece {
    /// The path, in its own frame.
    pub path: Path,
    /// The frame the path is in (e.g. the perceived hole).
    pub left: Iso,
    /// From the path's body to the TCP (e.g. the bottle's perceived pose in the TCP, inverted).
    pub right: Iso,
}

/// A primitive's believed-TCP path in the world: its pieces one after the other.
#[derive(Debug, Clone, Default)]
pub struct PrimitivePath {
    /// The pieces, in order.
    pub pieces: Vec<Piece>,
}

impl PrimitivePath {
    /// The pose at `t` (held at the last piece's end after it).
    pub fn pose_at(&self, t: f64) -> Iso {
        let mut t0 = 0.0;
        for (i, p) in self.pieces.iter().enumerate() {
            let d = p.path.duration_s();
            if t < t0 + d || i + 1 == self.pieces.len() {
                return p.left * p.path.pose_at(t - t0) * p.right;
            }
            t0 += d;
        }
        Iso::identity()
    }

    /// The whole duration, in s.
    pub fn duration_s(&self) -> f64 {
        self.pieces.iter().map(|p| p.path.duration_s()).sum()
    }
}

/// The physical action that moves the TCP command from `from` to `to` in one control step (a
/// translation along `from`'s axes, then a rotation vector), unclamped.
pub(crate) fn action_between(from: &Iso, to: &Iso) -> [f64; 6] {
    let d = from.inverse() * to;
    let (t, r) = (d.translation.vector, d.rotation.scaled_axis());
    [t.x, t.y, t.z, r.x, r.y, r.z]
}

/// The TCP command's change for a physical action: a translation along the TCP's axes, then a
/// rotation about them.
pub(crate) fn delta(action: &[f64]) -> Iso {
    Iso::new(
        Vec3::new(action[0], action[1], action[2]),
        Vec3::new(action[3], action[4], action[5]),
    )
}

/// The actions that make a TCP command starting at `start` follow `path`, one per control step
/// of `period_s` until the path's end: each aims at the path's pose at the step's end from where
/// the command really is, clipped to the action's limits (so a clipped step is made up later).
pub(crate) fn follow(path: &PrimitivePath, start: &Iso, period_s: f64, s: &ControlSettings) -> Vec<[f64; 6]> {
    let steps = (path.duration_s() / period_s).ceil() as usize;
    let (max_t, max_r) = (s.max_step_m, s.max_step_deg.to_radians());
    let mut command = *start;
    (1..=steps)
        .map(|k| {
            let target = path.pose_at(k as f64 * period_s);
            let mut a = action_between(&command, &target);
            for (i, v) in a.iter_mut().enumerate() {
                let m = if i < 3 { max_t } else { max_r };
                *v = v.clamp(-m, m);
            }
            command *= delta(&a);
            a
        })
        .collect()
}

/// An environment that can say how the paper's primitive runs its current episode.
pub trait PrimitiveActions {
    /// The physical actions with which the paper's primitive, with one-step action `params`,
    /// executes the current episode (or stage) from its start.
    ///
    /// # Errors
    /// [`crate::EnvError::ResetNeeded`] without a fresh episode, an action error when `params`
    /// is outside the one-step action space.
    fn primitive_actions(&self, params: &[f64]) -> crate::Result<Vec<[f64; 6]>>;
}

impl<T: super::ControlTask> PrimitiveActions for super::ControlEnv<T> {
    fn primitive_actions(&self, params: &[f64]) -> crate::Result<Vec<[f64; 6]>> {
        super::ControlEnv::primitive_actions(self, params)
    }
}

/// The paper's primitive with parameters `params` (the one-step environment's action, SI units),
/// as a policy of a control environment: at the episode's start it plans the one-step action's
/// path from what the robot perceived (the perception error, without the per-step jitter) and
/// its own TCP, then commands it step by step, and holds still once it is done. It never looks
/// at the observation again: open loop, like the paper's robot.
///
/// ```
/// use bottlegym_env::control::PaperPrimitive;
/// use bottlegym_env::prelude::*;
/// let mut env = PegInHoleControl::new(Default::default()).unwrap();
/// env.reset(Some(3)).unwrap();
/// let mut policy = PaperPrimitive::new(&[0.0035, 5f64.to_radians()]);
/// policy.plan(&env).unwrap();
/// let step = env.step(&policy.act()).unwrap();
/// assert!(!step.terminated);
/// ```
#[derive(Debug, Clone)]
pub struct PaperPrimitive {
    params: Vec<f64>,
    actions: Vec<[f64; 6]>,
    next: usize,
}

impl PaperPrimitive {
    /// The primitive with the one-step action `params` (checked when planning).
    pub fn new(params: &[f64]) -> Self {
        Self {
            params: params.to_vec(),
            actions: Vec::new(),
            next: 0,
        }
    }

    /// Plans the current episode of `env` (call it after each reset; in the closed-loop
    /// deposit, after each stage's start).
    pub fn plan(&mut self, env: &impl PrimitiveActions) -> crate::Result<()> {
        self.actions = env.primitive_actions(&self.params)?;
        self.next = 0;
        Ok(())
    }

    /// The next physical action: the path's, then zero.
    pub fn act(&mut self) -> [f64; 6] {
        let a = self.actions.get(self.next).copied().unwrap_or([0.0; 6]);
        self.next += 1;
        a
    }

    /// The planned actions of the episode.
    pub fn actions(&self) -> &[[f64; 6]] {
        &self.actions
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn following_a_path_ends_on_it_even_when_steps_are_clipped() {
        let s = ControlSettings::default();
        let to = Iso::new(Vec3::new(0.1, -0.05, 0.02), Vec3::new(0.0, 0.3, 0.1));
        // A path far too fast for the limits: one 0.05 s segment.
        let path = PrimitivePath {
            pieces: vec![Piece {
                path: Path::starting_at(Iso::identity()).move_to(to, 0.05).hold(1.0).build(),
                left: Iso::identity(),
                right: Iso::identity(),
            }],
        };
        let actions = follow(&path, &Iso::identity(), 0.05, &s);
        assert!(actions.iter().flatten().all(|a| a.abs() <= 1.0));
        let end = actions.iter().fold(Iso::identity(), |c, a| c * delta(a));
        assert!((end.translation.vector - to.translation.vector).norm() < 1e-9);
        assert!(end.rotation.angle_to(&to.rotation) < 1e-9);
        // The first step was clipped: at most 2 cm per axis.
        assert_eq!(actions[0][0], s.max_step_m);
    }

    #[test]
    fn an_action_and_its_delta_are_inverse() {
        let a = [0.003, -0.002, 0.009, 0.01, -0.05, 0.07];
        let back = action_between(&Iso::identity(), &delta(&a));
        for (x, y) in a.iter().zip(back) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}
