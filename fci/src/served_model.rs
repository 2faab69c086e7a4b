//! The model a robot serves (its URDF, `franka::Robot::robot_model`) against the model the
//! controller drives it with: their hinge joints' ranges must agree, joint by joint, or the
//! run is refused before the robot moves. An FR3 and a Panda differ there (joint 4's and 6's
//! ranges), and so do robot system versions.

/// Ranges further apart than this (rad) disagree; URDFs print five decimals.
const AGREE: f64 = 1e-3;

/// The revolute joints of a URDF in document order: (name, lower, upper), read by urdf-rs
/// (which franka-rs reads the served model with too).
pub fn revolute_ranges(urdf: &str) -> Result<Vec<(String, f64, f64)>, String> {
    let robot = urdf_rs::read_from_string(urdf)
        .map_err(|e| format!("the robot serves a model that is no URDF urdf-rs reads: {e}"))?;
    Ok(robot
        .joints
        .into_iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
        .map(|j| (j.name, j.limit.lower, j.limit.upper))
        .collect())
}

/// Where the served model's hinge ranges differ from the controller's (`ranges`, joint
/// order, with each joint's name): one line per joint, or the counts when they differ.
pub fn disagreements(urdf: &str, ranges: &[(String, f64, f64)]) -> Vec<String> {
    let served = match revolute_ranges(urdf) {
        Ok(served) => served,
        Err(why) => return vec![why],
    };
    if served.len() != ranges.len() {
        return vec![format!(
            "the robot serves a model with {} hinge joints; the description drives {}",
            served.len(),
            ranges.len()
        )];
    }
    served
        .iter()
        .zip(ranges)
        .filter(|((_, lo, hi), (_, our_lo, our_hi))| {
            (lo - our_lo).abs() > AGREE || (hi - our_hi).abs() > AGREE
        })
        .map(|((theirs, lo, hi), (ours, our_lo, our_hi))| {
            format!(
                "the robot's `{theirs}` turns {lo:.4} … {hi:.4} rad, the description's `{ours}` {our_lo:.4} … {our_hi:.4} rad: is this the robot the description is of?"
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="fr3">
  <joint name="fr3_joint1" type="revolute"><parent link="fr3_link0"/><child link="fr3_link1"/><limit effort="87.0" lower="-2.7501" upper="2.7501" velocity="2.62"/></joint>
  <joint name="fr3_joint8" type="fixed"><parent link="fr3_link7"/><child link="fr3_link8"/><origin xyz="0 0 0.107"/></joint>
  <joint name="fr3_joint4" type="revolute"><parent link="fr3_link3"/><child link="fr3_link4"/><limit effort="87.0" lower="-3.0481" upper="-0.1458" velocity="2.62"/></joint>
</robot>"#;

    #[test]
    fn the_served_hinges_are_read_in_order_and_a_range_that_differs_is_named() {
        assert_eq!(
            revolute_ranges(URDF).unwrap(),
            vec![
                ("fr3_joint1".to_string(), -2.7501, 2.7501),
                ("fr3_joint4".to_string(), -3.0481, -0.1458)
            ]
        );
        let ours = |upper4: f64| {
            vec![
                ("fr3_joint1".to_string(), -2.7501, 2.7501),
                ("fr3_joint4".to_string(), -3.0718, upper4),
            ]
        };
        let found = disagreements(URDF, &ours(-0.0698));
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(
            found[0].contains("`fr3_joint4` turns -3.0481 … -0.1458"),
            "{found:?}"
        );
        let counted = disagreements(URDF, &ours(-0.1458)[..1]);
        assert!(counted[0].contains("2 hinge joints"), "{counted:?}");
        let unread = disagreements("<robot", &ours(-0.1458));
        assert!(unread[0].contains("no URDF"), "{unread:?}");
    }
}
