//! SPEC §6 checks 4 (symmetry) and 7 (determinism).
mod common;

use multiaxle_plant::{Plant, PlantInputs};

#[test]
fn straight_at_80_kmh_stays_straight() {
    for (name, p) in common::vehicles() {
        let mut plant = Plant::new(p).unwrap();
        let u = 80.0 / 3.6;
        plant.set_forward_speed(u);
        let mut hold = common::SpeedHold::new(&plant, u);
        common::run_hold(&mut plant, &mut hold, 10_000, &|_| 0.0).unwrap();
        let s = plant.state();
        println!(
            "{name}: after 10 s x = {:.2} m, y = {:.3e} m, ψ = {:.3e} rad, roll {:.3e}",
            s.position_m[0], s.position_m[1], s.yaw_rad, s.roll_rad
        );
        assert!(s.position_m[1].abs() < 1e-3);
        assert!(s.yaw_rad.abs() < 1e-5);
        assert!((plant.outputs().body.u_mps - u).abs() < 0.05);
    }
}

fn manoeuvre(plant: &mut Plant) -> Vec<String> {
    let n = plant.wheel_count();
    let mut input = PlantInputs::zeros(n);
    let mut log = Vec::new();
    for k in 0..((4.0 / plant.step_s()).round() as usize) {
        let t = k as f64 * plant.step_s();
        input.steer_rad = 0.05 * (1.5 * t).sin();
        for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
            *tq = 800.0 * (1.0 + 0.3 * (j as f64 + t).sin());
        }
        let out = plant.step(&input).unwrap();
        log.push(format!("{out:?}"));
    }
    log.push(format!("{:?}", plant.state()));
    log
}

#[test]
fn reruns_are_bit_identical() {
    for (name, p) in common::vehicles() {
        let mut a = Plant::new(p.clone()).unwrap();
        let mut b = Plant::new(p).unwrap();
        a.set_forward_speed(15.0);
        b.set_forward_speed(15.0);
        let la = manoeuvre(&mut a);
        let lb = manoeuvre(&mut b);
        // Debug prints the shortest round-trip form of every f64: equal text = equal bits.
        assert_eq!(la.len(), lb.len());
        for (k, (x, y)) in la.iter().zip(lb.iter()).enumerate() {
            assert!(x == y, "{name}: record {k} differs");
        }
        // And a clone continues identically too.
        let mut c = a.clone();
        let mut input = PlantInputs::zeros(a.wheel_count());
        input.steer_rad = 0.01;
        let oa = format!("{:?}", a.step(&input).unwrap());
        let oc = format!("{:?}", c.step(&input).unwrap());
        assert_eq!(oa, oc);
    }
}
