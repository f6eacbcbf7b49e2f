//! Every plot reads on its own (title naming the scene, axes with units, a legend): each
//! kind is drawn in memory from made-up results and its text is found as dark pixels in
//! the regions where the title, the axis descriptions, the tick labels and the legend go
//! (the lines and markers are coloured or lie elsewhere; without the text these regions
//! are white).

use sphview::study::error::Row;
use sphview::study::plot::{self, Picture};
use sphview::study::stability::Verdict;
use sphview::study::validate::{self, DamBreakReport, FrontSample, KOSHIZUKA_OKA, MARTIN_MOYCE};
use std::ops::Range;

/// Pixels in `x` × `y` dark enough to be text (antialiased black on white).
fn dark(p: &Picture, x: Range<u32>, y: Range<u32>) -> usize {
    let w = p.size.0 as usize;
    y.flat_map(|j| x.clone().map(move |i| (i as usize, j as usize)))
        .filter(|&(i, j)| p.rgb[3 * (j * w + i)..3 * (j * w + i) + 3].iter().all(|&c| c < 160))
        .count()
}

/// At least a short word's worth of text: an empty region reads 0.
const TEXT: usize = 100;

fn assert_text(p: &Picture, what: &str, x: Range<u32>, y: Range<u32>) {
    let n = dark(p, x.clone(), y.clone());
    assert!(n >= TEXT, "{what}: {n} dark pixels in x {x:?}, y {y:?} (want ≥ {TEXT})");
}

fn report() -> DamBreakReport {
    let samples: Vec<FrontSample> =
        (0..=70).map(|i| 0.05 * f64::from(i)).map(|t| FrontSample { t, z: 1.0 + 0.9 * t, energy_gain: 0.0 }).collect();
    DamBreakReport {
        particles: 1234,
        a: 0.057,
        rms_martin_moyce: validate::rms_against(&samples, &MARTIN_MOYCE, 3.0),
        rms_koshizuka_oka: validate::rms_against(&samples, &KOSHIZUKA_OKA, 3.0),
        samples,
        compared_to: 3.0,
        max_energy_gain: 0.0,
    }
}

#[test]
fn the_dam_break_front_has_title_axes_and_legend() {
    let p = plot::dam_break_front(&report(), "validation dam break").unwrap();
    let (w, h) = p.size;
    assert_text(&p, "title", 0..w, 0..40);
    assert_text(&p, "x axis description", 0..w, h - 30..h);
    assert_text(&p, "y axis description", 0..30, 0..h);
    assert_text(&p, "x tick labels", 100..w, h - 66..h - 48);
    assert_text(&p, "legend", 90..500, 50..140);
}

#[test]
fn the_work_precision_plot_has_title_axes_and_legend() {
    let row = |knob: &str, i: u32, wall_s: f64| Row {
        knob: knob.into(),
        label: format!("{knob} {i}"),
        engine: "cpu f32",
        particles: 1000,
        spacing: 0.01 / f64::from(i),
        dt: 1e-4,
        steps: 100,
        wall_s,
        compression: 1e-3,
        com: 1e-3 / wall_s,
        profile: 2e-3 / wall_s,
        density: 1e-2 / wall_s,
        unstable: None,
    };
    let rows: Vec<Row> =
        (1..=3).flat_map(|i| [row("dt", i, f64::from(i)), row("resolution", i, 0.5 * f64::from(i))]).collect();
    let p = plot::work_precision(&rows, "dam break 2D").unwrap();
    let (w, h) = p.size;
    assert_text(&p, "title", 0..w, 0..40);
    for k in 0..3 {
        let x0 = k * w / 3;
        assert_text(&p, "panel caption", x0..x0 + w / 3, 44..76);
        assert_text(&p, "x axis description", x0..x0 + w / 3, h - 30..h);
        assert_text(&p, "y axis description", x0..x0 + 30, 80..h - 60);
        assert_text(&p, "legend", x0 + w / 3 - 150..x0 + w / 3 - 20, 90..140);
    }
}

#[test]
fn the_stability_matrix_has_title_key_and_labels() {
    let verdict = |group: &'static str, i: u32, failure: bool| Verdict {
        group,
        label: format!("case {i}"),
        particles: 1000,
        steps: 10,
        time: 0.1,
        failure: failure.then(|| (10, 0.1, "non-finite".into())),
        nonphysical: None,
        max_compression: 0.01,
        max_speed: 1.0,
        energy_drift: 1e-3,
        wall_s: 1.0,
    };
    let rows = vec![verdict("stiffness", 1, false), verdict("stiffness", 2, true), verdict("count", 3, false)];
    let p = plot::stability_matrix(&rows, "stability base").unwrap();
    let w = p.size.0;
    assert_text(&p, "title", 0..w, 0..36);
    assert_text(&p, "colour key", 0..w, 40..64);
    assert_text(&p, "column headers", 0..w, 70..92);
    assert_text(&p, "group names", 0..150, 96..p.size.1);
}
