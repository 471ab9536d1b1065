//! `simulate` keeps only the columns [`plotted`] names in memory for the plots (the CSV gets
//! every column): the plots of such a series must be those of the whole one, byte for byte.

use std::path::Path;

use multiaxle_report::run_outputs::{plotted, run_plots};
use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{run, ControllerKind, RunOptions, RunResult, TimeSeries};
use multiaxle_vehicle::Vehicle;

/// `ts` with the plotted columns only, in their order.
fn plotted_only(ts: &TimeSeries) -> TimeSeries {
    let keep: Vec<usize> = (0..ts.columns.len())
        .filter(|&i| plotted(&ts.columns[i]))
        .collect();
    TimeSeries {
        columns: keep.iter().map(|&i| ts.columns[i].clone()).collect(),
        rows: ts
            .rows
            .iter()
            .map(|row| keep.iter().map(|&i| row[i]).collect())
            .collect(),
    }
}

#[test]
fn the_plotted_columns_alone_draw_the_same_plots() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for (scenario, vehicle, kind) in [
        ("dlc-80kmh-mu04.toml", "paper-8x8", ControllerKind::Edrive),
        ("dlc-80kmh-mu04.toml", "car-2axle", ControllerKind::Mdrive),
        (
            "step-steer-40kmh-mu08.toml",
            "paper-8x8",
            ControllerKind::Mdrive,
        ),
    ] {
        let sc = Scenario::from_file(&dir.join(scenario)).unwrap();
        let v = Vehicle::builtin(vehicle).unwrap();
        let whole = run(&sc, &v, kind, &RunOptions::default()).unwrap();
        let partial = RunResult {
            timeseries: plotted_only(&whole.timeseries),
            ..whole.clone()
        };
        // Far fewer columns, so the test sees a real cut.
        assert!(
            4 * partial.timeseries.columns.len() < whole.timeseries.columns.len(),
            "{vehicle}: {} of {}",
            partial.timeseries.columns.len(),
            whole.timeseries.columns.len()
        );
        let out = Path::new("out");
        let a = run_plots(out, &[("run", &whole)], &sc).unwrap();
        let b = run_plots(out, &[("run", &partial)], &sc).unwrap();
        assert_eq!(a, b, "{scenario} on {vehicle}");
    }
}
