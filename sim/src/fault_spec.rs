//! Faults declared per run: the world not cooperating. Each is written as one `--fault` spec,
//! parsed here with one-line errors naming the part that is wrong, checked against the
//! topology and catalog, and applied by the session ([`crate::session`]), seeded by the run.
//!
//! | spec | what happens |
//! |---|---|
//! | `drop@PHASE` | 0.1 s after PHASE is first entered, the fingers are forced open for 0.3 s |
//! | `nudge:ENTITY:METRES@SECONDS` | at that time the entity is moved sideways by that distance |
//! | `push:NEWTONS@SECONDS` | a horizontal force on the hand for 0.2 s |
//! | `noise:MM,DEG` | Gaussian error on every perceived object pose (σ per axis) |
//! | `mass:ENTITY:FACTOR` | the simulated body is heavier or lighter; the controller's is not |
//! | `friction:FACTOR` | every simulated contact's sliding friction is scaled |
//! | `table:METRES` | the scene's fixtures, and what rests on them, are that much higher (or, negative, lower) than the scene file says; the controller believes the file |
//!
//! `HELD` as the ENTITY of `mass` or `nudge` names what the topology holds: every object its
//! grasps take and every fixture part they grip, so one spec fits every family.
//!
//! ```
//! use sim::fault_spec::Fault;
//!
//! let f: Fault = "nudge:red_block:0.05@2.0".parse().unwrap();
//! assert_eq!(f.to_string(), "nudge:red_block:0.05@2");
//! let e = "push:ten@2".parse::<Fault>().unwrap_err();
//! assert_eq!(e.to_string(), "fault `push:ten@2`: NEWTONS `ten` is not a number");
//! ```

use std::fmt;
use std::str::FromStr;

use semantics::catalog::{Catalog, EntityKind};
use semantics::validate::TypedTopology;
use serde::{Serialize, Serializer};

/// How long `drop` holds the fingers open (s).
pub const DROP_OPEN_FOR: f64 = 0.3;
/// How long after its phase begins `drop` opens them (s).
pub const DROP_AFTER: f64 = 0.1;
/// How long `push` pushes (s).
pub const PUSH_FOR: f64 = 0.2;

/// One fault.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The fingers are forced open shortly after the named phase first begins.
    Drop {
        /// Phase name.
        phase: String,
    },
    /// An entity is moved sideways.
    Nudge {
        /// Topology entity id or catalog name.
        entity: String,
        /// Distance (m).
        metres: f64,
        /// Simulated time (s).
        at: f64,
    },
    /// A horizontal force on the hand for [`PUSH_FOR`].
    Push {
        /// Force (N).
        newtons: f64,
        /// Simulated time (s).
        at: f64,
    },
    /// Gaussian error on perceived object poses.
    Noise {
        /// Position σ per axis (mm).
        mm: f64,
        /// Rotation σ per axis (degrees).
        deg: f64,
    },
    /// The simulated mass of an entity's body is scaled.
    Mass {
        /// Topology entity id or catalog name.
        entity: String,
        /// Scale (> 0).
        factor: f64,
    },
    /// Every simulated sliding friction coefficient is scaled.
    Friction {
        /// Scale (> 0).
        factor: f64,
    },
    /// The fixtures and what rests on them are higher than the scene file says.
    Table {
        /// Height offset (m), negative for lower.
        metres: f64,
    },
}

/// The ENTITY that names whatever the topology holds.
pub const HELD: &str = "HELD";

/// A spec that does not parse, or names what the scene does not have.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("fault `{spec}`: {what}")]
pub struct FaultError {
    /// The spec as given.
    pub spec: String,
    /// What is wrong, naming the part.
    pub what: String,
}

const FORMS: &str = "drop@PHASE, nudge:ENTITY:METRES@SECONDS, push:NEWTONS@SECONDS, \
                     noise:MM,DEG, mass:ENTITY:FACTOR, friction:FACTOR, table:METRES";

impl FromStr for Fault {
    type Err = FaultError;

    fn from_str(spec: &str) -> Result<Fault, FaultError> {
        let error = |what: String| FaultError {
            spec: spec.to_string(),
            what,
        };
        let (kind, rest) = spec
            .split_once([':', '@'])
            .ok_or_else(|| error(format!("expected one of {FORMS}")))?;
        let number = |part: &str, text: &str| -> Result<f64, FaultError> {
            match text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(error(format!("{part} `{text}` is not a number"))),
            }
        };
        let positive = |part: &str, text: &str| -> Result<f64, FaultError> {
            let v = number(part, text)?;
            if v > 0.0 {
                Ok(v)
            } else {
                Err(error(format!("{part} must be positive, not {text}")))
            }
        };
        let non_negative = |part: &str, text: &str| -> Result<f64, FaultError> {
            let v = number(part, text)?;
            if v >= 0.0 {
                Ok(v)
            } else {
                Err(error(format!("{part} must not be negative, not {text}")))
            }
        };
        let timed = |rest: &str, form: &str| -> Result<(String, String), FaultError> {
            rest.split_once('@')
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .ok_or_else(|| error(format!("expected {form} (the time after `@`)")))
        };
        let separator = &spec[kind.len()..kind.len() + 1];
        let expect = |sep: &str, form: &str| {
            if separator == sep {
                Ok(())
            } else {
                Err(error(format!("expected {form}")))
            }
        };
        let nonempty = |part: &str, text: &str| -> Result<String, FaultError> {
            if text.is_empty() {
                Err(error(format!("{part} is empty")))
            } else {
                Ok(text.to_string())
            }
        };
        match kind {
            "drop" => {
                expect("@", "drop@PHASE")?;
                Ok(Fault::Drop {
                    phase: nonempty("PHASE", rest)?,
                })
            }
            "nudge" => {
                expect(":", "nudge:ENTITY:METRES@SECONDS")?;
                let (head, at) = timed(rest, "nudge:ENTITY:METRES@SECONDS")?;
                let (entity, metres) = head
                    .split_once(':')
                    .ok_or_else(|| error("expected nudge:ENTITY:METRES@SECONDS".into()))?;
                Ok(Fault::Nudge {
                    entity: nonempty("ENTITY", entity)?,
                    metres: non_negative("METRES", metres)?,
                    at: non_negative("SECONDS", &at)?,
                })
            }
            "push" => {
                expect(":", "push:NEWTONS@SECONDS")?;
                let (newtons, at) = timed(rest, "push:NEWTONS@SECONDS")?;
                Ok(Fault::Push {
                    newtons: non_negative("NEWTONS", &newtons)?,
                    at: non_negative("SECONDS", &at)?,
                })
            }
            "noise" => {
                expect(":", "noise:MM,DEG")?;
                let (mm, deg) = rest
                    .split_once(',')
                    .ok_or_else(|| error("expected noise:MM,DEG".into()))?;
                Ok(Fault::Noise {
                    mm: non_negative("MM", mm)?,
                    deg: non_negative("DEG", deg)?,
                })
            }
            "mass" => {
                expect(":", "mass:ENTITY:FACTOR")?;
                let (entity, factor) = rest
                    .split_once(':')
                    .ok_or_else(|| error("expected mass:ENTITY:FACTOR".into()))?;
                Ok(Fault::Mass {
                    entity: nonempty("ENTITY", entity)?,
                    factor: positive("FACTOR", factor)?,
                })
            }
            "friction" => {
                expect(":", "friction:FACTOR")?;
                Ok(Fault::Friction {
                    factor: positive("FACTOR", rest)?,
                })
            }
            "table" => {
                expect(":", "table:METRES")?;
                Ok(Fault::Table {
                    metres: number("METRES", rest)?,
                })
            }
            other => Err(error(format!(
                "unknown fault `{other}`; expected one of {FORMS}"
            ))),
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Drop { phase } => write!(f, "drop@{phase}"),
            Fault::Nudge { entity, metres, at } => write!(f, "nudge:{entity}:{metres}@{at}"),
            Fault::Push { newtons, at } => write!(f, "push:{newtons}@{at}"),
            Fault::Noise { mm, deg } => write!(f, "noise:{mm},{deg}"),
            Fault::Mass { entity, factor } => write!(f, "mass:{entity}:{factor}"),
            Fault::Friction { factor } => write!(f, "friction:{factor}"),
            Fault::Table { metres } => write!(f, "table:{metres}"),
        }
    }
}

impl Serialize for Fault {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl Fault {
    /// The fault's kind, as its spec begins.
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::Drop { .. } => "drop",
            Fault::Nudge { .. } => "nudge",
            Fault::Push { .. } => "push",
            Fault::Noise { .. } => "noise",
            Fault::Mass { .. } => "mass",
            Fault::Friction { .. } => "friction",
            Fault::Table { .. } => "table",
        }
    }

    /// Its size, the number a sweep varies: metres, newtons, millimetres, a factor; `None`
    /// for `drop`.
    pub fn magnitude(&self) -> Option<f64> {
        match self {
            Fault::Drop { .. } => None,
            Fault::Nudge { metres, .. } => Some(*metres),
            Fault::Push { newtons, .. } => Some(*newtons),
            Fault::Noise { mm, .. } => Some(*mm),
            Fault::Mass { factor, .. } | Fault::Friction { factor } => Some(*factor),
            Fault::Table { metres } => Some(*metres),
        }
    }

    /// The same fault with its size set to `m` (`noise` keeps its ratio of degrees to
    /// millimetres); an error for `drop`, which has none, or for a size the fault refuses.
    pub fn with_magnitude(&self, m: f64) -> Result<Fault, FaultError> {
        let mut f = self.clone();
        let error = |what: String| FaultError {
            spec: self.to_string(),
            what,
        };
        let signed = matches!(f, Fault::Table { .. });
        if !m.is_finite() || (m < 0.0 && !signed) {
            return Err(error(format!(
                "magnitude {m} must be a non-negative number"
            )));
        }
        match &mut f {
            Fault::Drop { .. } => return Err(error("`drop` has no magnitude to vary".into())),
            Fault::Nudge { metres, .. } => *metres = m,
            Fault::Push { newtons, .. } => *newtons = m,
            Fault::Noise { mm, deg } => {
                *deg = if *mm > 0.0 { *deg * m / *mm } else { *deg };
                *mm = m;
            }
            Fault::Mass { factor, .. } | Fault::Friction { factor } => {
                if m <= 0.0 {
                    return Err(error(format!("factor {m} must be positive")));
                }
                *factor = m;
            }
            Fault::Table { metres } => *metres = m,
        }
        Ok(f)
    }

    /// The catalog name of the entity the fault names (a topology id or a catalog name), or
    /// why it cannot be faulted: it must exist and be a movable object.
    pub fn entity<'c>(
        name: &str,
        typed: &TypedTopology,
        catalog: &'c Catalog,
    ) -> Result<&'c str, String> {
        let by_id = typed
            .topology
            .entities
            .iter()
            .find(|e| e.id == name)
            .map(|e| e.catalog.as_str());
        let catalog_name = by_id.unwrap_or(name);
        let Some((key, entity)) = catalog.entities.get_key_value(catalog_name) else {
            let mut known: Vec<&str> = typed
                .topology
                .entities
                .iter()
                .map(|e| e.id.as_str())
                .collect();
            known.sort_unstable();
            return Err(format!(
                "ENTITY `{name}` is neither an entity of the topology ({}) nor of the catalog",
                known.join(", ")
            ));
        };
        if entity.kind != EntityKind::Object || entity.body.is_none() {
            return Err(format!(
                "ENTITY `{name}` is not a movable object with a body"
            ));
        }
        Ok(key.as_str())
    }

    /// The catalog names of the entities the fault names: [`Fault::entity`]'s one, or for
    /// [`HELD`] everything the topology holds (objects its grasps take, fixture parts they
    /// grip), in the order of the catalog; none when it holds nothing.
    pub fn entities<'c>(
        name: &str,
        typed: &TypedTopology,
        catalog: &'c Catalog,
    ) -> Result<Vec<&'c str>, String> {
        if name != HELD {
            return Fault::entity(name, typed, catalog).map(|e| vec![e]);
        }
        let carry = semantics::carry::Carry::of(typed, catalog);
        let held: std::collections::BTreeSet<&String> = carry.phases.iter().flatten().collect();
        Ok(catalog
            .entities
            .iter()
            .filter(|(name, e)| held.contains(name) && e.body.is_some())
            .map(|(name, _)| name.as_str())
            .collect())
    }

    /// Checks the fault against the topology and catalog it will run with.
    pub fn check(&self, typed: &TypedTopology, catalog: &Catalog) -> Result<(), FaultError> {
        let error = |what: String| FaultError {
            spec: self.to_string(),
            what,
        };
        match self {
            Fault::Drop { phase } if !typed.phases.iter().any(|(n, _)| n == phase) => {
                let names: Vec<&str> = typed.phases.iter().map(|(n, _)| n.as_str()).collect();
                Err(error(format!(
                    "PHASE `{phase}` is not a phase of the topology ({})",
                    names.join(", ")
                )))
            }
            Fault::Nudge { entity, .. } | Fault::Mass { entity, .. } => {
                Fault::entities(entity, typed, catalog)
                    .map(|_| ())
                    .map_err(error)
            }
            _ => Ok(()),
        }
    }
}
