//! Upper-level tests (SPEC §4, issue 4).
mod common;

use common::*;
use multiaxle_control::care::{closed_loop, is_hurwitz};
use multiaxle_control::example;
use multiaxle_control::upper::zoh;
use multiaxle_control::{Controller, ControllerParams, WheelParams};
use multiaxle_core::{LinearAxle, LinearVehicle, StateSpace};
use proptest::prelude::*;

/// Steady state of the 2-DOF model with M_z = G δ_f, by marching the exact discretisation to
/// its fixed point (which is exactly A X + B δ + H G δ = 0).
fn simulated_steady(ss: &StateSpace, g: f64) -> [f64; 2] {
    let (phi, psi) = zoh(&ss.a, 0.05);
    let b = [ss.b[0], ss.b[1] + ss.h2 * g];
    let gam = [
        psi[0][0] * b[0] + psi[0][1] * b[1],
        psi[1][0] * b[0] + psi[1][1] * b[1],
    ];
    let mut x = [0.0, 0.0];
    for _ in 0..20_000 {
        x = [
            phi[0][0] * x[0] + phi[0][1] * x[1] + gam[0],
            phi[1][0] * x[0] + phi[1][1] * x[1] + gam[1],
        ];
    }
    x
}

#[test]
fn feed_forward_alone_hits_the_targets() {
    let p = example::eight_axle();
    let c = Controller::new(&p).unwrap();
    let v = &p.vehicle;
    for kmh in [10.0, 20.0, 33.0, 50.0, 80.0, 100.0] {
        let u = kmh / 3.6;
        let ss = v.state_space(u).unwrap();
        assert!(ss.is_stable());
        // a = 1: the ideal sideslip gain l_k / L_1k (8).
        let ff1 = c.upper().feed_forward_with_weight(u, 1.0);
        let x = simulated_steady(&ss, ff1.g_ff);
        let target = v.ideal_sideslip_gain();
        assert!(
            (x[0] - target).abs() < 1e-9 * target.abs(),
            "{kmh}: {} vs {target}",
            x[0]
        );
        assert!((ss.sideslip_gain(ff1.g_ff) - target).abs() < 1e-9 * target.abs());
        // a = 0: the neutral-steer yaw gain u / L_1k (11).
        let ff0 = c.upper().feed_forward_with_weight(u, 0.0);
        let x = simulated_steady(&ss, ff0.g_ff);
        let target = v.neutral_yaw_gain(u);
        assert!(
            (x[1] - target).abs() < 1e-9 * target,
            "{kmh}: {} vs {target}",
            x[1]
        );
        // And the reported gains-table row uses the same formulas with the fuzzy G_ff.
        let row = c.gains_at(u).unwrap();
        let x = simulated_steady(&ss, row.feed_forward.g_ff);
        assert!((x[1] - row.yaw_gain_ff).abs() < 1e-9 * row.yaw_gain_ff.abs());
        assert!((x[0] - row.sideslip_gain_ff).abs() < 1e-9 * row.sideslip_gain_ff.abs().max(1e-3));
    }
}

#[test]
fn reference_model_settles_on_the_blended_gains() {
    let p = example::eight_axle();
    let mut c = Controller::new(&p).unwrap();
    let u = 60.0 / 3.6;
    let delta = 0.01;
    let mut m = cruise(&p, u);
    steer_all(&p, &mut m, delta);
    for _ in 0..3000 {
        c.step(&m);
    }
    let rep = c.last_step();
    let row = c.gains_at(u).unwrap();
    assert!((rep.beta_d_rad() / delta - row.sideslip_gain_ff).abs() < 1e-6);
    assert!((rep.r_d_rad_s() / delta - row.yaw_gain_ff).abs() < 1e-6);
    // M_ff = G_ff δ_f.
    assert!((rep.m_ff_nm() - row.feed_forward.g_ff * delta).abs() < 1e-6 * rep.m_ff_nm().abs());
}

#[test]
fn scheduled_gains_equal_direct_care_and_stabilise() {
    let p = example::eight_axle();
    let c = Controller::new(&p).unwrap();
    let up = c.upper();
    let (speeds, gains) = up.schedule();
    assert_eq!(speeds.len(), p.upper.schedule_points);
    for (u, k) in speeds.iter().zip(gains) {
        let direct = up.lqr_gain_direct(*u).unwrap();
        let sched = up.lqr_gain(*u);
        for i in 0..2 {
            assert!((sched[i] - direct[i]).abs() <= 1e-12 * direct[i].abs());
            assert_eq!(k[i], direct[i]);
        }
        let ss = p.vehicle.state_space(*u).unwrap();
        assert!(is_hurwitz(&closed_loop(&ss.a, &[0.0, ss.h2], &sched)));
    }
    // Between grid points the interpolated gain still stabilises.
    for i in 0..=400 {
        let u = 2.0 + 38.0 * i as f64 / 400.0;
        let ss = p.vehicle.state_space(u).unwrap();
        assert!(is_hurwitz(&closed_loop(
            &ss.a,
            &[0.0, ss.h2],
            &up.lqr_gain(u)
        )));
    }
}

#[test]
fn fuzzy_single_rule_values_through_the_controller() {
    let c = Controller::new(&example::eight_axle()).unwrap();
    assert!((c.fuzzy_weight(-1.0, 0.0) - 0.2).abs() < 1e-12);
    assert!((c.fuzzy_weight(0.0, 50.0) - 0.6).abs() < 1e-12);
    assert!((c.fuzzy_weight(1.0, 120.0) - 2.8 / 3.0).abs() < 1e-12);
}

#[test]
fn low_speed_fades_the_yaw_moment() {
    let p = example::eight_axle();
    let mut c = Controller::new(&p).unwrap();
    let mut m = cruise(&p, 0.0);
    steer_all(&p, &mut m, 0.3);
    m.yaw_rate_rad_s = 0.2;
    let t = c.step(&m);
    assert!(t.faults.is_empty() || !t.faults.is_safe_mode());
    assert_eq!(c.last_step().m_z_nm, 0.0);
    m.speed_mps = -3.0; // reversing: no yaw control
    c.step(&m);
    assert_eq!(c.last_step().m_z_nm, 0.0);
    m.speed_mps = 1.0;
    c.step(&m);
    assert!(c.last_step().upper.fade > 0.0 && c.last_step().upper.fade < 1.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// On random N-axle vehicles the LQR closes a stable loop at every scheduled speed and
    /// matches the direct CARE there.
    #[test]
    fn lqr_stable_on_random_vehicles(v in random_vehicle()) {
        let Some(p) = v.params(HUGE_MOTOR) else { return Ok(()); };
        let c = Controller::new(&p);
        prop_assert!(c.is_ok(), "{:?}", c.err());
        let c = c.unwrap();
        let (speeds, gains) = c.upper().schedule();
        for (u, k) in speeds.iter().zip(gains) {
            let ss = p.vehicle.state_space(*u).unwrap();
            prop_assert!(is_hurwitz(&closed_loop(&ss.a, &[0.0, ss.h2], k)));
            let d = c.upper().lqr_gain_direct(*u).unwrap();
            prop_assert!((d[0] - k[0]).abs() <= 1e-12 * d[0].abs() && (d[1] - k[1]).abs() <= 1e-12 * d[1].abs());
        }
    }
}

#[test]
fn g_ff1_guard_is_continuous_through_the_pole() {
    // An understeering car: G_ff1 has a pole where a12 = 0, u² = −Σ k_i x_i / m (SPEC §4);
    // here Σ k x = 120 000 − 180 000 N, so the pole is at √40 ≈ 6.3 m/s.
    let axle = |x_m, k, steer_ratio| LinearAxle {
        x_m,
        cornering_stiffness_n_per_rad: k,
        steer_ratio,
    };
    let lin = LinearVehicle::new(
        1500.0,
        2500.0,
        &[axle(1.2, 100_000.0, 1.0), axle(-1.5, 120_000.0, 0.0)],
        1,
    )
    .unwrap();
    let wheel = |x_m: f64, y_m: f64, axle: usize, static_load_n: f64| WheelParams {
        x_m,
        y_m,
        axle,
        rolling_radius_m: 0.3,
        static_load_n,
        motor: Some(HUGE_MOTOR),
    };
    let wheels = [
        wheel(1.2, 0.75, 0, 4100.0),
        wheel(1.2, -0.75, 0, 4100.0),
        wheel(-1.5, 0.75, 1, 3250.0),
        wheel(-1.5, -0.75, 1, 3250.0),
    ];
    let p = ControllerParams::new(lin, &wheels, 0.01).unwrap();
    let v = &p.vehicle;
    let (m, skx) = (
        v.mass_kg(),
        v.axles()
            .iter()
            .map(|a| a.cornering_stiffness_n_per_rad * a.x_m)
            .sum::<f64>(),
    );
    assert!(skx < 0.0, "the test vehicle must understeer");
    let pole = (-skx / m).sqrt();
    let c = Controller::new(&p).unwrap();
    let lim = p.upper.g_ff1_limit_nm_per_rad;
    let g = |u: f64| c.upper().feed_forward_with_weight(u, 1.0).g_ff1;
    let (mut prev, mut worst_jump) = (g(pole - 1.0), 0.0f64);
    let (mut pos, mut neg) = (false, false);
    for i in 1..=2000 {
        let u = pole - 1.0 + i as f64 * 1e-3;
        let x = g(u);
        assert!(x.abs() <= lim * (1.0 + 1e-12), "{u}: {x} beyond {lim}");
        worst_jump = worst_jump.max((x - prev).abs());
        pos |= x > 0.0;
        neg |= x < 0.0;
        prev = x;
    }
    assert!(pos && neg, "G_ff1 changes sign across the pole");
    // A clamp would jump by 2L at the pole; the guard moves by a small fraction of L per
    // millimetre per second of speed.
    assert!(
        worst_jump < 0.05 * lim,
        "largest step {worst_jump} against L = {lim}"
    );
    // Away from the pole the guard is exact.
    let u = 2.0 * pole;
    let exact = v.g_ff1(u).unwrap();
    if exact.abs() <= lim {
        assert_eq!(g(u), exact);
    }
}
