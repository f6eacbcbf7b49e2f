//! The viewer's UI state and events without a window: keys change the view or send
//! events, the live turn rotates gravity like the timeline's angle, and the camera's
//! matrices keep the box in view.

use sphview::scene::Scene;
use sphview::sim::params::Params;
use sphview::sim::timeline::{Environment, Overrides};
use sphview::view::camera::{Camera, box_turn};
use sphview::view::controller::{Event, Status};
use sphview::view::render::Show;
use sphview::view::ui::UiState;
use winit::keyboard::{Key, NamedKey};

fn press(ui: &mut UiState, p: &Params, st: &Status, k: Key) -> Vec<Event> {
    let mut ev = Vec::new();
    ui.key(&k, st, p, &mut ev);
    ev
}

#[test]
fn keys_change_the_view_or_send_events() {
    let p = Params::new(&Scene::builtin_default());
    let mut ui = UiState::new(&p);
    let st =
        Status { substeps: 4, overrides: Overrides { turn_deg: 30.0, ..Overrides::default() }, ..Status::default() };
    let ch = |c: &str| Key::Character(c.into());
    assert_eq!(press(&mut ui, &p, &st, Key::Named(NamedKey::Space)), vec![Event::TogglePause]);
    assert_eq!(press(&mut ui, &p, &st, ch("g")), vec![Event::Gravity(false)]);
    assert_eq!(press(&mut ui, &p, &st, ch("c")), vec![Event::Central(false)]);
    assert_eq!(press(&mut ui, &p, &st, ch("]")), vec![Event::Turn(45.0)]);
    assert_eq!(press(&mut ui, &p, &st, ch("[")), vec![Event::Turn(15.0)]);
    assert_eq!(press(&mut ui, &p, &st, ch("+")), vec![Event::Substeps(Some(8))]);
    assert_eq!(press(&mut ui, &p, &st, ch("-")), vec![Event::Substeps(Some(2))]);
    assert_eq!(press(&mut ui, &p, &st, ch("a")), vec![Event::Substeps(None)]);
    // View keys change the UI state only.
    assert!(press(&mut ui, &p, &st, ch("v")).is_empty());
    assert_eq!(ui.options.show, Show::Surfels);
    assert!(press(&mut ui, &p, &st, ch("b")).is_empty());
    assert!(!ui.options.container);
    // The fluid surface by default; t swaps to the thesis's and back.
    assert_eq!(ui.options.surface, sphview::surface::Preset::Fluid);
    assert!(press(&mut ui, &p, &st, ch("t")).is_empty());
    assert_eq!(ui.options.surface, sphview::surface::Preset::Thesis);
    press(&mut ui, &p, &st, ch("t"));
    assert_eq!(ui.options.surface, sphview::surface::Preset::Fluid);
    let before = ui.options.colour_by;
    press(&mut ui, &p, &st, ch("q"));
    assert_ne!(ui.options.colour_by, before);
    assert_eq!(ui.options.range, ui.options.colour_by.default_range(&p));
    press(&mut ui, &p, &st, ch("s"));
    press(&mut ui, &p, &st, Key::Named(NamedKey::PageUp));
    assert!(ui.sensor.on && ui.sensor.style.offset > 0.5, "sensor moved up: {}", ui.sensor.style.offset);
}

#[test]
fn the_live_turn_rotates_gravity_and_the_picture_alike() {
    let p = Params::new(&Scene::builtin_default());
    let env = p.timeline.at(12.0);
    let g = env.gravity[1].abs();
    let turned = Overrides { turn_deg: 90.0, ..Overrides::default() }.apply(env);
    // The box turned +90° about Z: in its frame gravity points along −x.
    assert!((turned.gravity[0] + g).abs() < 1e-9 && turned.gravity[1].abs() < 1e-9, "{:?}", turned.gravity);
    // The renderer turns the box by the same angle, so gravity is straight down on screen.
    let m = box_turn(glam::Vec3::splat(0.5), turned.angle_deg);
    let down = m.transform_vector3(glam::Vec3::new(turned.gravity[0] as f32, turned.gravity[1] as f32, 0.0));
    assert!(down.x.abs() < 1e-5 && down.y < 0.0, "{down:?}");
    let off = Overrides { gravity: false, ..Overrides::default() }.apply(env);
    assert_eq!(off.gravity, [0.0; 3]);
    // No change leaves the timeline's gravity as it is; an upward one (a negative
    // keyframe) stays upward when turned (it used to come out downward).
    assert_eq!(Overrides::default().apply(env), env);
    let up = Environment { gravity: [0.0, 5.0, 0.0], ..env };
    let turned_up = Overrides { turn_deg: 90.0, ..Overrides::default() }.apply(up).gravity;
    assert!((turned_up[0] - 5.0).abs() < 1e-9 && turned_up[1].abs() < 1e-9, "{turned_up:?}");
    let during = p.timeline.at(5.0);
    assert!(
        during.central.is_some()
            && Overrides { central: false, ..Overrides::default() }.apply(during).central.is_none()
    );
}

#[test]
fn the_default_camera_sees_the_whole_box() {
    let p = Params::new(&Scene::builtin_default());
    let cam = Camera::for_box(&p.container);
    let (view, proj) = cam.matrices(16.0 / 9.0);
    for corner in 0..8 {
        let c = glam::Vec3::new((corner & 1) as f32, ((corner >> 1) & 1) as f32, ((corner >> 2) & 1) as f32);
        let clip = proj * view * c.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0 && (0.0..1.0).contains(&ndc.z), "corner {c} at {ndc}");
    }
}

#[test]
fn the_sensor_fits_when_first_shown_and_when_its_quantity_changes_then_holds() {
    use sphview::surface::sensor::Quantity;
    let p = Params::new(&Scene::builtin_default());
    let mut ui = UiState::new(&p);
    let s = &mut ui.sensor;
    assert!(!s.wants_fit(), "off: nothing to fit");
    s.on = true;
    assert!(s.wants_fit(), "shown the first time");
    // Outside the fluid every sample is zero: nothing to fit, the fit stays due.
    s.fit_to(&[[0.0; 4]; 8], 0.05);
    assert!(s.wants_fit() && s.fitted.is_none());
    let ramp = |scale: f32| -> Vec<[f32; 4]> { (1..=101).map(|i| [scale * i as f32, 0.0, 0.0, 0.0]).collect() };
    s.fit_to(&ramp(10.0), 0.05);
    assert_eq!(s.style.range, [30.0, 990.0], "2nd to 98th percentile");
    assert!(!s.wants_fit(), "then it holds");
    s.quantity = Quantity::Density;
    assert!(s.wants_fit(), "another quantity");
    s.fit_to(&ramp(1.0), 0.05);
    assert_eq!((s.style.range, s.fitted), ([3.0, 99.0], Some(Quantity::Density)));
    // Arrows: fitted the first time they are shown, once the slice moves, so that the
    // longest in-plane speed spans the gap between arrows; the normal component is left out.
    s.style.arrows = true;
    assert!(s.wants_fit());
    let at_rest = ramp(1.0);
    s.fit_to(&at_rest, 0.05);
    assert!(s.wants_fit() && s.arrows_fitted.is_none(), "at rest: still due");
    let mut moving = ramp(1.0);
    moving[7] = [1.0, 3.0, 4.0, 100.0];
    s.fit_to(&moving, 0.05);
    assert_eq!(s.arrows_fitted, Some(5.0), "|(3, 4)| in the slice ⟂ Z");
    assert!((s.style.arrow_scale - 0.01).abs() < 1e-7, "{}", s.style.arrow_scale);
    assert_eq!(s.style.range, [3.0, 99.0], "the range held");
    assert!(!s.wants_fit());
    // f refits both.
    press(&mut ui, &p, &Status::default(), Key::Character("f".into()));
    assert!(ui.sensor.wants_fit());
    ui.sensor.fit_to(&ramp(2.0), 0.05);
    assert_eq!(ui.sensor.style.range, [6.0, 198.0]);
    assert!(!ui.sensor.wants_fit());
}

#[test]
fn the_water_view_is_one_key_away_and_in_the_view_cycle() {
    let p = Params::new(&Scene::builtin_default());
    let mut ui = UiState::new(&p);
    let st = Status::default();
    assert!(press(&mut ui, &p, &st, Key::Character("l".into())).is_empty());
    assert_eq!(ui.options.show, Show::Water);
    assert!(!ui.options.show.particles() && !ui.options.show.surfels(), "the water draws neither itself");
    press(&mut ui, &p, &st, Key::Character("l".into()));
    assert_eq!(ui.options.show, Show::Particles);
    ui.options.show = Show::Both;
    press(&mut ui, &p, &st, Key::Character("v".into()));
    assert_eq!(ui.options.show, Show::Water);
    press(&mut ui, &p, &st, Key::Character("v".into()));
    assert_eq!(ui.options.show, Show::Particles);
}

#[test]
fn a_software_adapter_draws_the_scene_at_half_size_but_not_below_640_by_360() {
    use sphview::view::window::scale::internal_size;
    assert_eq!(internal_size([1280, 720], false), [1280, 720]);
    assert_eq!(internal_size([1920, 1080], true), [960, 540]);
    assert_eq!(internal_size([1280, 720], true), [640, 360]);
    assert_eq!(internal_size([800, 600], true), [640, 360]);
    assert_eq!(internal_size([320, 200], true), [320, 200]);
}
