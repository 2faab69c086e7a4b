#!/usr/bin/env bash
# All tests: formatting, clippy with warnings as errors, every crate's unit, integration,
# snapshot (insta), compile-fail (trybuild), property (proptest) and doc tests, and the docs
# built with warnings as errors. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh run lint
# What only the tests drive (apt, pip, npm: the network's time more than the CPU's) installs
# while clippy compiles; the tests wait for it.
drive_log=$(mktemp)
bash scripts/setup.sh drive >"$drive_log" 2>&1 &
drive=$!
cargo fmt --all --check
cargo clippy --locked --workspace --all-targets -- -D warnings
# Without default features: sim without the live viewer (as scripts/main.sh builds the
# binary; sim is the only code that differs, and checking the whole binary again took 46 s),
# and E2 and the form/step benchmarks, which build without MuJoCo.
cargo clippy --locked -p sim -p experiments --no-default-features -- -D warnings
if ! wait "$drive"; then
    cat "$drive_log" >&2
    rm -f "$drive_log"
    echo "setup drive failed" >&2
    exit 1
fi
cat "$drive_log"
rm -f "$drive_log"
# CI=true makes insta fail on a changed snapshot instead of writing a new one.
CI=true cargo test --locked --workspace
RUSTDOCFLAGS="-D warnings" cargo doc --locked --workspace --no-deps
echo "all tests passed"
