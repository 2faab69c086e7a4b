//! Faults as the session applies them ([`crate::fault_spec`] declares and parses them): model
//! mismatch written into the simulator's model before the run, and timed disturbances applied
//! between control steps. Each fault draws its direction from its own seeded source, and what
//! it did is reported.

use mujoco_rs::prelude::*;
use relations_core::sample::Sampler;
use semantics::catalog::Catalog;
use semantics::validate::TypedTopology;

use crate::fault_spec::{DROP_AFTER, DROP_OPEN_FOR, Fault, FaultError, PUSH_FOR};
use crate::mujoco_world::MujocoWorld;
use crate::report::FaultReport;

/// A timed disturbance, resolved against the model.
#[derive(Clone, Copy, Debug)]
enum Timed {
    /// Fingers forced open from `from` for [`DROP_OPEN_FOR`] once phase `phase` begins.
    Drop { phase: usize, from: Option<f64> },
    /// A free body moved by `metres` at `at`, in the first of its seeded directions that
    /// leaves it `clearance` from every other free body.
    Nudge {
        qpos: usize,
        dof: usize,
        metres: f64,
        directions: Directions,
        clearance: f64,
        at: f64,
    },
    /// A force on the hand from `at` for [`PUSH_FOR`].
    Push { force: [f64; 2], at: f64 },
}

/// The run's faults.
pub(super) struct Faults {
    timed: Vec<(usize, Timed)>,
    /// The noise fault's σ (mm, degrees), for the estimator.
    pub noise: Option<(f64, f64)>,
    pub reports: Vec<FaultReport>,
    hand: usize,
    /// Whether the fingers are forced open now.
    forcing: bool,
    /// Per fault: whether its first action has been announced.
    announced: Vec<bool>,
}

/// The horizontal directions fault `index` of a run of `seed` draws, in order.
#[derive(Clone, Copy, Debug)]
struct Directions(u64);

impl Directions {
    fn of(seed: u64, index: usize) -> Directions {
        Directions(seed ^ (0xfa17_u64 << 16) ^ index as u64)
    }

    /// The first `n` directions, as unit vectors.
    fn take(self, n: usize) -> impl Iterator<Item = [f64; 2]> {
        let mut rng = Sampler::new(self.0);
        (0..n).map(move |_| {
            let angle = rng.uniform(0.0, std::f64::consts::TAU);
            [angle.cos(), angle.sin()]
        })
    }

    fn first(self) -> [f64; 2] {
        self.take(1).next().unwrap_or([1.0, 0.0])
    }
}

/// Directions a nudge tries before it takes its first one regardless of the clearance.
const NUDGE_DRAWS: usize = 64;

/// Where a nudge of the free body at `qpos` moves it: `metres` in the first of its directions
/// that lands it `clearance` from every other free body now, as the scene's placement keeps
/// them; a bump that shoved one object against another would leave a start no seed may.
fn nudge_offset(
    model: &MjModel,
    state: &[f64],
    qpos: usize,
    metres: f64,
    (directions, clearance): (Directions, f64),
) -> [f64; 2] {
    let others = (0..model.ffi().njnt as usize)
        .filter(|&j| model.jnt_type()[j] == MjtJoint::mjJNT_FREE)
        .map(|j| model.jnt_qposadr()[j] as usize)
        .filter(|&adr| adr != qpos);
    let clear = |[dx, dy]: [f64; 2]| {
        let (x, y) = (state[qpos] + dx * metres, state[qpos + 1] + dy * metres);
        others
            .clone()
            .all(|adr| (x - state[adr]).hypot(y - state[adr + 1]) >= clearance)
    };
    let [dx, dy] = directions
        .take(NUDGE_DRAWS)
        .find(|&d| clear(d))
        .unwrap_or_else(|| directions.first());
    [dx * metres, dy * metres]
}

fn free_joint(model: &MjModel, body: usize) -> Option<(usize, usize)> {
    (0..model.ffi().njnt as usize)
        .find(|&j| {
            model.jnt_bodyid()[j] as usize == body && model.jnt_type()[j] == MjtJoint::mjJNT_FREE
        })
        .map(|j| {
            (
                model.jnt_qposadr()[j] as usize,
                model.jnt_dofadr()[j] as usize,
            )
        })
}

fn bodies_of(
    entity: &str,
    typed: &TypedTopology,
    catalog: &Catalog,
    model: &MjModel,
) -> Result<Vec<(String, usize)>, String> {
    Fault::entities(entity, typed, catalog)?
        .into_iter()
        .map(|name| {
            let body = catalog.entities[name].body.as_deref().unwrap_or(name);
            model
                .name_to_id(MjtObjBase::mjOBJ_BODY, body)
                .map(|b| (body.to_string(), b))
                .ok_or_else(|| format!("ENTITY `{entity}` has no body `{body}` in the scene"))
        })
        .collect()
}

fn body_of(
    entity: &str,
    typed: &TypedTopology,
    catalog: &Catalog,
    model: &MjModel,
) -> Result<(String, usize), String> {
    bodies_of(entity, typed, catalog, model)?
        .into_iter()
        .next()
        .ok_or_else(|| format!("ENTITY `{entity}`: the topology holds nothing"))
}

/// The bodies of the catalog's fixtures and objects that hang from the world itself: what a
/// `table` fault moves with the table.
fn scene_roots(catalog: &Catalog, model: &MjModel) -> Vec<usize> {
    let mut roots: Vec<usize> = catalog
        .entities
        .values()
        .filter(|e| e.kind != semantics::catalog::EntityKind::RobotLink)
        .filter_map(|e| e.body.as_deref())
        .filter_map(|b| model.name_to_id(MjtObjBase::mjOBJ_BODY, b))
        .filter(|&b| model.body_parentid()[b] == 0)
        .collect();
    roots.sort_unstable();
    roots.dedup();
    roots
}

/// What the controller believes of what it does not perceive: with a `table` fault a fixture
/// (and every part of it) is where the scene file says, not where the fault moved it.
pub(super) fn believe_the_file(
    faults: &[Fault],
    catalog: &Catalog,
    model: &MjModel,
    estimate: &mut super::estimate::Estimate,
) {
    let roots = model.body_rootid();
    for f in faults {
        if let Fault::Table { metres } = f {
            for b in scene_roots(catalog, model) {
                if free_joint(model, b).is_none() {
                    estimate.correct(b, nalgebra::Vector3::new(0.0, 0.0, -metres), roots);
                }
            }
        }
    }
}

/// Writes the model-mismatch faults into the simulator's model; what the controller assumes
/// (the masses it feeds forward) is read before, by the caller.
pub(super) fn mismatch(
    faults: &[Fault],
    (typed, catalog): (&TypedTopology, &Catalog),
    model: &mut MjModel,
) -> Result<Vec<String>, FaultError> {
    let mut details = Vec::new();
    for f in faults {
        let error = |what: String| FaultError {
            spec: f.to_string(),
            what,
        };
        match f {
            Fault::Mass { entity, factor } => {
                let bodies = bodies_of(entity, typed, catalog, model).map_err(error)?;
                let mut changed = Vec::new();
                for (name, b) in bodies {
                    let before = model.body_mass()[b];
                    model.body_mass_mut()[b] = before * factor;
                    for i in &mut model.body_inertia_mut()[b] {
                        *i *= factor;
                    }
                    changed.push(format!(
                        "{name}: {:.3} kg simulated, {before:.3} kg assumed",
                        before * factor
                    ));
                }
                details.push(if changed.is_empty() {
                    "the topology holds nothing: no mass changed".into()
                } else {
                    changed.join("; ")
                });
            }
            Fault::Table { metres } => {
                let roots = scene_roots(catalog, model);
                for &b in &roots {
                    match free_joint(model, b) {
                        Some((qpos, _)) => model.qpos0_mut()[qpos + 2] += metres,
                        None => model.body_pos_mut()[b][2] += metres,
                    }
                }
                details.push(format!(
                    "{} bodies {:.1} mm {} than the scene file says",
                    roots.len(),
                    metres.abs() * 1e3,
                    if *metres >= 0.0 { "higher" } else { "lower" }
                ));
            }
            Fault::Friction { factor } => {
                for g in model.geom_friction_mut() {
                    g[0] *= factor;
                }
                details.push(format!("every sliding friction coefficient × {factor}"));
            }
            _ => details.push(String::new()),
        }
    }
    Ok(details)
}

impl Faults {
    /// The run's faults resolved against the model; `details` are [`mismatch`]'s.
    pub fn new(
        faults: &[Fault],
        (typed, catalog): (&TypedTopology, &Catalog),
        mj: &MujocoWorld,
        (seed, details): (u64, Vec<String>),
    ) -> Result<Faults, FaultError> {
        let model = mj.data.model();
        let mut timed = Vec::new();
        let mut noise = None;
        let mut reports = Vec::new();
        for (index, (f, mut detail)) in faults.iter().zip(details).enumerate() {
            f.check(typed, catalog)?;
            let error = |what: String| FaultError {
                spec: f.to_string(),
                what,
            };
            let directions = Directions::of(seed, index);
            let [dx, dy] = directions.first();
            match f {
                Fault::Drop { phase } => {
                    let phase = typed.phases.iter().position(|(n, _)| n == phase);
                    timed.push((
                        index,
                        Timed::Drop {
                            phase: phase.unwrap_or(usize::MAX),
                            from: None,
                        },
                    ));
                    detail = format!(
                        "fingers forced open {DROP_AFTER} s after the phase begins, for {DROP_OPEN_FOR} s"
                    );
                }
                Fault::Nudge { entity, metres, at } => {
                    let (name, b) = body_of(entity, typed, catalog, model).map_err(error)?;
                    let (qpos, dof) = free_joint(model, b).ok_or_else(|| {
                        error(format!("ENTITY `{entity}` has no free joint to move"))
                    })?;
                    let clearance = catalog.placement.as_ref().map_or(0.0, |p| p.clearance_si());
                    timed.push((
                        index,
                        Timed::Nudge {
                            qpos,
                            dof,
                            metres: *metres,
                            directions,
                            clearance,
                            at: *at,
                        },
                    ));
                    detail = name;
                }
                Fault::Push { newtons, at } => {
                    let force = [dx * newtons, dy * newtons];
                    timed.push((index, Timed::Push { force, at: *at }));
                    detail = format!(
                        "({:+.1}, {:+.1}) N on the hand for {PUSH_FOR} s",
                        force[0], force[1]
                    );
                }
                Fault::Noise { mm, deg } => {
                    noise = Some((*mm, *deg));
                    detail = format!(
                        "σ {mm} mm and {deg}° per axis on every pose measured at {} Hz, averaged over the last {} frames while the body moves and over its whole rest while it rests",
                        super::estimate::FRAME_RATE,
                        super::estimate::MOVING_WINDOW
                    );
                }
                Fault::Mass { .. } | Fault::Friction { .. } | Fault::Table { .. } => {}
            }
            reports.push(FaultReport {
                fault: f.clone(),
                times: Vec::new(),
                detail,
            });
        }
        Ok(Faults {
            timed,
            noise,
            reports,
            hand: mj.mj_body(mj.hand()),
            forcing: false,
            announced: vec![false; faults.len()],
        })
    }

    /// Phase `phase` begins at `t`: a drop waiting for it is armed (the first time only).
    pub fn entered(&mut self, phase: usize, t: f64) {
        for (_, timed) in &mut self.timed {
            if let Timed::Drop { phase: p, from } = timed
                && *p == phase
                && from.is_none()
            {
                *from = Some(t + DROP_AFTER);
            }
        }
    }

    /// Applies what is due at time `t`, before the control step reads the state; `commanded`
    /// is the gripper's last command. Gives whether the state was moved (a
    /// nudge), so the caller recomputes the derived quantities.
    pub fn apply(&mut self, t: f64, mj: &mut MujocoWorld, commanded: f64) -> bool {
        let mut moved = false;
        let mut forcing = false;
        let mut push = [0.0; 2];
        for (index, timed) in &mut self.timed {
            let report = &mut self.reports[*index];
            match *timed {
                Timed::Drop {
                    from: Some(from), ..
                } if t >= from && t < from + DROP_OPEN_FOR => {
                    if report.times.is_empty() {
                        report.times.push(t);
                    }
                    forcing = true;
                }
                Timed::Nudge {
                    qpos,
                    dof,
                    metres,
                    directions,
                    clearance,
                    at,
                } if t >= at && report.times.is_empty() => {
                    report.times.push(t);
                    let offset = nudge_offset(
                        mj.data.model(),
                        mj.data.qpos(),
                        qpos,
                        metres,
                        (directions, clearance),
                    );
                    report.detail = format!(
                        "{} moved by ({:+.3}, {:+.3}) m",
                        report.detail, offset[0], offset[1]
                    );
                    let q = mj.data.qpos_mut();
                    q[qpos] += offset[0];
                    q[qpos + 1] += offset[1];
                    mj.data.qvel_mut()[dof..dof + 6].fill(0.0);
                    moved = true;
                }
                Timed::Push { force, at } if t >= at && t < at + PUSH_FOR => {
                    if report.times.is_empty() {
                        report.times.push(t);
                    }
                    push[0] += force[0];
                    push[1] += force[1];
                }
                _ => {}
            }
        }
        if forcing || self.forcing {
            let open = mj.arm.description.gripper.open.command;
            mj.command_gripper(if forcing { open } else { commanded });
            self.forcing = forcing;
        }
        if self
            .timed
            .iter()
            .any(|(_, t)| matches!(t, Timed::Push { .. }))
        {
            let f = &mut mj.data.xfrc_applied_mut()[self.hand];
            f[0] = push[0];
            f[1] = push[1];
        }
        if moved {
            mj.data.forward();
        }
        moved
    }

    /// A fault that has acted and was not announced yet (each is, once).
    pub fn newly_acted(&mut self) -> Option<usize> {
        let i = (0..self.reports.len())
            .find(|&i| !self.announced[i] && !self.reports[i].times.is_empty())?;
        self.announced[i] = true;
        Some(i)
    }
}
