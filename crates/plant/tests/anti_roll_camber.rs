//! Anti-roll bars and camber (crate docs (P1b)) against analytic results, in steady
//! cornering of the car with its roll centres at the ground (travel vertical).
//!
//! **Roll.** Axle i takes the roll moment M_i = (F_z,R − F_z,L) B_i / 2 (left turn > 0).
//! Its springs and bar (roll stiffness k_s B²/2 + K_bar) and its tires (k_t B²/2) are in
//! series between the body and the road (Gillespie, *Fundamentals of Vehicle Dynamics*,
//! ch. 9), so with the body rolled by φ, M_i = K_i φ, K_i = 1 / (1/(k_s B²/2 + K_bar) +
//! 1/(k_t B²/2)). The whole-vehicle roll balance about the ground below the CG (SPEC §6.3)
//! is Σ F_z,j (y_j − y_G) = −m h_G a_y − r Σ H_j; in this plant the wheels lean with the
//! body, so the contact points move by φ (h_s − z_w,i) against the sprung CG, and the
//! balance becomes Σ M_i = m h_G a_y + r Σ H + φ Σ_i W_s,i (h_s − z_w,i) (W_s,i the sprung
//! weight on axle i). Hence
//!
//!   φ = (m h_G a_y + r Σ H) / (Σ K_i − Σ W_s,i (h_s − z_w,i)),
//!
//! and the axles share the load transfer as K_i / Σ K. The small-angle steps (the tilt of the
//! travel under the lateral force, cos φ ≈ 1) are second order: the comparisons allow 2 %.

use multiaxle_plant::{examples, Plant, PlantParams};
use multiaxle_tire::TireModel;

mod common;

/// Front and rear of the car with both roll centres on the ground.
fn car() -> PlantParams {
    let mut p = examples::car_2axle();
    p.axles
        .iter_mut()
        .for_each(|a| a.roll_centre_height_m = 0.0);
    p
}

/// Springs' roll stiffness of axle 1 \[N·m/rad\]: k_s B² / 2.
fn spring_roll_stiffness(p: &PlantParams, axle: usize) -> f64 {
    let a = &p.axles[axle];
    0.5 * a.spring_rate_n_per_m * a.track_m * a.track_m
}

/// K_i of the module doc \[N·m/rad\].
fn axle_roll_stiffness(p: &PlantParams, axle: usize) -> f64 {
    let a = &p.axles[axle];
    let half_b2 = 0.5 * a.track_m * a.track_m;
    let ks = a.spring_rate_n_per_m * half_b2 + a.anti_roll_stiffness_nm_per_rad;
    let kt = a.tire.properties().vertical_stiffness_n_per_m * half_b2;
    1.0 / (1.0 / ks + 1.0 / kt)
}

/// The plant after 20 s of a steady turn at 60 km/h with first-axle angle `delta` \[rad\].
fn steady_turn(p: &PlantParams, delta: f64) -> Plant {
    let mut plant = Plant::new(p.clone()).unwrap();
    let u = 60.0 / 3.6;
    plant.set_forward_speed(u);
    let mut hold = common::SpeedHold::new(&plant, u);
    common::run_hold(&mut plant, &mut hold, 10_000, &|t| {
        delta * (t / 2.0).min(1.0)
    })
    .unwrap();
    plant
}

/// (measured φ, predicted φ, M_i per axle) of a steady turn.
fn roll_of(p: &PlantParams, plant: &Plant) -> (f64, f64, Vec<f64>) {
    let o = plant.outputs();
    let b = &o.body;
    let g = p.gravity_mps2;
    let m = p.total_mass_kg();
    let h_s = b.sprung_cg_position_m[2];
    let moments: Vec<f64> = p
        .axles
        .iter()
        .enumerate()
        .map(|(i, a)| (o.wheels[2 * i + 1].fz_n - o.wheels[2 * i].fz_n) * a.track_m / 2.0)
        .collect();
    let stiffness: f64 = (0..p.axles.len()).map(|i| axle_roll_stiffness(p, i)).sum();
    let gravity: f64 = p
        .axles
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let sprung_weight =
                o.wheels[2 * i].fz_n + o.wheels[2 * i + 1].fz_n - 2.0 * a.unsprung_mass_kg * g;
            let z_w = 0.5 * (o.wheels[2 * i].centre_m[2] + o.wheels[2 * i + 1].centre_m[2]);
            sprung_weight * (h_s - z_w)
        })
        .sum();
    let spin: f64 = o.wheels.iter().map(|w| w.spin_momentum_nms).sum();
    let moment = m * b.cg_position_m[2] * b.ay_mps2 + b.r_radps * spin;
    (b.roll_rad, moment / (stiffness - gravity), moments)
}

#[test]
fn steady_roll_angle_is_the_roll_stiffness_sum_result_with_and_without_a_bar() {
    let plain = car();
    let mut barred = car();
    // A front bar twice the front springs' roll stiffness, a rear one equal to the rear's.
    barred.axles[0].anti_roll_stiffness_nm_per_rad = 2.0 * spring_roll_stiffness(&plain, 0);
    barred.axles[1].anti_roll_stiffness_nm_per_rad = spring_roll_stiffness(&plain, 1);
    let mut rolls = Vec::new();
    for (label, p) in [("no bar", &plain), ("bars", &barred)] {
        let plant = steady_turn(p, 0.03);
        let ay = plant.outputs().body.ay_mps2;
        assert!(ay > 2.0, "{label}: a steady turn, a_y = {ay}");
        let (phi, predicted, _) = roll_of(p, &plant);
        println!("{label}: a_y = {ay:.3} m/s², φ = {phi:.5} rad, predicted {predicted:.5} rad");
        assert!(
            phi > 0.0,
            "{label}: a left turn rolls the body to the right (ISO φ > 0)"
        );
        assert!(
            (phi / predicted - 1.0).abs() < 0.02,
            "{label}: φ = {phi}, predicted {predicted}"
        );
        rolls.push(phi / ay);
    }
    // The bars cut the roll gradient by far more than the tolerance.
    assert!(rolls[1] < 0.75 * rolls[0], "{rolls:?}");
}

#[test]
fn the_axle_with_the_stiffer_bar_takes_more_of_the_load_transfer() {
    let plain = car();
    let mut front_bar = car();
    front_bar.axles[0].anti_roll_stiffness_nm_per_rad = 2.0 * spring_roll_stiffness(&plain, 0);
    let mut rear_bar = car();
    rear_bar.axles[1].anti_roll_stiffness_nm_per_rad = 2.0 * spring_roll_stiffness(&plain, 1);
    let mut front_shares = Vec::new();
    for (label, p) in [
        ("no bar", &plain),
        ("front bar", &front_bar),
        ("rear bar", &rear_bar),
    ] {
        let plant = steady_turn(p, 0.03);
        let (phi, _, moments) = roll_of(p, &plant);
        let share = moments[0] / (moments[0] + moments[1]);
        let k0 = axle_roll_stiffness(p, 0);
        let expected = k0 / (k0 + axle_roll_stiffness(p, 1));
        println!("{label}: front share of the roll moment {share:.4}, K_1/ΣK {expected:.4}");
        assert!((share / expected - 1.0).abs() < 0.02, "{label}");
        // Each axle's moment is its own stiffness times the body roll.
        for (i, mi) in moments.iter().enumerate() {
            let k = axle_roll_stiffness(p, i) * phi;
            assert!((mi / k - 1.0).abs() < 0.02, "{label} axle {i}: {mi} vs {k}");
        }
        front_shares.push(share);
    }
    assert!(front_shares[1] > front_shares[0] + 0.1, "{front_shares:?}");
    assert!(front_shares[2] < front_shares[0] - 0.1, "{front_shares:?}");
}

/// The car with bars, camber and the UA tire (which has camber thrust), at default roll
/// centres.
fn car_with_camber() -> PlantParams {
    let ua = multiaxle_tire::builtin("car-ua").unwrap();
    let mut p = examples::with_tire(examples::car_2axle(), &ua);
    for a in &mut p.axles {
        a.anti_roll_stiffness_nm_per_rad = 20e3;
        a.static_camber_rad = (-1.0f64).to_radians();
        a.camber_gain_rad_per_m = (-20.0f64).to_radians();
    }
    p
}

#[test]
fn left_and_right_turns_are_mirror_images() {
    let p = car_with_camber();
    let left = steady_turn(&p, 0.03);
    let right = steady_turn(&p, -0.03);
    let (l, r) = (left.outputs(), right.outputs());
    let close = |a: f64, b: f64, scale: f64, what: &str| {
        assert!((a - b).abs() <= 1e-6 * scale, "{what}: {a} vs {b}");
    };
    close(l.body.roll_rad, -r.body.roll_rad, 0.1, "roll");
    close(l.body.ay_mps2, -r.body.ay_mps2, 10.0, "a_y");
    for i in 0..l.wheels.len() {
        let (wl, wr) = (&l.wheels[i], &r.wheels[i ^ 1]);
        close(wl.fz_n, wr.fz_n, 1e4, "F_z");
        close(wl.travel_m, wr.travel_m, 0.1, "travel");
        close(wl.anti_roll_force_n, wr.anti_roll_force_n, 1e4, "bar force");
        // The mirror image of an ISO inclination is its negative.
        close(wl.gamma_rad, -wr.gamma_rad, 0.1, "γ");
        close(wl.fy_n, -wr.fy_n, 1e4, "F_y");
    }
}

#[test]
fn camber_has_its_sign_on_both_sides() {
    let mut p = car_with_camber();
    // At rest on a level body: 1° of negative camber (top inward) on both wheels, i.e. ISO
    // γ = +1° on the left wheel (top toward −y) and −1° on the right one.
    let plant = Plant::new(p.clone()).unwrap();
    let o = plant.outputs();
    for (i, w) in o.wheels.iter().enumerate() {
        let travel_part = -20f64.to_radians() * w.travel_m;
        let camber = -1f64.to_radians() + travel_part;
        let expected = if i % 2 == 0 { -camber } else { camber } + w.axle_direction[2];
        assert!((w.gamma_rad - expected).abs() < 1e-12, "wheel {i}");
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        assert!(
            sign * w.gamma_rad > 0.9f64.to_radians(),
            "wheel {i}: {}",
            w.gamma_rad
        );
    }
    // In a left turn the body leans right (γ_body = φ > 0 on both wheels); the outer
    // (right) wheel bumps and the inner one rebounds, and a negative camber gain tilts both
    // tops back toward the turn: every wheel leans less than the body.
    p.axles.iter_mut().for_each(|a| a.static_camber_rad = 0.0);
    let plant = steady_turn(&p, 0.03);
    let o = plant.outputs();
    let phi = o.body.roll_rad;
    assert!(phi > 0.005, "{phi}");
    for (i, w) in o.wheels.iter().enumerate() {
        let outer = i % 2 == 1;
        assert_eq!(w.travel_m > 0.0, outer, "wheel {i}: travel {}", w.travel_m);
        let gain_part = w.gamma_rad - w.axle_direction[2];
        assert!(gain_part < 0.0, "wheel {i}: camber part {gain_part}");
        assert!(w.gamma_rad < phi, "wheel {i}");
    }
    // And camber thrust: UA pushes toward the side the tire leans to (F_y ≈ −C_γ γ), so
    // with the same turn the camber gain changes the lateral forces in the sense of −γ.
    let mut no_gain = p.clone();
    no_gain
        .axles
        .iter_mut()
        .for_each(|a| a.camber_gain_rad_per_m = 0.0);
    let base = steady_turn(&no_gain, 0.03);
    let fy = |pl: &Plant| pl.outputs().wheels.iter().map(|w| w.fy_n).sum::<f64>();
    assert!(
        fy(&plant) > fy(&base),
        "less lean, less thrust away from the turn"
    );
}

#[test]
fn a_vehicle_file_sets_the_bar_and_the_camber_in_si() {
    let car = multiaxle_vehicle::BUILTINS[1].source;
    let text = car.replacen(
        "motor = \"wheel\"\n",
        "motor = \"wheel\"\nanti_roll_stiffness_nm_per_rad = 25000.0\nstatic_camber_deg = -1.5\ncamber_gain_deg_per_m = -18.0\n",
        1,
    );
    let v = multiaxle_vehicle::Vehicle::from_source("car.toml", &text, std::path::Path::new("."))
        .unwrap();
    let p = PlantParams::from_vehicle(&v);
    let (front, rear) = (&p.axles[0], &p.axles[1]);
    assert_eq!(front.anti_roll_stiffness_nm_per_rad, 25000.0);
    assert!((front.static_camber_rad + 1.5f64.to_radians()).abs() < 1e-15);
    assert!((front.camber_gain_rad_per_m + 18f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (
            rear.anti_roll_stiffness_nm_per_rad,
            rear.static_camber_rad,
            rear.camber_gain_rad_per_m
        ),
        (0.0, 0.0, 0.0)
    );
    // The plant settles with them: the bar carries no weight at rest.
    let plant = Plant::new(p).unwrap();
    for w in &plant.outputs().wheels {
        assert!(w.anti_roll_force_n.abs() < 1e-6, "{}", w.anti_roll_force_n);
    }
}
