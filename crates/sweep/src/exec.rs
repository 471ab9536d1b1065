//! One run of a plan: its inputs built from the base files and its settings, the closed-loop
//! run, and its row of the results table.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use multiaxle_control::fuzzy::{FuzzyConfig, FuzzyVariable, Membership, MAX_SETS};
use multiaxle_control::ControllerParams;
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::{controller_params, DriveVariant};
use multiaxle_sim::run::{run_recorded, ControllerKind, FailureKind, Outcome, RunOptions, Summary};
use multiaxle_sim::DesignCache;
use multiaxle_vehicle::Vehicle;

use crate::plan::{show, Param, Plan, Target};

/// Everything one run needs.
pub struct Inputs {
    /// The vehicle with the run's settings.
    pub vehicle: Vehicle,
    /// The scenario with the run's settings.
    pub scenario: Scenario,
    /// Which drive (`variant.kind`).
    pub controller: ControllerKind,
    /// The controller as named in the plan: the drive, the E-drive's allocation and its
    /// reference model.
    pub variant: DriveVariant,
    /// `None`: the fuzzy weight a; `Some(a)`: a fixed weight a \[–\].
    pub fixed_weight: Option<f64>,
}

/// The metric columns of the results table, after the input columns.
pub const METRIC_COLUMNS: &[&str] = &[
    "status",
    "failure",
    "fail_time_s",
    "reason",
    "simulated_s",
    "max_yaw_rate_error_radps",
    "rms_yaw_rate_error_radps",
    "max_abs_sideslip_rad",
    "max_sideslip_error_rad",
    "rms_sideslip_error_rad",
    "max_lateral_error_m",
    "rms_lateral_error_m",
    "cones_hit",
    "min_speed_mps",
    "max_speed_mps",
    "peak_lateral_accel_mps2",
    "total_friction_work_j",
    "step_response_time_s",
    "step_overshoot_pct",
    "step_yaw_gain_per_s",
    "sine_ratio_1_00_s",
    "sine_ratio_1_75_s",
];

/// The header of the results table of `plan`: `run_id`, `sample`, `controller`, the varied
/// parameters in plan order, then [`METRIC_COLUMNS`].
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h = vec!["run_id".to_string(), "sample".into(), "controller".into()];
    h.extend(
        plan.varied()
            .into_iter()
            .filter(|p| p.target != Target::Controller)
            .map(|p| p.name.clone()),
    );
    h.extend(METRIC_COLUMNS.iter().map(|s| s.to_string()));
    h
}

/// Sets the field at dotted `path` (`body.mass_kg`, `axles[2].track_m`) of `table`, creating
/// missing tables on the way; an array element must exist.
fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let segments: Vec<&str> = path.split('.').collect();
    let mut here = table;
    for (i, seg) in segments.iter().enumerate() {
        let last = i + 1 == segments.len();
        let (key, index) = match seg.split_once('[') {
            Some((k, rest)) => {
                let idx: usize = rest
                    .strip_suffix(']')
                    .and_then(|n| n.parse().ok())
                    .ok_or_else(|| format!("`{path}`: bad index in `{seg}`"))?;
                (k, Some(idx))
            }
            None => (*seg, None),
        };
        match index {
            None if last => {
                here.insert(key.to_string(), value);
                return Ok(());
            }
            None => {
                let entry = here
                    .entry(key.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                here = entry
                    .as_table_mut()
                    .ok_or_else(|| format!("`{path}`: `{key}` is not a table"))?;
            }
            Some(idx) => {
                let arr = here
                    .get_mut(key)
                    .and_then(toml::Value::as_array_mut)
                    .ok_or_else(|| format!("`{path}`: `{key}` is not an array"))?;
                let len = arr.len();
                let slot = arr
                    .get_mut(idx)
                    .ok_or_else(|| format!("`{path}`: `{key}` has {len} elements"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                here = slot
                    .as_table_mut()
                    .ok_or_else(|| format!("`{path}`: `{key}[{idx}]` is not a table"))?;
            }
        }
    }
    Ok(())
}

fn parse_table(label: &str, text: &str) -> Result<toml::Table, String> {
    text.parse::<toml::Table>()
        .map_err(|e| format!("{label}: not valid TOML: {}", e.message()))
}

/// Builds the inputs of a run from `plan`'s base files and the settings `assignment` (in
/// order: a later setting of the same field wins).
pub fn build_inputs(plan: &Plan, assignment: &[(Param, toml::Value)]) -> Result<Inputs, String> {
    let mut vehicle_edits = Vec::new();
    let mut scenario_edits: Vec<(&str, toml::Value)> = Vec::new();
    let mut controller = "edrive";
    let mut reference = "paper";
    let mut fixed_weight = None;
    let mut fault_set: Option<&str> = None;
    let mut fault_fields = toml::Table::new();
    for (p, v) in assignment {
        match &p.target {
            // The plan checked that these are strings of the right names.
            Target::Controller => controller = v.as_str().unwrap_or(controller),
            Target::Reference => reference = v.as_str().unwrap_or(reference),
            Target::Fuzzy => {
                fixed_weight = match v {
                    toml::Value::Float(a) => Some(*a),
                    toml::Value::Integer(a) => Some(*a as f64),
                    _ => None,
                }
            }
            Target::SpeedKmh => {
                scenario_edits.push(("initial_speed_kmh", v.clone()));
                scenario_edits.push(("target_speed_kmh", v.clone()));
            }
            Target::Mu => scenario_edits.push(("road.mu", v.clone())),
            Target::Faults => fault_set = v.as_str(),
            Target::Fault(f) => {
                fault_fields.insert(f.key().into(), v.clone());
            }
            Target::Vehicle(path) => vehicle_edits.push((path.as_str(), v)),
            Target::Scenario(path) => scenario_edits.push((path.as_str(), v.clone())),
        }
    }
    let variant = DriveVariant::parse(controller, reference, None)?;
    let vehicle = {
        let src = &plan.vehicle;
        if vehicle_edits.is_empty() {
            Vehicle::from_source(&src.label, &src.text, &src.base_dir)
        } else {
            let mut t = parse_table(&src.label, &src.text)?;
            for (path, v) in vehicle_edits {
                set_path(&mut t, path, v.clone())?;
            }
            let text = toml::to_string(&t).map_err(|e| e.to_string())?;
            Vehicle::from_source(&src.label, &text, &src.base_dir)
        }
        .map_err(|e| e.to_string())?
    };
    if let Some(set) = fault_set {
        let events = fault_events(set, &fault_fields, 2 * vehicle.axles.len())?;
        scenario_edits.push(("faults", events));
    }
    let scenario = {
        let src = &plan.scenario;
        if scenario_edits.is_empty() {
            Scenario::from_source(&src.label, &src.text, &src.base_dir)
        } else {
            let mut t = parse_table(&src.label, &src.text)?;
            for (path, v) in scenario_edits {
                set_path(&mut t, path, v)?;
            }
            let text = toml::to_string(&t).map_err(|e| e.to_string())?;
            Scenario::from_source(&src.label, &text, &src.base_dir)
        }
        .map_err(|e| e.to_string())?
    };
    Ok(Inputs {
        vehicle,
        scenario,
        controller: variant.kind,
        variant,
        fixed_weight,
    })
}

/// The scenario's `[[faults]]` array for fault set `set` on a vehicle of `wheels` wheels: one
/// event per wheel, each with the `fault.*` fields of the run (the scenario reader then
/// checks them as it checks a file's).
fn fault_events(set: &str, fields: &toml::Table, wheels: usize) -> Result<toml::Value, String> {
    let indices = crate::plan::parse_fault_set(set)?;
    if !indices.is_empty() && !fields.contains_key("at_s") {
        return Err(format!(
            "fault set `{set}` needs `fault.at_s`, the time of its faults [s]"
        ));
    }
    let mut events = Vec::with_capacity(indices.len());
    for w in indices {
        let label = multiaxle_sim::signals::wheel_label(w);
        if w >= wheels {
            return Err(format!(
                "fault set `{set}`: wheel `{label}` is not on the vehicle, which has {} axles \
                 (wheels 1l to {}r)",
                wheels / 2,
                wheels / 2
            ));
        }
        let mut e = toml::Table::new();
        e.insert("wheel".into(), toml::Value::String(label));
        e.insert("kind".into(), toml::Value::String("zero_torque".into()));
        e.extend(fields.iter().map(|(k, v)| (k.clone(), v.clone())));
        events.push(toml::Value::Table(e));
    }
    Ok(toml::Value::Array(events))
}

/// A fuzzy table whose single rule always fires one set symmetric about `a` \[–\], so the
/// centroid, and hence the feed-forward weight, is `a` whatever r12 and the speed: the
/// controller without its fuzzy blending ("fuzzy off"), as an ordinary `ControllerParams`.
pub fn fixed_weight_fuzzy(a: f64) -> FuzzyConfig {
    FuzzyConfig {
        r12: FuzzyVariable::new(-1.0, 1.0, &[Membership::trapezoid(-1.0, -1.0, 1.0, 1.0)]),
        speed_kmh: FuzzyVariable::new(0.0, 1.0e6, &[Membership::trapezoid(0.0, 0.0, 1.0e6, 1.0e6)]),
        weight: FuzzyVariable::new(
            a - 0.5,
            a + 0.5,
            &[Membership::triangle(a - 0.5, a, a + 0.5)],
        ),
        rules: [[0u8; MAX_SETS]; MAX_SETS],
        fallback: a,
    }
}

/// The controller parameters of a run: the vehicle file's, with the plan's allocation and
/// reference and the fixed weight if asked.
pub fn params_of(inputs: &Inputs) -> Result<ControllerParams, String> {
    let mut p = inputs
        .variant
        .apply(&controller_params(&inputs.vehicle).map_err(|e| e.to_string())?);
    if let Some(a) = inputs.fixed_weight {
        p.upper.fuzzy = fixed_weight_fuzzy(a);
    }
    Ok(p)
}

/// The result of one run, before it becomes a row.
enum RunEnd {
    Ran(Box<Summary>),
    Error(String),
    Panic(String),
}

fn run_one(
    plan: &Plan,
    assignment: &[(Param, toml::Value)],
    cache: Option<&Arc<DesignCache>>,
) -> RunEnd {
    let inputs = match build_inputs(plan, assignment) {
        Ok(i) => i,
        Err(e) => return RunEnd::Error(e),
    };
    let params = match params_of(&inputs) {
        Ok(p) => p,
        Err(e) => return RunEnd::Error(e),
    };
    // A bug in the simulator for one odd combination must not end a sweep of thousands of
    // runs: the panic becomes that run's row.
    // The store keeps summaries only: no time series is recorded (`()`).
    let r = catch_unwind(AssertUnwindSafe(|| {
        run_recorded(
            &inputs.scenario,
            &inputs.vehicle,
            &params,
            inputs.controller,
            &RunOptions {
                design_cache: cache.cloned(),
                ..RunOptions::default()
            },
            (),
            &mut |_| {},
        )
    }));
    match r {
        Ok(Ok(res)) => RunEnd::Ran(Box::new(res.summary)),
        Ok(Err(e)) => RunEnd::Error(e.to_string()),
        Err(payload) => RunEnd::Panic(panic_message(&*payload)),
    }
}

/// The message of a caught panic.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

fn failure_name(kind: FailureKind) -> &'static str {
    match kind {
        FailureKind::Spin => "spin",
        FailureKind::LeftCourse => "left_course",
        FailureKind::NonFinite => "non_finite",
    }
}

fn num(x: f64) -> String {
    format!("{x}")
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// Runs run `id` of `plan` and returns its row of the results table as one CSV line with its
/// newline. Deterministic: the same plan and id give the same bytes.
pub fn execute(plan: &Plan, id: usize) -> String {
    execute_with(plan, id, None)
}

/// [`execute`] with the driver's gain designs shared through `cache` with the other runs
/// that use it (the runs of a sweep: they are of one vehicle, so most designs repeat). The
/// same bytes as [`execute`]: a cached design is bit for bit a fresh one.
pub fn execute_cached(plan: &Plan, id: usize, cache: &Arc<DesignCache>) -> String {
    execute_with(plan, id, Some(cache))
}

fn execute_with(plan: &Plan, id: usize, cache: Option<&Arc<DesignCache>>) -> String {
    let assignment = plan.assignment(id);
    let controller = assignment
        .iter()
        .rev()
        .find(|(p, _)| p.target == Target::Controller)
        .map(|(_, v)| show(v))
        .unwrap_or_else(|| "edrive".into());
    let mut fields = vec![
        id.to_string(),
        plan.sample_index(id).to_string(),
        controller,
    ];
    // The varied settings are the last ones of the assignment, in column order.
    let varied = &assignment[plan.fixed.len()..];
    fields.extend(
        varied
            .iter()
            .filter(|(p, _)| p.target != Target::Controller)
            .map(|(_, v)| show(v)),
    );
    let empty_metrics = |status: &str, reason: String| {
        let mut m = vec![status.to_string(), String::new(), String::new(), reason];
        m.resize(METRIC_COLUMNS.len(), String::new());
        m
    };
    let metrics = match run_one(plan, &assignment, cache) {
        RunEnd::Error(e) => empty_metrics("error", e),
        RunEnd::Panic(e) => empty_metrics("panic", e),
        RunEnd::Ran(s) => {
            let (status, kind, time, reason) = match &s.outcome {
                Outcome::Completed => ("completed", "", String::new(), String::new()),
                Outcome::Stopped { time_s } => ("stopped", "", num(*time_s), String::new()),
                Outcome::Failed {
                    kind,
                    time_s,
                    reason,
                } => ("failed", failure_name(*kind), num(*time_s), reason.clone()),
            };
            let step = s.step_response.as_ref();
            let sine = s.sine_with_dwell.as_ref();
            vec![
                status.to_string(),
                kind.to_string(),
                time,
                reason,
                num(s.simulated_s),
                num(s.max_yaw_rate_error_radps),
                num(s.rms_yaw_rate_error_radps),
                num(s.max_abs_sideslip_rad),
                num(s.max_sideslip_error_rad),
                num(s.rms_sideslip_error_rad),
                opt(s.max_lateral_error_m),
                opt(s.rms_lateral_error_m),
                s.cones_hit.len().to_string(),
                num(s.min_speed_mps),
                num(s.max_speed_mps),
                num(s.peak_lateral_accel_mps2),
                num(s.total_friction_work_j),
                opt(step.map(|x| x.response_time_s)),
                opt(step.map(|x| x.overshoot_pct)),
                opt(step.map(|x| x.steady_yaw_gain_per_s)),
                opt(sine.map(|x| x.ratio_at_1_00_s)),
                opt(sine.map(|x| x.ratio_at_1_75_s)),
            ]
        }
    };
    fields.extend(metrics);
    csv_line(&fields)
}

/// One CSV line (RFC 4180 quoting, `\n` ending). Newlines inside a field become spaces, so
/// that every row is exactly one line and a table can be split into rows by lines.
pub fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let clean: Vec<String> = fields
        .iter()
        .map(|f| f.replace(['\r', '\n'], " "))
        .collect();
    // Writing to a Vec cannot fail; an error would only drop the row's content, which the
    // resume check then sees as a missing row.
    let _ = w.write_record(&clean);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use multiaxle_control::fuzzy::FuzzyEngine;

    #[test]
    fn the_fixed_weight_table_gives_its_weight_everywhere() {
        for a in [0.0, 0.3, 0.5, 1.0] {
            let e = FuzzyEngine::new(fixed_weight_fuzzy(a)).unwrap();
            for r12 in [-3.0, -1.0, 0.0, 0.7, 1.0] {
                for v in [0.0, 40.0, 120.0, 500.0] {
                    let w = e.evaluate(r12, v);
                    assert!((w - a).abs() < 1e-12, "a {a} r12 {r12} v {v}: {w}");
                }
            }
        }
    }

    #[test]
    fn set_path_edits_nested_fields_and_array_elements() {
        let mut t: toml::Table = "[body]\nmass_kg = 1.0\n[[axles]]\ntrack_m = 2.0\n"
            .parse()
            .unwrap();
        set_path(&mut t, "body.mass_kg", toml::Value::Float(5.0)).unwrap();
        set_path(&mut t, "axles[0].track_m", toml::Value::Float(3.0)).unwrap();
        set_path(&mut t, "controller.sample_time_s", toml::Value::Float(0.02)).unwrap();
        assert_eq!(t["body"]["mass_kg"].as_float(), Some(5.0));
        assert_eq!(t["axles"][0]["track_m"].as_float(), Some(3.0));
        assert_eq!(t["controller"]["sample_time_s"].as_float(), Some(0.02));
        assert!(set_path(&mut t, "axles[3].track_m", toml::Value::Float(3.0)).is_err());
        assert!(set_path(&mut t, "body.mass_kg.x", toml::Value::Float(3.0)).is_err());
    }

    #[test]
    fn csv_lines_quote_and_stay_on_one_line() {
        let l = csv_line(&["1".into(), "a, b".into(), "x\ny".into()]);
        assert_eq!(l, "1,\"a, b\",x y\n");
    }
}
