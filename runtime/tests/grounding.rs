//! C_ground: the branch is the one with the smaller initial residual, a held object's
//! features follow the hand once MAINTAIN_RELATIVE_POSE captures the grasp, MRP's own residual
//! measures slip, and a missing body is a diagnostic rather than a made-up target.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use relations::Sign;
use relations::primitive::AnyPrimitive;
use runtime::ground::{GroundError, Holds, ground};
use semantics::catalog::Catalog;
use semantics::validate::{TypedAction, TypedTopology, validate_str};

fn load(scene: &str) -> (Catalog, TypedTopology) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join(format!("sim/scenes/{scene}.catalog.json")),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let text =
        std::fs::read_to_string(root.join(format!("examples/{scene}.topology.json"))).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    (catalog, typed)
}

fn pose(x: f64, y: f64, z: f64, rot: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), rot)
}

fn scene(red: Isometry3<f64>, hand: Isometry3<f64>) -> HashMap<String, Isometry3<f64>> {
    HashMap::from([
        ("red_block".to_string(), red),
        (
            "yellow_block".to_string(),
            pose(0.4, 0.2, 0.025, UnitQuaternion::identity()),
        ),
        ("table".to_string(), Isometry3::identity()),
        ("panda_hand".to_string(), hand),
    ])
}

fn relation<'a>(t: &'a TypedTopology, id: &str) -> &'a semantics::validate::TypedRelation {
    t.relations.iter().find(|r| r.id == id).unwrap()
}

fn plane_of(p: &AnyPrimitive) -> (Vector3<f64>, Vector3<f64>) {
    match p {
        AnyPrimitive::Plane(p) => (p.point(), p.normal()),
        other => panic!("not a plane: {other:?}"),
    }
}

#[test]
fn the_branch_is_the_smaller_initial_residual() {
    let (catalog, t) = load("stacking");
    let hand = pose(0.5, 0.0, 0.3, UnitQuaternion::identity());
    let upright = scene(pose(0.5, 0.0, 0.025, UnitQuaternion::identity()), hand);
    let g = ground(
        relation(&t, "stack"),
        &catalog,
        &upright,
        &mut Holds::default(),
    )
    .unwrap();
    // Bottom normal points down, yellow's top up: the normals agree with z = −1.
    assert_eq!(g.branch, Sign::Minus);
    let flipped = scene(
        pose(
            0.5,
            0.0,
            0.025,
            UnitQuaternion::from_scaled_axis(Vector3::x() * std::f64::consts::PI),
        ),
        hand,
    );
    let g = ground(
        relation(&t, "stack"),
        &catalog,
        &flipped,
        &mut Holds::default(),
    )
    .unwrap();
    assert_eq!(g.branch, Sign::Plus);
}

#[test]
fn held_features_follow_the_hand() {
    let (catalog, t) = load("stacking");
    let red = pose(0.5, 0.0, 0.025, UnitQuaternion::identity());
    let hand = pose(
        0.5,
        0.0,
        0.0,
        UnitQuaternion::from_scaled_axis(Vector3::x() * std::f64::consts::PI),
    );
    let at_grasp = scene(red, hand);
    let mut holds = Holds::default();
    let hold = ground(relation(&t, "hold"), &catalog, &at_grasp, &mut holds).unwrap();
    assert!(
        hold.evaluate(&at_grasp)
            .unwrap()
            .value()
            .iter()
            .all(|x| x.abs() < 1e-12),
        "captured at activation"
    );
    assert_eq!(holds.0["red_block"].0, "panda_hand");
    let stack = ground(relation(&t, "stack"), &catalog, &at_grasp, &mut holds).unwrap();
    assert_eq!(stack.subject.body.as_deref(), Some("panda_hand"));
    let (p0, n0) = plane_of(&stack.subject.world(&at_grasp).unwrap());
    assert!(
        (p0 - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-12 && (n0 + Vector3::z()).norm() < 1e-12,
        "{p0} {n0}"
    );
    // The hand lifts 10 cm and yaws 90°; the observation of the block lags (it is not read).
    let yaw = UnitQuaternion::from_scaled_axis(Vector3::z() * std::f64::consts::FRAC_PI_2);
    let lifted = scene(red, pose(0.5, 0.0, 0.1, yaw * hand.rotation));
    let (p1, n1) = plane_of(&stack.subject.world(&lifted).unwrap());
    assert!(
        (p1 - Vector3::new(0.5, 0.0, 0.1)).norm() < 1e-12 && (n1 + Vector3::z()).norm() < 1e-12,
        "{p1} {n1}"
    );
    // MRP's own residual sees the block staying behind: slip.
    let slip = hold.evaluate(&lifted).unwrap();
    assert!(slip.value().iter().map(|x| x * x).sum::<f64>().sqrt() > 0.05);
}

#[test]
fn missing_bodies_are_diagnostics() {
    let (catalog, t) = load("stacking");
    let mut obs = scene(
        pose(0.5, 0.0, 0.025, UnitQuaternion::identity()),
        Isometry3::identity(),
    );
    obs.remove("yellow_block");
    let err = ground(relation(&t, "stack"), &catalog, &obs, &mut Holds::default()).unwrap_err();
    assert_eq!(err, GroundError::Unobserved("yellow_block".into()));
    assert!(matches!(
        ground(relation(&t, "open"), &catalog, &obs, &mut Holds::default()),
        Err(GroundError::NotGeometric(_))
    ));
}

#[test]
fn actuation_targets_the_named_state() {
    let (_, t) = load("door_articulation");
    let TypedAction::Continuous {
        registration,
        params,
    } = &relation(&t, "open_door").action
    else {
        panic!("continuous")
    };
    assert_eq!(registration.form.info().name, "articulation_state");
    // The catalog's `open` state of the door: 75°.
    assert!((params[0] - 75f64.to_radians()).abs() < 1e-15, "{params:?}");
}

#[test]
fn a_handle_grasp_is_held_as_it_was_made() {
    let (catalog, t) = load("door_articulation");
    let keep = relation(&t, "keep_grasp");
    let TypedAction::Continuous { registration, .. } = &keep.action else {
        panic!("continuous")
    };
    assert_eq!(registration.form.info().name, "handle_grasp");
    // The hand holds the bar 1.5 mm off its catalog grip axis and tilted by 1°.
    let cabinet = pose(0.38, -0.5, 0.35, UnitQuaternion::identity());
    let door = cabinet;
    let bar = Isometry3::from_parts(
        Translation3::new(0.38 + 0.25, -0.5 + 0.12, 0.35),
        UnitQuaternion::identity(),
    );
    // The grip axis runs along the hand's x at 0.0834 along its z; put it on the bar, then
    // displace the hand.
    let grip_on_bar = bar
        * UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0)
        * Translation3::new(0.0, 0.0, -0.0834);
    let hand = grip_on_bar
        * Translation3::new(0.0, 0.0, 0.0015)
        * UnitQuaternion::from_euler_angles(0.0, 1f64.to_radians(), 0.0);
    let obs: HashMap<String, Isometry3<f64>> = [
        ("cabinet".to_string(), cabinet),
        ("cabinet_door".to_string(), door),
        ("panda_hand".to_string(), hand),
    ]
    .into_iter()
    .collect();
    let g = ground(keep, &catalog, &obs, &mut Holds::default()).unwrap();
    // Re-anchored on the bar as gripped: no residual at activation...
    let x = g.evaluate(&obs).unwrap();
    assert!(x.value().iter().all(|v| v.abs() < 1e-12), "{:?}", x.value());
    // ...and a later turn of the hand on the bar is seen: 2° is within the grasp tolerance
    // (3°), 5° is a grasp that no longer holds.
    let turned = |deg: f64| {
        let mut o = obs.clone();
        o.insert(
            "panda_hand".into(),
            hand * UnitQuaternion::from_euler_angles(0.0, deg.to_radians(), 0.0),
        );
        o
    };
    let tilt = g.evaluate(&turned(2.0)).unwrap();
    assert!(
        tilt.value()[..3].iter().any(|v| v.abs() > 1e-2),
        "{:?}",
        tilt.value()
    );
    assert!(g.complete(&turned(2.0)).unwrap());
    assert!(!g.complete(&turned(5.0)).unwrap());
}
