//! Progress of a run that takes more than a moment: on a terminal a bar with the simulated
//! time, the real-time factor and an estimate of the time left; otherwise (output piped, a
//! CI log) a plain line every few seconds. Then the writing phase. Silent with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A run's progress for a person.
pub struct Progress {
    start: Instant,
    /// What is counted: simulated seconds of one run, or runs of a sweep.
    what: What,
    bar: Option<ProgressBar>,
    terminal: bool,
    quiet: bool,
    /// When the last plain line was printed (not on a terminal).
    last_line: Instant,
    /// Nothing before this; a plain line at most this often (`RETARDER_PROGRESS_INTERVAL_S`
    /// sets both, for logs that want more or fewer lines).
    delay: Duration,
    every: Duration,
    calls: u32,
}

/// What a progress counts.
#[derive(Debug, Clone, Copy)]
enum What {
    /// Simulated seconds, of this many.
    Simulated(f64),
    /// Runs of a sweep, of this many.
    Runs(usize),
}

/// Nothing is shown for runs shorter than this.
const DELAY: Duration = Duration::from_millis(400);
/// A plain line this often when stderr is not a terminal.
const LINE_EVERY: Duration = Duration::from_secs(5);
const TICKS: u64 = 1000;

impl Progress {
    /// A reporter for a run of `total_s` simulated seconds.
    pub fn new(quiet: bool, total_s: f64) -> Self {
        Self::counting(quiet, What::Simulated(total_s))
    }

    /// A reporter for a sweep of `runs` runs (update with the fraction of runs done).
    pub fn runs(quiet: bool, runs: usize) -> Self {
        let mut p = Self::counting(quiet, What::Runs(runs));
        p.delay = p.delay.min(Duration::from_millis(200));
        p
    }

    fn counting(quiet: bool, what: What) -> Self {
        let now = Instant::now();
        let set = std::env::var("RETARDER_PROGRESS_INTERVAL_S").ok().and_then(|v| v.parse::<f64>().ok());
        let (delay, every) = match set {
            Some(s) if s >= 0.0 && s.is_finite() => (Duration::from_secs_f64(s), Duration::from_secs_f64(s)),
            _ => (DELAY, LINE_EVERY),
        };
        Self {
            start: now,
            what,
            bar: None,
            terminal: std::io::stderr().is_terminal(),
            quiet,
            last_line: now.checked_sub(every).unwrap_or(now),
            delay,
            every,
            calls: 0,
        }
    }

    /// Reports the fraction of the simulated time done (called at every solver step: the clock
    /// is read at every 64th call only).
    pub fn update(&mut self, fraction: f64) {
        self.calls = self.calls.wrapping_add(1);
        // A sweep reports once a run: read the clock every time.
        let every = if matches!(self.what, What::Runs(_)) { 1 } else { 64 };
        if self.quiet || !self.calls.is_multiple_of(every) {
            return;
        }
        let elapsed = self.start.elapsed();
        if elapsed < self.delay {
            return;
        }
        let f = fraction.clamp(0.0, 1.0);
        let status = match self.what {
            What::Simulated(total_s) => status(f, total_s, elapsed.as_secs_f64()),
            What::Runs(n) => run_status(f, n, elapsed.as_secs_f64()),
        };
        if self.terminal {
            let bar = self.bar.get_or_insert_with(|| {
                let b = ProgressBar::new(TICKS);
                b.set_style(
                    ProgressStyle::with_template("{bar:30} {percent:>3}%  {msg}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar()),
                );
                b
            });
            bar.set_position((f * TICKS as f64) as u64);
            bar.set_message(status);
        } else if self.last_line.elapsed() >= self.every {
            self.last_line = Instant::now();
            eprintln!("retarder: {:.0} %, {status}", 100.0 * f);
        }
    }

    /// The simulation is done; `what` is being written now (shown if the run took a while).
    pub fn phase(&mut self, what: &str) {
        if self.quiet || self.start.elapsed() < self.delay {
            return;
        }
        match &self.bar {
            Some(b) => {
                b.set_position(TICKS);
                b.set_message(what.to_string());
            }
            None if !self.terminal => eprintln!("retarder: {what}"),
            None => {}
        }
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

/// `simulated 1 234 of 3 600 s, 2 500× real time, 0:03 elapsed, about 0:05 left`.
fn status(fraction: f64, total_s: f64, elapsed_s: f64) -> String {
    let simulated = fraction * total_s;
    let rtf = simulated / elapsed_s.max(1e-9);
    let left = if fraction > 1e-6 { elapsed_s * (1.0 - fraction) / fraction } else { f64::NAN };
    let left = if left.is_finite() { format!("about {} left", clock(left)) } else { "time left unknown".into() };
    format!(
        "simulated {:.0} of {:.0} s, {:.0}× real time, {} elapsed, {left}",
        simulated,
        total_s,
        rtf,
        clock(elapsed_s)
    )
}

/// `run 12 of 100, 3.2 runs/s, 0:04 elapsed, about 0:30 left`.
fn run_status(fraction: f64, runs: usize, elapsed_s: f64) -> String {
    let done = (fraction * runs as f64).round();
    let left = if fraction > 1e-9 { elapsed_s * (1.0 - fraction) / fraction } else { f64::NAN };
    let left = if left.is_finite() { format!("about {} left", clock(left)) } else { "time left unknown".into() };
    format!("run {done:.0} of {runs}, {:.1} runs/s, {} elapsed, {left}", done / elapsed_s.max(1e-9), clock(elapsed_s))
}

/// `m:ss` or `h:mm:ss`.
fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s >= 3600 {
        format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
    } else {
        format!("{}:{:02}", s / 60, s % 60)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate of the time left is the elapsed time scaled by what is left: 25 % done
    /// in 10 s leaves 30 s; the real-time factor is simulated over elapsed.
    #[test]
    fn status_tells_simulated_time_rate_and_time_left() {
        let s = status(0.25, 3600.0, 10.0);
        assert_eq!(s, "simulated 900 of 3600 s, 90× real time, 0:10 elapsed, about 0:30 left");
        assert!(status(0.0, 100.0, 1.0).contains("time left unknown"));
        assert_eq!(clock(3725.0), "1:02:05");
    }
}
