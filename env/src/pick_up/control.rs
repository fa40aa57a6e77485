//! Pick-Up as a control task ([`crate::control`]): the one-step task's world, draws and
//! evaluation, stepped by a TCP command.

use rapier3d::prelude::RigidBodyHandle;

use crate::control::{ControlEnv, ControlTask, Judgement, Piece, PrimitivePath};
use crate::episode::Episode;
use crate::math::{Iso, PoseRecord, Vec3, from_pose, tilt_between};
use crate::sim_world::SimWorld;
use crate::trajectory::Path;

use super::plan::{approach_frame, plan};
use super::world::clearance;
use super::{FailureCause, PickUpDraw, PickUpPerception, PickUpTask};

/// The closed-loop environment of this task (the module's *Control environment* section).
pub type PickUpControl = ControlEnv<PickUpTask>;

impl ControlTask for PickUpTask {
    const TARGET_NAMES: &'static [&'static str] = &crate::math::pose_names!("bottle");
    const TRUE_TARGET_NAMES: &'static [&'static str] = &crate::math::pose_names!("true_bottle");
    /// The highest lift so far (for `slipped`).
    type Memory = f64;

    fn nominal_start(&self, draw: &PickUpDraw) -> Iso {
        let m = &self.config.motion;
        approach_frame(m, &draw.perceived_bottle) * Iso::translation(m.approach_distance_m, 0.0, 0.0)
    }

    fn record_start(perception: &mut PickUpPerception, start: &Iso) {
        perception.gripper_start = PoseRecord::from(start);
    }

    fn true_tcp(draw: &PickUpDraw, believed: &Iso) -> Iso {
        believed * draw.gripper_error
    }

    fn begin(&mut self, _: &PickUpDraw, tcp: &Iso) -> Episode {
        let mut world = self.world.template.clone();
        world.place_kinematic(self.handles.gripper, tcp);
        self.start_episode(world)
    }

    fn end(&mut self, episode: Episode) {
        self.world.end(episode);
    }

    fn perceived_targets(&self, draw: &PickUpDraw, believed: &Iso) -> Vec<Iso> {
        vec![believed.inverse() * draw.perceived_bottle]
    }

    fn true_targets(&self, world: &SimWorld, _: &PickUpDraw, tcp: &Iso) -> Vec<Iso> {
        vec![tcp.inverse() * from_pose(world.bodies()[self.handles.bottle].position())]
    }

    fn stop_force(&self, world: &SimWorld) -> f64 {
        let h = self.handles;
        world.bodies()[h.gripper]
            .colliders()
            .iter()
            .map(|&c| world.normal_force_between(c, h.bottle))
            .sum()
    }

    fn held(&self) -> (RigidBodyHandle, RigidBodyHandle) {
        (self.handles.bottle, self.handles.gripper)
    }

    fn judge(&self, world: &SimWorld, tcp: &Iso, _: f64, steps: u32, max_lift: &mut f64) -> Judgement {
        let h = self.handles;
        let bottle = from_pose(world.bodies()[h.bottle].position());
        let lift = clearance(
            &self.world.assets.config.bottle,
            self.bottle_rest.translation.z,
            &bottle,
        );
        if lift.is_finite() {
            *max_lift = max_lift.max(lift);
        }
        let outcome = self.evaluate(world, *max_lift, false, steps, None);
        if outcome.failure == FailureCause::Diverged {
            return Judgement::diverged(outcome.failure.as_str());
        }
        let o = &self.config.outcome;
        // A bottle lying on the table cannot be picked up by its neck any more; a fork below the
        // table top has gone through it (a kinematic fork and the fixed table never collide).
        let tipped = outcome.bottle_tilt_rad > o.tipped_tilt_deg.to_radians() && lift < o.lifted_threshold_m;
        let fork_bottom = world.bodies()[h.gripper]
            .colliders()
            .iter()
            .filter_map(|&c| world.colliders().get(c))
            .map(|c| c.compute_aabb().mins.z)
            .fold(f64::INFINITY, f64::min);
        let decided = if fork_bottom < 0.0 {
            Some("hit_table")
        } else if tipped {
            Some("tipped")
        } else {
            None
        };
        // The goal: the TCP where the neck rests against the palm at the neck plane, then the lift.
        let f = &self.world.assets.config.fork;
        let neck = bottle * nalgebra::Point3::new(0.0, 0.0, self.config.motion.neck_plane_height_m);
        let ideal = neck.coords + tcp.rotation * Vec3::new(f.gap_m / 2.0, 0.0, 0.0);
        let to_grasp = (tcp.translation.vector - ideal).norm();
        Judgement {
            inside: outcome.success,
            decided,
            cause: outcome.failure.as_str(),
            distance_m: to_grasp + (o.min_lift_m - lift).max(0.0),
            misalignment_rad: tilt_between(tcp, &bottle),
            diverged: false,
        }
    }

    fn primitive_path(&self, params: &[f64], draw: &PickUpDraw, start: &Iso) -> PrimitivePath {
        let m = &self.config.motion;
        let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
        let path = plan(m, params, &draw.perceived_bottle);
        let transfer = Path::starting_at(*start)
            .move_at(path.pose_at(0.0), v, w, t_min)
            .build();
        let piece = |path| Piece {
            path,
            left: Iso::identity(),
            right: Iso::identity(),
        };
        PrimitivePath {
            pieces: vec![piece(transfer), piece(path)],
        }
    }
}
