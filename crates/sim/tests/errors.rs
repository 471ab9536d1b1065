//! Why a run cannot start: each `RunError` keeps its typed cause as its source, and reads as
//! the text the command line has always printed.

use std::error::Error;
use std::path::Path;

use multiaxle_scenario::{FaultEvent, FaultKind, Scenario};
use multiaxle_sim::run::{
    run, ControllerKind, DriverSetupError, FaultError, LimitError, PlantStepError, RunError,
    RunOptions,
};
use multiaxle_vehicle::Vehicle;

const STEP: &str = "name = \"t\"\nduration_s = 1.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
                    [maneuver]\nkind = \"step_steer\"\nangle_deg = 4.0\nstart_time_s = 0.5\n";

fn error_of(sc: &Scenario, options: &RunOptions) -> RunError {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    match run(sc, &v, ControllerKind::Edrive, options) {
        Ok(_) => panic!("the run started"),
        Err(e) => e,
    }
}

fn with_step(h: f64) -> RunOptions {
    RunOptions {
        plant_step_s: Some(h),
        ..RunOptions::default()
    }
}

#[test]
fn errors_keep_their_typed_source_and_their_message() {
    let sc = Scenario::from_source("t.toml", STEP, Path::new(".")).unwrap();

    let e = error_of(&sc, &with_step(1e-5));
    assert_eq!(
        e.to_string(),
        "plant step: 0.00001 s is below the smallest plant step 0.0001 s"
    );
    let src = e.source().unwrap().downcast_ref::<PlantStepError>();
    assert_eq!(src, Some(&PlantStepError::TooSmall { step_s: 1e-5 }));

    let e = error_of(&sc, &with_step(0.0003));
    assert_eq!(
        e.to_string(),
        "plant step: 0.0003 s does not divide the controller sample time 0.01 s"
    );
    assert!(matches!(
        e,
        RunError::PlantStep(PlantStepError::NotADivisor { .. })
    ));

    let e = error_of(&sc, &with_step(0.5));
    assert!(matches!(
        e,
        RunError::PlantStep(PlantStepError::TooCoarse { .. })
    ));
    let text = e.to_string();
    assert!(
        text.starts_with("plant step: 0.5 s is too coarse for vehicle `")
            && text.contains("|λ|·h = "),
        "{text}"
    );

    let trace = RunOptions {
        speed_trace: Some(Vec::new()),
        ..RunOptions::default()
    };
    let e = error_of(&sc, &trace);
    assert_eq!(e.to_string(), "driver: speed trace: the table has no rows");
    let src = e
        .source()
        .unwrap()
        .downcast_ref::<DriverSetupError>()
        .unwrap();
    assert!(src.source().is_some(), "the table's own error is kept");

    let mut long = sc.clone();
    long.duration_s = 1e9;
    let e = error_of(&long, &RunOptions::default());
    assert_eq!(
        e.to_string(),
        "limit: scenario `t`: duration_s = 1000000000 s; it must be in (0, 600] s"
    );
    assert!(e.source().unwrap().is::<LimitError>());

    let mut dense = sc.clone();
    dense.output_interval_s = 1e-6;
    let e = error_of(&dense, &RunOptions::default());
    assert_eq!(
        e.to_string(),
        "limit: scenario `t`: output_interval_s = 0.000001 s gives more than 100000 rows"
    );

    let mut faulty = sc.clone();
    faulty.faults.push(FaultEvent {
        wheel: 17,
        at_s: 0.5,
        kind: FaultKind::ZeroTorque,
        detected: true,
    });
    let e = error_of(&faulty, &RunOptions::default());
    assert_eq!(
        e.to_string(),
        "fault: t.toml: faults[0].wheel is wheel 9r of a vehicle with 16 wheels (8 axles)"
    );
    assert!(e.source().unwrap().is::<FaultError>());
}
