//! What a run is asked to do: its seed, its limits, the ablation's lock and probe, video,
//! faults and recovery.

/// Run options.
#[derive(Clone, Debug)]
pub struct RunOptions {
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
    /// A viewer watches the run (its meshes are loaded though no video is written).
    pub watched: bool,
    /// Stop with a failure after this much wall-clock time (a server's execution limit).
    pub wall_limit: Option<std::time::Duration>,
    /// With a lock: the relation whose progress it obstructs. The cosine similarity of their
    /// configuration-space natural-form forces is recorded at 100 Hz while both are active.
    pub probe: Option<String>,
    /// Faults applied to the world ([`crate::fault`]).
    pub faults: Vec<crate::fault::Fault>,
    /// Regressions the executor may make when a relation an earlier phase established is
    /// lost ([`runtime::recovery`]); 0 runs the phases strictly in order.
    pub regressions: u32,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            seed: 0,
            phase_timeout: 20.0,
            stall_time: 4.0,
            lock: None,
            lock_phase: None,
            video: true,
            video_size: crate::video::DEFAULT_SIZE,
            collision: crate::mjcf::Collision::Primitives,
            watched: false,
            wall_limit: None,
            probe: None,
            faults: Vec::new(),
            regressions: 3,
        }
    }
}
