//! The safety layer after composition: Franka's acceleration, velocity and position limits,
//! hold on NaN or an ill-conditioned solve, and a report of every intervention.

use crate::robot::{DOF, JointLimits, Joints};

/// What the safety layer changed in one step (counts per kind).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Interventions {
    /// The nominal acceleration was NaN or infinite: braking instead.
    pub non_finite: u32,
    /// The root solve was ill-conditioned: braking instead.
    pub ill_conditioned: u32,
    /// Joints whose acceleration was clamped.
    pub acceleration: u32,
    /// Joints whose next velocity would exceed its limit.
    pub velocity: u32,
    /// Joints braked before a position limit.
    pub position: u32,
    /// Joints whose torque was clamped (filled by the simulator).
    pub torque: u32,
}

impl Interventions {
    /// Whether nothing was changed.
    pub fn is_empty(&self) -> bool {
        *self == Interventions::default()
    }

    /// Adds another step's counts.
    pub fn add(&mut self, o: &Interventions) {
        self.non_finite += o.non_finite;
        self.ill_conditioned += o.ill_conditioned;
        self.acceleration += o.acceleration;
        self.velocity += o.velocity;
        self.position += o.position;
        self.torque += o.torque;
    }
}

/// Limits q̈ so the next step respects acceleration, velocity and position limits; a nominal
/// acceleration that is non-finite or marked ill-conditioned becomes a brake.
pub fn limit(
    limits: &JointLimits,
    dt: f64,
    q: &Joints,
    qd: &Joints,
    nominal: &Joints,
    ill_conditioned: bool,
) -> (Joints, Interventions) {
    let mut out = Interventions::default();
    let brake = |i: usize| (-qd[i] / dt).clamp(-limits.acceleration[i], limits.acceleration[i]);
    if !nominal.iter().all(|a| a.is_finite()) || ill_conditioned {
        if ill_conditioned {
            out.ill_conditioned = 1;
        } else {
            out.non_finite = 1;
        }
        return (Joints::from_fn(|i, _| brake(i)), out);
    }
    let mut qdd = *nominal;
    for i in 0..DOF {
        let amax = limits.acceleration[i];
        if qdd[i].abs() > amax {
            qdd[i] = qdd[i].clamp(-amax, amax);
            out.acceleration += 1;
        }
        let vmax = limits.velocity[i];
        let v_next = qd[i] + qdd[i] * dt;
        if v_next.abs() > vmax {
            qdd[i] = ((v_next.clamp(-vmax, vmax) - qd[i]) / dt).clamp(-amax, amax);
            out.velocity += 1;
        }
        // Brake when the stopping distance at full deceleration would cross a limit.
        let v = qd[i] + qdd[i] * dt;
        let stop = v * v.abs() / (2.0 * amax);
        let next = q[i] + v * dt + stop;
        if next > limits.position_max[i] || next < limits.position_min[i] {
            qdd[i] = brake(i);
            out.position += 1;
        }
    }
    (qdd, out)
}

/// Clamps torques to the limits (for simulators); returns how many joints were clamped.
pub fn clamp_torque(limits: &JointLimits, tau: &mut Joints) -> u32 {
    let mut n = 0;
    for i in 0..DOF {
        if tau[i].abs() > limits.torque[i] {
            tau[i] = tau[i].clamp(-limits.torque[i], limits.torque[i]);
            n += 1;
        }
    }
    n
}
