//! A convex hull of revolution that answers parry's support-point and bounding-box queries by
//! looking at a few vertices instead of all of them, with bit for bit the same answers.
//!
//! parry 0.31 finds a `ConvexPolyhedron`'s support point by scanning every vertex, and its
//! bounding box in a pose by transforming every vertex; the bottle's body hull has 420. GJK asks
//! for support points many times per contact pair and step, and rapier recomputes the box of
//! every moving collider every step: together a quarter of Pick-Up's step time.
//!
//! A lathed hull is rings of vertices at shared azimuths (see `bottle::lathe`). Along a direction
//! with a horizontal part, each ring's extreme vertex is the one whose azimuth is nearest the
//! direction's, so that vertex and its two neighbours on every ring hold every vertex the scan
//! could pick (the azimuth needs to be known only to within half a ring step, so a polynomial
//! stands in for libm's `atan2`). Among those, a vertex's dot product with the direction is
//! estimated ring by ring as height · d.z + radius · (its azimuth · d), which is within 1e-13 of
//! the hull's size of the true one (`LatheHull::new` checks every vertex); only the vertices
//! estimated within the tie tolerance (1e-11 of the size) of the best estimate are then looked at
//! the way parry looks at them:
//!
//! - a support point compares their exact dot products as the scan does (the first index among
//!   equals); directions within 1e-7 of the axis, where a ring's vertices nearly tie, fall back
//!   to the scan;
//! - a bounding box transforms them with parry's own transform and keeps the extreme coordinate.
//!   Rounding is monotonic, and the vertices left out are further from the extreme than the
//!   rotation's rounding error by orders of magnitude, so the box is parry's. Near-axial
//!   directions (within 1e-9) use every vertex of the rings near the extreme height.
//!
//! Unit tests compare both queries with parry's bit for bit on thousands of directions and poses,
//! and `outcome_check` every episode's outcome.

use std::collections::HashMap;
use std::f64::consts::PI;

use rapier3d::math::Matrix;
use rapier3d::parry::bounding_volume::{Aabb, BoundingSphere};
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use rapier3d::parry::shape::{
    ConvexPolyhedron, FeatureId, PolygonalFeature, PolygonalFeatureMap, Shape, ShapeType, SupportMap, TypedShape,
};
use rapier3d::parry::utils::point_cloud_support_point;
use rapier3d::prelude::{Pose, Real, Vector};

/// Relative size of a direction's horizontal part below which the rings are not trusted to
/// pick a support point: a vertex two steps from the nearest azimuth is then less extreme by at
/// least 4e-11 of the ring's radius, far more than a dot product's rounding error.
const AXIAL_TOLERANCE: f64 = 1e-7;
/// The same for the bounding box, whose candidates are compared after parry's transform: the
/// margin is then at least 3e-14 of the hull's size (128 sides), against rotation rounding errors
/// of 1e-15. A standing bottle tilts by about 1e-7, so its vertical extents come from three
/// vertices per ring rather than whole rings.
const AABB_AXIAL_TOLERANCE: f64 = 1e-9;
/// Vertices whose estimated coordinate is within this fraction of the hull's size (the largest
/// distance of a vertex from the bottle frame's origin, 0.1-0.25 m for the bottle's pieces) of the
/// extreme are transformed and compared: the estimates are within 1e-13 of it of the exact values
/// (`LatheHull::new` checks), parry's transform within about 1e-15.
const TIE_TOLERANCE: f64 = 1e-11;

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
    /// The unit horizontal direction of column `k`'s vertices.
    azimuths: Vec<Vector>,
    /// Height and radius of each ring, in the order of `columns[k]`.
    heights: Vec<f64>,
    radii: Vec<f64>,
}

/// The most ring groups a hull may have: the queries keep one [`Around`] per group on the stack.
/// A lathed bottle piece has one, or two with a square base.
const MAX_GROUPS: usize = 4;

/// The three columns of a group around a direction's azimuth, with the horizontal parts of the
/// direction along them.
#[derive(Clone, Copy)]
struct Around {
    columns: [usize; 3],
    horizontal: [f64; 3],
    /// The largest of `horizontal`.
    widest: f64,
}

impl Around {
    /// A placeholder, overwritten before use.
    const NONE: Self = Self {
        columns: [0; 3],
        horizontal: [0.0; 3],
        widest: f64::NEG_INFINITY,
    };
}

impl RingGroup {
    /// The vertex nearest azimuth `azimuth` (in [-2π, 2π], known to within half a step) and its
    /// two neighbours: the columns that hold every extreme vertex along a direction with that
    /// azimuth.
    fn columns_around(&self, azimuth: f64) -> [usize; 3] {
        let nearest = nearest_integer((azimuth - self.phase) * self.per_radian);
        // |k| is at most a few times `sides`: a division would cost more than these loops.
        let wrap = |mut k: i64| {
            while k < 0 {
                k += self.sides;
            }
            while k >= self.sides {
                k -= self.sides;
            }
            k as usize
        };
        [wrap(nearest - 1), wrap(nearest), wrap(nearest + 1)]
    }

    /// The columns around `azimuth`, the azimuth of `dir`.
    fn around(&self, azimuth: f64, dir: Vector) -> Around {
        let columns = self.columns_around(azimuth);
        let horizontal = columns.map(|k| self.azimuths[k].x * dir.x + self.azimuths[k].y * dir.y);
        Around {
            columns,
            horizontal,
            widest: horizontal[0].max(horizontal[1]).max(horizontal[2]),
        }
    }

    /// The largest estimate of a vertex's dot product with `dir` in these columns: height ·
    /// dir.z + radius · horizontal part.
    fn best_estimate(&self, dir: Vector, around: &Around) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for (z, r) in self.heights.iter().zip(&self.radii) {
            let e = z * dir.z + r * around.widest;
            if e > best {
                best = e;
            }
        }
        best
    }

    /// Calls `visit` with every vertex in these columns whose estimate is at least `floor`.
    fn visit_within(&self, dir: Vector, around: &Around, floor: f64, visit: &mut impl FnMut(usize)) {
        for (j, (z, r)) in self.heights.iter().zip(&self.radii).enumerate() {
            let height = z * dir.z;
            if height + r * around.widest < floor {
                continue;
            }
            for (k, h) in around.columns.into_iter().zip(around.horizontal) {
                if height + r * h >= floor {
                    visit(self.columns[k][j]);
                }
            }
        }
    }
}

/// A lathed convex hull with ring-indexed support and bounding-box queries.
#[derive(Debug, Clone)]
pub struct LatheHull {
    hull: ConvexPolyhedron,
    groups: Vec<RingGroup>,
    /// The largest distance of a vertex from the origin.
    extent: f64,
}

impl LatheHull {
    /// The convex hull it wraps (its exact vertices and faces, for drawing it).
    pub(crate) fn hull(&self) -> &ConvexPolyhedron {
        &self.hull
    }

    /// Wraps `hull`, built from `points` laid out ring by ring as `rings` says. `None` unless every
    /// input point is a distinct vertex of the hull and every vertex an input point (a ring point
    /// inside the hull would break the nearest-azimuth rule), and every ring is a circle's
    /// polygon as declared: one height, one radius, vertex `k` at azimuth `phase + 2πk/sides`
    /// (to within 1e-9 rad), every ring of a group at the same azimuths (to within 1e-13 of the
    /// hull's size, far inside the tie tolerance), and the rings have at most four layouts
    /// (sides and phase).
    pub(crate) fn new(hull: ConvexPolyhedron, points: &[Vector], rings: &[Ring]) -> Option<Self> {
        let key = |p: &Vector| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let index: HashMap<[u64; 3], usize> = hull.points().iter().enumerate().map(|(i, p)| (key(p), i)).collect();
        let total: usize = rings.iter().map(|r| r.sides as usize).sum();
        if index.len() != hull.points().len() || total != points.len() || hull.points().len() != points.len() {
            return None;
        }
        let extent = hull.points().iter().map(|p| p.length()).fold(0.0, f64::max);
        let vertices = hull.points();
        let mut next = points.iter();
        let mut groups: Vec<RingGroup> = Vec::new();
        for r in rings {
            let vertex = (0..r.sides)
                .map(|_| next.next().and_then(|p| index.get(&key(p)).copied()))
                .collect::<Option<Vec<_>>>()?;
            let first = vertices[*vertex.first()?];
            let (height, radius) = (first.z, first.x.hypot(first.y));
            let sides = i64::from(r.sides);
            let group = match groups.iter_mut().find(|g| g.sides == sides && g.phase == r.phase) {
                Some(g) => g,
                None => {
                    let azimuths: Vec<Vector> = vertex
                        .iter()
                        .map(|&i| Vector::new(vertices[i].x, vertices[i].y, 0.0).normalize_or_zero())
                        .collect();
                    // The nearest-azimuth rule finds columns from the declared layout: the
                    // vertices must sit where it says.
                    let as_declared = azimuths.iter().enumerate().all(|(k, u)| {
                        let a = r.phase + 2.0 * PI * k as f64 / r.sides as f64;
                        (*u - Vector::new(a.cos(), a.sin(), 0.0)).length() <= 1e-9
                    });
                    if !as_declared {
                        return None;
                    }
                    groups.push(RingGroup {
                        sides,
                        phase: r.phase,
                        per_radian: sides as f64 / (2.0 * PI),
                        columns: vec![Vec::new(); r.sides as usize],
                        azimuths,
                        heights: Vec::new(),
                        radii: Vec::new(),
                    });
                    groups.last_mut()?
                }
            };
            let on_circle = vertex.iter().zip(&group.azimuths).all(|(&i, u)| {
                let v = vertices[i];
                v.z == height && (Vector::new(v.x, v.y, 0.0) - *u * radius).length() <= 1e-13 * extent
            });
            if !on_circle {
                return None;
            }
            group.heights.push(height);
            group.radii.push(radius);
            for (column, i) in group.columns.iter_mut().zip(vertex) {
                column.push(i);
            }
        }
        (groups.len() <= MAX_GROUPS).then_some(Self { hull, groups, extent })
    }

    /// The azimuth of `dir` (in [-π, π]), or `None` when its horizontal part is less than
    /// `axial_tolerance` of it (or it is not finite): too close to the axis for the rings to tell.
    fn azimuth(dir: Vector, axial_tolerance: f64) -> Option<f64> {
        let horizontal = dir.x * dir.x + dir.y * dir.y;
        // False for a direction with a NaN too.
        let trusted = horizontal > axial_tolerance * axial_tolerance * dir.length_squared();
        trusted.then(|| approximate_atan2(dir.y, dir.x))
    }

    /// The vertex the scan picks along `dir` (the largest dot product, the first index among
    /// equals), found among the three vertices nearest the direction's azimuth on every ring; `None`
    /// when `dir` is too close to the axis for the rings to tell. Dot products are taken only of
    /// the vertices whose estimate (see [`Self::extreme_coordinate`]) is within the tie tolerance
    /// of the best estimate: the estimates are within 1e-13 of the hull's size of the dot
    /// products, so every vertex the scan could pick, ties included, is among them.
    fn support_index(&self, dir: Vector) -> Option<usize> {
        let azimuth = Self::azimuth(dir, AXIAL_TOLERANCE)?;
        // GJK's directions need not be unit: the estimates' errors scale with the length, which
        // the 1-norm bounds.
        let tolerance = TIE_TOLERANCE * self.extent * (dir.x.abs() + dir.y.abs() + dir.z.abs());
        let points = self.hull.points();
        let mut best = (f64::NEG_INFINITY, usize::MAX);
        self.visit_candidates(dir, azimuth, tolerance, |i| {
            let v = points[i].dot(dir);
            if v > best.0 || (v == best.0 && i < best.1) {
                best = (v, i);
            }
        });
        Some(best.1)
    }

    /// The largest world coordinate `axis` of a vertex in `position`, where `along` is that axis
    /// in the hull's frame (a row of the rotation, negated for the smallest coordinate, `sign =
    /// -1`). A vertex's coordinate less the translation is estimated as height · along.z +
    /// radius · (azimuth · along), the best estimate is found, and only the vertices estimated
    /// within the tie tolerance of it are transformed, with parry's transform, and compared: the
    /// one with the largest transformed coordinate is among them (module docs).
    /// `azimuth` is that of `along`, `None` when it is near-axial.
    fn extreme_coordinate(&self, position: &Pose, along: Vector, azimuth: Option<f64>, axis: usize, sign: f64) -> f64 {
        let Some(azimuth) = azimuth else {
            return self.extreme_coordinate_axial(position, along, axis, sign);
        };
        let points = self.hull.points();
        let mut coordinate = f64::NEG_INFINITY;
        self.visit_candidates(along, azimuth, TIE_TOLERANCE * self.extent, |i| {
            coordinate = coordinate.max(sign * (position * points[i])[axis]);
        });
        sign * coordinate
    }

    /// Calls `visit` with the vertices, among the three columns around `azimuth` (that of `dir`)
    /// in every group, whose estimated dot product with `dir` is within `tolerance` of the best
    /// estimate.
    fn visit_candidates(&self, dir: Vector, azimuth: f64, tolerance: f64, mut visit: impl FnMut(usize)) {
        let mut around = [Around::NONE; MAX_GROUPS];
        let mut best = f64::NEG_INFINITY;
        for (g, a) in self.groups.iter().zip(&mut around) {
            *a = g.around(azimuth, dir);
            let e = g.best_estimate(dir, a);
            if e > best {
                best = e;
            }
        }
        for (g, a) in self.groups.iter().zip(&around) {
            g.visit_within(dir, a, best - tolerance, &mut visit);
        }
    }

    /// [`Self::extreme_coordinate`] along a near-axial direction, where a ring's vertices nearly
    /// tie: every vertex of the rings whose height along `along` is within reach of the highest
    /// is estimated (a vertex's horizontal offset moves its coordinate by at most its radius times
    /// the horizontal part).
    fn extreme_coordinate_axial(&self, position: &Pose, along: Vector, axis: usize, sign: f64) -> f64 {
        let tolerance = TIE_TOLERANCE * self.extent;
        let horizontal = (along.x * along.x + along.y * along.y).sqrt();
        let estimate = |g: &RingGroup, j: usize, k: usize| {
            g.heights[j] * along.z + g.radii[j] * (g.azimuths[k].x * along.x + g.azimuths[k].y * along.y)
        };
        let rings = || {
            self.groups
                .iter()
                .flat_map(|g| (0..g.heights.len()).map(move |j| (g, j)))
        };
        let top = rings()
            .map(|(g, j)| g.heights[j] * along.z)
            .fold(f64::NEG_INFINITY, f64::max);
        let near_top = |&(g, j): &(&RingGroup, usize)| {
            g.heights[j] * along.z + g.radii[j] * horizontal >= top - self.extent * horizontal - tolerance
        };
        let best = rings()
            .filter(near_top)
            .flat_map(|(g, j)| (0..g.columns.len()).map(move |k| estimate(g, j, k)))
            .fold(f64::NEG_INFINITY, f64::max);
        let points = self.hull.points();
        let mut coordinate = f64::NEG_INFINITY;
        for (g, j) in rings().filter(near_top) {
            for k in 0..g.columns.len() {
                if estimate(g, j, k) >= best - tolerance {
                    coordinate = coordinate.max(sign * (position * points[g.columns[k][j]])[axis]);
                }
            }
        }
        sign * coordinate
    }

    /// The bounding box of the hull in the finite `position`, equal to
    /// `ConvexPolyhedron::aabb(position)` bit for bit (module docs).
    fn fast_aabb(&self, position: &Pose) -> Aabb {
        let rotation = Matrix::from_quat(position.rotation);
        let mut mins = Vector::ZERO;
        let mut maxs = Vector::ZERO;
        for axis in 0..3 {
            let dir = rotation.row(axis);
            // The opposite direction's azimuth is half a turn on: one approximation serves both.
            let azimuth = Self::azimuth(dir, AABB_AXIAL_TOLERANCE);
            maxs[axis] = self.extreme_coordinate(position, dir, azimuth, axis, 1.0);
            mins[axis] = self.extreme_coordinate(position, -dir, azimuth.map(|a| a + PI), axis, -1.0);
        }
        Aabb::new(mins, maxs)
    }
}

/// `atan2(y, x)` within 3e-4 rad (a ring's half step is at least π/128 = 0.025 rad), for a
/// finite, nonzero `(x, y)`: a ring's nearest vertex needs no more, and libm's `atan2` took a
/// tenth of the support queries' time.
fn approximate_atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let a = ax.min(ay) / ax.max(ay);
    let s = a * a;
    // Minimax polynomial of atan on [0, 1].
    let mut r = (((-0.046_496_474_9 * s + 0.159_314_22) * s - 0.327_622_764) * s + 1.0) * a;
    if ay > ax {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// The integer nearest `x` (|x| is at most a few hundred here), without the libm call
/// `f64::round` makes on baseline x86-64.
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
        if position.is_finite() {
            self.fast_aabb(position)
        } else {
            // Whatever parry makes of it, rapier's quarantine judges.
            self.hull.compute_aabb(position)
        }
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
    use rapier3d::math::Rotation;

    /// A vector's bit patterns, so that bit-for-bit comparisons tell -0.0 from 0.0.
    fn bits(v: Vector) -> [u64; 3] {
        v.to_array().map(f64::to_bits)
    }

    /// A box's bit patterns.
    fn box_bits(b: Aabb) -> [[u64; 3]; 2] {
        [bits(b.mins), bits(b.maxs)]
    }

    #[test]
    fn rings_off_their_declared_azimuths_are_refused() {
        let sides = 16;
        let points: Vec<Vector> = [0.0, 0.1]
            .iter()
            .flat_map(|&z| {
                (0..sides).map(move |k| {
                    let a = 2.0 * PI * k as f64 / sides as f64;
                    Vector::new(0.05 * a.cos(), 0.05 * a.sin(), z)
                })
            })
            .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        let rings = |phase: f64| vec![Ring { sides, phase }, Ring { sides, phase }];
        assert!(LatheHull::new(hull.clone(), &points, &rings(0.0)).is_some());
        let step = 2.0 * PI / sides as f64;
        assert!(LatheHull::new(hull.clone(), &points, &rings(1.5 * step)).is_none());
        assert!(LatheHull::new(hull, &points, &rings(1e-6)).is_none());
    }

    #[test]
    fn hulls_of_up_to_four_ring_layouts_are_wrapped_and_answer_like_parry() {
        // A barrel of rings, each turned by its own phase: one ring group per ring.
        let sides = 12;
        let barrel = |n: usize| {
            let rings: Vec<Ring> = (0..n)
                .map(|i| Ring {
                    sides,
                    phase: i as f64 * 0.1,
                })
                .collect();
            let points: Vec<Vector> = rings
                .iter()
                .enumerate()
                .flat_map(|(i, ring)| {
                    let z = 0.03 * i as f64;
                    let r = 0.04 + 0.01 * (PI * i as f64 / n as f64).sin();
                    (0..sides).map(move |k| {
                        let a = ring.phase + 2.0 * PI * k as f64 / sides as f64;
                        Vector::new(r * a.cos(), r * a.sin(), z)
                    })
                })
                .collect();
            let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
            LatheHull::new(hull, &points, &rings)
        };
        assert!(barrel(MAX_GROUPS + 1).is_none());
        let lathe = barrel(MAX_GROUPS).expect("four layouts are wrapped");
        assert_eq!(lathe.groups.len(), MAX_GROUPS);
        let mut rng = episode_rng(11);
        for _ in 0..2000 {
            let dir = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            assert_eq!(
                bits(lathe.local_support_point(dir)),
                bits(lathe.hull.local_support_point(dir)),
                "support along {dir:?}"
            );
            let axis = Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0).normalize_or_zero();
            let pose = Pose::from_parts(dir, Rotation::from_axis_angle(axis, rng.random_range(0.0..0.5)));
            assert_eq!(
                box_bits(lathe.compute_aabb(&pose)),
                box_bits(lathe.hull.compute_aabb(&pose)),
                "box in {pose:?}"
            );
        }
    }

    #[test]
    fn approximate_azimuth_is_within_its_bound_in_every_quadrant() {
        let mut worst = 0.0f64;
        for k in 0..=100_000 {
            let a = -PI + 2.0 * PI * k as f64 / 100_000.0;
            for r in [1e-12, 1.0, 1e9] {
                let (x, y) = (r * a.cos(), r * a.sin());
                let mut err = (approximate_atan2(y, x) - y.atan2(x)).abs();
                // -π and π are the same azimuth.
                err = err.min((err - 2.0 * PI).abs());
                worst = worst.max(err);
            }
        }
        assert!(worst < 3e-4, "{worst}");
        assert_eq!(approximate_atan2(0.0, 1.0), 0.0);
        assert_eq!(approximate_atan2(1.0, 0.0), PI / 2.0);
    }

    #[test]
    fn every_bottle_piece_answers_like_the_hull_it_wraps_bit_for_bit() {
        // The configuration's limits on the ring count and the default.
        for segments in [8, 32, 128] {
            pieces_answer_like_their_hulls(segments);
        }
    }

    fn pieces_answer_like_their_hulls(segments: u32) {
        let cfg = BottleConfig {
            segments,
            ..BottleConfig::default()
        };
        let shapes = BottleShapes::build(&cfg).unwrap();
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
            // Ring azimuths and the midpoints between them, where two vertices tie.
            let n = 2 * segments;
            dirs.extend((0..2 * n).map(|k| {
                let a = PI * k as f64 / n as f64;
                Vector::new(a.cos(), a.sin(), 0.3 * (k as f64 - n as f64) / n as f64)
            }));
            // Horizontal parts from far below to just above the axial tolerance.
            dirs.extend((0..40).map(|k| {
                let h = 10f64.powf(-15.0 + 0.25 * k as f64);
                let a = 0.37 * k as f64;
                Vector::new(h * a.cos(), h * a.sin(), if k % 2 == 0 { 1.0 } else { -1.0 })
            }));
            // GJK's directions are not always unit.
            let scaled: Vec<Vector> = dirs.iter().flat_map(|d| [*d * 1e-6, *d * 1e6]).collect();
            dirs.extend(scaled);
            for d in dirs {
                assert_eq!(
                    bits(fast.local_support_point(d)),
                    bits(hull.local_support_point(d)),
                    "{d:?}"
                );
            }
            // Random poses, poses within a hair of upright (around the axial tolerance, where the
            // box's vertical extremes come from whole rings), a standing bottle turned about its
            // axis, and poses with the axis horizontal or at exact right angles.
            let mut poses: Vec<Pose> = (0..9000)
                .map(|k| {
                    let tilt = [1.0, 1e-13, 1e-12, 3e-12, 1e-11, 1e-9, 3e-9, 1e-7, 1e-3][k % 9];
                    let angle = tilt * rng.random_range(0.0..3.0);
                    Pose::new(unit(&mut rng) * 0.3, unit(&mut rng) * angle)
                })
                .collect();
            poses.extend((0..64).map(|k| Pose::new(Vector::new(0.1, -0.2, 0.02), Vector::Z * (PI * k as f64 / 32.0))));
            poses.extend((0..16).flat_map(|k| {
                let a = PI / 2.0 * k as f64;
                [
                    Pose::new(Vector::ZERO, Vector::X * a),
                    Pose::new(Vector::ZERO, Vector::Y * a),
                ]
            }));
            // Tilted by a hair about a horizontal axis and turned anywhere about the bottle's:
            // the vertical extremes then fall anywhere between two columns.
            poses.extend((0..4000).map(|k| {
                let tilt = [1e-9, 1.01e-9, 2e-9, 1e-8, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15, 3e-16][k % 10];
                let axis = Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0).normalize();
                let spin = Rotation::from_rotation_z(rng.random_range(0.0..2.0 * PI));
                let at = Vector::new(rng.random_range(-5.0..5.0), 1000.0 * rng.random_range(-1.0..1.0), -0.0);
                Pose::from_parts(at, Rotation::from_axis_angle(axis, tilt) * spin)
            }));
            poses.push(Pose::IDENTITY);
            for pose in poses {
                assert_eq!(
                    box_bits(fast.compute_aabb(&pose)),
                    box_bits(hull.compute_aabb(&pose)),
                    "{pose:?}"
                );
            }
            let nan = Pose::new(Vector::new(f64::NAN, 0.0, 0.0), Vector::ZERO);
            assert!(!fast.compute_aabb(&nan).mins.is_finite());
        }
    }
}
