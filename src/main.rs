fn main() {
    quiet_headless_vulkan();
    if let Err(e) = sphview::cli::main() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// Mesa's Vulkan device-select layer connects to a Wayland display to rank devices, and
/// with no display it prints "error: XDG_RUNTIME_DIR is invalid" on every run. Headless
/// there is nothing to rank against, so the layer is switched off (unless the user set
/// NODEVICE_SELECT themselves).
fn quiet_headless_vulkan() {
    let headless = ["WAYLAND_DISPLAY", "DISPLAY"].iter().all(|v| std::env::var_os(v).is_none());
    if headless && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: first thing in main, before any thread exists that could read the
        // environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
