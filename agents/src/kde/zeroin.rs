//! Brent's `zeroin` root finder (Forsythe, Malcolm & Moler 1977), the method behind Matlab's
//! `fzero` on a bracket and the same family as `scipy.optimize.brentq`.
//!
//! When `f` has several roots in the bracket, which one is returned depends on the exact
//! sequence of steps, so the steps follow the published Fortran `zeroin.f` line by line.

/// Why [`zeroin`] found no root.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ZeroinFailure {
    /// `f(a)` and `f(b)` are both non-zero and of the same sign.
    NoSignChange {
        /// The lower end.
        a: f64,
        /// `f` there.
        fa: f64,
        /// The upper end.
        b: f64,
        /// `f` there.
        fb: f64,
    },
    /// `f` returned NaN or an infinity at `t`.
    NotFinite {
        /// Where.
        t: f64,
        /// What `f` returned.
        value: f64,
    },
    /// The iteration limit was reached before the bracket shrank to the tolerance.
    TooManyIterations,
}

impl std::fmt::Display for ZeroinFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoSignChange { a, fa, b, fb } => {
                write!(f, "g({a}) = {fa} and g({b}) = {fb} have the same sign")
            }
            Self::NotFinite { t, value } => write!(f, "g({t}) = {value} is not finite"),
            Self::TooManyIterations => write!(f, "the root finder hit its iteration limit"),
        }
    }
}

/// Far more than Brent's method needs on `[0, 0.1]` (a few dozen steps in practice); the limit
/// only stops a pathological `f` from looping for ever.
const MAX_ITERATIONS: usize = 2000;

/// A root of `f` in `[ax, bx]`, to within `4 eps |x| + tol`.
///
/// `f(ax)` and `f(bx)` must differ in sign (or one be zero).
pub(crate) fn zeroin(mut f: impl FnMut(f64) -> f64, ax: f64, bx: f64, tol: f64) -> Result<f64, ZeroinFailure> {
    let mut eval = |t: f64| {
        let v = f(t);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ZeroinFailure::NotFinite { t, value: v })
        }
    };
    let eps = f64::EPSILON;
    let (mut a, mut b) = (ax, bx);
    let (mut fa, mut fb) = (eval(a)?, eval(b)?);
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if (fa > 0.0) == (fb > 0.0) {
        return Err(ZeroinFailure::NoSignChange { a, fa, b, fb });
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITERATIONS {
        // Keep b the best estimate and c on the other side of the root.
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * eps * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                // Secant step.
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                // Inverse quadratic interpolation.
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < 3.0 * xm * q - (tol1 * q).abs() && p < (0.5 * e * q).abs() {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = eval(b)?;
        if fb * (fc / fc.abs()) > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
    }
    Err(ZeroinFailure::TooManyIterations)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_simple_root_to_full_precision() {
        let r = zeroin(|x| x * x - 2.0, 0.0, 2.0, 0.0).unwrap();
        assert!((r - 2f64.sqrt()).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn handles_a_flat_function_near_the_root() {
        let r = zeroin(|x| (x - 0.03).powi(3), 0.0, 0.1, 0.0).unwrap();
        assert!((r - 0.03).abs() < 1e-5, "{r}");
    }

    #[test]
    fn reports_a_missing_sign_change() {
        let err = zeroin(|x| 1.0 + x, 0.0, 0.1, 0.0).unwrap_err();
        assert_eq!(
            err,
            ZeroinFailure::NoSignChange {
                a: 0.0,
                fa: 1.0,
                b: 0.1,
                fb: 1.1
            }
        );
    }

    #[test]
    fn reports_nan() {
        let err = zeroin(|x| if x > 0.05 { f64::NAN } else { 1.0 }, 0.0, 0.1, 0.0).unwrap_err();
        assert!(matches!(err, ZeroinFailure::NotFinite { .. }));
    }
}
