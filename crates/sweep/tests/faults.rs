//! The `faults` parameter of a plan: the fault sets it expands to, the labels it refuses, and
//! that a fault sweep's rows are the runs of the same scenario with the same `[[faults]]`
//! table run through the simulator directly.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use multiaxle_scenario::{FaultEvent, FaultKind, Scenario};
use multiaxle_sim::assemble::{controller_params, DriveVariant, CONTROLLER_NAMES};
use multiaxle_sim::run::{run_with_params, Outcome, RunOptions};
use multiaxle_sweep::plan::{fault_combinations, Plan};
use multiaxle_sweep::{exec, run_sweep, Chunking, Shard, SweepOptions};
use multiaxle_vehicle::Vehicle;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The step steer of the shipped scenarios, relative to `data_dir()`.
const STEP_STEER: &str = "../../../../scenarios/step-steer-40kmh-mu08.toml";

/// A plan on `vehicle` with `body` after the header.
fn plan_text(vehicle: &str, body: &str) -> String {
    format!(
        "name = \"faults\"\nvehicle = \"{vehicle}\"\nscenario = \"{STEP_STEER}\"\n\n[fixed]\n\
         \"scenario.duration_s\" = 2.0\n\"scenario.maneuver.start_time_s\" = 0.5\n\
         \"scenario.speed.hold_at_t_s\" = 0.5\n\"fault.at_s\" = 0.8\n\n{body}"
    )
}

fn plan(vehicle: &str, body: &str) -> Result<Plan, multiaxle_sweep::PlanError> {
    Plan::from_source("faults.toml", &plan_text(vehicle, body), &data_dir())
}

/// The values of the plan's only grid axis, as strings.
fn axis(p: &Plan) -> Vec<String> {
    p.grid[0]
        .values
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect()
}

/// Label of wheel `w`, written out independently of the code under test: axle from 1, l
/// then r.
fn label(w: usize) -> String {
    format!("{}{}", w / 2 + 1, ["l", "r"][w % 2])
}

#[test]
fn singles_and_pairs_are_16_and_120_on_the_8_axle_vehicle_in_a_fixed_order() {
    let p = plan(
        "paper-8x8",
        "[[grid]]\nparam = \"faults\"\ncombinations = [1, 2]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let sets = axis(&p);
    assert_eq!(sets.len(), 16 + 120);
    // The documented order: the singles 1l, 1r, 2l, …, then the pairs i < j by i, then j.
    let mut want: Vec<String> = (0..16).map(label).collect();
    for i in 0..16 {
        for j in i + 1..16 {
            want.push(format!("{}+{}", label(i), label(j)));
        }
    }
    assert_eq!(sets, want);
    assert_eq!(sets.iter().collect::<HashSet<_>>().len(), sets.len());
    assert_eq!(p.run_count(), 136);
}

#[test]
fn singles_and_pairs_are_4_and_6_on_a_2_axle_vehicle_and_size_0_is_none() {
    let p = plan(
        "car-2axle",
        "[[grid]]\nparam = \"faults\"\ncombinations = [0, 1, 2]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        axis(&p),
        ["none", "1l", "1r", "2l", "2r", "1l+1r", "1l+2l", "1l+2r", "1r+2l", "1r+2r", "2l+2r"]
    );
}

#[test]
fn every_size_gives_its_binomial_number_of_distinct_increasing_sets() {
    for (n, k, count) in [(16, 3, 560), (16, 16, 1), (4, 0, 1), (6, 3, 20)] {
        let sets = fault_combinations(n, &[k]).unwrap();
        assert_eq!(sets.len(), count, "C({n}, {k})");
        let mut seen = HashSet::new();
        for s in &sets {
            let s = s.as_str().unwrap();
            assert!(seen.insert(s.to_string()), "{s} twice");
            if k > 0 {
                let w: Vec<usize> = s
                    .split('+')
                    .map(|l| multiaxle_scenario::faults::parse_wheel_label(l).unwrap())
                    .collect();
                assert_eq!(w.len(), k);
                assert!(w.windows(2).all(|p| p[0] < p[1]) && w[k - 1] < n, "{s}");
            }
        }
    }
    assert!(fault_combinations(4, &[5]).is_err());
    assert!(fault_combinations(4, &[1, 1]).is_err());
    assert!(fault_combinations(4, &[]).is_err());
}

#[test]
fn a_wheel_the_vehicle_lacks_is_refused_naming_the_plan_the_axis_and_the_label() {
    let body = "[[grid]]\nparam = \"controller\"\nvalues = [\"edrive\"]\n\n[[grid]]\n\
                param = \"faults\"\nvalues = [\"1l\", \"2r+3l\"]\n";
    let e = plan("car-2axle", body).unwrap_err();
    assert_eq!(e.file, "faults.toml");
    assert_eq!(e.field, "grid[1].values[1]", "{e}");
    assert!(
        e.message.contains("`3l`") && e.message.contains("2 axles"),
        "{e}"
    );
    assert!(e.position.is_some(), "{e}");

    for (values, bad) in [("\"3x\"", "3x"), ("\"1l+1l\"", "1l"), ("\"\"", "``")] {
        let body = format!("[[grid]]\nparam = \"faults\"\nvalues = [\"none\", {values}]\n");
        let e = plan("paper-8x8", &body).unwrap_err();
        assert_eq!(e.field, "grid[0].values[1]", "{e}");
        assert!(e.message.contains(bad), "{bad}: {e}");
    }
}

#[test]
fn fault_settings_without_a_fault_set_or_a_set_without_its_time_are_refused() {
    // `fault.at_s` is in every plan_text; without a `faults` parameter it would do nothing.
    let e = plan("paper-8x8", "[[grid]]\nparam = \"mu\"\nvalues = [0.4]\n").unwrap_err();
    assert_eq!(e.field, "fixed.fault.at_s", "{e}");
    let text = plan_text(
        "paper-8x8",
        "[[grid]]\nparam = \"faults\"\nvalues = [\"1l\"]\n",
    )
    .replace("\"fault.at_s\" = 0.8\n", "");
    let e = Plan::from_source("faults.toml", &text, &data_dir()).unwrap_err();
    assert_eq!(e.field, "grid[0].param", "{e}");
    assert!(e.message.contains("fault.at_s"), "{e}");
    let e = plan(
        "paper-8x8",
        "[[grid]]\nparam = \"faults\"\ncombinations = [1]\nvalues = [\"1l\"]\n",
    )
    .unwrap_err();
    assert_eq!(e.field, "grid[0].combinations", "{e}");
}

#[test]
fn a_bad_first_combination_names_the_combinations_field() {
    // A derated motor needs a fraction: the first expanded set (1l) fails its scenario checks,
    // and the error must point at the field the plan has, not at a range's `start`.
    let text = plan_text(
        "paper-8x8",
        "[[grid]]\nparam = \"faults\"\ncombinations = [1]\n",
    )
    .replace(
        "\"fault.at_s\" = 0.8\n",
        "\"fault.at_s\" = 0.8\n\"fault.kind\" = \"derated\"\n",
    );
    let e = Plan::from_source("faults.toml", &text, &data_dir()).unwrap_err();
    assert_eq!(e.field, "grid[0].combinations", "{e}");
    assert!(e.message.contains("fraction"), "{e}");
}

#[test]
fn the_fault_settings_become_the_scenario_fault_events() {
    let body = "\"fault.kind\" = \"derated\"\n\"fault.fraction\" = 0.25\n\
                \"fault.detected\" = false\n\n[[grid]]\nparam = \"faults\"\n\
                values = [\"none\", \"3l+5r\"]\n";
    let p = plan("paper-8x8", body).unwrap_or_else(|e| panic!("{e}"));
    let scenario = |id| exec::build_inputs(&p, &p.assignment(id)).unwrap().scenario;
    assert!(scenario(0).faults.is_empty());
    let event = |wheel| FaultEvent {
        wheel,
        at_s: 0.8,
        kind: FaultKind::Derated { fraction: 0.25 },
        detected: false,
    };
    assert_eq!(scenario(1).faults, [event(4), event(9)]);
}

#[test]
fn the_plan_controller_takes_every_controller_name_and_a_reference() {
    let names: Vec<String> = CONTROLLER_NAMES
        .iter()
        .map(|(n, _)| format!("\"{n}\""))
        .collect();
    let body = format!(
        "[[grid]]\nparam = \"controller\"\nvalues = [{}]\n\n[[grid]]\nparam = \"reference\"\n\
         values = [\"paper\", \"friction-limited\"]\n\n[[grid]]\nparam = \"faults\"\n\
         values = [\"none\"]\n",
        names.join(", ")
    );
    let p = plan("paper-8x8", &body).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.run_count(), 2 * CONTROLLER_NAMES.len());
    for id in 0..p.run_count() {
        let a = p.assignment(id);
        let inputs = exec::build_inputs(&p, &a).unwrap();
        let want = DriveVariant::parse(
            a[a.len() - 3].1.as_str().unwrap(),
            a[a.len() - 2].1.as_str().unwrap(),
            None,
        )
        .unwrap();
        assert_eq!(inputs.variant, want, "run {id}");
    }
    let e = plan(
        "paper-8x8",
        "[[grid]]\nparam = \"controller\"\nvalues = [\"edrive-xyz\"]\n\n[[grid]]\n\
         param = \"faults\"\nvalues = [\"none\"]\n",
    )
    .unwrap_err();
    assert_eq!(e.field, "grid[0].values[0]", "{e}");
    assert!(e.message.contains("edrive-wls-grip"), "{e}");
}

/// A two-run fault sweep gives the rows of the same runs made directly: the scenario file
/// with the same edits and a `[[faults]]` table written out, run by the simulator.
#[test]
fn a_fault_sweep_row_is_the_direct_run_of_the_scenario_with_its_faults_table() {
    let p = plan(
        "paper-8x8",
        "[[grid]]\nparam = \"controller\"\nvalues = [\"edrive-wls\"]\n\n[[grid]]\n\
         param = \"faults\"\nvalues = [\"none\", \"3l+5r\"]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("multiaxle-sweep-faults-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let options = SweepOptions {
        out: out.clone(),
        jobs: 2,
        shard: Shard::ALL,
        max_runs: None,
        chunking: Chunking::default(),
    };
    run_sweep(&p, &options, &|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let table = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let mut rows = csv::Reader::from_reader(table.as_bytes());
    let header = rows.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    let col = |row: &csv::StringRecord, name: &str| {
        let i = header.iter().position(|h| h == name).unwrap();
        row[i].to_string()
    };

    let file = data_dir().join(STEP_STEER);
    let base = std::fs::read_to_string(&file).unwrap();
    let edited = base
        .replace("duration_s = 8.0", "duration_s = 2.0")
        .replace("hold_at_t_s = 1.0", "hold_at_t_s = 0.5")
        .replace("start_time_s = 1.0", "start_time_s = 0.5");
    assert_eq!(edited.matches("= 0.5").count(), 2, "the edits apply");
    let faults = "\n[[faults]]\nwheel = \"3l\"\nat_s = 0.8\nkind = \"zero_torque\"\n\
                  \n[[faults]]\nwheel = \"5r\"\nat_s = 0.8\nkind = \"zero_torque\"\n";
    let vehicle = Vehicle::builtin("paper-8x8").unwrap();
    let variant = DriveVariant::parse("edrive-wls", "paper", None).unwrap();
    let params = variant.apply(&controller_params(&vehicle).unwrap());
    assert_eq!(rows.len(), 2);
    let mut yaw_errors = Vec::new();
    for (row, (set, extra)) in rows.iter().zip([("none", ""), ("3l+5r", faults)]) {
        assert_eq!(col(row, "faults"), set);
        assert_eq!(col(row, "controller"), "edrive-wls");
        let text = format!("{edited}{extra}");
        let sc = Scenario::from_source(&file.display().to_string(), &text, file.parent().unwrap())
            .unwrap();
        assert_eq!(sc.faults.len(), if extra.is_empty() { 0 } else { 2 });
        let s = run_with_params(
            &sc,
            &vehicle,
            &params,
            variant.kind,
            &RunOptions::default(),
            &mut |_| {},
        )
        .unwrap()
        .summary;
        assert_eq!(s.outcome, Outcome::Completed);
        assert_eq!(col(row, "status"), "completed");
        for (name, x) in [
            ("simulated_s", s.simulated_s),
            ("max_yaw_rate_error_radps", s.max_yaw_rate_error_radps),
            ("rms_yaw_rate_error_radps", s.rms_yaw_rate_error_radps),
            ("max_abs_sideslip_rad", s.max_abs_sideslip_rad),
            ("min_speed_mps", s.min_speed_mps),
            ("max_speed_mps", s.max_speed_mps),
            ("peak_lateral_accel_mps2", s.peak_lateral_accel_mps2),
            ("total_friction_work_j", s.total_friction_work_j),
        ] {
            let got: f64 = col(row, name).parse().unwrap();
            assert_eq!(got.to_bits(), x.to_bits(), "{set}: {name} {got} vs {x}");
        }
        yaw_errors.push(s.rms_yaw_rate_error_radps);
    }
    // The faults acted: two dead motors in the turn change the yaw tracking.
    assert_ne!(yaw_errors[0], yaw_errors[1]);
}
