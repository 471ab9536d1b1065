//! From a checked [`Vehicle`] to the parameter structs of the controller: the linear model,
//! each wheel's position, rolling radius, static load and motor envelope (none for the wheels
//! of an axle without a motor: the controllers then drive the other wheels only), and the
//! LQR weights of the vehicle file's `[controller]` section.

use multiaxle_control::allocation::ForceBound;
use multiaxle_control::lower::MotorEnvelope;
use multiaxle_control::upper::LqrWeights;
use multiaxle_control::{
    Allocation, ConfigError, ControllerParams, ReferenceModel, WheelParams, WlsSettings,
};
use multiaxle_vehicle::{MotorSpec, Vehicle};

/// Why a controller could not be assembled.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The controller rejected its parameters.
    #[error("controller parameters rejected: {0}")]
    Controller(ConfigError),
}

/// The motor envelope at the wheel of a motor spec (base speed = peak power / peak torque).
pub fn motor_envelope(m: &MotorSpec) -> MotorEnvelope {
    let rpm = std::f64::consts::PI / 30.0;
    MotorEnvelope {
        peak_torque_nm: m.peak_torque_nm,
        base_speed_rad_s: m.peak_power_kw * 1000.0 / m.peak_torque_nm,
        max_speed_rad_s: m.max_speed_rpm * rpm,
        reducer_ratio: m.reducer_ratio,
        reducer_efficiency: m.reducer_efficiency,
    }
}

/// Controller parameters for `vehicle`, defaults of the controller crate except where the
/// vehicle file's `[controller]` section says otherwise. Wheels are ordered axle by axle,
/// left then right; the wheels of an axle without a motor are undriven.
pub fn controller_params(vehicle: &Vehicle) -> Result<ControllerParams, AssembleError> {
    let mut wheels = Vec::with_capacity(2 * vehicle.axles.len());
    for (i, a) in vehicle.axles.iter().enumerate() {
        let motor = vehicle.motor(i).map(motor_envelope);
        for side in [1.0, -1.0] {
            wheels.push(WheelParams {
                x_m: a.x_m,
                y_m: side * a.spec.track_m / 2.0,
                axle: i,
                rolling_radius_m: vehicle.rolling_radius_m(i),
                static_load_n: a.static_wheel_load_n,
                motor,
            });
        }
    }
    let c = &vehicle.spec.controller;
    let mut params = ControllerParams::new(vehicle.linear(), &wheels, c.sample_time_s)
        .map_err(AssembleError::Controller)?;
    // Keep the controller's own default M_max unless the file gives one.
    let default_m_max = (1.0 / params.upper.weights.r).sqrt();
    params.upper.weights = LqrWeights::bryson(
        c.lqr_sideslip_max_deg.to_radians(),
        c.lqr_yaw_rate_max_rad_s,
        c.lqr_yaw_moment_max_nm.unwrap_or(default_m_max),
    );
    Ok(params)
}

/// A drive controller as named on the command line, in Python and in sweeps: the drive
/// (E-drive or the M-drive baseline), and for the E-drive its allocation and reference model.
/// The one place these names are defined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveVariant {
    /// E-drive or M-drive.
    pub kind: crate::run::ControllerKind,
    /// How the E-drive distributes its yaw moment (unused by the M-drive).
    pub allocation: Allocation,
    /// The E-drive's reference model; the M-drive run is judged against the same reference.
    pub reference: ReferenceModel,
}

/// The controller names [`DriveVariant::parse`] accepts, with what each is.
pub const CONTROLLER_NAMES: [(&str, &str); 5] = [
    (
        "edrive",
        "the paper's direct-yaw-moment controller with its rule-based allocation",
    ),
    (
        "edrive-wls",
        "the same with the optimal (weighted least squares) allocation",
    ),
    (
        "edrive-wls-grip",
        "the optimal allocation bounded by the motor and the whole grip mu Fz instead of the \
         friction ellipse",
    ),
    (
        "edrive-wear",
        "the same with the wear-aware optimal allocation",
    ),
    (
        "mdrive",
        "the mechanical-driveline baseline (even torque, no yaw control)",
    ),
];

/// The reference names [`DriveVariant::parse`] accepts.
pub const REFERENCE_NAMES: [&str; 2] = ["paper", "friction-limited"];

/// Wear weight w_W of `edrive-wear` when none is given \[–\]: the allocation then trades a
/// little yaw-moment tracking for friction power (see `WlsSettings::wear_weight`).
pub const DEFAULT_WEAR_WEIGHT: f64 = 0.1;

impl DriveVariant {
    /// The variant `controller` (one of [`CONTROLLER_NAMES`]) with `reference` (one of
    /// [`REFERENCE_NAMES`]); `wear_weight` \[–\] for `edrive-wear` (default
    /// [`DEFAULT_WEAR_WEIGHT`]). The error lists the names that exist.
    pub fn parse(
        controller: &str,
        reference: &str,
        wear_weight: Option<f64>,
    ) -> Result<Self, String> {
        use crate::run::ControllerKind;
        let (kind, allocation) = match controller {
            "edrive" => (ControllerKind::Edrive, Allocation::RuleBased),
            "edrive-wls" => (ControllerKind::Edrive, Allocation::wls()),
            "edrive-wls-grip" => (
                ControllerKind::Edrive,
                Allocation::Wls(WlsSettings {
                    bound: ForceBound::MotorAndGrip,
                    ..WlsSettings::default()
                }),
            ),
            "edrive-wear" => {
                let w = wear_weight.unwrap_or(DEFAULT_WEAR_WEIGHT);
                if !(w.is_finite() && w >= 0.0) {
                    return Err(format!("wear weight must be a finite number >= 0, got {w}"));
                }
                (ControllerKind::Edrive, Allocation::wear_aware(w))
            }
            "mdrive" => (ControllerKind::Mdrive, Allocation::RuleBased),
            other => {
                let names: Vec<&str> = CONTROLLER_NAMES.iter().map(|(n, _)| *n).collect();
                return Err(format!(
                    "unknown controller `{other}`; one of {}",
                    names.join(", ")
                ));
            }
        };
        if wear_weight.is_some() && controller != "edrive-wear" {
            return Err(format!(
                "a wear weight applies to edrive-wear only, not to `{controller}`"
            ));
        }
        let reference = match reference {
            "paper" => ReferenceModel::Paper,
            "friction-limited" => ReferenceModel::friction_limited(),
            other => {
                return Err(format!(
                    "unknown reference `{other}`; one of {}",
                    REFERENCE_NAMES.join(", ")
                ))
            }
        };
        Ok(Self {
            kind,
            allocation,
            reference,
        })
    }

    /// `params` with this variant's allocation and reference.
    pub fn apply(&self, params: &ControllerParams) -> ControllerParams {
        let mut p = *params;
        p.allocation = self.allocation;
        p.reference = self.reference;
        p
    }
}

/// Name of an allocation as written in `summary.json`: `rule_based`, `wls`, `wls_grip` (a
/// WLS bounded by the whole grip, [`ForceBound::MotorAndGrip`]) or `wear_aware_wls` (a WLS
/// with a wear weight > 0).
pub fn allocation_name(a: &Allocation) -> &'static str {
    match a {
        Allocation::Wls(s) if s.wear_weight > 0.0 => "wear_aware_wls",
        Allocation::Wls(s) if s.bound == ForceBound::MotorAndGrip => "wls_grip",
        Allocation::Wls(_) => "wls",
        _ => "rule_based",
    }
}

/// Name of a reference model as written in `summary.json`: `paper` or `friction_limited`.
pub fn reference_name(r: &ReferenceModel) -> &'static str {
    match r {
        ReferenceModel::FrictionLimited { .. } => "friction_limited",
        _ => "paper",
    }
}

/// Everything `simulate` builds from a vehicle before its first step, built once so that
/// `vehicle check` refuses what a run would (issue 17): the controller's parameters and
/// design (the LQR at every scheduled speed, the feed-forward gains) and the plant with its
/// static equilibrium. `file` names the vehicle file in the error, whose field is the file
/// field or the derived quantity that is the cause.
pub fn check_buildable(file: &str, vehicle: &Vehicle) -> Result<(), multiaxle_vehicle::FileError> {
    let fail = |field: String, message: String| multiaxle_vehicle::FileError {
        file: file.to_string(),
        field,
        position: None,
        message,
    };
    let params = controller_params(vehicle).map_err(|e| match e {
        AssembleError::Controller(c) => controller_error(&fail, c),
    })?;
    multiaxle_control::Controller::new(&params).map_err(|c| controller_error(&fail, c))?;
    multiaxle_plant::Plant::new(multiaxle_plant::PlantParams::from_vehicle(vehicle)).map_err(
        |e| match e {
            multiaxle_plant::PlantError::InvalidParams { field, message } => fail(
                field,
                format!("the plant built from this file rejects it: {message}"),
            ),
            other => fail(
                "axles".into(),
                format!(
                    "the plant built from this file cannot start ({other}); the static \
                     equilibrium depends on the masses, the CG, the spring rates and the tire \
                     vertical stiffness"
                ),
            ),
        },
    )?;
    Ok(())
}

/// A controller error as the vehicle-file field (or derived quantity) that causes it.
fn controller_error(
    fail: &dyn Fn(String, String) -> multiaxle_vehicle::FileError,
    c: ConfigError,
) -> multiaxle_vehicle::FileError {
    let (field, what) = match c {
        ConfigError::Wheel(w) => (
            format!("axles[{}]", w / 2),
            format!(
                "wheel {} (0-based, left then right): its position, track, rolling radius or \
                 static load is not usable by the controller",
                w
            ),
        ),
        ConfigError::Motor(w) => (
            format!("axles[{}].motor", w / 2),
            "the motor envelope at this wheel is not usable by the controller".into(),
        ),
        ConfigError::SampleTime => (
            "controller.sample_time_s".into(),
            "the controller sample time is not usable".into(),
        ),
        ConfigError::LqrWeights => (
            "controller".into(),
            "the LQR weights (lqr_sideslip_max_deg, lqr_yaw_rate_max_rad_s, \
             lqr_yaw_moment_max_nm) give a non-finite or non-positive Q or R"
                .into(),
        ),
        ConfigError::Care { speed_mps, error } => (
            "controller".into(),
            format!(
                "the LQR design has no stabilising solution at {speed_mps} m/s ({error}); it is \
                 derived from the linear model (masses, yaw inertia, axle positions, cornering \
                 stiffnesses) and the [controller] LQR weights"
            ),
        ),
        ConfigError::NoDrivenWheel => (
            "axles".into(),
            "no axle names a motor: at least one axle must be driven (`motor = \"NAME\"`)".into(),
        ),
        ConfigError::FeedForward => (
            "axles".into(),
            "the feed-forward gains derived from the linear model (axle positions, cornering \
             stiffnesses, steering ratios) are zero or non-finite at every speed"
                .into(),
        ),
        other => (
            "controller".into(),
            format!("controller parameters rejected: {other}"),
        ),
    };
    fail(field, what)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_assembles_a_controller() {
        for b in multiaxle_vehicle::BUILTINS {
            let v = Vehicle::builtin(b.name).unwrap();
            let p = controller_params(&v).unwrap();
            assert_eq!(p.wheel_count, 2 * v.axles.len());
            multiaxle_control::Controller::new(&p).unwrap();
        }
    }

    #[test]
    fn envelope_matches_the_motor_spec() {
        let v = Vehicle::builtin("paper-8x8").unwrap();
        let env = motor_envelope(v.motor(0).unwrap());
        assert_eq!(controller_params(&v).unwrap().wheels()[0].motor, Some(env));
        // Below base speed: peak torque × ratio × efficiency at the wheel.
        let low = env.wheel_torque_limit_nm(1.0);
        assert!((low - 800.0 * 18.0 * 0.95).abs() < 1e-6, "{low}");
        // Above base speed: constant power P / ω_wheel (times efficiency).
        let w = 30.0;
        let high = env.wheel_torque_limit_nm(w);
        assert!((high - 60_000.0 * 0.95 / w).abs() < 1e-6 * high, "{high}");
    }
}
