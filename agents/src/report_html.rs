//! `report.html`: the reproduction as one self-contained page (figures and clips embedded as
//! data URIs, no script, no external file), laid out for a laptop screen.

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;

use crate::clips::Clip;
use crate::paper::PAPER_FIGURE_CAPTIONS;
use crate::run_report::Report;

/// Our figure of each of the paper's Figs. 8-11, with the title we give it.
const FIGURES: [(u8, &str, &str); 4] = [
    (8, "fig08_pick_up_success.png", "Pick-Up success rate before KDE"),
    (
        9,
        "fig09_peg_in_hole_maps.png",
        "Peg-in-Hole success rate and mean peak force before KDE",
    ),
    (
        10,
        "fig10_pick_up_kde.png",
        "Pick-Up KDE of success × grasp score, normalised",
    ),
    (
        11,
        "fig11_peg_in_hole_kde.png",
        "Peg-in-Hole KDEs of success and force score, and their product",
    ),
];

const STYLE: &str = "\
body{font:15px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;margin:0;color:#1d2329;background:#f6f7f9}\
main{max-width:1240px;margin:0 auto;padding:18px 24px 48px}\
h1{font-size:24px;margin:8px 0 4px}h2{font-size:19px;margin:28px 0 10px;border-bottom:1px solid #d5d9de;padding-bottom:4px}\
.meta{color:#56606b;margin:0 0 8px}\
table{border-collapse:collapse;background:#fff;width:100%;font-size:14px}\
th,td{border:1px solid #d5d9de;padding:5px 8px;text-align:left;vertical-align:top}th{background:#eef1f4}\
.yes{color:#176d2c;font-weight:600}.no{color:#a12020;font-weight:600}\
.figs{display:grid;grid-template-columns:repeat(auto-fit,minmax(520px,1fr));gap:16px}\
figure{margin:0;background:#fff;border:1px solid #d5d9de;padding:10px}\
figure img{width:100%;height:auto;display:block}\
figcaption{font-size:13px;margin-top:8px}.paper{color:#56606b;font-style:italic}\
td.clip img{width:192px;height:192px;display:block}\
code{font-size:13px}";

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "<span class=yes>yes</span>"
    } else {
        "<span class=no>no</span>"
    }
}

/// The page of `report`, whose figures are in `out`; `clips` are the robot sets' episodes, in
/// the order of `report.real_robot_sets`; `arguments` are the run's options as typed.
pub fn page(report: &Report, out: &Path, clips: &[Clip], arguments: &[(&str, String)]) -> std::io::Result<String> {
    let r = report;
    let mut s = String::new();
    let w = &mut s;
    // Writing to a String cannot fail.
    let _ = write!(
        w,
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>\
         <meta name=viewport content=\"width=device-width,initial-scale=1\">\
         <title>bottlegym reproduction: {:?} scale, {} preset</title><style>{STYLE}</style></head><body><main>\
         <h1>bottlegym reproduction of Thulesen &amp; Krüger, <i>Simulation based behavior for a welfare robot</i></h1>\
         <p class=meta>Scale <code>{:?}</code>, preset <code>{}</code>, seed {}, {} threads: {} episodes in {:.1} s.</p>",
        r.scale, r.preset, r.scale, r.preset, r.seed, r.threads, r.episodes, r.wall_time_s
    );

    let pu = &r.pick_up;
    let pih = &r.peg_in_hole;
    let _ = write!(
        w,
        "<h2>Optima</h2><table><tr><th>action</th><th>this run</th><th>paper</th><th>within one lattice step</th></tr>\
         <tr><td>Pick-Up [Xpu, Hpu, Φpu]</td><td>[{:.1} mm, {:.1} mm, {:.1}°]</td><td>[{:.1} mm, {:.1} mm, {:.1}°]</td><td>{} / {} / {}</td></tr>\
         <tr><td>Peg-in-Hole [Xpih, Φpih]</td><td>[{:.1} mm, {:.1}°]</td><td>[{:.1} mm, {:.1}°]</td><td>{} / {}</td></tr></table>",
        1e3 * pu.optimum.x_pu_m,
        1e3 * pu.optimum.h_pu_m,
        pu.optimum.phi_pu_deg,
        1e3 * pu.paper_optimum.x_pu_m,
        1e3 * pu.paper_optimum.h_pu_m,
        pu.paper_optimum.phi_pu_deg,
        yes_no(pu.within_one_step[0]),
        yes_no(pu.within_one_step[1]),
        yes_no(pu.within_one_step[2]),
        1e3 * pih.optimum.x_pih_m,
        pih.optimum.phi_pih_deg,
        1e3 * pih.paper_optimum.x_pih_m,
        pih.paper_optimum.phi_pih_deg,
        yes_no(pih.within_one_step[0]),
        yes_no(pih.within_one_step[1]),
    );

    let _ = write!(
        w,
        "<h2>Fidelity targets of the <code>{}</code> preset</h2><table><tr><th>target</th><th>this run</th><th>met</th></tr>",
        r.preset
    );
    for t in &r.targets {
        let _ = write!(
            w,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&t.target),
            escape(&t.found),
            yes_no(t.met)
        );
    }
    let _ = write!(w, "</table>");

    let _ = write!(w, "<h2>Figures 8-11, redrawn</h2><div class=figs>");
    for (number, file, title) in FIGURES {
        let png = std::fs::read(out.join(file))?;
        let caption = PAPER_FIGURE_CAPTIONS
            .iter()
            .find(|(n, _)| *n == number)
            .map_or("", |(_, c)| c);
        let _ = write!(
            w,
            "<figure><img src=\"{}\" alt=\"Fig. {number}: {}\"><figcaption><b>Fig. {number} here:</b> {}. \
             <span class=paper>The paper's Fig. {number}: {}</span></figcaption></figure>",
            data_uri("image/png", &png),
            escape(title),
            escape(title),
            escape(caption)
        );
    }
    let _ = write!(w, "</div>");

    let _ = write!(
        w,
        "<h2>The parameter sets tried on the robot</h2><table><tr><th>task</th><th>parameters</th><th>paper</th>\
         <th>real success</th><th>simulated success</th><th>episodes</th><th>mean force [N] / grasp score</th>\
         <th>its first episode</th></tr>"
    );
    for (i, set) in r.real_robot_sets.iter().enumerate() {
        let clip = clips.get(i).map_or_else(
            || "—".to_owned(),
            |c| {
                format!(
                    "<img src=\"{}\" alt=\"an episode of {} at {}\"><br>{} ({:.1} s simulated, {} frames)",
                    data_uri("image/gif", &c.gif),
                    set.task,
                    escape(&set.params.to_string()),
                    if c.success { "success" } else { "failure" },
                    c.duration_s,
                    c.frames
                )
            },
        );
        let _ = write!(
            w,
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:.0} %</td><td>{}</td><td>{:.2}</td><td class=clip>{clip}</td></tr>",
            set.task,
            escape(&set.params.to_string()),
            escape(set.paper),
            set.paper_real_success
                .map_or("—".to_owned(), |v| format!("{:.0} %", 100.0 * v)),
            100.0 * set.simulated_success,
            set.episodes,
            set.mean_force_n_or_grasp_score
        );
    }
    let _ = write!(w, "</table>");
    if let Some(d) = &r.deposit {
        let _ = write!(
            w,
            "<h2>The whole deposit at both optima</h2><p>{}</p>",
            escape(&d.summary())
        );
    }

    let _ = write!(w, "<h2>The run</h2><table><tr><th>argument</th><th>value</th></tr>");
    for (name, value) in arguments {
        let _ = write!(
            w,
            "<tr><td><code>{name}</code></td><td><code>{}</code></td></tr>",
            escape(value)
        );
    }
    let _ = write!(w, "</table><p></p><table><tr><th>phase</th><th>wall time [s]</th></tr>");
    for t in &r.timings {
        let _ = write!(w, "<tr><td>{}</td><td>{:.2}</td></tr>", t.phase, t.seconds);
    }
    let _ = writeln!(
        w,
        "</table><p class=meta>Clips: the first counted episode of each set (the same seed, so the same outcome), \
         the side camera, 15 frames per simulated second; the yellow line and bar are the contact force on the bottle.</p>\
         </main></body></html>"
    );
    Ok(s)
}
