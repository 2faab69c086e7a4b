//! The description file's shape, and the checks it can make on its own.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::problem::{Problem, ReadError};

/// A robot: an arm, its hand and its gripper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Description {
    /// The name `--robot` takes (lower case, no spaces).
    pub name: String,
    /// What it is, in a line (maker, arm, gripper).
    pub title: String,
    /// The MuJoCo model of the arm with its gripper.
    pub model: ModelSource,
    /// The body at the arm's root; every body below it is the robot's.
    pub base: String,
    /// Where the base stands in the world.
    #[serde(default)]
    pub mount: Mount,
    /// The arm's hinge joints, base to tip: the controller's joint order.
    pub joints: Vec<String>,
    /// The posture every run starts from (rad, in joint order).
    pub home: Vec<f64>,
    /// What the model does not say about the joints.
    pub limits: Limits,
    /// The hand relations act through.
    pub hand: Hand,
    /// The gripper.
    pub gripper: Gripper,
    /// The hand's collision spheres, fitted to its collision geometry.
    pub collision: Collision,
}

/// Where a model comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelSource {
    /// Written by taskmap's own model writer of that name (the Panda's MJCF from Franka's
    /// DH table with Gaz et al.'s identified inertials).
    Generated(String),
    /// An arm's MJCF with a gripper attached to one of its bodies, composed with MuJoCo's
    /// model editing (`mjs_attach`), not by pasting text.
    Composed(Composition),
}

/// An arm and a gripper put together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Composition {
    /// The arm's MJCF, relative to the installed robot assets (`.deps`, where
    /// `scripts/setup.sh` unpacks the robosuite wheel's arms into `robosuite/` and writes the
    /// FR3's model from franka-sim's URDF into `franka-sim/`).
    pub arm: String,
    /// Prefixed to the arm's names (the description names them with it).
    pub arm_prefix: String,
    /// The gripper: taskmap's own writer of that name (`franka_hand`).
    pub gripper: String,
    /// The arm's body the gripper's root goes on.
    pub at: String,
    /// The gripper's orientation on that body (w, x, y, z; the identity when not given): a
    /// Franka Hand sits on a Franka flange turned −45° about its axis.
    #[serde(default = "identity")]
    pub at_quaternion: [f64; 4],
    /// Prefixed to the gripper's names; the arm's prefix comes before it, since the gripper
    /// is attached to the arm (the description names them with both).
    pub gripper_prefix: String,
    /// Rotor inertia added to each arm joint (kg·m²), what the arm's MJCF lacks and its
    /// makers' simulator adds at run time.
    pub armature: Vec<f64>,
    /// Viscous damping of each arm joint (N·m·s/rad).
    pub damping: f64,
    /// Dry friction of each arm joint (N·m).
    pub frictionloss: f64,
    /// Where the numbers come from.
    pub source: String,
}

fn identity() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

/// The base's placement in the world.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mount {
    /// Position of the base (m).
    #[serde(default)]
    pub position: [f64; 3],
}

/// Joint limits the model lacks, with where they come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest joint speed (rad/s, positive, joint order).
    pub velocity: Vec<f64>,
    /// Largest joint acceleration (rad/s², positive, joint order).
    pub acceleration: Vec<f64>,
    /// Largest joint torque (Nm, positive, joint order).
    pub torque: Vec<f64>,
    /// The maker's data sheet or paper these numbers are from.
    pub source: String,
}

/// The hand: the body relations' hand features ride on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hand {
    /// The body (on the arm's chain, past its last joint).
    pub body: String,
    /// The tool centre between the fingertips, in the hand's frame (m).
    pub tcp: [f64; 3],
    /// The direction the hand approaches a grasp along, in the hand's frame (unit).
    pub approach: [f64; 3],
    /// The hand as every scene's `hand` entity: a catalog entity (`taskmap schema catalog`,
    /// one of `entities`) without its `body`, its features in the hand's frame. Topologies
    /// name the hand and its features through it, whatever the arm.
    #[schemars(with = "serde_json::Map<String, serde_json::Value>")]
    pub entity: serde_json::Value,
}

/// A gripper driven by one position actuator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// The actuator that opens and closes it.
    pub actuator: String,
    /// The command and opening when open.
    pub open: GripperState,
    /// The command and opening when closed on nothing.
    pub closed: GripperState,
    /// How its opening is measured.
    pub width: Width,
}

/// A gripper command and the opening it reaches when nothing is in the way.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GripperState {
    /// The actuator's control value.
    pub command: f64,
    /// The opening it reaches (m).
    pub width: f64,
}

/// How the gripper's opening is read from the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Width {
    /// The sum of slide joints' values (m): each finger's travel from the centre.
    SlideJoints(Vec<String>),
}

/// The spheres that keep the hand clear of the scene's collision geometry, and what they were
/// fitted to. `taskmap robots spheres NAME --write` fits them from the compiled model's
/// collision geoms and records the coverage it measured, so a run reads them rather than
/// fitting them again.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Collision {
    /// The bodies whose collision geoms the spheres cover: the hand, or bodies below it
    /// (fingers are fitted where the model's reference posture puts them).
    pub geometry: Vec<String>,
    /// How many spheres the fit places.
    pub count: usize,
    /// How far a sphere may reach outside the geometry (m). Each is as large as the geometry
    /// is deep at its centre plus this: 0 keeps them inside it, more covers more of it and
    /// costs clearance where the hand meets the scene.
    pub overhang: f64,
    /// The share of the geometry's volume inside the spheres, measured on samples the fit did
    /// not use.
    pub coverage: f64,
    /// The spheres' union volume over the geometry's volume (≥ 1 when they cover it): what the
    /// covering costs in clearance.
    pub bulk: f64,
    /// The spheres, in the hand's frame.
    pub spheres: Vec<Sphere>,
    /// Spheres on the arm's links, which keep the whole arm clear of every obstacle an
    /// `AVOID_COLLISION` relation names; none if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<LinkCollision>,
}

/// Spheres fitted to each arm link's own collision geometry, in that link's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkCollision {
    /// How many spheres the fit places on each link that has collision geometry.
    pub count: usize,
    /// How far a sphere may reach outside its link's geometry (m).
    pub overhang: f64,
    /// The share of the links' volume inside their spheres, as measured by the fit.
    pub coverage: f64,
    /// The spheres' union volume over the links' volume, summed over the links.
    pub bulk: f64,
    /// The spheres.
    pub spheres: Vec<LinkSphere>,
}

/// A sphere on one of the arm's links.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkSphere {
    /// The link's body.
    pub body: String,
    /// Centre in the link's frame (m).
    pub center: [f64; 3],
    /// Radius (m).
    pub radius: f64,
}

/// A sphere on a body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    /// Centre in the hand's frame (m).
    pub center: [f64; 3],
    /// Radius (m).
    pub radius: f64,
}

impl Description {
    /// Reads and checks a description file.
    pub fn load(path: &Path) -> Result<Description, ReadError> {
        let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io(path.into(), e))?;
        Self::parse(&text, path)
    }

    /// Parses and checks a description's text; `path` names it in the diagnostics.
    pub fn parse(text: &str, path: &Path) -> Result<Description, ReadError> {
        let description: Description =
            serde_json::from_str(text).map_err(|e| ReadError::Syntax {
                path: PathBuf::from(path),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })?;
        let problems = description.check();
        if problems.is_empty() {
            Ok(description)
        } else {
            Err(ReadError::Invalid(path.into(), problems))
        }
    }

    /// What is wrong with the description on its own.
    pub fn check(&self) -> Vec<Problem> {
        let mut out = Vec::new();
        let n = self.joints.len();
        if !(6..=7).contains(&n) {
            out.push(Problem::new(
                "/joints",
                format!("{n} joints: taskmap drives serial arms of 6 or 7 hinge joints"),
            ));
        }
        for (i, joint) in self.joints.iter().enumerate() {
            if self.joints[..i].contains(joint) {
                out.push(Problem::new(
                    format!("/joints/{i}"),
                    format!("joint `{joint}` is listed twice"),
                ));
            }
        }
        let per_joint = [
            ("/home", &self.home, None),
            ("/limits/velocity", &self.limits.velocity, Some("rad/s")),
            (
                "/limits/acceleration",
                &self.limits.acceleration,
                Some("rad/s²"),
            ),
            ("/limits/torque", &self.limits.torque, Some("Nm")),
        ];
        for (pointer, values, positive) in per_joint {
            if values.len() != n {
                out.push(Problem::new(
                    pointer,
                    format!("{} values for {n} joints", values.len()),
                ));
            }
            for (i, v) in values.iter().enumerate() {
                match positive {
                    _ if !v.is_finite() => out.push(Problem::new(
                        format!("{pointer}/{i}"),
                        format!("{v} is not a number"),
                    )),
                    Some(unit) if *v <= 0.0 => out.push(Problem::new(
                        format!("{pointer}/{i}"),
                        format!("{v} {unit}: a limit is a positive magnitude"),
                    )),
                    _ => {}
                }
            }
        }
        if self.limits.source.trim().is_empty() {
            out.push(Problem::new(
                "/limits/source",
                "say where the limits come from (the maker's data sheet or a paper)",
            ));
        }
        if let ModelSource::Composed(c) = &self.model {
            let length = c.at_quaternion.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (length - 1.0).abs() > 1e-6 {
                out.push(Problem::new(
                    "/model/composed/at_quaternion",
                    format!("the quaternion has length {length}; an orientation is a unit quaternion (w, x, y, z)"),
                ));
            }
        }
        let approach = self.hand.approach;
        let length = approach.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (length - 1.0).abs() > 1e-6 {
            out.push(Problem::new(
                "/hand/approach",
                format!("the approach axis has length {length}; it is a unit vector"),
            ));
        }
        if !self.hand.entity.is_object() {
            out.push(Problem::new(
                "/hand/entity",
                "the hand's entity is a catalog entity: an object with its kind, meaning and features",
            ));
        } else if self.hand.entity.get("body").is_some() {
            out.push(Problem::new(
                "/hand/entity/body",
                "the hand entity's body is the hand's `body`; leave it out here",
            ));
        }
        self.hand.check_entity_agrees(&mut out);
        for (i, v) in self.hand.tcp.iter().enumerate() {
            if !v.is_finite() {
                out.push(Problem::new(format!("/hand/tcp/{i}"), "not a number"));
            }
        }
        let g = &self.gripper;
        for (pointer, state) in [("/gripper/open", g.open), ("/gripper/closed", g.closed)] {
            if !(state.command.is_finite() && state.width.is_finite() && state.width >= 0.0) {
                out.push(Problem::new(
                    pointer,
                    "command and width are finite, the width not negative",
                ));
            }
        }
        if g.open.width <= g.closed.width {
            out.push(Problem::new(
                "/gripper/open/width",
                format!(
                    "open ({} m) must be wider than closed ({} m)",
                    g.open.width, g.closed.width
                ),
            ));
        }
        self.collision.check(&mut out);
        out
    }
}

impl Hand {
    /// The hand entity's `tcp` point and `approach_axis` line, when it has them, say what
    /// `tcp` and `approach` say: relations reach with the entity's features while the
    /// controller and the reports use the hand's, so two values would be two hands.
    fn check_entity_agrees(&self, out: &mut Vec<Problem>) {
        let vector = |v: Option<&serde_json::Value>| -> Option<[f64; 3]> {
            let a = v?.as_array()?;
            let mut out = [0.0; 3];
            for (o, x) in out.iter_mut().zip(a) {
                *o = x.as_f64()?;
            }
            (a.len() == 3).then_some(out)
        };
        let features = "/hand/entity/features";
        let feature = |name: &str, path: &str| {
            vector(
                self.entity
                    .pointer(&format!("/features/{name}/primitive/{path}")),
            )
        };
        let apart = |a: [f64; 3], b: [f64; 3]| {
            a.iter()
                .zip(&b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        if let Some(point) = feature("tcp", "point")
            && apart(point, self.tcp) > 1e-9
        {
            out.push(Problem::new(
                format!("{features}/tcp/primitive/point"),
                format!(
                    "the hand entity's tcp {point:?} is not the hand's tcp {:?}",
                    self.tcp
                ),
            ));
        }
        if let Some(direction) = feature("approach_axis", "line/direction") {
            let length = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
            let unit = direction.map(|v| v / length);
            if !(length > 0.0 && length.is_finite()) || apart(unit, self.approach) > 1e-9 {
                out.push(Problem::new(
                    format!("{features}/approach_axis/primitive/line/direction"),
                    format!(
                        "the hand entity's approach axis {direction:?} is not the hand's approach {:?}",
                        self.approach
                    ),
                ));
            }
        }
    }
}

impl Collision {
    fn check(&self, out: &mut Vec<Problem>) {
        if self.geometry.is_empty() {
            out.push(Problem::new(
                "/collision/geometry",
                "name the bodies whose collision geometry the spheres cover (the hand's body)",
            ));
        }
        if self.count == 0 {
            out.push(Problem::new(
                "/collision/count",
                "a fit places at least one sphere",
            ));
        }
        if self.spheres.len() != self.count {
            out.push(Problem::new(
                "/collision/spheres",
                format!(
                    "{} spheres where the fit places {}; run `taskmap robots spheres NAME --write`",
                    self.spheres.len(),
                    self.count
                ),
            ));
        }
        if !(self.overhang.is_finite() && self.overhang >= 0.0) {
            out.push(Problem::new(
                "/collision/overhang",
                format!("{} m: a distance, 0 or more", self.overhang),
            ));
        }
        if !(0.0..=1.0).contains(&self.coverage) {
            out.push(Problem::new(
                "/collision/coverage",
                format!("{}: a share of the volume, from 0 to 1", self.coverage),
            ));
        }
        if !(self.bulk.is_finite() && self.bulk > 0.0) {
            out.push(Problem::new(
                "/collision/bulk",
                format!("{}: a positive ratio of volumes", self.bulk),
            ));
        }
        let spheres = self.spheres.iter().map(|s| (s.center, s.radius));
        check_spheres("/collision/spheres", spheres, out);
        if let Some(links) = &self.links {
            if links.count == 0 {
                out.push(Problem::new(
                    "/collision/links/count",
                    "a fit places at least one sphere",
                ));
            }
            if !(links.overhang.is_finite() && links.overhang >= 0.0) {
                out.push(Problem::new(
                    "/collision/links/overhang",
                    format!("{} m: a distance, 0 or more", links.overhang),
                ));
            }
            if !(0.0..=1.0).contains(&links.coverage) {
                out.push(Problem::new(
                    "/collision/links/coverage",
                    format!("{}: a share of the volume, from 0 to 1", links.coverage),
                ));
            }
            let spheres = links.spheres.iter().map(|s| (s.center, s.radius));
            check_spheres("/collision/links/spheres", spheres, out);
        }
    }
}

fn check_spheres(
    pointer: &str,
    spheres: impl Iterator<Item = ([f64; 3], f64)>,
    out: &mut Vec<Problem>,
) {
    for (i, (center, radius)) in spheres.enumerate() {
        if !(radius > 0.0 && radius.is_finite()) {
            out.push(Problem::new(
                format!("{pointer}/{i}/radius"),
                format!("radius {radius} m: a sphere has a positive radius"),
            ));
        }
        if center.iter().any(|v| !v.is_finite()) {
            out.push(Problem::new(
                format!("{pointer}/{i}/center"),
                "not a number",
            ));
        }
    }
}
