//! Left/right mirror symmetry and signs (ISO 8855): mirroring the state (δ, β, r, F_y → their
//! negatives, left and right wheels swapped) mirrors the demand and the wheel forces, for the
//! rules and the optimal allocations; a positive yaw moment is made by more drive on the
//! right (y < 0) wheels.
mod common;

use common::*;
use multiaxle_control::example;
use multiaxle_control::lower::{
    AllocationInput, AllocationOutput, AllocationState, InitialDistribution,
};
use multiaxle_control::{Controller, MotorHealth};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn mirrored_state_gives_mirrored_torques(
        kind in 0usize..3,
        u in 3.0f64..35.0,
        delta in -0.4f64..0.4,
        beta in -0.1f64..0.1,
        r in -0.5f64..0.5,
        demand in -3e4f64..3e4,
        loads in prop::collection::vec(0.6f64..1.4, 16),
        mus in prop::collection::vec(0.2f64..1.0, 16),
        lateral in prop::collection::vec(-1.0f64..1.0, 16),
        failed in prop::option::of(0usize..16),
    ) {
        let mut p = example::eight_axle();
        p.allocation = allocation_kind(kind);
        let mut m = driving(&p, u, delta, beta, r, demand);
        for (j, w) in m.wheels.iter_mut().take(16).enumerate() {
            w.normal_load_n *= loads[j];
            w.road_mu = mus[j];
            w.lateral_force_n = lateral[j] * mus[j] * w.normal_load_n;
        }
        if let Some(j) = failed {
            m.wheels[j].motor = MotorHealth::Failed;
        }
        let mm = mirrored(&m);
        let mut a = Controller::new(&p).unwrap();
        let mut b = Controller::new(&p).unwrap();
        for _ in 0..4 {
            let ta = a.step(&m);
            let tb = b.step(&mm);
            let (ra, rb) = (a.last_step(), b.last_step());
            let scale = ra.m_z_nm.abs().max(1.0);
            prop_assert!((ra.m_z_nm + rb.m_z_nm).abs() <= 1e-9 * scale,
                "M_z {} vs {}", ra.m_z_nm, rb.m_z_nm);
            let tmax = ta.as_slice().iter().fold(1.0f64, |x, t| x.max(t.abs()));
            for j in 0..16 {
                prop_assert!((ta.torque_nm[j] - tb.torque_nm[j ^ 1]).abs() <= 1e-7 * tmax,
                    "wheel {j}: {} vs mirrored {}", ta.torque_nm[j], tb.torque_nm[j ^ 1]);
            }
        }
    }
}

/// Straight running, a positive (left-turning) yaw moment: the right wheels (y < 0, λ > 0)
/// drive harder than the left ones, axle by axle, and the forces deliver M_z; a negative one
/// does the opposite.
#[test]
fn wls_signs_follow_iso_lever_arms() {
    let n = 16;
    let lambda: Vec<f64> = (0..n)
        .map(|j| if j % 2 == 0 { -1.45 } else { 1.45 })
        .collect();
    let fz = vec![3e4; n];
    let fy = vec![0.0; n];
    let mu = vec![0.8; n];
    let vx = vec![20.0; n];
    let motor = vec![1.2e4; n];
    let ones = vec![1.0; n];
    let zeros = vec![0.0; n];
    for (kind, m_z) in [(1, 5e4), (1, -5e4), (2, 5e4), (2, -5e4)] {
        let input = AllocationInput {
            drive_force_n: 2e4,
            safety_reduction_n: 0.0,
            yaw_moment_nm: m_z,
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
        let mut out = AllocationOutput::ZERO;
        let mut state = AllocationState::EMPTY;
        let rep = allocation_kind(kind).allocate(&input, &mut state, &mut out);
        assert!(!rep.saturated);
        for i in 0..n / 2 {
            let (left, right) = (out.force_n[2 * i], out.force_n[2 * i + 1]);
            assert_eq!(
                (right - left).signum(),
                m_z.signum(),
                "axle {i}: {left} {right}"
            );
        }
        let made: f64 = (0..n).map(|j| lambda[j] * out.force_n[j]).sum();
        // The plain WLS meets a feasible demand; the wear-aware one trades some of it (its
        // wear weight 0.05 against the yaw weight 10) and still helps the right way.
        let tol = if kind == 1 { 1e-4 } else { 0.05 };
        assert!(
            (made - m_z).abs() < tol * m_z.abs(),
            "{kind}: {made} vs {m_z}"
        );
    }
}
