//! Motor health and undriven wheels in both allocations: whatever the demand and the set of
//! failed, derated and stuck motors, every commanded torque is finite and within its active
//! limit; the healthy wheels take over the drive force and the yaw moment; an undriven wheel
//! never gets torque.
mod common;

use common::*;
use multiaxle_control::example::{self, AxleSpec, EIGHT_AXLE_MOTOR};
use multiaxle_control::lower::{self, InitialDistribution};
use multiaxle_control::{
    Allocation, ConfigError, Controller, ControllerParams, MDrive, Measurements, MotorHealth,
};
use proptest::prelude::*;

fn health() -> impl Strategy<Value = MotorHealth> {
    prop_oneof![
        4 => Just(MotorHealth::Healthy),
        2 => Just(MotorHealth::Failed),
        1 => (-2e4f64..2e4).prop_map(|torque_nm| MotorHealth::Stuck { torque_nm }),
        2 => (0.0f64..=1.0).prop_map(|fraction| MotorHealth::Derated { fraction }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn torques_are_finite_and_within_every_active_limit(
        kind in 0usize..3,
        u in 0.0f64..40.0,
        delta in -0.6f64..0.6,
        beta in -0.3f64..0.3,
        r in -1.0f64..1.0,
        demand in -1e6f64..1e6,
        spins in prop::collection::vec(-100.0f64..150.0, 16),
        mus in prop::collection::vec(0.05f64..1.2, 16),
        lateral in prop::collection::vec(-1.3f64..1.3, 16),
        healths in prop::collection::vec(health(), 16),
    ) {
        let mut p = example::eight_axle();
        p.allocation = allocation_kind(kind);
        let mut c = Controller::new(&p).unwrap();
        let mut m = driving(&p, u, delta, beta, r, demand);
        for (j, w) in m.wheels.iter_mut().take(16).enumerate() {
            w.spin_rad_s = spins[j];
            w.road_mu = mus[j];
            w.lateral_force_n = lateral[j] * mus[j] * w.normal_load_n;
            w.motor = healths[j];
        }
        for _ in 0..5 {
            // (A demand beyond the plausibility limit puts the step in safe mode; the limits
            // hold there too.)
            let t = c.step(&m);
            for (j, tq) in t.as_slice().iter().enumerate() {
                prop_assert!(tq.is_finite());
                let lim = EIGHT_AXLE_MOTOR.wheel_torque_limit_nm(spins[j]);
                match healths[j] {
                    MotorHealth::Healthy => prop_assert!(tq.abs() <= lim * (1.0 + 1e-12),
                        "wheel {j}: {tq} > {lim}"),
                    MotorHealth::Failed => prop_assert_eq!(*tq, 0.0),
                    MotorHealth::Derated { fraction } => prop_assert!(
                        tq.abs() <= fraction * lim * (1.0 + 1e-12),
                        "wheel {j}: {tq} > {fraction} × {lim}"),
                    MotorHealth::Stuck { torque_nm } => {
                        prop_assert_eq!(*tq, torque_nm.clamp(-lim, lim));
                    }
                }
            }
            // The allocated forces are inside the boxes the report names.
            for w in c.last_step().wheels() {
                prop_assert!(w.force_n >= w.lower_bound_n && w.force_n <= w.upper_bound_n);
            }
        }
    }

    /// A bad health entry is a measurement fault: safe mode, finite torques, and a failed,
    /// stuck or unusable motor still gets no command beyond its state.
    #[test]
    fn bad_health_data_give_safe_mode(kind in 0usize..3, j in 0usize..16, bad in 0usize..4) {
        let mut p = example::eight_axle();
        p.allocation = allocation_kind(kind);
        let mut c = Controller::new(&p).unwrap();
        let mut m = cruise(&p, 20.0);
        m.drive_force_demand_n = 1e4;
        m.wheels[j].motor = match bad {
            0 => MotorHealth::Derated { fraction: f64::NAN },
            1 => MotorHealth::Derated { fraction: 1.5 },
            2 => MotorHealth::Derated { fraction: -0.1 },
            _ => MotorHealth::Stuck { torque_nm: f64::INFINITY },
        };
        let t = c.step(&m);
        prop_assert!(t.faults.contains(multiaxle_control::Faults::WHEEL_MOTOR));
        prop_assert!(t.faults.is_safe_mode());
        prop_assert!(t.as_slice().iter().all(|x| x.is_finite()));
        prop_assert_eq!(t.torque_nm[j], 0.0);
    }
}

/// A cornering state at 60 km/h with a moderate yaw-moment demand the motors can meet.
fn cornering(p: &ControllerParams) -> Measurements {
    let mut m = cruise(p, 60.0 / 3.6);
    steer_all(p, &mut m, 0.02);
    m.yaw_rate_rad_s = 0.05;
    m.drive_force_demand_n = 8e3;
    for (w, wp) in m.wheels.iter_mut().zip(p.wheels()) {
        w.lateral_force_n = 0.1 * wp.static_load_n;
    }
    m
}

fn yaw_and_force(c: &Controller) -> (f64, f64) {
    let rep = c.last_step();
    let mz = rep.wheels().iter().map(|w| w.lever_arm_m * w.force_n).sum();
    let fx = rep.wheels().iter().map(|w| w.force_n).sum();
    (mz, fx)
}

#[test]
fn wls_keeps_drive_force_and_yaw_moment_with_one_or_two_failed_motors() {
    let mut p = example::eight_axle();
    p.allocation = Allocation::wls();
    p.slip.enabled = false;
    let healthy = cornering(&p);
    let faults: [&[(usize, MotorHealth)]; 4] = [
        &[(4, MotorHealth::Failed)],
        &[(4, MotorHealth::Failed), (5, MotorHealth::Failed)],
        &[(0, MotorHealth::Failed), (13, MotorHealth::Failed)],
        &[
            (9, MotorHealth::Stuck { torque_nm: 3000.0 }),
            (2, MotorHealth::Derated { fraction: 0.3 }),
        ],
    ];
    for set in faults {
        let mut m = healthy;
        for &(j, h) in set {
            m.wheels[j].motor = h;
        }
        let mut c = Controller::new(&p).unwrap();
        for _ in 0..3 {
            c.step(&m);
        }
        let rep = *c.last_step();
        assert!(rep.m_z_nm.abs() > 5e3, "a real demand: {}", rep.m_z_nm);
        assert!(
            !rep.faults.contains(multiaxle_control::Faults::SATURATED),
            "{set:?}"
        );
        let (mz, fx) = yaw_and_force(&c);
        let f_target = m.drive_force_demand_n - rep.delta_f_b_n;
        assert!(
            (mz - rep.m_z_nm).abs() < 1e-3 * rep.m_z_nm.abs(),
            "{set:?}: {mz} vs {}",
            rep.m_z_nm
        );
        assert!(
            (fx - f_target).abs() < 1e-3 * f_target,
            "{set:?}: {fx} vs {f_target}"
        );
        for &(j, h) in set {
            if h == MotorHealth::Failed {
                assert_eq!(rep.wheels()[j].torque_nm, 0.0);
            }
        }
    }
}

#[test]
fn the_rules_keep_the_yaw_moment_through_a_fault_when_nothing_saturates() {
    // With motors that never saturate, the rules' wheels together make the same yaw moment as
    // the healthy vehicle's, whichever wheels fail or stick. The drive force is the demand
    // plus the paper's own side effect Σ ΔF_a (SPEC §5), which an unbalanced set of wheels
    // makes larger: that is the rule, not a fault of the redistribution.
    let v = RandomVehicle {
        spacings: vec![1.5, 1.5, 1.5, 2.5, 1.5, 1.5, 1.5],
        tracks: vec![2.9; 8],
        steers: vec![true, true, true, false, false, false, true, true],
        cg_frac: 0.5,
        mass: 48_000.0,
        inertia_factor: 1.0,
        reference_frac: 0.0,
    };
    for how in [InitialDistribution::Equal, InitialDistribution::ByLoad] {
        let mut p = v.params(HUGE_MOTOR).unwrap();
        p.slip.enabled = false;
        p.initial_distribution = how;
        let healthy = cornering(&p);
        let mut c = Controller::new(&p).unwrap();
        c.step(&healthy);
        c.step(&healthy);
        let (mz0, fx0) = yaw_and_force(&c);
        let mz_demand = c.last_step().m_z_nm;
        for set in [
            vec![(3, MotorHealth::Failed)],
            vec![(0, MotorHealth::Failed), (1, MotorHealth::Failed)],
            vec![(6, MotorHealth::Stuck { torque_nm: 2500.0 })],
            vec![
                (11, MotorHealth::Derated { fraction: 0.5 }),
                (14, MotorHealth::Failed),
            ],
        ] {
            let mut m = healthy;
            for &(j, h) in &set {
                m.wheels[j].motor = h;
            }
            let mut c = Controller::new(&p).unwrap();
            c.step(&m);
            c.step(&m);
            assert_eq!(
                c.last_step().m_z_nm,
                mz_demand,
                "the demand itself is unchanged"
            );
            let (mz, fx) = yaw_and_force(&c);
            assert!(
                (mz - mz0).abs() <= 1e-9 * mz0.abs().max(1.0),
                "{how:?} {set:?}: {mz} vs {mz0}"
            );
            let rep = c.last_step();
            let expected = m.drive_force_demand_n + rep.sum_delta_f_a_n - rep.delta_f_b_n;
            assert!(
                (fx - expected).abs() <= 1e-9 * fx0.abs(),
                "{how:?} {set:?}: {fx} vs {expected}"
            );
            for &(j, h) in &set {
                if let MotorHealth::Stuck { torque_nm } = h {
                    assert_eq!(rep.wheels()[j].torque_nm, torque_nm);
                }
            }
        }
    }
}

#[test]
fn the_weighted_initial_split_with_unit_weights_is_the_papers_bit_for_bit() {
    let mut rng = proptest::test_runner::TestRng::deterministic_rng(
        proptest::test_runner::RngAlgorithm::ChaCha,
    );
    for case in 0..2000 {
        let n = 2 + case % 31;
        let fz: Vec<f64> = (0..n).map(|_| rng.random_range(-1e3..6e4)).collect();
        let demand = rng.random_range(-1e6..1e6);
        for how in [InitialDistribution::Equal, InitialDistribution::ByLoad] {
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            lower::initial_distribution(how, demand, &fz, &mut a);
            lower::initial_distribution_weighted(how, demand, &fz, &vec![1.0; n], &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.to_bits(), y.to_bits());
            }
        }
    }
}

/// A small car-like vehicle: two axles, front steering, only the rear axle driven.
fn rear_driven_car() -> ControllerParams {
    let axles = [
        AxleSpec {
            from_front_m: 0.0,
            track_m: 1.55,
            steer_ratio: 1.0,
        },
        AxleSpec {
            from_front_m: 2.6,
            track_m: 1.55,
            steer_ratio: 0.0,
        },
    ];
    let motor = multiaxle_control::lower::MotorEnvelope {
        peak_torque_nm: 250.0,
        base_speed_rad_s: 160.0,
        max_speed_rad_s: 1250.0,
        reducer_ratio: 8.0,
        reducer_efficiency: 0.96,
    };
    let mut p = example::build(1500.0, 2500.0, 1.1, &axles, 1, 0.3, motor, 0.01).unwrap();
    p.wheels[0].motor = None;
    p.wheels[1].motor = None;
    p
}

#[test]
fn undriven_wheels_never_get_torque() {
    let p0 = rear_driven_car();
    for kind in 0..3 {
        let mut p = p0;
        p.allocation = allocation_kind(kind);
        let mut c = Controller::new(&p).unwrap();
        let mut m = cruise(&p, 15.0);
        steer_all(&p, &mut m, 0.1);
        m.yaw_rate_rad_s = 0.8;
        m.drive_force_demand_n = 1500.0;
        for _ in 0..5 {
            let t = c.step(&m);
            assert_eq!(&t.as_slice()[..2], &[0.0, 0.0], "{kind}");
            assert!(t.as_slice()[2..].iter().any(|x| x.abs() > 10.0));
        }
        // The yaw moment (non-zero for this yaw-rate error) is made by the rear pair alone,
        // so their forces differ.
        assert!(c.last_step().m_z_nm.abs() > 1.0);
        let w = c.last_step().wheels();
        assert!(w[2].force_n != w[3].force_n);
    }
    let mut md = MDrive::new(&p0).unwrap();
    let mut m = cruise(&p0, 15.0);
    m.drive_force_demand_n = 1500.0;
    let t = md.step(&m);
    assert_eq!(&t.as_slice()[..2], &[0.0, 0.0]);
    for x in &t.as_slice()[2..] {
        assert!((x - 1500.0 * 0.3 / 2.0).abs() < 1e-9, "{x}");
    }
}

#[test]
fn a_vehicle_without_any_motor_is_refused() {
    let mut p = rear_driven_car();
    p.wheels[2].motor = None;
    p.wheels[3].motor = None;
    assert_eq!(Controller::new(&p).err(), Some(ConfigError::NoDrivenWheel));
    assert_eq!(MDrive::new(&p).err(), Some(ConfigError::NoDrivenWheel));
}
