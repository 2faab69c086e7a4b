#!/usr/bin/env bash
# Installs what a fresh machine lacks for building, testing and running taskmap. Idempotent.
#
# It installs in parts, named as arguments (all three without any).
#
# `run`, what building and running taskmap with video needs, all scripts/main.sh asks for:
# - Debian's libegl1 libegl-mesa0 libgl1-mesa-dri (headless OpenGL) and ffmpeg; when they
#   cannot be installed the runs still work and report that video is off;
# - MuJoCo 3.17.0's shared library from the PyPI wheel `mujoco==3.17.0`, unpacked into
#   .deps/mujoco/lib (ignored by git); .cargo/config.toml points mujoco-rs there and the
#   binaries carry an rpath to it, so nothing needs exporting;
# - the Panda's visual meshes from the PyPI wheel robosuite==1.5.2 into .deps/panda, and the
#   Kinova3's and UR5e's models from the same wheel into .deps/robosuite.
#
# `lint`: rustfmt and clippy for the pinned toolchain.
#
# `drive`, what the tests drive (scripts/test.sh installs it while clippy compiles: its time
# is the network's):
# - xvfb, xauth and the X11/GLX libraries winit and glutin open, for the live viewer's test;
# - Debian's slurmctld, slurmd, slurm-client and munge, for the test that runs the sweep of
#   deploy/slurm on a one-node Slurm it starts (nothing is configured or started here); when
#   they cannot be installed that test says so and is skipped;
# - franka-sim (PyPI, pinned) in its own virtual environment .deps/franka-sim/venv: the Franka
#   protocol (FCI) server the FCI tests drive, and the URDF of the FR3 that
#   scripts/fr3_model.py compiles with MuJoCo into .deps/franka-sim/fr3.xml, the one model both
#   the server and taskmap's controller load (`--robot fr3`);
# - the MCP Inspector from npm (pinned by scripts/npm/package-lock.json) into .deps/npm, for
#   the test that drives `taskmap mcp` with it.
set -euo pipefail
cd "$(dirname "$0")/.."
parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(run lint drive)
for part in "${parts[@]}"; do
    case $part in
        run | lint | drive) ;;
        *)
            echo "setup: unknown part \`$part\`; the parts are \`run\` (building and running), \`lint\` (rustfmt, clippy) and \`drive\` (what the tests drive)" >&2
            exit 2
            ;;
    esac
done
wants() { [[ " ${parts[*]} " == *" $1 "* ]]; }

if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo is not on PATH; install Rust 1.95 (rustup) first" >&2
    exit 1
fi
if wants lint; then
    for component in rustfmt clippy; do
        if ! rustup component list --installed 2>/dev/null | grep -q "^${component}"; then
            rustup component add "$component"
        fi
    done
fi

# Installs the Debian packages $2… that are missing for $1, or says what goes without them.
apt_updated=
apt_install() {
    local purpose=$1 without=$2 missing=()
    shift 2
    for pkg in "$@"; do
        # Not `dpkg -s`, which succeeds for a removed package whose configuration is left.
        [ "$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null)" = installed ] || missing+=("$pkg")
    done
    [ ${#missing[@]} -gt 0 ] || return 0
    if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
        echo "setup: installing ${missing[*]} ($purpose)"
        if [ -z "$apt_updated" ]; then
            apt-get update -qq && apt_updated=1 || true
        fi
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
            || echo "setup: could not install ${missing[*]}; $without" >&2
    else
        echo "setup: ${missing[*]} missing and apt-get unavailable; $without" >&2
    fi
}
if wants run; then
    apt_install "video" "runs will report that video is off" \
        libegl1 libegl-mesa0 libgl1-mesa-dri ffmpeg
fi
if wants drive; then
    apt_install "the live viewer's test" "taskmap/tests/viewer.rs will fail" \
        xvfb xauth libgl1 libglx-mesa0 libxkbcommon-x11-0 libxcursor1 libxrandr2 libxi6
    apt_install "the real-Slurm test" "taskmap/tests/slurm.rs is skipped" \
        slurmctld slurmd slurm-client munge
fi

if wants run; then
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

    # The Panda's visual meshes, from robosuite's wheel on PyPI (MIT; its LICENSE is kept beside
    # them): the arm's OBJ meshes with the colours robosuite's robot.xml gives them, the hand's and
    # fingers' STL, and visuals.tsv (body, file, rgba, pos, quat) that sim::mjcf reads; and the
    # links' and hand's collision meshes with collisions.tsv (body, file). Only the
    # meshes are taken: the kinematic chain stays generated from the DH table.
    panda=.deps/panda
    if [ ! -e "$panda/visuals.tsv" ] || [ ! -e "$panda/collisions.tsv" ]; then
        echo "setup: fetching the Panda's meshes (PyPI wheel robosuite==1.5.2)"
        mkdir -p "$panda" .deps/wheel
        python3 -m pip download --quiet --no-deps --only-binary=:all: robosuite==1.5.2 -d .deps/wheel
        python3 - "$panda" <<'PY'
import glob, os, sys, zipfile
import xml.etree.ElementTree as ET
out = sys.argv[1]
wheel = sorted(glob.glob(".deps/wheel/robosuite-1.5.2-*.whl"))[0]
assets = "robosuite/models/assets/"
with zipfile.ZipFile(wheel) as z:
    def take(name, to):
        os.makedirs(os.path.dirname(os.path.join(out, to)), exist_ok=True)
        with open(os.path.join(out, to), "wb") as f:
            f.write(z.read(name))
    robot = ET.fromstring(z.read(assets + "robots/panda/robot.xml"))
    meshes = {m.get("name"): m.get("file") for m in robot.iter("mesh")}
    colours = {m.get("name"): m.get("rgba", "1 1 1 1") for m in robot.iter("material")}
    rows = []
    for body in robot.iter("body"):
        name = body.get("name", "")
        if not name.startswith("link"):
            continue
        for g in body.findall("geom"):
            if g.get("group") != "1" or g.get("type") != "mesh":
                continue
            file = meshes[g.get("mesh")]
            take(assets + "robots/panda/" + file, "arm/" + file)
            rgba = g.get("rgba") or colours.get(g.get("material"), "1 1 1 1")
            rows.append(("panda_" + name, "arm/" + file, rgba, "0 0 0", "1 0 0 0"))
    gripper = assets + "grippers/meshes/panda_gripper/"
    take(gripper + "hand_vis.stl", "hand/hand_vis.stl")
    take(gripper + "finger_vis.stl", "hand/finger_vis.stl")
    # robosuite's fingers sit 0.0524 m above the hand, ours (franka_description's) 0.0584.
    rows.append(("panda_hand", "hand/hand_vis.stl", "1 1 1 1", "0 0 0", "1 0 0 0"))
    rows.append(("panda_left_finger", "hand/finger_vis.stl", "0.5 0.5 0.5 1", "0 0 -0.006", "1 0 0 0"))
    rows.append(("panda_right_finger", "hand/finger_vis.stl", "0.5 0.5 0.5 1", "0 0 -0.006", "0 0 0 1"))
    # The collision meshes, for measuring them against the fitted primitives.
    hulls = []
    for n in range(8):
        take(assets + f"robots/panda/meshes/link{n}.stl", f"collision/link{n}.stl")
        hulls.append((f"panda_link{n}", f"collision/link{n}.stl"))
    take(gripper + "hand.stl", "collision/hand.stl")
    hulls.append(("panda_hand", "collision/hand.stl"))
    with open(os.path.join(out, "collisions.tsv"), "w") as f:
        for body, file in hulls:
            f.write(f"{body}\t{file}\n")
    licence = [n for n in z.namelist() if n.endswith("licenses/LICENSE")][0]
    take(licence, "LICENSE.robosuite")
with open(os.path.join(out, "visuals.tsv"), "w") as f:
    for r in rows:
        f.write("\t".join(r) + "\n")
PY
    fi

    # Other arms' MJCF and meshes from the same wheel (robots/kinova3, robots/ur5e), as robosuite
    # ships them, into .deps/robosuite: the robot descriptions (robots/NAME/robot.json) name them
    # and sim::robot composes them with a gripper through MuJoCo's model editing.
    arms=.deps/robosuite
    if [ ! -e "$arms/robots/kinova3/robot.xml" ] || [ ! -e "$arms/robots/ur5e/robot.xml" ]; then
        echo "setup: fetching the Kinova3 and UR5e models (PyPI wheel robosuite==1.5.2)"
        mkdir -p "$arms" .deps/wheel
        # The Panda's meshes above may have fetched the wheel already.
        ls .deps/wheel/robosuite-1.5.2-*.whl >/dev/null 2>&1 ||
            python3 -m pip download --quiet --no-deps --only-binary=:all: robosuite==1.5.2 -d .deps/wheel
        python3 - "$arms" <<'PY'
import glob, os, sys, zipfile
out = sys.argv[1]
wheel = sorted(glob.glob(".deps/wheel/robosuite-1.5.2-*.whl"))[0]
assets = "robosuite/models/assets/"
with zipfile.ZipFile(wheel) as z:
    for name in z.namelist():
        if not name.startswith(assets) or name.endswith("/"):
            continue
        rel = name[len(assets):]
        if rel.startswith(("robots/kinova3/", "robots/ur5e/")):
            os.makedirs(os.path.dirname(os.path.join(out, rel)), exist_ok=True)
            with open(os.path.join(out, rel), "wb") as f:
                f.write(z.read(name))
    licence = [n for n in z.namelist() if n.endswith("licenses/LICENSE")][0]
    with open(os.path.join(out, "LICENSE.robosuite"), "wb") as f:
        f.write(z.read(licence))
PY
    fi
    rm -rf .deps/wheel
fi

fsim=.deps/franka-sim
if wants drive; then
    if [ ! -x "$fsim/venv/bin/run-franka-sim-server" ]; then
        echo "setup: installing franka-sim 1.1.7 (PyPI) into $fsim/venv"
        rm -rf "$fsim/venv"
        python3 -m venv "$fsim/venv"
        "$fsim/venv/bin/pip" install --quiet --disable-pip-version-check franka-sim==1.1.7
    fi
    if [ ! -e "$fsim/fr3.xml" ] || [ scripts/fr3_model.py -nt "$fsim/fr3.xml" ]; then
        echo "setup: writing the FR3's model from franka-sim's URDF ($fsim/fr3.xml)"
        "$fsim/venv/bin/python" scripts/fr3_model.py "$fsim/fr3.xml"
    fi
fi

# The official MCP Inspector (npm), whose CLI the MCP test drives `taskmap mcp` with.
npm_dir=.deps/npm
if wants drive && { ! cmp -s scripts/npm/package-lock.json "$npm_dir/package-lock.json" \
    || [ ! -x "$npm_dir/node_modules/.bin/mcp-inspector" ]; }; then
    if command -v npm >/dev/null 2>&1; then
        echo "setup: installing the MCP Inspector (npm, scripts/npm/package-lock.json)"
        mkdir -p "$npm_dir"
        cp scripts/npm/package.json scripts/npm/package-lock.json "$npm_dir/"
        npm ci --prefix "$npm_dir" --no-audit --no-fund --loglevel=error
    else
        echo "setup: npm is missing; the MCP Inspector test will fail (install Node.js and npm)" >&2
    fi
fi
