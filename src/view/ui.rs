//! The panel (egui) and the keys: they change the view's own state ([`UiState`]) and
//! send [`Event`]s to the controller, never touching the simulation themselves
//! (docs/viewer.md, "Keys").

use super::camera::Camera;
use super::colour::{Ramp, to_srgb8};
use super::controller::{Event, Status};
use super::render::sensor::{Axis, SensorStyle};
use super::render::{ColourBy, Show, ViewOptions};
pub use super::sensor::SensorUi;
use crate::sim::params::Params;
use crate::surface::Preset;
use crate::surface::sensor::Quantity;
use winit::keyboard::{Key, NamedKey};

/// Everything the view keeps apart from the simulation.
pub struct UiState {
    pub options: ViewOptions,
    pub camera: Camera,
    pub home: Camera,
    pub sensor: SensorUi,
    pub panel: bool,
    pub screenshot: bool,
    pub quit: bool,
    /// The container's extent along each axis (for the sensor's offset slider).
    pub lo: [f32; 3],
    pub hi: [f32; 3],
}

/// Lines the HUD shows besides the status.
pub struct Hud<'a> {
    pub fps: f64,
    pub adapter: &'a str,
    pub note: &'a str,
}

/// Degrees one key press turns the box.
const TURN_STEP: f64 = 15.0;

impl UiState {
    pub fn new(p: &Params) -> Self {
        let camera = Camera::for_box(&p.container);
        let (lo, hi) = p.container.bounds();
        let f = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
        let (lo, hi) = (f(lo), f(hi));
        Self {
            options: ViewOptions::for_params(p),
            camera,
            home: camera,
            sensor: SensorUi {
                on: false,
                quantity: Quantity::Pressure,
                style: SensorStyle {
                    axis: Axis::Z,
                    offset: 0.5 * (lo[2] + hi[2]),
                    range: Quantity::Pressure.default_range(p),
                    ramp: Ramp::Cyan,
                    arrows: false,
                    arrow_scale: 0.05,
                },
                fit: false,
                fitted: None,
                arrows_fitted: None,
            },
            panel: true,
            screenshot: false,
            quit: false,
            lo,
            hi,
        }
    }

    /// A key press: view changes here, simulation changes as events.
    pub fn key(&mut self, key: &Key, st: &Status, p: &Params, events: &mut Vec<Event>) {
        let turn = |d: f64| Event::Turn(st.overrides.turn_deg + d);
        match key {
            Key::Named(NamedKey::Space) => events.push(Event::TogglePause),
            Key::Named(NamedKey::Escape) => self.quit = true,
            Key::Named(NamedKey::Tab) => self.panel = !self.panel,
            Key::Named(NamedKey::PageUp) => self.move_sensor(0.05),
            Key::Named(NamedKey::PageDown) => self.move_sensor(-0.05),
            Key::Character(c) => match c.as_str() {
                "n" | "." => events.push(Event::Step),
                "r" => events.push(Event::Restart),
                "+" | "=" => events.push(Event::Substeps(Some(st.substeps.saturating_mul(2).max(1)))),
                "-" => events.push(Event::Substeps(Some((st.substeps / 2).max(1)))),
                "a" => events.push(Event::Substeps(None)),
                "g" => events.push(Event::Gravity(!st.overrides.gravity)),
                "c" => events.push(Event::Central(!st.overrides.central)),
                "[" => events.push(turn(-TURN_STEP)),
                "]" => events.push(turn(TURN_STEP)),
                "0" => events.push(Event::Turn(0.0)),
                "v" => {
                    self.options.show = match self.options.show {
                        Show::Particles => Show::Surfels,
                        Show::Surfels => Show::Both,
                        Show::Both => Show::Water,
                        Show::Water => Show::Particles,
                    }
                }
                "l" => self.options.show = if self.options.show == Show::Water { Show::Particles } else { Show::Water },
                "b" => self.options.container = !self.options.container,
                "d" => self.options.diffuse = !self.options.diffuse,
                "t" => {
                    self.options.surface = match self.options.surface {
                        Preset::Fluid => Preset::Thesis,
                        Preset::Thesis => Preset::Fluid,
                    }
                }
                "q" => {
                    let i = ColourBy::ALL.iter().position(|&c| c == self.options.colour_by).unwrap_or(0);
                    self.options.colour_by = ColourBy::ALL[(i + 1) % ColourBy::ALL.len()];
                    self.options.range = self.options.colour_by.default_range(p);
                }
                "s" => self.sensor.on = !self.sensor.on,
                "x" => self.sensor.style.axis = Axis::X,
                "y" => self.sensor.style.axis = Axis::Y,
                "z" => self.sensor.style.axis = Axis::Z,
                "w" => self.sensor.style.arrows = !self.sensor.style.arrows,
                "f" => self.sensor.fit = self.sensor.on,
                "p" => self.screenshot = true,
                "h" => self.camera = self.home,
                _ => {}
            },
            _ => {}
        }
    }

    fn move_sensor(&mut self, fraction: f32) {
        let k = self.sensor.style.axis.index();
        let s = &mut self.sensor.style;
        s.offset = (s.offset + fraction * (self.hi[k] - self.lo[k])).clamp(self.lo[k], self.hi[k]);
    }

    /// The panel: HUD, simulation controls (as events), view and sensor settings.
    pub fn panel(&mut self, ctx: &egui::Context, st: &Status, hud: &Hud, p: &Params, events: &mut Vec<Event>) {
        if !self.panel {
            return;
        }
        egui::Window::new("sphview").default_pos([10.0, 10.0]).default_width(260.0).show(ctx, |ui| {
            ui.label(format!("{:.1} frames/s   {:.0} steps/s", hud.fps, st.steps_per_s));
            ui.label(format!("t = {:.2} s   {:.3}× real time (aim {:.3}×)", st.time, st.ratio, st.target_ratio));
            ui.label(format!("{} particles   box {:.0}°", st.particles, st.angle_deg));
            if let Some((div, dens, err, dt)) = st.solves {
                ui.label(format!(
                    "dfsph: {dens} density + {div} divergence iterations, error {:.3} %, dt {:.2} ms",
                    100.0 * err,
                    1e3 * dt
                ));
            }
            ui.label(hud.adapter);
            if !hud.note.is_empty() {
                ui.small(hud.note);
            }
            if let Some(why) = &st.stopped {
                ui.colored_label(egui::Color32::from_rgb(255, 110, 90), format!("stopped by the health check: {why}"));
                ui.small("restart (r) to run again; docs/health.md");
            }
            if let Some(why) = &st.waived {
                ui.colored_label(egui::Color32::from_rgb(255, 190, 90), format!("going on as allowed: {why}"));
            }
            ui.separator();
            ui.horizontal(|ui| {
                if ui.button(if st.paused { "run (space)" } else { "pause (space)" }).clicked() {
                    events.push(Event::TogglePause);
                }
                if ui.button("step (n)").clicked() {
                    events.push(Event::Step);
                }
                if ui.button("restart (r)").clicked() {
                    events.push(Event::Restart);
                }
            });
            if st.replay {
                let mut t = st.time;
                if ui.add(egui::Slider::new(&mut t, st.span[0]..=st.span[1]).text("time, s")).changed() {
                    events.push(Event::Seek(t));
                }
                let mut speed = st.speed;
                if ui.add(egui::Slider::new(&mut speed, 0.05..=10.0).logarithmic(true).text("speed")).changed() {
                    events.push(Event::Speed(speed));
                }
            } else {
                let mut auto = st.auto_substeps;
                let mut n = st.substeps;
                ui.horizontal(|ui| {
                    if ui.checkbox(&mut auto, "auto (a)").changed() {
                        events.push(Event::Substeps(if auto { None } else { Some(n) }));
                    }
                    if ui.add(egui::Slider::new(&mut n, 1..=1024).logarithmic(true).text("steps/frame")).changed() {
                        events.push(Event::Substeps(Some(n)));
                    }
                });
                let (mut g, mut c) = (st.overrides.gravity, st.overrides.central);
                ui.horizontal(|ui| {
                    if ui.checkbox(&mut g, "gravity (g)").changed() {
                        events.push(Event::Gravity(g));
                    }
                    if ui.checkbox(&mut c, "central force (c)").changed() {
                        events.push(Event::Central(c));
                    }
                });
                let mut turn = st.overrides.turn_deg;
                if ui.add(egui::Slider::new(&mut turn, -180.0..=180.0).text("turn °  ([ ] 0)")).changed() {
                    events.push(Event::Turn(turn));
                }
            }
            ui.separator();
            self.view_controls(ui, p);
            ui.separator();
            self.sensor_controls(ui, p);
            ui.small("drag: orbit · right drag: pan · wheel: zoom · h: home · p: screenshot · tab: panel");
        });
    }

    fn view_controls(&mut self, ui: &mut egui::Ui, p: &Params) {
        let o = &mut self.options;
        ui.horizontal(|ui| {
            ui.label("view (v)");
            ui.selectable_value(&mut o.show, Show::Particles, "particles");
            ui.selectable_value(&mut o.show, Show::Surfels, "surfels");
            ui.selectable_value(&mut o.show, Show::Both, "both");
            ui.selectable_value(&mut o.show, Show::Water, "water (l)");
        });
        if o.show == Show::Water {
            let w = &mut o.water;
            ui.add(egui::Slider::new(&mut w.sigma, 0.0..=8.0).text("water blur σ, radii"));
            ui.add(egui::Slider::new(&mut w.rounds, 1..=4).text("blur rounds (x and y)"));
        }
        ui.horizontal(|ui| {
            ui.checkbox(&mut o.container, "container (b)");
            ui.checkbox(&mut o.diffuse, "diffuse splats (d)");
        });
        let mut thesis = o.surface == Preset::Thesis;
        if ui
            .checkbox(&mut thesis, "thesis surface (t)")
            .on_hover_text("the thesis's colour level c ≈ 0, about one support outside the fluid")
            .changed()
        {
            o.surface = if thesis { Preset::Thesis } else { Preset::Fluid };
        }
        let before = o.colour_by;
        egui::ComboBox::from_label("colour (q)").selected_text(o.colour_by.name()).show_ui(ui, |ui| {
            for c in ColourBy::ALL {
                ui.selectable_value(&mut o.colour_by, c, c.name());
            }
        });
        if o.colour_by != before {
            o.range = o.colour_by.default_range(p);
        }
        if o.colour_by != ColourBy::None {
            range(ui, &mut o.range);
            legend(ui, o.ramp, o.range);
        }
        ui.add(egui::Slider::new(&mut o.radius, 0.1 * p.spacing as f32..=2.0 * p.spacing as f32).text("radius, m"));
    }

    fn sensor_controls(&mut self, ui: &mut egui::Ui, p: &Params) {
        let s = &mut self.sensor;
        ui.horizontal(|ui| {
            ui.checkbox(&mut s.on, "sensor (s)");
            ui.checkbox(&mut s.style.arrows, "arrows (w)");
        });
        if !s.on {
            return;
        }
        ui.horizontal(|ui| {
            ui.label("axis");
            for (a, name) in [(Axis::X, "X"), (Axis::Y, "Y"), (Axis::Z, "Z")] {
                ui.selectable_value(&mut s.style.axis, a, name);
            }
        });
        let k = s.style.axis.index();
        ui.add(egui::Slider::new(&mut s.style.offset, self.lo[k]..=self.hi[k]).text("offset, m (PgUp/PgDn)"));
        let before = s.quantity;
        egui::ComboBox::from_label("quantity").selected_text(s.quantity.name()).show_ui(ui, |ui| {
            for q in Quantity::ALL {
                ui.selectable_value(&mut s.quantity, q, q.name());
            }
        });
        if s.quantity != before {
            // Until the next frame fits it to the slice.
            s.style.range = s.quantity.default_range(p);
        }
        ui.horizontal(|ui| {
            range(ui, &mut s.style.range);
            if ui.button("fit (f)").on_hover_text("the range (and arrows) to the slice's values now").clicked() {
                s.fit = true;
            }
        });
        ui.small(format!("{}, {}", s.quantity.name(), s.quantity.unit(p.dim)));
        legend(ui, s.style.ramp, s.style.range);
        if s.style.arrows {
            let fitted = s.arrows_fitted.map_or(String::new(), |v| format!(" (longest: {v:.3} m/s)"));
            ui.small(format!("arrows: {:.3} m per m/s{fitted}", s.style.arrow_scale));
        }
    }
}

fn range(ui: &mut egui::Ui, r: &mut [f32; 2]) {
    ui.horizontal(|ui| {
        ui.label("range");
        let speed = (0.01 * (r[1] - r[0]).abs()).max(1e-6);
        ui.add(egui::DragValue::new(&mut r[0]).speed(speed));
        ui.add(egui::DragValue::new(&mut r[1]).speed(speed));
    });
}

/// The ramp as a bar with its range's ends.
fn legend(ui: &mut egui::Ui, ramp: Ramp, r: [f32; 2]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(220.0, 14.0), egui::Sense::hover());
    let steps = 32;
    for i in 0..steps {
        let t = (i as f32 + 0.5) / steps as f32;
        let [cr, cg, cb] = to_srgb8(ramp.at(t));
        let x0 = rect.left() + rect.width() * i as f32 / steps as f32;
        let x1 = rect.left() + rect.width() * (i + 1) as f32 / steps as f32;
        let cell = egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1, rect.bottom()));
        ui.painter().rect_filled(cell, 0.0, egui::Color32::from_rgb(cr, cg, cb));
    }
    ui.horizontal(|ui| {
        ui.small(format!("{:.3e}", r[0]));
        ui.add_space(120.0);
        ui.small(format!("{:.3e}", r[1]));
    });
}
