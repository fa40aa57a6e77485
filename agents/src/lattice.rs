//! Regular parameter lattices: the grids the sweeps run over and the KDEs are computed on.

use crate::input_error::InputError;

/// `Result` with [`InputError`], what can be wrong with a lattice or with values given per
/// lattice point.
pub type Result<T> = std::result::Result<T, InputError>;

/// A regular lattice in `d` dimensions: along axis `j` the coordinates are
/// `origin[j] + k · step[j]` for `k = 0..shape[j]`, except that the last one is the axis's end
/// exactly (the `max` of [`from_ranges`](Self::from_ranges)) and no coordinate lies beyond it:
/// `min + k · step` can overshoot `max` by an ulp, outside an action range that ends there.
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
    end: Vec<f64>,
}

impl Lattice {
    /// A lattice from its first point, its steps and its number of points per axis.
    ///
    /// Errors when the three lengths differ or are zero, a coordinate is not finite, a step
    /// is not finite and positive, or an axis has no point.
    pub fn new(origin: Vec<f64>, step: Vec<f64>, shape: Vec<usize>) -> Result<Self> {
        let dim = origin.len();
        if dim == 0 {
            return Err(InputError::EmptyData {
                field: "lattice origin",
            });
        }
        for (field, len) in [("lattice step", step.len()), ("lattice shape", shape.len())] {
            InputError::check_length(field, len, dim)?;
        }
        InputError::check_finite("lattice origin", &origin)?;
        if let Some(j) = step.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(InputError::invalid(
                "lattice step",
                format!("step[{j}] = {}", step[j]),
                "every step must be a finite number > 0",
            ));
        }
        if let Some(j) = shape.iter().position(|&s| s == 0) {
            return Err(InputError::invalid(
                "lattice shape",
                format!("shape[{j}] = 0"),
                "every axis needs at least 1 point",
            ));
        }
        let end = (0..dim).map(|j| origin[j] + (shape[j] - 1) as f64 * step[j]).collect();
        Ok(Self {
            origin,
            step,
            shape,
            end,
        })
    }

    /// A lattice from one `(min, max, step)` per axis, both ends included, as Matlab's
    /// `min:step:max`.
    ///
    /// The last point of each axis is `max` itself.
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
                return Err(InputError::invalid(
                    "lattice range",
                    format!("({lo}, {hi}, {h})"),
                    "(min, max, step) needs step > 0, max >= min and (max - min)/step \
                               a whole number",
                ));
            }
            origin.push(lo);
            step.push(h);
            shape.push(whole as usize + 1);
        }
        let mut lattice = Self::new(origin, step, shape)?;
        lattice.end = ranges.iter().map(|&(_, hi, _)| hi).collect();
        Ok(lattice)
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

    /// One `(min, max, step)` per axis, as [`from_ranges`](Self::from_ranges) takes them.
    pub fn ranges(&self) -> Vec<(f64, f64, f64)> {
        (0..self.dim())
            .map(|j| (self.origin[j], self.end[j], self.step[j]))
            .collect()
    }

    /// Last point per axis.
    pub fn end(&self) -> &[f64] {
        &self.end
    }

    /// Coordinate `k` along axis `j` (both in range).
    fn coordinate(&self, j: usize, k: usize) -> f64 {
        if k + 1 == self.shape[j] {
            self.end[j]
        } else {
            (self.origin[j] + k as f64 * self.step[j]).min(self.end[j])
        }
    }

    /// The coordinates along axis `axis` (empty when there is no such axis).
    pub fn axis(&self, axis: usize) -> Vec<f64> {
        match self.shape.get(axis) {
            Some(&n) => (0..n).map(|k| self.coordinate(axis, k)).collect(),
            None => Vec::new(),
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
            .map(|(j, &k)| self.coordinate(j, k))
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
        InputError::check_length("values", values.len(), self.len())?;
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
        best.map(|(flat, _)| flat).ok_or(InputError::invalid(
            "values",
            "all NaN",
            "at least one value must be a number",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::grids;
    use crate::scale::Scale;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn a_non_finite_origin_is_named_by_its_axis() {
        let err = Lattice::new(vec![0.0, f64::INFINITY, f64::NAN], vec![1.0; 3], vec![2; 3]).unwrap_err();
        assert!(
            matches!(err, InputError::NonFiniteCoordinate { field: "lattice origin", index: 1, value } if value == f64::INFINITY),
            "{err}"
        );
    }

    #[test]
    fn the_last_point_is_the_range_end_and_no_point_leaves_the_range() {
        // min + 15 · step overshoots π/4 by one ulp, outside the environment's action range.
        let step = 6f64.to_radians();
        let l = Lattice::from_ranges(&[(-FRAC_PI_4, FRAC_PI_4, step), (0.0, 0.3, 0.1)]).unwrap();
        assert_eq!(l.shape(), &[16, 4]);
        let phi = l.axis(0);
        assert_eq!(phi[15], FRAC_PI_4);
        assert_eq!(l.point(l.len() - 1), vec![FRAC_PI_4, 0.3]);
        for i in 0..l.len() {
            let p = l.point(i);
            assert!(
                (-FRAC_PI_4..=FRAC_PI_4).contains(&p[0]) && (0.0..=0.3).contains(&p[1]),
                "{p:?}"
            );
        }
        assert_eq!(l.ranges(), vec![(-FRAC_PI_4, FRAC_PI_4, step), (0.0, 0.3, 0.1)]);
    }

    #[test]
    fn the_reproductions_lattices_keep_their_points_bit_for_bit() {
        // The points as computed before the ends were exact, min + k · step: the recorded sweeps'
        // CSVs depend on every bit of them.
        for scale in [Scale::Quick, Scale::Full, Scale::Smoke] {
            let g = grids(scale);
            for ranges in [&g.pick_up[..], &g.peg_in_hole[..]] {
                let l = Lattice::from_ranges(ranges).unwrap();
                for (a, &(lo, _, step)) in ranges.iter().enumerate() {
                    let old: Vec<u64> = (0..l.shape()[a]).map(|k| (lo + k as f64 * step).to_bits()).collect();
                    let new: Vec<u64> = l.axis(a).iter().map(|v| v.to_bits()).collect();
                    assert_eq!(new, old, "{scale:?} axis {a}");
                }
            }
        }
    }
}
