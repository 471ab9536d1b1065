//! `Controller::step_reference` against the full step: the same measurements must give the
//! same upper-level output and reference state to the bit, through normal steps, steps that
//! fall into safe mode (non-finite or out-of-range measurements) and the restart after them.
mod common;

use common::*;
use multiaxle_control::{example, Controller, ControllerParams, Measurements, ReferenceModel};
use proptest::prelude::*;

fn state(p: &ControllerParams, u: f64, delta: f64, beta: f64, r: f64, mu: f64) -> Measurements {
    let mut m = cruise(p, u);
    steer_all(p, &mut m, delta);
    m.sideslip_rad = beta;
    m.yaw_rate_rad_s = r;
    m.drive_force_demand_n = 5e3;
    for (j, w) in m.wheels.iter_mut().enumerate() {
        // Uneven μ and loads, so the load weighting of the mean μ matters.
        w.road_mu = mu * (1.0 + 0.05 * (j % 3) as f64);
        w.normal_load_n *= 1.0 + 0.1 * (j % 2) as f64;
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn the_reference_alone_is_bit_identical_to_the_full_step(
        friction_limited in any::<bool>(),
        mu in 0.1f64..1.2,
        steps in prop::collection::vec(
            (1.0f64..35.0, -0.5f64..0.5, -0.1f64..0.1, -0.6f64..0.6, 0u8..12), 1..60),
    ) {
        let mut p = example::eight_axle();
        if friction_limited {
            p.reference = ReferenceModel::FrictionLimited { margin: 0.85 };
        }
        let mut full = Controller::new(&p).unwrap();
        let mut only = Controller::new(&p).unwrap();
        for &(u, delta, beta, r, bad) in &steps {
            let mut m = state(&p, u, delta, beta, r, mu);
            // One step in twelve is a safe-mode step of some kind.
            match bad {
                0 => m.yaw_rate_rad_s = f64::NAN,
                1 => m.speed_mps = 1e9,
                2 => m.wheel_count -= 1,
                _ => {}
            }
            full.step(&m);
            let a = format!("{:?}", full.last_step().upper);
            let b = format!("{:?}", only.step_reference(&m));
            prop_assert_eq!(&a, &b);
            prop_assert_eq!(format!("{:?}", only.last_step().upper), b);
            prop_assert_eq!(
                full.upper().reference_state().map(f64::to_bits),
                only.upper().reference_state().map(f64::to_bits)
            );
        }
    }
}
