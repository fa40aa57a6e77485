//! Regular parameter lattices: the grids the sweeps run over and the KDEs are computed on.

/// What can be wrong with a lattice or with values given per lattice point; each message names
/// the field and what it accepts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LatticeError {
    /// A lattice without axes.
    #[error("empty data: {field} must hold at least one point")]
    NoAxes {
        /// The input that is empty (`lattice origin`).
        field: &'static str,
    },
    /// An input's length does not match the number of axes or of points.
    #[error("length mismatch: {field} has {got} values, expected {expected}")]
    LengthMismatch {
        /// The input whose length is wrong, e.g. `lattice step` or `values`.
        field: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("non-finite coordinate: {field}[{index}] = {value}: must be finite")]
    NonFiniteCoordinate {
        /// The input holding the coordinate (`lattice origin`).
        field: &'static str,
        /// The axis.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// An argument is outside its accepted range.
    #[error("invalid argument: {field} = {value}: {expected}")]
    InvalidArgument {
        /// The argument, e.g. `lattice range`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// What is accepted.
        expected: String,
    },
}

/// `Result` with [`LatticeError`].
pub type Result<T> = std::result::Result<T, LatticeError>;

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
/// use bottlegym_agents::lattice::Lattice;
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
            return Err(LatticeError::NoAxes {
                field: "lattice origin",
            });
        }
        for (field, len) in [("lattice step", step.len()), ("lattice shape", shape.len())] {
            if len != dim {
                return Err(LatticeError::LengthMismatch {
                    field,
                    expected: dim,
                    got: len,
                });
            }
        }
        if let Some(index) = origin.iter().position(|o| !o.is_finite()) {
            return Err(LatticeError::NonFiniteCoordinate {
                field: "lattice origin",
                index,
                value: origin[index],
            });
        }
        if let Some(j) = step.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(LatticeError::InvalidArgument {
                field: "lattice step",
                value: format!("step[{j}] = {}", step[j]),
                expected: "every step must be a finite number > 0".to_owned(),
            });
        }
        if let Some(j) = shape.iter().position(|&s| s == 0) {
            return Err(LatticeError::InvalidArgument {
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
                return Err(LatticeError::InvalidArgument {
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
            return Err(LatticeError::LengthMismatch {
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
        best.map(|(flat, _)| flat).ok_or(LatticeError::InvalidArgument {
            field: "values",
            value: "all NaN".to_owned(),
            expected: "at least one value must be a number".to_owned(),
        })
    }
}
