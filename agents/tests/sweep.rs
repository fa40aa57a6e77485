//! The sweep engine: thread-count independence, resuming, and the KDE agent on known surfaces.

use std::path::PathBuf;

use bottlegym_agents::kde_agent::{KdeDomain, peg_in_hole_kde, pick_up_kde};
use bottlegym_agents::lattice::Lattice;
use bottlegym_agents::run_sets::CancelToken;
use bottlegym_agents::set_summary::PEG_IN_HOLE_COLUMNS;
use bottlegym_agents::set_summary::SetSummary;
use bottlegym_agents::sweep::{SweepSpec, read_results, run_sweep};
use bottlegym_agents::sweep_error::SweepError;
use bottlegym_agents::sweep_task::PegInHoleTask;
use bottlegym_env::PegInHoleConfig;

fn lattice() -> Lattice {
    // 3 x 3 Peg-in-Hole sets around the upright insertion.
    Lattice::from_ranges(&[(-0.01, 0.01, 0.01), (-0.3, 0.3, 0.3)]).unwrap()
}

fn spec(threads: usize, stop_after: Option<usize>) -> SweepSpec {
    SweepSpec {
        repetitions: 2,
        base_seed: 11,
        threads,
        progress: false,
        stop_after,
        cancel: None,
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bottlegym-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("sweep.csv")
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let task = PegInHoleTask {
        config: PegInHoleConfig::default(),
    };
    let (a, b) = (tmp("t1"), tmp("t2"));
    let one = run_sweep(&task, &lattice(), &spec(1, None), Some(&a)).unwrap();
    let two = run_sweep(&task, &lattice(), &spec(2, None), Some(&b)).unwrap();
    assert_eq!(one, two);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(read_results(&a, 2, PEG_IN_HOLE_COLUMNS).unwrap(), one);
    // Rows are in set order with the parameters in CSV units (degrees for the angle).
    assert_eq!(
        one.iter().map(|s| s.index).collect::<Vec<_>>(),
        (0..9).collect::<Vec<_>>()
    );
    assert!((one[0].params[1] - (-0.3f64).to_degrees()).abs() < 1e-12);
}

#[test]
fn a_killed_sweep_resumes_to_the_same_bytes() {
    let task = PegInHoleTask {
        config: PegInHoleConfig::default(),
    };
    let whole = tmp("whole");
    run_sweep(&task, &lattice(), &spec(2, None), Some(&whole)).unwrap();

    let parts = tmp("parts");
    let first = run_sweep(&task, &lattice(), &spec(2, Some(4)), Some(&parts)).unwrap();
    assert_eq!(first.len(), 4);
    // A half-written record, as a kill during a write leaves it.
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new().append(true).open(&parts).unwrap();
    write!(f, "7,0.01,17.1887,2,0.5").unwrap();
    drop(f);
    let second = run_sweep(&task, &lattice(), &spec(1, Some(2)), Some(&parts)).unwrap();
    assert_eq!(second.len(), 6);
    run_sweep(&task, &lattice(), &spec(2, None), Some(&parts)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&whole).unwrap(),
        std::fs::read_to_string(&parts).unwrap()
    );
}

#[test]
fn resuming_with_other_arguments_is_refused() {
    let task = PegInHoleTask {
        config: PegInHoleConfig::default(),
    };
    let path = tmp("mismatch");
    run_sweep(&task, &lattice(), &spec(2, Some(1)), Some(&path)).unwrap();
    let other = SweepSpec {
        base_seed: 12,
        ..spec(2, None)
    };
    let e = run_sweep(&task, &lattice(), &other, Some(&path)).unwrap_err();
    assert!(matches!(e, SweepError::Mismatch { .. }), "{e}");
    assert!(e.to_string().contains("other arguments"), "{e}");
    let e = run_sweep(
        &task,
        &lattice(),
        &SweepSpec {
            repetitions: 0,
            ..spec(1, None)
        },
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("repetitions"), "{e}");
}

fn summary(index: usize, params: Vec<f64>, success: f64, grasp: f64, force: f64) -> SetSummary {
    SetSummary {
        index,
        params,
        episodes: 10,
        success_rate: success,
        mean_grasp_score: grasp,
        mean_max_force_n: force,
        mean_crate_displacement_m: 0.0,
        causes: vec![0; 6],
    }
}

#[test]
fn the_pick_up_agent_finds_the_peak_of_a_known_surface() {
    let lattice = Lattice::from_ranges(&[(-0.02, 0.02, 0.005), (-0.06, 0.0, 0.005), (-0.8, 0.8, 0.1)]).unwrap();
    let peak = [0.005, -0.03, -0.2];
    let sets: Vec<SetSummary> = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            let d2 = (0..3)
                .map(|a| ((p[a] - peak[a]) / (3.0 * lattice.step()[a])).powi(2))
                .sum::<f64>();
            summary(i, p, 1.0, (-d2).exp(), 0.0)
        })
        .collect();
    let kde = pick_up_kde(&lattice, &sets).unwrap();
    for a in 0..3 {
        assert!(
            (kde.optimum[a] - peak[a]).abs() < 1e-9,
            "axis {a}: {:?} vs {peak:?}",
            kde.optimum
        );
    }
    assert!(pick_up_kde(&lattice, &sets[1..]).is_err());
}

#[test]
fn the_peg_in_hole_agent_prefers_success_with_low_force() {
    let lattice = Lattice::from_ranges(&[(-0.03, 0.03, 0.005), (-0.8, 0.8, 0.04)]).unwrap();
    // Two equally successful bumps; the one at +10 mm needs 120 N, the one at -15 mm none.
    let bump = |p: &[f64], c: [f64; 2]| (-((p[0] - c[0]) / 0.008).powi(2) - ((p[1] - c[1]) / 0.25).powi(2)).exp();
    let sets: Vec<SetSummary> = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            let (a, b) = (bump(&p, [0.01, 0.3]), bump(&p, [-0.015, -0.3]));
            summary(i, p, (a + b).min(1.0), 0.0, 120.0 * a)
        })
        .collect();
    for domain in [KdeDomain::Data, KdeDomain::Lattice] {
        let kde = peg_in_hole_kde(&lattice, &sets, 150.0, domain).unwrap();
        assert!(
            (kde.optimum.x_pih_m - -0.015).abs() < 0.005,
            "{domain}: {:?}",
            kde.optimum
        );
        assert!(
            (kde.optimum.phi_pih_rad - -0.3).abs() < 0.1,
            "{domain}: {:?}",
            kde.optimum
        );
        // The forceful bump remains as a lower secondary peak.
        let second = kde.peaks.first().expect("a second peak");
        assert!(
            (second.x_pih_m - 0.01).abs() < 0.006 && second.relative_height < 1.0,
            "{domain}: {second:?}"
        );
        // On the lattice's tight box this force field is too uniform for a plug-in bandwidth:
        // the agent says it fell back to a fixed one. kde2d's wider box finds one.
        let fell_back = kde
            .warnings
            .iter()
            .any(|w| w.contains("force KDE has no diffusion bandwidth"));
        assert_eq!(fell_back, domain == KdeDomain::Lattice, "{domain}: {:?}", kde.warnings);
    }
}

#[test]
fn a_cancelled_sweep_keeps_its_finished_sets_and_resumes_to_the_same_result() {
    let task = PegInHoleTask {
        config: PegInHoleConfig::default(),
    };
    let (path, reference) = (tmp("cancel"), tmp("cancel-ref"));
    let token = CancelToken::default();
    let canceller = token.clone();
    // Cancel from another thread once the first set is on disk.
    let watcher = std::thread::spawn({
        let path = path.clone();
        move || {
            while std::fs::read_to_string(&path).map_or(0, |t| t.lines().count()) < 2 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            canceller.cancel();
        }
    });
    let cancelled = SweepSpec {
        cancel: Some(token),
        ..spec(1, None)
    };
    let err = run_sweep(&task, &lattice(), &cancelled, Some(&path)).unwrap_err();
    watcher.join().unwrap();
    let SweepError::Cancelled { done, total, saved } = err else {
        panic!("expected Cancelled, got {err}");
    };
    assert!(saved && total == 9 && (1..9).contains(&done), "{done} of {total}");
    assert_eq!(read_results(&path, 2, PEG_IN_HOLE_COLUMNS).unwrap().len(), done);
    let resumed = run_sweep(&task, &lattice(), &spec(2, None), Some(&path)).unwrap();
    let whole = run_sweep(&task, &lattice(), &spec(2, None), Some(&reference)).unwrap();
    assert_eq!(resumed, whole);
    assert_eq!(std::fs::read(&path).unwrap(), std::fs::read(&reference).unwrap());
}

/// The paper's Peg-in-Hole lattice (13 × 46) with success `f(x, phi)` and no force.
fn pih_map(f: impl Fn(f64, f64) -> f64) -> (Lattice, Vec<SetSummary>) {
    let lattice = bottlegym_agents::paper::lattices(bottlegym_agents::scale::Scale::Full).peg_in_hole;
    let sets = (0..lattice.len())
        .map(|i| {
            let p = lattice.point(i);
            summary(i, p.clone(), f(p[0], p[1]).clamp(0.0, 1.0), 0.0, 0.0)
        })
        .collect();
    (lattice, sets)
}

fn bump(x: f64, phi: f64, centre: [f64; 2], sigma: [f64; 2]) -> f64 {
    (-0.5 * (((x - centre[0]) / sigma[0]).powi(2) + ((phi - centre[1]) / sigma[1]).powi(2))).exp()
}

#[test]
fn kde2d_s_default_domain_keeps_a_peak_near_the_box_edge_where_the_lattice_domain_pulls_it_out() {
    // A success field peaked at Φ = 35°, 10° inside the box's +45° edge: its smoothed density
    // peaks there. The diffusion estimator reflects at its walls: on the lattice's box the bump's
    // mirror image beyond +45.9° adds to it and drags the mode towards the wall.
    let truth = 35f64.to_radians();
    let (lattice, sets) = pih_map(|x, phi| bump(x, phi, [0.0, truth], [0.008, 12f64.to_radians()]));
    let mode = |domain| {
        let kde = peg_in_hole_kde(&lattice, &sets, 150.0, domain).unwrap();
        let (ix, iy) = kde.success.argmax();
        (kde.success.x_mesh[ix], kde.success.y_mesh[iy])
    };
    let (x_data, phi_data) = mode(KdeDomain::Data);
    let (_, phi_lattice) = mode(KdeDomain::Lattice);
    let step = 2f64.to_radians();
    assert!(x_data.abs() < 0.0025, "x mode {x_data}");
    assert!(
        (phi_data - truth).abs() <= step,
        "data domain: mode {:.2}° against 35°",
        phi_data.to_degrees()
    );
    assert!(
        phi_lattice - truth > 2.0 * (phi_data - truth).abs().max(0.25 * step),
        "lattice domain: mode {:.2}°, data domain {:.2}°: the wall should pull the first outward",
        phi_lattice.to_degrees(),
        phi_data.to_degrees()
    );
}

#[test]
fn the_features_read_the_paper_s_two_peaks_and_the_valley_of_a_known_map() {
    use bottlegym_agents::reproduce::peg_in_hole_features;
    let (opt, second) = ([0.0035, 5f64.to_radians()], [-0.01, -30f64.to_radians()]);
    let sigma = [0.004, 7f64.to_radians()];
    // The paper's figure: the optimum, a lower second peak, success dropping between them.
    let (lattice, sets) = pih_map(|x, phi| bump(x, phi, opt, sigma) + 0.8 * bump(x, phi, second, sigma));
    let kde = peg_in_hole_kde(&lattice, &sets, 150.0, KdeDomain::Data).unwrap();
    let f = peg_in_hole_features(&kde);
    assert!(f.at_paper_optimum > 0.95, "{f:?}");
    assert!(f.second_peak_prominence > 0.95, "{f:?}");
    assert!((0.6..0.95).contains(&f.at_paper_second_peak), "{f:?}");
    assert!(f.valley_between_paper_sets < 0.6, "{f:?}");
    // Mirrored in Φ, neither of the paper's sets is a peak.
    let (lattice, sets) =
        pih_map(|x, phi| bump(x, phi, [opt[0], -opt[1]], sigma) + 0.8 * bump(x, phi, [second[0], -second[1]], sigma));
    let kde = peg_in_hole_kde(&lattice, &sets, 150.0, KdeDomain::Data).unwrap();
    let g = peg_in_hole_features(&kde);
    assert!(g.at_paper_optimum < 0.8 && g.second_peak_prominence < 0.5, "{g:?}");
    assert!(
        g.at_paper_optimum < f.at_paper_optimum && g.second_peak_prominence < f.second_peak_prominence,
        "{f:?} {g:?}"
    );
}

#[test]
fn kde2d_s_default_domain_names_itself_when_an_axis_has_one_value() {
    let lattice = Lattice::from_ranges(&[(0.0, 0.0, 0.005), (-0.8, 0.8, 0.04)]).unwrap();
    let sets: Vec<SetSummary> = (0..lattice.len())
        .map(|i| summary(i, lattice.point(i), 0.5, 0.0, 0.0))
        .collect();
    let err = peg_in_hole_kde(&lattice, &sets, 150.0, KdeDomain::Data)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("kde_domain") && err.contains("two lattice values") && err.contains("lattice"),
        "{err}"
    );
}

#[test]
fn the_pick_up_feature_reads_a_known_density_off_the_lattice() {
    use bottlegym_agents::reproduce::pick_up_features;
    let lattice = bottlegym_agents::paper::lattices(bottlegym_agents::scale::Scale::Full).pick_up;
    let paper = [0.0025, -0.0275, (-7.5f64).to_radians()];
    let sigma = [0.006, 0.008, 8f64.to_radians()];
    let field = |centre: [f64; 3]| -> Vec<SetSummary> {
        (0..lattice.len())
            .map(|i| {
                let p = lattice.point(i);
                let z2: f64 = (0..3).map(|a| ((p[a] - centre[a]) / sigma[a]).powi(2)).sum();
                summary(i, p, 1.0, (-0.5 * z2).exp(), 0.0)
            })
            .collect()
    };
    let at_paper = pick_up_kde(&lattice, &field(paper)).unwrap();
    let f = pick_up_features(&lattice, &at_paper);
    assert!((f.at_paper_optimum - 1.0).abs() < 1e-9, "{f:?}");
    // A grasp field 10 mm deeper in Xpu: the KDE (bandwidth h, the step) smooths the Gaussian
    // of width σ into one of width √(σ² + h²), so the paper's point reads exp(−Δ² / 2(σ² + h²)).
    let deeper = pick_up_kde(&lattice, &field([paper[0], paper[1] - 0.01, paper[2]])).unwrap();
    let g = pick_up_features(&lattice, &deeper);
    let h = lattice.step()[1];
    let want = (-0.01f64.powi(2) / (2.0 * (sigma[1].powi(2) + h * h))).exp();
    assert!((g.at_paper_optimum - want).abs() < 0.02, "{g:?} against {want}");
    // Off the lattice too: halfway between two Xpu nodes the reading is continuous.
    let mid = deeper
        .relative_density_at(&lattice, [paper[0], paper[1] - 0.00125, paper[2]])
        .unwrap();
    let near = deeper
        .relative_density_at(&lattice, [paper[0], paper[1] - 0.0025, paper[2]])
        .unwrap();
    assert!(
        g.at_paper_optimum < mid && mid < near,
        "{} {mid} {near}",
        g.at_paper_optimum
    );
    let other = bottlegym_agents::paper::lattices(bottlegym_agents::scale::Scale::Smoke).pick_up;
    assert!(deeper.relative_density_at(&other, paper).is_err());
}
