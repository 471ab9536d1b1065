//! The plant with the saturating tire models of the tire crate (built-in heavy tires):
//! standstill launch at full torque on μ = 0.4 and a 0.05 rad step steer at 60 km/h run
//! without error, and the applied tire forces stay near the friction limit.
use multiaxle_plant::{examples, Plant, PlantInputs};
use multiaxle_world::Road;

fn with_tire(name: &str) -> multiaxle_plant::PlantParams {
    let mut p = examples::paper_8x8();
    let t = multiaxle_tire::builtin(name).expect("built-in tire");
    for a in p.axles.iter_mut() {
        a.tire = t.clone();
    }
    p
}

#[test]
fn heavy_builtin_tires_launch_and_step_steer() {
    for name in ["heavy-ua", "heavy-mf52"] {
        let p = with_tire(name);
        // Launch at full torque on a low-friction road: wheels spin up, slip saturates.
        let mut plant = Plant::with_road(p.clone(), Road::Uniform { mu: 0.4 }).unwrap();
        let mut input = PlantInputs::zeros(16);
        let mut worst: f64 = 0.0;
        for _ in 0..((5.0 / plant.step_s()).round() as usize) {
            let o = plant.outputs();
            for (j, t) in input.wheel_torque_nm.iter_mut().enumerate() {
                *t = o.wheels[j].torque_limits_nm.1;
            }
            let o = plant.step(&input).unwrap_or_else(|e| panic!("{name}: {e}"));
            for w in &o.wheels {
                if w.fz_n > 1000.0 {
                    worst = worst.max(w.fx_n.hypot(w.fy_n) / (w.mu * w.fz_n));
                }
            }
        }
        let u = plant.outputs().body.u_mps;
        println!(
            "{name}: launch on μ 0.4: {:.1} km/h after 5 s, max |F|/(μ F_z) = {worst:.3}",
            u * 3.6
        );
        assert!(u > 5.0 && u < 0.45 * 9.81 * 5.0);
        assert!(worst < 1.15, "{name}: {worst}");
        // Step steer at 60 km/h on μ 0.8.
        let mut plant = Plant::new(p).unwrap();
        plant.set_forward_speed(60.0 / 3.6);
        let mut input = PlantInputs::zeros(16);
        input.wheel_torque_nm.iter_mut().for_each(|t| *t = 800.0);
        for _ in 0..((12.0 / plant.step_s()).round() as usize) {
            input.steer_rad = if plant.time_s() >= 1.0 { 0.05 } else { 0.0 };
            plant.step(&input).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        let b = plant.outputs().body;
        println!(
            "{name}: step steer 0.05 rad at 60 km/h: r = {:.4} rad/s, β = {:.4} rad, a_y = {:.2} m/s², u = {:.1} km/h",
            b.r_radps, b.beta_rad, b.ay_mps2, b.u_mps * 3.6
        );
        assert!(b.r_radps > 0.0 && b.ay_mps2 > 1.0);
    }
}
