#!/usr/bin/env bash
# Step 0 of the identification (issue #30): the Peg-in-Hole map of the `paper` preset at steps
# from 120 Hz x 2 substeps to 240 Hz x 16, three seeds each, so that the step is fixed (and its
# cost per map known) before anything is fitted. Writes
# benchmarks/results/identification/step/<rate>x<substeps>_seed<S>.json (fidelity_map's JSON);
# `python benchmarks/identification/identify.py step` tabulates them. About 6 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q -p bottlegym-benchmarks --bin fidelity_map
out=benchmarks/results/identification/step
mkdir -p "$out"
for setting in 240:1 240:2 240:3 240:4 240:8 240:16 120:2 120:4 120:8; do
    rate=${setting%:*}
    substeps=${setting#*:}
    config=$(mktemp)
    printf '[scene.physics]\ndt_s = %s\nsubsteps = %s\n' "$(python3 -c "print(1 / $rate)")" "$substeps" > "$config"
    for seed in 0 1 2; do
        name="${rate}x${substeps}_seed${seed}"
        echo "== $name"
        target/release/fidelity_map --preset paper --config "$config" --seed "$seed" \
            --robot-episodes 200 > "$out/$name.json"
    done
    rm -f "$config"
done
