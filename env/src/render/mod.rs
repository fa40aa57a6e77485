//! Headless rendering on the CPU: colour, depth (metres) and body-role images of a
//! [`Snapshot`], from a configurable camera, with no GPU and no display.
//!
//! The renderer tessellates each collider once (parry's triangle meshes of cuboids, capsules and
//! convex hulls; the bottle's lathed hulls through their exact vertices), then rasterises the
//! triangles with a depth buffer and flat shading: one colour per [`BodyRole`] (bottle green,
//! crate red, gripper blue, table brown, arm grey), lit from above. What is drawn is what
//! collides: the picture is the physics, not a separate visual model.
//!
//! ```
//! use bottlegym_env::prelude::*;
//! use bottlegym_env::render::{RenderConfig, Renderer, Scene};
//!
//! let mut env = PegInHole::new(PegInHoleConfig::default()).unwrap();
//! env.set_frame_rate(Some(30.0)).unwrap();
//! env.reset(Some(0)).unwrap();
//! env.step(&[0.0035, 5f64.to_radians()]).unwrap();
//! let frames = env.frames(); // the executed episode, 30 per simulated second
//! let mut renderer = Renderer::new(RenderConfig::default()).unwrap();
//! let frame = renderer.render(&frames[frames.len() / 2], &env.view_target());
//! assert_eq!((frame.width(), frame.height()), (256, 256));
//! assert_eq!(frame.rgb().len(), 256 * 256 * 3);
//! ```

mod camera;
mod config;
mod marker;
mod mesh;
mod raster;
mod scene_log;

pub use camera::Camera;
pub use config::{CameraKind, FixedCamera, OrbitCamera, RenderConfig, WristCamera};
pub use marker::render_marker;
pub use raster::Frame;
pub use scene_log::{LoggedContact, LoggedFrame, LoggedMesh, LoggedShape, Pose7, SceneLog};

use crate::episode::{BodyRole, Snapshot};
use crate::error::Result;
use crate::math::Vec3;

/// What a camera aims at and which contact force an overlay draws, for one task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewTarget {
    /// The point the orbit camera looks at (the true hole, or the bottle's neck), world, m.
    pub focus: Vec3,
    /// The force an overlay draws: on the first role, from the second (Peg-in-Hole: the bottle
    /// from the crate; Pick-Up: the bottle from the gripper).
    pub force: (BodyRole, BodyRole),
}

/// An environment that can be looked at.
pub trait Scene {
    /// What to show now: a one-step environment's executed episode (every recorded frame, the
    /// last one its end; after a reset, the scene before the action), a control environment's
    /// current state (one snapshot).
    fn frames(&self) -> Vec<Snapshot>;
    /// Where the cameras aim and which force an overlay draws.
    fn view_target(&self) -> ViewTarget;
    /// How many frames per simulated second a one-step episode records (`None`: none, the
    /// default: recording costs a snapshot per frame). Returns the rate actually recorded, a
    /// whole number of physics steps per frame. Control environments show their current state
    /// whatever the rate.
    fn set_frame_rate(&mut self, fps: Option<f64>) -> Result<Option<f64>>;
}

/// Renders snapshots: owns the configuration and the tessellated shapes.
pub struct Renderer {
    config: RenderConfig,
    meshes: mesh::MeshCache,
}

impl Renderer {
    /// A renderer of `config` (validated).
    pub fn new(config: RenderConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            meshes: mesh::MeshCache::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RenderConfig {
        &self.config
    }

    /// The camera of `snapshot` (the wrist camera moves with the gripper).
    pub fn camera(&self, snapshot: &Snapshot, target: &ViewTarget) -> Camera {
        Camera::of(&self.config, snapshot, target)
    }

    /// Colour, depth and role images of `snapshot`; with `force_overlay` set, the force of
    /// `target.force` drawn as a yellow line from its contact point and a bar along the bottom.
    pub fn render(&mut self, snapshot: &Snapshot, target: &ViewTarget) -> Frame {
        let camera = self.camera(snapshot, target);
        let mut frame = Frame::new(self.config.width, self.config.height, camera.far_m());
        for body in &snapshot.bodies {
            for (shape, pose) in &body.shapes {
                let mesh = self.meshes.get(shape);
                raster::draw_mesh(&mut frame, &camera, &mesh, pose, body.role);
            }
        }
        if self.config.force_overlay
            && let Some((force, point)) = snapshot.force_on(target.force.0, target.force.1)
        {
            let tip = point + force * self.config.force_line_m_per_n;
            raster::draw_line(&mut frame, &camera, &point, &tip, raster::FORCE_RGB);
            raster::draw_bar(
                &mut frame,
                force.norm() / self.config.force_bar_full_n,
                raster::FORCE_RGB,
            );
        }
        frame
    }
}
