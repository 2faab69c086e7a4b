//! The project's MuJoCo Panda against the pure-Rust Panda: body poses and twist Jacobians
//! agree to 1e-9 at random configurations.

use nalgebra::Vector3;
use relations_core::sample::Sampler;
use runtime::panda::BODIES;
use runtime::robot::{BodyId, Joints, Robot};
use sim::mujoco_world::MujocoWorld;

#[test]
fn mujoco_kinematics_match_the_rust_model() {
    let mut mj = MujocoWorld::from_xml(
        &sim::mjcf::model(
            "",
            sim::mjcf::Look::Primitives,
            sim::mjcf::Collision::Primitives,
        ),
        panda(),
    )
    .unwrap();
    let mut rust = runtime::panda::robot();
    let mut rng = Sampler::new(31);
    let limits = rust.limits().clone();
    for _ in 0..25 {
        let q = Joints::from_fn(|i, _| {
            rng.uniform(limits.position_min[i] + 0.05, limits.position_max[i] - 0.05)
        });
        let qd = Joints::zeros();
        mj.set_state(&q, &qd);
        rust.update(&q, &qd);
        for (b, name) in BODIES.iter().enumerate() {
            let body = BodyId(b);
            let (pm, pr) = (mj.pose(body), rust.pose(body));
            assert!(
                (pm.translation.vector - pr.translation.vector).norm() < 1e-9,
                "{name} position"
            );
            assert!(
                pm.rotation.angle_to(&pr.rotation) < 1e-9,
                "{name} orientation"
            );
            let point = pr.translation.vector
                + Vector3::new(
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1),
                );
            let (jm, jr) = (mj.mj_jacobian(body, &point), rust.jacobian(body, &point));
            // The chain the controller reads from the compiled model, against MuJoCo's own.
            let jc = mj.jacobian(body, &point);
            assert!(
                (jm - jc).amax() < 1e-9,
                "{name}: the model's chain differs from mj_jac by {:e}",
                (jm - jc).amax()
            );
            assert!(
                (jm - jr).amax() < 1e-9,
                "{name} Jacobian differs by {:e}",
                (jm - jr).amax()
            );
        }
    }
}

/// Franka's meshes are seen, not felt: the model with them has the same mass matrix, bias
/// forces and total mass as the one without, at random configurations and velocities; and it
/// carries Gaz et al.'s link masses.
#[test]
fn the_mesh_panda_has_the_same_dynamics_and_franka_s_masses() {
    assert!(
        sim::mjcf::meshes_installed(),
        "the Panda's meshes are missing from {}: scripts/setup.sh installs them",
        sim::mjcf::meshes_dir().display()
    );
    let meshes = sim::mjcf::model(
        "",
        sim::mjcf::Look::Meshes,
        sim::mjcf::Collision::Primitives,
    );
    assert!(meshes.contains(r#"type="mesh""#));
    let mut seen = MujocoWorld::from_xml(&meshes, panda()).unwrap();
    let mut plain = MujocoWorld::from_xml(
        &sim::mjcf::model(
            "",
            sim::mjcf::Look::Primitives,
            sim::mjcf::Collision::Primitives,
        ),
        panda(),
    )
    .unwrap();
    let nv = seen.data.model().ffi().nv as usize;
    assert_eq!(nv, plain.data.model().ffi().nv as usize);
    let mut rng = Sampler::new(7);
    let limits = runtime::panda::robot().limits().clone();
    for _ in 0..10 {
        let q = Joints::from_fn(|i, _| {
            rng.uniform(limits.position_min[i] + 0.05, limits.position_max[i] - 0.05)
        });
        let qd = Joints::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        seen.set_state(&q, &qd);
        plain.set_state(&q, &qd);
        let (mut a, mut b) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
        let qdd = Joints::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let (ta, tb) = (seen.inverse_dynamics(&qdd), plain.inverse_dynamics(&qdd));
        assert!(
            (ta - tb).amax() < 1e-12,
            "τ differs by {:e}",
            (ta - tb).amax()
        );
        seen.data.full_m(&mut a).unwrap();
        plain.data.full_m(&mut b).unwrap();
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12));
        // The sparse product against the dense matrix (the arm's dofs come first).
        let (bias, passive) = (plain.data.qfrc_bias(), plain.data.qfrc_passive());
        let dense = Joints::from_fn(|i, _| {
            (0..7).map(|j| b[i * nv + j] * qdd[j]).sum::<f64>() + bias[i] - passive[i]
        });
        assert!(
            (tb - dense).amax() < 1e-12,
            "sparse τ differs from dense by {:e}",
            (tb - dense).amax()
        );
    }
    let model = plain.data.model();
    let link = |n: usize| {
        let id = model
            .name_to_id(
                mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY,
                &format!("panda_link{n}"),
            )
            .unwrap();
        model.body_mass()[id]
    };
    // Table VIII of Gaz et al.'s supplementary material.
    for (n, mass) in [(1, 4.970684), (2, 0.646926), (4, 3.587895), (7, 0.735522)] {
        assert!((link(n) - mass).abs() < 1e-9, "link {n}: {}", link(n));
    }
}

/// Objects at rest sleep, and wake when something lands on them: the yellow block waiting on
/// the table is asleep (its contacts with the table skipped), the red block dropped onto it
/// wakes it, and the pair comes to rest stacked, red one block height above yellow, with no
/// block sunk into the other or the table. The arm is held by gravity compensation.
#[test]
fn resting_objects_sleep_and_wake_when_touched() {
    let scene = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/stacking.xml"),
    )
    .unwrap();
    let mut mj = MujocoWorld::from_xml(
        &sim::mjcf::model(
            &scene,
            sim::mjcf::Look::Primitives,
            sim::mjcf::Collision::Primitives,
        ),
        panda(),
    )
    .unwrap();
    let (red, yellow) = (
        mj.body_id("red_block").unwrap(),
        mj.body_id("yellow_block").unwrap(),
    );
    let (red_qpos, yellow_qpos, yellow_tree) = {
        let m = mj.data.model();
        let qpos = |b: usize| m.jnt_qposadr()[m.body_jntadr()[b] as usize] as usize;
        (qpos(red), qpos(yellow), m.body_treeid()[yellow] as usize)
    };
    let q = mj.data.qpos_mut();
    q[red_qpos] = q[yellow_qpos];
    q[red_qpos + 1] = q[yellow_qpos + 1];
    q[red_qpos + 2] = 0.2;
    mj.data.forward();
    let arm = 9;
    let (mut slept, mut woke) = (false, false);
    for _ in 0..1500 {
        let bias: Vec<f64> = mj.data.qfrc_bias()[..arm].to_vec();
        mj.data.qfrc_applied_mut()[..arm].copy_from_slice(&bias);
        mj.data.step();
        let asleep = mj.data.tree_asleep()[yellow_tree] >= 0;
        slept |= asleep;
        woke |= slept && !asleep;
    }
    assert!(slept, "the yellow block never slept while it waited");
    assert!(woke, "the red block landing did not wake the yellow block");
    let (r, y) = (mj.data.xpos()[red], mj.data.xpos()[yellow]);
    assert!(
        (r[2] - y[2] - 0.05).abs() < 1e-3 && (y[2] - 0.025).abs() < 1e-3,
        "red at {:.4} m, yellow at {:.4} m",
        r[2],
        y[2]
    );
}

fn panda() -> std::sync::Arc<robots::Description> {
    sim::robot::description("panda").expect("the shipped Panda's description reads")
}

/// A small move of every joint against the Kinova3's declared joint friction (`frictionloss`
/// 0.1 Nm, which MuJoCo applies as a constraint, not a passive force) ends where it was asked:
/// the inverse dynamics overcomes it in the direction the joint is about to move.
#[test]
fn a_small_move_against_joint_friction_arrives() {
    let description = sim::robot::description("kinova3").expect("the shipped Kinova3");
    let n = description.joints.len();
    let mut mj = sim::robot::alone(description).expect("compiles");
    let model = mj.data.model();
    assert!(
        mj.arm
            .qvel
            .iter()
            .all(|&a| model.dof_frictionloss()[a] > 0.05),
        "the Kinova3 declares joint friction"
    );
    let home = mj.arm.home();
    mj.set_state(&home, &Joints::zeros());
    let target = Joints::from_fn(|i, _| if i < n { home[i] + 0.01 } else { 0.0 });
    // Gains soft enough that the torque they ask for on the wrist is below the friction.
    let (k, d) = (25.0, 10.0);
    for _ in 0..3000 {
        let (q, qd) = (mj.q(), mj.qd());
        let qdd = (target - q) * k - qd * d;
        let tau = mj.inverse_dynamics(&qdd);
        mj.drive(&tau);
        mj.data.step();
    }
    let error = (target - mj.q()).amax();
    assert!(error < 1e-3, "{error} rad from the target after 3 s");
}
