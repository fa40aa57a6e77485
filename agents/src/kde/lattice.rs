//! Regular parameter lattices and the fast product-Gaussian KDE of a weight field on one.

use super::error::{KdeError, Result, check_bandwidth, check_finite, check_weights};
use super::product_gaussian::INV_SQRT_2PI;

/// A regular lattice in `d` dimensions: along axis `j` the coordinates are
/// `origin[j] + k · step[j]` for `k = 0..shape[j]`.
///
/// Points are numbered in row-major order (the **last** axis varies fastest, as NumPy's
/// `meshgrid(..., indexing="ij").ravel()`); Matlab's `ndgrid(...)(:)` numbers them the other
/// way round. [`argmax`](Self::argmax) nevertheless breaks ties as Matlab's `max` does.
///
/// # Example
///
/// ```
/// use bottlegym_agents::kde::Lattice;
/// // The Peg-in-Hole lattice of the paper: Xpih in [-0.03, 0.03] m by 5 mm, Φpih in
/// // [-45°, 45°] by 2°.
/// let pih = Lattice::from_ranges(&[
///     (-0.03, 0.03, 0.005),
///     ((-45f64).to_radians(), 45f64.to_radians(), 2f64.to_radians()),
/// ])
/// .unwrap();
/// assert_eq!(pih.shape(), &[13, 46]);
/// assert_eq!(pih.len(), 598);
/// let p = pih.point(1);
/// assert!((p[0] + 0.03).abs() < 1e-15 && (p[1] - (-43f64).to_radians()).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    origin: Vec<f64>,
    step: Vec<f64>,
    shape: Vec<usize>,
}

impl Lattice {
    /// A lattice from its first point, its steps and its number of points per axis.
    ///
    /// Errors when the three lengths differ or are zero, a coordinate is not finite, a step
    /// is not finite and positive, or an axis has no point.
    pub fn new(origin: Vec<f64>, step: Vec<f64>, shape: Vec<usize>) -> Result<Self> {
        let dim = origin.len();
        if dim == 0 {
            return Err(KdeError::EmptyData {
                field: "lattice origin",
            });
        }
        for (field, len) in [("lattice step", step.len()), ("lattice shape", shape.len())] {
            if len != dim {
                return Err(KdeError::LengthMismatch {
                    field,
                    expected: dim,
                    got: len,
                });
            }
        }
        check_finite("lattice origin", &origin)?;
        if let Some(j) = step.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(KdeError::InvalidArgument {
                field: "lattice step",
                value: format!("step[{j}] = {}", step[j]),
                expected: "every step must be a finite number > 0".to_owned(),
            });
        }
        if let Some(j) = shape.iter().position(|&s| s == 0) {
            return Err(KdeError::InvalidArgument {
                field: "lattice shape",
                value: format!("shape[{j}] = 0"),
                expected: "every axis needs at least 1 point".to_owned(),
            });
        }
        Ok(Self { origin, step, shape })
    }

    /// A lattice from one `(min, max, step)` per axis, both ends included, as Matlab's
    /// `min:step:max`.
    ///
    /// Errors when `(max − min)/step` is not a whole number to within 1e-9, when `max < min`,
    /// or as [`new`](Self::new).
    pub fn from_ranges(ranges: &[(f64, f64, f64)]) -> Result<Self> {
        let mut origin = Vec::with_capacity(ranges.len());
        let mut step = Vec::with_capacity(ranges.len());
        let mut shape = Vec::with_capacity(ranges.len());
        for &(lo, hi, h) in ranges {
            let intervals = (hi - lo) / h;
            let whole = intervals.round();
            if !(intervals.is_finite() && whole >= 0.0 && (intervals - whole).abs() <= 1e-9) {
                return Err(KdeError::InvalidArgument {
                    field: "lattice range",
                    value: format!("({lo}, {hi}, {h})"),
                    expected: "(min, max, step) needs step > 0, max >= min and (max - min)/step \
                               a whole number"
                        .to_owned(),
                });
            }
            origin.push(lo);
            step.push(h);
            shape.push(whole as usize + 1);
        }
        Self::new(origin, step, shape)
    }

    /// The number of dimensions.
    pub fn dim(&self) -> usize {
        self.shape.len()
    }

    /// The total number of points.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Always `false`: a lattice has at least one point.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Points per axis.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Step per axis.
    pub fn step(&self) -> &[f64] {
        &self.step
    }

    /// First point.
    pub fn origin(&self) -> &[f64] {
        &self.origin
    }

    /// The coordinates along axis `axis` (empty when there is no such axis).
    pub fn axis(&self, axis: usize) -> Vec<f64> {
        match (self.origin.get(axis), self.step.get(axis), self.shape.get(axis)) {
            (Some(&o), Some(&s), Some(&n)) => (0..n).map(|k| o + k as f64 * s).collect(),
            _ => Vec::new(),
        }
    }

    /// The index along each axis of the point numbered `flat` (row-major).
    pub fn multi_index(&self, flat: usize) -> Vec<usize> {
        let mut rest = flat;
        let mut index = vec![0; self.dim()];
        for j in (0..self.dim()).rev() {
            index[j] = rest % self.shape[j];
            rest /= self.shape[j];
        }
        index
    }

    /// The row-major number of the point with the given per-axis index, `None` when out of
    /// range.
    pub fn flat_index(&self, index: &[usize]) -> Option<usize> {
        if index.len() != self.dim() {
            return None;
        }
        index
            .iter()
            .zip(&self.shape)
            .try_fold(0, |acc, (&i, &n)| (i < n).then_some(acc * n + i))
    }

    /// The coordinates of the point numbered `flat` (row-major).
    pub fn point(&self, flat: usize) -> Vec<f64> {
        self.multi_index(flat)
            .iter()
            .enumerate()
            .map(|(j, &k)| self.origin[j] + k as f64 * self.step[j])
            .collect()
    }

    /// All points as a row-major `len() × dim()` array, in point order.
    pub fn points(&self) -> Vec<f64> {
        (0..self.len()).flat_map(|i| self.point(i)).collect()
    }

    /// The number of the point holding the largest of `values` (one per point, in point order).
    ///
    /// Ties go to the point that comes first in Matlab's column-major order (first axis
    /// fastest), which is what `[~, k] = max(f)` returns on an `ndgrid` lattice; NaNs are ignored
    /// as Matlab's `max` does. Errors when `values` has the wrong length or holds only NaNs.
    pub fn argmax(&self, values: &[f64]) -> Result<usize> {
        if values.len() != self.len() {
            return Err(KdeError::LengthMismatch {
                field: "values",
                expected: self.len(),
                got: values.len(),
            });
        }
        let mut best: Option<(usize, f64)> = None;
        // Walk in column-major order so that the first strict maximum met is Matlab's.
        let mut index = vec![0usize; self.dim()];
        for _ in 0..self.len() {
            let flat = self.flat_index(&index).unwrap_or(0);
            let v = values[flat];
            if !v.is_nan() && best.is_none_or(|(_, b)| v > b) {
                best = Some((flat, v));
            }
            for (i, &n) in index.iter_mut().zip(&self.shape) {
                *i += 1;
                if *i < n {
                    break;
                }
                *i = 0;
            }
        }
        best.map(|(flat, _)| flat).ok_or(KdeError::InvalidArgument {
            field: "values",
            value: "all NaN".to_owned(),
            expected: "at least one value must be a number".to_owned(),
        })
    }
}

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
/// use bottlegym_agents::kde::{Lattice, ProductGaussianKde, lattice_density};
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
    for (j, &n) in lattice.shape.iter().enumerate() {
        // Points along axis j are `inner` apart; `outer` blocks of `n · inner` points each.
        inner /= n;
        let outer = lattice.len() / (n * inner);
        let ratio = lattice.step[j] / bandwidth[j];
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
