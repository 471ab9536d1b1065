//! The plant evaluates a vehicle whose axles share one tire model with a pass compiled for
//! that model, and any other vehicle through the general tire enum. Both paths settle, drive
//! and rerun bit-identically, and give a plausible step-steer response.

use multiaxle_plant::{examples, Plant, PlantInputs, PlantParams};

fn with_tires(names: &[&str]) -> PlantParams {
    let mut p = examples::paper_8x8();
    for (i, a) in p.axles.iter_mut().enumerate() {
        let name = names[i % names.len()];
        if name != "linear" {
            a.tire = multiaxle_tire::builtin(name).unwrap();
        }
    }
    p
}

fn run(p: PlantParams) -> Vec<u64> {
    let mut plant = Plant::new(p).unwrap();
    plant.set_forward_speed(60.0 / 3.6);
    let mut input = PlantInputs::zeros(plant.wheel_count());
    let mut log = Vec::new();
    for k in 0..((3.0 / plant.step_s()).round() as usize) {
        let t = k as f64 * plant.step_s();
        input.steer_rad = if t > 0.5 { 0.04 } else { 0.0 };
        input.wheel_torque_nm.iter_mut().for_each(|w| *w = 900.0);
        let o = plant.step(&input).unwrap();
        if k % 100 == 0 {
            log.push(o.body.r_radps.to_bits());
            log.push(o.wheels[5].fy_n.to_bits());
        }
    }
    let s = plant.state();
    assert!(s.position_m.iter().all(|x| x.is_finite()));
    log.push(s.position_m[1].to_bits());
    log
}

#[test]
fn mixed_tire_models_run_and_rerun_identically() {
    let mixed = with_tires(&["heavy-ua", "heavy-mf52", "linear"]);
    let a = run(mixed.clone());
    let b = run(mixed);
    assert_eq!(a, b);
}

#[test]
fn uniform_tire_sets_rerun_identically_and_turn_the_same_way() {
    let mut yaw_rates = Vec::new();
    for name in ["linear", "heavy-ua", "heavy-mf52"] {
        let a = run(with_tires(&[name]));
        let b = run(with_tires(&[name]));
        assert_eq!(a, b, "{name}");
        yaw_rates.push(f64::from_bits(a[a.len() - 3]));
    }
    // A left step steer: every model turns left at a similar rate.
    for r in &yaw_rates {
        assert!(*r > 0.0, "{yaw_rates:?}");
    }
    let max = yaw_rates.iter().cloned().fold(f64::MIN, f64::max);
    let min = yaw_rates.iter().cloned().fold(f64::MAX, f64::min);
    assert!(max < 1.5 * min, "{yaw_rates:?}");
}
