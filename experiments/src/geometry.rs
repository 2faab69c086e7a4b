//! Small geometric helpers shared by the experiment drivers.

use nalgebra::{Isometry3, Matrix6, SMatrix, Translation3, UnitQuaternion, Vector3};
use relations::primitive::AnyPrimitive;
use relations::{Feature, GeneratorSpec, Motion, Side};
use relations_core::generator;

/// Rotation by `angle` about the line through `point` along `axis`.
pub fn rotation_about(point: Vector3<f64>, axis: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_scaled_axis(axis.normalize() * angle);
    Isometry3::from_parts(Translation3::from(point - r * point), r)
}

/// Translation by `v`.
pub fn translation(v: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(v), UnitQuaternion::identity())
}

/// Finite probes along a preserved freedom: translations of `step_m`, rotations of `step_rad`.
pub fn probe_motions(
    g: &GeneratorSpec,
    s: &AnyPrimitive,
    r: &AnyPrimitive,
    step_m: f64,
    step_rad: f64,
) -> Vec<Isometry3<f64>> {
    let operand = match g.operand {
        Side::Subject => s,
        Side::Reference => r,
    };
    let anchor = s.anchor().unwrap_or_else(Vector3::zeros);
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let line = generator::axis(operand.kind(), operand.coefficients())
        .map(|(p, d)| (Vector3::from(p), Vector3::from(d)));
    match (g.motion, g.feature) {
        (Motion::Translate, Feature::All) => axes.iter().map(|a| translation(a * step_m)).collect(),
        (Motion::Rotate, Feature::All) => axes
            .iter()
            .map(|a| rotation_about(anchor, *a, step_rad))
            .collect(),
        (Motion::Translate, Feature::Axis) => line
            .map(|(_, d)| vec![translation(d * step_m)])
            .unwrap_or_default(),
        (Motion::Rotate, Feature::Axis) => line
            .map(|(p, d)| vec![rotation_about(p, d, step_rad)])
            .unwrap_or_default(),
        (Motion::Translate, Feature::Plane) => line
            .map(|(_, n)| {
                generator::plane_basis(n.into())
                    .iter()
                    .map(|t| translation(Vector3::from(*t) * step_m))
                    .collect()
            })
            .unwrap_or_default(),
        (Motion::Rotate, Feature::Plane) => line
            .map(|(p, n)| {
                generator::plane_basis(n.into())
                    .iter()
                    .map(|t| rotation_about(p, Vector3::from(*t), step_rad))
                    .collect()
            })
            .unwrap_or_default(),
    }
}

/// The local twists a preserved freedom spans at this configuration (unit length).
pub fn null_twists(
    g: &GeneratorSpec,
    s: &AnyPrimitive,
    r: &AnyPrimitive,
) -> Vec<SMatrix<f64, 6, 1>> {
    generator::twists(
        g.motion,
        g.feature,
        g.operand,
        (s.kind(), s.coefficients()),
        (r.kind(), r.coefficients()),
    )
    .into_iter()
    .map(|t| {
        let v = SMatrix::<f64, 6, 1>::from(t);
        v / v.norm()
    })
    .collect()
}

/// The matrix taking a twist about anchor `b` to the same motion's twist about anchor `a`:
/// ω stays, `v_a = v_b + ω × (a − b)`. A Jacobian at `a` becomes one at `b` as `J_a · A`.
pub fn twist_transfer(a: Vector3<f64>, b: Vector3<f64>) -> Matrix6<f64> {
    let d = a - b;
    let mut m = Matrix6::identity();
    // ω × d = −[d]× ω
    let skew = nalgebra::Matrix3::new(0.0, -d.z, d.y, d.z, 0.0, -d.x, -d.y, d.x, 0.0);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew));
    m
}
