//! The observed order of convergence of the dt and resolution series: with x the
//! case's dt or spacing and e its error against the reference, e ∝ x^p; p between
//! successive cases, ln(e_i/e_{i+1}) / ln(x_i/x_{i+1}), and the least-squares slope of
//! ln e on ln x over the series, for each measure.

use super::Row;

/// A name and the number of a row it names.
pub type Column = (&'static str, fn(&Row) -> f64);

/// The errors, by the names the tables and the plot's panels give them.
pub const MEASURES: [Column; 3] =
    [("centre of mass", |r| r.com), ("volume profile", |r| r.profile), ("density", |r| r.density)];

/// The series whose cases differ by a number: the knob and that number in a row, s or m.
const SERIES: [Column; 2] = [("dt", |r| r.dt), ("resolution", |r| r.spacing)];

/// One series' order on one measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Order {
    pub knob: &'static str,
    pub measure: &'static str,
    /// Between successive cases, coarsest first.
    pub steps: Vec<f64>,
    /// The least-squares fit over the series.
    pub fit: f64,
}

/// The orders of every series with at least two stable cases of positive error.
pub fn orders(rows: &[Row]) -> Vec<Order> {
    let mut out = Vec::new();
    for (knob, x) in SERIES {
        let mut series: Vec<&Row> = rows.iter().filter(|r| r.knob == knob).collect();
        series.sort_by(|a, b| x(b).total_cmp(&x(a)));
        for (measure, get) in MEASURES {
            let pts: Vec<(f64, f64)> = series
                .iter()
                .map(|r| (x(r), get(r)))
                .filter(|&(x, e)| x > 0.0 && e.is_finite() && e > 0.0)
                .map(|(x, e)| (x.ln(), e.ln()))
                .collect();
            if pts.len() < 2 || pts.iter().all(|p| p.0 == pts[0].0) {
                continue;
            }
            let steps = pts.windows(2).map(|w| (w[0].1 - w[1].1) / (w[0].0 - w[1].0)).collect();
            out.push(Order { knob, measure, steps, fit: slope(&pts) });
        }
    }
    out
}

/// The fitted order of `knob` on `measure`, if there is one.
pub fn fitted(orders: &[Order], knob: &str, measure: &str) -> Option<f64> {
    orders.iter().find(|o| o.knob == knob && o.measure == measure).map(|o| o.fit)
}

/// The least-squares slope of y on x.
fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}
