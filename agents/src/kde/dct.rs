//! The 2-D cosine transforms of Botev's `kde2d.m` (`dct2d`/`idct2d`), as dense matrix products.
//!
//! For `n = 256` the four `n × n` matrix products take about 10 ms, so no FFT crate is needed
//! (and the scaling is pinned by the tests below against the textbook sums); the `O(n³)` cost
//! is why [`MAX_GRID`](super::botev2d::MAX_GRID) caps `n`.

/// The `n × n` cosine matrix `C[k][j] = cos(π k (2j + 1) / (2n))`, row-major.
///
/// `k (2j + 1)` is reduced modulo `4n` in integers first, so every entry is the cosine of an
/// angle in `[0, 2π)` and large `k·j` lose no accuracy.
fn cosine_matrix(n: usize) -> Vec<f64> {
    let period = 4 * n;
    let scale = std::f64::consts::PI / (2 * n) as f64;
    let mut c = vec![0.0; n * n];
    for k in 0..n {
        for j in 0..n {
            let m = (k * (2 * j + 1)) % period;
            c[k * n + j] = (m as f64 * scale).cos();
        }
    }
    c
}

/// `M · X · Mᵀ` for row-major `n × n` matrices.
fn sandwich(m: &[f64], x: &[f64], n: usize) -> Vec<f64> {
    let t = product(m, x, n);
    let mut mt = vec![0.0; n * n];
    for k in 0..n {
        for j in 0..n {
            mt[j * n + k] = m[k * n + j];
        }
    }
    product(&t, &mt, n)
}

/// `A · B` for row-major `n × n` matrices, accumulated row by row (`out[k] += a[k][j] · b[j]`) so
/// that the inner loop runs over contiguous memory and vectorises.
fn product(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for (row, a_row) in out.chunks_exact_mut(n).zip(a.chunks_exact(n)) {
        for (&c, b_row) in a_row.iter().zip(b.chunks_exact(n)) {
            // Histograms of lattice data are mostly empty rows.
            if c == 0.0 {
                continue;
            }
            for (r, v) in row.iter_mut().zip(b_row) {
                *r += c * v;
            }
        }
    }
    out
}

/// The forward transform of `kde2d.m` on a row-major `n × n` matrix: along both axes
/// `a_k = α_k Σ_j v_j cos(π k (2j+1)/(2n))` with `α_0 = 1`, `α_k = 2` otherwise; equal to
/// `scipy.fft.dctn(x, type=2)` with row 0 and column 0 halved.
pub(crate) fn dct2d(x: &[f64], n: usize) -> Vec<f64> {
    let mut c = cosine_matrix(n);
    for v in &mut c[n..] {
        *v *= 2.0;
    }
    sandwich(&c, x, n)
}

/// The inverse of [`dct2d`]: along both axes `v_j = (1/n) Σ_k a_k cos(π k (2j+1)/(2n))`.
pub(crate) fn idct2d(a: &[f64], n: usize) -> Vec<f64> {
    let c = cosine_matrix(n);
    let inv_n = 1.0 / n as f64;
    let mut ct = vec![0.0; n * n];
    for k in 0..n {
        for j in 0..n {
            ct[j * n + k] = c[k * n + j] * inv_n;
        }
    }
    sandwich(&ct, a, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The textbook definitions, summed directly with no table or reduction.
    fn naive_dct2d(x: &[f64], n: usize) -> Vec<f64> {
        let alpha = |k: usize| if k == 0 { 1.0 } else { 2.0 };
        let cs = |k: usize, j: usize| (PI * (k * (2 * j + 1)) as f64 / (2 * n) as f64).cos();
        let mut out = vec![0.0; n * n];
        for k in 0..n {
            for l in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        s += x[j * n + i] * cs(k, j) * cs(l, i);
                    }
                }
                out[k * n + l] = alpha(k) * alpha(l) * s;
            }
        }
        out
    }

    fn sample(n: usize) -> Vec<f64> {
        (0..n * n).map(|i| ((i * 7919) % 101) as f64 / 101.0 - 0.3).collect()
    }

    #[test]
    fn forward_matches_the_definition() {
        let n = 8;
        let x = sample(n);
        let fast = dct2d(&x, n);
        let slow = naive_dct2d(&x, n);
        for (a, b) in fast.iter().zip(&slow) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn inverse_undoes_forward() {
        let n = 16;
        let x = sample(n);
        let back = idct2d(&dct2d(&x, n), n);
        for (a, b) in back.iter().zip(&x) {
            assert!((a - b).abs() < 1e-13, "{a} vs {b}");
        }
    }

    #[test]
    fn constant_has_only_the_mean_coefficient() {
        // a[0][0] is the plain sum, which kde2d relies on for the density's normalisation.
        let n = 4;
        let x = vec![0.5; n * n];
        let a = dct2d(&x, n);
        assert!((a[0] - 8.0).abs() < 1e-14);
        assert!(a[1..].iter().all(|v| v.abs() < 1e-14));
    }
}
