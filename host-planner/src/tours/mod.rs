//! Tour solvers (docs/method.md, Step 9-1 to Step 9-3 and Min-max mTSP): the memetic GA TSP solver,
//! region division (URD, KVRD), node exchange (NEA) and the direct min-max mTSP, plus a TSPLIB
//! reader for benchmarking.
//!
//! Everything works on a [`Matrix`] of costs (travel times, or energy), symmetric or not.

mod costs;
mod crossover;
mod ga;
mod local_search;
pub(crate) use local_search::improve_route;
mod matrix;
mod progress;
mod tsp;
pub mod tsplib;

pub use matrix::{Matrix, MatrixError};
pub use progress::{ProgressSink, Silent, SolverProgress, silent};
pub use tsp::{EPOCH_GENERATIONS, Shape, Tour, TspError, TspOptions, solve_tsp};
mod minmax;
pub use minmax::{
    MINMAX_EPOCH, MinMaxError, MinMaxObjective, MinMaxOptions, MinMaxSolution, solve_minmax,
};
mod nea;
mod regions;
pub use nea::{Exchange, NeaOptions, NeaResult, NeaStop, nea};
pub use regions::{kvrd, nearest_centroid, strip_adjacency, urd};
