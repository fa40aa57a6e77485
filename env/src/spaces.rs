//! Descriptions of action and observation spaces.

use serde::Serialize;

use crate::error::{EnvError, Result};

/// A box in R^n: each component has a name, a unit and closed bounds (infinite bounds allowed
/// for observations).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxSpace {
    /// Component names, e.g. `x_pih_m`; the suffix is the unit.
    pub names: Vec<&'static str>,
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
}

impl BoxSpace {
    /// The space of one relative pose named `names`: `[x, y, z]` within a metre, then a rotation
    /// vector within ±π.
    pub(crate) fn relative_pose(names: [&'static str; 6]) -> Self {
        Self {
            names: names.to_vec(),
            low: crate::math::POSE_LOW.to_vec(),
            high: crate::math::POSE_HIGH.to_vec(),
        }
    }

    /// The number of components.
    pub fn dim(&self) -> usize {
        self.low.len()
    }

    /// The shape, as gymnasium spells it.
    pub fn shape(&self) -> [usize; 1] {
        [self.dim()]
    }

    /// Whether `x` has the right length and every component is finite and within its bounds.
    pub fn contains(&self, x: &[f64]) -> bool {
        self.check(x).is_ok()
    }

    /// Like [`BoxSpace::contains`], with an error naming the first offending component.
    pub fn check(&self, x: &[f64]) -> Result<()> {
        self.check_len(x)?;
        for (i, &v) in x.iter().enumerate() {
            if !(v.is_finite() && v >= self.low[i] && v <= self.high[i]) {
                return Err(EnvError::InvalidAction {
                    field: self.names[i].to_owned(),
                    value: v,
                    range: format!("[{}, {}]", self.low[i], self.high[i]),
                });
            }
        }
        Ok(())
    }

    /// The point a normalized one maps to: component `i` in `[-1, 1]` goes linearly onto
    /// `[low[i], high[i]]`, `-1` to `low`, `1` to `high`, so that a policy sees the same box
    /// whatever the units.
    ///
    /// # Errors
    /// [`EnvError::ActionShape`] for a wrong length, [`EnvError::NormalizedAction`] (naming the
    /// component and the range it maps to) for a NaN, infinite or out-of-range component.
    pub fn to_physical(&self, normalized: &[f64]) -> Result<Vec<f64>> {
        self.check_len(normalized)?;
        normalized
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                let (lo, hi) = (self.low[i], self.high[i]);
                if !(a.is_finite() && (-1.0..=1.0).contains(&a)) {
                    return Err(EnvError::NormalizedAction {
                        component: i,
                        field: self.names[i].to_owned(),
                        value: a,
                        low: lo,
                        high: hi,
                    });
                }
                // Midpoint plus half-width keeps symmetric ranges exact at ±1; the clamp only
                // absorbs rounding.
                let physical = 0.5 * (lo + hi) + a * 0.5 * (hi - lo);
                Ok(physical.clamp(lo, hi))
            })
            .collect()
    }

    /// `normalized` with every finite component clipped to `[-1, 1]`, and whether any was: what
    /// gymnasium's `ClipAction` does, for agents (CleanRL without the wrapper, RLlib with
    /// `clip_actions` off) that sample outside the box. NaN and infinite components are left as
    /// they are, for [`BoxSpace::to_physical`] to refuse: they are a bug upstream, not a
    /// policy's reach (and a vector environment's autoreset row ignores its action unchecked).
    pub fn clip_normalized(&self, normalized: &[f64]) -> (Vec<f64>, bool) {
        let mut clipped = false;
        let out = normalized
            .iter()
            .map(|&a| {
                if !a.is_finite() {
                    return a;
                }
                let c = a.clamp(-1.0, 1.0);
                clipped |= c != a;
                c
            })
            .collect();
        (out, clipped)
    }

    /// The inverse of [`BoxSpace::to_physical`]: a point of the box as a normalized one.
    ///
    /// # Errors
    /// As [`BoxSpace::check`], for a point outside the box.
    pub fn to_normalized(&self, physical: &[f64]) -> Result<Vec<f64>> {
        self.check(physical)?;
        Ok(physical
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let (lo, hi) = (self.low[i], self.high[i]);
                ((2.0 * x - (lo + hi)) / (hi - lo)).clamp(-1.0, 1.0)
            })
            .collect())
    }

    fn check_len(&self, x: &[f64]) -> Result<()> {
        if x.len() == self.dim() {
            Ok(())
        } else {
            Err(EnvError::ActionShape {
                expected: self.dim(),
                got: x.len(),
                fields: self.names.join(", "),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_names_the_component_and_the_range() {
        let s = BoxSpace {
            names: vec!["a_m", "b_rad"],
            low: vec![-1.0, 0.0],
            high: vec![1.0, 2.0],
        };
        assert!(s.contains(&[0.0, 1.0]));
        assert!(s.contains(&[-1.0, 2.0]));
        let e = s.check(&[0.0, f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("b_rad") && e.contains("[0, 2]"), "{e}");
        let e = s.check(&[1.5, 0.0]).unwrap_err().to_string();
        assert!(e.contains("a_m"), "{e}");
        assert!(matches!(
            s.check(&[0.0]),
            Err(EnvError::ActionShape {
                expected: 2,
                got: 1,
                ..
            })
        ));
        assert!(!s.contains(&[f64::INFINITY, 0.0]));
    }

    fn space() -> BoxSpace {
        BoxSpace {
            names: vec!["x_m", "phi_rad"],
            low: vec![-0.03, -std::f64::consts::FRAC_PI_4],
            high: vec![0.03, std::f64::consts::FRAC_PI_4],
        }
    }

    #[test]
    fn normalized_ends_and_centre_map_exactly_onto_the_range() {
        let s = space();
        assert_eq!(s.to_physical(&[-1.0, 1.0]).unwrap(), vec![s.low[0], s.high[1]]);
        assert_eq!(s.to_physical(&[1.0, -1.0]).unwrap(), vec![s.high[0], s.low[1]]);
        assert_eq!(s.to_physical(&[0.0, 0.0]).unwrap(), vec![0.0, 0.0]);
        let asymmetric = BoxSpace {
            names: vec!["d_m"],
            low: vec![0.01],
            high: vec![0.05],
        };
        assert_eq!(asymmetric.to_physical(&[0.5]).unwrap(), vec![0.04]);
        approx::assert_abs_diff_eq!(asymmetric.to_normalized(&[0.04]).unwrap()[0], 0.5, epsilon = 1e-12);
    }

    #[test]
    fn normalizing_inverts_the_map() {
        let s = space();
        for a in [-1.0, -0.3, 0.0, 0.25, 1.0] {
            let x = s.to_physical(&[a, -a]).unwrap();
            let back = s.to_normalized(&x).unwrap();
            approx::assert_abs_diff_eq!(back[0], a, epsilon = 1e-12);
            approx::assert_abs_diff_eq!(back[1], -a, epsilon = 1e-12);
        }
    }

    #[test]
    fn clipping_clamps_finite_components_and_leaves_nan_and_infinities_to_be_refused() {
        let s = space();
        assert_eq!(s.clip_normalized(&[0.25, -1.0]), (vec![0.25, -1.0], false));
        let (out, clipped) = s.clip_normalized(&[1.5, -3.0]);
        assert_eq!((out.clone(), clipped), (vec![1.0, -1.0], true));
        // A clipped action is the box's corner, exactly.
        assert_eq!(s.to_physical(&out).unwrap(), vec![s.high[0], s.low[1]]);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (out, clipped) = s.clip_normalized(&[0.0, bad]);
            assert!(!clipped && out[1].to_bits() == bad.to_bits());
            let e = s.to_physical(&out).unwrap_err();
            assert!(matches!(e, EnvError::NormalizedAction { component: 1, .. }), "{e}");
        }
    }

    #[test]
    fn normalized_errors_name_the_component_and_what_it_maps_to() {
        let s = space();
        let e = s.to_physical(&[0.0, f64::NAN]).unwrap_err();
        assert!(matches!(e, EnvError::NormalizedAction { component: 1, .. }), "{e:?}");
        let text = e.to_string();
        assert!(text.starts_with("action[1] (phi_rad) is NaN"), "{text}");
        assert!(text.contains("map to -0.785") && text.contains("and 0.785"), "{text}");
        let text = s.to_physical(&[1.0001, 0.0]).unwrap_err().to_string();
        assert!(
            text.starts_with("action[0] (x_m) = 1.0001 is outside [-1, 1]"),
            "{text}"
        );
        assert!(s.to_physical(&[f64::INFINITY, 0.0]).is_err());
        assert!(matches!(
            s.to_physical(&[0.0]),
            Err(EnvError::ActionShape {
                expected: 2,
                got: 1,
                ..
            })
        ));
        let e = s.to_normalized(&[0.031, 0.0]).unwrap_err().to_string();
        assert!(e.contains("x_m") && e.contains("[-0.03, 0.03]"), "{e}");
    }
}
