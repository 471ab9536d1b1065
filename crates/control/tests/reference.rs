//! The friction-limited reference (production-ESC style targets): it never asks for more yaw
//! rate than margin·μ·g/u nor more sideslip than tan⁻¹(0.02 μ g), it mirrors under δ → −δ,
//! and where the bound is slack it is the paper's reference exactly.
mod common;

use common::*;
use multiaxle_control::example;
use multiaxle_control::upper::GRAVITY_MPS2;
use multiaxle_control::{Controller, ControllerParams, Measurements, ReferenceModel};
use proptest::prelude::*;

fn state(p: &ControllerParams, u: f64, delta: f64, beta: f64, r: f64, mu: f64) -> Measurements {
    let mut m = driving(p, u, delta, beta, r, 5e3);
    for w in m.wheels.iter_mut() {
        w.road_mu = mu;
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn the_target_honours_the_friction_bound_and_mirrors(
        margin in 0.3f64..1.2,
        mu in 0.1f64..1.2,
        steps in prop::collection::vec((1.0f64..35.0, -0.5f64..0.5, -0.1f64..0.1, -0.6f64..0.6), 1..40),
    ) {
        let mut p = example::eight_axle();
        p.reference = ReferenceModel::FrictionLimited { margin };
        let mut a = Controller::new(&p).unwrap();
        let mut b = Controller::new(&p).unwrap();
        let u_min = p.upper.min_speed_mps;
        for &(u, delta, beta, r) in &steps {
            let m = state(&p, u, delta, beta, r, mu);
            a.step(&m);
            b.step(&mirrored(&m));
            let (ua, ub) = (a.last_step().upper, b.last_step().upper);
            let r_max = margin * mu * GRAVITY_MPS2 / u.max(u_min);
            let b_max = (0.02 * mu * GRAVITY_MPS2).atan();
            prop_assert!(ua.r_d_rad_s.abs() <= r_max * (1.0 + 1e-12), "{} > {r_max}", ua.r_d_rad_s);
            prop_assert!(ua.beta_d_rad.abs() <= b_max * (1.0 + 1e-12), "{} > {b_max}", ua.beta_d_rad);
            // The model state itself is the paper's, and it mirrors exactly.
            prop_assert_eq!(ua.r_model_rad_s, -ub.r_model_rad_s);
            prop_assert_eq!(ua.beta_model_rad, -ub.beta_model_rad);
            // μ is averaged over the wheels in another order in the mirror image: equal up to
            // its last bits.
            let tol = 1e-12 * (ua.r_d_rad_s.abs() + ua.beta_d_rad.abs() + 1e-300);
            prop_assert!((ua.r_d_rad_s + ub.r_d_rad_s).abs() <= tol);
            prop_assert!((ua.beta_d_rad + ub.beta_d_rad).abs() <= tol);
        }
    }
}

#[test]
fn a_slack_bound_is_the_papers_reference_bit_for_bit() {
    let paper = example::eight_axle();
    let mut limited = paper;
    limited.reference = ReferenceModel::friction_limited();
    let mut a = Controller::new(&paper).unwrap();
    let mut b = Controller::new(&limited).unwrap();
    for k in 0..300 {
        let t = k as f64 * 0.01;
        // Gentle steering at 60 km/h on a dry road: r_d ≪ 0.85 μ g / u.
        let m = state(&paper, 60.0 / 3.6, 0.01 * (2.0 * t).sin(), 0.0, 0.02, 1.0);
        let (ta, tb) = (a.step(&m), b.step(&m));
        let (ua, ub) = (a.last_step().upper, b.last_step().upper);
        assert!(ub.r_d_rad_s.abs() < 0.5 * 0.85 * GRAVITY_MPS2 / (60.0 / 3.6));
        assert_eq!(ua.r_d_rad_s.to_bits(), ub.r_d_rad_s.to_bits());
        assert_eq!(ua.beta_d_rad.to_bits(), ub.beta_d_rad.to_bits());
        assert_eq!(ta.torque_nm, tb.torque_nm);
    }
}

#[test]
fn a_hard_turn_on_ice_is_bounded_where_the_paper_is_not() {
    // The paper's 60 km/h step steer at 10°, on an icy road (μ = 0.2): the linear model asks
    // for more yaw rate than the road gives.
    let paper = example::eight_axle();
    let mut limited = paper;
    limited.reference = ReferenceModel::friction_limited();
    let mut a = Controller::new(&paper).unwrap();
    let mut b = Controller::new(&limited).unwrap();
    let (u, mu) = (60.0 / 3.6, 0.2);
    let m0 = state(&paper, u, 0.0, 0.0, 0.0, mu);
    a.step(&m0);
    b.step(&m0);
    let m = state(&paper, u, 10f64.to_radians(), 0.0, 0.0, mu);
    for _ in 0..300 {
        a.step(&m);
        b.step(&m);
    }
    let bound = 0.85 * mu * GRAVITY_MPS2 / u;
    let (ua, ub) = (a.last_step().upper, b.last_step().upper);
    assert!(
        ua.r_d_rad_s > 1.2 * bound,
        "paper: {} vs {bound}",
        ua.r_d_rad_s
    );
    assert!(
        (ub.r_d_rad_s - bound).abs() < 1e-12 * bound,
        "{} vs {bound}",
        ub.r_d_rad_s
    );
    // The sideslip target shrinks with the yaw rate, towards zero.
    assert!(ub.beta_d_rad.abs() < ua.beta_d_rad.abs());
    assert!((ub.mu - mu).abs() < 1e-15);
}

#[test]
fn an_invalid_margin_is_refused() {
    let mut p = example::eight_axle();
    for margin in [0.0, -1.0, 2.5, f64::NAN, f64::INFINITY] {
        p.reference = ReferenceModel::FrictionLimited { margin };
        assert_eq!(
            Controller::new(&p).err(),
            Some(multiaxle_control::ConfigError::Reference)
        );
    }
}
