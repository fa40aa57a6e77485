//! One episode's outcome as a table for people or as JSON for programs.

use bottlegym_env::Step;
use bottlegym_env::deposit::DepositInfo;
use bottlegym_env::peg_in_hole::PegInHoleInfo;
use bottlegym_env::pick_up::PickUpInfo;
use bottlegym_env::record::{Record, ToRecord};
use bottlegym_env::robot::ArmOutcome;

use crate::task_kind::TaskKind;

/// One JSON object of an episode: the task's name, the step's info record (the same fields, names
/// and units as the Python `info`: `bottlegym_env::record`), then the reward and the episode's end.
pub fn episode_json<I: ToRecord>(task: TaskKind, step: &Step<I>) -> serde_json::Result<String> {
    let mut record = Record::default();
    record.text("task", task.name());
    step.info.write_record(&mut record);
    record
        .float("reward", step.reward)
        .bool("terminated", step.terminated)
        .bool("truncated", step.truncated);
    serde_json::to_string(&record)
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
        ("failure", o.failure.as_str().to_owned()),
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
    render(&rows) + &arm_rows(o.arm.as_ref())
}

fn render(rows: &[(&str, String)]) -> String {
    rows.iter().map(|(k, v)| format!("{k:>22}: {v}\n")).collect()
}

/// The arm's rows, when the episode had one: reach, peak joint speeds, IK residual, link contacts.
fn arm_rows(arm: Option<&ArmOutcome>) -> String {
    let Some(a) = arm else {
        return String::new();
    };
    let reach = match a.unreachable {
        None => "followed the whole path".to_owned(),
        Some(u) => format!(
            "unreachable at {:.3} s ({:.2} mm, {:.2}° off{})",
            u.t_s,
            1e3 * u.residual_m,
            u.residual_rad.to_degrees(),
            u.limiting_joint.map(|l| format!(", {l}")).unwrap_or_default()
        ),
    };
    let speeds: Vec<String> = a
        .peak_joint_speed_rad_s
        .iter()
        .map(|v| format!("{:.0}", v.to_degrees()))
        .collect();
    render(&[
        ("arm", reach),
        ("peak joint speeds", format!("[{}] °/s", speeds.join(", "))),
        (
            "IK residual (max)",
            format!(
                "{:.3} mm, {:.3}°",
                1e3 * a.max_residual_m,
                a.max_residual_rad.to_degrees()
            ),
        ),
        (
            "link contact",
            if a.first_contact.is_empty() {
                "none".to_owned()
            } else {
                a.first_contact.to_owned()
            },
        ),
    ])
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
    render(&rows) + &arm_rows(o.arm.as_ref())
}

/// One JSON object of a deposit: each step's record (as [`episode_json`] writes one step), the
/// deposit's verdict and its return.
pub fn deposit_json(steps: &[Step<DepositInfo>]) -> serde_json::Result<String> {
    let records: Vec<Record> = steps
        .iter()
        .map(|step| {
            let mut record = step.info.to_record();
            record
                .float("reward", step.reward)
                .bool("terminated", step.terminated)
                .bool("truncated", step.truncated);
            record
        })
        .collect();
    let last = steps.last().map(|s| s.info.deposit_success()).unwrap_or(false);
    serde_json::to_string(&serde_json::json!({
        "task": "deposit",
        "steps": records,
        "deposit_success": last,
        "return": steps.iter().map(|s| s.reward).sum::<f64>(),
    }))
}

/// A deposit as the two actions' tables, the carry between them and the verdict.
pub fn deposit_table(steps: &[Step<DepositInfo>]) -> String {
    let mut out = String::new();
    for step in steps {
        match &step.info {
            DepositInfo::PickUp {
                info,
                carry_dropped,
                carried_bottle_in_gripper,
                ..
            } => {
                out += "step 1: Pick-Up\n";
                out += &pick_up_table(&with_info(step, info.clone()));
                let carry = match (carry_dropped, carried_bottle_in_gripper) {
                    (true, _) => "the bottle left the fork".to_owned(),
                    (false, Some(p)) => format!(
                        "neck {:.1} mm from the slot's back, {:.1} mm across",
                        -1e3 * p.translation_m[0],
                        1e3 * p.translation_m[1]
                    ),
                    (false, None) => "nothing to carry".to_owned(),
                };
                out += &render(&[("carry", carry)]);
            }
            DepositInfo::PegInHole { info, .. } => {
                out += "step 2: Peg-in-Hole\n";
                out += &peg_in_hole_table(&with_info(step, info.clone()));
            }
        }
    }
    let success = steps.last().is_some_and(|s| s.info.deposit_success());
    out + &render(&[("deposit success", success.to_string())])
}

/// `step` with the info of its action alone, for that action's table.
fn with_info<I>(step: &Step<DepositInfo>, info: I) -> Step<I> {
    Step {
        observation: step.observation.clone(),
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        info,
    }
}
