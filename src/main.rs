use std::io::Write;

fn main() {
    quiet_headless_vulkan();
    if let Err(e) = sphview::cli::main() {
        // A reader that went away (`sphview check … | head -1`) is not an error to
        // report: exit as a process killed by SIGPIPE would, silently.
        let broken_pipe = e
            .chain()
            .any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe));
        if broken_pipe {
            std::process::exit(141);
        }
        let _ = writeln!(std::io::stderr(), "error: {e:#}");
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
