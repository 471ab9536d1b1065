//! Instruction-count probe of the batch lanes (not a timing benchmark): `RUNS` plants of the
//! 8-axle vehicle with UA tires, each settled and driven into its own steady turn (friction
//! and torque differ per run), stepped `500 + STEPS` times either one after the other
//! (`alone`, the one-run path) or together in lanes (`lanes`). An instruction counter takes
//! the cost per plant step as the difference of two step counts over (difference × RUNS).
//!
//! Arguments: `MODE RUNS STEPS [W [GROUPING]]` with MODE `alone` or `lanes`, RUNS one of 1, 2, 4, 8 (the
//! lane count L), W the UA kernel width (2, 4 or 8; default 4), GROUPING `within` (default:
//! kernel groups within a plant) or `across` (over the (lane, wheel) pairs of all lanes).

use multiaxle_plant::{examples, Plant, PlantInputs, PlantLanes, TireGrouping};
use multiaxle_world::Road;

fn plant(i: usize) -> (Plant, PlantInputs) {
    let p = examples::with_tire(
        examples::paper_8x8(),
        &multiaxle_tire::builtin("heavy-ua").unwrap(),
    );
    let mu = 0.4 + 0.07 * i as f64;
    let mut plant = Plant::with_road(p, Road::Uniform { mu }).unwrap();
    plant.set_forward_speed(60.0 / 3.6);
    let mut input = PlantInputs::zeros(plant.wheel_count());
    input.steer_rad = 0.05;
    let torque = 1500.0 - 100.0 * i as f64;
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = torque);
    (plant, input)
}

fn run_lanes<const L: usize, const W: usize>(steps: usize, grouping: TireGrouping) -> Vec<Plant> {
    let (plants, inputs): (Vec<Plant>, Vec<PlantInputs>) = (0..L).map(plant).unzip();
    let mut lanes = PlantLanes::<L, W>::new(plants)
        .unwrap()
        .with_grouping(grouping);
    for _ in 0..500 + steps {
        assert_eq!(lanes.step(std::hint::black_box(&inputs)), L);
    }
    lanes.into_plants()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // `cargo bench` passes `--bench`: run nothing then.
    if args.len() < 4 || args[1].starts_with('-') {
        return;
    }
    let runs: usize = args[2].parse().unwrap();
    let steps: usize = args[3].parse().unwrap();
    let w: usize = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(4);
    let g = match args.get(5).map(String::as_str) {
        Some("across") => TireGrouping::AcrossRuns,
        _ => TireGrouping::WithinPlant,
    };
    let plants = match (args[1].as_str(), runs, w) {
        ("alone", _, _) => (0..runs)
            .map(|i| {
                let (mut p, input) = plant(i);
                for _ in 0..500 + steps {
                    p.step(std::hint::black_box(&input)).unwrap();
                }
                p
            })
            .collect(),
        ("lanes", 1, 4) => run_lanes::<1, 4>(steps, g),
        ("lanes", 2, 4) => run_lanes::<2, 4>(steps, g),
        ("lanes", 4, 4) => run_lanes::<4, 4>(steps, g),
        ("lanes", 8, 4) => run_lanes::<8, 4>(steps, g),
        ("lanes", 1, 2) => run_lanes::<1, 2>(steps, g),
        ("lanes", 4, 2) => run_lanes::<4, 2>(steps, g),
        ("lanes", 1, 8) => run_lanes::<1, 8>(steps, g),
        ("lanes", 4, 8) => run_lanes::<4, 8>(steps, g),
        other => panic!("unsupported {other:?}"),
    };
    for p in &plants {
        let s = p.state();
        println!("{:?} {:?} {:?}", s.position_m, s.yaw_rad, s.wheels[0]);
    }
}
