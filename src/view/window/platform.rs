//! What differs between a native window and a page's canvas (docs/web.md): where the
//! window goes, how a future runs (blocked on natively, spawned in the browser, where
//! nothing may block) and where a failure is told.

use std::future::Future;
use winit::window::WindowAttributes;

#[cfg(not(target_arch = "wasm32"))]
pub fn attributes(attrs: WindowAttributes) -> WindowAttributes {
    attrs
}

/// The page's canvas `#sphview` when it has one, else a canvas appended to the body.
#[cfg(target_arch = "wasm32")]
pub fn attributes(attrs: WindowAttributes) -> WindowAttributes {
    use wasm_bindgen::JsCast as _;
    use winit::platform::web::WindowAttributesExtWebSys as _;
    let canvas = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("sphview"))
        .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok());
    match canvas {
        Some(c) => attrs.with_canvas(Some(c)),
        None => attrs.with_append(true),
    }
}

#[cfg(not(target_arch = "wasm32"))]
pub fn spawn(f: impl Future<Output = ()> + 'static) {
    crate::gpu::context::block_on(f);
}

#[cfg(target_arch = "wasm32")]
pub fn spawn(f: impl Future<Output = ()> + 'static) {
    wasm_bindgen_futures::spawn_local(f);
}

/// Natively the caller prints why the window ended.
#[cfg(not(target_arch = "wasm32"))]
pub fn tell_failure(_why: &str) {}

#[cfg(target_arch = "wasm32")]
pub fn tell_failure(why: &str) {
    crate::view::web::show_error(why);
}

/// Natively the window's summary is printed when it closes.
#[cfg(not(target_arch = "wasm32"))]
pub fn frame_drawn(_played: &super::Played) {}

/// The page's `window.sphviewFrames`: what was drawn and simulated so far, for the
/// page's tests and whoever measures it (docs/web.md).
#[cfg(target_arch = "wasm32")]
pub fn frame_drawn(p: &super::Played) {
    crate::view::web::publish(p);
}
