//! Assembly and closed-loop runs: builds the controller (and the plant) of a vehicle file, as
//! Chrono::Vehicle assembles a vehicle from subsystem specs, and runs them together.
//!
//! - [`simulation::Simulation`]: the closed loop as one steppable value (plant, drive
//!   controller, driver); the caller owns the loop, one controller period per `step()`, or
//!   `step_with()` to bring their own steering or wheel torques.
//! - [`signals`]: the signals of one instant and the one definition of every time-series
//!   column.
//! - [`record`]: what a run keeps of its instants: a [`Recorder`] (the time series, or `()`
//!   for nothing) and the metric samples its summary is computed from.
//! - [`run`]: [`run::run`], a loop over a `Simulation` to the end of the scenario, the
//!   result types (summary, outcome) and the paper's E- against M-drive comparison.
//! - [`assemble`]: controller parameters from a vehicle file.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod assemble;
pub mod record;
pub mod run;
pub mod signals;
pub mod simulation;

pub use multiaxle_driver::DesignCache;
pub use record::{MetricSamples, Recorder};
pub use simulation::{ExternalInputs, InputError, Simulation, Status};
