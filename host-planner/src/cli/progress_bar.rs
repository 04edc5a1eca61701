//! The command's progress bars: an indicatif bar on stderr that a solver's progress reports
//! draw, shown only once the run has lasted longer than a moment (and, as indicatif does, only
//! when stderr is a terminal).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use sortie_planner::tours::{ProgressSink, SolverProgress};

/// How long a run lasts before its bar appears.
const SHOW_AFTER: Duration = Duration::from_millis(300);

/// A bar drawn from a solver's reports; created when the solver starts.
#[derive(Debug)]
pub struct Bar {
    template: &'static str,
    started: Instant,
    bar: Mutex<Option<indicatif::ProgressBar>>,
}

impl Bar {
    /// A sink that draws a bar in the indicatif `template` (its clock starts now).
    pub fn sink(template: &'static str) -> ProgressSink {
        Arc::new(Bar {
            template,
            started: Instant::now(),
            bar: Mutex::new(None),
        })
    }
}

impl SolverProgress for Bar {
    fn update(&self, done: u64, total: u64, msg: &str) {
        let Ok(mut bar) = self.bar.lock() else {
            return;
        };
        if bar.is_none() && self.started.elapsed() > SHOW_AFTER {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(self.template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            *bar = Some(b);
        }
        if let Some(b) = bar.as_ref() {
            b.set_position(done);
            b.set_message(msg.to_string());
        }
    }

    fn finish(&self) {
        if let Ok(mut bar) = self.bar.lock()
            && let Some(b) = bar.take()
        {
            b.finish_and_clear();
        }
    }
}
