//! Ctrl-C for the commands that run for long (`run`, `sweep`, `replay`, `reproduce`): the first
//! sets a flag that the library's run loop, sweep and replay read between steps or samples, so
//! the run ends with what it has written and marked incomplete (`reproduce` starts no further
//! run and writes no report, which needs them all); the second ends the process at once (exit status 130), for a
//! run that does not stop. The handler lives here only: the library just reads the flag.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use signal_hook::consts::SIGINT;

/// Installs the handler and returns the flag it sets.
pub fn on_ctrl_c() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    // The shutdown goes first: armed by the flag the first Ctrl-C sets, it ends the second.
    signal_hook::flag::register_conditional_shutdown(SIGINT, 130, Arc::clone(&flag))
        .context("installing the Ctrl-C handler")?;
    signal_hook::flag::register(SIGINT, Arc::clone(&flag))
        .context("installing the Ctrl-C handler")?;
    Ok(flag)
}

/// Whether Ctrl-C was pressed, saying so once on standard error.
pub fn interrupted(flag: &AtomicBool) -> bool {
    let set = flag.load(Ordering::Relaxed);
    if set {
        eprintln!(
            "axode: interrupted (Ctrl-C): writing what was done so far, marked incomplete \
             (Ctrl-C again ends at once)"
        );
    }
    set
}
