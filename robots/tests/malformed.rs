//! Malformed robot descriptions, each refused with a located diagnostic: the shipped Panda's
//! description with one thing changed, read as a file would be.

use std::path::Path;

use robots::{Description, ReadError};
use serde_json::{Value, json};

fn panda() -> Value {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("panda/robot.json"))
            .expect("the shipped Panda's description");
    serde_json::from_str(&text).expect("it is JSON")
}

/// The description with the value at `pointer` replaced (or removed, for `None`).
fn changed(pointer: &str, value: Option<Value>) -> String {
    let mut v = panda();
    let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
    let target = v.pointer_mut(parent).expect("the parent exists");
    match (target, value) {
        (Value::Object(map), Some(new)) => {
            map.insert(key.to_string(), new);
        }
        (Value::Object(map), None) => {
            map.remove(key);
        }
        (Value::Array(items), Some(new)) => items[key.parse::<usize>().unwrap()] = new,
        (Value::Array(items), None) => {
            items.remove(key.parse::<usize>().unwrap());
        }
        _ => panic!("{pointer} is not in an object or array"),
    }
    v.to_string()
}

fn refused(text: &str) -> ReadError {
    Description::parse(text, Path::new("robot.json"))
        .expect_err("a malformed description is refused")
}

#[test]
fn the_shipped_descriptions_read() {
    let registry = robots::Registry::shipped();
    assert!(registry.names().contains(&"panda".to_string()));
    for name in registry.names() {
        registry
            .find(&name)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn every_value_mistake_is_located() {
    let cases: Vec<(&str, Option<Value>, &str, &str)> = vec![
        ("/joints/6", None, "/home", "7 values for 6 joints"),
        (
            "/joints/1",
            Some(json!("panda_joint1")),
            "/joints/1",
            "listed twice",
        ),
        ("/home/2", Some(json!(null)), "", "invalid type"),
        (
            "/limits/velocity/3",
            Some(json!(-2.175)),
            "/limits/velocity/3",
            "positive magnitude",
        ),
        (
            "/limits/torque/0",
            Some(json!(0.0)),
            "/limits/torque/0",
            "positive magnitude",
        ),
        (
            "/limits/acceleration",
            Some(json!([1.0, 2.0])),
            "/limits/acceleration",
            "2 values for 7 joints",
        ),
        (
            "/limits/source",
            Some(json!(" ")),
            "/limits/source",
            "where the limits come from",
        ),
        (
            "/hand/approach",
            Some(json!([0.0, 0.0, 2.0])),
            "/hand/approach",
            "unit vector",
        ),
        (
            "/gripper/open/width",
            Some(json!(0.0)),
            "/gripper/open/width",
            "wider than closed",
        ),
        (
            "/gripper/closed/width",
            Some(json!(-0.01)),
            "/gripper/closed",
            "not negative",
        ),
        (
            "/collision/spheres/1/radius",
            Some(json!(0.0)),
            "/collision/spheres/1/radius",
            "positive radius",
        ),
        (
            "/hand/tcp",
            Some(json!([0.0, 0.0, 0.11])),
            "/hand/entity/features/tcp/primitive/point",
            "not the hand's tcp",
        ),
        (
            "/hand/entity/features/approach_axis/primitive/line/direction",
            Some(json!([0, 0, -1])),
            "/hand/entity/features/approach_axis/primitive/line/direction",
            "not the hand's approach",
        ),
        (
            "/collision/count",
            Some(json!(5)),
            "/collision/spheres",
            "robots spheres NAME --write",
        ),
        (
            "/collision/overhang",
            Some(json!(-0.01)),
            "/collision/overhang",
            "0 or more",
        ),
        (
            "/collision/coverage",
            Some(json!(72.4)),
            "/collision/coverage",
            "from 0 to 1",
        ),
        (
            "/collision/geometry",
            Some(json!([])),
            "/collision/geometry",
            "name the bodies",
        ),
        (
            "/joints",
            Some(json!(["a", "b", "c"])),
            "/joints",
            "6 or 7 hinge joints",
        ),
    ];
    for (pointer, value, at, says) in cases {
        let err = refused(&changed(pointer, value.clone()));
        let text = err.to_string();
        match &err {
            ReadError::Invalid(_, problems) => assert!(
                problems
                    .iter()
                    .any(|p| p.pointer == at && p.message.contains(says)),
                "{pointer} = {value:?}: expected `{says}` at {at}, got\n{text}"
            ),
            ReadError::Syntax { line, .. } => assert!(
                at.is_empty() && text.contains(says) && *line >= 1,
                "{pointer} = {value:?}: expected a problem at {at}, got\n{text}"
            ),
            other => panic!("{pointer}: {other}"),
        }
    }
}

#[test]
fn shape_mistakes_name_the_line_and_column() {
    let cases = [
        (
            changed("/gripper/actuator", None),
            "missing field `actuator`",
        ),
        (
            changed("/hand/tool", Some(json!("x"))),
            "unknown field `tool`",
        ),
        (
            changed("/model", Some(json!({ "file": "arm.xml" }))),
            "unknown variant `file`",
        ),
        (
            changed("/gripper/width", Some(json!({ "tendon": "t" }))),
            "unknown variant `tendon`",
        ),
        ("{ \"name\": \"panda\", ".to_string(), "EOF"),
    ];
    for (text, says) in cases {
        match refused(&text) {
            ReadError::Syntax {
                line,
                column,
                message,
                ..
            } => assert!(
                message.contains(says) && line >= 1 && column >= 1,
                "expected `{says}`, got line {line} column {column}: {message}"
            ),
            other => panic!("expected a syntax error `{says}`, got {other}"),
        }
    }
}

#[test]
fn an_unknown_robot_lists_the_shipped_ones() {
    let err = robots::Registry::shipped()
        .find("ur10")
        .expect_err("no such robot");
    let text = err.to_string();
    assert!(
        text.contains("no robot `ur10`") && text.contains("panda"),
        "{text}"
    );
}

#[test]
fn a_composition_s_orientation_that_is_no_rotation_is_located() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("fr3/robot.json"))
            .expect("the shipped FR3's description");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    *v.pointer_mut("/model/composed/at_quaternion").unwrap() = json!([1.0, 0.0, 0.0, 1.0]);
    let e = refused(&v.to_string()).to_string();
    assert!(
        e.contains("/model/composed/at_quaternion") && e.contains("unit quaternion"),
        "{e}"
    );
}
