//! The Rust Panda: home pose from Franka's table, and its twist Jacobian and bias Ȧq̇ against
//! central finite differences of its forward kinematics.

use nalgebra::{Point3, Vector3};
use relations_core::sample::Sampler;
use runtime::chain::Chain;
use runtime::panda::{self, BODIES};
use runtime::robot::{BodyId, DOF, Joints, Robot, Spatial};

#[test]
fn home_flange_matches_the_published_pose() {
    let panda = panda::robot();
    let f = panda::flange(&panda).translation.vector;
    assert!((f - Vector3::new(0.3069, 0.0, 0.5903)).norm() < 5e-4, "{f}");
    // The flange points down at home.
    assert!((panda::flange(&panda).rotation * Vector3::z() + Vector3::z()).norm() < 2e-3);
}

fn random_q(rng: &mut Sampler, panda: &Chain) -> Joints {
    let l = panda.limits();
    Joints::from_fn(|i, _| rng.uniform(l.position_min[i] + 0.1, l.position_max[i] - 0.1))
}

#[test]
fn jacobian_and_bias_match_finite_differences() {
    let mut rng = Sampler::new(3);
    let mut panda = panda::robot();
    let h = 1e-6;
    for _ in 0..20 {
        let q = random_q(&mut rng, &panda);
        let qd = Joints::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        for (b, name) in BODIES.iter().enumerate().skip(1) {
            let body = BodyId(b);
            let local = Point3::new(
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
            );
            let at = |panda: &mut Chain, q: &Joints| {
                panda.update(q, &qd);
                (
                    panda.pose(body),
                    panda.pose(body).transform_point(&local).coords,
                )
            };
            let (_, p) = at(&mut panda, &q);
            let j = panda.jacobian(body, &p);
            let bias = panda.bias(body, &p);
            for i in 0..7 {
                let mut e = Joints::zeros();
                e[i] = h;
                let (tp, pp) = at(&mut panda, &(q + e));
                let (tm, pm) = at(&mut panda, &(q - e));
                let v = (pp - pm) / (2.0 * h);
                let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                assert!(
                    (v - j.fixed_view::<3, 1>(3, i)).norm() < 1e-7,
                    "{} joint {i} linear",
                    name
                );
                assert!(
                    (w - j.fixed_view::<3, 1>(0, i)).norm() < 1e-7,
                    "{} joint {i} angular",
                    name
                );
            }
            // Ȧq̇ = d/dt (J q̇) along q(t) = q + t q̇ with the point riding on the body.
            let rate = |panda: &mut Chain, t: f64| {
                let (_, p) = at(panda, &(q + qd * t));
                panda.jacobian(body, &p) * qd
            };
            let fd = (rate(&mut panda, h) - rate(&mut panda, -h)) / (2.0 * h);
            assert!(
                (fd - bias).norm() < 1e-6,
                "{} bias: fd {fd} vs {bias}",
                name
            );
        }
    }
}

/// The Plücker pullback Aᵀw and the twist from the forward pass's rates agree with the
/// explicit twist Jacobian A, for every body (joints beyond a body's must come out zero).
#[test]
fn pullback_rows_and_twists_match_the_twist_jacobian() {
    let mut rng = Sampler::new(11);
    let mut panda = panda::robot();
    for _ in 0..20 {
        let q = random_q(&mut rng, &panda);
        let qd = Joints::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        panda.update(&q, &qd);
        for (b, name) in BODIES.iter().enumerate() {
            let body = BodyId(b);
            let p = panda
                .pose(body)
                .transform_point(&Point3::new(rng.uniform(-0.1, 0.1), 0.05, -0.02))
                .coords;
            let row = Spatial::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let a = panda.jacobian(body, &p);
            let pulled = panda.jacobian_transpose_mul(body, &p, &row);
            assert!(
                (pulled - a.tr_mul(&row)).amax() < 1e-12,
                "{name}: Aᵀw {pulled} vs {}",
                a.tr_mul(&row)
            );
            // Several rows at once add onto what the columns held.
            let rows = [row.data.0[0], [0.3, -0.2, 0.1, 0.7, -0.5, 0.4]];
            let mut columns = [[1.0; DOF]; 2];
            panda.add_jacobian_transpose_mul(body, &p, &rows, &mut columns);
            for (row, column) in rows.iter().zip(columns) {
                let expected = a.tr_mul(&Spatial::from(*row)).add_scalar(1.0);
                assert!(
                    (Joints::from(column) - expected).amax() < 1e-12,
                    "{name}: Aᵀw added {column:?} vs {expected}"
                );
            }
            let twist = panda.twist(body, &p);
            assert!(
                (twist - a * qd).amax() < 1e-12,
                "{name}: twist {twist} vs {}",
                a * qd
            );
        }
    }
}
