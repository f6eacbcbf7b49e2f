//! Plots of the studies (plotters, bitmap backend), with egui's bundled Ubuntu font so
//! that no system font is needed.

use super::StudyError;
use super::error::Row;
use plotters::prelude::*;
use std::path::Path;

/// A panel's title and the error it plots.
type Measure = (&'static str, fn(&Row) -> f64);

fn font() {
    // Registering twice only replaces the entry; the bytes are a valid TTF.
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
}

fn fail(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Plot { path: path.display().to_string(), message: e.to_string() }
}

/// The drawing area `draw` is given.
pub type Canvas<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws a picture of `size` pixels with `draw` in memory, then writes it as PNG at
/// `path` (by the rule of [`crate::io::output`]; plotters' own file writer is not used).
pub fn png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Canvas) -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    let mut pixels = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| fail(path, e))?;
    }
    Ok(crate::io::output::write_png(path, &pixels, [size.0, size.1], image::ExtendedColorType::Rgb8)?)
}

/// The work-precision plot: each error against wall time, log–log, one series per
/// knob, one panel per error measure. Unstable cases and zero errors are left out.
pub fn work_precision(rows: &[Row], path: &Path) -> Result<(), StudyError> {
    font();
    png(path, (1400, 560), |root| draw_work_precision(rows, path, root))
}

fn draw_work_precision(rows: &[Row], path: &Path, root: &Canvas) -> Result<(), StudyError> {
    root.fill(&WHITE).map_err(|e| fail(path, e))?;
    let measures: [Measure; 3] = [
        ("centre-of-mass error, m", |r| r.com),
        ("volume-profile error, m", |r| r.profile),
        ("mean density-error difference", |r| r.density),
    ];
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.knob != "reference") {
        if !knobs.contains(&r.knob.as_str()) {
            knobs.push(&r.knob);
        }
    }
    for (area, (title, get)) in root.split_evenly((1, measures.len())).iter().zip(measures) {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.knob != "reference" && get(r).is_finite() && get(r) > 0.0 && r.wall_s > 0.0)
            .map(|r| (r.wall_s, get(r)))
            .collect();
        let range = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
            if lo.is_finite() { (lo / 2.0, hi * 2.0) } else { (0.1, 10.0) }
        };
        let (x0, x1) = range(&mut pts.iter().map(|p| p.0));
        let (y0, y1) = range(&mut pts.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| fail(path, e))?;
        chart
            .configure_mesh()
            .x_desc("wall time, s")
            .x_labels(6)
            .light_line_style(WHITE)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| fail(path, e))?;
        for (i, knob) in knobs.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            let series: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.knob == *knob && get(r).is_finite() && get(r) > 0.0 && r.wall_s > 0.0)
                .map(|r| (r.wall_s, get(r)))
                .collect();
            chart
                .draw_series(LineSeries::new(series.clone(), colour.stroke_width(2)))
                .map_err(|e| fail(path, e))?
                .label(*knob)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            chart.draw_series(series.iter().map(|&p| Circle::new(p, 5, colour.filled()))).map_err(|e| fail(path, e))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| fail(path, e))?;
    }
    Ok(())
}

/// The stability matrix: one row per group, one cell per case — green when stable,
/// orange when stable but nonphysical, red when the health check stopped it — labelled
/// with the case and the step where it went wrong.
pub fn stability_matrix(rows: &[super::stability::Verdict], path: &Path) -> Result<(), StudyError> {
    font();
    let mut groups: Vec<&str> = Vec::new();
    for r in rows {
        if !groups.contains(&r.group) {
            groups.push(r.group);
        }
    }
    let cols = groups.iter().map(|g| rows.iter().filter(|r| r.group == *g).count()).max().unwrap_or(1);
    let (cell_w, cell_h, left, top) = (230i32, 56i32, 150i32, 40i32);
    let size = ((left + cell_w * cols as i32 + 10) as u32, (top + cell_h * groups.len() as i32 + 10) as u32);
    png(path, size, |root| {
        root.fill(&WHITE).map_err(|e| fail(path, e))?;
        let text = |s: &str, x: i32, y: i32, px: u32| {
            root.draw(&Text::new(s.to_string(), (x, y), ("sans-serif", px).into_font().color(&BLACK)))
        };
        text("stability: green = stable, orange = stable but nonphysical (density or energy), red = stopped by the health check", 10, 10, 18).map_err(|e| fail(path, e))?;
        for (gi, g) in groups.iter().enumerate() {
            let y = top + cell_h * gi as i32;
            text(g, 10, y + cell_h / 2 - 8, 16).map_err(|e| fail(path, e))?;
            for (ci, r) in rows.iter().filter(|r| r.group == *g).enumerate() {
                let x = left + cell_w * ci as i32;
                let colour = match (&r.failure, &r.nonphysical) {
                    (Some(_), _) => RGBColor(230, 110, 100),
                    (None, Some(_)) => RGBColor(240, 190, 90),
                    (None, None) => RGBColor(120, 200, 120),
                };
                root.draw(&Rectangle::new([(x + 2, y + 2), (x + cell_w - 2, y + cell_h - 2)], colour.filled()))
                    .map_err(|e| fail(path, e))?;
                text(&r.label, x + 8, y + 8, 15).map_err(|e| fail(path, e))?;
                let detail = match (&r.failure, &r.nonphysical) {
                    (Some((step, _, _)), _) => format!("stopped at step {step}"),
                    (None, Some((step, _, why))) => {
                        format!("from step {step}: {}", why.split(" of").next().unwrap_or(why))
                    }
                    (None, None) => format!("compression {:.2}, drift {:+.1e}", r.max_compression, r.energy_drift),
                };
                text(&detail, x + 8, y + 30, 13).map_err(|e| fail(path, e))?;
            }
        }
        Ok(())
    })
}
