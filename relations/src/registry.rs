//! C_type's table: `(relation type, subject kind, reference kind, mode) → form`.

use crate::dynamic::{DynForm, Registered};
use crate::forms::*;
use crate::vocabulary::RelationType;
use crate::{Kind, Sense};

macro_rules! registered {
    ($($stat:ident: $ty:ident, $m:literal;)*) => {
        $(
            #[doc = concat!("The dynamic handle of [`", stringify!($ty), "`].")]
            pub static $stat: Registered<$ty, $m> = Registered::new();
        )*

        /// Every registered form, in the order of `forms list`.
        pub fn forms() -> [&'static dyn DynForm; 14] {
            [$(&$stat),*]
        }

        /// Calls `visitor.visit::<F, M>()` for every registered form, in `forms()` order.
        pub fn visit_forms(visitor: &mut impl FormVisitor) {
            $(visitor.visit::<$ty, $m>();)*
        }
    };
}

registered! {
    LINE_PARALLELISM: LineParallelism, 3;
    LINE_COINCIDENCE: LineCoincidence, 6;
    PLANE_NORMAL_ALIGNMENT: PlaneNormalAlignment, 3;
    PLANE_COINCIDENCE: PlaneCoincidence, 4;
    DIRECTIONAL_ALIGNMENT: DirectionalAlignment, 3;
    POINT_PLANE_GAP: PointPlaneGap, 1;
    CIRCLE_INCIDENCE: CircleIncidence, 2;
    CIRCLE_TRAVERSAL: CircleTraversal, 3;
    POINT_COINCIDENCE: PointCoincidence, 3;
    FRAME_COINCIDENCE: FrameCoincidence, 6;
    LINE_TRAVERSAL: LineTraversal, 4;
    RELATIVE_POSE: RelativePose, 6;
    ARTICULATION_STATE: ArticulationState, 1;
    HANDLE_GRASP: HandleGrasp, 6;
}

/// The form with a given name.
pub fn form(name: &str) -> Option<&'static dyn DynForm> {
    forms().into_iter().find(|f| f.info().name == name)
}

/// One row of the registry.
#[derive(Clone, Copy)]
pub struct Registration {
    /// Relation type.
    pub relation: RelationType,
    /// Subject feature kind.
    pub subject: Kind,
    /// Reference feature kind.
    pub reference: Kind,
    /// Required mode value (`alignment` for ALN), if the type needs one to choose.
    pub mode: Option<&'static str>,
    /// The form.
    pub form: &'static dyn DynForm,
    /// How the form's output is used.
    pub sense: Sense,
}

impl std::fmt::Debug for Registration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {}–{}",
            self.relation.abbreviation(),
            self.subject.name(),
            self.reference.name()
        )?;
        if let Some(m) = self.mode {
            write!(f, " ({m})")?;
        }
        write!(f, " → {} [{}]", self.form.info().name, self.sense.name())
    }
}

const fn row(
    relation: RelationType,
    subject: Kind,
    reference: Kind,
    mode: Option<&'static str>,
    form: &'static dyn DynForm,
    sense: Sense,
) -> Registration {
    Registration {
        relation,
        subject,
        reference,
        mode,
        form,
        sense,
    }
}

use Kind::{Circle, Direction, Frame, Line, Plane, Point};
use RelationType::*;
use Sense::{Equality, Inequality};

/// Every registered signature.
#[rustfmt::skip] // one row per signature reads as the table it is
pub static REGISTRY: [Registration; 24] = [
    row(ReachAffordance, Frame, Frame, None, &FRAME_COINCIDENCE, Equality),
    row(ReachAffordance, Point, Point, None, &POINT_COINCIDENCE, Equality),
    row(AlignAffordances, Line, Line, Some("line_parallelism"), &LINE_PARALLELISM, Equality),
    row(AlignAffordances, Line, Line, Some("line_coincidence"), &LINE_COINCIDENCE, Equality),
    row(AlignAffordances, Plane, Plane, Some("plane_normal_alignment"), &PLANE_NORMAL_ALIGNMENT, Equality),
    row(AlignAffordances, Plane, Plane, Some("plane_coincidence"), &PLANE_COINCIDENCE, Equality),
    row(AlignAffordances, Line, Direction, Some("directional_alignment"), &DIRECTIONAL_ALIGNMENT, Equality),
    row(AlignAffordances, Point, Circle, Some("circle_incidence"), &CIRCLE_INCIDENCE, Equality),
    row(AlignAffordances, Point, Point, Some("point_coincidence"), &POINT_COINCIDENCE, Equality),
    row(AlignAffordances, Frame, Frame, Some("frame_coincidence"), &FRAME_COINCIDENCE, Equality),
    row(MaintainDirection, Line, Direction, None, &DIRECTIONAL_ALIGNMENT, Equality),
    row(MaintainDirection, Line, Line, None, &LINE_PARALLELISM, Equality),
    row(MaintainDirection, Plane, Plane, None, &PLANE_NORMAL_ALIGNMENT, Equality),
    row(EstablishContact, Point, Plane, None, &POINT_PLANE_GAP, Equality),
    row(EstablishContact, Plane, Plane, None, &PLANE_COINCIDENCE, Equality),
    row(MaintainAffordanceContact, Point, Plane, None, &POINT_PLANE_GAP, Equality),
    row(MaintainAffordanceContact, Point, Circle, None, &CIRCLE_INCIDENCE, Equality),
    row(MaintainAffordanceContact, Frame, Frame, None, &FRAME_COINCIDENCE, Equality),
    row(MaintainAffordanceContact, Line, Line, None, &HANDLE_GRASP, Equality),
    row(ClearSupport, Point, Plane, None, &POINT_PLANE_GAP, Inequality),
    row(MaintainRelativePose, Frame, Frame, None, &RELATIVE_POSE, Equality),
    row(TraverseAffordance, Point, Circle, None, &CIRCLE_TRAVERSAL, Equality),
    row(TraverseAffordance, Point, Line, None, &LINE_TRAVERSAL, Equality),
    row(ActuateAffordance, Point, Circle, None, &ARTICULATION_STATE, Equality),
];

/// Why no form was retrieved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LookupError {
    /// The type is a discrete event or handled by robot-side leaves, not by a form.
    #[error("{0} is not a geometric relation: {1}")]
    NotGeometric(&'static str, &'static str),
    /// No form for these kinds.
    #[error(
        "no registered form for {relation} with a {subject} subject and a {reference} reference; registered signatures: {available}"
    )]
    Unregistered {
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// What the type accepts.
        available: String,
    },
    /// The kinds admit several forms and the mode must choose.
    #[error("{relation} between a {subject} and a {reference} needs a mode: one of {choices}")]
    ModeRequired {
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// Valid modes.
        choices: String,
    },
    /// The mode names no form for these kinds.
    #[error(
        "mode `{mode}` is not registered for {relation} between a {subject} and a {reference}: use one of {choices}"
    )]
    UnknownMode {
        /// Mode given.
        mode: String,
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// Valid modes.
        choices: String,
    },
}

/// C_type: the registered form for a relation signature. Produces no numbers.
pub fn lookup(
    relation: RelationType,
    subject: Kind,
    reference: Kind,
    mode: Option<&str>,
) -> Result<&'static Registration, LookupError> {
    match relation {
        GripperCommand => {
            return Err(LookupError::NotGeometric(
                relation.name(),
                "a discrete event for the event executor",
            ));
        }
        AvoidCollision => {
            return Err(LookupError::NotGeometric(
                relation.name(),
                "realised by the runtime's collision leaves",
            ));
        }
        _ => {}
    }
    let of_type: Vec<&Registration> = REGISTRY.iter().filter(|r| r.relation == relation).collect();
    let rows: Vec<&&Registration> = of_type
        .iter()
        .filter(|r| r.subject == subject && r.reference == reference)
        .collect();
    let describe = |rows: &[&Registration]| {
        rows.iter()
            .map(|r| format!("{}–{}", r.subject.name(), r.reference.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if rows.is_empty() {
        return Err(LookupError::Unregistered {
            relation: relation.name(),
            subject: subject.name(),
            reference: reference.name(),
            available: describe(&of_type),
        });
    }
    let choices = || {
        rows.iter()
            .filter_map(|r| r.mode)
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (mode, rows.as_slice()) {
        (None, [only]) if only.mode.is_none() => Ok(only),
        (None, _) => Err(LookupError::ModeRequired {
            relation: relation.name(),
            subject: subject.name(),
            reference: reference.name(),
            choices: choices(),
        }),
        (Some(m), _) => rows
            .iter()
            .find(|r| {
                r.mode == Some(m)
                    || (r.mode.is_none() && rows.len() == 1 && r.form.info().name == m)
            })
            .map(|r| **r)
            .ok_or_else(|| LookupError::UnknownMode {
                mode: m.to_string(),
                relation: relation.name(),
                subject: subject.name(),
                reference: reference.name(),
                choices: if choices().is_empty() {
                    "none (this signature takes no mode)".into()
                } else {
                    choices()
                },
            }),
    }
}

/// Something that runs generic code for each registered form type (statically dispatched).
pub trait FormVisitor {
    /// Called once per form.
    fn visit<F: crate::RelationForm<M>, const M: usize>(&mut self);
}
