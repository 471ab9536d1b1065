//! Recorders and metric samples: the summary of a run does not depend on its output interval
//! or on what is recorded, and the metric samples read the signals as the time-series
//! channels do.

use std::path::Path;

use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{run, run_recorded, ControllerKind, RunOptions, Summary, TimeSeries};
use multiaxle_sim::{MetricSamples, Simulation};
use multiaxle_vehicle::Vehicle;

/// A step steer (ISO 7401 metrics) and a path-following double lane change (lateral error,
/// cones), each with an output-interval line to fill in.
const STEP: &str = "name = \"step\"\nduration_s = 3.0\ninitial_speed_kmh = 50.0\n\
                    output_interval_s = {dt}\n[road]\nmu = 0.8\n\
                    [maneuver]\nkind = \"step_steer\"\nangle_deg = 4.0\nstart_time_s = 0.5\n";
const DLC: &str = "name = \"dlc\"\nduration_s = 6.0\ninitial_speed_kmh = 60.0\n\
                   output_interval_s = {dt}\n[road]\nmu = 0.5\n\
                   [maneuver]\nkind = \"iso3888_double_lane_change\"\nstart_x_m = 10.0\n";

fn scenario(template: &str, dt: f64) -> Scenario {
    let text = template.replace("{dt}", &format!("{dt}"));
    Scenario::from_source("test.toml", &text, Path::new(".")).unwrap()
}

/// The summary with its numbers as bit patterns (`Debug` prints the shortest text that reads
/// back to the same bits), so that the comparison is bit-exact.
fn bits(s: &Summary) -> String {
    format!("{s:?}")
}

#[test]
fn the_summary_does_not_depend_on_the_output_interval() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    for (template, kind) in [
        (STEP, ControllerKind::Edrive),
        (STEP, ControllerKind::Mdrive),
        (DLC, ControllerKind::Edrive),
    ] {
        let fine = run(&scenario(template, 0.01), &v, kind, &RunOptions::default()).unwrap();
        let coarse = run(&scenario(template, 0.03), &v, kind, &RunOptions::default()).unwrap();
        assert_eq!(bits(&fine.summary), bits(&coarse.summary), "{template}");
        // The time series do differ: a third of the rows, each the same instant of the finer.
        let (f, c) = (&fine.timeseries.rows, &coarse.timeseries.rows);
        assert_eq!(f.len(), 3 * (c.len() - 1) + 1, "{template}");
        for (k, row) in c.iter().enumerate() {
            let same = row
                .iter()
                .zip(&f[3 * k])
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{template}: row {k}");
        }
    }
    // The checks above see the metrics the maneuvers are for.
    let s = run(
        &scenario(STEP, 0.03),
        &v,
        ControllerKind::Edrive,
        &Default::default(),
    )
    .unwrap();
    assert!(s.summary.step_response.is_some());
    let d = run(
        &scenario(DLC, 0.03),
        &v,
        ControllerKind::Edrive,
        &Default::default(),
    )
    .unwrap();
    assert!(d.summary.max_lateral_error_m.unwrap() > 0.0);
}

#[test]
fn a_run_without_a_time_series_has_the_same_summary_and_wear() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = scenario(DLC, 0.01);
    let params = multiaxle_sim::assemble::controller_params(&v).unwrap();
    let full = run(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let none = run_recorded(
        &sc,
        &v,
        &params,
        ControllerKind::Edrive,
        &RunOptions::default(),
        (),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(bits(&full.summary), bits(&none.summary));
    assert_eq!(format!("{:?}", full.wear), format!("{:?}", none.wear));
    // A borrowed recorder and a boxed one keep the same rows as the owned default.
    let mut borrowed = TimeSeries::default();
    let opts = RunOptions::default();
    run_recorded(
        &sc,
        &v,
        &params,
        ControllerKind::Edrive,
        &opts,
        &mut borrowed,
        &mut |_| {},
    )
    .unwrap();
    let boxed = Box::new(TimeSeries::default());
    let boxed = run_recorded(
        &sc,
        &v,
        &params,
        ControllerKind::Edrive,
        &opts,
        boxed,
        &mut |_| {},
    )
    .unwrap()
    .timeseries;
    for ts in [&borrowed, &*boxed] {
        assert_eq!(ts.columns, full.timeseries.columns);
        assert_eq!(
            format!("{:?}", ts.rows),
            format!("{:?}", full.timeseries.rows)
        );
    }
}

/// With the output interval equal to the controller period (10 ms), every metric sample is a
/// row of the time series: each field reads the signals as the column of its name does.
#[test]
fn metric_samples_are_the_time_series_columns_of_their_names() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = scenario(DLC, 0.01);
    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    sim.advance_to(2.0);
    let m: MetricSamples = sim.metric_samples().clone();
    let ts = sim.timeseries();
    // 0, 0.01, …, 1.99 s: the instant the simulation rests at is recorded when the next
    // period starts.
    assert_eq!(m.len(), 200);
    let fields: [(&str, &Vec<f64>); 13] = [
        ("t_s", &m.t_s),
        ("x_m", &m.x_m),
        ("y_m", &m.y_m),
        ("psi_rad", &m.psi_rad),
        ("u_mps", &m.u_mps),
        ("v_mps", &m.v_mps),
        ("yaw_rate_radps", &m.yaw_rate_radps),
        ("yaw_rate_ref_radps", &m.yaw_rate_ref_radps),
        ("beta_rad", &m.beta_rad),
        ("beta_ref_rad", &m.beta_ref_rad),
        ("ay_mps2", &m.ay_mps2),
        ("lateral_error_m", &m.lateral_error_m),
        ("delta1_rad", &m.delta1_rad),
    ];
    for (name, values) in fields {
        let col = ts.column(name).unwrap();
        assert_eq!(col.len(), values.len(), "{name}");
        let same = col
            .iter()
            .zip(values)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{name}");
    }
}

/// The M-drive run of the paper's comparison follows the E-drive's speed trace: that trace is
/// taken every controller period, so the comparison does not depend on the output interval.
#[test]
fn the_comparison_does_not_depend_on_the_output_interval() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let both = |dt| {
        let sc = scenario(DLC, dt);
        multiaxle_sim::run::run_both(&sc, &v, &RunOptions::default(), &mut |_| {}).unwrap()
    };
    let (e1, m1, c1) = both(0.01);
    let (e3, m3, c3) = both(0.03);
    assert_eq!(bits(&e1.summary), bits(&e3.summary));
    assert_eq!(bits(&m1.summary), bits(&m3.summary));
    assert_eq!(c1, c3);
    assert_ne!(m1.timeseries.rows.len(), m3.timeseries.rows.len());
}
