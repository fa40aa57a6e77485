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
        if x.len() != self.dim() {
            return Err(EnvError::ActionShape {
                expected: self.dim(),
                got: x.len(),
                fields: self.names.join(", "),
            });
        }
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
}
