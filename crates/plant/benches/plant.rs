//! Plant benchmarks at the default step (2 ms, second-order scheme): one step of the 8-axle
//! vehicle with linear, UA and MF 5.2 tires; one step and 12 s of driving with each
//! integration scheme; one step of N-axle vehicles (N = 2, 4, 8, 12) built from the 8-axle
//! vehicle's per-axle data.
//!
//! ns per tire-step = time per step / (2 N); real-time factor = step / time per step.

use multiaxle_plant::{examples, IntegrationScheme, Plant, PlantInputs, PlantParams};

fn main() {
    divan::main();
}

/// The N-axle scaling vehicle ([`examples::n_axle`]) with tire `name` on every axle.
fn n_axle(n: usize, name: &str) -> PlantParams {
    with_tire(examples::n_axle(n), name)
}

/// `p` with tire `name` on every axle (`"linear"`: the examples' own linear tire).
fn with_tire(p: PlantParams, name: &str) -> PlantParams {
    if name == "linear" {
        p
    } else {
        examples::with_tire(p, &multiaxle_tire::builtin(name).unwrap())
    }
}

/// `p` with a named scheme and its step: "first-order-1ms" (the semi-implicit Euler scheme
/// at 1 ms) or "second-order-2ms" (the default).
fn with_scheme(mut p: PlantParams, name: &str) -> PlantParams {
    let (scheme, step) = match name {
        "first-order-1ms" => (IntegrationScheme::SemiImplicitEuler, 1e-3),
        _ => (IntegrationScheme::ImexAb2, 2e-3),
    };
    p.integration.scheme = scheme;
    p.integration.step_s = step;
    p
}

/// Settled, at 60 km/h, 1 s into a steady 0.05 rad turn with 1.5 kN·m per wheel.
fn ready(p: PlantParams) -> (Plant, PlantInputs) {
    let mut plant = Plant::new(p).unwrap();
    plant.set_forward_speed(60.0 / 3.6);
    let mut input = PlantInputs::zeros(plant.wheel_count());
    input.steer_rad = 0.05;
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = 1500.0);
    while plant.time_s() < 1.0 {
        plant.step(&input).unwrap();
    }
    (plant, input)
}

/// One plant step of the 8-axle vehicle in a steady turn (linear tires).
#[divan::bench]
fn step_8x8(bencher: divan::Bencher) {
    let (mut plant, input) = ready(examples::paper_8x8());
    bencher.bench_local(|| {
        let o = plant.step(divan::black_box(&input)).unwrap();
        divan::black_box(o.body.r_radps);
    });
}

/// One plant step with the steering command changing every step (linear tires), with a
/// lag-free steering actuator (worst case: every new command repeats the evaluation at the
/// new angle, two evaluations per step) and with the default vehicle's 50 ms lag (the wheel
/// angles are recomputed every step, one evaluation).
#[divan::bench(args = ["lag-free", "lag-50ms"])]
fn step_8x8_moving_steer(bencher: divan::Bencher, actuator: &str) {
    let mut p = examples::paper_8x8();
    if actuator == "lag-50ms" {
        p.steering.actuator_time_constant_s = Some(0.05);
    }
    let (mut plant, mut input) = ready(p);
    let mut k = 0u64;
    bencher.bench_local(|| {
        k += 1;
        input.steer_rad = 0.05 + 1e-6 * (k % 1000) as f64;
        let o = plant.step(divan::black_box(&input)).unwrap();
        divan::black_box(o.body.r_radps);
    });
}

/// One plant step of the 8-axle vehicle with linear tires and the built-in UA and MF 5.2
/// heavy tires.
#[divan::bench(args = ["linear", "heavy-ua", "heavy-mf52"])]
fn step_8x8_tire(bencher: divan::Bencher, name: &str) {
    let (mut plant, input) = ready(with_tire(examples::paper_8x8(), name));
    bencher.bench_local(|| {
        let o = plant.step(divan::black_box(&input)).unwrap();
        divan::black_box(o.body.r_radps);
    });
}

/// One plant step of the 8-axle vehicle (UA tires) with each integration scheme.
#[divan::bench(args = ["first-order-1ms", "second-order-2ms"])]
fn step_8x8_scheme(bencher: divan::Bencher, name: &str) {
    let p = with_scheme(with_tire(examples::paper_8x8(), "heavy-ua"), name);
    let (mut plant, input) = ready(p);
    bencher.bench_local(|| {
        let o = plant.step(divan::black_box(&input)).unwrap();
        divan::black_box(o.body.r_radps);
    });
}

/// 12 s of driving at 60 km/h with a 0.05 rad step steer at t = 1 s, UA tires, with each
/// integration scheme at its step: the cost of simulated time.
#[divan::bench(sample_count = 20, args = ["first-order-1ms", "second-order-2ms"])]
fn drive_12s_step_steer_8x8(bencher: divan::Bencher, name: &str) {
    bencher
        .with_inputs(|| {
            let p = with_scheme(with_tire(examples::paper_8x8(), "heavy-ua"), name);
            let mut plant = Plant::new(p).unwrap();
            plant.set_forward_speed(60.0 / 3.6);
            (plant, PlantInputs::zeros(16))
        })
        .bench_local_values(|(mut plant, mut input)| {
            input.wheel_torque_nm.iter_mut().for_each(|t| *t = 600.0);
            let steps = (12.0 / plant.step_s()).round() as usize;
            for _ in 0..steps {
                input.steer_rad = if plant.time_s() >= 1.0 { 0.05 } else { 0.0 };
                plant.step(&input).unwrap();
            }
            divan::black_box(plant.state().position_m[1])
        });
}

/// One plant step of an N-axle vehicle (UA tires): the cost should grow linearly with N.
#[divan::bench(args = [2, 4, 8, 12])]
fn step_n_axle_ua(bencher: divan::Bencher, n: usize) {
    let (mut plant, input) = ready(n_axle(n, "heavy-ua"));
    bencher.bench_local(|| {
        let o = plant.step(divan::black_box(&input)).unwrap();
        divan::black_box(o.body.r_radps);
    });
}
