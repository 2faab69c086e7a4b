//! C_ground: a typed relation + the catalog + the scene at activation → a grounded task map
//! T_γ = (Γ_γ, X_s⁰, X_r⁰, z_γ).
//!
//! Each operand becomes a primitive in the local frame of the body that carries it. A held
//! object's features are carried by the hand that holds it, with the relative pose captured
//! when a relation whose form declares `capture R = S` activates, so relations on them act
//! through the arm. The branch z is the one with the smaller initial residual, held for the
//! interval, except on directed paths (the vocabulary's `directed`), which go their own way.

use std::collections::HashMap;

use nalgebra::Isometry3;
use relations::dynamic::{DynEvaluation, DynForm, FormError};
use relations::primitive::{AnyPrimitive, Frame};
use relations::registry::Registration;
use relations::{Capture, Sign, Twist};

use semantics::catalog::Catalog;
use semantics::validate::{ResolvedBinding, TypedAction, TypedRelation};

/// Poses of bodies at a moment (world frame).
pub trait Observation {
    /// The pose of a simulator body, if it is observed.
    fn pose(&self, body: &str) -> Option<Isometry3<f64>>;
}

impl Observation for HashMap<String, Isometry3<f64>> {
    fn pose(&self, body: &str) -> Option<Isometry3<f64>> {
        self.get(body).copied()
    }
}

/// A primitive in the frame of the body that carries it.
#[derive(Clone, Debug, PartialEq)]
pub struct Carried {
    /// The carrying body; `None` for the world frame.
    pub body: Option<String>,
    /// The primitive in that body's frame.
    pub local: AnyPrimitive,
}

impl Carried {
    /// The primitive in the world frame.
    pub fn world(&self, obs: &impl Observation) -> Result<AnyPrimitive, GroundError> {
        match &self.body {
            None => Ok(self.local.clone()),
            Some(b) => Ok(self.local.transformed(
                &obs.pose(b)
                    .ok_or_else(|| GroundError::Unobserved(b.clone()))?,
            )),
        }
    }
}

/// Why a relation could not be grounded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GroundError {
    /// A body is missing from the observation.
    #[error("body `{0}` is not in the observation")]
    Unobserved(String),
    /// A catalog entry or feature vanished or is degenerate.
    #[error("`{0}` cannot be grounded: {1}")]
    Operand(String, String),
    /// The relation has no geometric form.
    #[error("relation `{0}` is not a continuous geometric relation")]
    NotGeometric(String),
    /// The form refused the operands.
    #[error("relation `{0}`: {1}")]
    Form(String, String),
    /// The initial residual is not finite.
    #[error("relation `{0}` has a non-finite residual at activation")]
    NotFinite(String),
}

/// Objects held by robot links: catalog name → (link body, pose of the object in the link frame).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Holds(pub HashMap<String, (String, Isometry3<f64>)>);

/// A grounded task map.
#[derive(Clone, Debug)]
pub struct GroundedRelation {
    /// Relation id.
    pub id: String,
    /// The registered form and sense.
    pub registration: &'static Registration,
    /// Subject primitive and carrier.
    pub subject: Carried,
    /// Reference primitive and carrier.
    pub reference: Carried,
    /// Branch state z, fixed at activation.
    pub branch: Sign,
    /// Parameter values (SI), then the state of each of the form's `unwrap` sites: the angle
    /// it had when last wound (zero at grounding), the progress branch the run holds.
    pub params: Vec<f64>,
}

impl GroundedRelation {
    /// Value, local Jacobians and curvature (at rest) for the observed poses.
    pub fn evaluate(&self, obs: &impl Observation) -> Result<DynEvaluation, GroundError> {
        let (s, r) = (self.subject.world(obs)?, self.reference.world(obs)?);
        let zero = Twist::zeros();
        self.registration
            .form
            .evaluate(&s, &r, self.branch, &self.params, &zero, &zero)
            .map_err(|e| GroundError::Form(self.id.clone(), e.to_string()))
    }

    /// Whether the completion predicate holds for the observed poses.
    pub fn complete(&self, obs: &impl Observation) -> Result<bool, GroundError> {
        let e = self.evaluate(obs)?;
        self.registration
            .form
            .complete(e.value(), &self.params, self.registration.sense)
            .map_err(|err| GroundError::Form(self.id.clone(), err.to_string()))?
            .ok_or_else(|| {
                GroundError::Form(
                    self.id.clone(),
                    "the form has no predicate for its registered sense".into(),
                )
            })
    }
}

fn carried(
    b: &ResolvedBinding,
    catalog: &Catalog,
    obs: &impl Observation,
    holds: &Holds,
) -> Result<Carried, GroundError> {
    let entry = catalog
        .entities
        .get(&b.catalog)
        .ok_or_else(|| GroundError::Operand(b.entity.clone(), "not in the catalog".into()))?;
    let local = entry
        .feature_primitive(b.feature.as_deref())
        .ok_or_else(|| {
            GroundError::Operand(
                b.entity.clone(),
                format!("feature {:?} is missing or degenerate", b.feature),
            )
        })?;
    if let Some((link, object_in_link)) = holds.0.get(&b.catalog) {
        // Carried by the hand that holds it.
        return Ok(Carried {
            body: Some(link.clone()),
            local: local.transformed(object_in_link),
        });
    }
    match &entry.body {
        None => Ok(Carried { body: None, local }),
        Some(body) => {
            obs.pose(body)
                .ok_or_else(|| GroundError::Unobserved(body.clone()))?;
            Ok(Carried {
                body: Some(body.clone()),
                local,
            })
        }
    }
}

/// An operand on its own body, as the catalog places it (what the world shows, whoever holds
/// the entity).
pub fn place(
    b: &ResolvedBinding,
    catalog: &Catalog,
    obs: &impl Observation,
) -> Result<Carried, GroundError> {
    carried(b, catalog, obs, &Holds::default())
}

/// Grounds one continuous relation at activation, capturing what its form declares. A form
/// that captures its reference from its subject (a grasp kept) also records the hold in
/// `holds`, so later groundings carry the object's features with the link.
pub fn ground(
    relation: &TypedRelation,
    catalog: &Catalog,
    obs: &impl Observation,
    holds: &mut Holds,
) -> Result<GroundedRelation, GroundError> {
    let TypedAction::Continuous {
        registration,
        params,
    } = &relation.action
    else {
        return Err(GroundError::NotGeometric(relation.id.clone()));
    };
    let (Some(sb), Some(rb)) = (&relation.subject, &relation.reference) else {
        return Err(GroundError::NotGeometric(relation.id.clone()));
    };
    let capture = registration.form.info().behaviour.capture;
    let (subject, reference) = if capture == Capture::ReferenceFromSubject {
        // The subject stays on its own body (its residual measures slip); the reference is the
        // subject as it is at activation, expressed in and carried by the reference's body,
        // and the subject's entity is held by that body from now on.
        let mut unheld = holds.clone();
        unheld.0.remove(&sb.catalog);
        let subject = carried(sb, catalog, obs, &unheld)?;
        let reference_body = carried(rb, catalog, obs, &unheld)?.body;
        let subject_world = subject.world(obs)?;
        let link_pose = match &reference_body {
            Some(b) => obs
                .pose(b)
                .ok_or_else(|| GroundError::Unobserved(b.clone()))?,
            None => Isometry3::identity(),
        };
        let reference = Carried {
            body: reference_body.clone(),
            local: subject_world.transformed(&link_pose.inverse()),
        };
        if let (Some(link), Some(object_body)) = (
            &reference_body,
            catalog
                .entities
                .get(&sb.catalog)
                .and_then(|e| e.body.clone()),
        ) {
            let object_pose = obs
                .pose(&object_body)
                .ok_or_else(|| GroundError::Unobserved(object_body.clone()))?;
            holds.0.insert(
                sb.catalog.clone(),
                (link.clone(), link_pose.inverse() * object_pose),
            );
        }
        (subject, reference)
    } else {
        let mut subject = carried(sb, catalog, obs, holds)?;
        let reference = carried(rb, catalog, obs, holds)?;
        if capture == Capture::SubjectFromReference
            && let Some(body) = &subject.body
        {
            // The subject is the reference as it is now, carried by the subject's body: a grasp
            // is maintained as it was made.
            let pose = obs
                .pose(body)
                .ok_or_else(|| GroundError::Unobserved(body.clone()))?;
            subject.local = reference.world(obs)?.transformed(&pose.inverse());
        }
        (subject, reference)
    };
    let (s, r) = (subject.world(obs)?, reference.world(obs)?);
    let branch = if relation.relation.spec().directed {
        // A directed path is followed its own way, not whichever is nearer (a coin toss at
        // the start of a stroke); a named state is a joint value, measured about the swing
        // circle's normal, which the catalog aligns with the joint axis, so a door is never
        // driven into its stop.
        Sign::Plus
    } else {
        smaller_branch(registration.form, &s, &r, params).map_err(|e| match e {
            BranchError::Form(e) => GroundError::Form(relation.id.clone(), e.to_string()),
            BranchError::NotFinite => GroundError::NotFinite(relation.id.clone()),
        })?
    };
    // The windings start at zero: the first angle of each `unwrap` site lies in (−π, π].
    let mut params = params.clone();
    params.resize(registration.form.info().state_len(), 0.0);
    Ok(GroundedRelation {
        id: relation.id.clone(),
        registration,
        subject,
        reference,
        branch,
        params,
    })
}

/// Why no branch could be chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum BranchError {
    /// The form refused the operands.
    Form(FormError),
    /// A residual is not finite.
    NotFinite,
}

/// The branch with the smaller initial residual |x|² (`Plus` for forms without a branch),
/// as grounding fixes it for the interval.
pub fn smaller_branch(
    form: &dyn DynForm,
    s: &AnyPrimitive,
    r: &AnyPrimitive,
    params: &[f64],
) -> Result<Sign, BranchError> {
    let zero = Twist::zeros();
    let residual = |z: Sign| -> Result<f64, BranchError> {
        let e = form
            .evaluate(s, r, z, params, &zero, &zero)
            .map_err(BranchError::Form)?;
        let norm = e.value().iter().map(|x| x * x).sum::<f64>();
        if norm.is_finite() {
            Ok(norm)
        } else {
            Err(BranchError::NotFinite)
        }
    };
    let plus = residual(Sign::Plus)?;
    if form.info().branch.is_none() {
        return Ok(Sign::Plus);
    }
    Ok(if plus <= residual(Sign::Minus)? {
        Sign::Plus
    } else {
        Sign::Minus
    })
}

/// The frame of a body as a primitive (for tests and tools).
pub fn body_frame(pose: &Isometry3<f64>) -> AnyPrimitive {
    AnyPrimitive::Frame(Frame::from_isometry(pose))
}
