//! Scenario files (SPEC §7): what a closed-loop run does, read from TOML and checked with
//! errors that name the file and the field. A [`Scenario`] holds the duration, the initial
//! speed, the road ([`multiaxle_world::Road`]), the [`Maneuver`] (step steer, sine with
//! dwell, lane changes on a [`multiaxle_world::Path`], open-loop programs), the driver's
//! [`SteeringLaw`] and [`SpeedSpec`], and motor faults ([`FaultEvent`], [`faults`]).
//! [`Scenario::build_driver`] turns it into a [`multiaxle_driver::Driver`] for a vehicle
//! ([`DriverContext`]).
//!
//! Everything is SI with ISO 8855 axes (x forward, y left, yaw positive to the left), and
//! pure: plain values and functions, no global state, no I/O except reading a scenario's own
//! files.
//!
//! A runner's loop, with a stand-in kinematic vehicle where the plant will go:
//!
//! ```
//! use multiaxle_core::{LinearAxle, LinearVehicle};
//! use multiaxle_analysis::VehicleWear;
//! use multiaxle_driver::DriverInputs;
//! use multiaxle_scenario::{DriverContext, Scenario};
//! use std::path::Path;
//!
//! let text = r#"
//!     name = "demo"
//!     duration_s = 2.0
//!     initial_speed_kmh = 40.0
//!     [road]
//!     mu = 0.8
//!     [maneuver]
//!     kind = "step_steer"
//!     angle_deg = 15.0
//! "#;
//! let scenario = Scenario::from_source("demo.toml", text, Path::new(".")).unwrap();
//! // A two-axle stand-in for the vehicle's linear model (the runner passes the real one).
//! let axle = |x_m, steer_ratio| LinearAxle { x_m, cornering_stiffness_n_per_rad: 2.0e6, steer_ratio };
//! let linear = LinearVehicle::new(48_000.0, 5.0e5, &[axle(3.0, 1.0), axle(-3.15, 0.0)], 1).unwrap();
//! let ctx = DriverContext {
//!     linear,
//!     steering_lag_s: 0.05,
//!     mass_kg: 48_000.0,
//!     wheelbase_m: 6.15,
//!     max_road_wheel_rad: 35f64.to_radians(),
//!     min_step_s: 0.001,
//!     angle_at_0_3g_rad: None,
//!     yaw_feedforward: None,
//! };
//! let mut driver = scenario.build_driver(&ctx).unwrap();
//! let mut wear = VehicleWear::new(8);
//! let (dt, mut t) = (0.001, 0.0);
//! let (mut x, mut y, mut psi, u) = (0.0f64, 0.0f64, 0.0f64, scenario.initial_speed_mps);
//! while t < scenario.duration_s {
//!     let out = driver.step(dt, &DriverInputs { t_s: t, x_m: x, y_m: y, psi_rad: psi, u_mps: u, yaw_rate_radps: 0.0, v_mps: 0.0 });
//!     // plant.step(out.road_wheel_rad, out.drive_force_n, ...) goes here.
//!     psi += u * out.road_wheel_rad.tan() / 6.15 * dt;
//!     x += u * psi.cos() * dt;
//!     y += u * psi.sin() * dt;
//!     wear.add(dt, &[]); // per-wheel WearSample values from the plant's tires
//!     t += dt;
//! }
//! assert!(psi > 0.0, "a positive step steers left");
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod faults;
pub mod scenario;
mod typed;

pub use faults::{FaultEvent, FaultKind};
pub use multiaxle_vehicle::FileError;
pub use scenario::{
    check_file_name, DriverContext, Maneuver, Scenario, SpeedSpec, SteeringLaw, MAX_DURATION_S,
    MAX_OUTPUT_ROWS, MIN_SPEED_KMH,
};
