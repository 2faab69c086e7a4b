#!/usr/bin/env bash
# Installs what a fresh machine lacks for building and testing taskmap. Idempotent.
# Today that is the pinned Rust toolchain's rustfmt and clippy; the simulator issue adds
# MuJoCo's shared library (PyPI wheel mujoco==3.17.0), EGL/Mesa and ffmpeg here.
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
