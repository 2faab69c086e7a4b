//! `taskmap run --view`: a session watched in mujoco-rs' own viewer window, stepped at real
//! time (or `speed` times it), with the active primitives drawn as in the video and the phase,
//! the time and the phase's relations in a panel at the top.
//!
//! The viewer's GUI stack (egui, winit, X11 and Wayland clients) is about a third of a release
//! build's compile time, so it is behind the feature `viewer` (the `taskmap` binary's default);
//! built without it, [`can_watch`] and [`watch`] say how to get it.

use crate::session::{RunError, Session};

/// Why the viewer could not be shown or went away.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// This build has no viewer.
    #[error(
        "--view needs the live viewer, which this taskmap was built without: rebuild it with `cargo build --release -p taskmap --features viewer` (a default feature; scripts/main.sh builds without it)"
    )]
    NotBuilt,
    /// There is nothing to open a window on.
    #[error(
        "--view needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set (run under xvfb-run for a virtual one)"
    )]
    NoDisplay,
    /// The window or its OpenGL context could not be made.
    #[error("the viewer could not open: {0}")]
    Open(String),
    /// The run itself failed.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// Whether a window can be opened here at all.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Whether a run can be watched here: the viewer is built in and a window can be opened.
pub fn can_watch() -> Result<(), ViewError> {
    if !cfg!(feature = "viewer") {
        return Err(ViewError::NotBuilt);
    }
    if !display_available() {
        return Err(ViewError::NoDisplay);
    }
    Ok(())
}

/// Without the viewer built in, no session can be watched.
#[cfg(not(feature = "viewer"))]
pub fn watch(_: &mut Session, _: f64) -> Result<(), ViewError> {
    Err(ViewError::NotBuilt)
}

/// Steps `session` to its end in a viewer window, `speed` simulated seconds per wall second;
/// returns early (the run not ended) when the window is closed.
#[cfg(feature = "viewer")]
pub fn watch(session: &mut Session, speed: f64) -> Result<(), ViewError> {
    use mujoco_rs::viewer::{MjViewer, egui};
    use std::cell::RefCell;
    use std::rc::Rc;
    use std::time::{Duration, Instant};

    /// A frame every this long (wall time).
    const FRAME: Duration = Duration::from_millis(16);

    can_watch()?;
    let mut viewer = MjViewer::builder()
        .window_name("taskmap")
        .max_user_geoms(0)
        .build_passive(session.data().model())
        .map_err(|e| ViewError::Open(e.to_string()))?;
    let caption = Rc::new(RefCell::new([String::new(), String::new()]));
    viewer.add_ui_callback({
        let caption = caption.clone();
        move |ctx, _| {
            let lines = caption.borrow();
            egui::Panel::top("taskmap_phase").show(ctx, |ui| {
                ui.heading(lines[0].as_str());
                ui.label(lines[1].as_str());
            });
        }
    });
    let (start_wall, start_sim) = (Instant::now(), session.time());
    while viewer.running() && session.ended().is_none() {
        let frame_started = Instant::now();
        let due = start_sim + speed * start_wall.elapsed().as_secs_f64();
        while session.time() < due && session.ended().is_none() {
            session.step()?;
        }
        *caption.borrow_mut() = session.caption();
        session.draw_markers();
        viewer.sync_data(session.data_mut());
        viewer
            .render()
            .map_err(|e| ViewError::Open(e.to_string()))?;
        if let Some(rest) = FRAME.checked_sub(frame_started.elapsed()) {
            std::thread::sleep(rest);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_build_without_the_viewer_says_how_to_get_it() {
        let said = ViewError::NotBuilt.to_string();
        assert!(said.contains("--features viewer"), "{said}");
        assert!(!said.contains('\n'), "{said}");
    }
}
