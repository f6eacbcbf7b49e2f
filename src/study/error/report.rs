//! The study's rows as CSV and markdown, and the lines that sum them up: each series'
//! order of convergence and each WCSPH–DFSPH pair at equal density error.

use super::order::{Order, orders};
use super::{DFSPH, Row, WCSPH};

/// The rows as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "knob,label,engine,particles,spacing_m,dt_s,steps,wall_s,compression,com_m,profile_m,density,unstable\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},\"{}\",{},{},{:e},{:e},{},{:.4},{:e},{:e},{:e},{:e},\"{}\"\n",
            r.knob,
            r.label,
            r.engine,
            r.particles,
            r.spacing,
            r.dt,
            r.steps,
            r.wall_s,
            r.compression,
            r.com,
            r.profile,
            r.density,
            r.unstable.as_deref().unwrap_or("")
        ));
    }
    s
}

/// The rows as a markdown table, then the orders of convergence and the solver pairs.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| knob | case | engine | particles | steps | wall s | mean compression | com error m | profile error m | \
         density error |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let case = match &r.unstable {
            Some(why) => format!("{} (unstable {why})", r.label),
            None => r.label.clone(),
        };
        s.push_str(&format!(
            "| {} | {case} | {} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |\n",
            r.knob, r.engine, r.particles, r.steps, r.wall_s, r.compression, r.com, r.profile, r.density
        ));
    }
    for (title, lines) in
        [("Observed order of convergence", order_lines(&orders(rows))), ("Solvers", solver_lines(rows))]
    {
        if !lines.is_empty() {
            s.push_str(&format!("\n{title}:\n\n"));
            for l in lines {
                s.push_str(&format!("- {l}\n"));
            }
        }
    }
    s
}

/// One line per series and measure: e ∝ x^p between successive cases and fitted.
pub fn order_lines(orders: &[Order]) -> Vec<String> {
    orders
        .iter()
        .map(|o| {
            let x = if o.knob == "dt" { "dt" } else { "spacing" };
            let steps: Vec<String> = o.steps.iter().map(|p| format!("{p:.2}")).collect();
            format!(
                "{} error ∝ {x}^p: p = {} between successive cases, {:.2} fitted",
                o.measure,
                steps.join(", "),
                o.fit
            )
        })
        .collect()
}

/// One line per WCSPH case and the DFSPH case at its density error.
pub fn solver_lines(rows: &[Row]) -> Vec<String> {
    rows.windows(2)
        .filter(|w| w[0].knob == WCSPH && w[1].knob == DFSPH)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            format!(
                "{} / {}: mean compression {:.2e} / {:.2e}, centre-of-mass error {:.2e} m / {:.2e} m, wall time \
                 {:.2} s / {:.2} s ({:.2} ×)",
                a.label,
                b.label,
                a.compression,
                b.compression,
                a.com,
                b.com,
                a.wall_s,
                b.wall_s,
                b.wall_s / a.wall_s
            )
        })
        .collect()
}
