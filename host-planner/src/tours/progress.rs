//! How a tour solver tells its caller how far it got. The solver only reports; the caller
//! decides whether and how to show it (the `sortie tsp` command draws a bar on stderr).

use std::sync::Arc;

/// Where a long-running solver reports its progress, once per epoch.
pub trait SolverProgress: Send + Sync + std::fmt::Debug {
    /// `done` of `total` units of the solver's budget (milliseconds of its time limit) have
    /// passed; `msg` is a short status line (iterations, best cost so far).
    fn update(&self, done: u64, total: u64, msg: &str);
    /// The solver has finished: whatever shows the progress can go away.
    fn finish(&self) {}
}

/// Reports nothing: the default of every solver's options.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl SolverProgress for Silent {
    fn update(&self, _: u64, _: u64, _: &str) {}
}

/// A shared progress sink, as the solvers' options hold it.
pub type ProgressSink = Arc<dyn SolverProgress>;

/// The sink that reports nothing.
pub fn silent() -> ProgressSink {
    Arc::new(Silent)
}
