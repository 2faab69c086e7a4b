//! Preserved freedoms as numeric twists of the subject at a configuration.

use crate::kind::{Kind, cross, dot};
use crate::spec::{Feature, Motion, Side};

/// A local twist (ωx, ωy, ωz, vx, vy, vz) about the subject's anchor.
pub type Twist = [f64; 6];

fn normalized(v: [f64; 3]) -> [f64; 3] {
    let n = dot(&v, &v).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn vec3(c: &[f64], offset: usize) -> [f64; 3] {
    [c[offset], c[offset + 1], c[offset + 2]]
}

/// Two unit vectors spanning the plane orthogonal to `n`.
pub fn plane_basis(n: [f64; 3]) -> [[f64; 3]; 2] {
    let n = normalized(n);
    let helper = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let a = normalized(cross(&n, &helper));
    let b = cross(&n, &a);
    [a, b]
}

/// A line (point, unit direction) defining an operand's axis.
pub fn axis(kind: Kind, c: &[f64]) -> Option<([f64; 3], [f64; 3])> {
    let anchor = kind.anchor()?;
    let dir = kind.axis_direction()?;
    Some((vec3(c, anchor.offset), normalized(vec3(c, dir.offset))))
}

/// The twists of the subject that a generator spans at this configuration.
pub fn twists(
    motion: Motion,
    feature: Feature,
    operand: Side,
    subject: (Kind, &[f64]),
    reference: (Kind, &[f64]),
) -> Vec<Twist> {
    let (kind, c) = match operand {
        Side::Subject => subject,
        Side::Reference => reference,
    };
    let subject_anchor = subject.0.anchor().map(|f| vec3(subject.1, f.offset));
    let translate = |t: [f64; 3]| [0.0, 0.0, 0.0, t[0], t[1], t[2]];
    let rotate_about = |point: [f64; 3], dir: [f64; 3]| {
        // Rotation about a line through `point`: the anchor moves with ω × (anchor − point).
        let v = subject_anchor.map_or([0.0; 3], |a| {
            cross(&dir, &[a[0] - point[0], a[1] - point[1], a[2] - point[2]])
        });
        [dir[0], dir[1], dir[2], v[0], v[1], v[2]]
    };
    let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    match (motion, feature) {
        (Motion::Translate, Feature::All) => axes.iter().map(|&a| translate(a)).collect(),
        (Motion::Rotate, Feature::All) => axes
            .iter()
            .map(|&a| [a[0], a[1], a[2], 0.0, 0.0, 0.0])
            .collect(),
        (Motion::Translate, Feature::Axis) => axis(kind, c)
            .map(|(_, d)| vec![translate(d)])
            .unwrap_or_default(),
        (Motion::Rotate, Feature::Axis) => axis(kind, c)
            .map(|(p, d)| vec![rotate_about(p, d)])
            .unwrap_or_default(),
        (Motion::Translate, Feature::Plane) => axis(kind, c)
            .map(|(_, n)| plane_basis(n).iter().map(|&t| translate(t)).collect())
            .unwrap_or_default(),
        (Motion::Rotate, Feature::Plane) => axis(kind, c)
            .map(|(p, n)| plane_basis(n).iter().map(|&t| rotate_about(p, t)).collect())
            .unwrap_or_default(),
    }
}
