//! The viewer in a browser tab (docs/web.md): the page's query picks a built-in scene
//! (`?scene=NAME`) or the scene file the page was given (`?file`, its text in the
//! session storage), and `?particles=N` its size; the same window, controller,
//! renderer and panel as the desktop then run on WebGPU. What goes wrong is one line
//! in the page's `#status`.

use super::ViewError;
use super::controller::Controller;
use super::window::{self, WindowOptions};
use crate::gpu::Context;
use crate::scene::{DEFAULT_SCENE, Scene};
use std::sync::Arc;
use wasm_bindgen::JsCast as _;

/// The scenes the page offers, by the name `?scene=` takes.
pub const BUILT_IN: [(&str, &str); 6] = [
    ("default", DEFAULT_SCENE),
    ("dam-break", include_str!("../../scenes/dam-break.toml")),
    ("dam-break-2d", include_str!("../../scenes/dam-break-2d.toml")),
    ("thesis-2d", include_str!("../../scenes/thesis-2d.toml")),
    ("thesis-3d", include_str!("../../scenes/thesis-3d.toml")),
    ("dam-break-2d-dfsph", include_str!("../../scenes/experimental/validation-dam-break-2d-dfsph.toml")),
];

/// Where the page keeps a scene file it was given, across the reload that starts it.
pub const STORED_SCENE: &str = "sphview-scene";

/// The particles the page starts a scene with when the query names none: what a
/// software adapter (SwiftShader) steps at a watchable pace.
pub const WEB_PARTICLES: usize = 4000;

/// What the page's query asks for.
struct Query {
    scene: Option<String>,
    file: bool,
    particles: Option<usize>,
}

fn query() -> Query {
    let search = web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
    let mut q = Query { scene: None, file: false, particles: None };
    for pair in search.trim_start_matches('?').split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        match k {
            "scene" => q.scene = Some(v.to_string()),
            "file" => q.file = true,
            "particles" => q.particles = v.parse().ok(),
            _ => {}
        }
    }
    q
}

/// Shows one line in the page's `#status` (and on the console).
pub fn show(line: &str) {
    web_sys::console::log_1(&line.into());
    if let Some(e) = web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id("status")) {
        e.set_text_content(Some(line));
    }
}

/// Shows why the viewer stopped, marked as an error for the page and its tests.
pub fn show_error(line: &str) {
    show(&format!("error: {line}"));
    if let Some(e) = web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id("status")) {
        let _ = e.set_attribute("data-error", "1");
    }
}

/// `text` checked as a scene file named `name`: `None` when it is one, else the
/// one-line error the desktop would print (the page calls this before it reloads).
pub fn check_scene(text: &str, name: &str) -> Option<String> {
    Scene::parse(text, name).err().map(|e| e.to_string())
}

/// The scene the query asks for, as (scene, its name).
fn chosen(q: &Query) -> Result<(Scene, String), ViewError> {
    if q.file {
        let storage = web_sys::window().and_then(|w| w.session_storage().ok().flatten());
        let text = storage.and_then(|s| s.get_item(STORED_SCENE).ok().flatten()).ok_or_else(|| {
            ViewError::Input("?file names the scene file opened in this page, and none was opened".into())
        })?;
        return Ok((Scene::parse(&text, "the opened scene file")?, "the opened scene file".into()));
    }
    let name = q.scene.as_deref().unwrap_or("default");
    let text = BUILT_IN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
        ViewError::Input(format!("?scene={name} names no built-in scene; they are: {}", names.join(", ")))
    })?;
    Ok((Scene::parse(text, &format!("<built-in {name}.toml>"))?, name.to_string()))
}

/// Whether the browser offers WebGPU at all.
fn has_webgpu() -> bool {
    let navigator = web_sys::window().map(|w| w.navigator());
    navigator.is_some_and(|n| js_sys::Reflect::has(n.unchecked_ref(), &"gpu".into()).unwrap_or(false))
}

/// Starts the viewer in the page; what stops it is shown there.
pub fn start() {
    std::panic::set_hook(Box::new(|info| show_error(&format!("the viewer panicked: {info}"))));
    if !has_webgpu() {
        show_error(
            "this browser offers no WebGPU (navigator.gpu): use a current Chrome, Edge or Firefox, or enable \
             it (chrome://flags/#enable-unsafe-webgpu)",
        );
        return;
    }
    if let Err(e) = run(&query()) {
        show_error(&e.to_string());
    }
}

fn run(q: &Query) -> Result<(), ViewError> {
    let (scene, name) = chosen(q)?;
    let particles = q.particles;
    let title = format!("sphview — {}", scene.title);
    show(&format!("starting {name} on WebGPU…"));
    let make: window::MakeController = Box::new(move |ctx: Arc<Context>| {
        let n = particles.unwrap_or_else(|| crate::scene::init::particle_count(&scene).min(WEB_PARTICLES));
        let s = scene.with_particles(n)?;
        let note = format!("{} particles of {name} ({})", crate::scene::init::particle_count(&s), ctx.describe());
        let controller = Controller::new_live(ctx, s)?;
        show(&note);
        Ok((controller, note))
    });
    let opts = WindowOptions { title, exit_after_frames: None, screenshot_dir: Default::default() };
    window::spawn(opts, make)
}

/// Publishes what has been drawn as `window.sphviewFrames` (frames, wall s, steps,
/// simulated s, particles, and why the health check stopped it, if it did).
pub fn publish(p: &super::window::Played) {
    let Some(w) = web_sys::window() else { return };
    let o = js_sys::Object::new();
    let set = |k: &str, v: wasm_bindgen::JsValue| {
        let _ = js_sys::Reflect::set(&o, &k.into(), &v);
    };
    set("frames", (p.frames as f64).into());
    set("wall", p.wall.into());
    set("steps", (p.steps as f64).into());
    set("simulated", p.simulated.into());
    set("particles", p.particles.into());
    set("stopped", p.stopped.clone().map_or(wasm_bindgen::JsValue::NULL, |s| s.into()));
    let _ = js_sys::Reflect::set(&w, &"sphviewFrames".into(), &o);
}
