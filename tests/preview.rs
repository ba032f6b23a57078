//! The windowed preview under Xvfb (CI installs xvfb): frames are drawn,
//! presented and pass the validation layer; without a display the error
//! is one line that names the fix.

use std::process::Command;

fn cache_dir() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("closedlight-preview-cache-{}", std::process::id()))
}

#[test]
fn preview_draws_frames_under_xvfb_with_validation() {
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 640x480x24"])
        .arg(env!("CARGO_BIN_EXE_closedlight"))
        .args(["view", "--frames", "3", "--size", "96x64", "--validation"])
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("\"frames_drawn\":3"), "{stdout} {stderr}");
}

#[test]
fn preview_without_a_display_is_a_one_line_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["view", "--frames", "1", "--env-method", "none"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("xvfb-run") && !stderr.contains("panicked"),
        "{stderr}"
    );
}
