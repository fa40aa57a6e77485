//! Peg-in-Hole as a control task ([`crate::control`]): the one-step task's world, draws and
//! evaluation, stepped by a TCP command.

use crate::control::{ControlEnv, ControlTask, Judgement, Piece, PrimitivePath};
use crate::episode::Episode;
use crate::math::{Iso, PoseRecord};
use crate::sim_world::SimWorld;
use crate::trajectory::Path;

use super::plan::{bottle_at, insertion};
use super::{PegInHoleDraw, PegInHoleFailure, PegInHolePerception, PegInHoleTask};

/// How far the bottle may move in the hand, from where it was held at the start, before it
/// counts as dropped: EST, beyond any slip in the fingers (the fork's slot is 25 mm wide, its
/// prongs 32 mm long) and far below a fall.
const DROPPED_M: f64 = 0.03;
/// The same for its tilt in the hand. EST: 30°, more than the squeeze's friction lets the
/// bottle turn and stay.
const DROPPED_DEG: f64 = 30.0;

/// The closed-loop environment of this task (the module's *Control environment* section).
pub type PegInHoleControl = ControlEnv<PegInHoleTask>;

impl ControlTask for PegInHoleTask {
    const TARGET_NAMES: &'static [&'static str] = &crate::math::pose_names!("hole", "bottle");
    const TRUE_TARGET_NAMES: &'static [&'static str] = &crate::math::pose_names!("true_hole", "true_bottle");
    type Memory = ();

    fn nominal_start(&self, draw: &PegInHoleDraw) -> Iso {
        draw.perceived_hole
            * bottle_at(&self.config.motion, self.config.motion.start_height_m(), 0.0)
            * draw.perceived_bottle.inverse()
    }

    fn record_start(perception: &mut PegInHolePerception, start: &Iso) {
        perception.gripper_start = PoseRecord::from(start);
    }

    fn true_tcp(_: &PegInHoleDraw, believed: &Iso) -> Iso {
        *believed
    }

    fn begin(&mut self, draw: &PegInHoleDraw, tcp: &Iso) -> Episode {
        // A carried bottle's draw (the deposit's) starts from the world the carry left.
        self.start_episode(draw.world.as_deref(), tcp, &draw.true_bottle)
    }

    fn end(&mut self, episode: Episode) {
        self.world.end(episode);
    }

    fn perceived_targets(&self, draw: &PegInHoleDraw, believed: &Iso) -> Vec<Iso> {
        vec![believed.inverse() * draw.perceived_hole, draw.perceived_bottle]
    }

    fn true_targets(&self, world: &SimWorld, _: &PegInHoleDraw, tcp: &Iso) -> Vec<Iso> {
        let h = self.handles;
        let hole = crate::math::from_pose(world.bodies()[h.crate_body].position())
            * self.world.assets.crate_geometry.hole_in_crate;
        let bottle = crate::math::from_pose(world.bodies()[h.bottle].position());
        let to_tcp = tcp.inverse();
        vec![to_tcp * hole, to_tcp * bottle]
    }

    fn stop_force(&self, world: &SimWorld) -> f64 {
        let h = self.handles;
        let hand = world.bodies()[h.hand].colliders().iter();
        h.bottle_colliders
            .iter()
            .chain(hand)
            .map(|&c| world.normal_force_between(c, h.crate_body))
            .sum()
    }

    fn held(&self) -> (rapier3d::prelude::RigidBodyHandle, rapier3d::prelude::RigidBodyHandle) {
        (self.handles.bottle, self.handles.hand)
    }

    fn judge(&self, world: &SimWorld, _: &Iso, max_force_n: f64, steps: u32, _: &mut ()) -> Judgement {
        let h = self.handles;
        let outcome = self.evaluate(world, max_force_n, false, false, steps, None);
        if outcome.failure == PegInHoleFailure::Diverged {
            return Judgement::diverged(outcome.failure.as_str());
        }
        let hand = crate::math::from_pose(world.bodies()[h.hand].position());
        let bottle = crate::math::from_pose(world.bodies()[h.bottle].position());
        let held_at = h.hand_in_gripper.inverse() * self.bottle_in_tcp;
        let in_hand = held_at.inverse() * hand.inverse() * bottle;
        let dropped =
            in_hand.translation.vector.norm() > DROPPED_M || in_hand.rotation.angle() > DROPPED_DEG.to_radians();
        // The goal: the bottom centre on the hole axis at the least successful depth, or deeper.
        let short = (self.config.success.min_depth_m - outcome.bottle_depth_m).max(0.0);
        Judgement {
            inside: outcome.failure == PegInHoleFailure::None,
            decided: dropped.then_some("dropped"),
            cause: outcome.failure.as_str(),
            distance_m: outcome.bottle_lateral_m.hypot(short),
            misalignment_rad: outcome.bottle_tilt_rad,
            diverged: false,
        }
    }

    fn primitive_path(&self, params: &[f64], draw: &PegInHoleDraw, start: &Iso) -> PrimitivePath {
        let m = &self.config.motion;
        let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
        // The insertion only: the control environment judges the bottle in the fingers.
        let path = insertion(m, params[0], params[1]).build();
        let to_tcp = draw.perceived_bottle.inverse();
        let first = draw.perceived_hole * path.pose_at(0.0) * to_tcp;
        // The transfer to the initial position, which the one-step action does not simulate.
        let transfer = Path::starting_at(*start).move_at(first, v, w, t_min).build();
        PrimitivePath {
            pieces: vec![
                Piece {
                    path: transfer,
                    left: Iso::identity(),
                    right: Iso::identity(),
                },
                Piece {
                    path,
                    left: draw.perceived_hole,
                    right: to_tcp,
                },
            ],
        }
    }
}
