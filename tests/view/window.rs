//! The real window under Xvfb (started here on a free display when DISPLAY is unset; a
//! failure under CI when Xvfb is missing) and the headless fallback without a display.

use crate::support::cli::command;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn missing(what: &str) -> bool {
    if std::env::var_os("CI").is_some() {
        panic!("CI is set and {what} is missing");
    }
    eprintln!("skipping: {what} is missing");
    false
}

/// A display: the environment's, or an Xvfb started on a free number (killed on drop).
struct Display {
    name: String,
    server: Option<Child>,
}

impl Drop for Display {
    fn drop(&mut self) {
        if let Some(c) = &mut self.server {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn display() -> Option<Display> {
    if let Ok(d) = std::env::var("DISPLAY") {
        return Some(Display { name: d, server: None });
    }
    let n = (90..200).find(|n| {
        !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
    })?;
    let name = format!(":{n}");
    let server = match Command::new("Xvfb")
        .args([name.as_str(), "-screen", "0", "1280x720x24", "-nolisten", "tcp"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
    {
        Ok(c) => c,
        Err(_) => {
            missing("Xvfb");
            return None;
        }
    };
    let d = Display { name, server: Some(server) };
    let t0 = Instant::now();
    while !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
        assert!(t0.elapsed() < Duration::from_secs(20), "Xvfb did not start on :{n}");
        std::thread::sleep(Duration::from_millis(100));
    }
    Some(d)
}

/// Not blank: many colours, and neither all background nor all one shade.
fn varied(path: &Path) -> usize {
    let Ok(img) = image::open(path) else { return 0 };
    let img = img.to_rgb8();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| [p.0[0] & 0xf0, p.0[1] & 0xf0, p.0[2] & 0xf0]).collect();
    colours.sort();
    colours.dedup();
    colours.len()
}

#[test]
fn window_draws_frames_and_exits_by_itself() {
    let Some(d) = display() else { return };
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut child = command()
        .args(["view", "--particles", "2000", "--exit-after-frames", "150"])
        .env("DISPLAY", &d.name)
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("sphview starts");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            println!("sphview: {line}");
            let _ = tx.send(line);
        }
    });
    let have_import = Command::new("import").arg("-version").stdout(Stdio::null()).status().is_ok();
    if !have_import {
        missing("ImageMagick's import");
    }
    let t0 = Instant::now();
    let mut lines = Vec::new();
    let mut best = 0;
    let mut shots = 0;
    let status = loop {
        lines.extend(rx.try_iter());
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(240), "the window did not exit by itself");
        let open = lines.iter().any(|l| l.starts_with("window:"));
        if open && have_import {
            let shot: PathBuf = tmp.path().join(format!("shot{shots}.png"));
            let ok = Command::new("import")
                .args(["-display", &d.name, "-window", "root", shot.to_str().expect("utf-8 path")])
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success());
            if ok {
                best = best.max(varied(&shot));
                shots += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(300));
    };
    lines.extend(rx.iter());
    assert!(status.success(), "sphview exited with {status}");
    let closed = lines.iter().find_map(|l| l.strip_prefix("window closed after ")).expect("the window closed itself");
    let frames: u64 = closed.split_whitespace().next().and_then(|n| n.parse().ok()).expect("a frame count");
    assert!(frames >= 60, "{frames} frames");
    if have_import {
        println!("{shots} screenshots, at most {best} colours");
        assert!(best > 40, "the window's screenshots are blank ({best} colours in the best of {shots})");
    }
}

#[test]
fn without_a_display_it_runs_headless_and_writes_a_png() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("fallback.png");
    let o = command()
        .args(["view", "--particles", "1000", "--exit-after-frames", "5", "--headless-out"])
        .arg(&out)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("sphview runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&o.stderr));
    if !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("no GPU adapter") {
        missing("a GPU adapter");
        return;
    }
    assert!(o.status.success(), "exit status {}", o.status);
    assert!(stdout.lines().next().is_some_and(|l| l.contains("no display")), "says so first: {stdout}");
    assert!(stdout.contains("snapshot") && stdout.contains("render"), "points to the other commands");
    assert!(varied(&out) > 20, "the fallback picture is not blank");
}

#[test]
fn an_unreachable_display_is_named_without_a_build_path() {
    // DISPLAY set to a display no X server serves: winit's error names its own source
    // file (a cargo registry path) before the reason.
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("fallback.png");
    let o = command()
        .args(["view", "--particles", "500", "--exit-after-frames", "1", "--headless-out"])
        .arg(&out)
        .env("DISPLAY", ":2147")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("sphview runs");
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let first = stdout.lines().next().unwrap_or_default();
    assert!(first.starts_with("cannot connect to the display: "), "{stdout}{stderr}");
    assert!(first.contains("X server"), "the reason stays: {first}");
    for text in [&stdout, &stderr] {
        assert!(!text.contains(".cargo") && !text.contains(".rs:"), "a build path: {text}");
    }
}
