//! MuJoCo times its stages only while a [`sim::timers::Profiling`] lives. Alone in its test
//! binary: the time callback is process-wide, and no other test may step while it changes.

use sim::mujoco_world::MujocoWorld;

#[test]
fn mujoco_times_its_steps_only_while_profiling() {
    let mut mj = MujocoWorld::from_xml(
        &sim::mjcf::model(
            "",
            sim::mjcf::Look::Primitives,
            sim::mjcf::Collision::Primitives,
        ),
        panda(),
    )
    .unwrap();
    // MuJoCo counts its steps either way; it has durations only from the callback.
    let step_seconds = |mj: &MujocoWorld| mj.data.timer()[0].duration;
    mj.data.step();
    assert_eq!(step_seconds(&mj), 0.0, "no timing before profiling starts");
    let profiled = {
        let _profiling = sim::timers::Profiling::start();
        for _ in 0..3 {
            mj.data.step();
        }
        step_seconds(&mj)
    };
    assert!(profiled > 0.0, "three steps timed");
    mj.data.step();
    assert_eq!(step_seconds(&mj), profiled, "no timing after it is dropped");
    assert_eq!(mj.data.timer()[0].number, 5);
}

fn panda() -> std::sync::Arc<robots::Description> {
    sim::robot::description("panda").expect("the shipped Panda's description reads")
}
