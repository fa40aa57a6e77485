#!/usr/bin/env bash
# Runs every row of the fidelity study (README.md beside this file): the full Peg-in-Hole map
# (13 x 46 sets x 5 repetitions, seed 0) of each hypothesis, then the seed spread of the two
# presets, and writes rows/*.json and table.md. About 20 minutes on the 2-core machine.
set -euo pipefail
cd "$(dirname "$0")"
root=../../..
cargo build --release -q --manifest-path "$root/Cargo.toml" -p bottlegym-benchmarks --bin fidelity_map
map="$root/target/release/fidelity_map"
mkdir -p rows
row() { # name preset [config]
    local name=$1 preset=$2 config=${3:-}
    echo "== $name"
    "$map" --preset "$preset" ${config:+--config configs/$config} --csv "rows/$name.csv" > "rows/$name.json"
}
row v0 v0
row fork_free v0 fork_free.toml
row fork_squeeze v0 fork_squeeze.toml
row fork_squeeze_stop v0 fork_squeeze_stop.toml
row fork_squeeze_end v0 fork_squeeze_end.toml
row fork_squeeze_stop_end v0 fork_squeeze_stop_end.toml
row paper paper
row robot robot
row robot_rigid_arm robot robot_rigid_arm.toml
row robot_soft_arm robot robot_soft_arm.toml
row robot_stiff_arm robot robot_stiff_arm.toml
row paper_cap paper paper_cap.toml
row paper_wall_cell paper paper_wall_cell.toml
row paper_heel_2mm paper paper_heel_2mm.toml
row paper_glass_03 paper paper_glass_03.toml
row paper_substeps8 paper paper_substeps8.toml
row paper_substeps16 paper paper_substeps16.toml
echo "== paper_reps20"
"$map" --preset paper --reps 20 --robot-episodes 0 --csv rows/paper_reps20.csv > rows/paper_reps20.json
for preset in paper robot; do
    for seed in 1 2 3 4; do
        echo "== $preset seed $seed"
        "$map" --preset "$preset" --seed "$seed" --robot-episodes 0 > "rows/${preset}_seed$seed.json"
    done
done
python3 summarize.py > table.md
cat table.md
