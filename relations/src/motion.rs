//! Rigid motions of primitives along local twists (the numeric motors of grounding and E2).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::form::Twist;

/// The finite motion `t ↦ T(t v) · R_a(t ω)`: a rotation by `t|ω|` about the axis ω through
/// `anchor`, followed by the translation `t v` — the curve the local twist generates.
pub fn local_motion(anchor: Option<Vector3<f64>>, twist: &Twist, t: f64) -> Isometry3<f64> {
    let w = Vector3::new(twist[0], twist[1], twist[2]) * t;
    let v = Vector3::new(twist[3], twist[4], twist[5]) * t;
    let rotation = UnitQuaternion::from_scaled_axis(w);
    let a = anchor.unwrap_or_else(Vector3::zeros);
    // Rotate about `a`: x ↦ a + R (x − a), then translate.
    let shift = a - rotation * a + v;
    Isometry3::from_parts(Translation3::from(shift), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keeps_the_anchor_fixed() {
        let a = Vector3::new(0.3, -0.2, 1.0);
        let m = local_motion(Some(a), &Twist::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0), 0.7);
        assert!((m.transform_point(&a.into()).coords - a).norm() < 1e-15);
    }
}
