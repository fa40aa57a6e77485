//! The reproduction's `report.md`: the report's figures and findings as markdown (the report's
//! data is `report.json`, [`crate::report`]).

use super::Report;

/// The targets' table and the finding they add up to.
fn targets_markdown(r: &Report) -> String {
    let mut s = format!(
        "\n## Targets of the `{}` preset\n\n| target | this run | met |\n|---|---|---|\n",
        r.preset
    );
    for t in &r.targets {
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            t.target,
            t.found,
            if t.met { "yes" } else { "no" }
        ));
    }
    let met = r.targets.iter().filter(|t| t.met).count();
    s.push_str(&if met == r.targets.len() {
        format!("\n**Finding:** all {met} targets are met.\n")
    } else {
        format!(
            "\n**Finding:** {met} of {} targets are met by this scene. The others are findings, not tuned away: \
             the fidelity study (`benchmarks/results/fidelity/README.md`) lists each hypothesis tried, its physical \
             or textual reason and what it did to the maps, and the identification \
             (`benchmarks/results/identification/README.md`) what no declared unknown of the scene can reach.\n",
            r.targets.len()
        )
    });
    s
}

pub(super) fn markdown(r: &Report) -> String {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let pu = &r.pick_up;
    let pih = &r.peg_in_hole;
    let mut s = String::new();
    s.push_str("# bottlegym reproduction of Thulesen & Krüger\n\n");
    s.push_str(&format!(
        "Scale `{:?}`, preset `{}`, seed {}, {} threads, {} episodes in {:.1} s.\n\n",
        r.scale, r.preset, r.seed, r.threads, r.episodes, r.wall_time_s
    ));
    s.push_str("## Optima\n\n| | ours | paper | within one lattice step |\n|---|---|---|---|\n");
    s.push_str(&format!(
        "| Pick-Up [Xpu, Hpu, Φpu] | [{:.4} m, {:.4} m, {:.1}°] | [{:.4} m, {:.4} m, {:.1}°] | {} / {} / {} |\n",
        pu.optimum.x_pu_m,
        pu.optimum.h_pu_m,
        pu.optimum.phi_pu_deg,
        pu.paper_optimum.x_pu_m,
        pu.paper_optimum.h_pu_m,
        pu.paper_optimum.phi_pu_deg,
        yes(pu.within_one_step[0]),
        yes(pu.within_one_step[1]),
        yes(pu.within_one_step[2])
    ));
    s.push_str(&format!(
        "| Peg-in-Hole [Xpih, Φpih] | [{:.4} m, {:.1}°] | [{:.4} m, {:.1}°] | {} / {} |\n",
        pih.optimum.x_pih_m,
        pih.optimum.phi_pih_deg,
        pih.paper_optimum.x_pih_m,
        pih.paper_optimum.phi_pih_deg,
        yes(pih.within_one_step[0]),
        yes(pih.within_one_step[1])
    ));
    let peaks: Vec<String> = pih
        .peaks
        .iter()
        .map(|p| {
            format!(
                "[{:.4} m, {:.1}°] ({:.0} %)",
                p.x_pih_m,
                p.phi_pih_deg,
                100.0 * p.relative_height
            )
        })
        .collect();
    s.push_str(&format!(
        "\nPeg-in-Hole secondary peaks (height relative to the optimum): {}. The paper's second peak: [-0.01 m, -30°]; {}.\n",
        if peaks.is_empty() { "none".to_owned() } else { peaks.join(", ") },
        match (pih.second_peak, pih.valley) {
            (Some(p), Some(v)) => format!(
                "the nearest peak here, [{:.4} m, {:.1}°], is {} 5 mm and 5° of it, and the product falls to {:.0} % of the lower of it and the optimum between them",
                p.x_pih_m,
                p.phi_pih_deg,
                if pih.second_peak_near_paper { "within" } else { "not within" },
                100.0 * v
            ),
            _ => "there is no second peak here".to_owned(),
        }
    ));
    let f = &pih.features;
    s.push_str(&format!(
        "\nPeg-in-Hole's diffusion KDE on the `{}` domain. The product surface at the paper's optimum is {:.0} % of its maximum, at the paper's second peak {:.0} % ({:.0} % of the largest within 5 mm and 10° of it); between the two it falls to {:.0} % of the lower.\n",
        pih.kde_domain,
        100.0 * f.at_paper_optimum,
        100.0 * f.at_paper_second_peak,
        100.0 * f.second_peak_prominence,
        100.0 * f.valley_between_paper_sets
    ));
    s.push_str(&format!(
        "\nPick-Up sweep at the optimum: success {:.0} %, mean grasp score {:.2}. Failure causes over the sweep ({}): {:?}. The density at the paper's optimum is {:.0} % of its maximum.\n",
        100.0 * pu.sweep_success_at_optimum,
        pu.sweep_grasp_score_at_optimum,
        bottlegym_env::FailureCause::ALL.map(|c| c.as_str()).join(", "),
        pu.causes,
        100.0 * pu.features.at_paper_optimum
    ));
    s.push_str(&targets_markdown(r));
    for w in &pih.warnings {
        s.push_str(&format!("\n**Warning:** {w}\n"));
    }
    s.push_str("\n## The parameter sets tried on the robot\n\n| task | parameters | paper | real success | simulated success | episodes | mean force [N] / grasp score |\n|---|---|---|---|---|---|---|\n");
    for set in &r.real_robot_sets {
        s.push_str(&format!(
            "| {} | `{}` | {} | {} | {:.0} % | {} | {:.2} |\n",
            set.task,
            set.params,
            set.paper,
            set.paper_real_success
                .map_or("—".to_owned(), |v| format!("{:.0} %", 100.0 * v)),
            100.0 * set.simulated_success,
            set.episodes,
            set.mean_force_n_or_grasp_score
        ));
    }
    if let Some(d) = &r.deposit {
        s.push_str(&format!("\n## The whole deposit at both optima\n\n{}\n", d.summary()));
    }
    s.push_str("\n## Figures\n\n");
    for f in &r.figures {
        s.push_str(&format!("![{f}]({f})\n\n"));
    }
    s
}
