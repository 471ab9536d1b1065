//! What the fast step must keep: bit-identical reruns with every nonlinear tire model (SPEC
//! §6.7), and a per-wheel record that is consistent with itself.

use multiaxle_plant::{examples, Plant, PlantInputs, PlantParams};

fn with_tire(name: &str) -> PlantParams {
    let mut p = examples::paper_8x8();
    let t = multiaxle_tire::builtin(name).unwrap();
    p.axles.iter_mut().for_each(|a| a.tire = t.clone());
    p
}

fn run(p: PlantParams) -> Vec<String> {
    let mut plant = Plant::new(p).unwrap();
    plant.set_forward_speed(60.0 / 3.6);
    let n = plant.wheel_count();
    let mut input = PlantInputs::zeros(n);
    let mut log = Vec::new();
    for k in 0..((3.0 / plant.step_s()).round() as usize) {
        let t = k as f64 * plant.step_s();
        input.steer_rad = if t > 0.5 { 0.05 } else { 0.0 };
        for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
            *tq = 1500.0 * (1.0 + 0.5 * (j as f64 + 3.0 * t).sin());
        }
        let out = plant.step(&input).unwrap();
        if k % 7 == 0 {
            log.push(format!("{out:?}"));
        }
    }
    log.push(format!("{:?}", plant.state()));
    log
}

#[test]
fn reruns_are_bit_identical_with_ua_and_mf_tires() {
    for name in ["heavy-ua", "heavy-mf52"] {
        let a = run(with_tire(name));
        let b = run(with_tire(name));
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
            assert!(x == y, "{name}: record {k} differs");
        }
    }
}

#[test]
fn wheel_record_is_consistent() {
    let mut plant = Plant::new(with_tire("heavy-ua")).unwrap();
    plant.set_forward_speed(60.0 / 3.6);
    let mut input = PlantInputs::zeros(plant.wheel_count());
    input.steer_rad = 0.05;
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = 1500.0);
    for _ in 0..((1.5 / plant.step_s()).round() as usize) {
        plant.step(&input).unwrap();
    }
    let out = plant.step(&input).unwrap().clone();
    assert_eq!(out.time_s, plant.time_s());
    let tan_alpha: Vec<f64> = plant.state().wheels.iter().map(|w| w.tan_alpha).collect();
    let kappa: Vec<f64> = plant.state().wheels.iter().map(|w| w.kappa).collect();
    let omega: Vec<f64> = plant.state().wheels.iter().map(|w| w.omega_radps).collect();
    for (j, w) in out.wheels.iter().enumerate() {
        // The record holds the state the step ended at.
        // The plant's atan (a series for small slips) agrees with the library to a few ulp.
        let a = tan_alpha[j].atan();
        assert!(
            (w.alpha_rad - a).abs() <= 8.0 * f64::EPSILON * a.abs(),
            "{} vs {a}",
            w.alpha_rad
        );
        assert_eq!(w.kappa, kappa[j]);
        assert_eq!(w.omega_radps, omega[j]);
        assert!(w.fz_n > 0.0 && w.fx_n.is_finite() && w.fy_n.is_finite());
        // Contact point on the road below the centre; the rolling radius is the centre
        // height projected on the wheel plane (a little less when the body rolls).
        assert!(w.contact_m[2].abs() < 1e-12);
        let zc = w.centre_m[2] - w.contact_m[2];
        assert!(w.radius_m <= zc + 1e-12 && w.radius_m > 0.99 * zc);
        // Reducer loss is what the shaft power exceeds the wheel power by, and ≥ 0.
        let pw = w.torque_nm * w.omega_radps;
        assert!((w.motor_shaft_power_w - pw - w.reducer_loss_w).abs() < 1e-9 * pw.abs().max(1.0));
        assert!(w.reducer_loss_w >= 0.0);
        // The axle direction is a unit vector.
        let a = w.axle_direction;
        assert!(((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() - 1.0).abs() < 1e-12);
    }
}
