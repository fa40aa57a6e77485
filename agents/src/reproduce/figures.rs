//! The reproduction's figures: the paper's Figs. 8-11 laid out from the sweeps and the KDEs.

use std::path::Path;

use super::ReproduceError;
use crate::figures::{Heatmap, Mark, draw_panels};
use crate::kde_agent::{PegInHoleKde, PickUpKde};
use crate::lattice::Lattice;
use crate::paper::PAPER_PU_FIGURE_XS_M;
use crate::set_summary::SetSummary;

/// Values of one lattice slice at fixed axis-1 (Xpu) index, laid out `[ih * n_phi + iphi]`.
fn pick_up_slice(lattice: &Lattice, values: &[f64], ix: usize) -> Vec<f64> {
    let [nh, _, nphi] = [lattice.shape()[0], lattice.shape()[1], lattice.shape()[2]];
    let mut out = Vec::with_capacity(nh * nphi);
    for ih in 0..nh {
        for ip in 0..nphi {
            out.push(values[lattice.flat_index(&[ih, ix, ip]).expect("in range")]);
        }
    }
    out
}

pub(super) fn draw_figures(
    out: &Path,
    pu_lattice: &Lattice,
    pu_sweep: &[SetSummary],
    pu_kde: &PickUpKde,
    pih_lattice: &Lattice,
    pih_sweep: &[SetSummary],
    pih_kde: &PegInHoleKde,
) -> Result<Vec<String>, ReproduceError> {
    let mut written = Vec::new();
    let hs_mm: Vec<f64> = pu_lattice.axis(0).iter().map(|h| 1e3 * h).collect();
    let phis_deg: Vec<f64> = pu_lattice.axis(2).iter().map(|p| p.to_degrees()).collect();
    let xs = pu_lattice.axis(1);
    let slices: Vec<usize> = PAPER_PU_FIGURE_XS_M
        .iter()
        .map(|target| {
            (0..xs.len())
                .min_by(|&a, &b| (xs[a] - target).abs().total_cmp(&(xs[b] - target).abs()))
                .unwrap_or(0)
        })
        .collect();
    let success: Vec<f64> = pu_sweep.iter().map(|s| s.success_rate).collect();
    let max_density = pu_kde
        .density
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let density: Vec<f64> = pu_kde.density.iter().map(|d| d / max_density).collect();
    let titles: Vec<String> = slices.iter().map(|&i| format!("Xpu = {:.4} m", xs[i])).collect();
    let opt = pu_kde.optimum;
    let marks: Vec<Vec<Mark>> = slices
        .iter()
        .map(|&i| {
            if (xs[i] - opt[1]).abs() < 1e-12 {
                vec![Mark {
                    x: 1e3 * opt[0],
                    y: opt[2].to_degrees(),
                    label: "optimum",
                }]
            } else {
                Vec::new()
            }
        })
        .collect();
    for (name, values, label, file) in [
        (
            "Pick-Up success rate before KDE (Fig. 8)",
            &success,
            "success rate",
            "fig08_pick_up_success.png",
        ),
        (
            "Pick-Up KDE of S·G, normalised (Fig. 10)",
            &density,
            "density / max",
            "fig10_pick_up_kde.png",
        ),
    ] {
        let data: Vec<Vec<f64>> = slices.iter().map(|&i| pick_up_slice(pu_lattice, values, i)).collect();
        let panels: Vec<Heatmap> = slices
            .iter()
            .enumerate()
            .map(|(k, _)| Heatmap {
                title: &titles[k],
                x_label: "Hpu [mm]",
                y_label: "Φpu [°]",
                xs: &hs_mm,
                ys: &phis_deg,
                values: &data[k],
                value_label: label,
                range: Some((0.0, 1.0)),
                marks: &marks[k],
            })
            .collect();
        draw_panels(&out.join(file), name, &panels, 2)?;
        written.push(file.to_owned());
    }

    let xs_mm: Vec<f64> = pih_lattice.axis(0).iter().map(|x| 1e3 * x).collect();
    let pih_phis: Vec<f64> = pih_lattice.axis(1).iter().map(|p| p.to_degrees()).collect();
    let s_map: Vec<f64> = pih_sweep.iter().map(|s| s.success_rate).collect();
    let f_map: Vec<f64> = pih_sweep.iter().map(|s| s.mean_max_force_n).collect();
    let mesh_x: Vec<f64> = pih_kde.success.x_mesh.iter().map(|x| 1e3 * x).collect();
    let mesh_y: Vec<f64> = pih_kde.success.y_mesh.iter().map(|p| p.to_degrees()).collect();
    let norm = |v: &[f64]| {
        let m = v.iter().cloned().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        v.iter().map(|d| d / m).collect::<Vec<f64>>()
    };
    let (ks, kf, kp) = (
        norm(&pih_kde.success.density),
        norm(&pih_kde.force.density),
        norm(&pih_kde.product),
    );
    const PEAK_LABELS: [&str; 3] = ["peak 2", "peak 3", "peak 4"];
    let mut peak_marks = vec![Mark {
        x: 1e3 * pih_kde.optimum.x_pih_m,
        y: pih_kde.optimum.phi_pih_rad.to_degrees(),
        label: "optimum",
    }];
    peak_marks.extend(pih_kde.peaks.iter().zip(PEAK_LABELS).map(|(p, label)| Mark {
        x: 1e3 * p.x_pih_m,
        y: p.phi_pih_rad.to_degrees(),
        label,
    }));
    let panel = |title, xs, ys, values, label, range, marks| Heatmap {
        title,
        x_label: "Xpih [mm]",
        y_label: "Φpih [°]",
        xs,
        ys,
        values,
        value_label: label,
        range,
        marks,
    };
    let none: &[Mark] = &[];
    let maps = [
        panel(
            "success rate (Fig. 9a)",
            &xs_mm[..],
            &pih_phis[..],
            &s_map[..],
            "success rate",
            Some((0.0, 1.0)),
            none,
        ),
        panel(
            "mean peak force (Fig. 9b)",
            &xs_mm,
            &pih_phis,
            &f_map,
            "force [N]",
            Some((0.0, 150.0)),
            none,
        ),
    ];
    let kdes = [
        panel(
            "success KDE (Fig. 11a)",
            &mesh_x[..],
            &mesh_y[..],
            &ks[..],
            "density / max",
            Some((0.0, 1.0)),
            none,
        ),
        panel(
            "force-score KDE (Fig. 11b)",
            &mesh_x,
            &mesh_y,
            &kf,
            "density / max",
            Some((0.0, 1.0)),
            none,
        ),
        panel(
            "product (Fig. 11c)",
            &mesh_x,
            &mesh_y,
            &kp,
            "product / max",
            Some((0.0, 1.0)),
            &peak_marks,
        ),
    ];
    for (file, name, panels, columns) in [
        (
            "fig09_peg_in_hole_maps.png",
            "Peg-in-Hole before KDE (Fig. 9)",
            &maps[..],
            2,
        ),
        (
            "fig11_peg_in_hole_kde.png",
            "Peg-in-Hole after KDE (Fig. 11)",
            &kdes[..],
            3,
        ),
    ] {
        draw_panels(&out.join(file), name, panels, columns)?;
        written.push(file.to_owned());
    }
    Ok(written)
}
