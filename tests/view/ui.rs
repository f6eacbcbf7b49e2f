//! The viewer's UI state and events without a window: keys change the view or send
//! events, the live turn rotates gravity like the timeline's angle, and the camera's
//! matrices keep the box in view.

use sphview::scene::Scene;
use sphview::sim::params::Params;
use sphview::sim::timeline::Overrides;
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
