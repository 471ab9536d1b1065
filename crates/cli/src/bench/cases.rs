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
    /// Whether the case is the whole of `multiaxle simulate` (scenario file read, run with its
    /// time series, every output file written and synced into a fresh folder under the
    /// system's temporary folder) rather than the run alone.
    pub outputs: bool,
}

/// The standard runs: the E-drive double lane change of the default vehicle (the speed
/// target of the project), the same with the M-drive baseline, an E-drive step steer, and
/// the E-drive double lane change with its driver's gain designs shared (a sweep's run) and
/// as `simulate` runs it, outputs included.
pub fn standard_cases() -> Vec<Case> {
    const DLC: &str = include_str!("../../../../scenarios/dlc-80kmh-mu04.toml");
    const STEP: &str = include_str!("../../../../scenarios/step-steer-40kmh-mu08.toml");
    let case = |file: &'static str, scenario, controller: ControllerKind| Case {
        name: format!("{}/{}", file.trim_end_matches(".toml"), controller.name()),
        file,
        scenario,
        controller,
        shared_designs: false,
        outputs: false,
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
        // The first case as `simulate` runs it, outputs included: against the first row, what
        // writing the output folder costs.
        Case {
            name: "dlc-80kmh-mu04/edrive+outputs".into(),
            outputs: true,
            ..case("dlc-80kmh-mu04.toml", DLC, ControllerKind::Edrive)
        },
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
    if case.outputs {
        return measure_simulate(case, repeats, dt, tires);
    }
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
    Ok(measurement(case, simulated, best, dt, tires, repeats))
}

/// Times `multiaxle simulate` of `case` with the default vehicle, `repeats` times, each into a
/// fresh output folder (removed afterwards) beside the scenario file it writes first.
fn measure_simulate(
    case: &Case,
    repeats: usize,
    dt: f64,
    tires: usize,
) -> Result<Measurement, String> {
    let dir = std::env::temp_dir().join(format!("multiaxle-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let file = dir.join(case.file);
    let result = (|| {
        std::fs::write(&file, case.scenario).map_err(|e| format!("{}: {e}", file.display()))?;
        let choice = crate::commands::ControllerChoice {
            name: case.controller.name(),
            reference: multiaxle_sim::assemble::REFERENCE_NAMES[0],
            wear_weight: None,
        };
        let mut best = f64::INFINITY;
        let mut simulated = 0.0;
        for i in 0..repeats.max(1) {
            let out = dir.join(format!("out-{i}"));
            let t0 = Instant::now();
            let done = crate::commands::simulate_files(
                &file,
                DEFAULT_VEHICLE,
                &choice,
                Some(&out),
                None,
                false,
            )
            .map_err(|e| format!("{}: {e}", case.name))?;
            best = best.min(t0.elapsed().as_secs_f64());
            simulated = done.summary["simulated_s"].as_f64().unwrap_or(0.0);
        }
        Ok(measurement(case, simulated, best, dt, tires, repeats))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// The measurement of `case` from its simulated time and fastest wall time \[s\].
fn measurement(
    case: &Case,
    simulated: f64,
    best: f64,
    dt: f64,
    tires: usize,
    repeats: usize,
) -> Measurement {
    let steps = (simulated / dt).round() as u64;
    Measurement {
        name: case.name.clone(),
        sim_seconds: simulated,
        wall_seconds: best,
        real_time_factor: simulated / best,
        ns_per_tire_step: best * 1e9 / (steps as f64 * tires as f64),
        step_seconds: dt,
        steps,
        tires,
        repeats: repeats.max(1),
    }
}
