//! Beyond the paper: the optimal and wear-aware allocations and the friction-limited reference
//! beside the paper's controller, on the lane change and the six step steers, the wear
//! trade-off, and the motor-fault study (every single and every pair of failed motors at the
//! start of the lane change, for the paper's rules and the optimal allocation).

use std::fmt::Write as _;
use std::sync::Arc;

use multiaxle_scenario::{FaultEvent, FaultKind, Scenario};
use multiaxle_sim::assemble::{controller_params, DriveVariant};
use multiaxle_sim::run::{run_with_params, Outcome, Summary};
use multiaxle_sim::signals::wheel_label;
use multiaxle_sim::DesignCache;
use multiaxle_vehicle::Vehicle;

use crate::experiments::{DlcRun, ExperimentError, Experiments};
use crate::html::{table, Section};
use crate::jobs::run_jobs;
use crate::{csv_field, f2, f3, outcome_text, Writer};
use multiaxle_output::OutputError;
use multiaxle_report::plot::{Chart, Series};

/// The controllers compared: (label, controller name, reference name).
const VARIANTS: [(&str, &str, &str); 8] = [
    ("paper rules, paper reference", "edrive", "paper"),
    (
        "paper rules, friction-limited reference",
        "edrive",
        "friction-limited",
    ),
    ("optimal (WLS), paper reference", "edrive-wls", "paper"),
    (
        "optimal (WLS), friction-limited reference",
        "edrive-wls",
        "friction-limited",
    ),
    // The same WLS bounded by motor and whole grip instead of the friction ellipse, so that
    // the report shows what the bound choice does (issue 12).
    (
        "optimal (WLS), whole-grip bound, paper reference",
        "edrive-wls-grip",
        "paper",
    ),
    (
        "optimal (WLS), whole-grip bound, friction-limited reference",
        "edrive-wls-grip",
        "friction-limited",
    ),
    ("wear-aware WLS, paper reference", "edrive-wear", "paper"),
    (
        "wear-aware WLS, friction-limited reference",
        "edrive-wear",
        "friction-limited",
    ),
];

/// Wear weights of the trade-off curve \[–\] (0: the plain WLS).
const WEAR_WEIGHTS: [f64; 6] = [0.0, 0.01, 0.1, 1.0, 10.0, 100.0];

/// The allocations of the fault study: (label, controller name).
const FAULT_ALLOCATIONS: [(&str, &str); 2] =
    [("paper rules", "edrive"), ("optimal (WLS)", "edrive-wls")];

/// A fault run may have at most this multiple of its fault-free run's max lateral error to
/// count as handled (the target) \[–\].
pub const FAULT_ERROR_FACTOR: f64 = 1.5;

/// One run of the study.
#[derive(Clone, Debug)]
struct Job {
    /// Which table it belongs to and its row label.
    group: Group,
    scenario: Scenario,
    variant: DriveVariant,
}

#[derive(Clone, Debug, PartialEq)]
enum Group {
    Compare {
        case: String,
        label: &'static str,
    },
    Wear {
        weight: f64,
    },
    Fault {
        allocation: &'static str,
        wheels: Vec<usize>,
    },
}

/// What the study found.
#[derive(Clone, Debug)]
pub struct AllocationStudy {
    compare: Vec<(String, &'static str, Summary)>,
    wear: Vec<(f64, Summary)>,
    faults: Vec<(&'static str, Vec<usize>, Summary)>,
    fault_time_s: f64,
}

fn variant(
    name: &str,
    reference: &str,
    wear: Option<f64>,
) -> Result<DriveVariant, ExperimentError> {
    DriveVariant::parse(name, reference, wear).map_err(ExperimentError::Input)
}

/// The lane change with every motor in `wheels` failed (zero torque, told to the controller)
/// from `at_s` on.
fn with_faults(dlc: &Scenario, wheels: &[usize], at_s: f64) -> Scenario {
    let mut s = dlc.clone();
    s.faults = wheels
        .iter()
        .map(|&wheel| FaultEvent {
            wheel,
            at_s,
            kind: FaultKind::ZeroTorque,
            detected: true,
        })
        .collect();
    s
}

/// When the lane change starts \[s\]: the first sample at which the fault-free E-drive is
/// 5 cm off its initial line, from the default-driver lane change the experiments ran.
fn lane_change_start_s(dlc: &DlcRun) -> Result<f64, ExperimentError> {
    let ts = &dlc.edrive.timeseries;
    let (t, y) = (
        ts.column("t_s").unwrap_or_default(),
        ts.column("y_m").unwrap_or_default(),
    );
    let y0 = y.first().copied().unwrap_or(0.0);
    t.iter()
        .zip(&y)
        .find(|(_, y)| (*y - y0).abs() > 0.05)
        .map(|(t, _)| *t)
        .ok_or_else(|| ExperimentError::Input("the lane change never leaves its line".into()))
}

fn jobs(vehicle: &Vehicle, ex: &Experiments) -> Result<(Vec<Job>, f64), ExperimentError> {
    let default_run = ex.dlc.iter().find(|d| d.default_driver).ok_or_else(|| {
        ExperimentError::Input("the default-driver lane change is missing".into())
    })?;
    let dlc = default_run.variant.scenario(&ex.dlc_scenario);
    let mut jobs = Vec::new();
    let cases = std::iter::once(("DLC 80 km/h μ 0.4".to_string(), dlc.clone())).chain(
        ex.steps.iter().map(|c| {
            (
                format!("step {} km/h μ {}", c.speed_kmh, c.mu),
                c.scenario.clone(),
            )
        }),
    );
    for (case, scenario) in cases {
        for (label, name, reference) in VARIANTS {
            jobs.push(Job {
                group: Group::Compare {
                    case: case.clone(),
                    label,
                },
                scenario: scenario.clone(),
                variant: variant(name, reference, None)?,
            });
        }
    }
    for w in WEAR_WEIGHTS {
        jobs.push(Job {
            group: Group::Wear { weight: w },
            scenario: dlc.clone(),
            variant: variant("edrive-wear", "paper", Some(w))?,
        });
    }
    let at = lane_change_start_s(default_run)?;
    let n = 2 * vehicle.axles.len();
    let mut sets: Vec<Vec<usize>> = vec![Vec::new()];
    sets.extend((0..n).map(|i| vec![i]));
    sets.extend((0..n).flat_map(|i| (i + 1..n).map(move |j| vec![i, j])));
    for (allocation, name) in FAULT_ALLOCATIONS {
        for wheels in &sets {
            jobs.push(Job {
                group: Group::Fault {
                    allocation,
                    wheels: wheels.clone(),
                },
                scenario: with_faults(&dlc, wheels, at),
                variant: variant(name, "paper", None)?,
            });
        }
    }
    Ok((jobs, at))
}

/// Runs the study on the vehicle of `ex` (about 300 closed-loop runs, on every core), the
/// driver's gain designs from and to `designs` (the cache the experiments filled reuses their
/// designs; a cached design is bit for bit a fresh one).
pub fn run(
    ex: &Experiments,
    designs: &Arc<DesignCache>,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<AllocationStudy, ExperimentError> {
    let vehicle = &ex.vehicle;
    let (jobs, fault_time_s) = jobs(vehicle, ex)?;
    let params = controller_params(vehicle).map_err(|e| ExperimentError::Input(e.to_string()))?;
    progress(&format!(
        "beyond the paper: {} allocation and fault runs",
        jobs.len()
    ));
    // The runs are of one vehicle and one driver: its gain designs are shared (bit for bit
    // those of a fresh design, see `jobs::shared_designs`).
    let options = crate::jobs::shared_designs(designs);
    let results = run_jobs(&jobs, 0, &|_, _| {}, &|job: &Job| {
        let p = job.variant.apply(&params);
        run_with_params(
            &job.scenario,
            vehicle,
            &p,
            job.variant.kind,
            &options,
            &mut |_| {},
        )
        .map(|r| r.summary)
        .map_err(|e| e.to_string())
    })?;
    let mut study = AllocationStudy {
        compare: Vec::new(),
        wear: Vec::new(),
        faults: Vec::new(),
        fault_time_s,
    };
    for (job, r) in jobs.into_iter().zip(results) {
        let summary = r.map_err(|message| ExperimentError::Run {
            what: format!("{:?}", job.group),
            message,
        })?;
        match job.group {
            Group::Compare { case, label } => study.compare.push((case, label, summary)),
            Group::Wear { weight } => study.wear.push((weight, summary)),
            Group::Fault { allocation, wheels } => study.faults.push((allocation, wheels, summary)),
        }
    }
    Ok(study)
}

/// How one allocation did in the fault study: (runs, handled, completed, worst ratio).
fn fault_score(study: &AllocationStudy, allocation: &str) -> (usize, usize, usize, f64) {
    let runs: Vec<&(&str, Vec<usize>, Summary)> =
        study.faults.iter().filter(|f| f.0 == allocation).collect();
    let free = runs
        .iter()
        .find(|f| f.1.is_empty())
        .and_then(|f| f.2.max_lateral_error_m)
        .unwrap_or(f64::NAN);
    let (mut handled, mut completed, mut worst) = (0, 0, 0.0_f64);
    let faulted: Vec<_> = runs.iter().filter(|f| !f.1.is_empty()).collect();
    for f in &faulted {
        let done = f.2.outcome == Outcome::Completed;
        let ratio = f.2.max_lateral_error_m.unwrap_or(f64::INFINITY) / free;
        completed += usize::from(done);
        handled += usize::from(done && ratio <= FAULT_ERROR_FACTOR);
        worst = worst.max(if done { ratio } else { f64::INFINITY });
    }
    (faulted.len(), handled, completed, worst)
}

fn wheels_text(wheels: &[usize]) -> String {
    if wheels.is_empty() {
        return "none".into();
    }
    wheels
        .iter()
        .map(|&w| wheel_label(w))
        .collect::<Vec<_>>()
        .join("+")
}

fn summary_cells(s: &Summary) -> Vec<String> {
    vec![
        outcome_text(&s.outcome),
        f3(s.max_yaw_rate_error_radps),
        f3(s.rms_yaw_rate_error_radps),
        f2(s.max_abs_sideslip_rad.to_degrees()),
        s.max_lateral_error_m.map_or("no path".into(), f2),
        format!("{:.1}", s.total_friction_work_j / 1e3),
    ]
}

/// The three allocations of the bound comparison, all with the paper's reference: the rules,
/// the WLS in the friction ellipse, the WLS in motor and whole grip (labels of [`VARIANTS`]).
const RULES: &str = VARIANTS[0].0;
const ELLIPSE: &str = VARIANTS[2].0;
const GRIP: &str = VARIANTS[4].0;

/// The cases (in study order) with the summaries of the rules, the ellipse WLS and the grip
/// WLS on each, all with the paper's reference.
fn bound_cases(study: &AllocationStudy) -> Vec<(&str, [&Summary; 3])> {
    let find = |case: &str, label: &str| {
        study
            .compare
            .iter()
            .find(|(c, l, _)| c == case && *l == label)
            .map(|(_, _, s)| s)
    };
    let mut cases: Vec<&str> = Vec::new();
    for (c, _, _) in &study.compare {
        if !cases.contains(&c.as_str()) {
            cases.push(c);
        }
    }
    cases
        .into_iter()
        .filter_map(|c| Some((c, [find(c, RULES)?, find(c, ELLIPSE)?, find(c, GRIP)?])))
        .collect()
}

/// The cases of `cases` for which `pick` holds, joined, or "none".
fn case_list(cases: &[(&str, [&Summary; 3])], pick: impl Fn(&[&Summary; 3]) -> bool) -> String {
    let v: Vec<&str> = cases
        .iter()
        .filter(|(_, s)| pick(s))
        .map(|(c, _)| *c)
        .collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// The finding on the WLS bound, from the comparison's numbers: where the whole-grip bound
/// tracks better or worse than the friction ellipse and the rules, what it costs in friction
/// work, and why the default stays the ellipse.
fn bound_text(study: &AllocationStudy) -> String {
    let cases = bound_cases(study);
    let rms = |s: &Summary| s.rms_yaw_rate_error_radps;
    let beta = |s: &Summary| s.max_abs_sideslip_rad;
    // Two runs with the same numbers: the bound never made the two WLS differ.
    let same = |s: &[&Summary; 3]| rms(s[1]) == rms(s[2]) && beta(s[1]) == beta(s[2]);
    let best_of_three = |i: usize| {
        move |s: &[&Summary; 3]| !same(s) && (0..3).all(|j| j == i || rms(s[i]) < rms(s[j]))
    };
    let grip_better = case_list(&cases, |s| !same(s) && rms(s[2]) < rms(s[1]));
    let grip_worse = case_list(&cases, |s| !same(s) && rms(s[2]) > rms(s[1]));
    let work: Vec<f64> = cases
        .iter()
        .map(|(_, s)| 100.0 * (s[2].total_friction_work_j / s[0].total_friction_work_j - 1.0))
        .filter(|x| x.is_finite())
        .collect();
    let (lo, hi) = work
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let flips = grip_better != "none" && grip_worse != "none";
    format!(
        "The bound of the optimal allocation (paper reference; rows “whole-grip bound”, controller edrive-wls-grip): with the friction ellipse a wheel at its lateral limit has no longitudinal capacity left, with the whole grip (motor and μ F_z) it keeps it. Smaller RMS yaw-rate error with the whole grip than with the ellipse: {grip_better}; larger: {grip_worse}; the same RMS error and max |β| with both bounds: {}. Best of rules, ellipse and whole grip on RMS yaw-rate error — whole grip: {}; ellipse: {}; rules: {}. Against the rules, the whole-grip bound changes the tire friction work by {} % to {} %. {}",
        case_list(&cases, same),
        case_list(&cases, best_of_three(2)),
        case_list(&cases, best_of_three(1)),
        case_list(&cases, best_of_three(0)),
        f_signed(lo),
        f_signed(hi),
        if flips {
            "Which bound is better depends on the maneuver, so the WLS default (edrive-wls) stays the friction ellipse of the issue's spec."
        } else {
            "The WLS default (edrive-wls) stays the friction ellipse of the issue's spec; the whole grip is the controller edrive-wls-grip."
        }
    )
}

/// A percentage with its sign, `+3` or `−2`, to the unit.
fn f_signed(x: f64) -> String {
    if !x.is_finite() {
        "—".into()
    } else if x < 0.0 {
        format!("−{:.0}", -x)
    } else {
        format!("+{x:.0}")
    }
}

/// The section "Beyond the paper: allocation".
pub(super) fn section(study: &AllocationStudy, w: &mut Writer) -> Result<Section, OutputError> {
    let mut csv = String::from("case,controller,outcome,max_yaw_rate_error_radps,rms_yaw_rate_error_radps,max_abs_sideslip_rad,max_lateral_error_m,total_friction_work_j\n");
    let mut rows = Vec::new();
    for (case, label, s) in &study.compare {
        let mut row = vec![case.clone(), label.to_string()];
        row.extend(summary_cells(s));
        rows.push(row);
        let _ = writeln!(
            csv,
            "{},{},{},{:e},{:e},{:e},{},{:e}",
            csv_field(case),
            csv_field(label),
            csv_field(&outcome_text(&s.outcome)),
            s.max_yaw_rate_error_radps,
            s.rms_yaw_rate_error_radps,
            s.max_abs_sideslip_rad,
            s.max_lateral_error_m
                .map_or(String::new(), |v| format!("{v:e}")),
            s.total_friction_work_j
        );
    }
    let compare_file = w.file("data/allocation_compare.csv", &csv)?;
    let header = [
        "case",
        "controller",
        "outcome",
        "max |r − r_ref| [rad/s]",
        "RMS [rad/s]",
        "max |β| [°]",
        "max lateral error [m]",
        "friction work [kJ]",
    ];
    let mut html = table(&header, &rows);

    let points: Vec<(f64, f64)> = study
        .wear
        .iter()
        .map(|(_, s)| (s.total_friction_work_j / 1e3, s.rms_yaw_rate_error_radps))
        .collect();
    let chart = Chart {
        title: "Wear-aware allocation: tracking against tire friction work (DLC 80 km/h, μ 0.4)"
            .into(),
        x_label: "total friction work of all tires [kJ]".into(),
        y_label: "RMS yaw-rate error [rad/s]".into(),
        series: vec![Series::line(
            format!(
                "wear weight {}",
                WEAR_WEIGHTS.map(|w| w.to_string()).join(", ")
            ),
            points,
        )],
        y_range: None,
    };
    let tradeoff = w.line("allocation_wear_tradeoff", &chart, "Each point is one lane change with the wear-aware allocation at one wear weight, from 0 (the plain WLS) upwards. A larger weight also lowers the drive force, so part of the saving is speed (min speed in the CSV of the comparison table).".into(), vec![compare_file.clone()])?;

    // `fault_at_s`: when the failed motors stop (empty for the fault-free run) [s].
    let mut fault_csv = String::from("allocation,failed_wheels,fault_at_s,outcome,max_lateral_error_m,max_yaw_rate_error_radps,max_abs_sideslip_rad\n");
    for (a, wheels, s) in &study.faults {
        let _ = writeln!(
            fault_csv,
            "{},{},{},{},{},{:e},{:e}",
            csv_field(a),
            wheels_text(wheels),
            if wheels.is_empty() {
                String::new()
            } else {
                format!("{:e}", study.fault_time_s)
            },
            csv_field(&outcome_text(&s.outcome)),
            s.max_lateral_error_m
                .map_or(String::new(), |v| format!("{v:e}")),
            s.max_yaw_rate_error_radps,
            s.max_abs_sideslip_rad
        );
    }
    w.file("data/allocation_faults.csv", &fault_csv)?;
    let mut fault_rows = Vec::new();
    for (label, _) in FAULT_ALLOCATIONS {
        let (n, handled, completed, worst) = fault_score(study, label);
        fault_rows.push(vec![
            label.to_string(),
            n.to_string(),
            format!(
                "{completed} ({:.0} %)",
                100.0 * completed as f64 / n.max(1) as f64
            ),
            format!(
                "{handled} ({:.0} %)",
                100.0 * handled as f64 / n.max(1) as f64
            ),
            if worst.is_finite() {
                f2(worst)
            } else {
                "∞ (a run failed)".into()
            },
        ]);
    }
    html.push_str(&table(
        &[
            "allocation",
            "fault runs",
            "completed the course",
            "completed within 1.5× the fault-free max lateral error",
            "worst max-error ratio",
        ],
        &fault_rows,
    ));
    let paragraphs = vec![
        "Not in the paper. The same E-drive controller with two other allocations of its yaw moment and drive force — box-constrained weighted least squares (Härkegård 2002) over the motor envelope and the friction ellipse, and the same with a penalty on each tire's friction power — and with a friction-limited reference (yaw-rate target bounded by 0.85 μ g / u, as production ESC does; μ from the road, which the controller is assumed to know). The M-drive is not repeated here (see Fig. 11 and Figs. 12–13).".into(),
        format!("Fault study: the 80 km/h μ 0.4 lane change with each single motor (16 runs) and every pair of motors (120 runs) giving zero torque from t = {:.2} s, the start of the lane change (the fault-free E-drive 5 cm off its line), and known to the controller from then on (fault detection is not modelled). A run counts as handled when it completes the course with a max lateral path error within {FAULT_ERROR_FACTOR}× that of the same allocation without a fault. Every run is in data/allocation_faults.csv. These are the runs of the shipped sweep plan plans/fault-study.toml (the same scenario, fault time and controllers; a test checks that both give the same numbers): rerun the study with `multiaxle sweep plans/fault-study.toml --out DIR`.", study.fault_time_s),
        bound_text(study),
    ];
    Ok(Section {
        id: "allocation".into(),
        title: "Beyond the paper: allocation".into(),
        paragraphs,
        figures: vec![tradeoff],
        html,
    })
}
