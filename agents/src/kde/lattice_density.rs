//! The fast product-Gaussian KDE of a weight field on a lattice whose points are the data.

use super::error::{Result, check_bandwidth, check_weights};
use super::product_gaussian::INV_SQRT_2PI;
use crate::lattice::Lattice;

/// The product-Gaussian KDE of a weight field on a lattice, evaluated at every lattice point.
///
/// The data are the lattice points themselves with `weights` (one per point, row-major), so this
/// equals [`ProductGaussianKde`](super::ProductGaussianKde) built on
/// [`lattice.points()`](Lattice::points) and evaluated there — Matlab's
/// `mvksdensity(P, P, 'Bandwidth', h, 'Weights', w)` without its `4 h` cut-off. Because the
/// kernel is a product and the points are regular, it is computed as one exact 1-D convolution
/// per axis: `O(N · Σ_j n_j)` instead of `O(N²)`.
///
/// Errors when `weights` does not have one finite non-negative value per point, all are zero,
/// or a bandwidth is not finite and positive.
///
/// # Example
///
/// ```
/// use bottlegym_agents::kde::{ProductGaussianKde, lattice_density};
/// use bottlegym_agents::lattice::Lattice;
/// let lattice = Lattice::from_ranges(&[(0.0, 1.0, 0.25), (-1.0, 1.0, 0.5)]).unwrap();
/// let w: Vec<f64> = (0..lattice.len()).map(|i| (i % 3) as f64).collect();
/// let fast = lattice_density(&lattice, &w, &[0.25, 0.5]).unwrap();
/// let exact = ProductGaussianKde::new(&lattice.points(), 2, Some(&w), &[0.25, 0.5])
///     .unwrap()
///     .evaluate_many(&lattice.points())
///     .unwrap();
/// for (a, b) in fast.iter().zip(&exact) {
///     assert!((a - b).abs() <= 1e-12 * b);
/// }
/// ```
pub fn lattice_density(lattice: &Lattice, weights: &[f64], bandwidth: &[f64]) -> Result<Vec<f64>> {
    check_bandwidth(bandwidth, lattice.dim())?;
    let total = check_weights(weights, lattice.len())?;
    let mut field: Vec<f64> = weights.iter().map(|w| w / total).collect();
    let mut scratch = vec![0.0; field.len()];
    let mut inner = lattice.len();
    for (j, &n) in lattice.shape().iter().enumerate() {
        // Points along axis j are `inner` apart; `outer` blocks of `n · inner` points each.
        inner /= n;
        let outer = lattice.len() / (n * inner);
        let ratio = lattice.step()[j] / bandwidth[j];
        let kernel: Vec<f64> = (0..n)
            .map(|m| {
                let z = m as f64 * ratio;
                INV_SQRT_2PI * (-0.5 * z * z).exp() / bandwidth[j]
            })
            .collect();
        scratch.fill(0.0);
        for o in 0..outer {
            let block = o * n * inner;
            for a in 0..n {
                let out = block + a * inner;
                for b in 0..n {
                    let c = kernel[a.abs_diff(b)];
                    let src = block + b * inner;
                    for (dst, s) in scratch[out..out + inner].iter_mut().zip(&field[src..src + inner]) {
                        *dst += c * s;
                    }
                }
            }
        }
        std::mem::swap(&mut field, &mut scratch);
    }
    Ok(field)
}
