//! The paper's KDE grid-search agent: smooth the swept success (and force) maps with kernel
//! density estimation and take the maximum (§4.1, §4.3).
//!
//! - **Pick-Up** (§4.1): Matlab `mvksdensity` over the lattice `[Hpu, Xpu, Φpu]` with a product
//!   Gaussian kernel whose per-axis bandwidth is the lattice step, weights `w = S · Ḡ`, i.e. the
//!   mean grasp score over all repetitions of a set (G is 0 for a failed episode, so this is the
//!   success rate times the mean score of the successes). The optimum is the lattice point of
//!   largest density; ties go to the first point in Matlab's column-major order.
//! - **Peg-in-Hole** (§4.3): Botev's diffusion KDE (`kde2d`) on the lattice `[Xpih, Φpih]`, once
//!   weighted by the success rate S and once by the force score `1 − min(F̄, 150 N)/150 N` (F̄ the
//!   mean per-episode peak force of a set, so low force scores high), both on the same box and
//!   256 × 256 mesh; kde2d takes no weights, so each is the weighted histogram with Kish's
//!   effective sample size (`kde::kde2d_weighted`). The two surfaces are multiplied; the optimum is
//!   the mesh node of largest product (it need not be a lattice point, like the paper's
//!   0.0035 m) within the swept box, and the secondary peaks are the other local maxima there above
//!   10 % of it.
//!
//!   The estimator's domain is a [`KdeDomain`]: by default kde2d's own (`kde2d(data)` in Matlab:
//!   the data's range widened by a quarter on each side), the call the paper most likely made,
//!   since it names no domain. The diffusion estimator reflects at its domain's walls, so on a
//!   domain as tight as the lattice the mass that would leave the box piles up at its edge and
//!   draws the optimum there (`benchmarks/results/identification/README.md`); that domain stays
//!   reachable as [`KdeDomain::Lattice`].

use serde::{Deserialize, Serialize};

use crate::input_error::InputError;
use crate::kde::{Kde2d, KdeError, ProductGaussianKde, WeightedKde2dOptions, kde2d_weighted, lattice_density};
use crate::lattice::Lattice;
use crate::set_summary::SetSummary;

/// The Pick-Up KDE and its optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PickUpKde {
    /// The density at every lattice point (lattice order).
    pub density: Vec<f64>,
    /// The weights used, per lattice point.
    pub weights: Vec<f64>,
    /// Index of the optimum in the lattice.
    pub optimum_index: usize,
    /// The optimum `[h_pu_m, x_pu_m, phi_pu_rad]`.
    pub optimum: [f64; 3],
}

/// Runs the Pick-Up KDE over a finished sweep (`summaries` in lattice order, one per point).
pub fn pick_up_kde(lattice: &Lattice, summaries: &[SetSummary]) -> Result<PickUpKde, KdeError> {
    check_complete(lattice, summaries)?;
    let weights: Vec<f64> = summaries.iter().map(|s| s.mean_grasp_score.max(0.0)).collect();
    let density = lattice_density(lattice, &weights, lattice.step())?;
    let optimum_index = lattice.argmax(&density)?;
    let p = lattice.point(optimum_index);
    Ok(PickUpKde {
        density,
        weights,
        optimum_index,
        optimum: [p[0], p[1], p[2]],
    })
}

impl PickUpKde {
    /// The density at `point` (`[h_pu_m, x_pu_m, phi_pu_rad]`, anywhere, not only on the
    /// lattice) relative to the optimum's: the same product-Gaussian estimator on `lattice`'s
    /// points with the sweep's weights and the lattice step as bandwidth, read off the lattice.
    /// A continuous reading for the identification's features, where the argmax jumps by whole
    /// steps. Errors when `lattice` is not the one the KDE was run on.
    pub fn relative_density_at(&self, lattice: &Lattice, point: [f64; 3]) -> Result<f64, KdeError> {
        InputError::check_length("lattice", lattice.len(), self.density.len())?;
        let kde = ProductGaussianKde::new(&lattice.points(), 3, Some(&self.weights), lattice.step())?;
        Ok(kde.evaluate(&point)? / self.density[self.optimum_index])
    }
}

/// One peak of the Peg-in-Hole product surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Xpih in metres.
    pub x_pih_m: f64,
    /// Φpih in radians.
    pub phi_pih_rad: f64,
    /// The product surface there, relative to its maximum.
    pub relative_height: f64,
}

/// The Peg-in-Hole KDEs, their product and its peaks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PegInHoleKde {
    /// The success-weighted density.
    pub success: Kde2d,
    /// The force-score-weighted density.
    pub force: Kde2d,
    /// Success density times force density, on the same mesh (`[ix * n + iy]`).
    pub product: Vec<f64>,
    /// The largest product inside the swept box.
    pub optimum: Peak,
    /// The local maxima of the product above 10 % of the optimum, other than the optimum, highest
    /// first.
    pub peaks: Vec<Peak>,
    /// Warnings, e.g. a bandwidth that collapsed below half a lattice step.
    pub warnings: Vec<String>,
    /// The box the estimator was solved on.
    pub domain: KdeDomain,
}

/// Mesh size of the Peg-in-Hole KDEs.
pub const PIH_MESH: usize = 256;

/// The box on which the Peg-in-Hole's diffusion KDE is solved.
///
/// Botev's estimator solves the heat equation with reflecting walls at the box's edges, so the
/// box is part of the estimate: mass that would diffuse out of a tight box is reflected back and
/// piles up at its walls, and the plug-in bandwidth grows with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KdeDomain {
    /// kde2d's default (`kde2d(data)` in Matlab, [`default_limits`](crate::kde::default_limits)):
    /// the lattice's range widened by a quarter of it on each side. The paper names no domain,
    /// so this is the likeliest call; the walls are far enough from the lattice that a map rising
    /// towards the box's edge keeps its maximum where the data put it.
    #[default]
    Data,
    /// The lattice's box widened by half a step (0.55 below, 0.45 above, off the histogram's bin
    /// edges): the domain of bottlegym 0.1's reproductions, before issue #30.
    Lattice,
}

impl KdeDomain {
    /// The accepted names, as the CLI and Python spell them.
    pub const NAMES: [&'static str; 2] = ["data", "lattice"];

    /// The domain's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Data => "data",
            Self::Lattice => "lattice",
        }
    }

    /// The box `(min_xy, max_xy)` for these lattice points.
    fn limits(
        self,
        points: &[[f64; 2]],
        lo: [f64; 2],
        hi: [f64; 2],
        step: [f64; 2],
    ) -> Result<([f64; 2], [f64; 2]), KdeError> {
        match self {
            Self::Data if (0..2).any(|a| hi[a] <= lo[a]) => Err(InputError::invalid(
                "kde_domain",
                self.name(),
                "kde2d's default box needs at least two lattice values on each axis; use \"lattice\"",
            )
            .into()),
            Self::Data => crate::kde::default_limits(points),
            // An asymmetric margin keeps the lattice off the histogram's bin edges (a point
            // exactly on an edge would fall into one bin or the other with the last bit of
            // rounding).
            Self::Lattice => Ok((
                [0, 1].map(|a| lo[a] - 0.55 * step[a]),
                [0, 1].map(|a| hi[a] + 0.45 * step[a]),
            )),
        }
    }
}

impl std::fmt::Display for KdeDomain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for KdeDomain {
    type Err = KdeError;

    fn from_str(s: &str) -> Result<Self, KdeError> {
        match s {
            "data" => Ok(Self::Data),
            "lattice" => Ok(Self::Lattice),
            other => Err(InputError::invalid("kde_domain", other, format!("one of {}", Self::NAMES.join(", "))).into()),
        }
    }
}

/// Runs the Peg-in-Hole KDEs over a finished sweep (`summaries` in lattice order) on `domain`.
pub fn peg_in_hole_kde(
    lattice: &Lattice,
    summaries: &[SetSummary],
    force_cap_n: f64,
    domain: KdeDomain,
) -> Result<PegInHoleKde, KdeError> {
    check_complete(lattice, summaries)?;
    let points: Vec<[f64; 2]> = (0..lattice.len())
        .map(|i| lattice.point(i))
        .map(|p| [p[0], p[1]])
        .collect();
    let w_success: Vec<f64> = summaries.iter().map(|s| s.success_rate).collect();
    let w_force: Vec<f64> = summaries
        .iter()
        .map(|s| 1.0 - s.mean_max_force_n.clamp(0.0, force_cap_n) / force_cap_n)
        .collect();
    let step = [lattice.step()[0], lattice.step()[1]];
    let lo = [lattice.origin()[0], lattice.origin()[1]];
    let hi = [lattice.end()[0], lattice.end()[1]];
    let (min_xy, max_xy) = domain.limits(&points, lo, hi, step)?;
    let options = WeightedKde2dOptions {
        lattice_step: Some(step),
        ..Default::default()
    };
    let mut warnings = Vec::new();
    let mut estimate = |name: &str, weights: &[f64]| -> Result<Kde2d, KdeError> {
        match kde2d_weighted(&points, weights, PIH_MESH, min_xy, max_xy, &options) {
            Ok(k) => {
                if k.collapsed {
                    warnings.push(format!(
                        "the {name} KDE's bandwidth {:?} collapsed below half a lattice step ({:?} steps): the surface is spiky",
                        k.kde.bandwidth, k.bandwidth_in_steps
                    ));
                }
                Ok(k.kde)
            }
            // A nearly uniform weight field (e.g. forces low everywhere) has no plug-in bandwidth:
            // smooth it with a fixed one-step Gaussian instead and say so.
            Err(KdeError::NoRoot { reason }) => {
                warnings.push(format!(
                    "the {name} KDE has no diffusion bandwidth ({reason}); smoothed with a Gaussian of one lattice step instead"
                ));
                fixed_bandwidth(&points, weights, step, min_xy, max_xy)
            }
            Err(e) => Err(e),
        }
    };
    let success = estimate("success", &w_success)?;
    let force = estimate("force", &w_force)?;
    let product: Vec<f64> = success.density.iter().zip(&force.density).map(|(a, b)| a * b).collect();
    let n = success.n;
    let mut peaks: Vec<(usize, usize, f64)> = Vec::new();
    // Peaks are searched inside the swept box only: the mesh's margin is extrapolation.
    let inside = |ix: usize, iy: usize| {
        (lo[0] - 1e-12..=hi[0] + 1e-12).contains(&success.x_mesh[ix])
            && (lo[1] - 1e-12..=hi[1] + 1e-12).contains(&success.y_mesh[iy])
    };
    let max = (0..n * n)
        .filter(|&k| inside(k / n, k % n))
        .map(|k| product[k])
        .fold(f64::MIN, f64::max);
    for ix in 0..n {
        for iy in 0..n {
            let v = product[ix * n + iy];
            if v < 0.1 * max || !inside(ix, iy) {
                continue;
            }
            let is_max = (ix.saturating_sub(1)..=(ix + 1).min(n - 1))
                .flat_map(|jx| (iy.saturating_sub(1)..=(iy + 1).min(n - 1)).map(move |jy| (jx, jy)))
                .filter(|&(jx, jy)| (jx, jy) != (ix, iy))
                .all(|(jx, jy)| {
                    let u = product[jx * n + jy];
                    // Strictly above the earlier neighbours, at least the later ones: one node per plateau.
                    if (jx, jy) < (ix, iy) { v > u } else { v >= u }
                });
            if is_max {
                peaks.push((ix, iy, v));
            }
        }
    }
    peaks.sort_by(|a, b| b.2.total_cmp(&a.2).then((a.0, a.1).cmp(&(b.0, b.1))));
    let to_peak = |&(ix, iy, v): &(usize, usize, f64)| Peak {
        x_pih_m: success.x_mesh[ix],
        phi_pih_rad: success.y_mesh[iy],
        relative_height: v / max,
    };
    // The optimum is the largest node inside the box, even where the surface still rises beyond
    // the box's edge (then it is no local maximum of the mesh); ties go to the first node.
    let best = (0..n * n)
        .filter(|&k| inside(k / n, k % n))
        .fold(None::<usize>, |b, k| match b {
            Some(b) if product[b] >= product[k] => Some(b),
            _ => Some(k),
        })
        .ok_or(InputError::EmptyData {
            field: "product surface",
        })?;
    let optimum = to_peak(&(best / n, best % n, product[best]));
    let peaks = peaks
        .iter()
        .filter(|&&(ix, iy, _)| ix * n + iy != best)
        .map(to_peak)
        .collect();
    Ok(PegInHoleKde {
        success,
        force,
        product,
        optimum,
        peaks,
        warnings,
        domain,
    })
}

impl PegInHoleKde {
    /// The product surface at `(x_pih_m, phi_pih_rad)` (bilinear between mesh nodes) relative to
    /// the optimum's: 1 at the optimum, `None` outside the estimator's box.
    ///
    /// A continuous reading of the surface, where the argmax jumps between distant plateaus: the
    /// identification's features are built from it. It is the product of the two surfaces, each
    /// read bilinearly; between mesh nodes that differs from a bilinear reading of `product` by
    /// a second-order term (4e-6 of the maximum at the paper's sets on the `paper` map), so it
    /// can exceed 1 by as much next to the optimum.
    pub fn relative_product_at(&self, x_pih_m: f64, phi_pih_rad: f64) -> Option<f64> {
        let value = |x: f64, phi: f64| Some(self.success.interpolate(x, phi)? * self.force.interpolate(x, phi)?);
        let max = value(self.optimum.x_pih_m, self.optimum.phi_pih_rad)?;
        Some(value(x_pih_m, phi_pih_rad)? / max)
    }

    /// The product at `(x_pih_m, phi_pih_rad)` relative to the largest product within
    /// `radius` (`[m, rad]`, an axis-aligned box) around it: 1 where the point is the top of its
    /// neighbourhood (a peak there), below 1 on a slope. `None` outside the box.
    pub fn local_prominence(&self, x_pih_m: f64, phi_pih_rad: f64, radius: [f64; 2]) -> Option<f64> {
        let here = self.relative_product_at(x_pih_m, phi_pih_rad)?;
        let (xm, ym) = (&self.success.x_mesh, &self.success.y_mesh);
        let n = self.success.n;
        let near = |mesh: &[f64], c: f64, r: f64| (0..n).filter(|&k| (mesh[k] - c).abs() <= r).collect::<Vec<_>>();
        let max = self.product[self.index_of(self.optimum)];
        let iys = near(ym, phi_pih_rad, radius[1]);
        let top = near(xm, x_pih_m, radius[0])
            .into_iter()
            .flat_map(|ix| iys.iter().map(move |&iy| ix * n + iy))
            .map(|k| self.product[k] / max)
            .fold(here, f64::max);
        Some(here / top)
    }

    fn index_of(&self, p: Peak) -> usize {
        let n = self.success.n;
        node(&self.success.x_mesh, p.x_pih_m) as usize * n + node(&self.success.y_mesh, p.phi_pih_rad) as usize
    }

    /// The lowest product density on the straight segment from peak `a` to peak `b` (in the mesh's
    /// index space, one sample per mesh step), relative to the lower of the two peaks: 1 means no
    /// valley between them, 0.6 that the surface drops to 60 % of the lower peak on the way
    /// (the paper's valley where "the bottle gets stuck on the edge of the hole", §4.3).
    pub fn valley_between(&self, a: &Peak, b: &Peak) -> f64 {
        let n = self.success.n;
        let (ax, ay) = (
            node(&self.success.x_mesh, a.x_pih_m),
            node(&self.success.y_mesh, a.phi_pih_rad),
        );
        let (bx, by) = (
            node(&self.success.x_mesh, b.x_pih_m),
            node(&self.success.y_mesh, b.phi_pih_rad),
        );
        let samples = (bx - ax).abs().max((by - ay).abs()).max(1.0) as usize;
        let at = |ix: f64, iy: f64| self.product[ix.round() as usize * n + iy.round() as usize];
        let lowest = (0..=samples)
            .map(|k| {
                let u = k as f64 / samples as f64;
                at(ax + u * (bx - ax), ay + u * (by - ay))
            })
            .fold(f64::INFINITY, f64::min);
        lowest / at(ax, ay).min(at(bx, by))
    }
}

/// The index of the node of the evenly spaced `mesh` nearest `v`, clamped to the mesh.
fn node(mesh: &[f64], v: f64) -> f64 {
    let last = (mesh.len() - 1) as f64;
    let step = (mesh[mesh.len() - 1] - mesh[0]) / last;
    ((v - mesh[0]) / step).round().clamp(0.0, last)
}

/// A product-Gaussian KDE with the lattice step as bandwidth, on kde2d's mesh, normalised like it.
fn fixed_bandwidth(
    points: &[[f64; 2]],
    weights: &[f64],
    step: [f64; 2],
    min_xy: [f64; 2],
    max_xy: [f64; 2],
) -> Result<Kde2d, KdeError> {
    let rows: Vec<[f64; 2]> = points.to_vec();
    let kde = ProductGaussianKde::from_rows(&rows, Some(weights), &step)?;
    let n = PIH_MESH;
    let mesh = |a: usize| {
        (0..n)
            .map(|k| min_xy[a] + k as f64 * (max_xy[a] - min_xy[a]) / (n - 1) as f64)
            .collect::<Vec<f64>>()
    };
    let (x_mesh, y_mesh) = (mesh(0), mesh(1));
    let nodes: Vec<f64> = x_mesh
        .iter()
        .flat_map(|&x| y_mesh.iter().flat_map(move |&y| [x, y]))
        .collect();
    let density = kde.evaluate_many(&nodes)?;
    Ok(Kde2d {
        bandwidth: step,
        t_star: f64::NAN,
        diffusion_time: [f64::NAN; 2],
        n,
        density,
        x_mesh,
        y_mesh,
        min_xy,
        max_xy,
        sample_size: points.len() as f64,
    })
}

fn check_complete(lattice: &Lattice, summaries: &[SetSummary]) -> Result<(), KdeError> {
    if summaries.len() != lattice.len() || summaries.iter().enumerate().any(|(i, s)| s.index != i) {
        return Err(InputError::LengthMismatch {
            field: "summaries",
            expected: lattice.len(),
            got: summaries.len(),
        }
        .into());
    }
    Ok(())
}
