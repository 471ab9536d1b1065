//! SPEC §6 check 6: halving the step changes a lane-change trajectory by < 0.1 % of the
//! lateral offset, at the default step. And the default scheme and step are no less accurate
//! than the first-order scheme at 1 ms, both measured against a fine-step reference.
mod common;

use multiaxle_plant::{IntegrationScheme, Plant, PlantInputs, PlantParams};

/// A double lane change by open-loop steering: one full sine period to the left lane, 1 s
/// straight, one period back. Equal torque holds the speed (the PI uses the plant's own u).
fn trajectory(mut p: PlantParams, step: f64, amp: f64, period: f64) -> Vec<(f64, f64)> {
    p.integration.step_s = step;
    let mut plant = Plant::new(p).unwrap();
    let u = 80.0 / 3.6;
    plant.set_forward_speed(u);
    let mut hold = common::SpeedHold::new(&plant, u);
    let steer = move |t: f64| {
        let w = 2.0 * std::f64::consts::PI / period;
        if (1.0..1.0 + period).contains(&t) {
            amp * (w * (t - 1.0)).sin()
        } else if (2.0 + period..2.0 + 2.0 * period).contains(&t) {
            -amp * (w * (t - 2.0 - period)).sin()
        } else {
            0.0
        }
    };
    let total = 3.0 + 2.0 * period;
    let n = (total / step).round() as usize;
    // Compared every 10 ms, an instant of every step tried here.
    let every = (1e-2 / step).round() as usize;
    let mut out = Vec::new();
    let mut input = PlantInputs::zeros(plant.wheel_count());
    for k in 0..n {
        let t = plant.time_s();
        let tq = hold.torque(plant.outputs().body.u_mps, step);
        input.wheel_torque_nm.iter_mut().for_each(|x| *x = tq);
        // Steering held over 10 ms (the driver's rate) so that every run sees the same input.
        input.steer_rad = steer((t * 1e2 + 1e-9).floor() * 1e-2);
        plant.step(&input).unwrap();
        if (k + 1) % every == 0 {
            let s = plant.state();
            out.push((s.position_m[0], s.position_m[1]));
        }
    }
    out
}

/// Largest distance between two trajectories sampled at the same instants \[m\].
fn max_distance(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b.iter())
        .map(|(p, q)| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt())
        .fold(0.0, f64::max)
}

fn check(name: &str, p: PlantParams, amp: f64, period: f64) {
    let h = p.integration.step_s;
    let a = trajectory(p.clone(), h, amp, period);
    let b = trajectory(p.clone(), 0.5 * h, amp, period);
    let offset = a.iter().map(|q| q.1.abs()).fold(0.0, f64::max);
    let dy = a
        .iter()
        .zip(b.iter())
        .map(|(p, q)| (p.1 - q.1).abs())
        .fold(0.0, f64::max);
    let dxy = max_distance(&a, &b);
    println!(
        "{name}: step {:.1} ms, lateral offset {offset:.3} m, max |Δy| {dy:.3e} m = {:.4} %, max |Δ(x,y)| {dxy:.3e} m = {:.4} %",
        h * 1e3,
        100.0 * dy / offset,
        100.0 * dxy / offset
    );
    assert!(offset > 2.5);
    assert!(dxy < 1e-3 * offset);

    // Against a reference at 1/16 of the default step: the default must be at least as
    // accurate as the first-order scheme at 1 ms.
    let reference = trajectory(p.clone(), h / 16.0, amp, period);
    let err_default = max_distance(&a, &reference);
    let mut euler = p;
    euler.integration.scheme = IntegrationScheme::SemiImplicitEuler;
    let err_euler_1ms = max_distance(&trajectory(euler, 1e-3, amp, period), &reference);
    println!(
        "{name}: error against the reference: default {:.4} %, first-order scheme at 1 ms {:.4} %",
        100.0 * err_default / offset,
        100.0 * err_euler_1ms / offset
    );
    assert!(err_default < err_euler_1ms);
}

#[test]
fn halving_the_step_8x8() {
    check(
        "paper_8x8",
        multiaxle_plant::examples::paper_8x8(),
        0.03,
        3.0,
    );
}

#[test]
fn halving_the_step_car() {
    check(
        "car_2axle",
        multiaxle_plant::examples::car_2axle(),
        0.02,
        2.5,
    );
}

#[test]
fn halving_the_step_builtin_8x8() {
    // The default vehicle file as shipped: UA tires, steering-actuator lag.
    let v = multiaxle_vehicle::Vehicle::builtin("paper-8x8").unwrap();
    check("paper-8x8 (file)", PlantParams::from_vehicle(&v), 0.03, 3.0);
}

/// The default scheme is second order: with smooth inputs (held over the driver's 10 ms),
/// halving the step divides the error against a fine reference by about four, not two. Two
/// cases of the default vehicle: a pulse of drive torque and steering, and braking on the
/// motors' power limit (the envelope moves with the spin rate).
#[test]
fn the_default_scheme_is_second_order() {
    let p = PlantParams::from_vehicle(&multiaxle_vehicle::Vehicle::builtin("paper-8x8").unwrap());
    // Wheel torque and steering at time t (t on the 10 ms grid).
    type Inputs = fn(f64) -> (f64, f64);
    let pulse: Inputs = |t| {
        let w = if t < 1.0 {
            0.5 * (1.0 - (2.0 * std::f64::consts::PI * t).cos())
        } else {
            0.0
        };
        (3000.0 * w, 0.05 * w)
    };
    let braking: Inputs = |t| (-6000.0 * (t / 0.2).min(1.0), 0.0);
    for (case, inputs, speed) in [("pulse", pulse, 10.0), ("braking", braking, 20.0)] {
        let run = |step: f64| {
            let mut p = p.clone();
            p.integration.step_s = step;
            let mut plant = Plant::new(p).unwrap();
            plant.set_forward_speed(speed);
            let mut input = PlantInputs::zeros(plant.wheel_count());
            let every = (1e-2 / step).round() as usize;
            let mut out = Vec::new();
            for k in 0..(3.0 / step).round() as usize {
                let (torque, steer) = inputs(((k / every) as f64) * 1e-2);
                input.wheel_torque_nm.iter_mut().for_each(|x| *x = torque);
                input.steer_rad = steer;
                plant.step(&input).unwrap();
                if (k + 1) % every == 0 {
                    let s = plant.state();
                    out.push([
                        s.velocity_mps[0],
                        s.velocity_mps[1],
                        s.yaw_rad,
                        s.roll_rad,
                        s.pitch_rad,
                    ]);
                }
            }
            out
        };
        let h = p.integration.step_s;
        let reference = run(h / 16.0);
        let error = |r: &[[f64; 5]], i: usize| {
            r.iter()
                .zip(&reference)
                .map(|(a, b)| (a[i] - b[i]).abs())
                .fold(0.0, f64::max)
        };
        let (coarse, fine) = (run(h), run(0.5 * h));
        for (i, name) in ["V_x", "V_y", "yaw", "roll", "pitch"].iter().enumerate() {
            let (ec, ef) = (error(&coarse, i), error(&fine, i));
            if ec < 1e-12 {
                // Nothing to converge (no lateral motion when braking straight).
                continue;
            }
            let ratio = ec / ef;
            println!(
                "{case}, {name}: error {ec:.3e} at {} ms, {ef:.3e} at {} ms, ratio {ratio:.2}",
                h * 1e3,
                0.5 * h * 1e3
            );
            assert!(ratio > 3.0, "{case}, {name}: ratio {ratio}");
        }
    }
}
