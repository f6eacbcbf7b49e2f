//! Every number on the command line is read by one of these parsers (clap's
//! `value_parser`): finite, in its stated range, or a one-line usage error naming the
//! option, the range and what was given (docs/health.md, Inputs). Limits that depend on
//! the scene (simulated steps, grid cells) are checked where the scene is known.

use crate::number::short;
use std::ops::RangeInclusive;

/// A number that is not finite is never an input: NaN fails every comparison.
fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("expected a number, got {s:?}"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("must be a finite number, got {s}")) }
}

/// A time, s: finite and ≥ 0.
pub fn time(s: &str) -> Result<f64, String> {
    non_negative(s).map_err(|_| format!("must be a time ≥ 0 s, got {s}"))
}

/// Finite and > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 { Ok(v) } else { Err(format!("must be > 0, got {s}")) }
}

/// Finite and ≥ 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v >= 0.0 { Ok(v) } else { Err(format!("must be ≥ 0, got {s}")) }
}

/// Finite, as f32 (a position in the scene).
pub fn finite_f32(s: &str) -> Result<f32, String> {
    let v = finite(s)?;
    if v.abs() <= f64::from(f32::MAX) { Ok(v as f32) } else { Err(format!("must be a finite f32, got {s}")) }
}

/// lo ≤ v < hi.
pub fn half_open(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s| {
        let v = finite(s)?;
        if (lo..hi).contains(&v) { Ok(v) } else { Err(format!("must be in [{}, {}), got {s}", short(lo), short(hi))) }
    }
}

/// lo ≤ v ≤ hi.
pub fn closed(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s| {
        let v = finite(s)?;
        if (lo..=hi).contains(&v) { Ok(v) } else { Err(format!("must be in [{}, {}], got {s}", short(lo), short(hi))) }
    }
}

/// A whole number in `range`, as the option's type.
pub fn count<T: TryFrom<u64>>(
    range: RangeInclusive<u64>,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static {
    move |s| {
        let bad = || match range.end() {
            &u64::MAX => format!("must be a whole number ≥ {}, got {s}", range.start()),
            end => format!("must be a whole number in {}..={end}, got {s}", range.start()),
        };
        let v: u64 = s.trim().parse().map_err(|_| bad())?;
        if range.contains(&v) { T::try_from(v).map_err(|_| bad()) } else { Err(bad()) }
    }
}

/// clap's error on one line: its first paragraph (the message, and the values it lists)
/// with the tip that may follow, without the usage block.
pub fn one_line(rendered: &str) -> String {
    let mut paragraphs = rendered.split("\n\n").map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "));
    let mut line = paragraphs.next().unwrap_or_default();
    for p in paragraphs.filter(|p| p.starts_with("tip:")) {
        line = format!("{line} ({p})");
    }
    line
}
