"""Writes the FR3's MJCF from the URDF that franka-sim ships, compiled by MuJoCo's own URDF
importer: one model for franka-sim's server (FR3_MJCF) and for taskmap's controller, so the
two agree on every link's placement, mass and inertia.

Usage: python fr3_model.py OUT.xml (with the franka-sim virtual environment's python, whose
mujoco reads the URDF).

What is changed, and why:
- the URDF's names are kept (joints `joint1..7`, bodies `link0..8`): franka-sim infers its
  prefix from them, and taskmap's description adds its own (`fr3_`) when it composes the arm;
- each joint gets a torque motor with the URDF's effort limit, which taskmap drives in its
  own simulation (franka-sim disables actuators and applies the commanded torques itself);
- the URDF's meshes are `package://franka_description/...`, a ROS package that is not
  installed, so visual and collision meshes are dropped; the accelerometer frames carry no
  mass or geometry and are dropped too;
- every link gets rough collision capsules named `linkN_collision`, which franka-sim's
  self-collision reflex watches and from which `taskmap robots spheres fr3` fits the links'
  spheres. They follow the links' published shapes (franka_description's collision meshes),
  slightly inside them so that the reflex does not fire in the arm's ordinary postures;
- static links are kept (`fusestatic="false"`), so the flange `link8` exists for the hand to
  go on, as on the real robot;
- each joint gets a rotor inertia (armature) of 0.1 kg·m² and the model MuJoCo's
  `implicitfast` integrator, as MuJoCo Menagerie's `franka_fr3` has them: the URDF has no
  rotor inertia, and without it the light wrist (link7's inertia is 6e-7 kg·m² about one
  axis) makes franka-sim's own 1 kHz position servo ring, so the arm is already moving at
  2.7 rad/s when a client connects.
"""

import re
import sys
import xml.etree.ElementTree as ET
from importlib import resources

import mujoco

# Rotor inertia of each joint (kg·m²): MuJoCo Menagerie's franka_fr3.
ARMATURE = 0.1

# Per link: capsules as (from, to, radius) in the link's frame (m), after the URDF's joint
# frames (Craig's modified DH convention of the Franka arms).
CAPSULES = {
    "link0": [((-0.04, 0, 0.03), (0, 0, 0.2), 0.07)],
    "link1": [((0, 0, -0.2), (0, 0, -0.05), 0.06)],
    "link2": [((0, 0, -0.04), (0, -0.15, 0), 0.06)],
    "link3": [((0, 0, -0.15), (0.0825, 0, 0), 0.055)],
    "link4": [((0, 0, 0), (-0.0825, 0.1, 0), 0.055)],
    "link5": [((0, 0, -0.25), (0, 0.06, -0.1), 0.045), ((0, 0.06, -0.1), (0, 0.06, 0), 0.04)],
    "link6": [((0, 0, -0.02), (0.088, 0, 0), 0.045)],
    "link7": [((0, 0, -0.03), (0, 0, 0.08), 0.04)],
}


def urdf_text() -> str:
    text = resources.files("franka_sim").joinpath("models/fr3.urdf").read_text()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = re.sub(r"<collision[^>]*>.*?</collision>", "", text, flags=re.S)
    root = ET.fromstring(text)
    for link in list(root.findall("link")):
        if "accelerometer" in link.get("name", ""):
            root.remove(link)
    for joint in list(root.findall("joint")):
        if "accelerometer" in joint.get("name", ""):
            root.remove(joint)
    compiler = ET.Element("mujoco")
    ET.SubElement(compiler, "compiler", {"fusestatic": "false", "discardvisual": "true"})
    root.insert(0, compiler)
    return ET.tostring(root, encoding="unicode")


def main(out: str) -> None:
    spec = mujoco.MjSpec.from_string(urdf_text())
    spec.modelname = "fr3"
    for link, capsules in CAPSULES.items():
        body = spec.find_body(link)
        if body is None:
            raise SystemExit(f"fr3.urdf has no link {link}")
        for k, (start, end, radius) in enumerate(capsules):
            geom = body.add_geom()
            geom.name = f"{link}_collision" + (f"_{k}" if k else "")
            geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
            geom.fromto = [*start, *end]
            geom.size = [radius, 0, 0]
            geom.rgba = [0.9, 0.9, 0.92, 1]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    joints = {j.name: j for j in spec.joints}
    for i in range(1, 8):
        joint = joints[f"joint{i}"]
        joint.armature = ARMATURE
        motor = spec.add_actuator()
        motor.name = f"torque{i}"
        motor.target = joint.name
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        motor.ctrlrange = joint.actfrcrange
    spec.compile()
    with open(out, "w") as f:
        f.write(spec.to_xml())


if __name__ == "__main__":
    main(sys.argv[1])
