//! Motor faults acted on by the plant: a failed motor delivers no torque whatever is
//! commanded, a stuck one holds the torque it had, a derated one stays inside its scaled
//! envelope; repairing restores the healthy plant exactly.

use multiaxle_plant::motor::wheel_torque_limits_nm;
use multiaxle_plant::{MotorCondition, MotorFault, Plant, PlantError, PlantInputs};

fn plant_at(speed_mps: f64) -> Plant {
    let mut p = Plant::new(multiaxle_plant::examples::car_2axle()).unwrap();
    p.set_forward_speed(speed_mps);
    p
}

/// A command sequence that sweeps both signs and exceeds the envelope (±1920 N·m at the
/// wheel for the car's motor) on every wheel.
fn command(k: usize, j: usize) -> f64 {
    3000.0 * ((0.37 * k as f64) + j as f64).sin()
}

fn run(plant: &mut Plant, steps: usize, mut check: impl FnMut(&Plant, &PlantInputs)) {
    let n = plant.wheel_count();
    let mut input = PlantInputs::zeros(n);
    for k in 0..steps {
        for (j, t) in input.wheel_torque_nm.iter_mut().enumerate() {
            *t = command(k, j);
        }
        plant.step(&input).unwrap();
        check(plant, &input);
    }
}

#[test]
fn a_failed_motor_delivers_no_torque_whatever_is_commanded() {
    let mut plant = plant_at(15.0);
    run(&mut plant, 50, |_, _| {});
    let before = plant.state().wheels[2].torque_nm;
    assert!(
        before.abs() > 10.0,
        "the wheel carried torque before: {before}"
    );
    let c = plant.set_motor_fault(2, Some(MotorFault::Failed)).unwrap();
    assert_eq!(c, MotorCondition::Failed);
    run(&mut plant, 200, |p, input| {
        let w = &p.outputs().wheels[2];
        assert!(input.wheel_torque_nm[2].abs() > 0.0);
        assert_eq!(w.torque_nm, 0.0);
        assert_eq!(w.torque_limits_nm, (0.0, 0.0));
        assert_eq!(p.state().wheels[2].torque_nm, 0.0);
    });
    // The healthy wheels still follow their commands.
    assert!(plant.outputs().wheels[3].torque_nm.abs() > 10.0);
}

#[test]
fn a_stuck_motor_holds_its_torque() {
    let mut plant = plant_at(15.0);
    run(&mut plant, 37, |_, _| {});
    let frozen = plant.state().wheels[0].torque_nm;
    assert!(frozen.abs() > 10.0);
    let c = plant.set_motor_fault(0, Some(MotorFault::Stuck)).unwrap();
    assert_eq!(c, MotorCondition::Stuck { torque_nm: frozen });
    run(&mut plant, 200, |p, _| {
        // 15 m/s is below the car motor's base speed: the envelope does not bind.
        assert_eq!(p.outputs().wheels[0].torque_nm, frozen);
    });
}

#[test]
fn a_derated_motor_stays_in_its_scaled_envelope() {
    let params = multiaxle_plant::examples::car_2axle();
    let motor = params.axles[1].motors[1];
    let mut plant = plant_at(25.0);
    plant
        .set_motor_fault(3, Some(MotorFault::Derated { fraction: 0.3 }))
        .unwrap();
    let mut reached = 0.0f64;
    run(&mut plant, 300, |p, _| {
        let w = &p.outputs().wheels[3];
        // The envelope recomputed here from the motor data at the wheel's speed.
        let (lo, hi) = wheel_torque_limits_nm(&motor, w.omega_radps);
        assert!(
            w.torque_nm <= 0.3 * hi * (1.0 + 1e-12) + 1e-9,
            "{}",
            w.torque_nm
        );
        assert!(
            w.torque_nm >= 0.3 * lo * (1.0 + 1e-12) - 1e-9,
            "{}",
            w.torque_nm
        );
        reached = reached.max(w.torque_nm.abs() / (0.3 * hi));
    });
    assert!(reached > 0.99, "the scaled limit is reached: {reached}");
}

#[test]
fn repairing_before_a_run_leaves_the_plant_bit_identical() {
    let mut a = plant_at(20.0);
    let mut b = plant_at(20.0);
    b.set_motor_fault(1, Some(MotorFault::Failed)).unwrap();
    b.set_motor_fault(1, None).unwrap();
    assert_eq!(b.motor_condition(1), Some(MotorCondition::Healthy));
    let mut log_a = Vec::new();
    run(&mut a, 300, |p, _| log_a.push(format!("{:?}", p.outputs())));
    let mut log_b = Vec::new();
    run(&mut b, 300, |p, _| log_b.push(format!("{:?}", p.outputs())));
    assert_eq!(log_a, log_b);
}

#[test]
fn bad_fault_arguments_name_the_field() {
    let mut plant = plant_at(10.0);
    let field = |e: PlantError| match e {
        PlantError::InvalidParams { field, .. } => field,
        other => panic!("unexpected {other}"),
    };
    let e = plant
        .set_motor_fault(4, Some(MotorFault::Failed))
        .unwrap_err();
    assert_eq!(field(e), "motor_fault.wheel");
    for fraction in [1.5, -0.1, f64::NAN] {
        let e = plant
            .set_motor_fault(0, Some(MotorFault::Derated { fraction }))
            .unwrap_err();
        assert_eq!(field(e), "motor_fault.fraction");
    }
    assert_eq!(plant.motor_condition(0), Some(MotorCondition::Healthy));
    assert_eq!(plant.motor_condition(4), None);
}
