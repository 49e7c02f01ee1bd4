//! SIGINT / SIGTERM handling: the first signal asks the loops to stop
//! (they publish zero velocity, save the map and exit 0); a second SIGINT
//! or SIGTERM while stopping exits at once with status 1.

use anyhow::{Context, Result};
use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Set when a stop was requested.
#[derive(Debug, Clone)]
pub struct Shutdown(Arc<AtomicBool>);

impl Shutdown {
    /// Installs the handlers for SIGINT and SIGTERM.
    pub fn install() -> Result<Self> {
        let flag = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the conditional exit sees the flag set by the
            // first signal only on the second one.
            signal_hook::flag::register_conditional_shutdown(sig, 1, flag.clone())
                .context("installing the signal handler")?;
            signal_hook::flag::register(sig, flag.clone())
                .context("installing the signal handler")?;
        }
        Ok(Self(flag))
    }

    /// A flag no signal sets (tests).
    pub fn never() -> Self {
        Self(Arc::new(AtomicBool::new(false)))
    }

    /// Whether a stop was requested.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Requests a stop (as a signal would).
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}
