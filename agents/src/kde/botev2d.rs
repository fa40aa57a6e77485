//! Botev's 2-D diffusion KDE, a port of `kde2d.m` (Botev, Grotowski & Kroese 2010) that keeps
//! Matlab's quirks so that it reproduces Matlab and `kde_diffusion.kde2d` to rounding.
//!
//! The quirks kept on purpose: the bandwidth equation solved is `t = (t − τ(t))/τ(t)` (Matlab's
//! `fzero(@(t)(t - evolve(t)), [0, 0.1])`), not `t = τ(t)`; points are binned as `histc` does
//! and those outside the box are dropped while still counted in `N`; the output mesh is
//! `MIN + k·range/(n−1)` although the bins are centred at `MIN + (k+½)·range/n`; and there is
//! no fallback when no root exists (an error is returned).

use serde::{Deserialize, Serialize};

use super::dct::{dct2d, idct2d};
use super::error::{KdeError, Result};
use super::zeroin::zeroin;
use crate::input_error::InputError;
use std::f64::consts::PI;

/// The largest grid size `n` accepted: the dense cosine transforms cost `O(n³)` (measured on one
/// core: 20 ms at the default 256, 1.7 s at 1024, so roughly 14 s at 2048).
pub const MAX_GRID: usize = 2048;

/// The upper end of the bracket searched for `t*`, as in `kde2d.m`.
const T_MAX: f64 = 0.1;

/// The result of [`kde2d`]: Matlab's `[bandwidth, density, X, Y]` plus the diffusion times.
///
/// **Orientation:** `density` is row-major with **rows following x**: `density[ix * n + iy]` is
/// the estimate at `(x_mesh[ix], y_mesh[iy])`, as `kde_diffusion` returns it. Matlab's `density`
/// is the transpose (rows follow y, image order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kde2d {
    /// Kernel standard deviations `[bx, by]` in data units: `√t_x · range_x`, `√t_y · range_y`.
    pub bandwidth: [f64; 2],
    /// The root `t*` of Botev's fixed-point equation, in units of the unit square.
    pub t_star: f64,
    /// The diffusion times `[t_x, t_y]` on the unit square that give `bandwidth`.
    pub diffusion_time: [f64; 2],
    /// The grid size: the requested `n` rounded up to a power of two.
    pub n: usize,
    /// The `n × n` density, row-major, rows following x (see the type's docs).
    pub density: Vec<f64>,
    /// Matlab's mesh along x: `min_xy[0] + k · (max_xy[0] − min_xy[0]) / (n − 1)`.
    pub x_mesh: Vec<f64>,
    /// Matlab's mesh along y: `min_xy[1] + k · (max_xy[1] − min_xy[1]) / (n − 1)`.
    pub y_mesh: Vec<f64>,
    /// Lower corner of the box.
    pub min_xy: [f64; 2],
    /// Upper corner of the box.
    pub max_xy: [f64; 2],
    /// The sample size `N` used in the plug-in formulas: the number of rows for [`kde2d`], an
    /// effective size for the weighted variants.
    pub sample_size: f64,
}

impl Kde2d {
    /// The density at mesh node `(x_mesh[ix], y_mesh[iy])`, `None` out of range.
    pub fn at(&self, ix: usize, iy: usize) -> Option<f64> {
        (ix < self.n && iy < self.n).then(|| self.density[ix * self.n + iy])
    }

    /// The mesh node `(ix, iy)` with the largest density. Ties go to the first in row-major
    /// order, which is also Matlab's `max(density(:))` order (its `density` is transposed and
    /// column-major).
    pub fn argmax(&self) -> (usize, usize) {
        let mut best = 0;
        for (i, v) in self.density.iter().enumerate() {
            if *v > self.density[best] {
                best = i;
            }
        }
        (best / self.n, best % self.n)
    }

    /// `Σ density · (range_x/n) · (range_y/n)`: 1 to rounding when every point lies in the box,
    /// otherwise the share of points inside.
    pub fn integral(&self) -> f64 {
        let cell = (self.max_xy[0] - self.min_xy[0]) * (self.max_xy[1] - self.min_xy[1]) / (self.n * self.n) as f64;
        self.density.iter().sum::<f64>() * cell
    }

    /// The density at `(x, y)` by bilinear interpolation between the mesh nodes, `None` outside
    /// the box or for a non-finite coordinate.
    ///
    /// This is how a parameter lattice coarser than the mesh (e.g. the 13 × 46 Peg-in-Hole
    /// lattice) reads the surface.
    pub fn interpolate(&self, x: f64, y: f64) -> Option<f64> {
        let locate = |v: f64, axis: usize| -> Option<(usize, f64)> {
            let lo = self.min_xy[axis];
            let hi = self.max_xy[axis];
            if !(v >= lo && v <= hi) {
                return None;
            }
            let s = (v - lo) / (hi - lo) * (self.n - 1) as f64;
            let i = (s.floor() as usize).min(self.n - 2);
            Some((i, s - i as f64))
        };
        let (ix, fx) = locate(x, 0)?;
        let (iy, fy) = locate(y, 1)?;
        let d = |i: usize, j: usize| self.density[i * self.n + j];
        Some(
            (1.0 - fx) * ((1.0 - fy) * d(ix, iy) + fy * d(ix, iy + 1))
                + fx * ((1.0 - fy) * d(ix + 1, iy) + fy * d(ix + 1, iy + 1)),
        )
    }
}

/// Botev's diffusion KDE of 2-D `data` on an `n × n` grid over the box `[min_xy, max_xy]`,
/// following `kde2d.m` step by step (see the module docs for the quirks kept).
///
/// `n` is rounded up to a power of two (Matlab's default is 256). Rows outside the box, or with
/// a NaN, are dropped but still count in `N`, as in Matlab.
///
/// Errors when `data` is empty or has no point in the box, `n` is outside `[2, MAX_GRID]`, a
/// limit is not finite or `min_xy[j] >= max_xy[j]`, or the bandwidth equation has no root in `[0, 0.1]` (e.g. a few
/// collinear points).
///
/// # Example
///
/// ```
/// use bottlegym_agents::kde::kde2d;
/// // A deterministic, roughly Gaussian cloud of 400 points.
/// let data: Vec<[f64; 2]> = (0..400)
///     .map(|i| {
///         let (u, v) = ((i as f64 + 0.5) / 400.0, ((i * 37) % 400) as f64 / 400.0 + 0.001);
///         let r = (-2.0 * u.ln()).sqrt();
///         let a = 2.0 * std::f64::consts::PI * v;
///         [r * a.cos(), 0.5 * r * a.sin()]
///     })
///     .collect();
/// let kde = kde2d(&data, 64, [-5.0, -5.0], [5.0, 5.0]).unwrap();
/// assert_eq!(kde.n, 64);
/// assert!((kde.integral() - 1.0).abs() < 1e-12);
/// assert!(kde.bandwidth[0] > kde.bandwidth[1]); // x is spread twice as wide as y
/// ```
pub fn kde2d(data: &[[f64; 2]], n: usize, min_xy: [f64; 2], max_xy: [f64; 2]) -> Result<Kde2d> {
    if data.is_empty() {
        return Err(InputError::EmptyData { field: "data" }.into());
    }
    let n = grid_size(n)?;
    check_limits(min_xy, max_xy)?;
    let count = data.len() as f64;
    let inv = 1.0 / count;
    let hist = histogram(
        data.iter().map(|p| (*p, inv)),
        n,
        min_xy,
        max_xy,
        "data inside [min_xy, max_xy]",
    )?;
    from_histogram(hist, n, min_xy, max_xy, count)
}

/// Matlab's default box for [`kde2d`]: the data's range widened by a quarter of it on each
/// side, per axis.
///
/// Errors when `data` is empty, a coordinate is not finite, or all points share an x or a y
/// (the box would be empty).
pub fn default_limits(data: &[[f64; 2]]) -> Result<([f64; 2], [f64; 2])> {
    if data.is_empty() {
        return Err(InputError::EmptyData { field: "data" }.into());
    }
    InputError::check_finite("data", data.as_flattened())?;
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in data {
        for j in 0..2 {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    let mut min_xy = [0.0; 2];
    let mut max_xy = [0.0; 2];
    for j in 0..2 {
        let r = hi[j] - lo[j];
        max_xy[j] = hi[j] + r / 4.0;
        min_xy[j] = lo[j] - r / 4.0;
    }
    check_limits(min_xy, max_xy)?;
    Ok((min_xy, max_xy))
}

/// `n` rounded up to a power of two, after checking that it is in `[2, MAX_GRID]`.
pub(crate) fn grid_size(n: usize) -> Result<usize> {
    if !(2..=MAX_GRID).contains(&n) {
        return Err(InputError::invalid(
            "n",
            n,
            format!("must be in [2, {MAX_GRID}] (it is rounded up to a power of two)"),
        )
        .into());
    }
    Ok(n.next_power_of_two())
}

/// Checks that the box is finite and not empty along either axis.
pub(crate) fn check_limits(min_xy: [f64; 2], max_xy: [f64; 2]) -> Result<()> {
    const NAMES: [(&str, &str); 2] = [("min_xy[0]", "max_xy[0]"), ("min_xy[1]", "max_xy[1]")];
    for j in 0..2 {
        let (lo_name, hi_name) = NAMES[j];
        let range = max_xy[j] - min_xy[j];
        if !min_xy[j].is_finite() {
            return Err(InputError::invalid(lo_name, min_xy[j], "must be finite").into());
        }
        if !(max_xy[j].is_finite() && range > 0.0 && range.is_finite()) {
            return Err(InputError::invalid(
                hi_name,
                max_xy[j],
                format!("must be finite and > {lo_name} = {}", min_xy[j]),
            )
            .into());
        }
    }
    Ok(())
}

/// The histogram of points with masses on the `n × n` grid over `[min_xy, max_xy]`: each point's
/// mass added to its [`bin`], in order; points of zero mass and points outside the box are left
/// out. Errors ([`InputError::EmptyData`] naming `field`) when no point with mass is inside.
pub(crate) fn histogram(
    points: impl IntoIterator<Item = ([f64; 2], f64)>,
    n: usize,
    min_xy: [f64; 2],
    max_xy: [f64; 2],
    field: &'static str,
) -> Result<Vec<f64>> {
    let mut hist = vec![0.0; n * n];
    let mut inside = false;
    for (p, m) in points {
        if m > 0.0
            && let Some(b) = bin(p, n, min_xy, max_xy)
        {
            hist[b] += m;
            inside = true;
        }
    }
    if inside {
        Ok(hist)
    } else {
        Err(InputError::EmptyData { field }.into())
    }
}

/// The flat histogram bin (`ix * n + iy`) of point `p`, as Matlab's `histc(u, 0:1/n:1)` with
/// the last edge folded into the last bin; `None` outside the box or for NaN.
pub(crate) fn bin(p: [f64; 2], n: usize, min_xy: [f64; 2], max_xy: [f64; 2]) -> Option<usize> {
    let mut b = [0usize; 2];
    for j in 0..2 {
        let u = (p[j] - min_xy[j]) / (max_xy[j] - min_xy[j]);
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        // n is a power of two, so u·n and the edges k/n are exact: floor(u·n) is histc's bin.
        b[j] = if u == 1.0 {
            n - 1
        } else {
            (u * n as f64).floor() as usize
        };
    }
    Some(b[0] * n + b[1])
}

/// Everything after binning: bandwidth selection on the histogram `hist` (row-major, rows
/// following x, summing to the share of the sample inside the box) and smoothing, with
/// `sample_size` as Botev's `N`.
pub(crate) fn from_histogram(
    hist: Vec<f64>,
    n: usize,
    min_xy: [f64; 2],
    max_xy: [f64; 2],
    sample_size: f64,
) -> Result<Kde2d> {
    let a = dct2d(&hist, n);
    drop(hist);
    let a2: Vec<f64> = a.iter().map(|v| v * v).collect();
    let plugin = PlugIn::new(&a2, n, sample_size);
    // fzero's default TolX = eps stops at |c − b|/2 <= 2·eps·max(|b|, 1) = 2·eps on [0, 0.1];
    // zeroin's tol/2 term gives the same.
    let g = |t: f64| {
        let tau = plugin.tau(t);
        t - (t - tau) / tau
    };
    let t_star = zeroin(g, 0.0, T_MAX, 4.0 * f64::EPSILON).map_err(|e| KdeError::NoRoot { reason: e.to_string() })?;
    let [p20, p02, p11] = plugin.order2(t_star);
    let common = 4.0 * PI * sample_size * (p11 + (p20 * p02).sqrt());
    let t_x = (p02.powf(0.75) / (common * p20.powf(0.75))).powf(1.0 / 3.0);
    let t_y = (p20.powf(0.75) / (common * p02.powf(0.75))).powf(1.0 / 3.0);
    if !(t_x.is_finite() && t_y.is_finite() && t_x > 0.0 && t_y > 0.0) {
        return Err(KdeError::NoRoot {
            reason: format!("t_star = {t_star} gives diffusion times t_x = {t_x}, t_y = {t_y}"),
        });
    }

    let decay = |t: f64| -> Vec<f64> { (0..n).map(|k| (-PI * PI * (k * k) as f64 * t / 2.0).exp()).collect() };
    let (ex, ey) = (decay(t_x), decay(t_y));
    let mut a_t = a;
    for r in 0..n {
        for c in 0..n {
            a_t[r * n + c] *= ex[r] * ey[c];
        }
    }
    let range = [max_xy[0] - min_xy[0], max_xy[1] - min_xy[1]];
    let scale = (n * n) as f64 / (range[0] * range[1]);
    let mut density = idct2d(&a_t, n);
    for v in &mut density {
        *v *= scale;
    }
    let mesh = |j: usize| -> Vec<f64> {
        let step = range[j] / (n - 1) as f64;
        (0..n).map(|k| min_xy[j] + k as f64 * step).collect()
    };
    Ok(Kde2d {
        bandwidth: [t_x.sqrt() * range[0], t_y.sqrt() * range[1]],
        t_star,
        diffusion_time: [t_x, t_y],
        n,
        density,
        x_mesh: mesh(0),
        y_mesh: mesh(1),
        min_xy,
        max_xy,
        sample_size,
    })
}

/// The plug-in machinery of `kde2d.m`: the density functionals ψ estimated from the squared DCT
/// coefficients, and the fixed-point map τ(t).
struct PlugIn<'a> {
    /// Squared DCT coefficients, rows following x.
    a2: &'a [f64],
    n: usize,
    /// `k²` as floats: `k^(2·5)` overflows integers for k = 255.
    k2: Vec<f64>,
    sample_size: f64,
}

impl<'a> PlugIn<'a> {
    fn new(a2: &'a [f64], n: usize, sample_size: f64) -> Self {
        Self {
            a2,
            n,
            k2: (0..n).map(|k| (k * k) as f64).collect(),
            sample_size,
        }
    }

    /// `psi(sx, sy, t)`: the estimate of `∫ (∂_x^{2 sx} ∂_y^{2 sy} f) f` at diffusion time `t`,
    /// with `sx` counting derivative pairs along the rows (x).
    fn psi(&self, sx: i32, sy: i32, t: f64) -> f64 {
        let n = self.n;
        let w: Vec<f64> = self
            .k2
            .iter()
            .enumerate()
            .map(|(k, k2)| (-PI * PI * k2 * t).exp() * if k == 0 { 1.0 } else { 0.5 })
            .collect();
        let wx: Vec<f64> = w.iter().zip(&self.k2).map(|(w, k2)| w * k2.powi(sx)).collect();
        let wy: Vec<f64> = w.iter().zip(&self.k2).map(|(w, k2)| w * k2.powi(sy)).collect();
        // Σ_c (Σ_r wx_r a2[r, c]) wy_c, with the row sums as axpys so that they vectorise.
        let mut columns = vec![0.0; n];
        for (row, wr) in self.a2.chunks_exact(n).zip(&wx) {
            // Large k underflow to zero weight at moderate t; their rows add nothing.
            if *wr == 0.0 {
                continue;
            }
            for (c, a) in columns.iter_mut().zip(row) {
                *c += wr * a;
            }
        }
        let sum: f64 = columns.iter().zip(&wy).map(|(c, w)| c * w).sum();
        let s = sx + sy;
        let sign = if s % 2 == 0 { 1.0 } else { -1.0 };
        sign * PI.powi(2 * s) * sum
    }

    /// `[func(2,0,t), func(0,2,t), func(1,1,t)]`: the order-2 functionals of the plug-in
    /// recursion, whose order-5 leaves are evaluated at the trial time `t` itself.
    fn order2(&self, t: f64) -> [f64; 3] {
        // level[sx] = func(sx, s − sx, t) for the current total order s.
        let mut level: Vec<f64> = (0..=5).map(|sx| self.psi(sx, 5 - sx, t)).collect();
        for s in (2..=4).rev() {
            level = (0..=s)
                .map(|sx| {
                    let sy = s - sx;
                    let sum = level[sx as usize + 1] + level[sx as usize];
                    let c = (1.0 + 0.5f64.powi(s + 1)) / 3.0;
                    // -2·c·K(sx)·K(sy)/(N·S) > 0 in exact arithmetic (psi of order s+1 has sign
                    // (−1)^(s+1) term by term); abs() as kde_diffusion does, for rounding only.
                    let arg = (2.0 * c * kernel_moment(sx) * kernel_moment(sy) / (self.sample_size * sum)).abs();
                    self.psi(sx, sy, arg.powf(1.0 / (2 + s) as f64))
                })
                .collect();
        }
        // level is now [func(0,2), func(1,1), func(2,0)].
        [level[2], level[0], level[1]]
    }

    /// τ(t) = (2π N (ψ20 + ψ02 + 2 ψ11))^(−1/3).
    fn tau(&self, t: f64) -> f64 {
        let [p20, p02, p11] = self.order2(t);
        (2.0 * PI * self.sample_size * (p20 + p02 + 2.0 * p11)).powf(-1.0 / 3.0)
    }
}

/// `K(s) = (−1)^s (2s − 1)!! / √(2π)`, the 2s-th derivative of the Gaussian at 0.
fn kernel_moment(s: i32) -> f64 {
    let double_factorial: f64 = (1..2 * s).step_by(2).map(f64::from).product();
    let sign = if s % 2 == 0 { 1.0 } else { -1.0 };
    sign * double_factorial / (2.0 * PI).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_star_solves_matlabs_equation_not_the_clean_one() {
        // A deterministic two-cluster sample.
        let data: Vec<[f64; 2]> = (0..500)
            .map(|i| {
                let u = (i as f64 * 0.618_033_988_749_895).fract();
                let v = (i as f64 * 0.414_213_562_373_095).fract();
                let c = if i % 3 == 0 { 1.5 } else { -1.0 };
                [c + 0.6 * (u - 0.5), 0.8 * (v - 0.5) - 0.4 * c]
            })
            .collect();
        let (lo, hi) = ([-3.0, -2.0], [3.0, 2.5]);
        let kde = kde2d(&data, 128, lo, hi).unwrap();
        let n = kde.n;
        let mut hist = vec![0.0; n * n];
        for p in &data {
            hist[bin(*p, n, lo, hi).unwrap()] += 1.0 / data.len() as f64;
        }
        let a2: Vec<f64> = dct2d(&hist, n).iter().map(|v| v * v).collect();
        let plugin = PlugIn::new(&a2, n, data.len() as f64);
        let tau = plugin.tau(kde.t_star);
        // Matlab: t = (t − τ)/τ, i.e. t* = τ/(1 − τ) ...
        let matlab = kde.t_star - (kde.t_star - tau) / tau;
        assert!(matlab.abs() < 1e-12, "{matlab}");
        // ... which is measurably off the clean fixed point t = τ(t).
        assert!((kde.t_star - tau).abs() / kde.t_star > 1e-4);
        assert!(((kde.t_star - tau / (1.0 - tau)) / kde.t_star).abs() < 1e-9);
    }

    #[test]
    fn bins_follow_histc() {
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        assert_eq!(bin([0.0, 0.0], 4, lo, hi), Some(0));
        // Inner edges go to the upper bin, the last edge to the last bin.
        assert_eq!(bin([0.25, 0.5], 4, lo, hi), Some(4 + 2));
        assert_eq!(bin([1.0, 0.999], 4, lo, hi), Some(3 * 4 + 3));
        assert_eq!(bin([1.0 + 1e-12, 0.5], 4, lo, hi), None);
        assert_eq!(bin([-1e-300, 0.5], 4, lo, hi), None);
        assert_eq!(bin([f64::NAN, 0.5], 4, lo, hi), None);
    }

    #[test]
    fn kernel_moments_are_gaussian_derivatives_at_zero() {
        let s2pi = (2.0 * PI).sqrt();
        for (s, expected) in [(0, 1.0), (1, -1.0), (2, 3.0), (3, -15.0), (4, 105.0)] {
            assert!((kernel_moment(s) * s2pi - expected).abs() < 1e-13);
        }
    }
}
