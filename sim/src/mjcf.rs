//! The project's own Panda MJCF, written from Franka's published modified-DH table (the same
//! table as `runtime::panda`), with capsule collision geometry, Franka's identified inertial
//! parameters, a two-finger hand on slide joints with one position actuator, and
//! torque-controlled arm joints. Robot geoms use contype 2 / conaffinity 1: they collide with
//! the scene but not with each other (the capsules of non-adjacent links overlap near the
//! base). When the model is rendered, Franka's visual meshes (from robosuite's wheel, unpacked
//! by `scripts/setup.sh`) are drawn in place of the capsules; they have no mass and touch
//! nothing, so the physics is the same with or without them.

use std::fmt::Write;
use std::path::PathBuf;

use runtime::panda::{DH, limits};

/// One link's inertial parameters: mass (kg), centre of mass in the link's (modified-DH)
/// frame (m), and the inertia tensor about the centre of mass, axes parallel to that frame
/// (kg·m²: Ixx, Iyy, Izz, Ixy, Ixz, Iyz, MuJoCo's `fullinertia` order).
struct Inertial {
    mass: f64,
    com: [f64; 3],
    inertia: [f64; 6],
}

/// Links 1–7 as identified by C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano and A. De
/// Luca, "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
/// Parameters Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019: the supplementary
/// material's Tables VIII (mass, centre of mass) and IX (inertia), column p̂, as published in
/// github.com/marcocognetti/FrankaEmikaPandaDynModel. Link 1's centre of mass along its own
/// axis cannot be identified (it moves no joint but the vertical first one); franka_ros's
/// −0.04762 m is used there.
const LINKS: [Inertial; 7] = [
    Inertial {
        mass: 4.970684,
        com: [3.875e-03, 2.081e-03, -0.04762],
        inertia: [
            7.0337e-01,
            7.0661e-01,
            9.1170e-03,
            -1.3900e-04,
            6.7720e-03,
            1.9169e-02,
        ],
    },
    Inertial {
        mass: 0.646926,
        com: [-3.141e-03, -2.872e-02, 3.495e-03],
        inertia: [
            7.9620e-03,
            2.8110e-02,
            2.5995e-02,
            -3.9250e-03,
            1.0254e-02,
            7.0400e-04,
        ],
    },
    Inertial {
        mass: 3.228604,
        com: [2.7518e-02, 3.9252e-02, -6.6502e-02],
        inertia: [
            3.7242e-02,
            3.6155e-02,
            1.0830e-02,
            -4.7610e-03,
            -1.1396e-02,
            -1.2805e-02,
        ],
    },
    Inertial {
        mass: 3.587895,
        com: [-5.317e-02, 1.04419e-01, 2.7454e-02],
        inertia: [
            2.5853e-02,
            1.9552e-02,
            2.8323e-02,
            7.7960e-03,
            -1.3320e-03,
            8.6410e-03,
        ],
    },
    Inertial {
        mass: 1.225946,
        com: [-1.1953e-02, 4.1065e-02, -3.8437e-02],
        inertia: [
            3.5549e-02,
            2.9474e-02,
            8.6270e-03,
            -2.1170e-03,
            -4.0370e-03,
            2.2900e-04,
        ],
    },
    Inertial {
        mass: 1.666555,
        com: [6.0149e-02, -1.4117e-02, -1.0517e-02],
        inertia: [
            1.9640e-03,
            4.3540e-03,
            5.4330e-03,
            1.0900e-04,
            -1.1580e-03,
            3.4100e-04,
        ],
    },
    Inertial {
        mass: 7.35522e-01,
        com: [1.0517e-02, -4.252e-03, 6.1597e-02],
        inertia: [
            1.2516e-02,
            1.0027e-02,
            4.8150e-03,
            -4.2800e-04,
            -1.1960e-03,
            -7.4100e-04,
        ],
    },
];

/// The hand, which Gaz et al. do not identify: franka_ros's `franka_description` values.
const HAND: Inertial = Inertial {
    mass: 0.73,
    com: [-0.01, 0.0, 0.03],
    inertia: [0.001, 0.0025, 0.0017, 0.0, 0.0, 0.0],
};

/// How the robot looks when rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Look {
    /// The collision capsules and boxes only (nothing is rendered, or no meshes are installed).
    Primitives,
    /// Franka's visual meshes, and the mocap markers that draw the active relations'
    /// features; the capsules stay, hidden (geom group 3), for collisions.
    Meshes,
}

/// One visual mesh: the body it rides on, its file (relative to [`meshes_dir`]), its colour,
/// and its pose in the body.
struct Visual {
    body: String,
    file: String,
    rgba: String,
    pos: String,
    quat: String,
}

/// Where `scripts/setup.sh` unpacks the meshes (`TASKMAP_PANDA_MESHES` overrides).
pub fn meshes_dir() -> PathBuf {
    std::env::var_os("TASKMAP_PANDA_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../.deps/panda"))
}

/// The rows of a tab-separated manifest in [`meshes_dir`] with `fields` fields each; `None`
/// when it is not installed or a row is malformed.
fn manifest(name: &str, fields: usize) -> Option<Vec<Vec<String>>> {
    let text = std::fs::read_to_string(meshes_dir().join(name)).ok()?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<String> = l.split('\t').map(str::to_string).collect();
            (f.len() == fields).then_some(f)
        })
        .collect()
}

/// The visual meshes' manifest, `visuals.tsv`.
fn visuals() -> Option<Vec<Visual>> {
    let rows = manifest("visuals.tsv", 5)?;
    rows.into_iter()
        .map(|f| {
            let [body, file, rgba, pos, quat]: [String; 5] = f.try_into().ok()?;
            Some(Visual {
                body,
                file,
                rgba,
                pos,
                quat,
            })
        })
        .collect()
}

/// What the arm and hand collide with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Collision {
    /// Capsules fitted to the links and a box for the hand (the default; see docs/robots.md).
    Primitives,
    /// Franka's collision meshes for the links and the hand (robosuite's); the finger pads stay
    /// boxes, since the grasps are tuned on them.
    Meshes,
}

/// The collision meshes' geoms by body (`collisions.tsv`); `None` when they are not installed.
fn collision_meshes() -> Option<(String, std::collections::BTreeMap<String, String>)> {
    let rows = manifest("collisions.tsv", 2)?;
    let mut assets = String::new();
    let mut geoms = std::collections::BTreeMap::new();
    for (k, f) in rows.iter().enumerate() {
        let _ = write!(
            assets,
            r#"<mesh name="panda_collision{k}" file="{}"/>"#,
            f[1]
        );
        geoms.insert(
            f[0].clone(),
            format!(r#"<geom type="mesh" mesh="panda_collision{k}" rgba="0.95 0.95 0.95 1" contype="2" conaffinity="1""#),
        );
    }
    Some((assets, geoms))
}

/// Whether [`Collision::Meshes`] can be had.
pub fn collision_meshes_installed() -> bool {
    collision_meshes().is_some()
}

/// Whether [`Look::Meshes`] can be had: the meshes are installed.
pub fn meshes_installed() -> bool {
    visuals().is_some()
}

/// The mesh assets and, per body, its visual geoms.
fn mesh_parts(visuals: &[Visual]) -> (String, std::collections::BTreeMap<&str, String>) {
    let mut assets = String::new();
    let mut geoms: std::collections::BTreeMap<&str, String> = Default::default();
    for (k, v) in visuals.iter().enumerate() {
        let _ = write!(
            assets,
            r#"<mesh name="panda_visual{k}" file="{}"/>"#,
            v.file
        );
        let _ = write!(
            geoms.entry(v.body.as_str()).or_default(),
            r#"<geom type="mesh" mesh="panda_visual{k}" rgba="{}" pos="{}" quat="{}" contype="0" conaffinity="0" group="1" mass="0"/>"#,
            v.rgba,
            v.pos,
            v.quat
        );
    }
    (assets, geoms)
}

fn inertial(i: &Inertial) -> String {
    let [ixx, iyy, izz, ixy, ixz, iyz] = i.inertia;
    format!(
        r#"<inertial pos="{} {} {}" mass="{}" fullinertia="{ixx} {iyy} {izz} {ixy} {ixz} {iyz}"/>"#,
        i.com[0], i.com[1], i.com[2], i.mass
    )
}

/// The `<body>` tree of the arm and hand, rooted at the world origin; `visual` gives each
/// body's mesh geoms (none: the collision geometry is what is seen), `hulls` each body's
/// collision mesh geom, opened but not closed (none: the fitted primitives).
fn panda_bodies(
    visual: &std::collections::BTreeMap<&str, String>,
    hulls: &std::collections::BTreeMap<String, String>,
) -> String {
    let l = limits();
    let mut xml = String::new();
    let mut close = 0;
    // With meshes drawn, the collision geometry is kept out of sight (group 3 is not rendered).
    let group = if visual.is_empty() { "0" } else { "3" };
    let seen = |body: &str| visual.get(body).map_or("", String::as_str);
    let collides = |body: &str, primitive: String| match hulls.get(body) {
        Some(hull) => format!(r#"{hull} group="{group}"/>"#),
        None => primitive,
    };
    let _ = writeln!(
        xml,
        r#"<body name="panda_link0">{}{}"#,
        collides(
            "panda_link0",
            format!(
                r#"<geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.07" rgba="0.9 0.9 0.9 1" contype="2" conaffinity="1" group="{group}"/>"#
            )
        ),
        seen("panda_link0")
    );
    close += 1;
    for i in 0..7 {
        let (a, d, alpha) = DH[i];
        let pos = [a, -alpha.sin() * d, alpha.cos() * d];
        let quat = [(alpha / 2.0).cos(), (alpha / 2.0).sin(), 0.0, 0.0];
        let (next_a, next_d, next_alpha) = DH[i + 1];
        // A capsule from this joint to the next joint's origin (in this frame).
        let to = [
            next_a,
            -next_alpha.sin() * next_d,
            next_alpha.cos() * next_d,
        ];
        let length = (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt();
        let capsule = format!(
            r#"<geom type="capsule" fromto="0 0 0 {} {} {}" size="0.055" rgba="0.95 0.95 0.95 1" contype="2" conaffinity="1" group="{group}"/>"#,
            if length > 1e-9 { to[0] } else { 0.0 },
            if length > 1e-9 { to[1] } else { 0.0 },
            if length > 1e-9 { to[2] } else { 0.05 },
        );
        let _ = writeln!(
            xml,
            r#"<body name="panda_link{n}" pos="{} {} {}" quat="{} {} {} {}">
  <joint name="panda_joint{n}" type="hinge" axis="0 0 1" range="{} {}" damping="0.1" armature="0.1"/>
  {}
  {}{}"#,
            pos[0],
            pos[1],
            pos[2],
            quat[0],
            quat[1],
            quat[2],
            quat[3],
            l.position_min[i],
            l.position_max[i],
            inertial(&LINKS[i]),
            collides(&format!("panda_link{}", i + 1), capsule),
            seen(&format!("panda_link{}", i + 1)),
            n = i + 1
        );
        close += 1;
    }
    let (_, flange, _) = DH[7];
    let placement =
        format!(r#"pos="0 0 {flange}" quat="0.9238795325112867 0 0 -0.3826834323650898""#);
    let palm = collides(
        "panda_hand",
        format!(
            r#"<geom type="box" size="0.03 0.1 0.03" pos="0 0 0.03" rgba="0.2 0.2 0.2 1" contype="2" conaffinity="1" group="{group}"/>"#
        ),
    );
    xml.push_str(&franka_hand(
        "panda_",
        &placement,
        (group, palm),
        &|body: &str| seen(body).to_string(),
    ));
    for _ in 0..close {
        xml.push_str("</body>\n");
    }
    xml
}

/// The Franka Hand's `<body>`: palm, tool-centre site and two slide fingers, its bodies and
/// joints named `{prefix}hand`, `{prefix}left_finger`, `{prefix}finger_joint1`, …; `placement`
/// places it on its parent, `palm` is its collision geometry, `seen` gives a body's visual
/// geoms. [`franka_hand_parts`] holds the equality and actuator that go with it.
fn franka_hand(
    prefix: &str,
    placement: &str,
    (group, palm): (&str, String),
    seen: &dyn Fn(&str) -> String,
) -> String {
    format!(
        r#"<body name="{prefix}hand" {placement}>
  {}
  {palm}{}
  <site name="{prefix}tcp" pos="0 0 {tcp}" size="0.005"/>
  <body name="{prefix}left_finger" pos="0 0 0.0584">
    <joint name="{prefix}finger_joint1" type="slide" axis="0 1 0" range="0 0.04" damping="100"/>
    <inertial pos="0 0.01 0.025" mass="0.02" diaginertia="1e-5 1e-5 1e-5"/>
    <geom type="box" size="0.01 0.006 0.025" pos="0 0.006 0.025" friction="1.5 0.05 0.001" solref="0.004 1" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 1" contype="2" conaffinity="1" group="{group}"/>{}
  </body>
  <body name="{prefix}right_finger" pos="0 0 0.0584">
    <joint name="{prefix}finger_joint2" type="slide" axis="0 -1 0" range="0 0.04" damping="100"/>
    <inertial pos="0 -0.01 0.025" mass="0.02" diaginertia="1e-5 1e-5 1e-5"/>
    <geom type="box" size="0.01 0.006 0.025" pos="0 -0.006 0.025" friction="1.5 0.05 0.001" solref="0.004 1" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 1" contype="2" conaffinity="1" group="{group}"/>{}
  </body>
</body>
"#,
        inertial(&HAND),
        seen(&format!("{prefix}hand")),
        seen(&format!("{prefix}left_finger")),
        seen(&format!("{prefix}right_finger")),
        tcp = runtime::panda::TCP_OFFSET,
    )
}

/// The Franka Hand's equality (the second finger mirrors the first) and its one position
/// actuator, for the hand [`franka_hand`] writes with the same `prefix`.
fn franka_hand_parts(prefix: &str) -> (String, String) {
    (
        format!(
            r#"<joint joint1="{prefix}finger_joint1" joint2="{prefix}finger_joint2" solref="0.002 1" solimp="0.99 0.999 0.001"/>"#
        ),
        format!(
            r#"<position name="{prefix}gripper" joint="{prefix}finger_joint1" ctrlrange="0 0.04" kp="1500" kv="20" forcelimited="true" forcerange="-40 40"/>"#
        ),
    )
}

/// The Franka Hand alone, as a model another arm's spec attaches (bodies `hand`,
/// `left_finger`, `right_finger`; joints `finger_joint1`, `finger_joint2`; actuator `gripper`).
pub fn franka_hand_model() -> String {
    let palm = r#"<geom type="box" size="0.03 0.1 0.03" pos="0 0 0.03" rgba="0.2 0.2 0.2 1" contype="2" conaffinity="1" group="0"/>"#;
    let (equality, actuator) = franka_hand_parts("");
    format!(
        r#"<mujoco model="franka_hand"><compiler angle="radian"/><worldbody>{}</worldbody><equality>{equality}</equality><actuator>{actuator}</actuator></mujoco>"#,
        franka_hand("", "", ("0", palm.to_string()), &|_| String::new())
    )
}

/// Visual-only marker bodies the runner moves (mocap) to draw the active primitives.
pub const POINT_MARKERS: usize = 40;
/// Plane markers.
pub const PLANE_MARKERS: usize = 6;
/// Line markers.
pub const LINE_MARKERS: usize = 6;

fn markers() -> String {
    let mut xml = String::new();
    // Hidden below the floor until used; contype/conaffinity 0: they never touch anything.
    for i in 0..POINT_MARKERS {
        let _ = write!(
            xml,
            r#"<body name="marker_point{i}" mocap="true" pos="0 0 -10"><geom type="sphere" size="0.008" rgba="0.1 0.6 1 0.9" contype="0" conaffinity="0" group="2"/></body>"#
        );
    }
    for i in 0..PLANE_MARKERS {
        let _ = write!(
            xml,
            r#"<body name="marker_plane{i}" mocap="true" pos="0 0 -10"><geom type="box" size="0.07 0.07 0.0008" rgba="0.2 0.9 0.3 0.35" contype="0" conaffinity="0" group="2"/></body>"#
        );
    }
    for i in 0..LINE_MARKERS {
        let _ = write!(
            xml,
            r#"<body name="marker_line{i}" mocap="true" pos="0 0 -10"><geom type="capsule" fromto="0 0 -0.15 0 0 0.15" size="0.003" rgba="1 0.5 0.1 0.8" contype="0" conaffinity="0" group="2"/></body>"#
        );
    }
    xml
}

/// A complete model: the Panda, a floor, optional extra world bodies, torque motors on the
/// seven arm joints and one position actuator driving both fingers together.
///
/// The actuator drives the first finger; a stiff joint equality makes the second mirror it.
/// With MuJoCo's default (soft) equality a 40 N grip left the second finger 17 mm behind
/// the first, so a squeezed object was pushed off the grasp centre and a thin-walled nut was
/// pinched through its wall. The fingers are damped (100 N·s/m, so they close at about
/// 0.3 m/s) and their contacts stiff: a soft contact hit at the undamped 1.6 m/s let a pad
/// sink about v·τ ≈ 9 mm into what it grasped before it was pushed back out.
///
/// Objects at rest sleep (MuJoCo's sleeping islands): a tree that stays below 1 mm/s is
/// treated as static until something awake touches it, so a block waiting on the table costs
/// no contacts. In the stacking run this took `mj_step` from 182k to 128k instructions a step
/// (10.0 to 3.8 contacts, 2.5 to 1.0 solver iterations), with Table V at 20 seeds and the
/// stress sweeps' results unchanged. The arm is actuated, so MuJoCo never lets it sleep. The
/// floor is drawn only: every scene's table collides as an unbounded plane above it.
///
/// `look` chooses what is drawn and `collision` what the robot collides with; either asking
/// for meshes that are not installed gets the primitives.
pub fn model(extra_bodies: &str, look: Look, collision: Collision) -> String {
    let l = limits();
    let visuals = match look {
        Look::Meshes => visuals().unwrap_or_default(),
        Look::Primitives => Vec::new(),
    };
    let (mut assets, geoms) = mesh_parts(&visuals);
    let hulls = match collision {
        Collision::Meshes => collision_meshes().map(|(a, hulls)| {
            assets.push_str(&a);
            hulls
        }),
        Collision::Primitives => None,
    }
    .unwrap_or_default();
    let meshes = if assets.is_empty() {
        String::new()
    } else {
        format!(
            r#"<compiler meshdir="{}"/><asset>{assets}</asset>"#,
            meshes_dir().display()
        )
    };
    let motors: String = (0..7)
        .map(|i| format!(r#"<motor name="panda_motor{n}" joint="panda_joint{n}" ctrlrange="{} {}" ctrllimited="true"/>"#, -l.torque[i], l.torque[i], n = i + 1))
        .collect::<Vec<_>>()
        .join("\n");
    let (hand_equality, hand_actuator) = franka_hand_parts("panda_");
    world(
        extra_bodies,
        look,
        RobotParts {
            meshes,
            bodies: panda_bodies(&geoms, &hulls),
            equality: hand_equality,
            actuators: format!("{motors}\n{hand_actuator}"),
        },
    )
}

/// A robot's pieces of a model: its mesh assets (with the compiler's `meshdir`), bodies,
/// equalities and actuators. Empty for a robot attached to the world afterwards.
#[derive(Default)]
pub struct RobotParts {
    meshes: String,
    bodies: String,
    equality: String,
    actuators: String,
}

/// The world every scene is in: options, light, floor, markers, the overview camera, the
/// scene's bodies and the robot's parts.
pub fn world(extra_bodies: &str, look: Look, robot: RobotParts) -> String {
    let RobotParts {
        meshes,
        bodies,
        equality,
        actuators,
    } = robot;
    format!(
        r#"<mujoco model="taskmap_scene">
  <compiler angle="radian"/>
  <statistic center="0.35 0 0.35" extent="0.9"/>
  {meshes}
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"><flag sleep="enable"/></option>
  <visual><global offwidth="1920" offheight="1080"/><quality shadowsize="0" offsamples="0"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.02" rgba="0.6 0.6 0.6 1" contype="0" conaffinity="0"/>
    {bodies}
    {extra_bodies}
    {markers}
    {camera}
  </worldbody>
  <equality>{equality}</equality>
  <actuator>
    {actuators}
  </actuator>
</mujoco>"#,
        // The markers are 52 mocap bodies: they touch nothing and weigh nothing, but every
        // mj_step would carry them through kinematics, velocities and the broad phase.
        markers = if look == Look::Meshes {
            markers()
        } else {
            String::new()
        },
        // A scene may place its own overview camera where its task is best seen.
        camera = if extra_bodies.contains(r#"name="overview""#) {
            ""
        } else {
            r#"<body name="camera_target" pos="0.32 0.02 0.34"/>
    <camera name="overview" pos="1.45 -1.05 0.98" mode="targetbody" target="camera_target"/>"#
        }
    )
}

/// The model a description's `{"generated": WRITER}` names, with the scene's bodies in it;
/// `None` for a writer taskmap does not have. The Panda's is [`model`].
pub fn generated(
    writer: &str,
    extra_bodies: &str,
    look: Look,
    collision: Collision,
) -> Option<String> {
    (writer == "panda").then(|| model(extra_bodies, look, collision))
}
