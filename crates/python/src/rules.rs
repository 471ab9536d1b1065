//! The package's decisions that need no Python, kept apart so that `cargo test` checks them
//! without an interpreter: the controller-name check, the argument checks, the merge of
//! overrides, the built-in scenarios and the wording of the errors. The bindings turn each
//! `Err(message)` into a `ValueError`.

use std::path::Path;

use multiaxle_sim::assemble::{DriveVariant, CONTROLLER_NAMES, REFERENCE_NAMES};
use multiaxle_sim::run::{FailureKind, Outcome, RunOptions, MIN_PLANT_STEP_S};
use multiaxle_sim::signals::wheel_label;
use multiaxle_sim::{InputError, Status};
use multiaxle_vehicle::FileError;

mod shipped {
    include!(concat!(env!("OUT_DIR"), "/scenarios.rs"));
}

/// The controller names `controller=` accepts: those of the simulator
/// ([`CONTROLLER_NAMES`]: `edrive`, `edrive-wls`, `edrive-wls-grip`, `edrive-wear`, `mdrive`),
/// so that the package, the CLI and sweeps know the same controllers.
pub fn controller_names() -> Vec<&'static str> {
    CONTROLLER_NAMES.iter().map(|(n, _)| *n).collect()
}

/// The reference names `reference=` accepts ([`REFERENCE_NAMES`]).
pub fn reference_names() -> Vec<&'static str> {
    REFERENCE_NAMES.to_vec()
}

/// The controller called `name` with reference model `reference` and, for `edrive-wear`,
/// wear weight `wear_weight` \[–\]; or a message naming the argument and listing the names.
pub fn controller(
    name: &str,
    reference: &str,
    wear_weight: Option<f64>,
) -> Result<DriveVariant, String> {
    DriveVariant::parse(name, reference, wear_weight).map_err(|e| {
        let arg = if !controller_names().contains(&name) {
            "controller"
        } else if !REFERENCE_NAMES.contains(&reference) {
            "reference"
        } else {
            "wear_weight"
        };
        format!("{arg}: {e}")
    })
}

/// Run options from the keyword arguments; `plant_step_s` \[s\] is checked as the CLI checks
/// `--plant-step` (the simulation checks the rest: the smallest step, that it divides the
/// sample periods, and the vehicle's fastest mode).
pub fn run_options(plant_step_s: Option<f64>) -> Result<RunOptions, String> {
    if let Some(h) = plant_step_s {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "plant_step_s: must be a positive number of seconds (at least \
                 {MIN_PLANT_STEP_S}), got {h}"
            ));
        }
    }
    Ok(RunOptions {
        plant_step_s,
        ..RunOptions::default()
    })
}

/// The name of a failure kind, as `summary.json` writes it (`spin`, `left_course`,
/// `non_finite`).
pub fn failure_name(kind: FailureKind) -> &'static str {
    match kind {
        FailureKind::Spin => "spin",
        FailureKind::LeftCourse => "left_course",
        FailureKind::NonFinite => "non_finite",
    }
}

/// `Simulation.status`: `running`, `completed` or the failure's name.
pub fn status_name(status: &Status) -> &'static str {
    match status {
        Status::Running => "running",
        Status::Ended(Outcome::Completed) => "completed",
        Status::Ended(Outcome::Stopped { .. }) => "stopped",
        Status::Ended(Outcome::Failed { kind, .. }) => failure_name(*kind),
    }
}

/// A refused `step_with` input in the Python argument names (`steer`, `torques`), with the
/// wheel's label; the simulation has not advanced. `InputError::Ended` is the one that is
/// not about the values (a `RuntimeError` in Python).
pub fn input_error_message(e: &InputError) -> String {
    let kept = "the simulation did not advance";
    match e {
        InputError::SteerNotFinite(v) => {
            format!("step_with: steer = {v} rad is not finite; {kept}")
        }
        InputError::TorqueCount { given, wheels } => format!(
            "step_with: {given} torques given; the vehicle has {wheels} wheels (1l, 1r, 2l, …); \
             {kept}"
        ),
        InputError::TorqueNotFinite { wheel, value } => format!(
            "step_with: torques[{wheel}] (wheel {}) = {value} N·m is not finite; {kept}",
            wheel_label(*wheel)
        ),
        InputError::Ended(Outcome::Completed) => {
            "step_with: the run has ended (completed); call finish()".into()
        }
        InputError::Ended(Outcome::Stopped { time_s }) => {
            format!("step_with: the run was stopped at t = {time_s:.3} s; call finish()")
        }
        InputError::Ended(Outcome::Failed { time_s, reason, .. }) => {
            format!("step_with: the run has ended at t = {time_s:.3} s: {reason}; call finish()")
        }
    }
}

/// A reader's error as the message the user sees. `positioned` is false for text this
/// package wrote (from a dict or with overrides): a line and column in it would point at
/// nothing the user can open.
pub fn file_error_message(mut e: FileError, positioned: bool) -> String {
    if !positioned {
        e.position = None;
    }
    e.to_string()
}

/// Merges `over` into `base`: a table merges into a table of the same name, key by key; any
/// other value replaces the field.
pub fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Names of the built-in scenarios (the repository's `scenarios/*.toml` when the package
/// was built), sorted.
pub fn scenario_names() -> Vec<&'static str> {
    shipped::SHIPPED.iter().map(|(n, _)| *n).collect()
}

/// The text of the built-in scenario `name` and the folder its relative table files are
/// read from: the folder it was built from while that exists, else the current folder.
pub fn shipped_scenario(name: &str) -> Result<(&'static str, &'static Path), String> {
    let (_, text) = shipped::SHIPPED
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| {
            format!(
                "scenario `{name}`: no such file and no built-in scenario of that name \
                 (built-ins: {})",
                scenario_names().join(", ")
            )
        })?;
    let dir = Path::new(shipped::SHIPPED_DIR);
    Ok((text, if dir.is_dir() { dir } else { Path::new(".") }))
}

/// Speeds `gains` uses without a `speeds` argument (the CLI's default) \[km/h\].
pub const DEFAULT_SPEEDS: &str = "5:120:1";
/// Most speeds one `gains` call takes (as the CLI's `--speeds` range).
pub const MAX_SPEEDS: usize = 100_001;
/// The tire `tire_curves` draws without a `tire` argument (the CLI's default).
pub const DEFAULT_TIRE: &str = "heavy-ua";
/// Vertical loads `tire_curves` uses without `fz` (the CLI's default) \[N\].
pub const DEFAULT_LOADS_N: [f64; 3] = [20_000.0, 40_000.0, 60_000.0];
/// Most vertical loads one `tire_curves` call takes (as the CLI's `--fz`).
pub const MAX_CURVE_LOADS: usize = 16;

/// `gains` speeds \[km/h\]: 1 to [`MAX_SPEEDS`] of them, each finite and > 0 (the linear
/// model divides by speed).
pub fn check_speeds(speeds_kmh: &[f64]) -> Result<(), String> {
    if speeds_kmh.is_empty() || speeds_kmh.len() > MAX_SPEEDS {
        return Err(format!(
            "speeds: between 1 and {MAX_SPEEDS} speeds, got {}",
            speeds_kmh.len()
        ));
    }
    match speeds_kmh.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        Some(i) => Err(format!(
            "speeds[{i}] = {}: every speed must be a number > 0 km/h (the linear model divides \
             by speed)",
            speeds_kmh[i]
        )),
        None => Ok(()),
    }
}

/// `tire_curves` loads \[N\] and friction \[–\], checked as the CLI checks `--fz` and `--mu`.
pub fn check_curve_inputs(fz_n: &[f64], mu: f64) -> Result<(), String> {
    if fz_n.is_empty() {
        return Err("fz: give at least one load [N]".into());
    }
    if fz_n.len() > MAX_CURVE_LOADS {
        return Err(format!(
            "fz: at most {MAX_CURVE_LOADS} loads, got {}",
            fz_n.len()
        ));
    }
    if let Some(i) = fz_n.iter().position(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(format!(
            "fz[{i}] = {}: every load must be a number > 0 N",
            fz_n[i]
        ));
    }
    if !(mu.is_finite() && mu > 0.0 && mu <= 1.5) {
        return Err(format!("mu: must be in (0, 1.5], got {mu}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_controller_name_is_the_simulators_variant_of_that_name() {
        assert_eq!(
            controller_names(),
            [
                "edrive",
                "edrive-wls",
                "edrive-wls-grip",
                "edrive-wear",
                "mdrive"
            ]
        );
        for n in controller_names() {
            for r in reference_names() {
                assert_eq!(controller(n, r, None), DriveVariant::parse(n, r, None));
            }
        }
        let e = controller("both", "paper", None).unwrap_err();
        assert_eq!(
            e,
            "controller: unknown controller `both`; one of edrive, edrive-wls, \
             edrive-wls-grip, edrive-wear, mdrive"
        );
        let e = controller("edrive", "iso", None).unwrap_err();
        assert!(e.starts_with("reference: unknown reference `iso`"), "{e}");
        let e = controller("edrive", "paper", Some(0.5)).unwrap_err();
        assert!(
            e.starts_with("wear_weight: a wear weight applies to edrive-wear only"),
            "{e}"
        );
        let e = controller("edrive-wear", "paper", Some(-1.0)).unwrap_err();
        assert!(e.starts_with("wear_weight: "), "{e}");
    }

    #[test]
    fn a_plant_step_must_be_a_positive_number() {
        assert_eq!(run_options(Some(0.001)).unwrap().plant_step_s, Some(0.001));
        assert_eq!(run_options(None).unwrap().plant_step_s, None);
        for bad in [0.0, -0.002, f64::NAN, f64::INFINITY] {
            let e = run_options(Some(bad)).unwrap_err();
            assert!(
                e.starts_with("plant_step_s: must be a positive number"),
                "{e}"
            );
        }
    }

    #[test]
    fn input_errors_name_the_python_argument_and_the_wheel() {
        let e = InputError::TorqueNotFinite {
            wheel: 5,
            value: f64::NAN,
        };
        assert_eq!(
            input_error_message(&e),
            "step_with: torques[5] (wheel 3r) = NaN N·m is not finite; the simulation did not \
             advance"
        );
        let e = InputError::TorqueCount {
            given: 4,
            wheels: 16,
        };
        assert!(input_error_message(&e)
            .starts_with("step_with: 4 torques given; the vehicle has 16 wheels"));
        let e = InputError::SteerNotFinite(f64::NEG_INFINITY);
        assert!(input_error_message(&e).starts_with("step_with: steer = -inf rad is not finite"));
        let e = InputError::Ended(Outcome::Failed {
            kind: FailureKind::Spin,
            time_s: 2.0361,
            reason: "the vehicle spun".into(),
        });
        assert_eq!(
            input_error_message(&e),
            "step_with: the run has ended at t = 2.036 s: the vehicle spun; call finish()"
        );
    }

    #[test]
    fn statuses_use_the_summary_names() {
        assert_eq!(status_name(&Status::Running), "running");
        assert_eq!(status_name(&Status::Ended(Outcome::Completed)), "completed");
        for (kind, name) in [
            (FailureKind::Spin, "spin"),
            (FailureKind::LeftCourse, "left_course"),
            (FailureKind::NonFinite, "non_finite"),
        ] {
            // The same spelling as summary.json's outcome.kind.
            assert_eq!(serde_json::to_value(kind).unwrap(), name);
            let failed = Outcome::Failed {
                kind,
                time_s: 1.0,
                reason: String::new(),
            };
            assert_eq!(status_name(&Status::Ended(failed)), name);
        }
    }

    #[test]
    fn a_dict_merges_into_its_table_and_anything_else_replaces() {
        let mut base: toml::Table =
            toml::from_str("a = 1\n[road]\nmu = 0.4\nsplit = true\n[m]\nkind = \"x\"\n").unwrap();
        let over: toml::Table = toml::from_str("a = 2\nm = 3\n[road]\nmu = 0.8\n").unwrap();
        merge(&mut base, over);
        let want: toml::Table =
            toml::from_str("a = 2\nm = 3\n[road]\nmu = 0.8\nsplit = true\n").unwrap();
        assert_eq!(base, want);
    }

    #[test]
    fn a_written_text_loses_its_position_and_keeps_the_field() {
        let e = FileError::at(
            "<dict>",
            "x = 1\n[body]\nmas_kg = 1\n",
            "body.mas_kg",
            "unknown",
        );
        assert_eq!(e.position, Some((3, 1)));
        assert_eq!(
            file_error_message(e.clone(), true),
            "<dict>:3:1: field `body.mas_kg`: unknown"
        );
        assert_eq!(
            file_error_message(e, false),
            "<dict>: field `body.mas_kg`: unknown"
        );
    }

    #[test]
    fn every_shipped_scenario_file_is_a_built_in_with_its_text() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        let names: Vec<String> = files
            .iter()
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(scenario_names(), names);
        for (f, n) in files.iter().zip(&names) {
            let (text, base) = shipped_scenario(n).unwrap();
            assert_eq!(text, std::fs::read_to_string(f).unwrap(), "{n}");
            assert_eq!(base.canonicalize().unwrap(), dir.canonicalize().unwrap());
        }
        let e = shipped_scenario("dlc").unwrap_err();
        assert!(
            e.contains("no built-in scenario") && e.contains("dlc-80kmh-mu04"),
            "{e}"
        );
    }

    #[test]
    fn curve_and_speed_inputs_are_checked_as_the_cli_checks_them() {
        assert!(check_curve_inputs(&DEFAULT_LOADS_N, 0.8).is_ok());
        assert_eq!(
            check_curve_inputs(&[], 0.8).unwrap_err(),
            "fz: give at least one load [N]"
        );
        assert_eq!(
            check_curve_inputs(&[1.0; 17], 0.8).unwrap_err(),
            "fz: at most 16 loads, got 17"
        );
        assert_eq!(
            check_curve_inputs(&[1.0, -1.0], 0.8).unwrap_err(),
            "fz[1] = -1: every load must be a number > 0 N"
        );
        assert_eq!(
            check_curve_inputs(&[1.0], 1.6).unwrap_err(),
            "mu: must be in (0, 1.5], got 1.6"
        );
        assert!(check_speeds(&[5.0, 120.0]).is_ok());
        assert!(check_speeds(&[]).is_err());
        assert!(check_speeds(&[10.0, f64::NAN])
            .unwrap_err()
            .starts_with("speeds[1] = NaN"));
    }
}
