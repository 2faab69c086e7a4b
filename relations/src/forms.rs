//! The registered relation forms. Each is one `.rel` file under `forms/`, expanded at build
//! time into straight-line code; see `relations-dsl/README.md` for the language.

use crate::relation_form;

/// Line parallelism (rank 2).
#[relation_form("forms/line_parallelism.rel")]
pub struct LineParallelism;

/// Line coincidence (rank 4).
#[relation_form("forms/line_coincidence.rel")]
pub struct LineCoincidence;

/// Plane-normal alignment (rank 2).
#[relation_form("forms/plane_normal_alignment.rel")]
pub struct PlaneNormalAlignment;

/// Plane coincidence with target gap (rank 3).
#[relation_form("forms/plane_coincidence.rel")]
pub struct PlaneCoincidence;

/// Directional alignment of a line with a direction (rank 2).
#[relation_form("forms/directional_alignment.rel")]
pub struct DirectionalAlignment;

/// Signed point–plane gap or contact (rank 1).
#[relation_form("forms/point_plane_gap.rel")]
pub struct PointPlaneGap;

/// Point–circle incidence (rank 2).
#[relation_form("forms/circle_incidence.rel")]
pub struct CircleIncidence;

/// Point–circle traversal with progress (rank 3).
#[relation_form("forms/circle_traversal.rel")]
pub struct CircleTraversal;

/// Point coincidence (rank 3).
#[relation_form("forms/point_coincidence.rel")]
pub struct PointCoincidence;

/// Frame coincidence / relative pose (rank 6).
#[relation_form("forms/frame_coincidence.rel")]
pub struct FrameCoincidence;

/// Relative pose held since activation, with a grasp-slip completion predicate (rank 6).
#[relation_form("forms/relative_pose.rel")]
pub struct RelativePose;

/// A grasp on a bar handle held, with a grasp-tolerance completion predicate (rank 4).
#[relation_form("forms/handle_grasp.rel")]
pub struct HandleGrasp;

/// An articulation driven to a named state along its swing circle (rank 1: arc progress).
#[relation_form("forms/articulation_state.rel")]
pub struct ArticulationState;

/// Point–line traversal with progress (rank 3).
#[relation_form("forms/line_traversal.rel")]
pub struct LineTraversal;
