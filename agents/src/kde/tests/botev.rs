use super::{Rng, phi};
use crate::input_error::InputError;
use crate::kde::{KdeError, MAX_GRID, default_limits, kde2d};

fn normal_sample(count: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = Rng::new(seed);
    (0..count).map(|_| rng.normal_pair()).collect()
}

#[test]
fn density_integrates_to_one_over_the_box() {
    let data = normal_sample(500, 1);
    for n in [32, 256] {
        let kde = kde2d(&data, n, [-6.0, -5.5], [5.0, 6.5]).unwrap();
        assert!((kde.integral() - 1.0).abs() < 1e-12, "n = {n}: {}", kde.integral());
        assert_eq!(kde.density.len(), n * n);
    }
}

#[test]
fn points_outside_the_box_are_dropped_but_counted() {
    let mut data = normal_sample(400, 2);
    let inside = data.len();
    data.extend(std::iter::repeat_n([9.0, 0.0], 100));
    data.push([f64::NAN, 0.0]);
    let kde = kde2d(&data, 64, [-5.0, -5.0], [5.0, 5.0]).unwrap();
    let expected = inside as f64 / data.len() as f64;
    assert!((kde.integral() - expected).abs() < 1e-12, "{}", kde.integral());
    assert_eq!(kde.sample_size, data.len() as f64);
}

#[test]
fn large_standard_normal_sample_recovers_the_normal_density() {
    let data = normal_sample(20_000, 3);
    let kde = kde2d(&data, 256, [-5.0, -5.0], [5.0, 5.0]).unwrap();
    let mut worst: f64 = 0.0;
    for (ix, &x) in kde.x_mesh.iter().enumerate() {
        for (iy, &y) in kde.y_mesh.iter().enumerate() {
            worst = worst.max((kde.at(ix, iy).unwrap() - phi(x) * phi(y)).abs());
        }
    }
    // Peak 1/(2π) ≈ 0.159; the sampling error of a KDE with N = 2e4 is a few 1e-3.
    assert!(worst < 0.012, "max abs error {worst}");
    // The AMISE-optimal σ for N(0, I) in 2-D is N^(-1/6) ≈ 0.19.
    let reference = (data.len() as f64).powf(-1.0 / 6.0);
    for b in kde.bandwidth {
        assert!((b / reference - 1.0).abs() < 0.3, "bandwidth {b} vs {reference}");
    }
    let (ix, iy) = kde.argmax();
    assert!(kde.x_mesh[ix].abs() < 0.4 && kde.y_mesh[iy].abs() < 0.4);
}

#[test]
fn rows_follow_x() {
    // Spread 3× wider along x: the x bandwidth and the spread along rows must be the larger.
    let data: Vec<[f64; 2]> = normal_sample(2000, 4)
        .into_iter()
        .map(|[a, b]| [3.0 * a + 1.0, b])
        .collect();
    let kde = kde2d(&data, 128, [-12.0, -5.0], [14.0, 5.0]).unwrap();
    assert!(kde.bandwidth[0] > 2.0 * kde.bandwidth[1], "{:?}", kde.bandwidth);
    let mut mean_x = 0.0;
    let mut total = 0.0;
    for ix in 0..kde.n {
        for iy in 0..kde.n {
            let f = kde.at(ix, iy).unwrap();
            mean_x += f * kde.x_mesh[ix];
            total += f;
        }
    }
    assert!((mean_x / total - 1.0).abs() < 0.3, "{}", mean_x / total);
}

#[test]
fn swapping_the_columns_transposes_the_result() {
    let data = normal_sample(300, 5)
        .into_iter()
        .map(|[a, b]| [a, 0.5 * b + 0.3 * a])
        .collect::<Vec<_>>();
    let swapped: Vec<[f64; 2]> = data.iter().map(|[a, b]| [*b, *a]).collect();
    let a = kde2d(&data, 64, [-4.0, -3.0], [4.5, 3.5]).unwrap();
    let b = kde2d(&swapped, 64, [-3.0, -4.0], [3.5, 4.5]).unwrap();
    assert!((a.t_star / b.t_star - 1.0).abs() < 1e-12);
    assert!((a.bandwidth[0] / b.bandwidth[1] - 1.0).abs() < 1e-10);
    assert!((a.bandwidth[1] / b.bandwidth[0] - 1.0).abs() < 1e-10);
    for ix in 0..64 {
        for iy in 0..64 {
            let (u, v) = (a.at(ix, iy).unwrap(), b.at(iy, ix).unwrap());
            assert!((u - v).abs() <= 1e-12 * a.density[0].abs().max(1e-3), "{u} {v}");
        }
    }
}

#[test]
fn scaling_the_data_scales_bandwidth_and_density() {
    // kde2d only sees the data through the unit square, so it is scale equivariant.
    let data = normal_sample(300, 6);
    let c = [0.01, 0.7];
    let scaled: Vec<[f64; 2]> = data.iter().map(|p| [c[0] * p[0], c[1] * p[1]]).collect();
    let a = kde2d(&data, 64, [-4.1, -3.9], [4.3, 4.2]).unwrap();
    let b = kde2d(&scaled, 64, [-4.1 * c[0], -3.9 * c[1]], [4.3 * c[0], 4.2 * c[1]]).unwrap();
    assert!((a.t_star / b.t_star - 1.0).abs() < 1e-9);
    for ((bb, ba), c) in b.bandwidth.iter().zip(a.bandwidth).zip(c) {
        assert!((bb / (ba * c) - 1.0).abs() < 1e-9);
    }
    let peak = a.density.iter().cloned().fold(0.0, f64::max);
    for (u, v) in a.density.iter().zip(&b.density) {
        assert!((u - v * c[0] * c[1]).abs() < 1e-9 * peak);
    }
}

#[test]
fn mesh_is_matlabs_and_n_is_rounded_up() {
    let kde = kde2d(&normal_sample(200, 7), 100, [-4.0, -2.0], [4.0, 6.0]).unwrap();
    assert_eq!(kde.n, 128);
    assert_eq!(kde.x_mesh.len(), 128);
    assert_eq!(kde.x_mesh[0], -4.0);
    assert!((kde.x_mesh[127] - 4.0).abs() < 1e-14);
    assert!((kde.y_mesh[1] - (-2.0 + 8.0 / 127.0)).abs() < 1e-15);
    // Interpolation reproduces the nodes and stays inside the box.
    let node = kde.at(5, 9).unwrap();
    let near = kde.interpolate(kde.x_mesh[5], kde.y_mesh[9]).unwrap();
    assert!((near - node).abs() < 1e-12 * node);
    let corner = kde.at(127, 127).unwrap();
    assert!((kde.interpolate(4.0, 6.0).unwrap() - corner).abs() <= 1e-12 * corner.abs());
    assert!(kde.interpolate(4.1, 0.0).is_none());
    assert!(kde.interpolate(f64::NAN, 0.0).is_none());
    let mid = kde.interpolate(0.5 * (kde.x_mesh[5] + kde.x_mesh[6]), kde.y_mesh[9]);
    let expected = 0.5 * (kde.at(5, 9).unwrap() + kde.at(6, 9).unwrap());
    assert!((mid.unwrap() - expected).abs() < 1e-15);
}

#[test]
fn default_limits_widen_the_range_by_a_quarter() {
    let (lo, hi) = default_limits(&[[0.0, 1.0], [4.0, -1.0], [2.0, 0.0]]).unwrap();
    assert_eq!((lo, hi), ([-1.0, -1.5], [5.0, 1.5]));
    assert!(default_limits(&[[0.0, 1.0], [0.0, 2.0]]).is_err());
    assert!(default_limits(&[[0.0, f64::NAN]]).is_err());
    // The first non-finite coordinate is named by its place in the flattened points.
    assert!(matches!(
        default_limits(&[[0.0, 1.0], [2.0, f64::NAN], [f64::INFINITY, 0.0]]),
        Err(KdeError::Input(InputError::NonFiniteCoordinate {
            field: "data",
            index: 3,
            ..
        }))
    ));
    assert!(default_limits(&[]).is_err());
}

#[test]
fn degenerate_data_is_an_error_not_a_panic() {
    // kde_diffusion's own failure case: a handful of collinear points.
    let s = [0.1, 0.2, 0.35, 0.5, 0.9];
    let data: Vec<[f64; 2]> = s.iter().map(|v| [*v, *v]).collect();
    let err = kde2d(&data, 16, [-0.1, -0.1], [1.1, 1.1]).unwrap_err();
    assert!(matches!(err, KdeError::NoRoot { .. }), "{err}");
    assert!(err.to_string().contains("[0, 0.1]"));
    // Every point outside the box: an all-zero histogram.
    assert!(matches!(
        kde2d(&[[10.0, 10.0]; 50], 16, [0.0, 0.0], [1.0, 1.0]),
        Err(KdeError::Input(InputError::EmptyData { .. }))
    ));
    // The smallest grids run without panicking, whatever the solver finds.
    let data = normal_sample(100, 9);
    for n in [2, 3, 4] {
        if let Ok(kde) = kde2d(&data, n, [-4.0, -4.0], [4.0, 4.0]) {
            assert!(kde.integral().is_finite() && kde.interpolate(0.0, 0.0).is_some());
        }
    }
}

#[test]
fn bad_arguments_are_errors() {
    let data = normal_sample(50, 8);
    let ok = ([-4.0, -4.0], [4.0, 4.0]);
    assert_eq!(
        kde2d(&[], 64, ok.0, ok.1),
        Err(KdeError::Input(InputError::EmptyData { field: "data" }))
    );
    for n in [0, 1, MAX_GRID + 1] {
        let err = kde2d(&data, n, ok.0, ok.1).unwrap_err();
        assert!(
            matches!(err, KdeError::Input(InputError::InvalidArgument { field: "n", .. })),
            "{err}"
        );
    }
    assert!(kde2d(&data, 64, [1.0, -4.0], [1.0, 4.0]).is_err());
    assert!(kde2d(&data, 64, [-4.0, f64::NAN], [4.0, 4.0]).is_err());
    assert!(kde2d(&data, 64, [-4.0, -4.0], [4.0, f64::INFINITY]).is_err());
    let err = kde2d(&data, 64, [-4.0, 3.0], [4.0, 2.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid argument: max_xy[1] = 2: must be finite and > min_xy[1] = 3"
    );
}
