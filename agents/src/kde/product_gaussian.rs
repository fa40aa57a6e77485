//! Weighted product-Gaussian KDE with Matlab `mvksdensity` semantics, evaluated exactly.

use super::error::{Result, check_bandwidth, check_weights};
use crate::input_error::InputError;

/// `1/√(2π)`, the peak of the standard normal pdf.
pub(crate) const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// A weighted kernel density estimate with a product Gaussian kernel and a diagonal bandwidth,
/// as Matlab's `mvksdensity(x, pts, 'Bandwidth', h, 'Weights', w)` with the normal kernel:
///
/// `f(p) = Σ_i (w_i / Σw) · Π_j φ((p_j − x_ij) / h_j) / h_j`,
///
/// where φ is the standard normal pdf and `h_j` is the kernel's standard deviation along
/// dimension `j`, in the data's units. Every kernel is summed in full: unlike Matlab on large
/// problems, nothing beyond `4 h_j` is dropped (Matlab's cut-off changes `f` by about 1e-6 of its
/// maximum).
///
/// # Example
///
/// ```
/// use bottlegym_agents::kde::ProductGaussianKde;
/// // Two 2-D points, the second twice as heavy.
/// let kde = ProductGaussianKde::new(&[0.0, 0.0, 1.0, 0.0], 2, Some(&[1.0, 2.0]), &[0.5, 0.25])
///     .unwrap();
/// let f = kde.evaluate(&[1.0, 0.0]).unwrap();
/// let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
/// let expected = (1.0 / 3.0) * phi(2.0) / 0.5 * phi(0.0) / 0.25
///     + (2.0 / 3.0) * phi(0.0) / 0.5 * phi(0.0) / 0.25;
/// assert!((f - expected).abs() < 1e-12 * expected);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ProductGaussianKde {
    dim: usize,
    /// Only the rows with a positive weight, row-major.
    data: Vec<f64>,
    /// Weights of those rows, normalised to sum 1 over all rows.
    weights: Vec<f64>,
    bandwidth: Vec<f64>,
    /// `1 / (Π_j h_j · (2π)^(d/2))`.
    norm: f64,
}

impl ProductGaussianKde {
    /// Builds the estimate from `data`, a row-major `N × dim` array of points, optional weights
    /// (`None`: all equal) and one bandwidth per dimension.
    ///
    /// Errors when `data` is empty or not a multiple of `dim` long, a coordinate is not finite,
    /// a bandwidth is not finite and positive, a weight is negative or not finite, or all weights
    /// are zero.
    pub fn new(data: &[f64], dim: usize, weights: Option<&[f64]>, bandwidth: &[f64]) -> Result<Self> {
        if dim == 0 {
            return Err(InputError::invalid("dim", "0", "must be at least 1").into());
        }
        if data.is_empty() {
            return Err(InputError::EmptyData { field: "data" }.into());
        }
        if !data.len().is_multiple_of(dim) {
            return Err(InputError::LengthMismatch {
                field: "data",
                expected: data.len().div_ceil(dim) * dim,
                got: data.len(),
            }
            .into());
        }
        InputError::check_finite("data", data)?;
        check_bandwidth(bandwidth, dim)?;
        let count = data.len() / dim;
        let uniform;
        let weights = match weights {
            Some(w) => w,
            None => {
                uniform = vec![1.0; count];
                &uniform
            }
        };
        let total = check_weights(weights, count)?;

        let mut kept = Vec::with_capacity(data.len());
        let mut kept_weights = Vec::with_capacity(count);
        for (row, &w) in data.chunks_exact(dim).zip(weights) {
            // Zero-weight points add nothing to f; skipping them speeds up evaluation.
            if w > 0.0 {
                kept.extend_from_slice(row);
                kept_weights.push(w / total);
            }
        }
        let norm = bandwidth.iter().map(|h| INV_SQRT_2PI / h).product::<f64>();
        Ok(Self {
            dim,
            data: kept,
            weights: kept_weights,
            bandwidth: bandwidth.to_vec(),
            norm,
        })
    }

    /// Builds the estimate from one slice per point (see [`new`](Self::new)).
    ///
    /// Errors also when the rows do not all have the same length.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R], weights: Option<&[f64]>, bandwidth: &[f64]) -> Result<Self> {
        let first = rows.first().ok_or(InputError::EmptyData { field: "data" })?;
        let dim = first.as_ref().len();
        let mut flat = Vec::with_capacity(rows.len() * dim);
        for row in rows {
            let row = row.as_ref();
            InputError::check_length("data row", row.len(), dim)?;
            flat.extend_from_slice(row);
        }
        Self::new(&flat, dim, weights, bandwidth)
    }

    /// The number of dimensions `d`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The per-dimension bandwidths (kernel standard deviations).
    pub fn bandwidth(&self) -> &[f64] {
        &self.bandwidth
    }

    /// The number of data points that carry a positive weight.
    pub fn active_points(&self) -> usize {
        self.weights.len()
    }

    /// The density at one point of length `dim`.
    ///
    /// Errors when the point has the wrong length or a non-finite coordinate.
    pub fn evaluate(&self, point: &[f64]) -> Result<f64> {
        InputError::check_length("point", point.len(), self.dim)?;
        InputError::check_finite("point", point)?;
        Ok(self.evaluate_unchecked(point))
    }

    /// The density at each point of `points`, a row-major `M × dim` array.
    ///
    /// Errors when the length is not a multiple of `dim` or a coordinate is not finite.
    pub fn evaluate_many(&self, points: &[f64]) -> Result<Vec<f64>> {
        if !points.len().is_multiple_of(self.dim) {
            return Err(InputError::LengthMismatch {
                field: "points",
                expected: points.len().div_ceil(self.dim) * self.dim,
                got: points.len(),
            }
            .into());
        }
        InputError::check_finite("points", points)?;
        Ok(points
            .chunks_exact(self.dim)
            .map(|p| self.evaluate_unchecked(p))
            .collect())
    }

    fn evaluate_unchecked(&self, point: &[f64]) -> f64 {
        let sum: f64 = self
            .data
            .chunks_exact(self.dim)
            .zip(&self.weights)
            .map(|(x, w)| {
                // One exp of the summed exponent is the product of the 1-D kernels.
                let q: f64 = x
                    .iter()
                    .zip(point)
                    .zip(&self.bandwidth)
                    .map(|((xi, pi), h)| {
                        let z = (pi - xi) / h;
                        z * z
                    })
                    .sum();
                w * (-0.5 * q).exp()
            })
            .sum();
        sum * self.norm
    }
}
