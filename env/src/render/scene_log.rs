//! Snapshots as plain data for 3D loggers (rerun, or a file): every shape once as a triangle
//! mesh, each frame as the poses of those shapes and the contacts of the step.

use std::collections::BTreeMap;

use super::mesh::{shape_key, tessellate};
use crate::episode::Snapshot;

/// A rigid transform as seven numbers: position (m) then unit quaternion `[x, y, z, w]`.
pub type Pose7 = [f64; 7];

fn pose7(iso: &crate::math::Iso) -> Pose7 {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// A shape's surface in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedMesh {
    /// Vertices, m.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles, indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// One shape of one body in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedShape {
    /// The body's role name ([`BodyRole::name`](crate::episode::BodyRole::name)).
    pub role: &'static str,
    /// Which of the body's shapes it is (0, 1, ...), for a stable entity name.
    pub index: usize,
    /// Its mesh, a key of [`SceneLog::meshes`].
    pub mesh: u64,
    /// Its pose in the world.
    pub pose: Pose7,
}

/// One contact point of the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedContact {
    /// The two bodies' role names.
    pub between: (&'static str, &'static str),
    /// The point, world, m.
    pub point: [f64; 3],
    /// The unit normal, world, from the first body towards the second.
    pub normal: [f64; 3],
    /// The normal force, N.
    pub force_n: f64,
}

/// One frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedFrame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Every shape of every body with a role.
    pub shapes: Vec<LoggedShape>,
    /// The contacts that carried force.
    pub contacts: Vec<LoggedContact>,
    /// The pose the driven body was commanded to (the planned path), if any.
    pub commanded: Option<Pose7>,
}

/// Frames and the meshes they show.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneLog {
    /// Meshes by key; a key stays the same for the same shape for as long as the environment
    /// lives, so a logger that has a key's mesh need not take it again.
    pub meshes: BTreeMap<u64, LoggedMesh>,
    /// The frames, oldest first.
    pub frames: Vec<LoggedFrame>,
}

impl SceneLog {
    /// The log of `snapshots`.
    pub fn of(snapshots: &[Snapshot]) -> Self {
        let mut log = Self::default();
        for s in snapshots {
            let mut shapes = Vec::new();
            for body in &s.bodies {
                for (index, (shape, pose)) in body.shapes.iter().enumerate() {
                    let key = shape_key(shape) as u64;
                    log.meshes.entry(key).or_insert_with(|| {
                        let m = tessellate(shape.as_ref());
                        LoggedMesh {
                            vertices: m
                                .positions
                                .iter()
                                .map(|p| [p.x as f32, p.y as f32, p.z as f32])
                                .collect(),
                            triangles: m.triangles,
                        }
                    });
                    shapes.push(LoggedShape {
                        role: body.role.name(),
                        index,
                        mesh: key,
                        pose: pose7(pose),
                    });
                }
            }
            let contacts = s
                .contacts
                .iter()
                .map(|c| LoggedContact {
                    between: (c.between.0.name(), c.between.1.name()),
                    point: c.point.into(),
                    normal: c.normal.into(),
                    force_n: c.force_n,
                })
                .collect();
            log.frames.push(LoggedFrame {
                t_s: s.t_s,
                shapes,
                contacts,
                commanded: s.commanded.as_ref().map(pose7),
            });
        }
        log
    }
}
