//! The page's `?verify` mode (docs/web.md): the desktop's `verify` (src/study/verify.rs)
//! on the browser's WebGPU against the CPU reference, run on the page's thread, its GPU
//! readbacks awaited; the same rows and bounds, shown as two tables in `#verify` and
//! published as `window.sphviewVerify` for tests.

use super::{show, show_error};
use crate::gpu::Context;
use crate::scene::{Scene, init};
use crate::study::verify::{self as study, Verification};
use crate::view::ViewError;
use std::sync::Arc;

/// The steps of `?verify` without a count: enough for the integrals to drift, few
/// enough for the single-threaded CPU reference.
pub const VERIFY_STEPS: u64 = 50;

/// Scenes larger than this are verified at this many particles (`?particles=N` sets it).
pub const VERIFY_PARTICLES: usize = 500;

/// Verifies `scene` (`name` in the page) over `steps` and shows the result.
pub async fn page(scene: Scene, name: String, particles: Option<usize>, steps: u64) -> Result<(), ViewError> {
    let scene = match particles {
        Some(0) => return Err(ViewError::Input("?particles must be ≥ 1".into())),
        Some(n) => scene.with_particles(n)?,
        None if init::particle_count(&scene) > VERIFY_PARTICLES => scene.with_particles(VERIFY_PARTICLES)?,
        None => scene,
    };
    hide_canvas();
    let ctx = Arc::new(Context::browser().await?);
    show(&format!("verifying {name} over {steps} steps on {} against the CPU reference…", ctx.describe()));
    let t0 = web_time::Instant::now();
    let v = study::verify_async(ctx.clone(), &scene, steps).await.map_err(ViewError::sim)?;
    let wall = t0.elapsed().as_secs_f64();
    tables(&v, &format!("{name}: {} particles, {}, {wall:.1} s", v.particles, ctx.describe()));
    let failed = v.failures();
    publish(&v, &failed);
    if failed.is_empty() {
        show(&format!("verify {name}: all within bounds ({} particles, {} steps)", v.particles, v.steps));
    } else {
        show_error(&format!("verify {name}: beyond the bounds: {}", failed.join(", ")));
    }
    Ok(())
}

fn hide_canvas() {
    let document = web_sys::window().and_then(|w| w.document());
    if let Some(c) = document.and_then(|d| d.get_element_by_id("sphview")) {
        let _ = c.set_attribute("hidden", "");
    }
}

/// The command's two tables, as HTML, into `#verify`; a row beyond its bound is marked.
fn tables(v: &Verification, caption: &str) {
    let row = |cells: &[String], passed: bool, tag: &str| {
        let mark = if passed { "" } else { " class=\"beyond\"" };
        let cells: String = cells.iter().map(|c| format!("<{tag}>{}</{tag}>", escape(c))).collect();
        format!("<tr{mark}>{cells}</tr>")
    };
    let head = |cols: &[&str]| row(&cols.iter().map(|c| c.to_string()).collect::<Vec<_>>(), true, "th");
    let fields: String = v.fields.iter().map(|r| row(&r.cells(), r.passed(), "td")).collect();
    let drift: String = v.drift.iter().map(|r| row(&r.cells(), r.passed(), "td")).collect();
    let [a, b] = study::FIELDS_NOTE;
    let html = format!(
        "<p>{}</p><table id=\"verify-fields\"><caption>{} {}</caption>{}{fields}</table>\
         <table id=\"verify-drift\"><caption>after {} steps</caption>{}{drift}</table>\
         <p>outside the container: gpu {}, cpu {}</p>",
        escape(caption),
        escape(a),
        escape(b),
        head(&study::FIELD_COLUMNS),
        v.steps,
        head(&study::DRIFT_COLUMNS),
        v.outside.0,
        v.outside.1,
    );
    let document = web_sys::window().and_then(|w| w.document());
    if let Some(e) = document.and_then(|d| d.get_element_by_id("verify")) {
        e.set_inner_html(&html);
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `window.sphviewVerify`: particles, steps, the rows compared and what exceeded its bound.
fn publish(v: &Verification, failed: &[String]) {
    let Some(w) = web_sys::window() else { return };
    let o = js_sys::Object::new();
    let set = |k: &str, v: wasm_bindgen::JsValue| {
        let _ = js_sys::Reflect::set(&o, &k.into(), &v);
    };
    set("particles", (v.particles as f64).into());
    set("steps", (v.steps as f64).into());
    set("rows", ((v.fields.len() + v.drift.len()) as f64).into());
    let list = js_sys::Array::new();
    for f in failed {
        list.push(&f.into());
    }
    set("failures", list.into());
    let _ = js_sys::Reflect::set(&w, &"sphviewVerify".into(), &o);
}
