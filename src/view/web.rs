//! The viewer in a browser tab (docs/web.md): the page's query picks a built-in scene
//! (`?scene=NAME`) or the scene file the page was given (`?file`, its text in the
//! session storage), and `?particles=N` its size (else the desktop's calibration,
//! measured on a device of its own and awaited); the same window, controller, renderer
//! and panel as the desktop then run on WebGPU. What goes wrong is one line in the
//! page's `#status`.

mod verify;

use super::ViewError;
use super::calibrate::{self, Calibration, STORY_BUDGET};
use super::controller::Controller;
use super::render::Show;
use super::window::{self, WindowOptions};
use crate::gpu::Context;
use crate::scene::{DEFAULT_SCENE, Scene, init};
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

/// What the page's query asks for.
struct Query {
    scene: Option<String>,
    file: bool,
    particles: Option<usize>,
    /// `?verify[=STEPS]`: the GPU against the CPU reference instead of the viewer.
    verify: Option<u64>,
}

fn query() -> Query {
    let search = web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
    let mut q = Query { scene: None, file: false, particles: None, verify: None };
    for pair in search.trim_start_matches('?').split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        match k {
            "scene" => q.scene = Some(v.to_string()),
            "file" => q.file = true,
            "particles" => q.particles = v.parse().ok(),
            "verify" => q.verify = Some(v.parse().unwrap_or(verify::VERIFY_STEPS)),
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
    let (particles, steps) = (q.particles, q.verify);
    wasm_bindgen_futures::spawn_local(async move {
        let done = match steps {
            Some(steps) => verify::page(scene, name, particles, steps).await,
            None => open(scene, name, particles).await,
        };
        if let Err(e) = done {
            show_error(&e.to_string());
        }
    });
    Ok(())
}

/// The scene at `particles`, or as calibrated, in the page's window.
async fn open(scene: Scene, name: String, particles: Option<usize>) -> Result<(), ViewError> {
    let title = format!("sphview — {}", scene.title);
    let c = match particles {
        Some(0) => return Err(ViewError::Input("?particles must be ≥ 1".into())),
        Some(n) => {
            let s = scene.with_particles(n)?;
            let got = init::particle_count(&s);
            Calibration {
                note: format!("{got} particles (asked for {n})"),
                scene: s,
                particles: got,
                target_ratio: 1.0,
            }
        }
        None => {
            show(&format!("measuring this adapter on {name}…"));
            calibrated(&scene).await?
        }
    };
    let note = format!("{name}: {}", c.note.replace("--particles N", "?particles=N"));
    let make: window::MakeController = Box::new(move |ctx: Arc<Context>| {
        let mut controller = Controller::new_live(ctx, c.scene)?;
        controller.set_target_ratio(c.target_ratio);
        show(&note);
        Ok((controller, note))
    });
    let opts =
        WindowOptions { title, exit_after_frames: None, screenshot_dir: Default::default(), show: Show::default() };
    window::spawn(opts, make)
}

/// The desktop's calibration (src/view/calibrate.rs) on a device of the page's own,
/// its measurements awaited instead of blocked on.
async fn calibrated(scene: &Scene) -> Result<Calibration, ViewError> {
    let ctx = Arc::new(Context::browser().await?);
    let w_full = calibrate::wall_per_second_async(&ctx, scene, calibrate::MEASURED).await?;
    let w_small = if calibrate::plays_as_is(scene, STORY_BUDGET, w_full) {
        None
    } else {
        Some(calibrate::wall_per_second_async(&ctx, &calibrate::smaller(scene)?, calibrate::MEASURED).await?)
    };
    calibrate::choose(scene, STORY_BUDGET, w_full, |_| {
        w_small.ok_or_else(|| ViewError::Sim("the smaller copy was not measured".into()))
    })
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
