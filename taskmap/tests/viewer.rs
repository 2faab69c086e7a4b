//! `taskmap run --view` opens mujoco-rs' viewer: under Xvfb (Debian `xvfb`, installed by
//! scripts/setup.sh) with Mesa, the stacking run is watched at half speed, a screenshot of the
//! virtual screen (ffmpeg's x11grab) shows the scene, and the run still ends with its verdict.
//! Without a display it says so in one line and exits 2. Built without the feature `viewer`,
//! `--view` says how to get it, in one line, and exits 2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `taskmap run … --view` where a display is said to be (`DISPLAY=:0`), or none.
fn view(display: bool) -> std::process::Output {
    let mut run = Command::new(env!("CARGO_BIN_EXE_taskmap"));
    run.args([
        "run",
        "examples/stacking.topology.json",
        "--scene",
        "stacking",
        "--view",
    ])
    .current_dir(root());
    run.env_remove("DISPLAY").env_remove("WAYLAND_DISPLAY");
    if display {
        run.env("DISPLAY", ":0");
    }
    run.output().unwrap()
}

/// Its one line on stderr, after exit code 2.
fn refusal(output: &std::process::Output) -> String {
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    stderr.into_owned()
}

#[cfg(not(feature = "viewer"))]
#[test]
fn built_without_the_viewer_view_says_how_to_get_it() {
    for display in [false, true] {
        let said = refusal(&view(display));
        assert!(said.contains("--features viewer"), "{said}");
    }
}

#[cfg(feature = "viewer")]
#[test]
fn without_a_display_the_viewer_says_so_and_exits_2() {
    let said = refusal(&view(false));
    assert!(said.contains("--view needs a display"), "{said}");
}

#[cfg(feature = "viewer")]
#[test]
fn the_viewer_shows_the_scene_under_xvfb() {
    let dir = std::env::temp_dir().join(format!("taskmap-viewer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("shot.rgb");
    // The run is watched at half speed, so it is still on screen when the screenshot is taken.
    let script = format!(
        r#"{bin} run examples/stacking.topology.json --scene stacking --view --speed 0.5 --out {out} > {out}/run.log 2>&1 &
pid=$!
sleep 8
ffmpeg -loglevel error -y -f x11grab -video_size 1280x800 -i "$DISPLAY" -frames:v 1 -f rawvideo -pix_fmt rgb24 {shot}
wait $pid"#,
        bin = env!("CARGO_BIN_EXE_taskmap"),
        out = dir.display(),
        shot = shot.display(),
    );
    let status = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24", "bash", "-c", &script])
        .current_dir(root())
        .status()
        .expect("xvfb-run is installed by scripts/setup.sh");
    let log = std::fs::read_to_string(dir.join("run.log")).unwrap_or_default();
    assert!(status.success(), "the watched run failed: {log}");
    assert!(log.contains("SUCCESS"), "{log}");
    let rgb = std::fs::read(&shot).expect("a screenshot");
    assert_eq!(rgb.len(), 1280 * 800 * 3);
    // The scene: the table's brown and the arm's near-white, both in the 3D view right of the
    // viewer's menu, and many colours in all.
    let pixels: Vec<&[u8]> = rgb.chunks(3).collect();
    let table = pixels
        .iter()
        .filter(|p| p[0] > 100 && p[0] as u16 > p[2] as u16 + 40 && p[1] > 50)
        .count();
    let arm = pixels
        .iter()
        .filter(|p| p[0] > 200 && p[1] > 200 && p[2] > 200)
        .count();
    let colours: std::collections::BTreeSet<&[u8]> = pixels.iter().copied().collect();
    assert!(
        table > 2_000,
        "no table in the screenshot ({table} brown pixels)"
    );
    assert!(arm > 200, "no arm in the screenshot ({arm} white pixels)");
    assert!(colours.len() > 1_000, "only {} colours", colours.len());
    std::fs::remove_dir_all(&dir).ok();
}
