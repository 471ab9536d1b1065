//! Assembling the plant from a checked vehicle file (SPEC §2): the file's fields map one to
//! one onto [`PlantParams`]; the only derived value is the spring preload.
//!
//! Spring preloads: the vehicle file describes springs by their rates and assumes equal free
//! lengths (the premise of SPEC §2's static-load formula). With the design position taken as
//! the level body at the mean static compression d₀ = m_s g / Σ k_j, every spring's preload
//! there is k_j d₀. The plant then settles to its own equilibrium (pitched slightly when the
//! CG is off the centroid of the spring rates), which is the spring solution the vehicle
//! crate computes for the static loads.

use multiaxle_vehicle::Vehicle;

use crate::params::{
    AeroParams, AxleParams, BumpStop, IntegrationParams, MotorParams, PlantParams, SteeringParams,
};

impl PlantParams {
    /// The plant of a checked vehicle, at the default integration settings with the
    /// vehicle's default step ([`default_step_s`]). An axle without a motor gets a motor
    /// marked failed (it delivers no torque).
    pub fn from_vehicle(vehicle: &Vehicle) -> Self {
        let spec = &vehicle.spec;
        let g = spec.gravity_mps2;
        let total_rate: f64 = spec.axles.iter().map(|a| 2.0 * a.spring_n_per_m).sum();
        let mean_compression_m = spec.body.mass_kg * g / total_rate;
        let axles = spec
            .axles
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let motor = match vehicle.motor(i) {
                    Some(m) => MotorParams {
                        peak_torque_nm: m.peak_torque_nm,
                        base_speed_radps: m.peak_power_kw * 1000.0 / m.peak_torque_nm,
                        max_power_w: m.peak_power_kw * 1000.0,
                        max_speed_radps: m.max_speed_rpm * std::f64::consts::PI / 30.0,
                        reducer_ratio: m.reducer_ratio,
                        reducer_efficiency: m.reducer_efficiency,
                        time_constant_s: m.time_constant_s,
                        rotor_inertia_kg_m2: m.rotor_inertia_kg_m2,
                        failed: false,
                    },
                    None => MotorParams {
                        peak_torque_nm: 1.0,
                        base_speed_radps: 1.0,
                        max_power_w: 1.0,
                        max_speed_radps: 1.0,
                        reducer_ratio: 1.0,
                        reducer_efficiency: 1.0,
                        time_constant_s: 0.0,
                        rotor_inertia_kg_m2: 0.0,
                        failed: true,
                    },
                };
                AxleParams {
                    x_m: -a.position_m,
                    track_m: a.track_m,
                    steered: a.steered,
                    unsprung_mass_kg: a.unsprung_mass_kg,
                    spring_rate_n_per_m: a.spring_n_per_m,
                    spring_preload_n: a.spring_n_per_m * mean_compression_m,
                    damper_ns_per_m: a.damper_ns_per_m,
                    bump_stop: match (a.bump_stop_clearance_m, a.bump_stop_rate_n_per_m) {
                        (Some(clearance_m), Some(rate_n_per_m)) => Some(BumpStop {
                            clearance_m,
                            rate_n_per_m,
                        }),
                        _ => None,
                    },
                    roll_centre_height_m: a.roll_centre_height_m,
                    wheel_spin_inertia_kg_m2: a.wheel_inertia_kg_m2,
                    tire: vehicle.tire(i).clone(),
                    motors: [motor; 2],
                    anti_roll_stiffness_nm_per_rad: a.anti_roll_stiffness_nm_per_rad,
                    static_camber_rad: a.static_camber_deg.to_radians(),
                    camber_gain_rad_per_m: a.camber_gain_deg_per_m.to_radians(),
                }
            })
            .collect();
        let lag = spec.steering.actuator_time_constant_s;
        PlantParams {
            sprung_mass_kg: spec.body.mass_kg,
            sprung_roll_inertia_kg_m2: spec.body.roll_inertia_kg_m2,
            sprung_pitch_inertia_kg_m2: spec.body.pitch_inertia_kg_m2,
            sprung_yaw_inertia_kg_m2: spec.body.yaw_inertia_kg_m2,
            sprung_cg_x_m: -spec.body.cg_behind_first_axle_m,
            sprung_cg_height_m: spec.body.cg_height_m,
            axles,
            steering: SteeringParams {
                reference_axle_index: vehicle.reference_axle,
                actuator_time_constant_s: (lag > 0.0).then_some(lag),
            },
            aero: AeroParams {
                drag_area_m2: spec.aero.drag_area_m2,
                air_density_kg_per_m3: spec.aero.air_density_kg_m3,
                centre_of_pressure_height_m: spec.aero.centre_height_m,
            },
            gravity_mps2: g,
            integration: IntegrationParams {
                step_s: default_step_s(vehicle),
                ..IntegrationParams::default()
            },
        }
    }
}

/// The coarse plant step a vehicle may take by default \[s\]: it divides the 10 ms driver
/// period and the default 10 ms controller period (a vehicle whose own controller period it
/// does not divide keeps 2 ms, see [`default_step_s`]).
pub const COARSE_STEP_S: f64 = 5e-3;

/// Largest |λ|·h of the fastest mode at which a vehicle takes [`COARSE_STEP_S`] \[–\]: half
/// of the explicit part's limit (`multiaxle_vehicle::MAX_RATE_TIMES_STEP` = 0.5), so that the
/// AB2 body and suspension stay well inside their accurate range.
pub const COARSE_MAX_RATE_TIMES_STEP: f64 = 0.25;

/// A vehicle's default plant step \[s\]: [`COARSE_STEP_S`] when its fastest mode allows it
/// (|λ|·h ≤ [`COARSE_MAX_RATE_TIMES_STEP`]) and its steering actuator has a lag of at least
/// two coarse steps and it divides the vehicle's controller period
/// (`controller.sample_time_s`), otherwise the plant's default (2 ms,
/// [`IntegrationParams::default`]).
///
/// Why the lag: a lag-free actuator turns every 10 ms driver command into a step of the wheel
/// angles, and the tire forces after such a step are resolved by the plant step alone; the
/// 2-axle car (lag-free) is already at 0.2 % in its limit-handling runs at 2 ms. A lagged
/// actuator smooths the command over its time constant, and the default 8-axle vehicle
/// (50 ms lag, wheel hop at 44 rad/s) stays within SPEC §6 check 6 (step halving < 0.1 %)
/// at 5 ms on every shipped scenario with a margin (test
/// `crates/sim/tests/step_halving.rs`; figures in BENCHMARKS.md, issue 16).
pub fn default_step_s(vehicle: &Vehicle) -> f64 {
    let lag_s = vehicle.spec.steering.actuator_time_constant_s;
    let rate = vehicle.fastest_mode().rate_per_s;
    // The runner refuses a plant step that does not divide the controller period; a vehicle
    // file that ran at 2 ms must not be refused because of the coarse default.
    let divides = step_divides(COARSE_STEP_S, vehicle.spec.controller.sample_time_s);
    if rate * COARSE_STEP_S <= COARSE_MAX_RATE_TIMES_STEP && lag_s >= 2.0 * COARSE_STEP_S && divides
    {
        COARSE_STEP_S
    } else {
        IntegrationParams::default().step_s
    }
}

/// Whether `period_s` is a whole number (≥ 1) of plant steps of `step_s`, to 1e-9 of the
/// period: the rule the closed-loop runner applies to the controller's and the driver's
/// periods.
pub fn step_divides(step_s: f64, period_s: f64) -> bool {
    let every = ((period_s / step_s).round() as usize).max(1);
    (every as f64 * step_s - period_s).abs() <= 1e-9 * period_s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_sample_time(name: &str, sample_time_s: f64) -> Vehicle {
        let mut v = Vehicle::builtin(name).unwrap();
        v.spec.controller.sample_time_s = sample_time_s;
        v
    }

    #[test]
    fn the_coarse_step_is_taken_only_where_it_divides_the_controller_period() {
        let default = IntegrationParams::default().step_s;
        // The default vehicle at its 10 ms period, and at 15 ms (three coarse steps).
        assert_eq!(
            default_step_s(&with_sample_time("paper-8x8", 0.01)),
            COARSE_STEP_S
        );
        assert_eq!(
            default_step_s(&with_sample_time("paper-8x8", 0.015)),
            COARSE_STEP_S
        );
        // 4 ms and 3 ms are not multiples of 5 ms (the runner would refuse the coarse step),
        // and a period shorter than the coarse step cannot hold it.
        for t in [0.004, 0.003, 0.007] {
            assert_eq!(
                default_step_s(&with_sample_time("paper-8x8", t)),
                default,
                "{t}"
            );
        }
        // The lag-free car keeps the fine step whatever its period.
        assert_eq!(
            default_step_s(&with_sample_time("car-2axle", 0.01)),
            default
        );
    }
}
