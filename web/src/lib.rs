//! The page's WebAssembly module: starts sphview's viewer on load and checks the scene
//! files the page is given (docs/web.md).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(start)]
fn main() {
    sphview::view::web::start();
}

/// `text` checked as a scene file named `name`: `undefined` when it is one, else the
/// one-line error.
#[wasm_bindgen]
pub fn check_scene(text: &str, name: &str) -> Option<String> {
    sphview::view::web::check_scene(text, name)
}
