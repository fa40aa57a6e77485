//! One episode's outcome as a table for people or as JSON for programs.

use bottlegym_env::Step;
use bottlegym_env::peg_in_hole::PegInHoleInfo;
use bottlegym_env::pick_up::PickUpInfo;
use serde::Serialize;

use crate::task_kind::TaskKind;

/// The JSON document of one Peg-in-Hole episode.
#[derive(Serialize)]
struct EpisodeJson<'a> {
    task: &'static str,
    x_pih_m: f64,
    phi_pih_deg: f64,
    seed: u64,
    success: bool,
    max_force_n: f64,
    max_force_uncapped_n: f64,
    crate_displacement_m: f64,
    crate_rotation_deg: f64,
    diverged: bool,
    stopped: bool,
    bottle_depth_m: f64,
    bottle_lateral_m: f64,
    bottle_tilt_deg: f64,
    reward: f64,
    terminated: bool,
    truncated: bool,
    steps: u32,
    perception: &'a bottlegym_env::peg_in_hole::PegInHolePerception,
}

/// One JSON object with the outcome, the action and the perception of a Peg-in-Hole episode.
pub fn peg_in_hole_json(step: &Step<PegInHoleInfo>) -> serde_json::Result<String> {
    let i = &step.info;
    let o = &i.outcome;
    serde_json::to_string(&EpisodeJson {
        task: TaskKind::PegInHole.name(),
        x_pih_m: i.action[0],
        phi_pih_deg: i.action[1].to_degrees(),
        seed: i.perception.seed,
        success: o.success,
        max_force_n: o.max_force_n,
        max_force_uncapped_n: o.max_force_uncapped_n,
        crate_displacement_m: o.crate_displacement_m,
        crate_rotation_deg: o.crate_rotation_rad.to_degrees(),
        diverged: o.diverged,
        stopped: o.stopped,
        bottle_depth_m: o.bottle_depth_m,
        bottle_lateral_m: o.bottle_lateral_m,
        bottle_tilt_deg: o.bottle_tilt_rad.to_degrees(),
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        steps: o.steps,
        perception: &i.perception,
    })
}

/// A Peg-in-Hole episode as a small aligned table for people.
pub fn peg_in_hole_table(step: &Step<PegInHoleInfo>) -> String {
    let i = &step.info;
    let o = &i.outcome;
    let rows = [
        (
            "action",
            format!("Xpih = {:.4} m, Φpih = {:.1}°", i.action[0], i.action[1].to_degrees()),
        ),
        ("success", o.success.to_string()),
        ("max contact force", format!("{:.2} N", o.max_force_n)),
        (
            "crate displacement",
            format!(
                "{:.2} mm, {:.2}°",
                1e3 * o.crate_displacement_m,
                o.crate_rotation_rad.to_degrees()
            ),
        ),
        ("bottle depth in hole", format!("{:.1} mm", 1e3 * o.bottle_depth_m)),
        (
            "bottle offset / tilt",
            format!(
                "{:.2} mm, {:.2}°",
                1e3 * o.bottle_lateral_m,
                o.bottle_tilt_rad.to_degrees()
            ),
        ),
        ("protective stop", o.stopped.to_string()),
        ("diverged", o.diverged.to_string()),
        ("reward", format!("{}", step.reward)),
        ("physics steps", o.steps.to_string()),
    ];
    render(&rows)
}

fn render(rows: &[(&str, String)]) -> String {
    rows.iter().map(|(k, v)| format!("{k:>22}: {v}\n")).collect()
}

/// The JSON document of one Pick-Up episode.
#[derive(Serialize)]
struct PickUpJson<'a> {
    task: &'static str,
    h_pu_m: f64,
    x_pu_m: f64,
    phi_pu_deg: f64,
    seed: u64,
    success: bool,
    grasp_score: f64,
    failure: &'static str,
    diverged: bool,
    bottle_lift_m: f64,
    max_lift_m: f64,
    bottle_tilt_deg: f64,
    bottle_displacement_m: f64,
    reward: f64,
    terminated: bool,
    truncated: bool,
    steps: u32,
    perception: &'a bottlegym_env::pick_up::PickUpPerception,
}

/// One JSON object with the outcome, the action and the perception of a Pick-Up episode.
pub fn pick_up_json(step: &Step<PickUpInfo>) -> serde_json::Result<String> {
    let i = &step.info;
    let o = &i.outcome;
    serde_json::to_string(&PickUpJson {
        task: TaskKind::PickUp.name(),
        h_pu_m: i.action[0],
        x_pu_m: i.action[1],
        phi_pu_deg: i.action[2].to_degrees(),
        seed: i.perception.seed,
        success: o.success,
        grasp_score: o.grasp_score,
        failure: o.failure.as_str(),
        diverged: o.diverged,
        bottle_lift_m: o.bottle_lift_m,
        max_lift_m: o.max_lift_m,
        bottle_tilt_deg: o.bottle_tilt_rad.to_degrees(),
        bottle_displacement_m: o.bottle_displacement_m,
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        steps: o.steps,
        perception: &i.perception,
    })
}

/// A Pick-Up episode as a small aligned table for people.
pub fn pick_up_table(step: &Step<PickUpInfo>) -> String {
    let i = &step.info;
    let o = &i.outcome;
    let rows = [
        (
            "action",
            format!(
                "Hpu = {:.4} m, Xpu = {:.4} m, Φpu = {:.1}°",
                i.action[0],
                i.action[1],
                i.action[2].to_degrees()
            ),
        ),
        ("success", o.success.to_string()),
        ("grasp score", format!("{:.3}", o.grasp_score)),
        ("failure", o.failure.as_str().to_owned()),
        (
            "bottle lifted",
            format!("{:.1} mm (most {:.1} mm)", 1e3 * o.bottle_lift_m, 1e3 * o.max_lift_m),
        ),
        (
            "bottle tilt / moved",
            format!(
                "{:.1}°, {:.1} mm",
                o.bottle_tilt_rad.to_degrees(),
                1e3 * o.bottle_displacement_m
            ),
        ),
        ("reward", format!("{}", step.reward)),
        ("physics steps", o.steps.to_string()),
    ];
    render(&rows)
}
