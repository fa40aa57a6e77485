use super::{Rng, max_rel_err, phi};
use crate::input_error::InputError;
use crate::kde::{KdeError, ProductGaussianKde, lattice_density};
use crate::lattice::Lattice;
use std::f64::consts::PI;

/// The Pick-Up lattice of the paper: Hpu, Xpu by 2.5 mm, Φpu by 2.5°.
fn pick_up_lattice() -> Lattice {
    Lattice::from_ranges(&[
        (-0.02, 0.02, 0.0025),
        (-0.06, 0.0, 0.0025),
        ((-45f64).to_radians(), 45f64.to_radians(), 2.5f64.to_radians()),
    ])
    .unwrap()
}

/// A success-times-grasp-like weight field with zeros, as in the reference's 3-D setup.
fn bump_weights(lattice: &Lattice) -> Vec<f64> {
    (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            let s = 1.0 - ((p[0] - 0.003) / 0.015).powi(2) - ((p[1] + 0.03) / 0.04).powi(2);
            s.clamp(0.0, 1.0) * (0.5 + 0.5 * (p[2] - 0.27).cos())
        })
        .collect()
}

#[test]
fn single_kernel_peaks_at_its_normalising_constant() {
    for d in 1..=4 {
        let centre: Vec<f64> = (0..d).map(|j| 0.1 * j as f64 - 0.05).collect();
        let h: Vec<f64> = (0..d).map(|j| 0.002 * (j + 1) as f64).collect();
        let kde = ProductGaussianKde::new(&centre, d, None, &h).unwrap();
        let peak = 1.0 / (h.iter().product::<f64>() * (2.0 * PI).sqrt().powi(d as i32));
        let f = kde.evaluate(&centre).unwrap();
        assert!((f - peak).abs() <= 1e-13 * peak, "d = {d}: {f} vs {peak}");
    }
}

#[test]
fn single_kernel_integrates_to_one() {
    // A Riemann sum of a Gaussian over ±9 h with 60 cells per axis is exact to ~1e-15.
    let h = [0.005, 0.0025, 0.05];
    let centre = [0.01, -0.02, 0.3];
    let kde = ProductGaussianKde::new(&centre, 3, None, &h).unwrap();
    let cells = 60;
    let mut points = Vec::with_capacity(3 * cells * cells * cells);
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for (axis, idx) in [i, j, k].into_iter().enumerate() {
                    let u = -9.0 + 18.0 * (idx as f64 + 0.5) / cells as f64;
                    points.push(centre[axis] + u * h[axis]);
                }
            }
        }
    }
    let cell: f64 = h.iter().map(|h| 18.0 * h / cells as f64).product();
    let total: f64 = kde.evaluate_many(&points).unwrap().iter().sum::<f64>() * cell;
    assert!((total - 1.0).abs() < 1e-10, "{total}");
}

#[test]
fn matches_the_mvksdensity_formula_written_out() {
    let mut rng = Rng::new(7);
    let (n, d) = (40, 3);
    let data: Vec<f64> = (0..n * d).map(|_| rng.uniform() - 0.5).collect();
    let weights: Vec<f64> = (0..n).map(|i| if i % 5 == 0 { 0.0 } else { rng.uniform() }).collect();
    let h = [0.1, 0.3, 0.05];
    let kde = ProductGaussianKde::new(&data, d, Some(&weights), &h).unwrap();
    let total: f64 = weights.iter().sum();
    for _ in 0..20 {
        let p: Vec<f64> = (0..d).map(|_| rng.uniform() - 0.5).collect();
        let expected: f64 = (0..n)
            .map(|i| {
                weights[i] / total
                    * (0..d)
                        .map(|j| phi((p[j] - data[i * d + j]) / h[j]) / h[j])
                        .product::<f64>()
            })
            .sum();
        let f = kde.evaluate(&p).unwrap();
        assert!((f - expected).abs() <= 1e-13 * expected, "{f} vs {expected}");
    }
    assert_eq!(kde.active_points(), n - n.div_ceil(5));
}

#[test]
fn weights_are_normalised() {
    let data = [0.0, 1.0, 2.5];
    let h = [0.7];
    let a = ProductGaussianKde::new(&data, 1, Some(&[1.0, 2.0, 3.0]), &h).unwrap();
    let b = ProductGaussianKde::new(&data, 1, Some(&[10.0, 20.0, 30.0]), &h).unwrap();
    let uniform = ProductGaussianKde::new(&data, 1, None, &h).unwrap();
    let ones = ProductGaussianKde::new(&data, 1, Some(&[4.0, 4.0, 4.0]), &h).unwrap();
    for x in [-1.0, 0.3, 1.7, 4.0] {
        let (fa, fb) = (a.evaluate(&[x]).unwrap(), b.evaluate(&[x]).unwrap());
        assert!((fa - fb).abs() <= 1e-15 * fa);
        let (fu, fo) = (uniform.evaluate(&[x]).unwrap(), ones.evaluate(&[x]).unwrap());
        assert!((fu - fo).abs() <= 1e-15 * fu);
    }
}

#[test]
fn lattice_fast_path_equals_the_exact_formula() {
    let lattice = Lattice::new(vec![-0.02, -0.06, -0.7], vec![0.0025, 0.0025, 0.05], vec![6, 7, 5]).unwrap();
    let w = bump_weights(&lattice);
    for h in [[0.0025, 0.0025, 0.05], [0.001, 0.01, 0.2]] {
        let fast = lattice_density(&lattice, &w, &h).unwrap();
        let exact = ProductGaussianKde::new(&lattice.points(), 3, Some(&w), &h)
            .unwrap()
            .evaluate_many(&lattice.points())
            .unwrap();
        let err = max_rel_err(&fast, &exact);
        assert!(err < 1e-12, "h = {h:?}: max relative error {err:e}");
    }
}

#[test]
fn pick_up_lattice_is_fast_and_exact() {
    let lattice = pick_up_lattice();
    assert_eq!(lattice.shape(), &[17, 25, 37]);
    assert_eq!(lattice.len(), 15_725);
    let w = bump_weights(&lattice);
    let h = lattice.step().to_vec();
    let start = std::time::Instant::now();
    let fast = lattice_density(&lattice, &w, &h).unwrap();
    let elapsed = start.elapsed();
    assert!(elapsed.as_secs_f64() < 0.5, "lattice KDE took {elapsed:?}");

    // The full exact evaluation is 2.5e8 kernel pairs; a spread of 150 points suffices.
    let points = lattice.points();
    let exact = ProductGaussianKde::new(&points, 3, Some(&w), &h).unwrap();
    let mut worst: f64 = 0.0;
    for i in (0..lattice.len()).step_by(104) {
        let f = exact.evaluate(&points[3 * i..3 * i + 3]).unwrap();
        worst = worst.max((fast[i] - f).abs() / f);
    }
    assert!(worst < 1e-12, "max relative error {worst:e}");
    // Mass on the lattice approximates the integral: Σ f · cell ≈ 1 minus what spills out.
    let cell: f64 = h.iter().product();
    let mass = fast.iter().sum::<f64>() * cell;
    assert!(mass > 0.5 && mass < 1.0 + 1e-9, "{mass}");
}

#[test]
fn symmetric_field_gives_symmetric_density() {
    let lattice = Lattice::from_ranges(&[(-1.0, 1.0, 0.25), (-2.0, 2.0, 0.5)]).unwrap();
    let w: Vec<f64> = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            (-(p[0] * p[0]) - p[1].abs()).exp()
        })
        .collect();
    let f = lattice_density(&lattice, &w, &[0.3, 0.4]).unwrap();
    let [nx, ny] = [lattice.shape()[0], lattice.shape()[1]];
    for i in 0..nx {
        for j in 0..ny {
            let a = f[lattice.flat_index(&[i, j]).unwrap()];
            let b = f[lattice.flat_index(&[nx - 1 - i, ny - 1 - j]).unwrap()];
            assert!((a - b).abs() <= 1e-14 * a);
        }
    }
}

#[test]
fn argmax_breaks_ties_in_matlab_order() {
    let lattice = Lattice::new(vec![0.0, 0.0], vec![1.0, 1.0], vec![3, 4]).unwrap();
    let mut v = vec![0.0; 12];
    // Row-major positions of (0, 3) and (2, 1): (0, 3) comes first row-major, but in
    // column-major order (first axis fastest) (2, 1) comes first.
    let first_row_major = lattice.flat_index(&[0, 3]).unwrap();
    let first_col_major = lattice.flat_index(&[2, 1]).unwrap();
    v[first_row_major] = 5.0;
    v[first_col_major] = 5.0;
    v[lattice.flat_index(&[1, 1]).unwrap()] = f64::NAN;
    assert_eq!(lattice.argmax(&v).unwrap(), first_col_major);
    assert!(matches!(
        lattice.argmax(&[f64::NAN; 12]),
        Err(InputError::InvalidArgument { .. })
    ));
}

#[test]
fn lattice_indexing_round_trips() {
    let lattice = pick_up_lattice();
    for flat in [0, 1, 36, 37, 925, 15_724] {
        let idx = lattice.multi_index(flat);
        assert_eq!(lattice.flat_index(&idx), Some(flat));
    }
    assert_eq!(lattice.flat_index(&[17, 0, 0]), None);
    assert_eq!(lattice.flat_index(&[0, 0]), None);
    let last = lattice.point(lattice.len() - 1);
    assert!((last[0] - 0.02).abs() < 1e-15 && last[1].abs() < 1e-15);
    assert!((last[2] - 45f64.to_radians()).abs() < 1e-14);
    assert_eq!(lattice.axis(1).len(), 25);
    assert!(lattice.axis(3).is_empty());
}

#[test]
fn bad_inputs_are_errors() {
    let h = [0.1, 0.1];
    let data = [0.0, 0.0, 1.0, 1.0];
    assert_eq!(
        ProductGaussianKde::new(&[], 2, None, &h),
        Err(KdeError::Input(InputError::EmptyData { field: "data" }))
    );
    assert!(matches!(
        ProductGaussianKde::new(&data[..3], 2, None, &h),
        Err(KdeError::Input(InputError::LengthMismatch { field: "data", .. }))
    ));
    assert_eq!(
        ProductGaussianKde::new(&data, 2, None, &[0.1]),
        Err(KdeError::Input(InputError::LengthMismatch {
            field: "bandwidth",
            expected: 2,
            got: 1
        }))
    );
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ProductGaussianKde::new(&data, 2, None, &[0.1, bad]),
            Err(KdeError::InvalidBandwidth { index: 1, .. })
        ));
    }
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ProductGaussianKde::new(&data, 2, Some(&[1.0, bad]), &h),
            Err(KdeError::InvalidWeight { index: 1, .. })
        ));
    }
    assert_eq!(
        ProductGaussianKde::new(&data, 2, Some(&[0.0, 0.0]), &h),
        Err(KdeError::ZeroTotalWeight { count: 2 })
    );
    assert!(matches!(
        ProductGaussianKde::new(&data, 2, Some(&[1.0]), &h),
        Err(KdeError::Input(InputError::LengthMismatch { field: "weights", .. }))
    ));
    assert!(matches!(
        ProductGaussianKde::new(&[0.0, f64::NAN], 2, None, &h),
        Err(KdeError::Input(InputError::NonFiniteCoordinate { index: 1, .. }))
    ));
    assert!(matches!(
        ProductGaussianKde::new(&data, 0, None, &[]),
        Err(KdeError::Input(InputError::InvalidArgument { field: "dim", .. }))
    ));
    assert!(matches!(
        ProductGaussianKde::from_rows(&[vec![0.0, 1.0], vec![2.0]], None, &h),
        Err(KdeError::Input(InputError::LengthMismatch { .. }))
    ));
    let kde = ProductGaussianKde::new(&data, 2, None, &h).unwrap();
    assert!(matches!(
        kde.evaluate(&[0.0]),
        Err(KdeError::Input(InputError::LengthMismatch { field: "point", .. }))
    ));
    assert!(kde.evaluate(&[0.0, f64::INFINITY]).is_err());
    assert!(kde.evaluate_many(&[0.0, 1.0, 2.0]).is_err());

    let lattice = Lattice::new(vec![0.0], vec![1.0], vec![3]).unwrap();
    assert!(lattice_density(&lattice, &[1.0, 1.0], &[1.0]).is_err());
    assert!(lattice_density(&lattice, &[0.0; 3], &[1.0]).is_err());
    assert!(lattice_density(&lattice, &[1.0; 3], &[0.0]).is_err());
    assert!(Lattice::new(vec![0.0], vec![0.0], vec![3]).is_err());
    assert!(Lattice::new(vec![0.0], vec![1.0], vec![0]).is_err());
    assert!(Lattice::new(vec![], vec![], vec![]).is_err());
    assert!(Lattice::new(vec![0.0, 1.0], vec![1.0], vec![3]).is_err());
    assert!(Lattice::from_ranges(&[(0.0, 1.0, 0.3)]).is_err());
    assert!(Lattice::from_ranges(&[(1.0, 0.0, 0.5)]).is_err());
}

#[test]
fn error_messages_name_the_field_and_the_range() {
    let err = ProductGaussianKde::new(&[0.0], 1, None, &[-2.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid bandwidth: bandwidth[0] = -2: must be a finite number > 0"
    );
    let err = ProductGaussianKde::new(&[0.0], 1, Some(&[-1.0]), &[1.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid weight: weights[0] = -1: must be a finite number >= 0"
    );
}
