//! SPEC §6 check 1: settling at rest.
mod common;

use multiaxle_plant::Plant;

#[test]
fn sum_of_loads_equals_total_weight() {
    for (name, p) in common::vehicles() {
        let mg = p.total_mass_kg() * p.gravity_mps2;
        let plant = Plant::new(p).unwrap();
        let sum: f64 = common::static_loads(&plant).iter().sum();
        let err = (sum - mg).abs() / mg;
        println!("{name}: sum F_z = {sum:.3} N, m g = {mg:.3} N, rel err {err:.2e}");
        assert!(err < 1e-3, "{name}: {err}");
    }
}

/// Equal rates, unsprung masses, free lengths: F_z,j = a + b x_j with x from the whole CG.
#[test]
fn equal_rate_distribution_matches_closed_form() {
    let p = multiaxle_plant::examples::paper_8x8();
    let x = common::axle_x_from_cg(&p);
    let mg = p.total_mass_kg() * p.gravity_mps2;
    let plant = Plant::new(p).unwrap();
    let fz = common::static_loads(&plant);
    // Wheels at x_i (two per axle): Σ (a + b x) = m g, Σ (a + b x) x = 0.
    let n = 2.0 * x.len() as f64;
    let sx: f64 = x.iter().map(|v| 2.0 * v).sum();
    let sxx: f64 = x.iter().map(|v| 2.0 * v * v).sum();
    let det = n * sxx - sx * sx;
    let a = mg * sxx / det;
    let b = -mg * sx / det;
    let mut worst: f64 = 0.0;
    for (i, xi) in x.iter().enumerate() {
        let expect = a + b * xi;
        for side in 0..2 {
            let e = (fz[2 * i + side] - expect).abs() / expect;
            println!(
                "axle {} side {side}: {:.1} N vs {:.1} N ({e:.2e})",
                i + 1,
                fz[2 * i + side],
                expect
            );
            worst = worst.max(e);
        }
    }
    assert!(worst < 5e-3, "worst {worst}");
    // Loads rise towards the rear, as the paper reports.
    assert!(fz[14] > fz[0]);
}

/// The car is statically determinate per axle: F_front = m g (−x_r)/(x_f − x_r).
#[test]
fn car_axle_loads_match_statics() {
    let p = multiaxle_plant::examples::car_2axle();
    let x = common::axle_x_from_cg(&p);
    let mg = p.total_mass_kg() * p.gravity_mps2;
    let plant = Plant::new(p).unwrap();
    let fz = common::static_loads(&plant);
    let front = mg * (-x[1]) / (x[0] - x[1]);
    let got = fz[0] + fz[1];
    let e = (got - front).abs() / front;
    println!(
        "car front axle {got:.2} N vs {front:.2} N ({e:.2e}); L/R {:.3} {:.3}",
        fz[0], fz[1]
    );
    assert!(e < 5e-3);
    assert!((fz[0] - fz[1]).abs() < 1e-6 * fz[0]);
}

/// The static state is an equilibrium: holding still for 2 s changes nothing.
#[test]
fn rest_is_an_equilibrium() {
    for (name, p) in common::vehicles() {
        let mut plant = Plant::new(p).unwrap();
        let z0 = plant.state().position_m[2];
        let fz0 = common::static_loads(&plant);
        let input = multiaxle_plant::PlantInputs::zeros(plant.wheel_count());
        for _ in 0..((2.0 / plant.step_s()).round() as usize) {
            plant.step(&input).unwrap();
        }
        let dz = (plant.state().position_m[2] - z0).abs();
        let dfz = common::static_loads(&plant)
            .iter()
            .zip(fz0.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let x = plant.state().position_m[0].abs() + plant.state().position_m[1].abs();
        println!("{name}: dz {dz:.2e} m, dFz {dfz:.2e} N, drift {x:.2e} m");
        assert!(dz < 1e-6 && dfz < 1.0 && x < 1e-6);
    }
}
