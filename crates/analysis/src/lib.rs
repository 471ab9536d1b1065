//! Queries over a closed-loop run: what a run's signals say about the vehicle.
//!
//! - [`metrics`]: response metrics of recorded time series — the ISO 7401 step-steer
//!   metrics ([`iso7401_step`], [`StepMetrics`]), the FMVSS 126 yaw-rate ratios
//!   ([`fmvss126_yaw_ratios`], [`YawRatios`]) and the max / RMS statistics of error series.
//! - [`wear`]: tire wear (SPEC §8, the paper's eqs. (28)–(32)), accumulated step by step as
//!   a recorder of the run ([`VehicleWear`] fed [`WearSample`] values, giving a
//!   [`WearReport`]), and the `wear.csv` writer.
//!
//! Pure functions and plain accumulators on SI values; no plant, no controller, no global
//! state. The runner (the sim crate) feeds them; the front ends print what they return.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod metrics;
pub mod wear;

pub use metrics::{fmvss126_yaw_ratios, iso7401_step, StepMetrics, YawRatios};
pub use wear::{write_wear_csv, VehicleWear, WearParams, WearReport, WearSample, WheelWear};
