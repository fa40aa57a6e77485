"""Turns rows/*.json of run_study.sh into the study's markdown tables (printed)."""

import json
import pathlib

ROWS = {
    "v0": "v0: compliant 6-axis joint grasp, no stop, judged after a 0.1 s hold",
    "fork_free": "H1 fork, bottle hanging by its bead, no squeeze",
    "fork_squeeze": "H2 H1 + squeeze 30 N/pad",
    "fork_squeeze_stop": "H3 H2 + 150 N protective stop",
    "fork_squeeze_end": "H4 H2 + judged at the end of the insertion",
    "fork_squeeze_stop_end": "H5 H3 + H4",
    "paper": "H6 = `paper`: H5 + hole error on the crate frame",
    "robot_rigid_arm": "`robot` before H11: H2 + crate frame + release by tilting, gripper rigid on the arm",
    "robot": "H11 = `robot`: + the arm's compliance (1e5 N/m, 8e3 N m/rad, 1 kg hand)",
    "robot_soft_arm": "H11 soft: the arm 10x softer (1e4 N/m, 800 N m/rad)",
    "robot_stiff_arm": "H11 control: the arm 100x stiffer (1e7 N/m, 8e5 N m/rad)",
    "paper_cap": "H7 `paper` with 150 N as a cap, no stop",
    "paper_wall_cell": "H8 `paper`, target cell beside the outer wall",
    "paper_heel_2mm": "H9 `paper`, heel radius 2 mm",
    "paper_glass_03": "H10 `paper`, glass friction 0.3",
    "paper_substeps8": "`paper`, 8 substeps (1,920 Hz)",
    "paper_substeps16": "`paper`, 16 substeps (3,840 Hz)",
}

here = pathlib.Path(__file__).parent / "rows"


def load(name):
    return json.loads((here / f"{name}.json").read_text())


def fmt_opt(d):
    o = d["peg_in_hole"]["optimum"]
    return f"[{o['x_pih_m'] * 1000:+.1f} mm, {o['phi_pih_deg']:+.1f}°]"


print("| row | optimum | other peaks (height) | valley to the peak nearest [-10 mm, -30°] | map mean | box centre | robot sets [3.5, 5] / [-10, -30] / [-2.5, -15] / [5, 25]: success (mean peak force) |")
print("|---|---|---|---|---|---|---|")
for name, label in ROWS.items():
    p = here / f"{name}.json"
    if not p.exists():
        continue
    d = load(name)
    pih = d["peg_in_hole"]
    peaks = ", ".join(
        f"[{q['x_pih_m'] * 1000:+.1f}, {q['phi_pih_deg']:+.0f}°] ({q['relative_height']:.2f})" for q in pih["peaks"][:3]
    ) or "none"
    valley = "-" if pih["valley"] is None else f"{pih['valley']:.2f}"
    robot = " / ".join(f"{r['success']:.2f} ({r['mean_max_force_n']:.0f} N)" for r in d["robot_sets"])
    print(
        f"| {label} | {fmt_opt(d)} | {peaks} | {valley} | {d['mean_success_over_map']:.2f} | "
        f"{d['success_at_centre']:.2f} | {robot} |"
    )
print()
print("| preset | optimum, seeds 0-4 | spread (max - min) |")
print("|---|---|---|")
for preset in ("paper", "robot"):
    names = [preset] + [f"{preset}_seed{s}" for s in range(1, 5)]
    opts = [load(n)["peg_in_hole"]["optimum"] for n in names if (here / f"{n}.json").exists()]
    xs = [o["x_pih_m"] * 1000 for o in opts]
    ps = [o["phi_pih_deg"] for o in opts]
    listing = ", ".join(f"[{x:+.1f}, {p:+.1f}°]" for x, p in zip(xs, ps))
    print(f"| {preset} | {listing} | {max(xs) - min(xs):.1f} mm, {max(ps) - min(ps):.1f}° |")
