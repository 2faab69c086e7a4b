//! The typed semantic relations of the paper's Table I.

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
