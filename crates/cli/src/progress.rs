//! Progress on stderr, shared by `run` and `study`: a bar with ETA on a terminal, plain lines
//! every 10 s otherwise.

use ebullition_validation::study::{Outcome, StudyObserver};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often the plain-line form prints.
const LINE_INTERVAL: Duration = Duration::from_secs(10);

/// A progress display over `total` units of work (steps, cell updates).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: f64,
    t0: Instant,
    last_line: Mutex<Instant>,
}

impl Progress {
    /// A display over `total` units; `template` is indicatif's, for the bar.
    pub fn new(total: f64, template: &str) -> Self {
        let total = total.max(1.0);
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(template).expect("a valid template"),
            );
            bar
        });
        Progress {
            bar,
            total,
            t0: Instant::now(),
            last_line: Mutex::new(Instant::now()),
        }
    }

    /// `done` units are done. The bar shows `message()` (when given); the plain form prints
    /// `line(fraction, elapsed_s, eta_s)` every 10 s, or now when `now` is set.
    pub fn update(
        &self,
        done: f64,
        message: Option<String>,
        now: bool,
        line: impl FnOnce(f64, f64, f64) -> String,
    ) {
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
            if let Some(m) = message {
                bar.set_message(m);
            }
        } else {
            let mut last = self.last_line.lock().unwrap_or_else(|e| e.into_inner());
            if !(now || last.elapsed() >= LINE_INTERVAL) {
                return;
            }
            *last = Instant::now();
            let fraction = done / self.total;
            let elapsed = self.t0.elapsed().as_secs_f64();
            let eta = if fraction > 0.0 {
                elapsed * (1.0 - fraction) / fraction
            } else {
                f64::NAN
            };
            eprintln!("{}", line(fraction, elapsed, eta));
        }
    }

    /// Prints a line above the bar (or alone without one).
    pub fn println(&self, line: String) {
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    /// Sets the bar's message.
    pub fn message(&self, message: String) {
        if let Some(bar) = &self.bar {
            bar.set_message(message);
        }
    }

    /// Leaves the bar at its end.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }

    /// Removes the bar.
    pub fn clear(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The units of a study's display: its work (cell updates) in thousandths.
pub const STUDY_UNITS: f64 = 1000.0;

/// A study's display over its work, in [`STUDY_UNITS`].
impl StudyObserver for Progress {
    fn start(&self, k: usize, n: usize, label: &str) {
        self.message(format!("[{}/{n}] {label}", k + 1));
    }

    fn update(&self, done: f64, total: f64) {
        let permille = STUDY_UNITS * done / total.max(f64::MIN_POSITIVE);
        Progress::update(self, permille, None, false, |fraction, elapsed, eta| {
            format!(
                "study {:.1} % of the cell updates, elapsed {elapsed:.0} s, ETA {eta:.0} s",
                100.0 * fraction
            )
        });
    }

    fn finished(&self, k: usize, n: usize, label: &str, outcome: &Outcome, wall_s: f64) {
        let what = match outcome {
            Outcome::Ok { .. } => "done".to_string(),
            Outcome::Diverged { step, time_s, .. } => {
                format!("diverged at step {step} (t = {time_s:.4} s)")
            }
            Outcome::Failed { message } => format!("failed: {message}"),
        };
        self.println(format!("[{}/{n}] {label}: {what} in {wall_s:.1} s", k + 1));
    }
}
