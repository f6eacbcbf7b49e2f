//! Plots of the studies (plotters, bitmap backend), drawn in memory and written as PNG.
//! Each names its scene in a title, labels its axes with units and names its series in a
//! legend; the text is egui's bundled Ubuntu font, so no system font is needed.

use super::StudyError;
use super::error::Row;
use super::error::order::{fitted, orders};
use super::stability::Verdict;
use super::validate::{DamBreakReport, KOSHIZUKA_OKA, MARTIN_MOYCE, T_COMPARED};
use plotters::prelude::*;
use std::path::Path;

/// A picture in memory: RGB, 8 bits per channel, row by row.
pub struct Picture {
    pub rgb: Vec<u8>,
    /// Width and height, pixels.
    pub size: (u32, u32),
}

impl Picture {
    /// Writes it as PNG at `path` (by the rule of [`crate::io::output`]).
    pub fn save(&self, path: &Path) -> Result<(), StudyError> {
        let (w, h) = self.size;
        Ok(crate::io::output::write_png(path, &self.rgb, [w, h], image::ExtendedColorType::Rgb8)?)
    }
}

/// The drawing area a plot is drawn on.
pub type Canvas<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// What drawing returns: plotters' errors, boxed (`?` converts them).
type Drawn = Result<(), Box<dyn std::error::Error>>;

/// The family every plot's text uses.
const FONT: &str = "sans-serif";

/// Registers the font once, before the first plot: plotters built with `ab_glyph` knows
/// no font it was not given.
fn font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are epaint's bundled TTF; a failure would show as a drawing error.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// Draws a picture of `size` pixels with `draw`; `what` names it in an error.
fn render(what: &str, size: (u32, u32), draw: impl FnOnce(&Canvas) -> Drawn) -> Result<Picture, StudyError> {
    font();
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let fail = |e: &dyn std::fmt::Display| StudyError::Plot { what: what.to_string(), message: e.to_string() };
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        draw(&root).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(Picture { rgb, size })
}

/// The legend's box, as every plot draws it.
fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(at)
        .draw()
}

/// The dam break's surge front Z against T, the simulation as a line and both data sets
/// as markers, each named in the legend with its RMS distance from the simulation.
pub fn dam_break_front(report: &DamBreakReport, scene: &str) -> Result<Picture, StudyError> {
    render("the dam-break front plot", (900, 640), |root| {
        let t_max = report.samples.last().map_or(T_COMPARED, |s| s.t).max(3.5);
        let z_max = report.samples.iter().map(|s| s.z).fold(4.5, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption(format!("surge front: {scene}"), (FONT, 20))
            .margin(16)
            .x_label_area_size(56)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_max, 0.0..z_max)?;
        chart
            .configure_mesh()
            .x_desc(format!("T = t √(2g/a), dimensionless (column width a = {:.4} m)", report.a))
            .y_desc("Z = front / a, dimensionless")
            .axis_desc_style((FONT, 17))
            .label_style((FONT, 14))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(225, 225, 225))
            .x_label_formatter(&|v| format!("{v:.1}"))
            .y_label_formatter(&|v| format!("{v:.1}"))
            .draw()?;
        let rms = |name: &str, r: f64| format!("{name}: RMS {r:.3} a over T ≤ {:.2}", report.compared_to);
        chart
            .draw_series(LineSeries::new(report.samples.iter().map(|s| (s.t, s.z)), BLUE.stroke_width(2)))?
            .label(format!("simulation, {} particles", report.particles))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(MARTIN_MOYCE.iter().map(|&p| Circle::new(p, 5, RED.filled())))?
            .label(rms("Martin & Moyce (1952)", report.rms_martin_moyce))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.filled()));
        chart
            .draw_series(KOSHIZUKA_OKA.iter().map(|&p| TriangleMarker::new(p, 6, BLACK.filled())))?
            .label(rms("Koshizuka & Oka (1996)", report.rms_koshizuka_oka))
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
        Ok(legend(&mut chart, SeriesLabelPosition::UpperLeft)?)
    })
}

/// A panel's title, its axis (with units) and the error it plots.
type Measure = (&'static str, &'static str, fn(&Row) -> f64);

/// The work-precision plot: each error against wall time, log–log, one series per
/// knob, one panel per error measure. Unstable cases and zero errors are left out.
pub fn work_precision(rows: &[Row], scene: &str) -> Result<Picture, StudyError> {
    render("the work-precision plot", (1400, 600), |root| draw_work_precision(rows, scene, root))
}

fn draw_work_precision(rows: &[Row], scene: &str, root: &Canvas) -> Drawn {
    let (top, body) = root.split_vertically(44);
    // "~", not "∝": the bundled font has no ∝.
    top.draw(&Text::new(
        format!(
            "error against wall time: {scene}; reference: CPU f64, ½ the base spacing, ½ the smallest dt; \
             order p: error ~ dt^p or spacing^p"
        ),
        (16, 12),
        (FONT, 20).into_font().color(&BLACK),
    ))?;
    let measures: [Measure; 3] = [
        ("centre of mass", "RMS centre-of-mass distance, m", |r| r.com),
        ("volume profile", "RMS volume-profile depth difference, m", |r| r.profile),
        ("density", "difference in mean |ρ − ρ0|/ρ0, dimensionless", |r| r.density),
    ];
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.knob != "reference") {
        if !knobs.contains(&r.knob.as_str()) {
            knobs.push(&r.knob);
        }
    }
    let orders = orders(rows);
    for (area, (title, axis, get)) in body.split_evenly((1, measures.len())).iter().zip(measures) {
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
            .caption(title, (FONT, 18))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(76)
            .build_cartesian_2d((x0..x1).log_scale().with_key_points(log_ticks(x0, x1)), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("wall time, s")
            .y_desc(axis)
            .axis_desc_style((FONT, 15))
            .label_style((FONT, 13))
            .light_line_style(WHITE)
            .x_label_formatter(&|v| format!("{v}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (i, knob) in knobs.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            let series: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.knob == *knob && get(r).is_finite() && get(r) > 0.0 && r.wall_s > 0.0)
                .map(|r| (r.wall_s, get(r)))
                .collect();
            let label = match fitted(&orders, knob, title) {
                Some(p) => format!("{knob}, order {p:.2}"),
                None => knob.to_string(),
            };
            chart
                .draw_series(LineSeries::new(series.clone(), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            chart.draw_series(series.iter().map(|&p| Circle::new(p, 5, colour.filled())))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

/// Ticks at 1, 2 and 5 times the powers of ten in [lo, hi] (plotters' log axis labels
/// only the powers, which a range under a decade may not hold).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    (first..=last).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e))).filter(|t| (lo..=hi).contains(t)).collect()
}

/// The stability matrix's cell colours: stable, stable but nonphysical, stopped.
const STABLE: RGBColor = RGBColor(120, 200, 120);
const NONPHYSICAL: RGBColor = RGBColor(240, 190, 90);
const STOPPED: RGBColor = RGBColor(230, 110, 100);

/// The stability matrix: one row per group, one cell per case — green when stable,
/// orange when stable but nonphysical, red when the health check stopped it — labelled
/// with the case and the step where it went wrong; a title naming the base scene and a
/// key to the colours above it.
pub fn stability_matrix(rows: &[Verdict], scene: &str) -> Result<Picture, StudyError> {
    let mut groups: Vec<&str> = Vec::new();
    for r in rows {
        if !groups.contains(&r.group) {
            groups.push(r.group);
        }
    }
    let cols = groups.iter().map(|g| rows.iter().filter(|r| r.group == *g).count()).max().unwrap_or(1);
    let (cell_w, cell_h, left, top) = (230i32, 56i32, 150i32, 96i32);
    let size = ((left + cell_w * cols.max(4) as i32 + 10) as u32, (top + cell_h * groups.len() as i32 + 10) as u32);
    render("the stability matrix", size, |root| {
        let text = |s: &str, x: i32, y: i32, px: u32| {
            root.draw(&Text::new(s.to_string(), (x, y), (FONT, px).into_font().color(&BLACK)))
        };
        text(
            &format!(
                "stability: variations of the scene \"{scene}\", each run to its end or until the health check stops it"
            ),
            10,
            10,
            20,
        )?;
        let key = [
            (STABLE, "stable"),
            (NONPHYSICAL, "stable but nonphysical (density or energy)"),
            (STOPPED, "stopped by the health check"),
        ];
        let mut x = 10;
        for (colour, what) in key {
            root.draw(&Rectangle::new([(x, 42), (x + 24, 60)], colour.filled()))?;
            text(what, x + 30, 42, 16)?;
            x += 30 + root.estimate_text_size(what, &(FONT, 16).into())?.0 as i32 + 30;
        }
        text("group", 10, top - 24, 15)?;
        text("case: compression = max(ρ/ρ0 − 1), drift = energy change / energy available", left + 8, top - 24, 15)?;
        for (gi, g) in groups.iter().enumerate() {
            let y = top + cell_h * gi as i32;
            text(g, 10, y + cell_h / 2 - 8, 16)?;
            for (ci, r) in rows.iter().filter(|r| r.group == *g).enumerate() {
                let x = left + cell_w * ci as i32;
                let colour = match (&r.failure, &r.nonphysical) {
                    (Some(_), _) => STOPPED,
                    (None, Some(_)) => NONPHYSICAL,
                    (None, None) => STABLE,
                };
                root.draw(&Rectangle::new([(x + 2, y + 2), (x + cell_w - 2, y + cell_h - 2)], colour.filled()))?;
                text(&r.label, x + 8, y + 8, 15)?;
                let detail = match (&r.failure, &r.nonphysical) {
                    (Some((step, _, _)), _) => format!("stopped at step {step}"),
                    (None, Some((step, _, why))) => {
                        format!("from step {step}: {}", why.split(" of").next().unwrap_or(why))
                    }
                    (None, None) => format!("compression {:.2}, drift {:+.1e}", r.max_compression, r.energy_drift),
                };
                text(&detail, x + 8, y + 30, 13)?;
            }
        }
        Ok(())
    })
}
