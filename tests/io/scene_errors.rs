//! Bad scene input: each case is a one-line error naming the problem (file, line,
//! field) and a non-zero exit, never a panic.

use crate::support::cli::{sphview, stderr, stdout};
use crate::support::scenes::shipped_dir;

const GOOD: &str = r#"
dimension = 2
duration = 1.0
dt = 0.001

[container]
min = [0.0, 0.0]
max = [1.0, 1.0]
corner_radius = 0.05

[fluid]
spacing = 0.05
particle_mass = 1.0

[[fluid.block]]
min = [0.2, 0.2]
max = [0.6, 0.6]

[sph]
h = 0.1
eos = { kind = "linear", k = 100.0 }
"#;

fn check(text: &str) -> (bool, String, String) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, text).expect("write scene");
    run(&["check", path.to_str().expect("utf-8 path")])
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = sphview(args);
    (out.status.success(), stdout(&out), stderr(&out))
}

/// Asserts a clean one-line failure that contains every `needle`.
fn assert_error(text: &str, needles: &[&str]) {
    let (ok, _, err) = check(text);
    assert!(!ok, "accepted: {text}");
    assert!(!err.contains("panicked"), "panicked: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    for n in needles {
        assert!(err.contains(n), "error {err:?} does not mention {n:?}");
    }
}

fn replace(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn the_good_scene_is_valid() {
    let (ok, out, err) = check(GOOD);
    assert!(ok, "{err}");
    assert!(out.contains("valid") && out.contains("plan") && out.contains("health check"));
}

#[test]
fn missing_file() {
    let (ok, _, err) = run(&["check", "no/such/scene.toml"]);
    assert!(!ok);
    assert!(err.contains("no/such/scene.toml") && err.contains("cannot read"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1);
}

#[test]
fn malformed_toml_names_line_and_column() {
    assert_error(&replace("dt = 0.001", "dt = = 0.001"), &["scene.toml:4:"]);
}

#[test]
fn unknown_field_names_the_field_and_line() {
    assert_error(&replace("dt = 0.001", "dt = 0.001\nviscosty = 3"), &["scene.toml:5:", "viscosty"]);
    assert_error(&replace("corner_radius = 0.05", "corner_radius = 0.05\ncolour = 1"), &["colour"]);
}

#[test]
fn non_positive_h() {
    assert_error(&replace("h = 0.1", "h = 0.0"), &["scene.toml:20:", "sph.h", "> 0"]);
    assert_error(&replace("h = 0.1", "h = -1.0"), &["sph.h"]);
}

#[test]
fn zero_dt() {
    assert_error(&replace("dt = 0.001", "dt = 0.0"), &["scene.toml:4:", "dt", "> 0"]);
}

#[test]
fn nan_values() {
    assert_error(&replace("k = 100.0", "k = nan"), &["sph.eos.k", "finite"]);
    assert_error(&replace("min = [0.2, 0.2]", "min = [nan, 0.2]"), &["fluid.block[0].min[0]", "finite"]);
    assert_error(&replace("duration = 1.0", "duration = inf"), &["duration", "finite"]);
}

#[test]
fn no_particles() {
    let no_shapes = GOOD.split("[[fluid.block]]").collect::<Vec<_>>().join("[sph_placeholder]");
    let text = no_shapes.replace("[sph_placeholder]\nmin = [0.2, 0.2]\nmax = [0.6, 0.6]\n", "");
    assert_error(&text, &["fluid", "no particles"]);
    // A shape too thin to hold a lattice point.
    assert_error(&replace("max = [0.6, 0.6]", "max = [0.201, 0.201]"), &["no particles"]);
}

#[test]
fn shape_outside_the_container() {
    assert_error(&replace("max = [0.6, 0.6]", "max = [1.6, 0.6]"), &["fluid.block[0]", "outside"]);
    let ball = replace(
        "[[fluid.block]]\nmin = [0.2, 0.2]\nmax = [0.6, 0.6]",
        "[[fluid.ball]]\ncentre = [0.9, 0.5]\nradius = 0.3",
    );
    assert_error(&ball, &["fluid.ball[0]", "outside"]);
}

#[test]
fn out_of_range_values() {
    assert_error(&replace("corner_radius = 0.05", "corner_radius = 0.9"), &["container.corner_radius"]);
    assert_error(&replace("dimension = 2", "dimension = 4"), &["dimension", "2 or 3"]);
    assert_error(&replace("min = [0.0, 0.0]", "min = [0.0, 0.0, 0.0]"), &["container.min", "2 components"]);
    assert_error(&replace("k = 100.0 }", "k = 100.0 }\n[wall]\ndamping_ratio = 1.0"), &["wall.damping_ratio"]);
    assert_error(&(GOOD.to_string() + "\n[timeline]\ngravity = [[1.0, 9.81], [0.5, 0.0]]\n"), &["timeline.gravity[1]"]);
    assert_error(&replace("dt = 0.001", "dt = 0.001\nv_max = \"fast\""), &["v_max"]);
}

#[test]
fn sizes_that_would_exhaust_memory_or_time() {
    // 1 m / 1e-5 m cells: 1e10 cells.
    assert_error(&replace("h = 0.1", "h = 0.00001"), &["sph.h", "grid cells", "limit"]);
    // A support of 100 spacings: every particle would neighbour thousands.
    assert_error(&replace("h = 0.1", "h = 5.0"), &["fluid.spacing", "spacings"]);
    assert_error(&replace("spacing = 0.05", "spacing = 0.00001"), &["fluid.spacing"]);
}

#[test]
fn shipped_scenes_are_valid_and_sized_as_promised() {
    let scenes = shipped_dir();
    for (name, min, max) in [
        ("thesis-3d.toml", 500, 500),
        ("thesis-2d.toml", 300, 300),
        ("default.toml", 20_000, usize::MAX),
        ("dam-break.toml", 20_000, usize::MAX),
        ("dam-break-2d.toml", 1, usize::MAX),
    ] {
        let (ok, out, err) = run(&["check", scenes.join(name).to_str().expect("utf-8")]);
        assert!(ok, "{name}: {err}");
        // The thesis's own dt (1 ms, 0.5 ms) breaks the CFL bound at its v_max = 10 m/s
        // (thesis-3d reaches 9.8 m/s); `check` says so (docs/model.md, time integration).
        if !name.starts_with("thesis") {
            assert!(!out.contains("EXCEEDED"), "{name} exceeds a time-step limit:\n{out}");
        }
        let n: usize = out
            .lines()
            .find_map(|l| l.strip_prefix("particles"))
            .and_then(|v| v.trim().parse().ok())
            .expect("a particle count");
        assert!((min..=max).contains(&n), "{name}: {n} particles");
    }
}

#[test]
fn every_array_field_has_the_arity_it_documents() {
    // Every array field of the format, one extra number in each in turn.
    let all = GOOD.replace("max = [0.6, 0.6]", "max = [0.6, 0.6]\nvelocity = [0.0, 0.0]")
        + "\n[[fluid.ball]]\ncentre = [0.7, 0.7]\nradius = 0.1\nvelocity = [0.0, 0.0]\n\
           [timeline]\ngravity = [[0.0, 9.81]]\nbox_angle = [[0.0, 0.0]]\n\
           [[timeline.central_force]]\nstart = 0.0\nend = 0.5\nforce = 1.0\nradius = 0.3\ncentre = [0.5, 0.5]\n";
    assert!(check(&all).0, "{}", check(&all).2);
    for (from, to, field) in [
        ("min = [0.0, 0.0]", "min = [0.0, 0.0, 0.0]", "container.min"),
        ("max = [1.0, 1.0]", "max = [1.0, 1.0, 1.0]", "container.max"),
        ("min = [0.2, 0.2]", "min = [0.2, 0.2, 0.2]", "fluid.block[0].min"),
        ("max = [0.6, 0.6]", "max = [0.6, 0.6, 0.6]", "fluid.block[0].max"),
        ("velocity = [0.0, 0.0]\n\n", "velocity = [0.0, 0.0, 0.0]\n\n", "fluid.block[0].velocity"),
        ("centre = [0.7, 0.7]", "centre = [0.7, 0.7, 0.7]", "fluid.ball[0].centre"),
        ("radius = 0.1\nvelocity = [0.0, 0.0]", "radius = 0.1\nvelocity = [0.0, 0.0, 1.0]", "fluid.ball[0].velocity"),
        ("gravity = [[0.0, 9.81]]", "gravity = [[0.0, 9.81, 1.0]]", "timeline.gravity[0]"),
        ("box_angle = [[0.0, 0.0]]", "box_angle = [[0.0, 0.0], [1.0]]", "timeline.box_angle[1]"),
        ("centre = [0.5, 0.5]", "centre = [0.5, 0.5, 0.5]", "timeline.central_force[0].centre"),
    ] {
        assert!(all.contains(from), "{from}");
        let text = all.replacen(from, to, 1);
        // The line of the last line of `to`, where the changed array is.
        let line = text[..text.find(to).unwrap()].lines().count() + to.trim_end().lines().count();
        assert_error(&text, &[&format!("scene.toml:{line}: {field}: must "), "2"]);
    }
}

#[test]
fn a_missing_field_is_named_not_the_first_key() {
    // toml reports a missing field at its table, whose first key is another field.
    let titled = "title = \"t\"\n".to_string() + GOOD;
    for (text, field) in [
        (titled.replacen("dt = 0.001\n", "", 1), "dt"),
        (replace("h = 0.1\n", ""), "sph.h"),
        (replace("spacing = 0.05\n", ""), "fluid.spacing"),
        (replace("max = [0.6, 0.6]\n", ""), "fluid.block[0].max"),
        (replace("k = 100.0 }", "}"), "sph.eos.k"),
    ] {
        assert_error(&text, &[&format!(": {field}: missing; this field is required")]);
        assert!(!check(&text).2.contains("title"), "{}", check(&text).2);
    }
}

#[test]
fn numbers_in_messages_are_short() {
    // `{}` of 1e-300 writes 300 zeros.
    for (from, to, wants) in [
        ("h = 0.1", "h = 1e-300", "a kernel support of 1e-300 m"),
        ("corner_radius = 0.05", "corner_radius = 1e300", "1e300 exceeds half the shortest side (0.5)"),
        (
            "k = 100.0 }",
            "k = 100.0 }\n[timeline]\ngravity = [[1e-300, 9.81], [0.0, 1.0]]",
            "keyframe time 0 comes before the previous one (1e-300)",
        ),
    ] {
        let (ok, _, err) = check(&replace(from, to));
        assert!(!ok && err.len() < 200 && err.contains(wants), "{err}");
    }
}

#[test]
fn the_cfl_line_of_check_counts_the_shapes_initial_velocities() {
    // v_max off: the expected speed is the faster of a fall across the box and the jet.
    let calm = GOOD.replace("dt = 0.001", "dt = 0.0005\nv_max = \"off\"");
    let jet = calm.replace("max = [0.6, 0.6]", "max = [0.6, 0.6]\nvelocity = [30.0, 40.0]");
    let (ok, out, err) = check(&calm);
    assert!(ok, "{err}");
    let line = |out: &str| out.lines().find(|l| l.contains("0.25 h/(c + |v|max)")).map(str::to_owned).unwrap();
    assert!(line(&out).contains("|v|max = 4.429") && line(&out).ends_with("ok"), "{}", line(&out));
    let (ok, out, err) = check(&jet);
    assert!(ok, "{err}");
    assert!(line(&out).contains("|v|max = 50.000") && line(&out).ends_with("EXCEEDED"), "{}", line(&out));
}
