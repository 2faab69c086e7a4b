//! The model a robot serves (its URDF, `franka::Robot::robot_model`) against the model the
//! controller drives it with: their hinge joints' ranges must agree, joint by joint, or the
//! run is refused before the robot moves. An FR3 and a Panda differ there (joint 4's and 6's
//! ranges), and so do robot system versions.

/// Ranges further apart than this (rad) disagree; URDFs print five decimals.
const AGREE: f64 = 1e-3;

/// The revolute joints of a URDF in document order: (name, lower, upper).
pub fn revolute_ranges(urdf: &str) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    let mut rest = urdf;
    while let Some(start) = rest.find("<joint ") {
        let joint = &rest[start..];
        let end = joint.find("</joint>").unwrap_or(joint.len());
        let (body, after) = (&joint[..end], &joint[end..]);
        rest = after;
        let head_end = body.find('>').unwrap_or(body.len());
        let head = &body[..head_end];
        if attribute(head, "type") != Some("revolute") {
            continue;
        }
        let Some(limit) = body.find("<limit").map(|i| &body[i..]) else {
            continue;
        };
        let limit = &limit[..limit.find('>').unwrap_or(limit.len())];
        let number = |name| attribute(limit, name).and_then(|v| v.parse::<f64>().ok());
        if let (Some(name), Some(lower), Some(upper)) =
            (attribute(head, "name"), number("lower"), number("upper"))
        {
            out.push((name.to_string(), lower, upper));
        }
    }
    out
}

/// The value of `name="…"` in a tag's text.
fn attribute<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Where the served model's hinge ranges differ from the controller's (`ranges`, joint
/// order, with each joint's name): one line per joint, or the counts when they differ.
pub fn disagreements(urdf: &str, ranges: &[(String, f64, f64)]) -> Vec<String> {
    let served = revolute_ranges(urdf);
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
  <joint name="fr3_joint1" type="revolute"><limit effort="87.0" lower="-2.7501" upper="2.7501" velocity="2.62"/></joint>
  <joint name="fr3_joint8" type="fixed"><origin xyz="0 0 0.107"/></joint>
  <joint name="fr3_joint4" type="revolute"><limit effort="87.0" lower="-3.0481" upper="-0.1458" velocity="2.62"/></joint>
</robot>"#;

    #[test]
    fn the_served_hinges_are_read_in_order_and_a_range_that_differs_is_named() {
        assert_eq!(
            revolute_ranges(URDF),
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
    }
}
