//! Batch lanes ([`multiaxle_plant::PlantLanes`]) against plants stepped alone: every state
//! and output of every lane, after every step, must be bit for bit the one-run path's
//! (compared through their `Debug` text, which prints each f64 exactly and tells −0 from
//! +0).

use multiaxle_plant::{examples, Plant, PlantInputs, PlantLanes, PlantParams, TireGrouping};
use multiaxle_world::Road;
use proptest::prelude::*;

/// One run of the test: its plant and inputs.
#[derive(Clone, Debug)]
struct Run {
    /// `"heavy-ua"` (the batch kernel), `"linear"` (the lane's own scalar tire pass).
    tire: &'static str,
    road: Road,
    speed_mps: f64,
    steer_amp_rad: f64,
    steer_freq_hz: f64,
    torque_nm: f64,
    /// Steps after which the run ends (its lane is masked).
    steps: usize,
    /// A lag-free steering actuator (the step repeats its evaluation at each new angle).
    lag_free_steer: bool,
}

fn params(run: &Run) -> PlantParams {
    let mut p = examples::paper_8x8();
    if run.tire != "linear" {
        p = examples::with_tire(p, &multiaxle_tire::builtin(run.tire).unwrap());
    }
    if run.lag_free_steer {
        p.steering.actuator_time_constant_s = None;
    }
    p
}

fn build(run: &Run) -> Plant {
    let mut plant = Plant::with_road(params(run), run.road.clone()).unwrap();
    plant.set_forward_speed(run.speed_mps);
    plant
}

fn inputs(run: &Run, plant: &Plant, k: usize) -> PlantInputs {
    let t = k as f64 * plant.step_s();
    let mut input = PlantInputs::zeros(plant.wheel_count());
    input.steer_rad = run.steer_amp_rad * (std::f64::consts::TAU * run.steer_freq_hz * t).sin();
    for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
        *tq = run.torque_nm * (1.0 + 0.3 * (j as f64 + 3.0 * t).sin());
    }
    input
}

fn snapshot(p: &Plant) -> String {
    format!("{:?}\n{:?}", p.state(), p.outputs())
}

/// Steps `runs` in groups of `L` lanes (the last group shorter when `L` does not divide
/// the count) and each run alone, comparing them after every step; with each grouping of
/// the tire kernel.
fn check<const L: usize, const W: usize>(runs: &[Run]) {
    check_grouped::<L, W>(runs, TireGrouping::WithinPlant);
    check_grouped::<L, W>(runs, TireGrouping::AcrossRuns);
}

fn check_grouped<const L: usize, const W: usize>(runs: &[Run], grouping: TireGrouping) {
    for (g, group) in runs.chunks(L).enumerate() {
        let mut alone: Vec<Plant> = group.iter().map(build).collect();
        let mut lanes = PlantLanes::<L, W>::new(group.iter().map(build).collect())
            .unwrap()
            .with_grouping(grouping);
        let longest = group.iter().map(|r| r.steps).max().unwrap();
        for k in 0..longest {
            let ins: Vec<PlantInputs> = group
                .iter()
                .zip(&alone)
                .map(|(r, p)| inputs(r, p, k))
                .collect();
            for (i, r) in group.iter().enumerate() {
                if k == r.steps {
                    lanes.end(i);
                }
                if k < r.steps {
                    alone[i].step(&ins[i]).unwrap();
                }
            }
            let stepped = lanes.step(&ins);
            assert_eq!(stepped, group.iter().filter(|r| k < r.steps).count());
            for (i, r) in group.iter().enumerate() {
                assert!(lanes.error(i).is_none(), "group {g} lane {i}");
                assert_eq!(lanes.is_active(i), k < r.steps);
                let (a, b) = (snapshot(&alone[i]), snapshot(lanes.plant(i)));
                assert!(
                    a == b,
                    "{grouping:?}: group {g} lane {i} ({r:?}) differs after step {k}"
                );
            }
        }
    }
}

/// Runs that differ in inputs, friction, tires, actuator and length.
fn mixed_runs() -> Vec<Run> {
    let base = Run {
        tire: "heavy-ua",
        road: Road::Uniform { mu: 0.8 },
        speed_mps: 80.0 / 3.6,
        steer_amp_rad: 0.05,
        steer_freq_hz: 0.5,
        torque_nm: 600.0,
        steps: 600,
        lag_free_steer: false,
    };
    vec![
        base.clone(),
        // Low friction and a sharper steer: saturated tires.
        Run {
            road: Road::Uniform { mu: 0.3 },
            steer_amp_rad: 0.12,
            steer_freq_hz: 1.0,
            ..base.clone()
        },
        // Hard braking: wheels lock (κ → −1, off the kernel's common path).
        Run {
            torque_nm: -9000.0,
            steps: 450,
            ..base.clone()
        },
        // Rolling backwards (the mirrored state).
        Run {
            speed_mps: -3.0,
            torque_nm: -200.0,
            ..base.clone()
        },
        // Ends early: masked while the others go on.
        Run {
            steps: 137,
            road: Road::Uniform { mu: 1.0 },
            ..base.clone()
        },
        // Linear tires: the lane takes its own scalar tire pass.
        Run {
            tire: "linear",
            ..base.clone()
        },
        // A lag-free steering actuator (the step re-evaluates at each new angle).
        Run {
            lag_free_steer: true,
            steer_freq_hz: 2.0,
            ..base.clone()
        },
    ]
}

#[test]
fn lanes_of_4_match_plants_stepped_alone() {
    // 7 runs: a group of 4 and one of 3.
    check::<4, 4>(&mixed_runs());
}

#[test]
fn other_lane_counts_and_kernel_widths_match() {
    let runs = mixed_runs();
    check::<1, 4>(&runs[..2]);
    check::<2, 2>(&runs[..3]);
    check::<8, 8>(&runs);
    check::<3, 3>(&runs);
    // 16 wheels in groups of 3 and 5: each plant's last wheel(s) take the scalar path.
    check::<2, 5>(&runs[..2]);
}

#[test]
fn a_failing_lane_ends_alone() {
    let runs = mixed_runs();
    let mut lanes = PlantLanes::<2>::new(runs[..2].iter().map(build).collect()).unwrap();
    let good = inputs(&runs[0], lanes.plant(0), 0);
    let mut bad = good.clone();
    bad.steer_rad = f64::NAN;
    assert_eq!(lanes.step(&[bad, good.clone()]), 1);
    assert!(lanes.error(0).is_some() && !lanes.is_active(0));
    assert!(lanes.is_active(1) && lanes.error(1).is_none());
    assert_eq!(lanes.step(&[good.clone(), good]), 1);
    assert!(PlantLanes::<2>::new(Vec::new()).is_err());
    assert!(PlantLanes::<1>::new(runs[..2].iter().map(build).collect()).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Random runs (friction, speed, steer, torque, length), 5 of them in lanes of 4.
    #[test]
    fn random_runs_match(
        spec in proptest::collection::vec(
            (0.2f64..1.1, -5.0f64..30.0, 0.0f64..0.15, 0.1f64..2.0, -4000.0f64..3000.0, 20usize..160),
            5,
        )
    ) {
        let runs: Vec<Run> = spec
            .into_iter()
            .map(|(mu, speed, amp, freq, torque, steps)| Run {
                tire: "heavy-ua",
                road: Road::Uniform { mu },
                speed_mps: speed,
                steer_amp_rad: amp,
                steer_freq_hz: freq,
                torque_nm: torque,
                steps,
                lag_free_steer: false,
            })
            .collect();
        check::<4, 4>(&runs);
    }
}
