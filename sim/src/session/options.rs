//! What a run is asked to do: its seed, its limits, the ablation's lock and probe, video,
//! faults and recovery.

/// Run options.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The robot: a shipped robot's name or a description file's path.
    pub robot: String,
    /// Seed of the objects' initial positions and yaw.
    pub seed: u64,
    /// Longest a phase may take (s).
    pub phase_timeout: f64,
    /// Stall window (s).
    pub stall_time: f64,
    /// Lock a coordinate the named relation leaves free, at its value when the relation's
    /// phase activates (the paper's coordinate-lock ablation).
    pub lock: Option<(String, runtime::lock::LockCoordinate)>,
    /// Apply the lock only in this phase (every phase with the relation when `None`).
    pub lock_phase: Option<String>,
    /// Render `run.mp4` into the output directory.
    pub video: bool,
    /// Its frame size (width, height) in pixels.
    pub video_size: (u32, u32),
    /// What the robot collides with.
    pub collision: crate::mjcf::Collision,
    /// The physics step, which is also the control period.
    pub timestep: Timestep,
    /// A viewer watches the run (its meshes are loaded though no video is written).
    pub watched: bool,
    /// Stop with a failure after this much wall-clock time (a server's execution limit).
    pub wall_limit: Option<std::time::Duration>,
    /// With a lock: the relation whose progress it obstructs. The cosine similarity of their
    /// configuration-space natural-form forces is recorded at 100 Hz while both are active.
    pub probe: Option<String>,
    /// Faults applied to the world ([`crate::fault_spec`]).
    pub faults: Vec<crate::fault_spec::Fault>,
    /// Regressions the executor may make when a relation an earlier phase established is
    /// lost ([`runtime::recovery`]); 0 runs the phases strictly in order.
    pub regressions: u32,
}

/// The robot a run drives when none is named: the Panda.
pub fn default_robot() -> String {
    robots::DEFAULT.into()
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            robot: default_robot(),
            seed: 0,
            phase_timeout: 20.0,
            stall_time: 4.0,
            lock: None,
            lock_phase: None,
            video: true,
            video_size: crate::video::DEFAULT_SIZE,
            collision: crate::mjcf::Collision::Primitives,
            timestep: Timestep::default(),
            watched: false,
            wall_limit: None,
            probe: None,
            faults: Vec::new(),
            regressions: 3,
        }
    }
}

/// The physics step and control period (s): 1 ms unless asked otherwise.
///
/// A longer step simulates faster and less faithfully. Its bound is the model's stiffest time
/// constant: the grasp contacts' 4 ms, which MuJoCo (its `refsafe` flag) would silently
/// lengthen to two steps beyond 2 ms, softening every grasp. At 2 ms `mj_step` costs about as
/// much as at 1 ms, so a run is about twice as fast; but the fingers' joint equality's 2 ms
/// time constant is lengthened to 4 ms, and in `table reuse --seeds 20` two of 140 runs lost
/// their object from the grasp (1 ms: 140/140).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Timestep(f64);

/// A timestep outside [`Timestep::SHORTEST`]..=[`Timestep::LONGEST`], or not a number.
#[derive(Debug, thiserror::Error)]
#[error(
    "timestep `{0}`: expected seconds from {short} to {long} (the grasp contacts' 4 ms time constant must span two steps)",
    short = Timestep::SHORTEST,
    long = Timestep::LONGEST
)]
pub struct TimestepError(pub String);

impl Timestep {
    /// The shortest step accepted (s): ten times finer than the default.
    pub const SHORTEST: f64 = 1e-4;
    /// The longest step accepted (s): half the grasp contacts' time constant.
    pub const LONGEST: f64 = 2e-3;

    /// `seconds`, when within the bounds.
    pub fn new(seconds: f64) -> Result<Timestep, TimestepError> {
        if (Self::SHORTEST..=Self::LONGEST).contains(&seconds) {
            Ok(Timestep(seconds))
        } else {
            Err(TimestepError(seconds.to_string()))
        }
    }

    /// The step in seconds.
    pub fn seconds(self) -> f64 {
        self.0
    }
}

impl Default for Timestep {
    fn default() -> Self {
        Timestep(1e-3)
    }
}

/// In seconds, as it is given on the command line.
impl std::fmt::Display for Timestep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::str::FromStr for Timestep {
    type Err = TimestepError;

    fn from_str(text: &str) -> Result<Timestep, TimestepError> {
        let seconds = text
            .trim()
            .parse::<f64>()
            .map_err(|_| TimestepError(text.to_string()))?;
        Timestep::new(seconds).map_err(|_| TimestepError(text.to_string()))
    }
}

impl TryFrom<f64> for Timestep {
    type Error = TimestepError;

    fn try_from(seconds: f64) -> Result<Timestep, TimestepError> {
        Timestep::new(seconds)
    }
}

impl From<Timestep> for f64 {
    fn from(t: Timestep) -> f64 {
        t.0
    }
}

#[cfg(test)]
mod tests {
    use super::Timestep;

    #[test]
    fn a_timestep_is_accepted_within_its_bounds_and_refused_with_what_was_given() {
        assert_eq!("0.002".parse::<Timestep>().unwrap().seconds(), 0.002);
        assert_eq!(" 0.0001 ".parse::<Timestep>().unwrap().seconds(), 1e-4);
        for bad in ["0.0021", "0", "-0.001", "NaN", "inf", "1ms", ""] {
            let e = bad.parse::<Timestep>().unwrap_err().to_string();
            assert!(
                e.contains(&format!("`{bad}`")) && e.contains("0.002"),
                "{e}"
            );
        }
        let json: Result<Timestep, _> = serde_json::from_str("0.01");
        assert!(
            json.is_err(),
            "a shard's params cannot carry an unchecked step"
        );
        assert_eq!(
            serde_json::to_string(&Timestep::default()).unwrap(),
            "0.001"
        );
    }
}
