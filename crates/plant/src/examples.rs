//! Two hand-built vehicles for tests and benchmarks. Every number is ours, chosen as stated.

use multiaxle_tire::{LinearTire, Tire, TireProperties};

use crate::params::{
    AeroParams, AxleParams, BumpStop, IntegrationParams, MotorParams, PlantParams, SteeringParams,
};

/// The heavy tire of the 8-axle vehicle as a linear tire with load sensitivity: 1.24 m
/// diameter, 50 kN rated load; 45 mm deflection at rated load (k = 1.1 MN/m); cornering
/// stiffness 6 /rad and slip stiffness 10 per unit load at rated load, falling 30 % per unit
/// relative load (so the lighter front tires have the higher stiffness per load, which makes
/// the vehicle oversteer as the paper reports); relaxation lengths of about half and one
/// radius; rolling resistance 0.8 %.
pub fn heavy_tire() -> Tire {
    Tire::Linear(LinearTire {
        properties: TireProperties {
            unloaded_radius_m: 0.62,
            vertical_stiffness_n_per_m: 1.1e6,
            vertical_damping_ns_per_m: 2000.0,
            rated_load_n: 50e3,
            relaxation_length_x_m: 0.35,
            relaxation_length_y_m: 0.7,
            rolling_resistance: 0.008,
        },
        cornering_stiffness_per_load: 6.0,
        slip_stiffness_per_load: 10.0,
        load_sensitivity: 0.3,
    })
}

/// A passenger-car tire (205/55 R16 class) as a linear tire: 0.31 m radius, 4.5 kN rated,
/// 250 kN/m, cornering stiffness 17 /rad and slip stiffness 20 per unit load, 10 % load
/// sensitivity, relaxation 0.12 m / 0.25 m, rolling resistance 1.2 %.
pub fn car_tire() -> Tire {
    Tire::Linear(LinearTire {
        properties: TireProperties {
            unloaded_radius_m: 0.31,
            vertical_stiffness_n_per_m: 250e3,
            vertical_damping_ns_per_m: 100.0,
            rated_load_n: 4500.0,
            relaxation_length_x_m: 0.12,
            relaxation_length_y_m: 0.25,
            rolling_resistance: 0.012,
        },
        cornering_stiffness_per_load: 17.0,
        slip_stiffness_per_load: 20.0,
        load_sensitivity: 0.1,
    })
}

/// In-wheel motor of the 8-axle vehicle: 1200 N·m peak at the shaft to 1000 rpm (105 rad/s,
/// so 126 kW), constant power to 6300 rpm (660 rad/s); a 10:1 hub reducer at 95 % gives
/// 11.4 kN·m at the wheel (18 kN of tractive force, about 0.6 of the static load) and a top
/// wheel speed of 66 rad/s = 147 km/h. 10 ms torque lag; rotor 0.25 kg·m² (25 kg·m² at the
/// wheel).
pub fn heavy_motor() -> MotorParams {
    MotorParams {
        peak_torque_nm: 1200.0,
        base_speed_radps: 105.0,
        max_power_w: 126e3,
        max_speed_radps: 660.0,
        reducer_ratio: 10.0,
        reducer_efficiency: 0.95,
        time_constant_s: 0.01,
        rotor_inertia_kg_m2: 0.25,
        failed: false,
    }
}

/// The paper's kind of vehicle: 8 axles, 16 in-wheel motors, 48 t.
///
/// Axles 1.45 m apart with a 1.9 m gap between axles 4 and 5 (positions from axle 1:
/// 0, −1.45, −2.9, −4.35, −6.25, −7.7, −9.15, −10.6 m; centroid −5.3 m); the sprung CG
/// 0.15 m behind the centroid so that loads rise towards the rear, at 1.6 m height. 16 ×
/// 700 kg unsprung, 36.8 t sprung. Body inertias from a 12 × 2.9 × 2.5 m box. Track 2.9 m,
/// roll centres 0.6 m. Axles 1–3 steer with the front, 7–8 opposite, reference axle 5. All
/// axles have equal springs (180 kN/m: 1.3 Hz body heave with the tires), dampers
/// (12 kN·s/m, about 30 % of critical) and preloads (the sprung weight shared equally), so
/// the equal-rate load distribution of SPEC §2 applies. Bump stops 0.12 m above design.
/// Wheel + tire + hub spin inertia 45 kg·m². Drag C_d·A = 7 m² at 1.7 m.
pub fn paper_8x8() -> PlantParams {
    let xs = [0.0, -1.45, -2.9, -4.35, -6.25, -7.7, -9.15, -10.6];
    let steered = [true, true, true, false, false, false, true, true];
    let sprung_mass = 36_800.0;
    let g = 9.81;
    let axles = xs
        .iter()
        .zip(steered.iter())
        .map(|(&x, &s)| AxleParams {
            x_m: x,
            track_m: 2.9,
            steered: s,
            unsprung_mass_kg: 700.0,
            spring_rate_n_per_m: 180e3,
            spring_preload_n: sprung_mass * g / 16.0,
            damper_ns_per_m: 12e3,
            bump_stop: Some(BumpStop {
                clearance_m: 0.12,
                rate_n_per_m: 2e6,
            }),
            roll_centre_height_m: 0.6,
            wheel_spin_inertia_kg_m2: 45.0,
            tire: heavy_tire(),
            motors: [heavy_motor(); 2],
            anti_roll_stiffness_nm_per_rad: 0.0,
            static_camber_rad: 0.0,
            camber_gain_rad_per_m: 0.0,
        })
        .collect();
    PlantParams {
        sprung_mass_kg: sprung_mass,
        sprung_roll_inertia_kg_m2: 45e3,
        sprung_pitch_inertia_kg_m2: 460e3,
        sprung_yaw_inertia_kg_m2: 470e3,
        sprung_cg_x_m: -5.45,
        sprung_cg_height_m: 1.6,
        axles,
        steering: SteeringParams {
            reference_axle_index: 4,
            actuator_time_constant_s: None,
        },
        aero: AeroParams {
            drag_area_m2: 7.0,
            air_density_kg_per_m3: 1.2,
            centre_of_pressure_height_m: 1.7,
        },
        gravity_mps2: g,
        integration: IntegrationParams::default(),
    }
}

/// A 1500 kg front-steered car with four in-wheel motors: wheelbase 2.6 m, sprung CG 1.1 m
/// behind the front axle at 0.55 m, tracks 1.55 / 1.53 m (unequal, to exercise the
/// turn-centre steering form), roll centres 0.08 / 0.12 m, 40 kg unsprung per wheel.
/// Preloads equal the axle shares of the sprung weight so the car rests level at design.
/// Motors 120 N·m to 200 rad/s (24 kW), 8:1 reducer at 96 %.
pub fn car_2axle() -> PlantParams {
    let g = 9.81;
    let sprung_mass = 1340.0;
    let (x_f, x_r, x_cg) = (0.0, -2.6, -1.1);
    let wheelbase = x_f - x_r;
    let front_share = (x_cg - x_r) / wheelbase;
    let motor = MotorParams {
        peak_torque_nm: 120.0,
        base_speed_radps: 200.0,
        max_power_w: 24e3,
        max_speed_radps: 1600.0,
        reducer_ratio: 8.0,
        reducer_efficiency: 0.96,
        time_constant_s: 0.005,
        rotor_inertia_kg_m2: 0.005,
        failed: false,
    };
    let axle =
        |x: f64, track: f64, steered: bool, share: f64, k: f64, c: f64, h_rc: f64| AxleParams {
            x_m: x,
            track_m: track,
            steered,
            unsprung_mass_kg: 40.0,
            spring_rate_n_per_m: k,
            spring_preload_n: sprung_mass * g * share / 2.0,
            damper_ns_per_m: c,
            bump_stop: None,
            roll_centre_height_m: h_rc,
            wheel_spin_inertia_kg_m2: 1.0,
            tire: car_tire(),
            motors: [motor; 2],
            anti_roll_stiffness_nm_per_rad: 0.0,
            static_camber_rad: 0.0,
            camber_gain_rad_per_m: 0.0,
        };
    PlantParams {
        sprung_mass_kg: sprung_mass,
        sprung_roll_inertia_kg_m2: 500.0,
        sprung_pitch_inertia_kg_m2: 2000.0,
        sprung_yaw_inertia_kg_m2: 2200.0,
        sprung_cg_x_m: x_cg,
        sprung_cg_height_m: 0.55,
        axles: vec![
            axle(x_f, 1.55, true, front_share, 30e3, 3000.0, 0.08),
            axle(x_r, 1.53, false, 1.0 - front_share, 28e3, 2800.0, 0.12),
        ],
        steering: SteeringParams {
            reference_axle_index: 1,
            actuator_time_constant_s: None,
        },
        aero: AeroParams {
            drag_area_m2: 0.65,
            air_density_kg_per_m3: 1.2,
            centre_of_pressure_height_m: 0.5,
        },
        gravity_mps2: g,
        integration: IntegrationParams::default(),
    }
}

/// `p` with `tire` on every axle.
pub fn with_tire(mut p: PlantParams, tire: &Tire) -> PlantParams {
    p.axles.iter_mut().for_each(|a| a.tire = tire.clone());
    p
}

/// An N-axle vehicle for scaling studies: [`paper_8x8`]'s axle-4 data (springs, masses,
/// tire, motors) on N axles 1.45 m apart; the first max(1, N/4) axles steer and the
/// reference axle is axle N/2 + 1; sprung mass and roll inertia scale with N, pitch and yaw
/// inertia with N³ (a box of length ∝ N), so every axle carries the same load.
pub fn n_axle(n: usize) -> PlantParams {
    let mut p = paper_8x8();
    let proto = p.axles[3].clone();
    let scale = n as f64 / 8.0;
    p.axles = (0..n)
        .map(|i| {
            let mut a = proto.clone();
            a.x_m = -1.45 * i as f64;
            a.steered = i < (n / 4).max(1);
            a
        })
        .collect();
    p.sprung_cg_x_m = -1.45 * (n as f64 - 1.0) / 2.0 - 0.15;
    p.sprung_mass_kg *= scale;
    p.sprung_roll_inertia_kg_m2 *= scale;
    p.sprung_pitch_inertia_kg_m2 *= scale.powi(3);
    p.sprung_yaw_inertia_kg_m2 *= scale.powi(3);
    p.steering.reference_axle_index = n / 2;
    p
}
