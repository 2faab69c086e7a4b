#!/usr/bin/env bash
# Installs what a fresh machine lacks for building, testing and running taskmap. Idempotent.
# - rustfmt and clippy for the pinned toolchain;
# - MuJoCo 3.17.0's shared library from the PyPI wheel `mujoco==3.17.0`, unpacked into
#   .deps/mujoco/lib (ignored by git); .cargo/config.toml points mujoco-rs there and the
#   binaries carry an rpath to it, so nothing needs exporting.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo is not on PATH; install Rust 1.95 (rustup) first" >&2
    exit 1
fi
for component in rustfmt clippy; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^${component}"; then
        rustup component add "$component"
    fi
done

lib=.deps/mujoco/lib
if [ ! -e "$lib/libmujoco.so.3.17.0" ]; then
    echo "setup: fetching MuJoCo 3.17.0 (PyPI wheel)"
    mkdir -p "$lib" .deps/wheel
    python3 -m pip download --quiet --no-deps --only-binary=:all: mujoco==3.17.0 -d .deps/wheel
    python3 - "$lib" <<'PY'
import glob, sys, zipfile
wheel = sorted(glob.glob(".deps/wheel/mujoco-3.17.0-*.whl"))[0]
with zipfile.ZipFile(wheel) as z:
    data = z.read("mujoco/libmujoco.so.3.17.0")
with open(sys.argv[1] + "/libmujoco.so.3.17.0", "wb") as f:
    f.write(data)
PY
    rm -rf .deps/wheel
fi
ln -sf libmujoco.so.3.17.0 "$lib/libmujoco.so"
