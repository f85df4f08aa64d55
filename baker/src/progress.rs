//! Progress of long commands on stderr: on a terminal a bar with the elapsed time and an ETA
//! (indicatif); otherwise — CI, logs, a pipe — plain lines, at most one every two seconds and
//! always the last, so logs stay readable. Messages print above the bar or as their own lines.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Seconds between two plain progress lines.
const PLAIN_EVERY: f64 = 2.0;

/// A long command's progress (module docs).
pub struct Progress {
    label: String,
    unit: &'static str,
    quiet: bool,
    bar: Option<ProgressBar>,
    start: Instant,
    last_line: f64,
}

impl Progress {
    /// Progress of `label`, counted in `unit`; a bar when stderr is a terminal and not
    /// `quiet`, plain lines when it is not a terminal, nothing at all when `quiet`.
    pub fn new(label: impl Into<String>, unit: &'static str, quiet: bool) -> Self {
        let label = label.into();
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(0);
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, ETA {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_prefix(format!("{label}:"));
            bar.set_message(unit);
            bar
        });
        Self {
            label,
            unit,
            quiet,
            bar,
            start: Instant::now(),
            last_line: f64::NEG_INFINITY,
        }
    }

    /// No output at all (library callers and tests).
    pub fn hidden() -> Self {
        Self::new("", "", true)
    }

    /// `done` of `total` units are finished; `what` names the last one (may be empty).
    pub fn step(&mut self, done: u64, total: u64, what: &str) {
        if self.quiet {
            return;
        }
        if let Some(bar) = &self.bar {
            bar.set_length(total);
            bar.set_position(done);
            if !what.is_empty() {
                bar.set_message(format!("{} ({what})", self.unit));
            }
            return;
        }
        let secs = self.start.elapsed().as_secs_f64();
        if secs - self.last_line < PLAIN_EVERY && done < total {
            return;
        }
        self.last_line = secs;
        let eta = if done > 0 {
            secs / done as f64 * total.saturating_sub(done) as f64
        } else {
            f64::NAN
        };
        let what = if what.is_empty() {
            String::new()
        } else {
            format!(" ({what})")
        };
        eprintln!(
            "{}: {done}/{total} {}{what} ({:.0}%), {secs:.1} s elapsed, ETA {eta:.1} s",
            self.label,
            self.unit,
            100.0 * done as f64 / total.max(1) as f64
        );
        let _ = std::io::stderr().flush();
    }

    /// A line of output (above the bar on a terminal); nothing when quiet.
    pub fn message(&self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
