//! SPEC §6 check 8: standstill to 120 km/h and back without blowing up; a non-finite state
//! stops the run with an error naming time and state.
mod common;

use multiaxle_plant::{Plant, PlantError, PlantInputs};

#[test]
fn standstill_to_120_kmh_and_back() {
    for (name, p) in common::vehicles() {
        let mut plant = Plant::new(p).unwrap();
        let n = plant.wheel_count();
        let mut input = PlantInputs::zeros(n);
        let target = 120.0 / 3.6;
        let mut t_reach = None;
        let mut t_stop = f64::INFINITY;
        let mut phase = 0;
        let mut max_u: f64 = 0.0;
        for _ in 0..((150.0 / plant.step_s()).round() as usize) {
            let o = plant.outputs();
            let u = o.body.u_mps;
            max_u = max_u.max(u);
            if phase == 0 && u >= target {
                phase = 1;
                t_reach = Some(plant.time_s());
            }
            if phase == 1 && u < 0.3 {
                phase = 2;
                t_stop = plant.time_s();
            }
            for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
                let (lo, hi) = o.wheels[j].torque_limits_nm;
                *tq = match phase {
                    0 => hi,
                    // Regenerative braking at about 0.3 g.
                    1 => lo.max(-0.3 * o.wheels[j].fz_n * o.wheels[j].radius_m),
                    _ => 0.0,
                };
            }
            // A little steering on the way to exercise the lateral states.
            input.steer_rad = if phase == 0 {
                0.01 * (0.5 * plant.time_s()).sin()
            } else {
                0.0
            };
            plant.step(&input).unwrap_or_else(|e| panic!("{name}: {e}"));
            if plant.time_s() > t_stop + 5.0 {
                break;
            }
        }
        let o = plant.outputs();
        println!(
            "{name}: reached 120 km/h at t = {:?} s (max {:.1} km/h), stopped; final u = {:.3} m/s at t = {:.1} s",
            t_reach,
            max_u * 3.6,
            o.body.u_mps,
            plant.time_s()
        );
        assert!(t_reach.is_some(), "{name} did not reach 120 km/h");
        assert_eq!(phase, 2, "{name} did not stop");
        assert!(o.body.u_mps.abs() < 0.3);
    }
}

#[test]
fn non_finite_input_is_reported_with_time_and_state() {
    for (name, p) in common::vehicles() {
        let mut plant = Plant::new(p).unwrap();
        plant.set_forward_speed(10.0);
        let mut input = PlantInputs::zeros(plant.wheel_count());
        let steps = (0.1 / plant.step_s()).round() as usize;
        for _ in 0..steps {
            plant.step(&input).unwrap();
        }
        let t_bad = (steps + 1) as f64 * plant.step_s();
        input.wheel_torque_nm[3] = f64::NAN;
        let err = plant.step(&input).unwrap_err();
        println!("{name}: {err}");
        match &err {
            PlantError::NonFinite { time_s, state } => {
                assert!((time_s - t_bad).abs() < 1e-9);
                assert_eq!(state, "wheel[3].torque_nm");
            }
            e => panic!("{name}: wrong error {e:?}"),
        }
        // The run stays stopped.
        input.wheel_torque_nm[3] = 0.0;
        assert_eq!(plant.step(&input).unwrap_err(), err);

        let mut plant = Plant::new(common::vehicles().remove(0).1).unwrap();
        let mut input = PlantInputs::zeros(plant.wheel_count());
        input.steer_rad = f64::INFINITY;
        match plant.step(&input).unwrap_err() {
            PlantError::NonFinite { state, .. } => assert_eq!(state, "steer_rad"),
            e => panic!("wrong error {e:?}"),
        }
        // Wrong input length is an error, not a panic.
        let bad = PlantInputs::zeros(3);
        let mut plant = Plant::new(common::vehicles().remove(1).1).unwrap();
        assert!(matches!(
            plant.step(&bad),
            Err(PlantError::InputLength {
                expected: 4,
                got: 3
            })
        ));
    }
}

#[test]
fn invalid_parameters_are_named() {
    let mut p = multiaxle_plant::examples::paper_8x8();
    p.axles[2].spring_rate_n_per_m = -1.0;
    let e = Plant::new(p).unwrap_err();
    assert!(
        e.to_string().contains("axles[2].spring_rate_n_per_m"),
        "{e}"
    );
    let mut p = multiaxle_plant::examples::paper_8x8();
    p.steering.reference_axle_index = 0;
    assert!(Plant::new(p).unwrap_err().to_string().contains("reference"));
}

#[test]
fn failed_motor_gives_no_torque() {
    let mut plant = Plant::new(multiaxle_plant::examples::car_2axle()).unwrap();
    plant.set_motor_failed(2, true);
    let mut input = PlantInputs::zeros(4);
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = 300.0);
    for _ in 0..((0.2 / plant.step_s()).round() as usize) {
        plant.step(&input).unwrap();
    }
    let w = &plant.outputs().wheels;
    assert_eq!(w[2].torque_nm, 0.0);
    assert!(w[3].torque_nm > 290.0);
    // Asymmetric drive yaws the car to the left? Right rear (index 3) drives, left rear
    // does not: the yaw moment −y ΔF is positive (left) for the right wheel at y < 0.
    for _ in 0..((1.0 / plant.step_s()).round() as usize) {
        plant.step(&input).unwrap();
    }
    assert!(plant.outputs().body.r_radps > 0.0);
}

/// A motor that fails while driving delivers no torque from the next step on, and a new road
/// is seen at once: both take effect in the outputs immediately, since the outputs and the
/// next step come from the same evaluation.
#[test]
fn motor_failure_and_road_changes_act_from_the_next_step() {
    let mut plant = Plant::new(multiaxle_plant::examples::car_2axle()).unwrap();
    plant.set_forward_speed(15.0);
    let mut input = PlantInputs::zeros(4);
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = 300.0);
    for _ in 0..((0.2 / plant.step_s()).round() as usize) {
        plant.step(&input).unwrap();
    }
    assert!(plant.outputs().wheels[2].torque_nm > 290.0);
    plant.set_motor_failed(2, true);
    assert_eq!(plant.outputs().wheels[2].torque_limits_nm, (0.0, 0.0));
    let o = plant.step(&input).unwrap();
    assert_eq!(o.wheels[2].torque_nm, 0.0);
    assert!(o.wheels[3].torque_nm > 290.0);

    plant.set_road(multiaxle_world::Road::Uniform { mu: 0.3 });
    assert!(plant.outputs().wheels.iter().all(|w| w.mu == 0.3));
    plant.step(&input).unwrap();
    assert!(plant.outputs().wheels.iter().all(|w| w.mu == 0.3));
}
