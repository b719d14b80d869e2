//! Progress of a long run: an indicatif bar (simulated time, flux, ETA) on a terminal,
//! plain log lines every 10 s of wall time when stderr is not a terminal.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Wall-time interval of the plain log lines.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

pub struct Progress {
    bar: Option<ProgressBar>,
    total_steps: u64,
    total_time: f64,
    /// The step this process began at (a resumed run's checkpoint), for the ETA.
    first_step: u64,
    started: Instant,
    last_log: Instant,
}

impl Progress {
    /// A run of `total_steps` steps (`total_time` s) of which `first_step` are done.
    pub fn new(total_steps: u64, total_time: f64, first_step: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total_steps).with_position(first_step);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} steps  {msg}  [{elapsed_precise} < ETA {eta_precise}]",
                )
                .expect("valid template"),
            );
            bar
        });
        let now = Instant::now();
        Progress {
            bar,
            total_steps,
            total_time,
            first_step,
            started: now,
            last_log: now,
        }
    }

    fn message(t: f64, total: f64, flux: f64) -> String {
        format!(
            "t = {:.4} / {:.4} µs  J = {:.5} m/s",
            t * 1e6,
            total * 1e6,
            flux
        )
    }

    pub fn update(&mut self, step: u64, t: f64, flux: f64) {
        match &self.bar {
            Some(bar) => {
                bar.set_position(step);
                bar.set_message(Self::message(t, self.total_time, flux));
            }
            None => {
                if self.last_log.elapsed() >= LOG_INTERVAL {
                    self.last_log = Instant::now();
                    let elapsed = self.started.elapsed().as_secs_f64();
                    let done = step.saturating_sub(self.first_step).max(1);
                    let eta = elapsed * self.total_steps.saturating_sub(step) as f64 / done as f64;
                    eprintln!(
                        "step {step}/{}  {}  elapsed {:.0} s, ETA {:.0} s",
                        self.total_steps,
                        Self::message(t, self.total_time, flux),
                        elapsed,
                        eta
                    );
                }
            }
        }
    }

    pub fn finish(&mut self, t: f64, flux: f64) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        eprintln!(
            "done: {}  in {:.1} s",
            Self::message(t, self.total_time, flux),
            self.started.elapsed().as_secs_f64()
        );
    }
}
