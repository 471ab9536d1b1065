//! One full E-drive controller step (upper + lower level, 16 wheels) with each allocation, and
//! one M-drive step.

use multiaxle_control::{
    example, Allocation, Controller, ControllerParams, MDrive, Measurements, MotorHealth,
};

fn main() {
    divan::main();
}

/// A cornering state at 60 km/h with every wheel steered as the linkage says.
fn measurements(p: &ControllerParams) -> Measurements {
    let u = 60.0 / 3.6;
    let mut m = Measurements::new(p.wheel_count);
    m.speed_mps = u;
    m.sideslip_rad = -0.01;
    m.yaw_rate_rad_s = 0.12;
    m.steer_rad = 0.04;
    m.drive_force_demand_n = 2.0e4;
    for (w, wp) in m.wheels.iter_mut().zip(p.wheels()) {
        w.steer_rad = p.vehicle.axles()[wp.axle].steer_ratio * m.steer_rad;
        w.normal_load_n = wp.static_load_n;
        w.lateral_force_n = 0.1 * wp.static_load_n;
        w.spin_rad_s = 1.02 * u / wp.rolling_radius_m;
        w.road_mu = 0.8;
    }
    m
}

/// 200 samples (2 s) of a 0.5 Hz steering sine with the yaw rate and sideslip lagging it, so
/// that the demand, the bounds and the WLS active set change from sample to sample.
fn sine_steer(p: &ControllerParams) -> Vec<Measurements> {
    (0..200)
        .map(|k| {
            let t = k as f64 * 0.01;
            let s = (std::f64::consts::PI * t).sin();
            let lag = (std::f64::consts::PI * t - 0.4).sin();
            let mut m = measurements(p);
            m.steer_rad = 0.08 * s;
            m.yaw_rate_rad_s = 0.3 * lag;
            m.sideslip_rad = -0.02 * lag;
            for (w, wp) in m.wheels.iter_mut().zip(p.wheels()) {
                w.steer_rad = p.vehicle.axles()[wp.axle].steer_ratio * m.steer_rad;
                let side = if wp.y_m > 0.0 { -1.0 } else { 1.0 };
                w.normal_load_n = wp.static_load_n * (1.0 + 0.3 * side * lag);
                w.lateral_force_n = 0.5 * lag * w.normal_load_n;
            }
            m
        })
        .collect()
}

fn with(allocation: Allocation) -> ControllerParams {
    let mut p = example::eight_axle();
    p.allocation = allocation;
    p
}

fn bench_fixed(b: divan::Bencher, p: ControllerParams, m: Measurements) {
    let mut c = Controller::new(&p).expect("example vehicle");
    b.bench_local(|| c.step(divan::black_box(&m)));
}

fn bench_sine(b: divan::Bencher, p: ControllerParams) {
    let mut c = Controller::new(&p).expect("example vehicle");
    let states = sine_steer(&p);
    let mut k = 0;
    b.bench_local(|| {
        k = (k + 1) % states.len();
        c.step(divan::black_box(&states[k]))
    });
}

#[divan::bench]
fn edrive_step_16_wheels(b: divan::Bencher) {
    let p = example::eight_axle();
    bench_fixed(b, p, measurements(&p));
}

#[divan::bench]
fn edrive_step_16_wheels_wls(b: divan::Bencher) {
    let p = with(Allocation::wls());
    bench_fixed(b, p, measurements(&p));
}

#[divan::bench]
fn edrive_step_16_wheels_wear_aware(b: divan::Bencher) {
    let p = with(Allocation::wear_aware(0.01));
    bench_fixed(b, p, measurements(&p));
}

/// Two failed motors and one stuck: the WLS redistributes.
#[divan::bench]
fn edrive_step_16_wheels_wls_faults(b: divan::Bencher) {
    let p = with(Allocation::wls());
    let mut m = measurements(&p);
    m.wheels[4].motor = MotorHealth::Failed;
    m.wheels[11].motor = MotorHealth::Failed;
    m.wheels[7].motor = MotorHealth::Stuck { torque_nm: 3000.0 };
    bench_fixed(b, p, m);
}

#[divan::bench]
fn edrive_sine_16_wheels_rules(b: divan::Bencher) {
    bench_sine(b, example::eight_axle());
}

#[divan::bench]
fn edrive_sine_16_wheels_wls(b: divan::Bencher) {
    bench_sine(b, with(Allocation::wls()));
}

#[divan::bench]
fn edrive_sine_16_wheels_wear_aware(b: divan::Bencher) {
    bench_sine(b, with(Allocation::wear_aware(0.01)));
}

#[divan::bench]
fn mdrive_step_16_wheels(b: divan::Bencher) {
    let p = example::eight_axle();
    let mut c = MDrive::new(&p).expect("example vehicle");
    let m = measurements(&p);
    b.bench_local(|| c.step(divan::black_box(&m)));
}

/// The WLS allocation stage alone from a cold start on an infeasible demand (every wheel ends
/// on a bound): the solver's worst case in iterations, 16 wheels.
#[divan::bench]
fn wls_allocation_cold_infeasible_16_wheels(b: divan::Bencher) {
    use multiaxle_control::lower::{
        AllocationInput, AllocationOutput, AllocationState, InitialDistribution,
    };
    let n = 16;
    let lambda: Vec<f64> = (0..n)
        .map(|j| {
            let x = 5.85 - 1.5 * (j / 2) as f64;
            let side = if j % 2 == 0 { 1.45 } else { -1.45 };
            x * 0.05f64.sin() - side * 0.05f64.cos()
        })
        .collect();
    let fz: Vec<f64> = (0..n).map(|j| 2.5e4 + 1e3 * j as f64).collect();
    let fy: Vec<f64> = fz.iter().map(|f| 0.3 * f).collect();
    let mu = vec![0.8; n];
    let vx = vec![22.0; n];
    let motor: Vec<f64> = (0..n).map(|j| 8e3 + 100.0 * j as f64).collect();
    let ones = vec![1.0; n];
    let zeros = vec![0.0; n];
    let alloc = Allocation::wls();
    b.bench_local(|| {
        let input = AllocationInput {
            drive_force_n: divan::black_box(4e5),
            safety_reduction_n: 0.0,
            yaw_moment_nm: divan::black_box(3e5),
            initial_distribution: InitialDistribution::Equal,
            lever_arm_m: &lambda,
            normal_load_n: &fz,
            lateral_force_n: &fy,
            road_mu: &mu,
            wheel_speed_mps: &vx,
            motor_limit_n: &motor,
            availability: &ones,
            design_availability: &ones,
            fixed_force_n: &zeros,
        };
        let mut state = AllocationState::EMPTY;
        let mut out = AllocationOutput::ZERO;
        let rep = alloc.allocate(&input, &mut state, &mut out);
        divan::black_box((rep, out.force_n[0]))
    });
}
