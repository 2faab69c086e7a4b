//! The typed semantic relations of the paper's Table I, and what each declares once:
//! whether it has a geometric form, how a form is selected for it, its sense, and whether its
//! path is directed. The relation compiler checks registrations against this table.

use crate::sense::Sense;

/// A typed semantic relation τ (named `REACH_AFFORDANCE` etc. in topologies).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum RelationType {
    /// Bring the subject to a reference affordance.
    ReachAffordance,
    /// Align paired features under the selected condition.
    AlignAffordances,
    /// Keep a body axis aligned with a reference direction.
    MaintainDirection,
    /// Bring the subject into contact with its support.
    EstablishContact,
    /// Maintain a grasp or designated surface contact.
    MaintainAffordanceContact,
    /// Move the subject clear of its support.
    ClearSupport,
    /// Preserve the relative pose captured at activation.
    MaintainRelativePose,
    /// Move a subject feature along a reference path.
    TraverseAffordance,
    /// Drive an articulation to a named target state.
    ActuateAffordance,
    /// Avoid contacts forbidden by the contact policy.
    AvoidCollision,
    /// Open or close the gripper (discrete directive).
    GripperCommand,
}

impl RelationType {
    /// All eleven, in Table I order.
    pub const ALL: [RelationType; 11] = [
        RelationType::ReachAffordance,
        RelationType::AlignAffordances,
        RelationType::MaintainDirection,
        RelationType::EstablishContact,
        RelationType::MaintainAffordanceContact,
        RelationType::ClearSupport,
        RelationType::MaintainRelativePose,
        RelationType::TraverseAffordance,
        RelationType::ActuateAffordance,
        RelationType::AvoidCollision,
        RelationType::GripperCommand,
    ];

    /// The name used in topologies (`REACH_AFFORDANCE`).
    pub fn name(self) -> &'static str {
        match self {
            RelationType::ReachAffordance => "REACH_AFFORDANCE",
            RelationType::AlignAffordances => "ALIGN_AFFORDANCES",
            RelationType::MaintainDirection => "MAINTAIN_DIRECTION",
            RelationType::EstablishContact => "ESTABLISH_CONTACT",
            RelationType::MaintainAffordanceContact => "MAINTAIN_AFFORDANCE_CONTACT",
            RelationType::ClearSupport => "CLEAR_SUPPORT",
            RelationType::MaintainRelativePose => "MAINTAIN_RELATIVE_POSE",
            RelationType::TraverseAffordance => "TRAVERSE_AFFORDANCE",
            RelationType::ActuateAffordance => "ACTUATE_AFFORDANCE",
            RelationType::AvoidCollision => "AVOID_COLLISION",
            RelationType::GripperCommand => "GRIPPER_COMMAND",
        }
    }

    /// The abbreviation of Table I (`RA`); the gripper command has none and uses its name.
    pub fn abbreviation(self) -> &'static str {
        match self {
            RelationType::ReachAffordance => "RA",
            RelationType::AlignAffordances => "ALN",
            RelationType::MaintainDirection => "MD",
            RelationType::EstablishContact => "EC",
            RelationType::MaintainAffordanceContact => "MAC",
            RelationType::ClearSupport => "CS",
            RelationType::MaintainRelativePose => "MRP",
            RelationType::TraverseAffordance => "TA",
            RelationType::ActuateAffordance => "ACT",
            RelationType::AvoidCollision => "AC",
            RelationType::GripperCommand => "GRIPPER_COMMAND",
        }
    }

    /// The meaning column of Table I.
    pub fn meaning(self) -> &'static str {
        match self {
            RelationType::ReachAffordance => "Bring the subject to a reference affordance",
            RelationType::AlignAffordances => "Align paired features under the selected condition",
            RelationType::MaintainDirection => {
                "Keep a body axis aligned with a reference direction"
            }
            RelationType::EstablishContact => "Bring the subject into contact with its support",
            RelationType::MaintainAffordanceContact => {
                "Maintain a grasp or designated surface contact"
            }
            RelationType::ClearSupport => "Move the subject clear of its support",
            RelationType::MaintainRelativePose => {
                "Preserve the relative pose captured at activation"
            }
            RelationType::TraverseAffordance => "Move a subject feature along a reference path",
            RelationType::ActuateAffordance => "Drive an articulation to a named target state",
            RelationType::AvoidCollision => "Avoid contacts forbidden by the contact policy",
            RelationType::GripperCommand => "Open or close the gripper (discrete directive)",
        }
    }

    /// Whether the relation is a discrete event rather than a continuous relation.
    pub fn is_event(self) -> bool {
        self == RelationType::GripperCommand
    }

    /// Parses a topology name or an abbreviation.
    pub fn parse(text: &str) -> Option<RelationType> {
        RelationType::ALL
            .into_iter()
            .find(|t| t.name() == text || t.abbreviation() == text)
    }
}

/// What the vocabulary declares about a relation type, once: how it selects its form, how
/// its output is used, and how its branch is fixed. Forms declare the rest (`.rel` files).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TypeSpec {
    /// Why the type has no geometric form, if it has none.
    pub not_geometric: Option<&'static str>,
    /// Whether a signature of this type is chosen by an alignment condition (`mode`).
    pub selects_by_mode: bool,
    /// How a form's output is used for this type.
    pub sense: Sense,
    /// Whether the reference is a directed path (a line from its point along its direction, a
    /// circle right-handed about its normal from its start) that the subject follows in the
    /// path's own sense: the branch is +1 rather than the nearer of the two, which is a coin
    /// toss at the start of a stroke.
    pub directed: bool,
    /// Whether what the relation establishes outlasts the task — a contact, an alignment, a
    /// direction, a state — so it is verified again once the scene has come to rest. An
    /// approach, a path, a clearance and a kept grasp end with their motion.
    pub lasting: bool,
    /// Whether the relation asks for its residual to be brought to zero and held there, so
    /// that a steady error from a constant disturbance (a load heavier than the model's) is a
    /// failure to remove: its attractor integrates the residual. A kept grasp or a kept
    /// relative pose asks only that what activation captured stays within its band — pulling
    /// it back to zero fought the hinge that turns a handle — and an inequality asks for a
    /// side, not a value.
    pub converges: bool,
    /// Whether, once it holds, its subject rests on nothing: what the hand carries then hangs
    /// from the hand alone, so the arm can weigh it.
    pub frees_subject: bool,
}

const fn spec(sense: Sense, selects_by_mode: bool, directed: bool) -> TypeSpec {
    TypeSpec {
        not_geometric: None,
        selects_by_mode,
        sense,
        directed,
        lasting: true,
        converges: matches!(sense, Sense::Equality),
        frees_subject: false,
    }
}

const fn kept(spec: TypeSpec) -> TypeSpec {
    TypeSpec {
        converges: false,
        ..spec
    }
}

const fn passing(spec: TypeSpec) -> TypeSpec {
    TypeSpec {
        lasting: false,
        ..spec
    }
}

impl RelationType {
    /// The type's declared properties (Table I, with what the paper leaves to the executor).
    pub const fn spec(self) -> TypeSpec {
        use Sense::{Equality, Inequality};
        match self {
            RelationType::AlignAffordances => spec(Equality, true, false),
            RelationType::ClearSupport => TypeSpec {
                frees_subject: true,
                ..passing(spec(Inequality, false, false))
            },
            RelationType::ReachAffordance => passing(spec(Equality, false, false)),
            RelationType::MaintainRelativePose => kept(passing(spec(Equality, false, false))),
            RelationType::TraverseAffordance => passing(spec(Equality, false, true)),
            RelationType::ActuateAffordance => spec(Equality, false, true),
            RelationType::AvoidCollision => TypeSpec {
                not_geometric: Some("realised by the runtime's collision leaves"),
                ..kept(passing(spec(Equality, false, false)))
            },
            RelationType::GripperCommand => TypeSpec {
                not_geometric: Some("a discrete event for the event executor"),
                ..kept(passing(spec(Equality, false, false)))
            },
            RelationType::MaintainDirection | RelationType::EstablishContact => {
                spec(Equality, false, false)
            }
            RelationType::MaintainAffordanceContact => kept(spec(Equality, false, false)),
        }
    }

    /// The type a topology name denotes, exactly (`REACH_AFFORDANCE`).
    pub fn from_name(text: &str) -> Option<RelationType> {
        RelationType::ALL.into_iter().find(|t| t.name() == text)
    }
}
