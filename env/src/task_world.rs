//! What a one-step task's episodes run in, held the same way by every task: the scene's
//! geometry, the template world each episode copies, the arm (if any) and the physics pipeline
//! that one episode hands on to the next.

use std::sync::Arc;

use rapier3d::prelude::{PhysicsPipeline, RigidBodyHandle};

use crate::episode::{BodyRole, Episode};
use crate::math::Iso;
use crate::robot::{ArmDrive, DiffIk, Ur5};
use crate::scene::SceneAssets;
use crate::sim_world::SimWorld;

/// A task's scene, template world, arm and physics pipeline.
pub(crate) struct TaskWorld {
    /// The scene's geometry.
    pub(crate) assets: Arc<SceneAssets>,
    /// The world every episode starts from (a copy of it).
    pub(crate) template: SimWorld,
    /// The arm that carries the TCP (`None`: the TCP moves freely).
    pub(crate) robot: Option<(Ur5, DiffIk)>,
    /// Lent to the running episode and given back at its end, so episodes reuse its buffers.
    pipeline: PhysicsPipeline,
}

impl TaskWorld {
    pub(crate) fn new(assets: Arc<SceneAssets>, template: SimWorld, robot: Option<(Ur5, DiffIk)>) -> Self {
        Self {
            assets,
            template,
            robot,
            pipeline: PhysicsPipeline::new(),
        }
    }

    /// An episode of `world` (a copy of the template with the bodies placed) that drives
    /// `gripper` and watches `watched` for divergence, its bodies' roles `roles`; with an arm,
    /// the arm starts holding the TCP at `tcp` and carries `hand`.
    pub(crate) fn episode(
        &mut self,
        mut world: SimWorld,
        tcp: &Iso,
        gripper: RigidBodyHandle,
        hand: &[RigidBodyHandle],
        watched: &[RigidBodyHandle],
        roles: &[(RigidBodyHandle, BodyRole)],
    ) -> Episode {
        let max_speed = self.assets.config.physics.divergence_speed_m_per_s;
        let arm = ArmDrive::start_optional(self.robot.as_ref(), &mut world, tcp, hand);
        Episode::new(world, std::mem::take(&mut self.pipeline), gripper, watched, max_speed)
            .with_roles(roles)
            .with_arm(arm)
    }

    /// Takes the pipeline back from an episode that has ended.
    pub(crate) fn end(&mut self, episode: Episode) {
        self.pipeline = episode.into_parts().1;
    }
}
