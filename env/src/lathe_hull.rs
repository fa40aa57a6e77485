//! A convex hull of revolution that answers parry's support-point queries by looking at a few
//! vertices instead of all of them, with bit for bit the same answers.
//!
//! parry 0.31 finds a `ConvexPolyhedron`'s support point by scanning every vertex; the bottle's
//! body hull has 420, and the scan took an eighth of Pick-Up's step time (GJK asks for support
//! points many times per contact pair and step). A lathed hull is rings of vertices at shared
//! azimuths (see `bottle::lathe`): along a direction with a horizontal part, each ring's extreme
//! vertex is the one whose azimuth is nearest the direction's, so looking at that vertex and its
//! two neighbours on every ring finds every vertex the scan could pick; the same dot products,
//! compared the way the scan compares them (first index among equals), give the same vertex.
//! Directions within 1e-7 of the axis, where a ring's vertices nearly tie, fall back to the scan.
//! Everything else, the bounding box included, is the wrapped hull's own code.

use std::collections::HashMap;
use std::f64::consts::PI;

use rapier3d::parry::bounding_volume::{Aabb, BoundingSphere};
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use rapier3d::parry::shape::{
    ConvexPolyhedron, FeatureId, PolygonalFeature, PolygonalFeatureMap, Shape, ShapeType, SupportMap, TypedShape,
};
use rapier3d::parry::utils::point_cloud_support_point;
use rapier3d::prelude::{Pose, Real, Vector};

/// Relative size of a direction's horizontal part below which the rings are not trusted.
const AXIAL_TOLERANCE: f64 = 1e-7;

/// One ring of vertices: `sides` vertices at azimuths `phase + 2πk/sides`.
#[derive(Debug, Clone)]
pub(crate) struct Ring {
    /// Vertices on the ring.
    pub sides: u32,
    /// Azimuth of vertex 0.
    pub phase: f64,
}

/// The rings that share their azimuths, so that one nearest azimuth serves them all.
#[derive(Debug, Clone)]
struct RingGroup {
    sides: i64,
    phase: f64,
    /// Vertices per radian of azimuth.
    per_radian: f64,
    /// `columns[k]`: the hull's indices of vertex `k` of each ring of the group.
    columns: Vec<Vec<usize>>,
}

/// A lathed convex hull with ring-indexed support queries.
#[derive(Debug, Clone)]
pub struct LatheHull {
    hull: ConvexPolyhedron,
    groups: Vec<RingGroup>,
}

impl LatheHull {
    /// Wraps `hull`, built from `points` laid out ring by ring as `rings` says. `None` unless every
    /// input point is a distinct vertex of the hull and every vertex an input point (a ring point
    /// inside the hull would break the nearest-azimuth rule).
    pub(crate) fn new(hull: ConvexPolyhedron, points: &[Vector], rings: &[Ring]) -> Option<Self> {
        let key = |p: &Vector| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let index: HashMap<[u64; 3], usize> = hull.points().iter().enumerate().map(|(i, p)| (key(p), i)).collect();
        let total: usize = rings.iter().map(|r| r.sides as usize).sum();
        if index.len() != hull.points().len() || total != points.len() || hull.points().len() != points.len() {
            return None;
        }
        let mut next = points.iter();
        let mut groups: Vec<RingGroup> = Vec::new();
        for r in rings {
            let vertex = (0..r.sides)
                .map(|_| next.next().and_then(|p| index.get(&key(p)).copied()))
                .collect::<Option<Vec<_>>>()?;
            let sides = i64::from(r.sides);
            let group = match groups.iter_mut().find(|g| g.sides == sides && g.phase == r.phase) {
                Some(g) => g,
                None => {
                    groups.push(RingGroup {
                        sides,
                        phase: r.phase,
                        per_radian: sides as f64 / (2.0 * PI),
                        columns: vec![Vec::new(); r.sides as usize],
                    });
                    groups.last_mut()?
                }
            };
            for (column, i) in group.columns.iter_mut().zip(vertex) {
                column.push(i);
            }
        }
        Some(Self { hull, groups })
    }

    /// The wrapped hull.
    pub fn hull(&self) -> &ConvexPolyhedron {
        &self.hull
    }

    /// The vertex the scan picks along `dir` (the largest dot product, the first index among
    /// equals), found among the three vertices nearest the direction's azimuth on every ring; `None`
    /// when `dir` is too close to the axis (or not finite) for the rings to tell.
    fn support_index(&self, dir: Vector) -> Option<usize> {
        let horizontal = dir.x * dir.x + dir.y * dir.y;
        // False for a direction with a NaN too.
        let trusted = horizontal > AXIAL_TOLERANCE * AXIAL_TOLERANCE * dir.length_squared();
        if !trusted {
            return None;
        }
        let points = self.hull.points();
        let azimuth = dir.y.atan2(dir.x);
        let mut best = (f64::NEG_INFINITY, usize::MAX);
        for g in &self.groups {
            let nearest = nearest_integer((azimuth - g.phase) * g.per_radian);
            for k in [nearest - 1, nearest, nearest + 1] {
                for &i in &g.columns[k.rem_euclid(g.sides) as usize] {
                    let v = points[i].dot(dir);
                    if v > best.0 || (v == best.0 && i < best.1) {
                        best = (v, i);
                    }
                }
            }
        }
        Some(best.1)
    }
}

/// The integer nearest `x` (|x| is a few dozen here), without the libm call `f64::round` makes
/// on baseline x86-64.
fn nearest_integer(x: f64) -> i64 {
    let t = x as i64;
    let frac = x - t as f64;
    if frac >= 0.5 {
        t + 1
    } else if frac <= -0.5 {
        t - 1
    } else {
        t
    }
}

impl SupportMap for LatheHull {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let points = self.hull.points();
        match self.support_index(dir) {
            Some(i) => points[i],
            None => point_cloud_support_point(dir, points),
        }
    }
}

impl PolygonalFeatureMap for LatheHull {
    fn local_support_feature(&self, dir: Vector, out_feature: &mut PolygonalFeature) {
        self.hull.local_support_feature(dir, out_feature)
    }

    fn is_convex_polyhedron(&self) -> bool {
        self.hull.is_convex_polyhedron()
    }
}

impl RayCast for LatheHull {
    fn cast_local_ray_and_get_normal(
        &self,
        ray: &Ray,
        max_time_of_impact: Real,
        solid: bool,
    ) -> Option<RayIntersection> {
        self.hull.cast_local_ray_and_get_normal(ray, max_time_of_impact, solid)
    }
}

impl PointQuery for LatheHull {
    fn project_local_point(&self, pt: Vector, solid: bool) -> PointProjection {
        self.hull.project_local_point(pt, solid)
    }

    fn project_local_point_and_get_feature(&self, pt: Vector) -> (PointProjection, FeatureId) {
        self.hull.project_local_point_and_get_feature(pt)
    }
}

impl Shape for LatheHull {
    fn compute_local_aabb(&self) -> Aabb {
        self.hull.compute_local_aabb()
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        self.hull.compute_local_bounding_sphere()
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(self.clone())
    }

    fn scale_dyn(&self, scale: Vector, num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        self.hull.scale_dyn(scale, num_subdivisions)
    }

    fn compute_aabb(&self, position: &Pose) -> Aabb {
        self.hull.compute_aabb(position)
    }

    fn mass_properties(&self, density: Real) -> MassProperties {
        self.hull.mass_properties(density)
    }

    fn is_convex(&self) -> bool {
        true
    }

    fn shape_type(&self) -> ShapeType {
        ShapeType::Custom
    }

    fn as_typed_shape(&self) -> TypedShape<'_> {
        TypedShape::Custom(self)
    }

    fn ccd_thickness(&self) -> Real {
        self.hull.ccd_thickness()
    }

    fn ccd_angular_thickness(&self) -> Real {
        self.hull.ccd_angular_thickness()
    }

    fn as_support_map(&self) -> Option<&dyn SupportMap> {
        Some(self as &dyn SupportMap)
    }

    fn as_polygonal_feature_map(&self) -> Option<(&dyn PolygonalFeatureMap, Real)> {
        Some((self as &dyn PolygonalFeatureMap, 0.0))
    }

    fn feature_normal_at_point(
        &self,
        subshape: rapier3d::parry::shape::SubShapeId,
        feature: FeatureId,
        point: Vector,
    ) -> Option<Vector> {
        self.hull.feature_normal_at_point(subshape, feature, point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bottle::BottleShapes;
    use crate::rng::episode_rng;
    use crate::scene_config::BottleConfig;
    use rand::Rng;

    #[test]
    fn every_bottle_piece_answers_like_the_hull_it_wraps_bit_for_bit() {
        let shapes = BottleShapes::build(&BottleConfig::default()).unwrap();
        let mut rng = episode_rng(3);
        let unit = |rng: &mut crate::rng::EpisodeRng| {
            let v = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            v / v.length()
        };
        for (piece, plain) in shapes.collision_pieces.iter().zip(&shapes.pieces) {
            let fast = piece.as_shape::<LatheHull>().expect("every piece is lathed");
            let hull = plain.as_convex_polyhedron().unwrap();
            // Random directions, the axes, the ring azimuths and directions within a hair of the
            // axis, where vertices tie.
            let mut dirs: Vec<Vector> = (0..4000).map(|_| unit(&mut rng)).collect();
            dirs.extend([
                Vector::X,
                -Vector::Y,
                Vector::Z,
                -Vector::Z,
                Vector::new(1e-9, 0.0, -1.0),
            ]);
            dirs.extend((0..64).map(|k| {
                let a = PI * k as f64 / 32.0;
                Vector::new(a.cos(), a.sin(), 0.3 * (k as f64 - 32.0) / 32.0)
            }));
            for d in dirs {
                let (a, b) = (fast.local_support_point(d), hull.local_support_point(d));
                assert_eq!(
                    (a.x.to_bits(), a.y.to_bits(), a.z.to_bits()),
                    (b.x.to_bits(), b.y.to_bits(), b.z.to_bits()),
                    "{d:?}"
                );
            }
            for k in 0..2000 {
                let tilt = if k % 4 == 0 { 1e-9 } else { 1.0 };
                let angle = tilt * rng.random_range(0.0..3.0);
                let pose = Pose::new(unit(&mut rng) * 0.3, unit(&mut rng) * angle);
                let (a, b) = (fast.compute_aabb(&pose), hull.compute_aabb(&pose));
                assert_eq!((a.mins, a.maxs), (b.mins, b.maxs), "{pose:?}");
            }
        }
    }
}
