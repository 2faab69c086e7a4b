//! A description against the model it names: the names it uses exist and mean what it says.

use crate::description::{Description, Width};
use crate::problem::Problem;

/// What a compiled model says about the names a description uses.
pub trait ModelFacts {
    /// Whether the model has a body of this name.
    fn has_body(&self, name: &str) -> bool;
    /// The kind of the joint of this name (`"hinge"`, `"slide"`, …), if it exists.
    fn joint_kind(&self, name: &str) -> Option<&'static str>;
    /// The body a joint moves.
    fn joint_body(&self, name: &str) -> Option<String>;
    /// Whether the model has an actuator of this name.
    fn has_actuator(&self, name: &str) -> bool;
    /// Whether `ancestor` is `body` or one of its ancestors.
    fn is_ancestor(&self, ancestor: &str, body: &str) -> bool;
    /// The joint an actuator drives, if it drives a joint.
    fn motor_of(&self, joint: &str) -> Option<String>;
    /// How many geoms on this body take part in contacts.
    fn collision_geoms(&self, body: &str) -> usize;
}

impl Description {
    /// What is wrong with the description against the model it names: names it lacks, a
    /// joint that is not a hinge or not on the arm's path, a hand off the chain, a joint with
    /// no motor, a gripper with no actuator.
    pub fn check_against(&self, model: &impl ModelFacts) -> Vec<Problem> {
        let mut out = Vec::new();
        if !model.has_body(&self.base) {
            out.push(Problem::new(
                "/base",
                format!("the model has no body `{}`", self.base),
            ));
        }
        let mut previous: Option<String> = None;
        for (i, joint) in self.joints.iter().enumerate() {
            let pointer = format!("/joints/{i}");
            match model.joint_kind(joint) {
                None => out.push(Problem::new(
                    pointer,
                    format!("the model has no joint `{joint}`"),
                )),
                Some(kind) if kind != "hinge" => out.push(Problem::new(
                    pointer,
                    format!("joint `{joint}` is a {kind} joint; an arm's joints are hinges"),
                )),
                Some(_) => {
                    let body = model.joint_body(joint).unwrap_or_default();
                    let after = previous.as_deref().unwrap_or(&self.base);
                    if !model.is_ancestor(after, &body) {
                        out.push(Problem::new(
                            pointer.clone(),
                            format!(
                                "joint `{joint}` moves `{body}`, which is not below `{after}`: the joints are listed base to tip along one path"
                            ),
                        ));
                    }
                    if model.motor_of(joint).is_none() {
                        out.push(Problem::new(
                            pointer,
                            format!("joint `{joint}` has no actuator driving it"),
                        ));
                    }
                    previous = Some(body);
                }
            }
        }
        if !model.has_body(&self.hand.body) {
            out.push(Problem::new(
                "/hand/body",
                format!("the model has no body `{}`", self.hand.body),
            ));
        } else if let Some(last) = &previous
            && !model.is_ancestor(last, &self.hand.body)
        {
            out.push(Problem::new(
                "/hand/body",
                format!(
                    "`{}` is not on the arm's chain past its last joint's body `{last}`",
                    self.hand.body
                ),
            ));
        }
        if !model.has_actuator(&self.gripper.actuator) {
            out.push(Problem::new(
                "/gripper/actuator",
                format!("the model has no actuator `{}`", self.gripper.actuator),
            ));
        }
        self.check_collision_geometry(model, &mut out);
        let Width::SlideJoints(fingers) = &self.gripper.width;
        for (i, finger) in fingers.iter().enumerate() {
            let pointer = format!("/gripper/width/slide_joints/{i}");
            match model.joint_kind(finger) {
                None => out.push(Problem::new(
                    pointer,
                    format!("the model has no joint `{finger}`"),
                )),
                Some("slide") => {}
                Some(kind) => out.push(Problem::new(
                    pointer,
                    format!("joint `{finger}` is a {kind} joint, not a slide"),
                )),
            }
        }
        out
    }
}

impl Description {
    fn check_collision_geometry(&self, model: &impl ModelFacts, out: &mut Vec<Problem>) {
        for (i, body) in self.collision.geometry.iter().enumerate() {
            let pointer = format!("/collision/geometry/{i}");
            if !model.has_body(body) {
                out.push(Problem::new(
                    pointer,
                    format!("the model has no body `{body}`"),
                ));
            } else if !model.is_ancestor(&self.hand.body, body) {
                out.push(Problem::new(
                    pointer,
                    format!(
                        "`{body}` does not move with the hand `{}`: the spheres ride on the hand",
                        self.hand.body
                    ),
                ));
            } else if model.collision_geoms(body) == 0 {
                out.push(Problem::new(
                    pointer,
                    format!("`{body}` has no geom that takes part in contacts"),
                ));
            }
        }
        let Some(links) = &self.collision.links else {
            return;
        };
        let moved: Vec<String> = self
            .joints
            .iter()
            .filter_map(|j| model.joint_body(j))
            .collect();
        for (i, s) in links.spheres.iter().enumerate() {
            if !moved.contains(&s.body) {
                out.push(Problem::new(
                    format!("/collision/links/spheres/{i}/body"),
                    format!(
                        "`{}` is not a body the arm's joints move ({})",
                        s.body,
                        moved.join(", ")
                    ),
                ));
            }
        }
    }
}
