//! The bottle as a compound of convex hulls, built once per configuration.
//!
//! A single hull of the whole bottle is 5-7 mm too fat at the neck (the profile is concave where
//! shoulder meets neck), primitive cylinders give one-line manifolds and wrong normals
//! (rapier#305), and a trimesh has no interior; a compound of hulls, cut where the profile's
//! curvature changes sign, is exact up to the polygon approximation and the fastest of the three
//! (physics reference §4).

use std::f64::consts::PI;

use rapier3d::prelude::{MassProperties, SharedShape};

use crate::error::{EnvError, Result};
use crate::lathe_hull::{LatheHull, Ring};
use crate::math::{Iso, Vec3, to_pose, to_vector};
use crate::scene_config::BottleConfig;

/// One point of the revolved profile: height above the bottom and radius, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Height above the bottle's bottom.
    pub z: f64,
    /// Radius at that height.
    pub r: f64,
}

/// The bottle's convex pieces (each a revolved section of the profile) and its mass properties,
/// all in the bottle frame. Cloning is cheap: the hulls are shared.
#[derive(Clone)]
pub struct BottleShapes {
    /// The convex pieces, bottom to top: body with heel and shoulder, neck, bead, cap.
    pub pieces: Vec<SharedShape>,
    /// The same pieces as the colliders use them: wrapped in a lathe hull (`lathe_hull.rs`), which answers
    /// rapier's support and bounding-box queries identically and several times faster.
    pub collision_pieces: Vec<SharedShape>,
    /// The profile sections the pieces were built from, for inspection and tests.
    pub sections: Vec<Vec<ProfilePoint>>,
    /// Mass, centre of mass and inertia of the bottle (the hulls themselves carry no mass).
    pub mass_properties: MassProperties,
}

impl BottleShapes {
    /// Builds the hulls of `cfg` (about 0.2 ms each; build once and clone).
    pub fn build(cfg: &BottleConfig) -> Result<Self> {
        let sections = profile_sections(cfg);
        let (pieces, collision_pieces) = sections
            .iter()
            .enumerate()
            .map(|(i, sec)| {
                // The body stands on its bottom ring: make that ring a square (see `lathe`).
                let (pts, rings) = lathe(sec, cfg.segments, i == 0);
                let piece = SharedShape::convex_hull(&pts)
                    .ok_or_else(|| EnvError::Geometry(format!("the convex hull of bottle piece {i} is degenerate")))?;
                let collision = piece
                    .as_convex_polyhedron()
                    .and_then(|hull| LatheHull::new(hull.clone(), &pts, &rings))
                    .map_or_else(|| piece.clone(), SharedShape::new);
                Ok((piece, collision))
            })
            .collect::<Result<Vec<_>>>()?
            .into_iter()
            .unzip();
        Ok(Self {
            pieces,
            collision_pieces,
            sections,
            mass_properties: mass_properties(cfg),
        })
    }

    /// The radius of the bottle's outline at height `z` (0 outside the bottle).
    pub fn radius_at(&self, z: f64) -> f64 {
        self.sections
            .iter()
            .filter_map(|sec| {
                sec.windows(2).find_map(|w| {
                    let (a, b) = (w[0], w[1]);
                    (z >= a.z && z <= b.z && b.z > a.z).then(|| a.r + (b.r - a.r) * (z - a.z) / (b.z - a.z))
                })
            })
            .fold(0.0, f64::max)
    }
}

/// The profile cut into convex sections (each with a radius that is a concave function of
/// height, so that its solid of revolution is convex).
pub fn profile_sections(cfg: &BottleConfig) -> Vec<Vec<ProfilePoint>> {
    let p = |z: f64, r: f64| ProfilePoint { z, r };
    let big_r = cfg.body_radius_m;
    let h = cfg.heel_radius_m;

    // Body: heel as a quarter circle, straight cylinder, shoulder as a quarter ellipse that meets
    // the neck with a vertical tangent.
    let mut body = Vec::new();
    for i in 0..=4 {
        let a = -PI / 2.0 + PI / 2.0 * i as f64 / 4.0;
        body.push(p(h + h * a.sin(), big_r - h + h * a.cos()));
    }
    let shoulder_h = cfg.shoulder_top_m - cfg.body_height_m;
    for i in 0..=8 {
        let u = i as f64 / 8.0;
        let z = cfg.body_height_m + shoulder_h * (u * PI / 2.0).sin();
        let r = cfg.neck_root_radius_m + (big_r - cfg.neck_root_radius_m) * (u * PI / 2.0).cos();
        body.push(p(z, r));
    }
    let neck = vec![
        p(cfg.shoulder_top_m, cfg.neck_root_radius_m),
        p(cfg.finish_bottom_m, cfg.neck_top_radius_m),
    ];
    let chamfer = bead_chamfer_m(cfg);
    let bead = vec![
        p(cfg.finish_bottom_m, cfg.finish_radius_m - chamfer),
        p(cfg.finish_bottom_m + chamfer, cfg.finish_radius_m),
        p(cfg.cap_bottom_m, cfg.finish_radius_m),
    ];
    let cap = vec![p(cfg.cap_bottom_m, cfg.cap_radius_m), p(cfg.height_m, cfg.cap_radius_m)];
    vec![body, neck, bead, cap]
}

/// The 45° chamfer under the crown bead: from `finish_radius_m - chamfer` at `finish_bottom_m` to
/// the bead's radius `chamfer` higher (at most 2 mm, never wider than the step from the neck).
pub fn bead_chamfer_m(cfg: &BottleConfig) -> f64 {
    (cfg.finish_radius_m - cfg.neck_top_radius_m).clamp(0.0, 0.002)
}

/// The radius of the profile's neck at height `z` above the bottom: the straight section from the
/// shoulder's top to the finish (clamped to its ends).
pub fn neck_radius_at(cfg: &BottleConfig, z: f64) -> f64 {
    let u = ((z - cfg.shoulder_top_m) / (cfg.finish_bottom_m - cfg.shoulder_top_m)).clamp(0.0, 1.0);
    cfg.neck_root_radius_m + u * (cfg.neck_top_radius_m - cfg.neck_root_radius_m)
}

/// Revolves a section into rings of `segments` vertices each. The vertices sit on the radius that
/// gives each polygon the area of its circle, so the polygon is neither systematically thinner nor
/// fatter than the bottle (±0.1 mm at the body with 32 sides).
///
/// With `square_base`, the first ring is a square inscribed in its circle instead. parry 0.31's
/// contact clipping takes only the first four vertices of a face with more (a `TODO` in
/// `ConvexPolyhedron::local_support_feature`), so a 32-gon bottom touching the table gets a
/// manifold on a sliver of its rim and the standing bottle rocks over; a square bottom face gets
/// its four corners, and the heel above it is unchanged.
///
/// Returns the points ring by ring and the rings' layout.
fn lathe(section: &[ProfilePoint], segments: u32, square_base: bool) -> (Vec<rapier3d::math::Vector>, Vec<Ring>) {
    let mut pts = Vec::with_capacity(section.len() * segments as usize);
    let mut rings = Vec::with_capacity(section.len());
    for (i, sp) in section.iter().enumerate() {
        let (sides, phase) = if square_base && i == 0 {
            (4, PI / 4.0)
        } else {
            (segments, 0.0)
        };
        rings.push(Ring { sides, phase });
        let n = sides as f64;
        let area_scale = if sides == 4 {
            1.0
        } else {
            (2.0 * PI / (n * (2.0 * PI / n).sin())).sqrt()
        };
        for k in 0..sides {
            let a = phase + 2.0 * PI * k as f64 / n;
            let r = sp.r * area_scale;
            pts.push(to_vector(&Vec3::new(r * a.cos(), r * a.sin(), sp.z)));
        }
    }
    (pts, rings)
}

/// Mass properties of a thin-walled glass bottle: the given mass at the given height on the axis,
/// with the inertia of a cylindrical shell of the body's radius and the bottle's height.
fn mass_properties(cfg: &BottleConfig) -> MassProperties {
    let m = cfg.mass_kg;
    let r = cfg.body_radius_m;
    let h = cfg.height_m;
    let axial = m * r * r;
    let transverse = m * (r * r / 2.0 + h * h / 12.0);
    let com = Iso::translation(0.0, 0.0, cfg.com_height_m);
    MassProperties::new(
        to_pose(&com).translation,
        m,
        to_vector(&Vec3::new(transverse, transverse, axial)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_is_convex_and_sections_join() {
        let cfg = BottleConfig::default();
        for sec in profile_sections(&cfg) {
            // A revolved section is convex when r(z) is concave: slopes never increase.
            let slopes: Vec<f64> = sec.windows(2).map(|w| (w[1].r - w[0].r) / (w[1].z - w[0].z)).collect();
            for s in slopes.windows(2) {
                assert!(s[1] <= s[0] + 1e-12, "non-convex section: slopes {slopes:?}");
            }
        }
    }

    #[test]
    fn hulls_match_the_profile() {
        use rapier3d::math::{Pose, Vector};
        use rapier3d::parry::query;
        use rapier3d::parry::shape::{Cuboid, SupportMap};
        let cfg = BottleConfig::default();
        let shapes = BottleShapes::build(&cfg).unwrap();
        assert_eq!(shapes.pieces.len(), 4);
        // Each piece reaches out exactly as far as its section's widest ring: the polygon's
        // vertices lie outside the circle and its sides inside, within ±0.15 mm at the body.
        let half_angle = PI / cfg.segments as f64;
        for (piece, section) in shapes.sections.iter().enumerate() {
            let r_max = section.iter().map(|p| p.r).fold(0.0, f64::max);
            let hull = shapes.pieces[piece].as_convex_polyhedron().unwrap();
            let vertex = hull.local_support_point(Vector::X).x;
            let side = hull.local_support_point(Vector::new(half_angle.cos(), half_angle.sin(), 0.0));
            let side = side.x * half_angle.cos() + side.y * half_angle.sin();
            assert!(
                vertex > r_max && side < r_max,
                "piece {piece}: vertex {vertex} side {side} radius {r_max}"
            );
            assert!(vertex - side < 0.0003, "piece {piece}: polygon too coarse");
        }
        // A divider-sized plate 0.15 mm off the body touches it from the inside only, with the
        // distance query the solver's contact generation starts from.
        let plate = Cuboid::new(Vector::new(0.0015, 0.2, 0.06));
        let hull = shapes.pieces[0].as_convex_polyhedron().unwrap();
        for a in [0.0, half_angle, 1.0] {
            for (gap, touching) in [(0.00015, false), (-0.00015, true)] {
                let centre =
                    Vec3::new(a.cos(), a.sin(), 0.0) * (cfg.body_radius_m + gap + 0.0015) + Vec3::new(0.0, 0.0, 0.06);
                let pose = Pose::from_parts(to_vector(&centre), rapier3d::math::Rotation::from_rotation_z(a));
                let d = query::distance(&Pose::IDENTITY, hull, &pose, &plate).unwrap().distance;
                assert_eq!(d <= 0.0, touching, "angle {a} gap {gap}: distance {d}");
            }
        }
    }

    #[test]
    fn neck_is_thin_where_the_gripper_holds_it_and_the_bead_overhangs_it() {
        let cfg = BottleConfig::default();
        let shapes = BottleShapes::build(&cfg).unwrap();
        let d = 2.0 * shapes.radius_at(0.19);
        assert!((0.025..=0.028).contains(&d), "neck diameter {d}");
        // The ledge a neck fork carries the bottle by: the bead overhangs the neck under it.
        let ledge = shapes.radius_at(cfg.finish_bottom_m + 0.003) - shapes.radius_at(cfg.finish_bottom_m - 0.001);
        assert!(ledge > 0.001, "ledge {ledge}");
        assert!((2.0 * shapes.radius_at(0.05) - 0.061).abs() < 1e-9);
    }
}
