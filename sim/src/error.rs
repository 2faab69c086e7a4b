//! Why a simulated world could not be set up.

/// Why the simulator could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// MuJoCo refused the model.
    #[error("MuJoCo could not load the model: {0}")]
    Model(String),
    /// A named element is missing from the model.
    #[error("the model has no {0} `{1}`")]
    Missing(&'static str, String),
    /// A robot description that does not fit its model.
    #[error("robot `{0}` does not fit its model:\n{problems}", problems = robots::listed(.1))]
    Robot(String, Vec<robots::Problem>),
    /// A robot description that cannot be read.
    #[error(transparent)]
    Description(#[from] robots::ReadError),
    /// The scene's catalog does not say how a seed places its objects.
    #[error(
        "catalog `{0}` has no `placement`: a simulated scene gives the ranges its seeds draw initial poses from"
    )]
    NoPlacement(String),
    /// The ranges cannot keep the free objects apart by the clearance.
    #[error(
        "catalog `{0}`: 1000 draws within its `placement` ranges found no start keeping the free objects {1} m apart; widen the ranges or lower `clearance`"
    )]
    Crowded(String, f64),
}
