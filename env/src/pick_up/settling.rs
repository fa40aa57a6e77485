//! When a Pick-Up failure is settled, so that its simulation can stop before the path ends.
//!
//! Most Pick-Up failures are over early in the circular motion: the fork rises away from a bottle
//! that still stands (missed, pushed away), lies on the table (tipped) or has fallen out of the
//! fork (slipped), and the remaining second of the path only lifts an empty fork. Stopping there
//! is safe when nothing the rest of the path does can change the verdict, which follows from
//! energy alone:
//!
//! - the fork's lowest point stays, for the rest of the path, 1 cm above the highest point the
//!   bottle could reach by turning all its kinetic energy into height: nothing touches the bottle
//!   again, and it can only lose energy (restitution is 0) to the table;
//! - then success is out of reach once the bottle's body could not get `min_lift_m` up;
//! - a bottle once lifted has `slipped`, whatever else it does;
//! - a bottle lying (tilted past `tipped_tilt_deg`) cannot stand up again when its energy is
//!   below that of the lowest pose tilted less, and it cannot be lifted: `tipped`;
//! - a standing bottle whose energy above its resting pose is less than half the barrier it
//!   would have to climb to tip over its base cannot tip, cannot be lifted, and can only creep
//!   across the table; its verdict (`missed` or `pushed_away`) is settled when its displacement
//!   is more than 2 mm, plus what friction could let it slide, away from `pushed_distance_m`
//!   (the largest creep measured was 0.3 mm).
//!
//! Guard bands keep every verdict clear of its threshold by more than a settled bottle can drift,
//! so the verdict and the grasp score (0 for a failure) are those of the whole path;
//! `outcome_check` compares both on thousands of noisy episodes.

use rapier3d::prelude::RigidBody;

use super::PickUpOutcomeThresholds;
use crate::bottle::BottleShapes;
use crate::math::{Iso, Vec3, from_vector, tilt_between};
use crate::scene::{SceneAssets, fork_parts};

/// How far the fork must stay above anything the bottle can reach: the speculative contact
/// margin is 5 mm, and the fork moves less than 2 mm between two steps.
const REACH_MARGIN_M: f64 = 0.01;
/// Distance of a lift from its thresholds below which a verdict is never settled early.
const LIFT_GUARD_M: f64 = 0.002;
/// Distance of a tilt from its threshold below which a verdict is never settled early.
const TILT_GUARD_RAD: f64 = 0.035;
/// Least distance of a standing bottle's displacement from its threshold for an early verdict.
const DISPLACEMENT_GUARD_M: f64 = 0.002;
/// Margin on the height a lying bottle's centre of mass would need to stand up, for the tilt
/// grid's resolution.
const STAND_UP_GUARD_M: f64 = 0.005;
/// Fraction of the tipping barrier a standing bottle's spare energy may reach.
const BARRIER_FRACTION: f64 = 0.5;
/// Resolution of the tilt grid the barriers are found on.
const GRID_TILT_STEP_DEG: f64 = 1.0;
const GRID_AZIMUTH_STEP_DEG: f64 = 5.0;

/// What a standing bottle has to climb to tip over its base.
#[derive(Debug, Clone, Copy)]
struct TippingBarrier {
    /// Lowest rise of the centre of mass, over all directions, to the top of the barrier.
    rise_m: f64,
    /// Smallest tilt at which the barrier peaks: a bottle tilted less is inside it.
    inner_tilt_rad: f64,
    /// Largest tilt at which it peaks: a bottle inside never tilts further.
    outer_tilt_rad: f64,
}

/// The geometry and thresholds that decide when a Pick-Up failure is settled, built once per
/// environment.
pub(crate) struct Settling {
    thresholds: PickUpOutcomeThresholds,
    gravity: f64,
    friction: f64,
    /// The corners of the fork's cuboids in its TCP frame.
    fork_corners: Vec<Vec3>,
    /// The largest distance of a point of the bottle from its centre of mass.
    extent: f64,
    /// The least distance from the centre of mass to the surface of the body cylinder that the
    /// lift is measured on: its lowest point is at least this far below the centre of mass.
    com_depth: f64,
    com_height: f64,
    /// Heights of the table top and of the resting bottle's centre of mass, and where it stands.
    table_z: f64,
    rest_com_z: f64,
    rest_xy: [f64; 2],
    /// Lowest height of the centre of mass above the table in any pose tilted less than the
    /// tipped threshold.
    stand_up_height: f64,
    barrier: Option<TippingBarrier>,
}

impl Settling {
    /// The settling rules for a bottle resting at `bottle_rest` with centre of mass at
    /// `rest_com_z`.
    pub(crate) fn new(
        assets: &SceneAssets,
        thresholds: &PickUpOutcomeThresholds,
        bottle_rest: &Iso,
        rest_com_z: f64,
    ) -> Self {
        let cfg = &assets.config;
        let b = &cfg.bottle;
        let fork_corners = fork_parts(&cfg.fork)
            .iter()
            .flat_map(|(at, [hx, hy, hz])| {
                (0..8).map(move |i| {
                    let sign = |bit: u32| if i & (1 << bit) == 0 { -1.0 } else { 1.0 };
                    (at * nalgebra::Point3::new(sign(0) * hx, sign(1) * hy, sign(2) * hz)).coords
                })
            })
            .collect();
        let points = below_com(&assets.bottle, b.com_height_m);
        let extent = points
            .iter()
            .map(|[x, y, dz]| (x * x + y * y + dz * dz).sqrt())
            .fold(0.0, f64::max);
        let tipped = thresholds.tipped_tilt_deg.to_radians();
        let (stand_up_height, barrier) = tilt_landscape(&points, tipped);
        Self {
            thresholds: *thresholds,
            gravity: cfg.physics.gravity_m_per_s2,
            friction: (cfg.materials.glass_friction + cfg.materials.table_friction) / 2.0,
            fork_corners,
            extent,
            com_depth: b
                .body_radius_m
                .min(b.com_height_m)
                .min(b.body_height_m - b.com_height_m),
            com_height: b.com_height_m,
            table_z: bottle_rest.translation.z,
            rest_com_z,
            rest_xy: [bottle_rest.translation.x, bottle_rest.translation.y],
            stand_up_height,
            barrier,
        }
    }

    /// The bookkeeping of one episode of `steps` steps.
    pub(crate) fn episode(&self, steps: u32) -> EpisodeSettling<'_> {
        EpisodeSettling {
            rules: self,
            floor: vec![f64::INFINITY; steps as usize + 1],
            filled_from: steps as usize,
        }
    }

    /// Whether the verdict on the bottle `rb` (pose `bottle`, highest lift so far `max_lift`)
    /// no longer depends on anything but the fork, and the highest point it could reach.
    fn verdict_settled(&self, rb: &RigidBody, bottle: &Iso, max_lift: f64) -> Option<f64> {
        if self.gravity <= 0.0 {
            return None;
        }
        let o = &self.thresholds;
        let rise = rb.kinetic_energy() / (rb.mass() * self.gravity);
        let com_z = rb.center_of_mass().z;
        // The highest the lowest point of the body can get, in any pose.
        let free_lift = com_z + rise - self.table_z - self.com_depth;
        if free_lift >= o.min_lift_m - LIFT_GUARD_M {
            return None;
        }
        let tilt = tilt_between(&Iso::identity(), bottle);
        let tipped = o.tipped_tilt_deg.to_radians();
        let settled = if max_lift > o.lifted_threshold_m {
            true
        } else if tilt > tipped + TILT_GUARD_RAD {
            com_z + rise < self.table_z + self.stand_up_height - STAND_UP_GUARD_M
                && free_lift < o.lifted_threshold_m - LIFT_GUARD_M
        } else if let Some(b) = self.barrier.filter(|b| tilt < b.inner_tilt_rad) {
            let spare = (com_z + rise - self.rest_com_z).max(0.0);
            // Inside the barrier the axis stays within `outer_tilt` of the vertical, so the
            // bottom stays within this of the table.
            let lift = com_z + rise - self.table_z - self.com_height * b.outer_tilt_rad.cos();
            let xy = [
                bottle.translation.x - self.rest_xy[0],
                bottle.translation.y - self.rest_xy[1],
            ];
            let displacement = (xy[0] * xy[0] + xy[1] * xy[1]).sqrt();
            let drift = DISPLACEMENT_GUARD_M + spare / self.friction.max(0.05);
            spare < BARRIER_FRACTION * b.rise_m
                && lift < o.lifted_threshold_m - LIFT_GUARD_M
                && (displacement - o.pushed_distance_m).abs() > drift
        } else {
            false
        };
        settled.then_some(com_z + rise + self.extent)
    }
}

/// The bottle's hull vertices as `[x, y, com_height - z]`: horizontal offsets from the axis and
/// depths below the centre of mass.
fn below_com(shapes: &BottleShapes, com_height: f64) -> Vec<[f64; 3]> {
    shapes
        .pieces
        .iter()
        .filter_map(|piece| piece.as_convex_polyhedron())
        .flat_map(|hull| hull.points().iter().map(|p| from_vector(*p)))
        .map(|p| [p.x, p.y, com_height - p.z])
        .collect()
}

/// The tilt landscape of the bottle standing on a plane: h(θ, ψ), the height of the centre of
/// mass above the plane when the bottle is tilted by θ towards the azimuth ψ and rests on its
/// lowest point, on a grid. Returns the lowest h of any tilt below `tipped` and the barrier
/// around the upright pose (`None` when it does not peak before `tipped`).
fn tilt_landscape(points: &[[f64; 3]], tipped: f64) -> (f64, Option<TippingBarrier>) {
    let height = |theta: f64, psi: f64| {
        let (s, c) = theta.sin_cos();
        let (sx, sy) = (s * psi.cos(), s * psi.sin());
        points
            .iter()
            .map(|[x, y, dz]| sx * x + sy * y + c * dz)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let tilt_step = GRID_TILT_STEP_DEG.to_radians();
    let tilts = (tipped / tilt_step).ceil() as usize;
    let azimuths = (360.0 / GRID_AZIMUTH_STEP_DEG).round() as usize;
    let mut lowest = f64::INFINITY;
    let mut barrier = Some(TippingBarrier {
        rise_m: f64::INFINITY,
        inner_tilt_rad: f64::INFINITY,
        outer_tilt_rad: 0.0,
    });
    let upright = height(0.0, 0.0);
    for a in 0..azimuths {
        let psi = (a as f64 * GRID_AZIMUTH_STEP_DEG).to_radians();
        let mut peak: Option<(f64, f64)> = None;
        let mut last = f64::NEG_INFINITY;
        for i in 0..=tilts {
            let theta = (i as f64 * tilt_step).min(tipped);
            let h = height(theta, psi);
            lowest = lowest.min(h);
            if peak.is_none() && i > 0 && h < last {
                peak = Some(((i - 1) as f64 * tilt_step, last));
            }
            last = h;
        }
        barrier = match (barrier, peak) {
            (Some(b), Some((theta, h))) => Some(TippingBarrier {
                rise_m: b.rise_m.min(h - upright),
                inner_tilt_rad: b.inner_tilt_rad.min(theta),
                // The grid may miss the true peak by a step.
                outer_tilt_rad: b.outer_tilt_rad.max(theta + tilt_step),
            }),
            _ => None,
        };
    }
    let barrier = barrier.filter(|b| b.rise_m > 0.0 && b.outer_tilt_rad < tipped - TILT_GUARD_RAD);
    (lowest, barrier)
}

/// The early-decision bookkeeping of one episode.
pub(crate) struct EpisodeSettling<'a> {
    rules: &'a Settling,
    /// `floor[k]`: the lowest height of the fork from the end of step `k` to the end of the path,
    /// filled backwards from the end down to the first step asked for.
    floor: Vec<f64>,
    filled_from: usize,
}

impl EpisodeSettling<'_> {
    /// Whether the verdict is settled after step `k`: the bottle's is (see the module docs), and
    /// the fork, moving along `gripper_at` in steps of `dt`, stays clear of it from now on.
    pub(crate) fn settled(
        &mut self,
        rb: &RigidBody,
        bottle: &Iso,
        max_lift: f64,
        k: u32,
        gripper_at: &impl Fn(f64) -> Iso,
        dt: f64,
    ) -> bool {
        let Some(top) = self.rules.verdict_settled(rb, bottle, max_lift) else {
            return false;
        };
        let k = k as usize;
        while self.filled_from > k {
            let j = self.filled_from - 1;
            let pose = gripper_at((j + 1) as f64 * dt);
            // Only the height of each corner matters: the third row of the rotation.
            let row = pose.rotation.to_rotation_matrix().matrix().row(2).transpose();
            let low = self
                .rules
                .fork_corners
                .iter()
                .map(|c| row.dot(c))
                .fold(f64::INFINITY, f64::min);
            self.floor[j] = self.floor[j + 1].min(pose.translation.z + low);
            self.filled_from = j;
        }
        self.floor[k] > top + REACH_MARGIN_M
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene_config::BottleConfig;

    #[test]
    fn the_upright_bottle_must_climb_a_few_millimetres_to_tip_and_lies_far_lower() {
        let cfg = BottleConfig::default();
        let points = below_com(&BottleShapes::build(&cfg).unwrap(), cfg.com_height_m);
        let (lowest, barrier) = tilt_landscape(&points, 30f64.to_radians());
        let b = barrier.expect("a barrier before 30°");
        // Tipping rolls the bottle over its rounded heel, a torus of radius h about the circle
        // of radius R - h at height h: the centre of mass, hc up, peaks at
        // sqrt((R - h)² + (hc - h)²) + h when tilted by atan((R - h) / (hc - h)): 4.0 mm at 17.7°.
        let (r, h, hc) = (
            cfg.body_radius_m - cfg.heel_radius_m,
            cfg.heel_radius_m,
            cfg.com_height_m,
        );
        let rise = (r * r + (hc - h) * (hc - h)).sqrt() + h - hc;
        let peak = (r / (hc - h)).atan();
        assert!((b.rise_m - rise).abs() < 0.0003, "{b:?}, expected {rise}");
        assert!(
            (b.inner_tilt_rad - peak).abs() < 1.5f64.to_radians(),
            "{b:?}, expected {peak}"
        );
        assert!(b.outer_tilt_rad < peak + 3f64.to_radians(), "{b:?}");
        // Tilted less than 30°, the centre of mass is never much below its upright height.
        assert!(lowest > 0.07, "{lowest}");
    }
}
