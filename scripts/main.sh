#!/usr/bin/env bash
# The main job: the stacking demo. Validates examples/stacking.topology.json against the
# stacking scene, compiles it to grounded relation forms, executes it closed loop in MuJoCo
# and writes out/stacking/{report.json,trace.csv,residuals.png}. Then reproduces the paper's
# E2 tables into out/e2/. Exits non-zero if the run fails or an E2 threshold is missed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh run
# Without the default feature `viewer` (`run --view`): the main job watches nothing live, and the
# viewer's GUI stack is a third of the build. The video needs only the offscreen renderer.
cargo build --release --locked -p taskmap --no-default-features
bin=target/release/taskmap
"$bin" validate examples/stacking.topology.json --scene stacking
echo
"$bin" run examples/stacking.topology.json --scene stacking --seed "${SEED:-0}" --out out/stacking
echo
mkdir -p out/e2
"$bin" e2 invariance --plot out/e2/invariance.png
"$bin" e2 invariance --format json > out/e2/invariance.json
echo
"$bin" e2 composition
"$bin" e2 composition --format json > out/e2/composition.json
echo
echo "wrote out/stacking/ (report.json, trace.csv, residuals.png, run.mp4 unless video is off) and out/e2/"
