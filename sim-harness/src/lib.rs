//! sortie-sim: the simulation harness that drives the real `sortie-core` code.
//!
//! The harness plays everything around the onboard core: the vehicle ([`vehicle`]: first-order
//! lag with speed and acceleration limits), the wind ([`wind`]: steady, the paper's persistent
//! perpendicular gust, Dryden-like turbulence), the GPS error ([`gps`]: bias + Gauss–Markov
//! noise calibrated to a CEP) and the true world ([`world`]: obstacle polygons with a fast
//! clearance query). [`fleet`] flies one or many vehicles lock-step at the control period, each
//! with its own `sortie_core::autopilot::Autopilot` (the harness never re-implements the
//! controller), and [`metrics`] says what happened; [`trace`] records, on request, what each
//! vehicle did over time; [`faults`] injects the verification campaign's errors and faults;
//! [`montecarlo`] runs campaigns in parallel.
//!
//! Everything random comes from one seed per run ([`seed`]): same inputs and seed, same metrics.
#![warn(missing_docs)]

pub mod faults;
pub mod fil;
pub mod fleet;
pub mod gps;
pub mod grid;
pub mod math;
pub mod metrics;
pub mod montecarlo;
pub mod report;
pub mod route;
pub mod scenario;
pub mod seed;
pub mod summary;
pub mod trace;
pub mod vehicle;
pub mod wind;
pub mod world;

pub use faults::{ErrorModel, FlightFaults};
pub use fleet::{Fleet, SimConfig, SimError, run, run_faulted, run_traced, run_traced_faulted};
pub use gps::GpsConfig;
pub use metrics::{FleetMetrics, VehicleMetrics};
pub use montecarlo::{Campaign, monte_carlo};
pub use trace::{FleetTrace, TraceConfig, TraceEvent, TraceSample, VehicleTrace};
pub use wind::{GustConfig, GustSide, TurbulenceConfig, WindConfig};
pub use world::{Obstacle, World, WorldOptions};
