//! A paper-like 8-axle, 16-wheel vehicle built by hand, for tests, benchmarks and examples.
//! It is illustrative data, not the project's vehicle file: axles 1–3 steer with the front,
//! 4–6 are fixed, 7–8 steer opposite, the reference axle is axle 5; 1.5 m axle spacing with a
//! 2.5 m gap between axles 4 and 5, track 2.9 m, 48 t, whole-vehicle CG slightly behind the
//! centroid of the axles.

use multiaxle_core::{LinearAxle, LinearVehicle, MAX_AXLES, MAX_WHEELS};

use crate::lower::MotorEnvelope;
use crate::{ConfigError, ControllerParams, WheelParams};

/// Standard gravity \[m/s²\].
pub const G: f64 = 9.81;

/// Axle data for [`build`]: distance behind the first axle \[m\], track \[m\], linear steering
/// ratio ρ_i \[–\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxleSpec {
    /// Distance of the axle behind axle 1 \[m\].
    pub from_front_m: f64,
    /// Track B_i \[m\].
    pub track_m: f64,
    /// Steering ratio ρ_i = δ_i / δ_1 \[–\].
    pub steer_ratio: f64,
}

/// The 8-axle motor: 1000 N·m peak, base speed 600 rpm, 8000 rpm maximum, 12:1 reducer at
/// 95 % (about 11.4 kN·m at the wheel, 63 kW per motor).
pub const EIGHT_AXLE_MOTOR: MotorEnvelope = MotorEnvelope {
    peak_torque_nm: 1000.0,
    base_speed_rad_s: 600.0 * core::f64::consts::PI / 30.0,
    max_speed_rad_s: 8000.0 * core::f64::consts::PI / 30.0,
    reducer_ratio: 12.0,
    reducer_efficiency: 0.95,
};

/// Builds controller parameters for a vehicle of total mass `mass_kg` \[kg\], yaw inertia
/// `yaw_inertia_kg_m2` \[kg·m²\], whole-vehicle CG `cg_from_front_m` \[m\] behind axle 1, the
/// given axles, reference axle (0-based) and wheel data. Static loads follow F_z = a + b x
/// (SPEC §2); axle cornering stiffness is 2 × 6 × F_z^0.8 × F̄^0.2 per rad (degressive in load,
/// which is what makes a rear-heavy vehicle oversteer).
#[allow(clippy::too_many_arguments)]
pub fn build(
    mass_kg: f64,
    yaw_inertia_kg_m2: f64,
    cg_from_front_m: f64,
    axles: &[AxleSpec],
    reference_axle: usize,
    rolling_radius_m: f64,
    motor: MotorEnvelope,
    sample_time_s: f64,
) -> Result<ControllerParams, ConfigError> {
    let na = axles.len();
    if !(2..=MAX_AXLES).contains(&na) || 2 * na > MAX_WHEELS {
        return Err(ConfigError::WheelCount);
    }
    let mut x = [0.0; MAX_AXLES];
    for (xi, a) in x.iter_mut().zip(axles) {
        *xi = cg_from_front_m - a.from_front_m;
    }
    let x = &x[..na];
    // Wheel loads a + b x with Σ = m g and Σ F_z x = 0 over the 2N wheels.
    let nw = 2.0 * na as f64;
    let sx: f64 = 2.0 * x.iter().sum::<f64>();
    let sxx: f64 = 2.0 * x.iter().map(|v| v * v).sum::<f64>();
    let a0 = mass_kg * G / (nw - sx * sx / sxx);
    let b0 = -a0 * sx / sxx;
    let mean = mass_kg * G / nw;
    let mut la = [LinearAxle::default(); MAX_AXLES];
    let mut wheels = [WheelParams {
        x_m: 0.0,
        y_m: 0.0,
        axle: 0,
        rolling_radius_m,
        static_load_n: 1.0,
        motor: Some(motor),
    }; MAX_WHEELS];
    for (i, a) in axles.iter().enumerate() {
        let fz = a0 + b0 * x[i];
        la[i] = LinearAxle {
            x_m: x[i],
            cornering_stiffness_n_per_rad: 2.0 * 6.0 * libm::pow(fz, 0.8) * libm::pow(mean, 0.2),
            steer_ratio: a.steer_ratio,
        };
        for (s, side) in [(1.0, 0usize), (-1.0, 1usize)] {
            wheels[2 * i + side] = WheelParams {
                x_m: x[i],
                y_m: s * 0.5 * a.track_m,
                axle: i,
                rolling_radius_m,
                static_load_n: fz,
                motor: Some(motor),
            };
        }
    }
    let vehicle = LinearVehicle::new(mass_kg, yaw_inertia_kg_m2, &la[..na], reference_axle)
        .map_err(|_| ConfigError::Wheel(0))?;
    ControllerParams::new(vehicle, &wheels[..2 * na], sample_time_s)
}

/// The paper-like 8-axle vehicle at a 10 ms sample time. See the module documentation.
///
/// # Panics
/// Never in practice: the built-in data are valid (a test builds a controller from them).
pub fn eight_axle() -> ControllerParams {
    let from_front = [0.0, 1.5, 3.0, 4.5, 7.0, 8.5, 10.0, 11.5];
    let l1k = from_front[4] - from_front[0];
    let mut axles = [AxleSpec {
        from_front_m: 0.0,
        track_m: 2.9,
        steer_ratio: 0.0,
    }; 8];
    for (i, a) in axles.iter_mut().enumerate() {
        a.from_front_m = from_front[i];
        // ρ_i = L_i5 / L_15 for the steered axles 1–3 and 7–8 (SPEC §2, eq. (3)).
        if matches!(i, 0 | 1 | 2 | 6 | 7) {
            a.steer_ratio = (from_front[4] - from_front[i]) / l1k;
        }
    }
    // CG 0.1 m behind the centroid of the axles (5.75 m), so loads grow towards the rear.
    build(
        48_000.0,
        7.0e5,
        5.85,
        &axles,
        4,
        0.6,
        EIGHT_AXLE_MOTOR,
        0.01,
    )
    .unwrap_or_else(|_| unreachable_params())
}

/// Never reached: the hand-built data above are valid. Kept apart so the public function has
/// no `unwrap`.
#[cold]
fn unreachable_params() -> ControllerParams {
    panic!("the built-in example vehicle is invalid")
}
