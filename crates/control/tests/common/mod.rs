//! Hand-built test vehicles and measurements.
#![allow(dead_code)]

use multiaxle_control::example::{self, AxleSpec};
use multiaxle_control::lower::MotorEnvelope;
use multiaxle_control::{Allocation, ControllerParams, Measurements, MAX_WHEELS};
use proptest::prelude::*;

/// A motor so strong nothing saturates.
pub const HUGE_MOTOR: MotorEnvelope = MotorEnvelope {
    peak_torque_nm: 1e9,
    base_speed_rad_s: 1e6,
    max_speed_rad_s: f64::INFINITY,
    reducer_ratio: 1.0,
    reducer_efficiency: 1.0,
};

/// Raw description of a random vehicle.
#[derive(Clone, Debug)]
pub struct RandomVehicle {
    pub spacings: Vec<f64>,
    pub tracks: Vec<f64>,
    pub steers: Vec<bool>,
    pub cg_frac: f64,
    pub mass: f64,
    pub inertia_factor: f64,
    pub reference_frac: f64,
}

pub fn random_vehicle() -> impl Strategy<Value = RandomVehicle> {
    (2usize..=8).prop_flat_map(|n| {
        (
            prop::collection::vec(1.0f64..3.0, n - 1),
            prop::collection::vec(1.6f64..3.0, n),
            prop::collection::vec(any::<bool>(), n),
            0.3f64..0.7,
            2_000.0f64..60_000.0,
            0.7f64..1.3,
            0.0f64..1.0,
        )
            .prop_map(
                |(spacings, tracks, steers, cg_frac, mass, inertia_factor, reference_frac)| {
                    RandomVehicle {
                        spacings,
                        tracks,
                        steers,
                        cg_frac,
                        mass,
                        inertia_factor,
                        reference_frac,
                    }
                },
            )
    })
}

impl RandomVehicle {
    pub fn params(&self, motor: MotorEnvelope) -> Option<ControllerParams> {
        let n = self.tracks.len();
        let mut pos = vec![0.0];
        for s in &self.spacings {
            let last = *pos.last().unwrap();
            pos.push(last + s);
        }
        let length = pos[n - 1];
        // Reference axle: one of the rear half (never the first axle).
        let k = (n / 2 + ((self.reference_frac * (n - n / 2) as f64) as usize)).clamp(1, n - 1);
        let l1k = pos[k] - pos[0];
        let axles: Vec<AxleSpec> = (0..n)
            .map(|i| AxleSpec {
                from_front_m: pos[i],
                track_m: self.tracks[i],
                steer_ratio: if i == 0 || (self.steers[i] && i != k) {
                    (pos[k] - pos[i]) / l1k
                } else {
                    0.0
                },
            })
            .collect();
        let iz = self.inertia_factor * self.mass * (length * length + 9.0) / 12.0;
        example::build(
            self.mass,
            iz,
            self.cg_frac * length,
            &axles,
            k,
            0.5,
            motor,
            0.005,
        )
        .ok()
    }
}

/// Straight-running measurements at speed u with static loads.
pub fn cruise(p: &ControllerParams, u: f64) -> Measurements {
    let mut m = Measurements::new(p.wheel_count);
    m.speed_mps = u;
    for (w, wp) in m.wheels.iter_mut().zip(p.wheels()) {
        w.normal_load_n = wp.static_load_n;
        w.spin_rad_s = u / wp.rolling_radius_m;
        w.road_mu = 0.8;
    }
    m
}

pub fn steer_all(p: &ControllerParams, m: &mut Measurements, delta1: f64) {
    m.steer_rad = delta1;
    let ratios: Vec<f64> = p.vehicle.axles().iter().map(|a| a.steer_ratio).collect();
    for (w, wp) in m.wheels.iter_mut().zip(p.wheels()).take(MAX_WHEELS) {
        w.steer_rad = ratios[wp.axle] * delta1;
    }
}

/// [`cruise`] at speed `u` \[m/s\] with every wheel steered for δ_1 = `delta` \[rad\]
/// ([`steer_all`]), sideslip `beta` \[rad\], yaw rate `r` \[rad/s\] and the driver's drive-force
/// demand `demand` \[N\].
pub fn driving(
    p: &ControllerParams,
    u: f64,
    delta: f64,
    beta: f64,
    r: f64,
    demand: f64,
) -> Measurements {
    let mut m = cruise(p, u);
    steer_all(p, &mut m, delta);
    m.sideslip_rad = beta;
    m.yaw_rate_rad_s = r;
    m.drive_force_demand_n = demand;
    m
}

/// The mirror image of `m` in the vehicle's x–z plane: wheel j and its partner j ^ 1 swap,
/// lateral quantities (β, r, steering angles, lateral forces) change sign.
pub fn mirrored(m: &Measurements) -> Measurements {
    let mut o = *m;
    o.sideslip_rad = -m.sideslip_rad;
    o.yaw_rate_rad_s = -m.yaw_rate_rad_s;
    o.steer_rad = -m.steer_rad;
    for j in 0..m.wheel_count {
        let w = m.wheels[j ^ 1];
        o.wheels[j] = w;
        o.wheels[j].steer_rad = -w.steer_rad;
        o.wheels[j].lateral_force_n = -w.lateral_force_n;
    }
    o
}

/// The allocations the property tests draw from: 0 the rules, 1 WLS, else wear-aware WLS
/// (weight 0.05).
pub fn allocation_kind(kind: usize) -> Allocation {
    match kind {
        0 => Allocation::RuleBased,
        1 => Allocation::wls(),
        _ => Allocation::wear_aware(0.05),
    }
}
