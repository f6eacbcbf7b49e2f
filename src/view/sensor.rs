//! The sensor's view state: what the slice shows, and when its colour range and its
//! arrows' length are fitted to the slice's samples (docs/viewer.md, "Sensor"): the
//! range the first time the slice is shown and whenever its quantity changes, the arrows
//! the first time they are shown, both on `f`. In between they hold, so a colour and a
//! length mean the same value over time.

use super::render::sensor::SensorStyle;
use crate::surface::sensor::{Quantity, fit_range, max_in_plane_speed};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorUi {
    pub on: bool,
    pub quantity: Quantity,
    pub style: SensorStyle,
    /// Asked for (f): fit the range, and the arrows when shown, to the slice now.
    pub fit: bool,
    /// The quantity the range was last fitted to; `None`: not yet.
    pub fitted: Option<Quantity>,
    /// The slice's largest in-plane speed the arrows were last fitted to, m/s.
    pub arrows_fitted: Option<f32>,
}

impl SensorUi {
    /// Whether a fit is due, so the slice's samples are wanted (one readback).
    pub fn wants_fit(&self) -> bool {
        self.on
            && (self.fit || self.fitted != Some(self.quantity) || (self.style.arrows && self.arrows_fitted.is_none()))
    }

    /// Fits what is due to the slice's `samples`: the range to their 2nd–98th percentile
    /// ([`fit_range`]), the arrows so that the longest spans `gap`, the distance between
    /// arrows, m. A slice without fluid (or, for the arrows, at rest) leaves the fit due.
    pub fn fit_to(&mut self, samples: &[[f32; 4]], gap: f32) {
        let asked = std::mem::take(&mut self.fit);
        if (asked || self.fitted != Some(self.quantity))
            && let Some(r) = fit_range(samples)
        {
            self.style.range = r;
            self.fitted = Some(self.quantity);
        }
        if self.style.arrows && (asked || self.arrows_fitted.is_none()) {
            let v = max_in_plane_speed(samples, self.style.axis);
            if v > 0.0 && v.is_finite() {
                self.style.arrow_scale = gap / v;
                self.arrows_fitted = Some(v);
            }
        }
    }
}
