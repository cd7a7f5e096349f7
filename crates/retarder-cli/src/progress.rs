//! A progress bar for runs that take more than a moment, quiet when stderr is not a terminal.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Shows a bar once a run has taken longer than `DELAY`.
pub struct Progress {
    start: Instant,
    bar: Option<ProgressBar>,
    enabled: bool,
}

const DELAY: Duration = Duration::from_millis(400);
const TICKS: u64 = 1000;

impl Progress {
    /// A progress reporter; `quiet` or a non-terminal stderr disables it.
    pub fn new(quiet: bool) -> Self {
        Self { start: Instant::now(), bar: None, enabled: !quiet && std::io::stderr().is_terminal() }
    }

    /// Reports the fraction done.
    pub fn update(&mut self, fraction: f64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.start.elapsed() > DELAY {
            let bar = ProgressBar::new(TICKS);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed_precise} (eta {eta})")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * TICKS as f64) as u64);
        }
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
