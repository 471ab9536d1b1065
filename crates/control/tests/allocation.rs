//! Lower-level allocation tests (SPEC §5, issue 4).
mod common;

use common::*;
use multiaxle_control::example::{self, EIGHT_AXLE_MOTOR};
use multiaxle_control::lower::{self, lever_arm};
use multiaxle_control::{Controller, Faults};
use proptest::prelude::*;

fn lambdas(p: &multiaxle_control::ControllerParams, angles: &[f64]) -> Vec<f64> {
    p.wheels()
        .iter()
        .zip(angles)
        .map(|(w, d)| lever_arm(w.x_m, w.y_m, d.sin(), d.cos()))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Σ λ_j ΔF_a,j = M_z (23) on random vehicles, steering angles and loads.
    #[test]
    fn distribution_delivers_the_yaw_moment(
        v in random_vehicle(),
        angles in prop::collection::vec(-0.7f64..0.7, 32),
        loads in prop::collection::vec(0.2f64..2.0, 32),
        mz in -5e5f64..5e5,
    ) {
        let Some(p) = v.params(HUGE_MOTOR) else { return Ok(()); };
        let n = p.wheel_count;
        let lam = lambdas(&p, &angles[..n]);
        let fz: Vec<f64> = p.wheels().iter().zip(&loads).map(|(w, s)| w.static_load_n * s).collect();
        let mut dfa = vec![0.0; n];
        lower::rule_based_distribution(mz, &lam, &fz, &mut dfa);
        let got: f64 = lam.iter().zip(&dfa).map(|(l, f)| l * f).sum();
        prop_assert!((got - mz).abs() <= 1e-9 * mz.abs().max(1.0), "{got} vs {mz}");
        // Signs help M_z.
        for (l, f) in lam.iter().zip(&dfa) {
            prop_assert!(l * f * mz >= 0.0);
        }
    }

    /// The safety reduction adds no yaw moment and removes exactly ΔF_b.
    #[test]
    fn safety_reduction_is_yaw_free(
        v in random_vehicle(),
        angles in prop::collection::vec(-0.7f64..0.7, 32),
        loads in prop::collection::vec(0.0f64..2.0, 32),
        dfb in 0.0f64..1e5,
    ) {
        let Some(p) = v.params(HUGE_MOTOR) else { return Ok(()); };
        let n = p.wheel_count;
        let lam = lambdas(&p, &angles[..n]);
        let fz: Vec<f64> = p.wheels().iter().zip(&loads).map(|(w, s)| w.static_load_n * s).collect();
        let mut out = vec![0.0; n];
        let applied = lower::safety_reduction(dfb, &lam, &fz, &mut out);
        let total: f64 = out.iter().sum();
        let yaw: f64 = lam.iter().zip(&out).map(|(l, f)| l * f).sum();
        let lmax = lam.iter().fold(0.0f64, |a, l| a.max(l.abs()));
        if applied != 0.0 {
            prop_assert_eq!(applied, dfb);
            prop_assert!((total - dfb).abs() <= 1e-9 * dfb.max(1.0));
            prop_assert!(yaw.abs() <= 1e-9 * dfb.max(1.0) * lmax.max(1.0), "yaw {yaw}");
            prop_assert!(out.iter().all(|f| *f >= 0.0));
        } else {
            prop_assert!(out.iter().all(|f| *f == 0.0));
        }
    }

    /// Through the whole controller, with nothing saturating, the wheels carry M_z exactly.
    #[test]
    fn controller_allocation_matches_m_z(
        v in random_vehicle(),
        u in 3.0f64..35.0,
        delta in -0.3f64..0.3,
        beta in -0.05f64..0.05,
        r in -0.4f64..0.4,
        demand in -2e4f64..2e4,
    ) {
        let Some(mut p) = v.params(HUGE_MOTOR) else { return Ok(()); };
        p.slip.enabled = false;
        let Ok(mut c) = Controller::new(&p) else { return Ok(()); };
        let m = driving(&p, u, delta, beta, r, demand);
        for _ in 0..3 {
            let t = c.step(&m);
            prop_assert!(!t.faults.contains(Faults::SATURATED));
        }
        let rep = c.last_step();
        let mz: f64 = rep.wheels().iter().map(|w| w.lever_arm_m * w.delta_f_a_n).sum();
        prop_assert!((mz - rep.m_z_nm).abs() <= 1e-9 * rep.m_z_nm.abs().max(1.0));
        // ΔF_b removes no yaw moment and sums to the reported total.
        let yb: f64 = rep.wheels().iter().map(|w| w.lever_arm_m * w.delta_f_b_n).sum();
        let sb: f64 = rep.wheels().iter().map(|w| w.delta_f_b_n).sum();
        prop_assert!(yb.abs() <= 1e-9 * rep.delta_f_b_n.max(1.0) * 10.0);
        prop_assert!((sb - rep.delta_f_b_n).abs() <= 1e-9 * rep.delta_f_b_n.max(1.0));
        // Torque = (F_x0 + ΔF_a − ΔF_b) r without limits or slip cuts.
        for (w, wp) in rep.wheels().iter().zip(p.wheels()) {
            let f = w.f_x0_n + w.delta_f_a_n - w.delta_f_b_n;
            prop_assert!((w.torque_nm - f * wp.rolling_radius_m).abs() <= 1e-9 * f.abs().max(1.0));
        }
    }

    /// No wheel ever exceeds its motor envelope, whatever the demand and state.
    #[test]
    fn torques_stay_within_the_envelope(
        u in 0.0f64..40.0,
        delta in -0.6f64..0.6,
        beta in -0.3f64..0.3,
        r in -1.0f64..1.0,
        demand in -1e6f64..1e6,
        spins in prop::collection::vec(-100.0f64..150.0, 16),
        mus in prop::collection::vec(0.05f64..1.2, 16),
    ) {
        let p = example::eight_axle();
        let mut c = Controller::new(&p).unwrap();
        let mut m = driving(&p, u, delta, beta, r, demand);
        for (j, w) in m.wheels.iter_mut().take(16).enumerate() {
            w.spin_rad_s = spins[j];
            w.road_mu = mus[j];
        }
        for _ in 0..5 {
            let t = c.step(&m);
            for (j, tq) in t.as_slice().iter().enumerate() {
                let lim = EIGHT_AXLE_MOTOR.wheel_torque_limit_nm(spins[j]);
                prop_assert!(tq.abs() <= lim * (1.0 + 1e-12), "wheel {j}: {tq} > {lim}");
            }
        }
    }
}

/// An inner front wheel steered 30° has a lever arm of the other sign (SPEC §5): it is grouped
/// by the sign of λ, i.e. handled as an outer wheel.
#[test]
fn inner_front_wheel_at_thirty_degrees() {
    let p = example::eight_axle();
    let mut c = Controller::new(&p).unwrap();
    let mut m = cruise(&p, 20.0 / 3.6);
    let d = 30f64.to_radians();
    steer_all(&p, &mut m, d);
    m.drive_force_demand_n = 1e4;
    // An oversteering state so that M_z is clearly non-zero.
    m.yaw_rate_rad_s = 0.6;
    c.step(&m);
    c.step(&m);
    let rep = *c.last_step();
    assert!(rep.m_z_nm.abs() > 1.0);
    let w = rep.wheels();
    // Wheel 0 is the left (inner, y > 0) wheel of axle 1.
    let lam_inner = w[0].lever_arm_m;
    let expected = p.wheels[0].x_m * d.sin() - p.wheels[0].y_m * d.cos();
    assert!((lam_inner - expected).abs() < 1e-12);
    assert!(lam_inner > 0.0, "x tan δ > y: the arm changed sign");
    // It pushes the same way as the outer (right) wheels, whose λ is also > 0.
    assert!(w[1].lever_arm_m > 0.0);
    let s = rep.m_z_nm.signum();
    assert_eq!(w[0].delta_f_a_n.signum(), s);
    assert_eq!(w[1].delta_f_a_n.signum(), s);
    // An inner wheel of a fixed axle keeps the negative arm and the opposite sign.
    assert!(w[10].lever_arm_m < 0.0);
    assert_eq!(w[10].delta_f_a_n.signum(), -s);
    // Rear-steered axle 8 turns right: its left wheel's arm x sin δ − y cos δ stays < 0.
    let d8 = p.vehicle.axles()[7].steer_ratio * d;
    assert!(d8 < 0.0);
    assert!(
        (w[14].lever_arm_m - (p.wheels[14].x_m * d8.sin() - p.wheels[14].y_m * d8.cos())).abs()
            < 1e-12
    );
    // Reduction groups: the inner front wheel shares the λ ≥ 0 group's sign (≥ 0 reductions).
    let yb: f64 = w.iter().map(|x| x.lever_arm_m * x.delta_f_b_n).sum();
    assert!(yb.abs() <= 1e-9 * rep.delta_f_b_n.max(1.0));
}

#[test]
fn initial_distribution_modes() {
    let mut out = [0.0; 3];
    lower::initial_distribution(
        lower::InitialDistribution::Equal,
        300.0,
        &[1.0, 2.0, 3.0],
        &mut out,
    );
    assert_eq!(out, [100.0, 100.0, 100.0]);
    lower::initial_distribution(
        lower::InitialDistribution::ByLoad,
        600.0,
        &[1.0, 2.0, 3.0],
        &mut out,
    );
    assert_eq!(out, [100.0, 200.0, 300.0]);
}
