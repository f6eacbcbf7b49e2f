//! Ctrl-C and SIGTERM during the commands that write many files (`run`, `pov`,
//! `render`'s frames, `export`): the first one asks the loop to stop after the file it
//! is writing, so no temporary file is left and a stored run gets its end record; a
//! second one exits at once (status 130).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Installs the handlers (once; later calls do nothing). Where they cannot be
/// installed the signals keep their default action, with a note.
pub fn install() {
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // The shutdown hook first: it exits when the flag is already set.
            let r = signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag))
                .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&flag)));
            if let Err(e) = r {
                note!("note: cannot handle signal {sig} ({e}); an interrupt may leave a partial file");
            }
        }
        flag
    });
}

/// An interrupt has arrived since `install`.
pub fn requested() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}
