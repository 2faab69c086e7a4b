//! The end of a run: the video closed, the scene left to come to rest, the relations the
//! task leaves in place verified, the scene's measures evaluated, the verdict and the report.

use std::collections::BTreeMap;

use runtime::ground::Observation;

use super::scene::SimObservation;
use super::{Ending, RunError, Session};
use crate::observer::Track;
use crate::plant::{Plant, Simulated};
use crate::report::{Report, Timing};

impl Session<'_> {
    /// Ends the run in simulation (stepping on to the end first if it has not ended), lets
    /// the scene come to rest when the phases finished, verifies, and writes the output files.
    pub fn finish(self) -> Result<(Report, Track), RunError> {
        self.finish_on(&mut Simulated)
    }

    /// [`Session::finish`] on `plant`, which also holds the arm while the scene comes to rest
    /// and gives its loop's account to the report.
    pub fn finish_on(mut self, plant: &mut dyn Plant) -> Result<(Report, Track), RunError> {
        if self.ended.is_none() {
            self.run_to_end_on(plant, |_, _| {})?;
        }
        let video = self.recorder.finish_video();
        if let Some((time, text)) = self.weighing.unmarked() {
            self.recorder.mark(time, self.executor.current(), text);
        }
        self.weighed.extend(self.weighing.release());
        let final_poses = self.object_poses();
        let duration = self.time;
        let finished = self.ended == Some(Ending::Finished);
        // Let what was released come to rest before verifying what the task leaves in place.
        let rest = finished.then(|| {
            let rest =
                crate::settle::settle(&mut self.mj, plant, &mut self.observer, &mut self.time);
            if rest.at_rest {
                self.verifier.at_rest(self.time, &SimObservation(&self.mj));
            }
            rest
        });
        let track = self.observer.finish();
        // Each phase's last run is the one that counts (a regression runs some again).
        let phase_ends: Vec<Option<f64>> = self
            .typed
            .phases
            .iter()
            .map(|(name, _)| {
                self.phases
                    .iter()
                    .rev()
                    .find(|p| &p.name == name)
                    .and_then(|p| p.end)
            })
            .collect();
        let measures = crate::measure::evaluate(self.catalog, self.typed, &phase_ends, &track);
        let completed = finished && self.failure.is_none();
        let verdict = crate::verdict::Verdict::of(
            completed,
            self.stall.as_ref(),
            &self.verifier,
            rest.as_ref(),
            &measures,
        );
        let mut report = Report {
            scene: self.catalog.scene.clone(),
            robot: self.mj.arm.description.name.clone(),
            seed: self.options.seed,
            timestep: self.controller.dt,
            success: verdict.success,
            verdict,
            completed,
            failure: self.failure,
            stall: self.stall,
            phases: self.phases,
            faults: self.faults.reports,
            regressions: self.regressions,
            events: self.gripper.events,
            interventions: self.interventions,
            final_poses,
            duration,
            plot_legend: Default::default(),
            video,
            timing: Timing {
                total: self.started.elapsed().as_secs_f64(),
                ..self.timing
            },
            verified: self.verifier.checks,
            not_verified_at_rest: self.verifier.not_at_rest,
            rest,
            measures,
            probe: std::mem::take(&mut self.recorder.probe),
            loads: self.weighed,
            supports: self.supports,
            robot_loop: plant.loop_report(),
        };
        self.recorder.write(self.typed, &mut report)?;
        Ok((report, track))
    }

    /// The catalog objects' poses now, by body: position and quaternion (w, x, y, z). Before
    /// the first step, where the seed placed them.
    pub fn object_poses(&self) -> BTreeMap<String, [f64; 7]> {
        let obs = SimObservation(&self.mj);
        self.catalog
            .entities
            .values()
            .filter(|e| e.kind == semantics::catalog::EntityKind::Object)
            .filter_map(|e| {
                let b = e.body.as_ref()?;
                let p = obs.pose(b)?;
                let (v, r) = (p.translation.vector, p.rotation);
                Some((b.clone(), [v.x, v.y, v.z, r.w, r.i, r.j, r.k]))
            })
            .collect()
    }
}
