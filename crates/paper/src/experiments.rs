//! The runs behind the paper's figures (SPEC §7, §9): linear-model tables, steady-state
//! points measured on the plant, the double lane change with its driver-preview sensitivity,
//! the six step steers for tire wear and the sine with dwell. Independent runs go through a
//! small work queue on scoped threads, one per core, so the report costs about the longest
//! chain of runs rather than their sum.

use std::path::Path;
use std::sync::Arc;

use multiaxle_control::Controller;
use multiaxle_driver::InternalModel;
use multiaxle_scenario::{Maneuver, Scenario, SteeringLaw};
use multiaxle_sim::run::{
    run, run_both, Comparison, ControllerKind, Outcome, RunOptions, RunResult,
};
use multiaxle_sim::DesignCache;
use multiaxle_vehicle::Vehicle;
use multiaxle_world::Road;

use multiaxle_report::gains::{fuzzy_surface, gains_table, GainsRow};

use crate::jobs::run_jobs;

/// The scenario files the paper's experiments use, compiled in so that the report does not
/// depend on the working directory.
const DLC: (&str, &str) = (
    "scenarios/dlc-80kmh-mu04.toml",
    include_str!("../../../scenarios/dlc-80kmh-mu04.toml"),
);
const SINE: (&str, &str) = (
    "scenarios/sine-with-dwell-60kmh.toml",
    include_str!("../../../scenarios/sine-with-dwell-60kmh.toml"),
);
/// The step steers of Figs. 12–13 (speed \[km/h\], μ, file).
const STEPS: [(f64, f64, &str, &str); 6] = [
    (
        20.0,
        0.8,
        "scenarios/step-steer-20kmh-mu08.toml",
        include_str!("../../../scenarios/step-steer-20kmh-mu08.toml"),
    ),
    (
        20.0,
        0.4,
        "scenarios/step-steer-20kmh-mu04.toml",
        include_str!("../../../scenarios/step-steer-20kmh-mu04.toml"),
    ),
    (
        40.0,
        0.8,
        "scenarios/step-steer-40kmh-mu08.toml",
        include_str!("../../../scenarios/step-steer-40kmh-mu08.toml"),
    ),
    (
        60.0,
        0.8,
        "scenarios/step-steer-60kmh-mu08.toml",
        include_str!("../../../scenarios/step-steer-60kmh-mu08.toml"),
    ),
    (
        40.0,
        0.4,
        "scenarios/step-steer-40kmh-mu04.toml",
        include_str!("../../../scenarios/step-steer-40kmh-mu04.toml"),
    ),
    (
        60.0,
        0.4,
        "scenarios/step-steer-60kmh-mu04.toml",
        include_str!("../../../scenarios/step-steer-60kmh-mu04.toml"),
    ),
];

/// What to run. [`Default`] is the full set of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentOptions {
    /// Speeds of the steady-state points measured on the plant (Fig. 2) \[km/h\].
    pub plant_speeds_kmh: Vec<f64>,
    /// Settings of the E5 sensitivity runs besides the default (parameters nobody
    /// published: the driver's preview horizon and internal model, the motor size).
    pub dlc_variants: Vec<DlcVariant>,
    /// Worker threads; 0 uses every core.
    pub threads: usize,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        Self {
            plant_speeds_kmh: vec![10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0],
            dlc_variants: DlcVariant::sensitivity(),
            threads: 0,
        }
    }
}

/// Lateral acceleration the steady-state plant points aim at \[m/s²\]: 0.05 g, well inside
/// the linear range (SPEC §6 check 2 allows up to 0.1 g).
const PLANT_POINT_AY_MPS2: f64 = 0.05 * 9.806_65;
/// Largest first-axle angle of a plant point \[rad\]: SPEC §6 check 2's 1°.
const PLANT_POINT_MAX_DELTA_RAD: f64 = 1.0 * std::f64::consts::PI / 180.0;
/// Length of a steady-state plant run \[s\] and the window its steady values come from \[s\].
/// The heavy vehicle's yaw mode settles within a few seconds below 90 km/h; the drift
/// between the two halves of the window is recorded to show it did.
const PLANT_POINT_DURATION_S: f64 = 12.0;
const PLANT_POINT_WINDOW_S: f64 = 3.0;

/// One steady-state point measured on the plant (Fig. 2).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantPoint {
    /// Speed \[km/h\].
    pub speed_kmh: f64,
    /// First-axle angle held \[rad\].
    pub delta1_rad: f64,
    /// Measured steady r/δ₁ \[1/s\].
    pub yaw_gain: f64,
    /// Measured steady β/δ₁ \[–\].
    pub sideslip_gain: f64,
    /// Steady lateral acceleration \[m/s²\].
    pub ay_mps2: f64,
    /// Relative change of r between the two halves of the averaging window \[–\].
    pub yaw_drift: f64,
    /// The 2-DOF model's r/δ₁ at this speed \[1/s\].
    pub linear_yaw_gain: f64,
    /// The 2-DOF model's β/δ₁ at this speed \[–\].
    pub linear_sideslip_gain: f64,
    /// How the run ended.
    pub outcome: Outcome,
}

/// One setting of the unpublished parameters the E5 verdict may depend on, relative to the
/// defaults (the scenario's driver and the vehicle file's motors).
#[derive(Clone, Debug, PartialEq)]
pub struct DlcVariant {
    /// Short description, e.g. "preview ×0.7".
    pub label: String,
    /// The driver's preview horizon relative to the scenario's \[–\].
    pub preview_factor: f64,
    /// The optimal preview driver's internal model.
    pub internal_model: InternalModel,
    /// Peak torque and peak power of every motor relative to the vehicle file's \[–\].
    pub motor_factor: f64,
}

impl DlcVariant {
    /// The defaults: the scenario's driver, the vehicle file's motors.
    pub fn baseline() -> Self {
        Self {
            label: "default".into(),
            preview_factor: 1.0,
            internal_model: InternalModel::Vehicle,
            motor_factor: 1.0,
        }
    }

    /// The report's one-at-a-time sensitivity: preview horizon ±30 %, a driver whose model is
    /// the E-drive's reference model (its whole feed-forward delivered, which the motors
    /// cannot do at 80 km/h), motors of half and twice the size.
    pub fn sensitivity() -> Vec<Self> {
        let b = Self::baseline();
        vec![
            Self {
                label: "preview ×0.7".into(),
                preview_factor: 0.7,
                ..b.clone()
            },
            Self {
                label: "preview ×1.3".into(),
                preview_factor: 1.3,
                ..b.clone()
            },
            Self {
                label: "driver expects the E-drive's reference model".into(),
                internal_model: InternalModel::Controlled,
                ..b.clone()
            },
            Self {
                label: "motors ×0.5".into(),
                motor_factor: 0.5,
                ..b.clone()
            },
            Self {
                label: "motors ×2".into(),
                motor_factor: 2.0,
                ..b
            },
        ]
    }

    /// Whether only the preview horizon differs from the defaults.
    pub fn is_preview_only(&self) -> bool {
        self.internal_model == InternalModel::Vehicle && self.motor_factor == 1.0
    }

    /// `scenario` with this setting's driver.
    pub fn scenario(&self, scenario: &Scenario) -> Scenario {
        let mut s = scenario.clone();
        s.optimal.preview_time_s *= self.preview_factor;
        s.steering.preview_time_s *= self.preview_factor;
        s.optimal.internal_model = self.internal_model;
        s
    }

    /// `vehicle` with this setting's motors.
    pub fn vehicle(&self, vehicle: &Vehicle) -> Vehicle {
        let mut v = vehicle.clone();
        for m in v.spec.motors.values_mut() {
            m.peak_torque_nm *= self.motor_factor;
            m.peak_power_kw *= self.motor_factor;
        }
        v
    }
}

/// The double lane change of Fig. 11 with one setting.
#[derive(Clone, Debug)]
pub struct DlcRun {
    /// The setting.
    pub variant: DlcVariant,
    /// Driver preview horizon \[s\].
    pub preview_time_s: f64,
    /// Whether this is the default setting.
    pub default_driver: bool,
    /// E-drive run.
    pub edrive: RunResult,
    /// M-drive run following the E-drive's speed.
    pub mdrive: RunResult,
    /// E-drive against M-drive.
    pub comparison: Comparison,
}

/// One step steer of Figs. 12–13, both drives with their own speed procedure.
#[derive(Clone, Debug)]
pub struct StepCase {
    /// Initial speed \[km/h\].
    pub speed_kmh: f64,
    /// Road friction \[–\].
    pub mu: f64,
    /// The scenario.
    pub scenario: Scenario,
    /// E-drive run.
    pub edrive: RunResult,
    /// M-drive run.
    pub mdrive: RunResult,
}

/// Everything the report shows.
#[derive(Clone, Debug)]
pub struct Experiments {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// Linear-model and controller gains, 5–120 km/h in 1 km/h steps (Figs. 2, 5, 8).
    pub gains: Vec<GainsRow>,
    /// Speeds where G_ff1·G_ff2 changes sign, bisected to 1e-6 km/h (E2) \[km/h\].
    pub gff_sign_changes_kmh: Vec<f64>,
    /// The fuzzy surface (r12, speed \[km/h\], a) on the grid of Fig. 7.
    pub fuzzy: Vec<(f64, f64, f64)>,
    /// Steady-state points measured on the plant (Fig. 2).
    pub plant_points: Vec<PlantPoint>,
    /// The DLC scenario.
    pub dlc_scenario: Scenario,
    /// The DLC runs; the first is the scenario's own driver.
    pub dlc: Vec<DlcRun>,
    /// The six step steers, in the order Fig. 12 (a)(b), Fig. 13 (a)(b), then μ 0.4 at 40 and
    /// 60 km/h.
    pub steps: Vec<StepCase>,
    /// The sine-with-dwell scenario.
    pub sine_scenario: Scenario,
    /// Sine with dwell, E-drive then M-drive (each with its own speed procedure).
    pub sine: (RunResult, RunResult),
}

/// A failure that stops the experiments (a run that starts and then fails is a result).
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A scenario or the vehicle could not be read.
    #[error("{0}")]
    Input(String),
    /// A run could not start.
    #[error("{what}: {message}")]
    Run {
        /// Which run.
        what: String,
        /// Why.
        message: String,
    },
}

/// The preview horizon of the scenario's steering law \[s\].
pub fn driver_preview_s(s: &Scenario) -> f64 {
    match s.steering_law {
        SteeringLaw::OptimalPreview => s.optimal.preview_time_s,
        SteeringLaw::PurePursuit => s.steering.preview_time_s,
    }
}

fn scenario(file: &str, text: &str) -> Result<Scenario, ExperimentError> {
    Scenario::from_source(file, text, Path::new("."))
        .map_err(|e| ExperimentError::Input(e.to_string()))
}

/// The steady-state plant-point scenario at `speed_kmh` holding `delta_rad` on μ 0.8.
fn plant_point_scenario(speed_kmh: f64, delta_rad: f64) -> Scenario {
    let delta_deg = delta_rad.to_degrees();
    let mut s = Scenario::with_defaults(
        "steady-gain (built in)",
        &format!("steady-gain-{speed_kmh:.0}kmh"),
        PLANT_POINT_DURATION_S,
        speed_kmh / 3.6,
        Road::Uniform { mu: 0.8 },
        Maneuver::StepSteer {
            // Through degrees, as the report has always given this angle (bit-identical
            // outputs; the round trip can move it by an ulp).
            angle_rad: delta_deg.to_radians(),
            start_s: 0.5,
            ramp_s: 0.2,
        },
    );
    s.description = format!(
        "Constant first-axle angle {delta_deg:.3} deg at {speed_kmh} km/h, M-drive, mu 0.8"
    );
    s
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Steady values of a constant-steer run: means over the last window.
fn plant_point(vehicle: &Vehicle, speed_kmh: f64, delta_rad: f64, r: &RunResult) -> PlantPoint {
    let col = |n: &str| r.timeseries.column(n).unwrap_or_default();
    let (t, yaw, beta, delta, ay) = (
        col("t_s"),
        col("yaw_rate_radps"),
        col("beta_rad"),
        col("delta1_rad"),
        col("ay_mps2"),
    );
    let t_end = t.last().copied().unwrap_or(0.0);
    let from = t_end - PLANT_POINT_WINDOW_S;
    let mid = t_end - 0.5 * PLANT_POINT_WINDOW_S;
    let pick = |v: &[f64], lo: f64, hi: f64| -> Vec<f64> {
        t.iter()
            .zip(v)
            .filter(|(ti, _)| **ti >= lo && **ti <= hi)
            .map(|(_, x)| *x)
            .collect()
    };
    let d = mean(&pick(&delta, from, t_end));
    let r_mean = mean(&pick(&yaw, from, t_end));
    let r1 = mean(&pick(&yaw, from, mid));
    let r2 = mean(&pick(&yaw, mid, t_end));
    let u = speed_kmh / 3.6;
    let ss = vehicle.linear().state_space(u);
    PlantPoint {
        speed_kmh,
        delta1_rad: delta_rad,
        yaw_gain: r_mean / d,
        sideslip_gain: mean(&pick(&beta, from, t_end)) / d,
        ay_mps2: mean(&pick(&ay, from, t_end)),
        yaw_drift: (r2 - r1).abs() / r_mean.abs().max(1e-12),
        linear_yaw_gain: ss.as_ref().map_or(f64::NAN, |s| s.yaw_gain(0.0)),
        linear_sideslip_gain: ss.as_ref().map_or(f64::NAN, |s| s.sideslip_gain(0.0)),
        outcome: r.summary.outcome.clone(),
    }
}

/// Speeds in (lo, hi) where f changes sign, bisected.
fn sign_changes(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let n = ((hi - lo) / step).round() as usize;
    let mut a = lo;
    let mut fa = f(a);
    for i in 1..=n {
        let b = lo + i as f64 * step;
        let fb = f(b);
        if fa.is_finite() && fb.is_finite() && (fa < 0.0) != (fb < 0.0) {
            let (mut x0, mut x1, mut f0) = (a, b, fa);
            while x1 - x0 > 1e-6 {
                let m = 0.5 * (x0 + x1);
                let fm = f(m);
                if (fm < 0.0) == (f0 < 0.0) {
                    x0 = m;
                    f0 = fm;
                } else {
                    x1 = m;
                }
            }
            out.push(0.5 * (x0 + x1));
        }
        a = b;
        fa = fb;
    }
    out
}

enum Job {
    Plant(f64, f64),
    Dlc(usize),
    Step(usize, ControllerKind),
    Sine(ControllerKind),
}

enum JobOut {
    Plant(Box<PlantPoint>),
    Dlc(Box<DlcRun>),
    Step(usize, ControllerKind, Box<RunResult>),
    Sine(ControllerKind, Box<RunResult>),
}

fn kind_label(k: ControllerKind) -> &'static str {
    match k {
        ControllerKind::Edrive => "E-drive",
        ControllerKind::Mdrive => "M-drive",
    }
}

/// The inputs every job reads: the vehicle, the E5 settings and the parsed scenarios.
struct Inputs<'a> {
    vehicle: &'a Vehicle,
    variants: Vec<DlcVariant>,
    dlc: Scenario,
    sine: Scenario,
    steps: Vec<Scenario>,
    /// Options of the DLC runs: their driver gain designs shared ([`crate::jobs::shared_designs`]).
    designs: RunOptions,
}

/// The linear-model results (Figs. 2, 5, 7, 8; E2): the gains against speed, the speeds
/// where G_ff1·G_ff2 changes sign and the fuzzy surface.
type LinearResults = (Vec<GainsRow>, Vec<f64>, Vec<(f64, f64, f64)>);

fn linear_results(vehicle: &Vehicle) -> Result<LinearResults, ExperimentError> {
    let lin = vehicle.linear();
    let params = multiaxle_sim::assemble::controller_params(vehicle)
        .map_err(|e| ExperimentError::Input(format!("{}: {e}", vehicle.name())))?;
    let controller = Controller::new(&params)
        .map_err(|e| ExperimentError::Input(format!("{}: controller: {e:?}", vehicle.name())))?;
    let speeds: Vec<f64> = (5..=120).map(f64::from).collect();
    let gains = gains_table(&lin, Some(&controller), &speeds);
    let product = |kmh: f64| {
        let u = kmh / 3.6;
        match (lin.g_ff1(u), lin.g_ff2(u)) {
            (Some(a), Some(b)) => a * b,
            _ => f64::NAN,
        }
    };
    let gff_sign_changes_kmh = sign_changes(&product, 1.0, 120.0, 0.05);
    Ok((gains, gff_sign_changes_kmh, fuzzy_surface(&controller)))
}

/// The closed-loop jobs, the longest chains first so that the queue ends with short runs on
/// every core.
fn plan_jobs(vehicle: &Vehicle, options: &ExperimentOptions, variants: usize) -> Vec<Job> {
    let mut jobs: Vec<Job> = (0..variants).map(Job::Dlc).collect();
    for (i, _) in STEPS.iter().enumerate() {
        jobs.push(Job::Step(i, ControllerKind::Edrive));
        jobs.push(Job::Step(i, ControllerKind::Mdrive));
    }
    jobs.push(Job::Sine(ControllerKind::Edrive));
    jobs.push(Job::Sine(ControllerKind::Mdrive));
    let lin = vehicle.linear();
    for &kmh in &options.plant_speeds_kmh {
        let u = kmh / 3.6;
        let gain = lin
            .state_space(u)
            .map(|s| s.yaw_gain(0.0))
            .unwrap_or(f64::NAN);
        // δ for the target a_y = u·r = u·gain·δ, capped at 1°.
        let d = (PLANT_POINT_AY_MPS2 / (u * gain).abs()).min(PLANT_POINT_MAX_DELTA_RAD);
        let d = if d.is_finite() && d > 0.0 {
            d
        } else {
            PLANT_POINT_MAX_DELTA_RAD
        };
        jobs.push(Job::Plant(kmh, d));
    }
    jobs
}

/// Runs one job.
fn run_job(job: &Job, inp: &Inputs) -> Result<JobOut, ExperimentError> {
    let vehicle = inp.vehicle;
    let err = |what: String| {
        move |e: multiaxle_sim::run::RunError| ExperimentError::Run {
            what,
            message: e.to_string(),
        }
    };
    match *job {
        Job::Plant(kmh, d) => {
            let sc = plant_point_scenario(kmh, d);
            let u = kmh / 3.6;
            let options = RunOptions {
                speed_trace: Some(vec![(0.0, u), (PLANT_POINT_DURATION_S + 10.0, u)]),
                ..RunOptions::default()
            };
            let r = run(&sc, vehicle, ControllerKind::Mdrive, &options)
                .map_err(err(format!("steady point {kmh} km/h")))?;
            Ok(JobOut::Plant(Box::new(plant_point(vehicle, kmh, d, &r))))
        }
        Job::Dlc(i) => {
            let var = &inp.variants[i];
            let sc = var.scenario(&inp.dlc);
            let v = var.vehicle(vehicle);
            let (e, m, c) = run_both(&sc, &v, &inp.designs, &mut |_| {})
                .map_err(err(format!("DLC {}", var.label)))?;
            Ok(JobOut::Dlc(Box::new(DlcRun {
                variant: var.clone(),
                preview_time_s: driver_preview_s(&sc),
                default_driver: i == 0,
                edrive: e,
                mdrive: m,
                comparison: c,
            })))
        }
        Job::Step(i, kind) => {
            let r = run(&inp.steps[i], vehicle, kind, &RunOptions::default())
                .map_err(err(inp.steps[i].name.clone()))?;
            Ok(JobOut::Step(i, kind, Box::new(r)))
        }
        Job::Sine(kind) => {
            let r = run(&inp.sine, vehicle, kind, &RunOptions::default())
                .map_err(err(inp.sine.name.clone()))?;
            Ok(JobOut::Sine(kind, Box::new(r)))
        }
    }
}

/// What the progress line says of a job.
fn describe(job: &Job, variants: &[DlcVariant]) -> String {
    match *job {
        Job::Plant(kmh, d) => format!(
            "Fig. 2 steady-state point on the plant: {kmh:.0} km/h, δ1 = {:.3}°, M-drive",
            d.to_degrees()
        ),
        Job::Dlc(i) => format!(
            "Fig. 11 double lane change 80 km/h μ 0.4, {} (E-drive, then M-drive at its speed)",
            variants[i].label
        ),
        Job::Step(i, k) => format!(
            "Figs. 12–13 step steer {} km/h μ {}, {}",
            STEPS[i].0,
            STEPS[i].1,
            kind_label(k)
        ),
        Job::Sine(k) => format!("sine with dwell 60 km/h, {}", kind_label(k)),
    }
}

/// Runs every experiment on `vehicle`, the driver's gain designs of the lane changes from and
/// to `designs` (a cached design is bit for bit a fresh one, so the results do not depend on
/// what the cache held); `progress` is told which one starts (it may be called from several
/// threads).
pub fn run_experiments(
    vehicle: &Vehicle,
    options: &ExperimentOptions,
    designs: &Arc<DesignCache>,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Experiments, ExperimentError> {
    progress("linear model: gains against speed (Figs. 2, 5, 7, 8)");
    let (gains, gff_sign_changes_kmh, fuzzy) = linear_results(vehicle)?;
    let inp = Inputs {
        designs: crate::jobs::shared_designs(designs),
        vehicle,
        variants: std::iter::once(DlcVariant::baseline())
            .chain(options.dlc_variants.iter().cloned())
            .collect(),
        dlc: scenario(DLC.0, DLC.1)?,
        sine: scenario(SINE.0, SINE.1)?,
        steps: STEPS
            .iter()
            .map(|(_, _, f, t)| scenario(f, t))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let jobs = plan_jobs(vehicle, options, inp.variants.len());
    let total = jobs.len();
    let results = run_jobs(
        &jobs,
        options.threads,
        &|i, job| {
            progress(&format!(
                "[{:>2}/{total}] {}",
                i + 1,
                describe(job, &inp.variants)
            ))
        },
        &|job| run_job(job, &inp),
    )?;
    collect(vehicle, inp, results, (gains, gff_sign_changes_kmh, fuzzy))
}

/// The experiments from the jobs' results, in the order the report shows them.
fn collect(
    vehicle: &Vehicle,
    inp: Inputs,
    results: Vec<Result<JobOut, ExperimentError>>,
    (gains, gff_sign_changes_kmh, fuzzy): LinearResults,
) -> Result<Experiments, ExperimentError> {
    let mut plant_points = Vec::new();
    let mut dlc = Vec::new();
    let mut step_e: Vec<Option<RunResult>> = vec![None; STEPS.len()];
    let mut step_m: Vec<Option<RunResult>> = vec![None; STEPS.len()];
    let (mut sine_e, mut sine_m) = (None, None);
    for r in results {
        match r? {
            JobOut::Plant(p) => plant_points.push(*p),
            JobOut::Dlc(d) => dlc.push(*d),
            JobOut::Step(i, k, r) => match k {
                ControllerKind::Edrive => step_e[i] = Some(*r),
                ControllerKind::Mdrive => step_m[i] = Some(*r),
            },
            JobOut::Sine(k, r) => match k {
                ControllerKind::Edrive => sine_e = Some(*r),
                ControllerKind::Mdrive => sine_m = Some(*r),
            },
        }
    }
    plant_points.sort_by(|a, b| a.speed_kmh.total_cmp(&b.speed_kmh));
    let missing = || ExperimentError::Input("a run is missing".into());
    let mut steps = Vec::new();
    for (i, sc) in inp.steps.into_iter().enumerate() {
        steps.push(StepCase {
            speed_kmh: STEPS[i].0,
            mu: STEPS[i].1,
            scenario: sc,
            edrive: step_e[i].take().ok_or_else(missing)?,
            mdrive: step_m[i].take().ok_or_else(missing)?,
        });
    }
    Ok(Experiments {
        vehicle: vehicle.clone(),
        gains,
        gff_sign_changes_kmh,
        fuzzy,
        plant_points,
        dlc_scenario: inp.dlc,
        dlc,
        steps,
        sine_scenario: inp.sine,
        sine: (sine_e.ok_or_else(missing)?, sine_m.ok_or_else(missing)?),
    })
}
