#!/usr/bin/env bash
# The main job. Until the MuJoCo simulator lands this is the relation compiler's proof:
# build (every .rel form is compiled and proven by the macro), then reproduce the paper's
# E2 tables. Results go to out/e2/ as JSON; the tables are printed. Exits non-zero when a
# threshold is missed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release --locked -p sim --bin taskmap
bin=target/release/taskmap
mkdir -p out/e2
"$bin" forms list
echo
"$bin" e2 invariance
"$bin" e2 invariance --format json > out/e2/invariance.json
echo
"$bin" e2 composition
"$bin" e2 composition --format json > out/e2/composition.json
echo
echo "wrote out/e2/invariance.json and out/e2/composition.json"
