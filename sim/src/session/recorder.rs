//! What a session records as it steps — the trace, the configurations met, the lock probe,
//! video frames with the active primitives drawn — and the files it writes at the end.
//! Buffers are reserved for the longest run the options allow, so recording allocates
//! nothing per step.

use std::path::{Path, PathBuf};

use relations::primitive::AnyPrimitive;
use runtime::configuration_log::ConfigurationLog;
use runtime::flow::Controller;
use runtime::robot::Joints;
use runtime::safety::Interventions;
use runtime::trace::Trace;
use semantics::validate::{TypedAction, TypedTopology};

use super::RunError;
use super::activation::Activation;
use super::scene::SimObservation;
use crate::mujoco_world::MujocoWorld;
use crate::report::{Report, VideoReport};
use crate::video::{FPS, Markers, Video};

/// Trace rows, and the observer's samples, a simulated second.
const TRACE_HZ: f64 = 100.0;
/// Recorded configurations a simulated second.
const CONFIGURATIONS_HZ: f64 = 10.0;
/// Lock probes a simulated second.
const PROBE_HZ: f64 = 100.0;
/// Relation leaves a phase has at most, for reserving (more only costs a reallocation).
const LEAVES_RESERVED: usize = 16;

/// The moment of a step: time, steps taken, phase index.
#[derive(Clone, Copy, Debug)]
pub(super) struct Moment {
    pub time: f64,
    pub steps: u64,
    pub phase: usize,
}

/// Control steps between records of each kind, from the rates in simulated time and the
/// control period, so that a longer timestep records as often per second.
#[derive(Clone, Copy, Debug)]
struct Cadence {
    trace: u64,
    configurations: u64,
    probe: u64,
}

impl Cadence {
    fn of(dt: f64) -> Cadence {
        let every = |hz: f64| ((1.0 / (hz * dt)).round() as u64).max(1);
        Cadence {
            trace: every(TRACE_HZ),
            configurations: every(CONFIGURATIONS_HZ),
            probe: every(PROBE_HZ),
        }
    }
}

/// Recordings of one session.
pub(super) struct Recorder {
    trace: Trace,
    configurations: ConfigurationLog,
    /// (time, cosine) of the lock's and the probed relation's natural-form forces.
    pub probe: Vec<[f64; 2]>,
    video: Option<Video>,
    markers: Option<Markers>,
    video_report: VideoReport,
    cadence: Cadence,
    /// Video frames drawn so far, one per 1/FPS of simulated time.
    frames_drawn: u64,
    primitives: Vec<AnyPrimitive>,
    /// The phases' names, for the caption.
    phase_names: Vec<String>,
    /// Each phase's relations by id (events marked), for the caption.
    phase_relations: Vec<String>,
    /// The caption's two lines, rewritten each frame.
    caption: [String; 2],
    out: Option<PathBuf>,
}

impl Recorder {
    /// A recorder for a run of at most `steps` control steps of `dt`; video into `out` when
    /// asked for.
    pub fn new(
        typed: &TypedTopology,
        mj: &MujocoWorld,
        (steps, dt): (u64, f64),
        video: Option<(u32, u32)>,
        out: Option<&Path>,
    ) -> Result<Recorder, RunError> {
        let ids = typed.relations.iter().map(|r| r.id.clone()).collect();
        let cadence = Cadence::of(dt);
        let rows = (steps / cadence.trace) as usize + 1;
        let mut recorder = Recorder {
            trace: Trace::with_capacity(ids, rows, LEAVES_RESERVED),
            configurations: ConfigurationLog::with_capacity(
                (steps / cadence.configurations) as usize * LEAVES_RESERVED,
            ),
            probe: Vec::new(),
            video: None,
            markers: Markers::new(mj.data.model()),
            video_report: VideoReport::default(),
            cadence,
            frames_drawn: 0,
            primitives: Vec::with_capacity(2 * LEAVES_RESERVED),
            phase_names: typed.phases.iter().map(|(n, _)| n.clone()).collect(),
            phase_relations: typed
                .phases
                .iter()
                .map(|(_, active)| {
                    let ids: Vec<String> = active
                        .iter()
                        .map(|&i| {
                            let r = &typed.relations[i];
                            match r.action {
                                TypedAction::Gripper(c) => {
                                    format!(
                                        "{} (gripper {})",
                                        r.id,
                                        format!("{c:?}").to_lowercase()
                                    )
                                }
                                _ => r.id.clone(),
                            }
                        })
                        .collect();
                    format!("relations: {}", ids.join(", "))
                })
                .collect(),
            caption: Default::default(),
            out: out.map(Path::to_path_buf),
        };
        match (out, video) {
            (Some(dir), Some(size)) => {
                std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
                match Video::start(mj.data.model(), &dir.join("run.mp4"), size) {
                    Ok(v) => recorder.video = Some(v),
                    Err(reason) => {
                        eprintln!("video is off: {reason}");
                        recorder.video_report.off = Some(reason);
                    }
                }
            }
            _ => recorder.video_report.off = Some("not requested".into()),
        }
        Ok(recorder)
    }

    /// Reserves the probe's samples once it is known that a probe runs.
    pub fn expect_probe(&mut self, steps: u64) {
        self.probe
            .reserve((steps / self.cadence.probe) as usize + 1);
    }

    /// After a physics step.
    pub fn after_step(
        &mut self,
        mj: &mut MujocoWorld,
        controller: &Controller,
        activation: &Activation,
        at: Moment,
        (state, interventions): ((&Joints, &Joints), Interventions),
    ) {
        // A frame for every 1/FPS of simulated time, at the first step at or after it: a whole
        // number of steps per frame would make the video run fast or slow by the rounding
        // (33 steps for 33.3 ms, 17 two-millisecond steps for it).
        let frames_due = (at.time * f64::from(FPS) + 1e-6).floor() as u64;
        if frames_due > self.frames_drawn {
            self.frames_drawn = frames_due;
            self.frame(mj, controller, at);
        }
        if at.steps.is_multiple_of(self.cadence.configurations) {
            // Configurations met in execution, ten times a second, for E2 from executions.
            let obs = SimObservation(mj);
            for (leaf, &relation) in controller
                .relations
                .iter()
                .zip(&activation.relation_of_leaf)
            {
                let g = leaf.grounded();
                if let (Ok(s), Ok(r)) = (g.subject.world(&obs), g.reference.world(&obs)) {
                    self.configurations.record(
                        relation,
                        at.time,
                        s.coefficients(),
                        r.coefficients(),
                        &g.params,
                    );
                }
            }
        }
        if self.trace_due(at.steps) {
            self.trace.record(
                at.time,
                at.phase,
                state,
                controller,
                &activation.relation_of_leaf,
                interventions,
            );
        }
    }

    /// Marks an event (a fault acting, a regression) in the trace and on the plot.
    pub fn mark(&mut self, time: f64, phase: usize, text: String) {
        self.trace.mark(time, phase, text);
    }

    /// Whether a trace row, and the observer's sample, are due at this step.
    pub fn trace_due(&self, steps: u64) -> bool {
        steps.is_multiple_of(self.cadence.trace)
    }

    /// Whether a probe sample is due at this step.
    pub fn probe_due(&self, steps: u64) -> bool {
        steps.is_multiple_of(self.cadence.probe)
    }

    /// The caption: the phase and the time, then the phase's relations by id.
    fn caption(&mut self, at: Moment) {
        use std::fmt::Write as _;
        let [phase, active] = &mut self.caption;
        phase.clear();
        active.clear();
        let name = self.phase_names.get(at.phase).map_or("", String::as_str);
        // Writing into a String cannot fail.
        let _ = write!(
            phase,
            "phase `{name}` ({}/{})   t = {:.2} s",
            at.phase + 1,
            self.phase_names.len(),
            at.time
        );
        if let Some(relations) = self.phase_relations.get(at.phase) {
            active.push_str(relations);
        }
    }

    /// The caption's two lines now.
    pub fn caption_at(&mut self, at: Moment) -> [String; 2] {
        self.caption(at);
        self.caption.clone()
    }

    /// Moves the marker bodies onto the active relations' primitives.
    pub fn place_markers(&mut self, mj: &mut MujocoWorld, controller: &Controller) {
        if let Some(m) = &self.markers {
            let obs = SimObservation(mj);
            self.primitives.clear();
            self.primitives.extend(
                controller
                    .relations
                    .iter()
                    .flat_map(|l| {
                        [
                            l.grounded().subject.world(&obs).ok(),
                            l.grounded().reference.world(&obs).ok(),
                        ]
                    })
                    .flatten(),
            );
            m.place(&mut mj.data, &self.primitives);
            mj.data.forward();
        }
    }

    fn frame(&mut self, mj: &mut MujocoWorld, controller: &Controller, at: Moment) {
        if self.video.is_none() {
            return;
        }
        self.caption(at);
        self.place_markers(mj, controller);
        let Some(video) = self.video.as_mut() else {
            return;
        };
        let caption = [self.caption[0].as_str(), self.caption[1].as_str()];
        if let Err(reason) = video.frame(&mut mj.data, &caption) {
            eprintln!("video stopped: {reason}");
            self.video_report.off = Some(reason);
            self.video = None;
        }
    }

    /// Closes the video.
    pub fn finish_video(&mut self) -> VideoReport {
        if let (Some(v), Some(dir)) = (self.video.take(), &self.out) {
            match v.finish() {
                Ok(frames) => {
                    self.video_report.frames = frames;
                    self.video_report.path = Some(dir.join("run.mp4").display().to_string());
                }
                Err(reason) => self.video_report.off = Some(reason),
            }
        }
        std::mem::take(&mut self.video_report)
    }

    /// Writes `residuals.png`, `configurations.json`, `report.json` and `trace.csv` into the
    /// output directory, when there is one; fills the report's plot legend.
    pub fn write(&self, typed: &TypedTopology, report: &mut Report) -> Result<(), RunError> {
        let Some(dir) = &self.out else {
            return Ok(());
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let starts: Vec<(String, f64)> = report
            .phases
            .iter()
            .map(|p| (p.name.clone(), p.start))
            .collect();
        // A robot's run is timed by the robot's clock, not a simulator's.
        let clock = if report.robot_loop.is_some() {
            "the robot's time"
        } else {
            "simulated time"
        };
        report.plot_legend =
            crate::plot::residuals(&self.trace, &starts, clock, &dir.join("residuals.png"))
                .map_err(|e| RunError::Io("residuals.png".into(), std::io::Error::other(e)))?;
        let names = |i: usize| {
            let r = &typed.relations[i];
            let form = match &r.action {
                semantics::validate::TypedAction::Continuous { registration, .. } => {
                    registration.form.info().name
                }
                _ => "",
            };
            (form, r.id.as_str())
        };
        let write = |name: &str, bytes: &[u8]| {
            std::fs::write(dir.join(name), bytes).map_err(|e| io(&dir.join(name), e))
        };
        let configurations = self.configurations.records(names);
        write(
            "configurations.json",
            serde_json::to_string(&configurations)
                .expect("serialisable")
                .as_bytes(),
        )?;
        write(
            "report.json",
            serde_json::to_string_pretty(report)
                .expect("serialisable")
                .as_bytes(),
        )?;
        let mut csv = Vec::new();
        self.trace
            .write_csv(&mut csv)
            .map_err(|e| RunError::Io("trace.csv".into(), e))?;
        write("trace.csv", &csv)
    }
}

fn io(path: &Path, e: std::io::Error) -> RunError {
    RunError::Io(path.display().to_string(), e)
}
