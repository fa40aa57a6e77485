//! The crate as cuboids on one dynamic body: floor, outer walls and the crossing dividers.
//!
//! Crate frame: origin at the centre of the floor's underside, x along the columns, y along the
//! rows, z up. The dividers run the whole length of the cavity and cross each other; as parts of
//! one body they never collide with each other.

use rapier3d::prelude::SharedShape;

use crate::math::{Iso, Vec3};
use crate::scene_config::{BottleConfig, CrateConfig};

/// One cuboid of the crate, in the crate frame.
#[derive(Clone)]
pub struct CratePart {
    /// Where the cuboid's centre sits in the crate frame.
    pub pose: Iso,
    /// Half extents along x, y, z.
    pub half_extents: Vec3,
    /// The shape, built once.
    pub shape: SharedShape,
}

/// All cuboids of the crate and the frame of its target hole.
#[derive(Clone)]
pub struct CrateGeometry {
    /// Floor, outer walls, dividers along x, dividers along y.
    pub parts: Vec<CratePart>,
    /// The target hole frame in the crate frame: origin at the centre of the cell's opening on
    /// the hole plane (the dividers' top), z up out of the hole, x and y along the crate's.
    pub hole_in_crate: Iso,
    /// Outer footprint along x and y.
    pub footprint_m: [f64; 2],
}

impl CrateGeometry {
    /// Lays out the crate described by `cfg` for a bottle of `bottle`'s size.
    pub fn build(cfg: &CrateConfig, bottle: &BottleConfig) -> Self {
        let [lx, ly] = cfg.cavity_m(bottle);
        let w = cfg.cell_width_m(bottle);
        let t = cfg.divider_thickness_m;
        let tw = cfg.wall_thickness_m;
        let f = cfg.floor_thickness_m;
        let hd = cfg.divider_height_m;
        let hw = cfg.wall_height_m - f;
        let (ox, oy) = (lx + 2.0 * tw, ly + 2.0 * tw);

        let mut parts = Vec::new();
        let mut push = |center: Vec3, half: Vec3| {
            parts.push(CratePart {
                pose: Iso::translation(center.x, center.y, center.z),
                half_extents: half,
                shape: SharedShape::cuboid(half.x, half.y, half.z),
            })
        };
        push(Vec3::new(0.0, 0.0, f / 2.0), Vec3::new(ox / 2.0, oy / 2.0, f / 2.0));
        for s in [-1.0, 1.0] {
            push(
                Vec3::new(s * (lx + tw) / 2.0, 0.0, f + hw / 2.0),
                Vec3::new(tw / 2.0, oy / 2.0, hw / 2.0),
            );
            push(
                Vec3::new(0.0, s * (ly + tw) / 2.0, f + hw / 2.0),
                Vec3::new(lx / 2.0, tw / 2.0, hw / 2.0),
            );
        }
        // Dividers between columns (normal along x), then between rows (normal along y).
        for i in 1..cfg.columns {
            let x = -lx / 2.0 + i as f64 * (w + t) - t / 2.0;
            push(Vec3::new(x, 0.0, f + hd / 2.0), Vec3::new(t / 2.0, ly / 2.0, hd / 2.0));
        }
        for j in 1..cfg.rows {
            let y = -ly / 2.0 + j as f64 * (w + t) - t / 2.0;
            push(Vec3::new(0.0, y, f + hd / 2.0), Vec3::new(lx / 2.0, t / 2.0, hd / 2.0));
        }

        let [c, r] = cfg.target_cell;
        let hole = Iso::translation(
            -lx / 2.0 + w / 2.0 + c as f64 * (w + t),
            -ly / 2.0 + w / 2.0 + r as f64 * (w + t),
            cfg.hole_plane_height_m(),
        );
        Self {
            parts,
            hole_in_crate: hole,
            footprint_m: [ox, oy],
        }
    }

    /// Total volume of the parts (crossings counted twice; they are a fraction of a percent).
    pub fn volume_m3(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| 8.0 * p.half_extents.x * p.half_extents.y * p.half_extents.z)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_target_cell_is_bounded_by_walls_at_the_clearance() {
        let bottle = BottleConfig::default();
        for cell in [[0, 0], [2, 2], [5, 4]] {
            let cfg = CrateConfig {
                target_cell: cell,
                ..CrateConfig::default()
            };
            let g = CrateGeometry::build(&cfg, &bottle);
            let hole = g.hole_in_crate.translation.vector;
            // Nearest wall face on each side of the hole centre, along x and y, at mid-divider height.
            for axis in 0..2 {
                for s in [-1.0, 1.0] {
                    let mut nearest = f64::INFINITY;
                    for p in &g.parts {
                        let c = p.pose.translation.vector;
                        let h = p.half_extents;
                        let other = 1 - axis;
                        let spans_other = (hole[other] - c[other]).abs() <= h[other];
                        let spans_z = (hole.z - 0.01 - c.z).abs() <= h.z;
                        let face = c[axis] - s * h[axis];
                        let d = s * (face - hole[axis]);
                        if spans_other && spans_z && d > -1e-12 {
                            nearest = nearest.min(d);
                        }
                    }
                    assert_relative_eq!(nearest, bottle.body_radius_m + cfg.clearance_m, epsilon = 1e-12);
                }
            }
        }
    }
}
