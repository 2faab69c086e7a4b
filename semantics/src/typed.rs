//! A topology once validated: relations resolved against the catalog, typed, with their
//! registered forms and parameters, and phases by index — what grounding, execution and the
//! verifier read. The validator (`validate`) builds it; nothing here validates.

use relations::Kind;
use relations::registry::Registration;
use relations::vocabulary::RelationType;

use crate::topology::{GripperCommand, Topology};

/// A binding resolved against the catalog.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedBinding {
    /// Topology entity id.
    pub entity: String,
    /// Catalog name.
    pub catalog: String,
    /// Feature, or `None` for the entity's frame.
    pub feature: Option<String>,
    /// Primitive kind of the feature.
    pub kind: Kind,
}

/// What a relation does once typed.
#[derive(Clone, Debug)]
pub enum TypedAction {
    /// A continuous relation with its registered form (C_type) and parameters in SI units,
    /// in the form's parameter order, defaults filled in.
    Continuous {
        /// The registry row.
        registration: &'static Registration,
        /// Parameter values.
        params: Vec<f64>,
    },
    /// AVOID_COLLISION between two entities (realised by collision leaves).
    AvoidCollision,
    /// A gripper command.
    Gripper(GripperCommand),
}

/// One typed relation.
#[derive(Clone, Debug)]
pub struct TypedRelation {
    /// Its id.
    pub id: String,
    /// Its type.
    pub relation: RelationType,
    /// Subject (absent for events).
    pub subject: Option<ResolvedBinding>,
    /// Reference (absent for events).
    pub reference: Option<ResolvedBinding>,
    /// What it does.
    pub action: TypedAction,
}

impl TypedRelation {
    /// How the runtime treats the relation, as its form declares (`None` for events and
    /// collision avoidance, which have no form).
    pub fn behaviour(&self) -> Option<relations::Behaviour> {
        match &self.action {
            TypedAction::Continuous { registration, .. } => {
                Some(registration.form.info().behaviour)
            }
            _ => None,
        }
    }

    /// Whether the relation holds its subject's entity on the reference's body once active
    /// (its form captures the reference from the subject: a grasp kept).
    pub fn holds_subject(&self) -> bool {
        self.behaviour()
            .is_some_and(|b| b.capture == relations::Capture::ReferenceFromSubject)
    }
}

/// A validated topology.
#[derive(Clone, Debug)]
pub struct TypedTopology {
    /// The topology as written.
    pub topology: Topology,
    /// Relations in order.
    pub relations: Vec<TypedRelation>,
    /// Phases: name and indices of active relations.
    pub phases: Vec<(String, Vec<usize>)>,
}

impl ResolvedBinding {
    /// As written in the topology: `entity.feature`, or `entity` for its frame.
    pub fn describe(&self) -> String {
        match &self.feature {
            Some(f) => format!("{}.{f}", self.entity),
            None => self.entity.clone(),
        }
    }
}
