//! The parts of a closed-loop run that do not need the plant or the controller (SPEC §7,
//! §8): reference paths and the ISO 3888-1 course with its cone check ([`path`]), the
//! drivers and speed procedures ([`driver`], the optimal preview law in [`optimal`]), TOML scenario files ([`scenario`]),
//! tire wear ([`wear`]) and response metrics ([`metrics`]).
//!
//! Everything is SI with ISO 8855 axes (x forward, y left, yaw positive to the left), and
//! pure: plain parameter structs and functions, no global state, no I/O except reading a
//! scenario's own files and writing `wear.csv` to a caller's writer.
//!
//! A runner's loop, with a stand-in kinematic vehicle where the plant will go:
//!
//! ```
//! use multiaxle_core::{LinearAxle, LinearVehicle};
//! use multiaxle_scenario::{DriverContext, DriverInputs, Scenario, VehicleWear};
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

pub mod driver;
pub mod faults;
mod linalg;
pub mod metrics;
pub mod optimal;
pub mod path;
pub mod scenario;
pub mod table;
pub mod wear;

pub use driver::{
    Driver, DriverError, DriverInputs, DriverOutput, HoldRule, PreviewDriver, SpeedController,
    SpeedMode, SpeedOutput, SpeedParams, SteerProgram, Steering, SteeringOutput, SteeringParams,
};
pub use faults::{FaultEvent, FaultKind};
pub use metrics::{fmvss126_yaw_ratios, iso7401_step, StepMetrics, YawRatios};
pub use multiaxle_vehicle::FileError;
pub use optimal::{
    DesignVehicle, InternalModel, OptimalPreviewDriver, OptimalPreviewParams, PreviewGains,
    YawFeedForward,
};
pub use path::{cones_hit, BodyRect, Cone, ConeHit, Iso3888Layout, Path, Pose, SmoothDlc};
pub use scenario::{
    check_file_name, DriverContext, Maneuver, Road, Scenario, SpeedSpec, SteeringLaw,
    MAX_DURATION_S, MAX_OUTPUT_ROWS, MIN_SPEED_KMH,
};
pub use table::TimeTable;
pub use wear::{write_wear_csv, VehicleWear, WearParams, WearReport, WearSample, WheelWear};
