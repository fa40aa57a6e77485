use super::Rng;
use crate::input_error::InputError;
use crate::kde::{EffectiveN, Kde2dWeighting, KdeError, WeightedKde2dOptions, kde2d, kde2d_weighted};
use crate::lattice::Lattice;

/// An 11 × 11 lattice with steps (0.4, 2) and a success bump peaking at the point (0.4, −2), as
/// in the KDE reference's collapse study; the box is one step beyond the lattice.
fn lattice_case() -> (Vec<[f64; 2]>, Vec<f64>, [f64; 2], [f64; 2]) {
    let lattice = Lattice::from_ranges(&[(-2.0, 2.0, 0.4), (-10.0, 10.0, 2.0)]).unwrap();
    let points: Vec<[f64; 2]> = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            [p[0], p[1]]
        })
        .collect();
    let success = points
        .iter()
        .map(|p| (1.0 - ((p[0] - 0.4) / 1.5).powi(2) - ((p[1] + 2.0) / 7.0).powi(2)).max(0.0))
        .collect();
    (points, success, [-2.4, -12.0], [2.4, 12.0])
}

fn options(weighting: Kde2dWeighting) -> WeightedKde2dOptions {
    WeightedKde2dOptions {
        weighting,
        lattice_step: Some([0.4, 2.0]),
    }
}

#[test]
fn replicate_equals_kde2d_on_replicated_rows() {
    let (points, success, lo, hi) = lattice_case();
    let trials = 5;
    let mut replicated = Vec::new();
    for (p, s) in points.iter().zip(&success) {
        let count = (s * f64::from(trials)).round() as usize;
        replicated.extend(std::iter::repeat_n(*p, count));
    }
    let plain = kde2d(&replicated, 128, lo, hi).unwrap();
    let weighted = kde2d_weighted(
        &points,
        &success,
        128,
        lo,
        hi,
        &options(Kde2dWeighting::Replicate { trials }),
    )
    .unwrap();
    assert_eq!(weighted.kde.sample_size, replicated.len() as f64);
    assert!((weighted.kde.t_star / plain.t_star - 1.0).abs() < 1e-10);
    let peak = plain.density.iter().cloned().fold(0.0, f64::max);
    for (a, b) in weighted.kde.density.iter().zip(&plain.density) {
        assert!((a - b).abs() < 1e-10 * peak);
    }
}

#[test]
fn unit_weights_reduce_to_kde2d() {
    let mut rng = Rng::new(11);
    let points: Vec<[f64; 2]> = (0..300).map(|_| rng.normal_pair()).collect();
    let (lo, hi) = ([-5.0, -4.5], [4.0, 5.5]);
    let plain = kde2d(&points, 64, lo, hi).unwrap();
    for effective_n in [EffectiveN::Count, EffectiveN::Kish, EffectiveN::Unique] {
        let w = kde2d_weighted(
            &points,
            &vec![3.0; points.len()],
            64,
            lo,
            hi,
            &WeightedKde2dOptions {
                weighting: Kde2dWeighting::WeightedHistogram { effective_n },
                lattice_step: None,
            },
        )
        .unwrap();
        assert!((w.kde.sample_size - 300.0).abs() < 1e-12, "{effective_n:?}");
        assert!((w.kde.bandwidth[0] / plain.bandwidth[0] - 1.0).abs() < 1e-10);
        assert!((w.kde.bandwidth[1] / plain.bandwidth[1] - 1.0).abs() < 1e-10);
    }
}

#[test]
fn a_uniform_field_on_a_lattice_has_no_smooth_bandwidth() {
    // Equal weights on every lattice point: the only structure left is the lattice itself, and
    // Botev's equation has no root in [0, 0.1] (Matlab's fzero would throw).
    let (points, _, lo, hi) = lattice_case();
    let err = kde2d(&points, 64, lo, hi).unwrap_err();
    assert!(matches!(err, KdeError::NoRoot { .. }), "{err}");
}

#[test]
fn kish_is_the_default_and_scale_free() {
    let (points, success, lo, hi) = lattice_case();
    let a = kde2d_weighted(&points, &success, 64, lo, hi, &Default::default()).unwrap();
    let scaled: Vec<f64> = success.iter().map(|s| 1e3 * s).collect();
    let b = kde2d_weighted(&points, &scaled, 64, lo, hi, &Default::default()).unwrap();
    assert_eq!(
        a.weighting,
        Kde2dWeighting::WeightedHistogram {
            effective_n: EffectiveN::Kish
        }
    );
    let s1: f64 = success.iter().sum();
    let s2: f64 = success.iter().map(|s| s * s).sum();
    assert!((a.kde.sample_size - s1 * s1 / s2).abs() < 1e-9);
    assert!((a.kde.bandwidth[0] / b.kde.bandwidth[0] - 1.0).abs() < 1e-10);
    assert!(a.bandwidth_in_steps.is_none() && !a.collapsed);
    // Zero-weight rows change Count but neither the histogram nor Kish's n_eff.
    let mut more_points = points.clone();
    more_points.push([0.0, 11.0]);
    let mut more_w = success.clone();
    more_w.push(0.0);
    let c = kde2d_weighted(&more_points, &more_w, 64, lo, hi, &Default::default()).unwrap();
    assert!((c.kde.bandwidth[1] / a.kde.bandwidth[1] - 1.0).abs() < 1e-10);
}

#[test]
fn many_replicates_collapse_onto_the_lattice_and_are_flagged() {
    let (points, success, lo, hi) = lattice_case();
    let run = |weighting| kde2d_weighted(&points, &success, 256, lo, hi, &options(weighting));
    // Few replicates: a smooth surface with a bandwidth of about a lattice step.
    let smooth = run(Kde2dWeighting::Replicate { trials: 10 }).unwrap();
    let r = smooth.bandwidth_in_steps.unwrap();
    assert!(!smooth.collapsed && r[0] > 0.5 && r[0] < 2.0, "{r:?}");
    // ~2000 replicates: only the lattice root of Botev's equation is left.
    let spiky = run(Kde2dWeighting::Replicate { trials: 100 }).unwrap();
    let r = spiky.bandwidth_in_steps.unwrap();
    assert!(spiky.collapsed && r[0] < 0.05 && r[1] < 0.05, "{r:?}");
    // The weighted histogram with Kish's n_eff cannot grow N, so it stays smooth.
    let kish = run(Kde2dWeighting::default()).unwrap();
    assert!(!kish.collapsed);
    // Either way the argmax lands on the bump's lattice point (0.4, −2) to within a step.
    for est in [&smooth, &spiky, &kish] {
        let (ix, iy) = est.kde.argmax();
        assert!((est.kde.x_mesh[ix] - 0.4).abs() < 0.4);
        assert!((est.kde.y_mesh[iy] + 2.0).abs() < 2.0);
    }
}

#[test]
fn peg_in_hole_lattice_kish_stays_smooth_where_replicates_collapse() {
    // The paper's PiH lattice (13 × 46, radians inside) with a narrow success region like
    // Fig. 9a, success rates in fifths as from 5 repetitions.
    let deg = f64::to_radians;
    let lattice = Lattice::from_ranges(&[(-0.03, 0.03, 0.005), (deg(-45.0), deg(45.0), deg(2.0))]).unwrap();
    let points: Vec<[f64; 2]> = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            [p[0], p[1]]
        })
        .collect();
    let success: Vec<f64> = points
        .iter()
        .map(|p| {
            let s = 1.0 - ((p[0] - 0.0035) / 0.012).powi(2) - ((p[1] - deg(5.0)) / deg(25.0)).powi(2);
            (s.max(0.0) * 5.0).round() / 5.0
        })
        .collect();
    let lo = [-0.035, deg(-47.0)];
    let hi = [0.0355, deg(47.5)];
    let run = |weighting| {
        kde2d_weighted(
            &points,
            &success,
            256,
            lo,
            hi,
            &WeightedKde2dOptions {
                weighting,
                lattice_step: Some([0.005, deg(2.0)]),
            },
        )
        .unwrap()
    };
    let kish = run(Kde2dWeighting::default());
    assert!(!kish.collapsed, "{:?}", kish.bandwidth_in_steps);
    let (ix, iy) = kish.kde.argmax();
    assert!((kish.kde.x_mesh[ix] - 0.0035).abs() < 0.005);
    assert!((kish.kde.y_mesh[iy] - deg(5.0)).abs() < deg(6.0));
    assert!((kish.kde.integral() - 1.0).abs() < 1e-12);
    // One point per success (N = 228) is already past the collapse on this narrow region.
    let replicated = run(Kde2dWeighting::Replicate { trials: 5 });
    assert!(replicated.collapsed, "{:?}", replicated.bandwidth_in_steps);
    assert!(replicated.bandwidth_in_steps.unwrap()[0] < 0.1);
}

#[test]
fn bad_weights_and_options_are_errors() {
    let (points, success, lo, hi) = lattice_case();
    let run = |w: &[f64], o: WeightedKde2dOptions| kde2d_weighted(&points, w, 64, lo, hi, &o);
    let dflt = WeightedKde2dOptions::default();
    assert!(matches!(
        run(&success[1..], dflt),
        Err(KdeError::Input(InputError::LengthMismatch { field: "weights", .. }))
    ));
    let mut neg = success.clone();
    neg[3] = -0.1;
    assert!(matches!(run(&neg, dflt), Err(KdeError::InvalidWeight { index: 3, .. })));
    assert!(matches!(
        run(&vec![0.0; points.len()], dflt),
        Err(KdeError::ZeroTotalWeight { count: 121 })
    ));
    let replicate = |trials| WeightedKde2dOptions {
        weighting: Kde2dWeighting::Replicate { trials },
        lattice_step: None,
    };
    assert!(matches!(
        run(&success, replicate(0)),
        Err(KdeError::Input(InputError::InvalidArgument { field: "trials", .. }))
    ));
    // Weights that all round to zero replicates.
    assert!(matches!(
        run(&vec![0.1; points.len()], replicate(1)),
        Err(KdeError::ZeroTotalWeight { .. })
    ));
    let bad_step = WeightedKde2dOptions {
        lattice_step: Some([0.4, 0.0]),
        ..dflt
    };
    assert!(matches!(
        run(&success, bad_step),
        Err(KdeError::Input(InputError::InvalidArgument {
            field: "lattice_step",
            ..
        }))
    ));
    assert!(kde2d_weighted(&[], &[], 64, lo, hi, &dflt).is_err());
}
