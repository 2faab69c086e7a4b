"""Runs franka-sim's server with a taskmap scene around the FR3, its objects given their
weight back, and their true poses written out for the tests.

franka-sim serves an arm alone: it makes every body weightless (the real FR3 compensates
its own gravity) and sends nothing about bodies that are not the robot. To pick and place
through the Franka protocol, this wrapper (run with franka-sim's own python):

- composes the FR3's model with the scene's world (its table and objects, placed where
  taskmap placed them for the seed, and its physics options) using MuJoCo's model editing,
  and gives that to the server as its FR3_MJCF;
- after the server compiles it, gives every body that is not the robot's its weight back;
- every 20 ms, writes the true poses of the scene's free bodies to a JSON file, which the
  tests read as what happened in the world.

Usage: franka_sim_scene.py ARM.xml WORLD.xml PLACEMENT.json TRUTH.json -- SERVER ARGS...
PLACEMENT.json maps body names to [x, y, z, qw, qx, qy, qz].
"""

import json
import os
import sys
import tempfile
import threading
import time

import mujoco


def composed(arm_path: str, world_path: str, placement: dict) -> str:
    world = mujoco.MjSpec.from_file(world_path)
    arm = mujoco.MjSpec.from_file(arm_path)
    for name, pose in placement.items():
        body = world.find_body(name)
        if body is None:
            raise SystemExit(f"the scene has no body {name}")
        body.pos = pose[:3]
        body.quat = pose[3:]
    world.worldbody.add_frame().attach_body(arm.worldbody.first_body(), "fr3_", "")
    world.compile()
    handle, path = tempfile.mkstemp(suffix=".xml", prefix="franka-sim-scene-")
    with os.fdopen(handle, "w") as f:
        f.write(world.to_xml())
    return path


def main() -> None:
    split = sys.argv.index("--")
    arm_path, world_path, placement_path, truth_path = sys.argv[1:split]
    with open(placement_path) as f:
        placement = json.load(f)
    os.environ["FR3_MJCF"] = composed(arm_path, world_path, placement)

    import franka_sim.mujoco_franka_sim as sim
    from franka_sim import run_server

    build_model = sim.build_model

    def with_weight(*args, **kwargs):
        model, prefix = build_model(*args, **kwargs)
        robot = model.body(prefix + "base").rootid[0]
        for b in range(model.nbody):
            if model.body_rootid[b] != robot:
                model.body_gravcomp[b] = 0.0
        return model, prefix

    sim.build_model = with_weight

    initialize = sim.MujocoFrankaSim.initialize_simulation

    def watched(self):
        initialize(self)
        threading.Thread(target=write_truth, args=(self, placement, truth_path), daemon=True).start()

    sim.MujocoFrankaSim.initialize_simulation = watched
    sys.argv = [sys.argv[0]] + sys.argv[split + 1 :]
    run_server.main()


def write_truth(sim, placement: dict, path: str) -> None:
    ids = {name: mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, name) for name in placement}
    while True:
        poses = {
            name: [*map(float, sim.data.xpos[b]), *map(float, sim.data.xquat[b])]
            for name, b in ids.items()
        }
        with open(path + ".tmp", "w") as f:
            json.dump({"time": float(sim.data.time), "poses": poses}, f)
        os.replace(path + ".tmp", path)
        time.sleep(0.02)


if __name__ == "__main__":
    main()
