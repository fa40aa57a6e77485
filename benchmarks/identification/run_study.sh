#!/usr/bin/env bash
# The whole identification study of issue #30, in order; every map is a row of
# benchmarks/results/identification/evaluations.csv, and a rerun skips the rows it has. About
# 50 minutes on the 2-core machine from nothing (the step study another 6), the second step and
# Pick-Up another 45, the third step another 15.
set -euo pipefail
cd "$(dirname "$0")"
id() { python3 identify.py "$@"; }
bash step_study.sh && id step
# The first step's twelve unknowns (the second step's are fitted below).
id screen --trajectories 6 --unknowns stroke_m,end_depth_m,min_depth_m,max_lateral_m,max_tilt_deg,clearance_m,\
heel_radius_m,hole_error_frame,noise_axes,squeeze_n,stop,glass_friction
# The screen nests the stroke inside `end_depth_m`; with the end depth left as the stroke
# (the paper preset's), the stroke gets its own elementary effects.
id screen --trajectories 4 --seed 1 --unknowns stroke_m,min_depth_m,clearance_m,heel_radius_m,squeeze_n \
    --out ../results/identification/screen_stroke.md
# Recovery first: a synthetic paper at a known clearance and heel radius.
id recover --unknowns clearance_m,heel_radius_m --truth clearance_m=0.0015 heel_radius_m=0.0035 --budget 20 \
    | tee ../results/identification/recover.json
# The fit of the continuous unknowns the screen ranked first, for each reading of the choices
# it ranked first (the noise's axes, the hole error's frame, the end of the second motion).
for fixed in "noise_axes=paper hole_error_frame=crate end_depth_m=0.045" \
             "noise_axes=paper hole_error_frame=hole end_depth_m=0.045" \
             "noise_axes=isotropic hole_error_frame=hole end_depth_m=0.045"; do
    label=$(echo "$fixed" | tr ' =' '__')
    # shellcheck disable=SC2086
    id fit --unknowns clearance_m,heel_radius_m,min_depth_m,squeeze_n --budget 30 --fixed $fixed \
        | tee "../results/identification/fit_$label.json"
done
# The held-out checks: today's preset and each fit's θ (the values are the fit_*.json's "best").
id validate --label paper
id validate --label fit_crate --theta noise_axes=paper hole_error_frame=crate end_depth_m=0.045 \
    clearance_m=0.00206876426955143 heel_radius_m=0.008 min_depth_m=0.03 squeeze_n=49.1188331660495
id validate --label fit_hole --theta noise_axes=paper hole_error_frame=hole end_depth_m=0.045 \
    clearance_m=0.0034009190512843484 heel_radius_m=0.005832228954270425 min_depth_m=0.03 squeeze_n=60
id validate --label fit_hole_isotropic --theta noise_axes=isotropic hole_error_frame=hole end_depth_m=0.045 \
    clearance_m=0.004 heel_radius_m=0.007429455375630004 min_depth_m=0.005 squeeze_n=32.322001088544845
id validations
id plot
# The second step: where Xpih is measured from, and the fork's side (README section 7).
id fit --unknowns hole_plane_m --budget 10 | tee ../results/identification/fit_hole_plane.json
id fit --unknowns hole_plane_m,clearance_m,heel_radius_m --budget 20 \
    --fixed noise_axes=paper hole_error_frame=crate end_depth_m=0.045 | tee ../results/identification/fit_hole_plane_crate.json
id fit --unknowns hole_plane_m --budget 10 --fixed fork_side=+x | tee ../results/identification/fit_hole_plane_mirrored.json
id fit --unknowns hole_plane_m --budget 6 --fixed grasp_model=joint | tee ../results/identification/fit_hole_plane_joint.json
# The third step: any side of the fork, and the hole error's lever (README section 10).
id fit --unknowns fork_yaw_deg --budget 8 | tee ../results/identification/fit_fork_yaw.json
id fit --unknowns hole_error_lever_m --budget 8 | tee ../results/identification/fit_lever.json
id fit --unknowns hole_plane_m,fork_yaw_deg --budget 14 | tee ../results/identification/fit_hole_plane_fork_yaw.json
id fit --unknowns hole_plane_m,hole_error_lever_m --budget 14 | tee ../results/identification/fit_hole_plane_lever.json
id validate --label fit_fork_yaw --theta fork_yaw_deg=28.95183660661572
id validate --label fork_y_plane --theta fork_yaw_deg=106.4961 hole_plane_m=-0.0075
id validate --label fit_lever --theta hole_error_lever_m=0.014853956457227467
id validations
id plot
# Pick-Up (README section 8): the quick lattice for the screen, the recovery and the fits, the
# paper's lattice at 2 repetitions for the held-out checks.
pu() { id "$1" --task pick_up "${@:2}"; }
pu noise --scale quick --reps 10 --seeds 3
pu noise --scale quick --reps 3 --seeds 3 | tee ../results/identification/noise_pick_up_quick.txt
pu screen --scale quick --reps 3 --trajectories 5
pu recover --scale quick --reps 3 --unknowns approach_m --truth approach_m=0.06 --budget 12 \
    | tee ../results/identification/recover_pick_up.json
pu fit --scale quick --reps 3 --unknowns approach_m --budget 12 | tee ../results/identification/fit_pick_up_approach.json
pu fit --scale quick --reps 3 --unknowns approach_m,grasp_length_m --budget 16 \
    | tee ../results/identification/fit_pick_up_approach_length.json
pu validate --reps 2 --seeds 3 --label paper
pu validate --reps 2 --seeds 3 --label fit_approach --theta approach_m=0.04301909571486185
pu validate --reps 2 --seeds 3 --label fit_approach_length --theta approach_m=0.044474504347649386 \
    grasp_length_m=0.04569874104039586
