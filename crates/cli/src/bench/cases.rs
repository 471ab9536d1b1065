//! The standard speed benchmark: the closed-loop runs of the paper on the default vehicle,
//! timed on this machine.
//!
//! Each case is a whole closed-loop run (driver, controller, plant, summary) as a sweep does
//! it, including building the controller, without recording the time series. The wall time
//! of a case is the fastest of its repeats, the usual choice for a benchmark: the slower ones
//! measure the machine's other load.

use std::path::Path;
use std::time::Instant;

use multiaxle_plant::PlantParams;
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::controller_params;
use multiaxle_sim::run::{run_recorded, ControllerKind, RunOptions};
use multiaxle_vehicle::{Vehicle, DEFAULT_VEHICLE};
use serde::Serialize;

/// One standard run.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name in the output, `SCENARIO/CONTROLLER`.
    pub name: String,
    /// Scenario file name, for messages.
    pub file: &'static str,
    /// Scenario file text.
    pub scenario: &'static str,
    /// Which drive.
    pub controller: ControllerKind,
    /// The driver's gain designs come from a cache shared by the repeats (as by the runs of
    /// a sweep), filled by one untimed run first: the cost of a run in a sweep of one vehicle.
    pub shared_designs: bool,
}

/// The standard runs: the E-drive double lane change of the default vehicle (the speed
/// target of the project), the same with the M-drive baseline, an E-drive step steer, and
/// the E-drive double lane change with its driver's gain designs shared (a sweep's run).
pub fn standard_cases() -> Vec<Case> {
    const DLC: &str = include_str!("../../../../scenarios/dlc-80kmh-mu04.toml");
    const STEP: &str = include_str!("../../../../scenarios/step-steer-40kmh-mu08.toml");
    let case = |file: &'static str, scenario, controller: ControllerKind| Case {
        name: format!("{}/{}", file.trim_end_matches(".toml"), controller.name()),
        file,
        scenario,
        controller,
        shared_designs: false,
    };
    let shared = Case {
        name: "dlc-80kmh-mu04/edrive-shared".into(),
        shared_designs: true,
        ..case("dlc-80kmh-mu04.toml", DLC, ControllerKind::Edrive)
    };
    vec![
        case("dlc-80kmh-mu04.toml", DLC, ControllerKind::Edrive),
        case("dlc-80kmh-mu04.toml", DLC, ControllerKind::Mdrive),
        case("step-steer-40kmh-mu08.toml", STEP, ControllerKind::Edrive),
        shared,
    ]
}

/// The speed of one case; `multiaxle bench --json` prints the fields up to `step_seconds`,
/// in this order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measurement {
    /// Case name.
    pub name: String,
    /// Simulated time \[s\].
    pub sim_seconds: f64,
    /// Wall-clock time of the fastest repeat \[s\].
    pub wall_seconds: f64,
    /// Simulated time over wall time \[–\].
    pub real_time_factor: f64,
    /// Wall time over (plant steps × tires) \[ns\].
    pub ns_per_tire_step: f64,
    /// The plant's integration step \[s\].
    pub step_seconds: f64,
    /// Plant steps of the run.
    #[serde(skip)]
    pub steps: u64,
    /// Tires of the vehicle.
    #[serde(skip)]
    pub tires: usize,
    /// Repeats timed.
    #[serde(skip)]
    pub repeats: usize,
}

/// Times `case` on the default vehicle, `repeats` times (at least once).
pub fn measure(case: &Case, repeats: usize) -> Result<Measurement, String> {
    let vehicle = Vehicle::builtin(DEFAULT_VEHICLE).map_err(|e| e.to_string())?;
    let scenario = Scenario::from_source(case.file, case.scenario, Path::new("."))
        .map_err(|e| e.to_string())?;
    let dt = PlantParams::from_vehicle(&vehicle).integration.step_s;
    let tires = 2 * vehicle.axles.len();
    let mut best = f64::INFINITY;
    let mut simulated = 0.0;
    let opts = RunOptions {
        design_cache: case
            .shared_designs
            .then(|| std::sync::Arc::new(multiaxle_sim::DesignCache::default())),
        ..RunOptions::default()
    };
    let warm_up = usize::from(case.shared_designs);
    for repeat in 0..repeats.max(1) + warm_up {
        let t0 = Instant::now();
        // A benchmark run keeps its summary, not its time series (`()`), as a sweep does.
        let p = controller_params(&vehicle).map_err(|e| e.to_string())?;
        let r = run_recorded(
            &scenario,
            &vehicle,
            &p,
            case.controller,
            &opts,
            (),
            &mut |_| {},
        )
        .map_err(|e| format!("{}: {e}", case.name))?;
        if repeat >= warm_up {
            best = best.min(t0.elapsed().as_secs_f64());
        }
        simulated = r.summary.simulated_s;
    }
    let steps = (simulated / dt).round() as u64;
    Ok(Measurement {
        name: case.name.clone(),
        sim_seconds: simulated,
        wall_seconds: best,
        real_time_factor: simulated / best,
        ns_per_tire_step: best * 1e9 / (steps as f64 * tires as f64),
        step_seconds: dt,
        steps,
        tires,
        repeats: repeats.max(1),
    })
}
