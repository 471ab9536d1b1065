//! The plant assembled from the built-in vehicle files (the default 8-axle vehicle on its UA
//! tires, and the 2-axle car): settling against the vehicle crate's independent spring
//! solution and the closed form, straight running, determinism, and a hard launch.

use multiaxle_plant::{Plant, PlantInputs, PlantParams};
use multiaxle_vehicle::Vehicle;

fn plant_of(name: &str) -> (Vehicle, Plant) {
    let v = Vehicle::builtin(name).unwrap();
    let plant = Plant::new(PlantParams::from_vehicle(&v)).unwrap();
    (v, plant)
}

#[test]
fn settled_loads_match_the_vehicle_files_spring_solution() {
    for name in ["paper-8x8", "car-2axle"] {
        let (v, plant) = plant_of(name);
        let o = plant.outputs();
        let weight = v.total_mass_kg * v.spec.gravity_mps2;
        let sum: f64 = o.wheels.iter().map(|w| w.fz_n).sum();
        assert!(
            (sum - weight).abs() < 1e-3 * weight,
            "{name}: ΣF_z {sum} vs m g {weight}"
        );
        for (i, a) in v.axles.iter().enumerate() {
            for side in 0..2 {
                let fz = o.wheels[2 * i + side].fz_n;
                let expected = a.static_wheel_load_n;
                // The plant's inclined suspension travel (roll centre) and its exact
                // geometry differ from the vertical-spring solution by well under 0.5 %.
                assert!(
                    (fz - expected).abs() < 5e-3 * expected,
                    "{name} axle {} side {side}: {fz} vs {expected}",
                    i + 1
                );
            }
        }
    }
}

#[test]
fn default_vehicle_loads_follow_the_equal_rate_closed_form() {
    // Equal rates, unsprung masses and free lengths on every axle: F_z = a + b x exactly,
    // with Σ F_z = m g and Σ F_z x = 0 about the whole-vehicle CG (SPEC §2, §6 check 1).
    let (v, plant) = plant_of("paper-8x8");
    let xs: Vec<f64> = v.axles.iter().map(|a| a.x_m).collect();
    let n = 2.0 * xs.len() as f64;
    let sx: f64 = 2.0 * xs.iter().sum::<f64>();
    let sxx: f64 = 2.0 * xs.iter().map(|x| x * x).sum::<f64>();
    let weight = v.total_mass_kg * v.spec.gravity_mps2;
    let a = weight / (n - sx * sx / sxx);
    let b = -a * sx / sxx;
    for (i, x) in xs.iter().enumerate() {
        let expected = a + b * x;
        let fz = plant.outputs().wheels[2 * i].fz_n;
        assert!(
            (fz - expected).abs() < 5e-3 * expected,
            "axle {}: {fz} vs {expected}",
            i + 1
        );
    }
}

#[test]
fn default_vehicle_runs_straight_and_deterministically() {
    let run = || {
        let (v, mut plant) = plant_of("paper-8x8");
        plant.set_forward_speed(80.0 / 3.6);
        // Enough drive to hold the speed against drag and rolling resistance.
        let resist = 0.5 * 1.2 * v.spec.aero.drag_area_m2 * (80.0f64 / 3.6).powi(2)
            + 0.01 * v.total_mass_kg * 9.81;
        let torque = resist * 0.6 / 16.0;
        let inputs = PlantInputs {
            steer_rad: 0.0,
            wheel_torque_nm: vec![torque; 16],
        };
        for _ in 0..((3.0 / plant.step_s()).round() as usize) {
            plant.step(&inputs).unwrap();
        }
        let o = plant.outputs();
        (o.body.cg_position_m[1], o.body.yaw_rad, o.body.u_mps)
    };
    let first = run();
    assert!(first.0.abs() < 1e-3 && first.1.abs() < 1e-5, "{first:?}");
    let second = run();
    assert_eq!(first.0.to_bits(), second.0.to_bits());
    assert_eq!(first.2.to_bits(), second.2.to_bits());
}

#[test]
fn default_vehicle_launches_and_steers_without_blowing_up() {
    let (_, mut plant) = plant_of("paper-8x8");
    let mut inputs = PlantInputs {
        steer_rad: 0.0,
        wheel_torque_nm: vec![10_000.0; 16],
    };
    let steps = (8.0 / plant.step_s()).round() as usize;
    for k in 0..steps {
        if k == steps / 2 {
            inputs.steer_rad = 0.1;
            inputs.wheel_torque_nm = vec![2000.0; 16];
        }
        plant.step(&inputs).unwrap();
    }
    let o = plant.outputs();
    assert!(
        o.body.u_mps > 5.0 && o.body.r_radps > 0.0,
        "u {} r {}",
        o.body.u_mps,
        o.body.r_radps
    );
}
