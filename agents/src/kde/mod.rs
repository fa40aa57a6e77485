//! The two kernel density estimators of the paper (Thulesen & Krüger, §4.1 and §4.3).
//!
//! * **Pick-Up** (§4.1) uses Matlab's `mvksdensity`: a weighted product-Gaussian KDE with a
//!   fixed diagonal bandwidth (the lattice steps). [`ProductGaussianKde`] evaluates it exactly
//!   anywhere; [`lattice_density`] evaluates it on a whole [`Lattice`](crate::lattice::Lattice) whose points are the data,
//!   by separable 1-D convolutions (the 17 × 25 × 37 Pick-Up lattice in about a millisecond).
//! * **Peg-in-Hole** (§4.3) uses Botev's diffusion KDE `kde2d.m`, whose plug-in rule picks the
//!   bandwidth. [`kde2d`] is a faithful port (quirks included); [`kde2d_weighted`] feeds it
//!   weighted lattice data and flags a bandwidth collapse.
//!
//! Units are those of the data (SI: metres and radians for the paper's parameters).
//!
//! ```
//! use bottlegym_agents::kde::lattice_density;
//! use bottlegym_agents::lattice::Lattice;
//! // A 3-D lattice with a single weighted point: the density peaks there at
//! // 1 / (h1 h2 h3 (2π)^(3/2)).
//! let lattice = Lattice::new(vec![0.0; 3], vec![0.1, 0.2, 0.3], vec![5, 5, 5]).unwrap();
//! let mut w = vec![0.0; lattice.len()];
//! let centre = lattice.flat_index(&[2, 2, 2]).unwrap();
//! w[centre] = 1.0;
//! let h = [0.1, 0.2, 0.3];
//! let f = lattice_density(&lattice, &w, &h).unwrap();
//! let peak = 1.0 / (0.1 * 0.2 * 0.3 * (2.0 * std::f64::consts::PI).powf(1.5));
//! assert!((f[centre] - peak).abs() < 1e-12 * peak);
//! assert_eq!(lattice.argmax(&f).unwrap(), centre);
//! ```

pub use botev2d::{Kde2d, MAX_GRID, default_limits, kde2d};
pub use error::{KdeError, Result};
pub use lattice_density::lattice_density;
pub use product_gaussian::ProductGaussianKde;
pub use weighted2d::{COLLAPSE_RATIO, EffectiveN, Kde2dWeighting, WeightedKde2d, WeightedKde2dOptions, kde2d_weighted};

mod botev2d;
mod dct;
mod error;
mod lattice_density;
mod product_gaussian;
mod weighted2d;
mod zeroin;

#[cfg(test)]
mod tests;
