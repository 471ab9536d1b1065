//! The driver model (SPEC §7): what steers the vehicle and asks for drive force.
//!
//! - Steering laws: the model-based optimal preview law ([`OptimalPreviewDriver`], in
//!   [`optimal`]), the single-point pure-pursuit law ([`PreviewDriver`]) and open-loop
//!   programs ([`SteerProgram`]), behind [`Steering`].
//! - Speed control: [`SpeedController`] with the procedures of [`SpeedMode`], producing the
//!   total drive-force demand.
//! - [`Driver`]: one steering law and one speed controller, stepped once per controller
//!   period with [`DriverInputs`] and giving a [`DriverOutput`].
//! - [`DesignCache`]: gain designs of the optimal preview law shared by many runs of one
//!   vehicle (a sweep), bit for bit those of a fresh design ([`cache`]).
//! - [`TimeTable`]: a value against time read from two-column CSV ([`table`]), for
//!   open-loop programs and speed profiles.
//!
//! ISO 8855 signs (δ > 0 steers left, drive force > 0 drives forward); SI units. The paths
//! the closed-loop laws follow are [`multiaxle_world::Path`]. Building a driver from a
//! scenario file is the scenario crate's job.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cache;
pub mod driver;
mod linalg;
pub mod optimal;
pub mod table;

pub use cache::DesignCache;
pub use driver::{
    Driver, DriverError, DriverInputs, DriverOutput, HoldRule, PreviewDriver, SpeedController,
    SpeedMode, SpeedOutput, SpeedParams, SteerProgram, Steering, SteeringOutput, SteeringParams,
};
pub use optimal::{
    DesignVehicle, InternalModel, OptimalPreviewDriver, OptimalPreviewParams, PreviewGains,
    YawFeedForward,
};
pub use table::TimeTable;
