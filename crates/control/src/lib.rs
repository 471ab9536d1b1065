//! The paper's hierarchical direct-yaw-moment controller (SPEC §4–§5) and the M-drive baseline,
//! for vehicles with N axles and 2N independently driven wheels.
//!
//! - Upper level ([`upper`], SPEC §4): M_z = M_ff + M_fb with a fuzzy-blended feed-forward
//!   ([`fuzzy`]), a reference model and a speed-scheduled LQR ([`care`]).
//! - Lower level ([`lower`], SPEC §5): initial drive-force split, signed lever arms,
//!   rule-based yaw-moment distribution, the yaw-free safety reduction, motor-envelope limits
//!   and per-wheel slip PID; the allocation stage ([`allocation`]) runs either the paper's
//!   rules or an optimal, optionally wear-aware, weighted-least-squares allocation ([`wls`]),
//!   both aware of each motor's health ([`MotorHealth`]) and of undriven wheels.
//! - [`Controller`] runs both at a fixed rate; [`MDrive`] is the mechanical-driveline baseline;
//!   [`DriveController`] holds either.
//!
//! The crate is `#![no_std]` without its default `std` feature, never allocates and never
//! panics in a step: all data live in fixed arrays of [`MAX_WHEELS`]. ISO 8855 signs
//! throughout (x forward, y left, z up; positive δ, r, M_z turn left). SI units.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Fixed-size matrix arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod allocation;
pub mod care;
mod controller;
pub mod example;
pub mod fuzzy;
pub mod lower;
pub mod upper;
pub mod wls;

pub use allocation::{Allocation, AllocationStatus, MotorHealth, WlsSettings};
pub use controller::{
    Controller, ControllerParams, DriveController, Faults, MDrive, MeasurementLimits, Measurements,
    StepReport, WheelMeasurement, WheelParams, WheelReport, WheelTorques, YawMomentLimit,
    NOMINAL_MU,
};
pub use multiaxle_core::{LinearVehicle, MAX_AXLES, MAX_WHEELS};
pub use upper::ReferenceModel;

/// Why a controller could not be built from its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConfigError {
    /// Wheel count outside 2..=[`MAX_WHEELS`].
    WheelCount,
    /// A wheel's geometry, radius, static load or axle index is invalid (0-based wheel index).
    Wheel(usize),
    /// A wheel's motor envelope is invalid (0-based wheel index).
    Motor(usize),
    /// The sample time is not finite and in (0, 1] s.
    SampleTime,
    /// The fuzzy configuration is inconsistent.
    Fuzzy,
    /// Q or R is not finite and positive.
    LqrWeights,
    /// The speed range or the number of scheduled speeds is invalid.
    SpeedRange,
    /// A yaw-moment or G_ff1 limit is not positive.
    YawMomentLimit,
    /// The feed-forward gains are zero or non-finite over the whole speed range.
    FeedForward,
    /// The CARE has no stabilising solution at a scheduled speed \[m/s\].
    Care {
        /// Speed where it failed \[m/s\].
        speed_mps: f64,
        /// Why.
        error: care::CareError,
    },
    /// The safety-reduction constants are not finite and positive.
    Safety,
    /// The slip-control settings are invalid.
    SlipControl,
    /// A measurement limit or the fault-decay time is not positive.
    Limits,
    /// The optimal allocation's settings are invalid ([`WlsSettings::is_valid`]).
    Allocation,
    /// The reference model's settings are invalid ([`ReferenceModel::is_valid`]).
    Reference,
    /// No wheel has a motor.
    NoDrivenWheel,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::WheelCount => write!(f, "the wheel count must be 2..={MAX_WHEELS}"),
            ConfigError::Wheel(j) => write!(
                f,
                "wheel {} has invalid geometry, radius, load or axle",
                j + 1
            ),
            ConfigError::Motor(j) => write!(f, "wheel {} has an invalid motor envelope", j + 1),
            ConfigError::SampleTime => write!(f, "the sample time must be in (0, 1] s"),
            ConfigError::Fuzzy => write!(f, "the fuzzy memberships or rule table are inconsistent"),
            ConfigError::LqrWeights => write!(f, "Q and R must be finite and > 0"),
            ConfigError::SpeedRange => write!(f, "the scheduled speed range is invalid"),
            ConfigError::YawMomentLimit => write!(f, "yaw-moment and G_ff1 limits must be > 0"),
            ConfigError::FeedForward => {
                write!(f, "the feed-forward gains vanish over the speed range")
            }
            ConfigError::Care { speed_mps, error } => {
                write!(f, "LQR at {speed_mps} m/s: {error}")
            }
            ConfigError::Safety => write!(f, "the safety constants must be finite and > 0"),
            ConfigError::SlipControl => write!(f, "the slip-control settings are invalid"),
            ConfigError::Limits => write!(f, "measurement limits must be > 0"),
            ConfigError::Allocation => write!(
                f,
                "the WLS allocation needs finite weights > 0 (wear ≥ 0), at least one \
                 iteration and a tolerance > 0"
            ),
            ConfigError::Reference => {
                write!(f, "the friction-limited reference needs a margin in (0, 2]")
            }
            ConfigError::NoDrivenWheel => write!(f, "no wheel has a motor"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ConfigError {}
