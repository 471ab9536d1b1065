//! One closed-loop run: scenario + vehicle + controller → time series, summary, wear
//! (SPEC §7–§8), as a loop over the steppable [`Simulation`]; the types of its results; and
//! the paper's E-drive against M-drive comparison.
//!
//! The yaw-rate and sideslip references are those of the paper's reference model (SPEC §4,
//! eq. (16)) for both controllers: the M-drive run carries an E-drive controller as an
//! observer only, so that both runs are judged against the same reference.
//!
//! A run that fails — a non-finite state, a spin (|β| above [`SPIN_SIDESLIP_RAD`]) or a
//! vehicle that leaves the course (lateral path error above [`COURSE_LIMIT_M`]) — ends there
//! with [`Outcome::Failed`], keeping everything recorded up to that time. Only path-following
//! maneuvers have a course to leave.
//!
//! The summary is a query over the run's [`MetricSamples`], taken at every controller period
//! whatever `output_interval_s` is, and over its wear, integrated at every plant step: the
//! output interval sets only how densely the time series is written, never the numbers.

use multiaxle_analysis::metrics::{error_stats, max_abs, rms};
use multiaxle_analysis::{fmvss126_yaw_ratios, iso7401_step, WearReport};
use multiaxle_control::ControllerParams;
use multiaxle_scenario::{Maneuver, Scenario};
use multiaxle_vehicle::Vehicle;
use multiaxle_world::{cones_hit, Pose};
use serde::Serialize;

use crate::assemble::{controller_params, AssembleError};
use crate::record::{MetricSamples, Recorder};
pub use crate::signals::columns;
use crate::simulation::{Simulation, Status};

/// Sample time of the driver model \[s\]: a human driver's steering bandwidth is a few hertz
/// (reaction delay 0.15 s, neuromuscular lag 0.1 s), so 100 Hz samples it finely, and the
/// steering actuator's lag smooths the held angle.
pub const DRIVER_SAMPLE_S: f64 = 0.01;

/// Largest |a_y| a believable run reaches \[m/s²\] (20 g): tires give about μ g ≤ 1.5 g, so
/// beyond this the integration has blown up and the run stops as a numerical failure
/// ([`FailureKind::NonFinite`]), not as a spin.
pub const MAX_ABS_LATERAL_ACCEL_MPS2: f64 = 196.0;
/// Largest |u| and |v| a believable run reaches \[m/s\] (twice the 250 km/h scenario limit).
pub const MAX_ABS_SPEED_MPS: f64 = 140.0;
/// Largest |r| a believable run reaches \[rad/s\] (a spinning vehicle turns at a few rad/s).
pub const MAX_ABS_YAW_RATE_RADPS: f64 = 30.0;
/// Smallest plant step a run accepts \[s\]: 1/20 of the default 2 ms; the longest scenario
/// ([`multiaxle_scenario::MAX_DURATION_S`]) is then 6 million steps.
pub const MIN_PLANT_STEP_S: f64 = 1e-4;

/// Why the body state `b` (with the driver's lateral error \[m\]) is a numerical failure:
/// a non-finite value, or |a_y|, |u|, |v| or |r| beyond [`MAX_ABS_LATERAL_ACCEL_MPS2`],
/// [`MAX_ABS_SPEED_MPS`], [`MAX_ABS_YAW_RATE_RADPS`]; `None` for a believable state.
pub fn implausible_state(b: &multiaxle_plant::BodyOutput, lateral_error_m: f64) -> Option<String> {
    let values = [
        b.u_mps,
        b.v_mps,
        b.r_radps,
        b.beta_rad,
        b.ay_mps2,
        b.cg_position_m[0],
        b.cg_position_m[1],
        b.yaw_rad,
        lateral_error_m,
    ];
    let absurd = values.iter().any(|x| !x.is_finite())
        || b.ay_mps2.abs() > MAX_ABS_LATERAL_ACCEL_MPS2
        || b.u_mps.abs().max(b.v_mps.abs()) > MAX_ABS_SPEED_MPS
        || b.r_radps.abs() > MAX_ABS_YAW_RATE_RADPS;
    absurd.then(|| {
        format!(
            "numerical failure: the state left the believable range (u {:.3e} m/s, v {:.3e} m/s, \
             r {:.3e} rad/s, a_y {:.3e} m/s², lateral error {:.3e} m; limits |a_y| ≤ \
             {MAX_ABS_LATERAL_ACCEL_MPS2}, |u|, |v| ≤ {MAX_ABS_SPEED_MPS}, |r| ≤ \
             {MAX_ABS_YAW_RATE_RADPS})",
            b.u_mps, b.v_mps, b.r_radps, b.ay_mps2, lateral_error_m
        )
    })
}

/// |β| above which a run counts as a spin and stops \[rad\] (about 29°).
pub const SPIN_SIDESLIP_RAD: f64 = 0.5;
/// Planar speed of the centre of mass below which the sideslip β = atan(v/u) is not judged
/// \[m/s\] (7.2 km/h). Near standstill β is the angle of a velocity that is almost zero: a
/// launch or a stop would read as a spin. The spin test and the sideslip metrics skip samples
/// below it; a vehicle that spins at speed keeps its planar speed while u falls, so the test
/// still sees it.
pub const SIDESLIP_MIN_SPEED_MPS: f64 = 2.0;
/// Lateral distance from the reference path beyond which the vehicle has left the course and
/// the run stops \[m\].
pub const COURSE_LIMIT_M: f64 = 10.0;

/// Which drive controls the wheels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// The paper's hierarchical direct-yaw-moment controller (case 2).
    Edrive,
    /// The mechanical-driveline baseline: even torque, no yaw control (case 1).
    Mdrive,
}

impl ControllerKind {
    /// Lower-case name, as on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Edrive => "edrive",
            ControllerKind::Mdrive => "mdrive",
        }
    }
}

/// Options of a run beyond the scenario.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Follow this speed trace (t \[s\], u \[m/s\]) instead of the scenario's speed procedure:
    /// the M-drive run of the paper's comparison follows the E-drive's speed (Fig. 11a).
    pub speed_trace: Option<Vec<(f64, f64)>>,
    /// Plant integration step \[s\] instead of the default, e.g. to check that a result has
    /// converged in the step. It must divide the driver's and the controller's sample
    /// periods (10 ms by default).
    pub plant_step_s: Option<f64>,
    /// Share the optimal preview driver's gain designs with other runs through this cache
    /// (a sweep's, the paper's): designs another run made are reused, this run's are kept.
    /// The gains, and so every output of the run, are bit for bit those without it (see
    /// [`multiaxle_driver::DesignCache`]); `None` designs them in the run.
    pub design_cache: Option<std::sync::Arc<multiaxle_driver::DesignCache>>,
}

/// Why a run could not start (a run that starts and then fails is an [`Outcome`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The controller could not be assembled.
    #[error("{0}")]
    Assemble(#[from] AssembleError),
    /// The plant rejected its parameters.
    #[error("plant: {0}")]
    Plant(#[from] multiaxle_plant::PlantError),
    /// The plant step is too small, too coarse for the vehicle, or does not divide the sample
    /// periods of driver and controller.
    #[error("plant step: {0}")]
    PlantStep(#[from] PlantStepError),
    /// The driver could not be built for this vehicle and scenario.
    #[error("driver: {0}")]
    Driver(#[from] DriverSetupError),
    /// The run would exceed a size limit (duration, recorded rows).
    #[error("limit: {0}")]
    Limit(#[from] LimitError),
    /// A scenario fault event does not fit the vehicle.
    #[error("fault: {0}")]
    Fault(#[from] FaultError),
}

/// A plant step the run cannot use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlantStepError {
    /// Below [`MIN_PLANT_STEP_S`] (or not finite).
    #[error("{step_s} s is below the smallest plant step {MIN_PLANT_STEP_S} s")]
    TooSmall {
        /// The step asked for \[s\].
        step_s: f64,
    },
    /// |λ|·h of the vehicle's fastest mode above [`multiaxle_vehicle::MAX_RATE_TIMES_STEP`]:
    /// the explicit integration would be unstable or inaccurate (SPEC §7).
    #[error(
        "{step_s} s is too coarse for vehicle `{vehicle}`: its {mode} has |λ| = \
         {rate_per_s:.0} rad/s and |λ|·h = {rate_times_step:.2} > {}",
        multiaxle_vehicle::MAX_RATE_TIMES_STEP
    )]
    TooCoarse {
        /// The step \[s\].
        step_s: f64,
        /// Vehicle name.
        vehicle: String,
        /// The fastest mode, in words.
        mode: String,
        /// Its largest |λ| \[rad/s\].
        rate_per_s: f64,
        /// |λ|·h \[–\].
        rate_times_step: f64,
    },
    /// Not a whole fraction of a sample period.
    #[error("{step_s} s does not divide the {what} {period_s} s")]
    NotADivisor {
        /// The step \[s\].
        step_s: f64,
        /// Which period: "controller sample time" or "driver sample time".
        what: &'static str,
        /// The period \[s\].
        period_s: f64,
    },
}

/// Why the scenario's driver could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DriverSetupError {
    /// The E-drive's feed-forward gain, which the driver's model of the vehicle includes, is
    /// not finite somewhere in the driver's speed range.
    #[error(
        "the E-drive's feed-forward gain G_ff is not finite at some speed up to \
         70 m/s, so no driver model of the controlled vehicle can be made"
    )]
    FeedForward,
    /// The scenario's driver parameters do not fit the vehicle.
    #[error("{0}")]
    Scenario(#[source] multiaxle_driver::DriverError),
    /// The speed trace of [`RunOptions::speed_trace`] is not a table.
    #[error("speed trace: {0}")]
    SpeedTrace(#[source] multiaxle_driver::table::TableError),
    /// The trace-following speed controller could not be built.
    #[error("{0}")]
    SpeedController(#[source] multiaxle_driver::DriverError),
}

/// A run that would exceed a size limit (issue 17: sizes are bounded before any work).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// The duration is not in (0, [`multiaxle_scenario::MAX_DURATION_S`]].
    #[error("scenario `{scenario}`: duration_s = {duration_s} s; it must be in (0, {max_s}] s")]
    Duration {
        /// Scenario name.
        scenario: String,
        /// Its duration \[s\].
        duration_s: f64,
        /// The limit \[s\].
        max_s: f64,
    },
    /// The output interval would record more than [`multiaxle_scenario::MAX_OUTPUT_ROWS`].
    #[error(
        "scenario `{scenario}`: output_interval_s = {interval_s} s gives more than {max_rows} rows"
    )]
    OutputRows {
        /// Scenario name.
        scenario: String,
        /// Its output interval \[s\].
        interval_s: f64,
        /// The limit \[–\].
        max_rows: usize,
    },
}

/// A scenario fault event that does not fit the vehicle.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// The event names a wheel the vehicle does not have.
    #[error(
        "{file}: faults[{index}].wheel is wheel {} of a vehicle with {wheels} wheels ({} axles)",
        crate::signals::wheel_label(*.wheel),
        .wheels / 2
    )]
    NoSuchWheel {
        /// The scenario file.
        file: String,
        /// Index of the event in `faults`.
        index: usize,
        /// The wheel index named (0 = 1L).
        wheel: usize,
        /// Wheels of the vehicle.
        wheels: usize,
    },
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// The scenario's full duration was simulated.
    Completed,
    /// The caller ended the run before its duration ([`crate::Simulation::finish`] on a
    /// running simulation).
    Stopped {
        /// Scenario time reached \[s\].
        time_s: f64,
    },
    /// The run stopped early.
    Failed {
        /// What kind of failure.
        kind: FailureKind,
        /// Scenario time of the failure \[s\].
        time_s: f64,
        /// What happened.
        reason: String,
    },
}

impl Outcome {
    /// When and why the run ended early (`None` if it completed) \[s\].
    pub fn stopped_at(&self) -> Option<(f64, &str)> {
        match self {
            Outcome::Completed => None,
            Outcome::Stopped { time_s } => Some((*time_s, "stopped by the caller")),
            Outcome::Failed { time_s, reason, .. } => Some((*time_s, reason.as_str())),
        }
    }

    /// In words: "completed", "stopped by the caller at 3.20 s", "stopped at 3.20 s: the
    /// vehicle spun …".
    pub fn text(&self) -> String {
        match self {
            Outcome::Completed => "completed".into(),
            Outcome::Stopped { time_s } => format!("stopped by the caller at {time_s:.2} s"),
            Outcome::Failed { time_s, reason, .. } => format!("stopped at {time_s:.2} s: {reason}"),
        }
    }
}

/// Why a run stopped early.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// |β| exceeded [`SPIN_SIDESLIP_RAD`]: a vehicle-dynamics result.
    Spin,
    /// The lateral path error exceeded [`COURSE_LIMIT_M`]: a vehicle-dynamics result.
    LeftCourse,
    /// The plant's state went non-finite or beyond any believable value (see
    /// [`MAX_ABS_LATERAL_ACCEL_MPS2`]): a numerical failure.
    NonFinite,
}

/// The recorded time series: named columns (SI units in the names), one row per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSeries {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// The values of column `name`, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// ISO 7401 step-steer metrics of the yaw-rate response.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    /// Time from 50 % steer to 90 % of the steady yaw rate \[s\].
    pub response_time_s: f64,
    /// Time from 50 % steer to the yaw-rate peak \[s\]; `None` without overshoot.
    pub peak_response_time_s: Option<f64>,
    /// Yaw-rate overshoot over its steady value \[%\].
    pub overshoot_pct: f64,
    /// Steady yaw rate over steady δ₁ \[1/s\].
    pub steady_yaw_gain_per_s: f64,
}

/// FMVSS 126 yaw-rate ratios of a sine with dwell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SineSummary {
    /// Peak yaw rate after the steering sign change \[rad/s\].
    pub peak_yaw_rate_radps: f64,
    /// Yaw rate 1.0 s after completion of steer over the peak \[–\] (limit 0.35).
    pub ratio_at_1_00_s: f64,
    /// Yaw rate 1.75 s after completion of steer over the peak \[–\] (limit 0.20).
    pub ratio_at_1_75_s: f64,
}

/// The numbers of a run (written as `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Vehicle name.
    pub vehicle: String,
    /// Controller.
    pub controller: ControllerKind,
    /// The E-drive's allocation: `rule_based` (the paper's), `wls`, `wls_grip` or
    /// `wear_aware_wls` (for the M-drive: that of the E-drive whose reference judges it).
    pub allocation: String,
    /// The reference model the errors are measured against: `paper` or `friction_limited`.
    pub reference: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Simulated time \[s\].
    pub simulated_s: f64,
    /// Max |r − r_ref| \[rad/s\].
    pub max_yaw_rate_error_radps: f64,
    /// RMS of r − r_ref over the samples \[rad/s\].
    pub rms_yaw_rate_error_radps: f64,
    /// Max |β| \[rad\].
    pub max_abs_sideslip_rad: f64,
    /// Max |β − β_ref| \[rad\].
    pub max_sideslip_error_rad: f64,
    /// RMS of β − β_ref \[rad\].
    pub rms_sideslip_error_rad: f64,
    /// Max |lateral distance from the reference path| \[m\]; `None` (omitted from
    /// `summary.json`) for a maneuver without a path to follow (open-loop steering).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_lateral_error_m: Option<f64>,
    /// RMS lateral path error \[m\]; `None` without a path.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_lateral_error_m: Option<f64>,
    /// Cones hit (ISO 3888-1 course), as cone indices.
    pub cones_hit: Vec<usize>,
    /// Lowest speed after the start \[m/s\].
    pub min_speed_mps: f64,
    /// Highest speed \[m/s\].
    pub max_speed_mps: f64,
    /// Peak |a_y| \[m/s²\].
    pub peak_lateral_accel_mps2: f64,
    /// ISO 7401 metrics, for a step steer.
    pub step_response: Option<StepSummary>,
    /// FMVSS 126 ratios, for a sine with dwell.
    pub sine_with_dwell: Option<SineSummary>,
    /// Total friction work of all tires \[J\].
    pub total_friction_work_j: f64,
}

/// Everything a run produced; `T` is its [`Recorder`], the time series by default.
#[derive(Clone, Debug)]
pub struct RunResult<T = TimeSeries> {
    /// The numbers.
    pub summary: Summary,
    /// What the recorder kept of the recorded instants: the time series by default, nothing
    /// (`()`) for a summary-only run.
    pub timeseries: T,
    /// Per-wheel tire wear, 1L, 1R, 2L, …
    pub wear: Vec<WearReport>,
    /// What the summary was computed from: the samples of every controller period.
    pub metric_samples: MetricSamples,
}

/// Whether the sideslip of a body moving at (u, v) \[m/s\] means anything: its planar speed
/// is at least [`SIDESLIP_MIN_SPEED_MPS`] (or not finite, so that a broken state is never
/// skipped).
pub fn judges_sideslip(u_mps: f64, v_mps: f64) -> bool {
    let speed = u_mps.hypot(v_mps);
    speed.is_nan() || speed >= SIDESLIP_MIN_SPEED_MPS
}

/// Runs `scenario` on `vehicle` with `controller`. Deterministic: the same inputs give
/// bit-identical results.
///
/// ```
/// use multiaxle_scenario::Scenario;
/// use multiaxle_sim::run::{run, ControllerKind, RunOptions};
/// use multiaxle_vehicle::Vehicle;
///
/// let vehicle = Vehicle::builtin("paper-8x8").unwrap();
/// let text = "name = \"demo\"\nduration_s = 1.0\ninitial_speed_kmh = 40.0\n\
///             [road]\nmu = 0.8\n[maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\nstart_time_s = 0.2\n";
/// let scenario = Scenario::from_source("demo.toml", text, std::path::Path::new(".")).unwrap();
/// let result = run(&scenario, &vehicle, ControllerKind::Edrive, &RunOptions::default()).unwrap();
/// assert!(result.summary.max_speed_mps > 10.0);
/// ```
pub fn run(
    scenario: &Scenario,
    vehicle: &Vehicle,
    controller: ControllerKind,
    options: &RunOptions,
) -> Result<RunResult, RunError> {
    run_with_progress(scenario, vehicle, controller, options, &mut |_| {})
}

/// [`run`], calling `progress` with the fraction done (0 to 1) about a hundred times.
pub fn run_with_progress(
    scenario: &Scenario,
    vehicle: &Vehicle,
    controller: ControllerKind,
    options: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, RunError> {
    let params = controller_params(vehicle)?;
    run_with_params(scenario, vehicle, &params, controller, options, progress)
}

/// [`run_with_progress`] with controller parameters given instead of assembled from the
/// vehicle file, so that a caller (e.g. a parameter sweep) can change settings the file has
/// no field for, such as the fuzzy table. `params` should come from
/// [`controller_params`]`(vehicle)`, edited.
pub fn run_with_params(
    scenario: &Scenario,
    vehicle: &Vehicle,
    params: &ControllerParams,
    controller: ControllerKind,
    options: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, RunError> {
    let ts = TimeSeries::default();
    run_recorded(scenario, vehicle, params, controller, options, ts, progress)
}

/// [`run_with_params`] with the recorder given: `()` for a run that needs only the summary
/// and the wear (a sweep, a benchmark), or the caller's own [`Recorder`].
pub fn run_recorded<R: Recorder>(
    scenario: &Scenario,
    vehicle: &Vehicle,
    params: &ControllerParams,
    controller: ControllerKind,
    options: &RunOptions,
    recorder: R,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult<R>, RunError> {
    let mut sim =
        Simulation::with_recorder(scenario, vehicle, params, controller, options, recorder)?;
    let mut next_report = 0.0;
    while sim.status() == &Status::Running {
        let done = sim.progress();
        if done >= next_report {
            progress(done);
            next_report = done + 0.01;
        }
        sim.step();
    }
    progress(1.0);
    Ok(sim.finish())
}

/// The summary of a run: a query over its metric samples (every controller period, see
/// [`MetricSamples`]) and its wear.
#[allow(clippy::too_many_arguments)]
pub(crate) fn summarize(
    scenario: &Scenario,
    vehicle_name: &str,
    controller: ControllerKind,
    params: &ControllerParams,
    outcome: Outcome,
    simulated_s: f64,
    samples: &MetricSamples,
    wear: &[WearReport],
    driver: &multiaxle_driver::Driver,
) -> Summary {
    let m = samples;
    let (t, r, r_ref, beta, beta_ref, u, ay, lat, delta) = (
        &m.t_s,
        &m.yaw_rate_radps,
        &m.yaw_rate_ref_radps,
        &m.beta_rad,
        &m.beta_ref_rad,
        &m.u_mps,
        &m.ay_mps2,
        &m.lateral_error_m,
        &m.delta1_rad,
    );
    // Sideslip is judged only where it means something (see [`judges_sideslip`]).
    let moving: Vec<bool> = u
        .iter()
        .zip(&m.v_mps)
        .map(|(&u, &v)| judges_sideslip(u, v))
        .collect();
    let keep = |x: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(&moving)
            .filter_map(|(&x, &m)| m.then_some(x))
            .collect()
    };
    let (beta, beta_ref) = (keep(beta), keep(beta_ref));
    let has_path = scenario.is_closed_loop_steering();
    let yaw_err = error_stats(r, r_ref);
    let beta_err = error_stats(&beta, &beta_ref);
    let cones_hit = match &scenario.maneuver {
        Maneuver::Iso3888 { body, .. } => {
            let (x, y, psi) = (&m.x_m, &m.y_m, &m.psi_rad);
            let poses: Vec<Pose> = (0..x.len().min(y.len()).min(psi.len()))
                .map(|i| Pose {
                    x_m: x[i],
                    y_m: y[i],
                    psi_rad: psi[i],
                })
                .collect();
            let mut hit: Vec<usize> = cones_hit(&scenario.cones(), body, &poses, 0.15)
                .iter()
                .map(|h| h.cone)
                .collect();
            hit.sort_unstable();
            hit.dedup();
            hit
        }
        _ => Vec::new(),
    };
    let program = match &driver.steering {
        multiaxle_driver::Steering::OpenLoop { program, .. } => Some(program.clone()),
        _ => None,
    };
    // ISO 7401 metrics for a step steer, and for an open-loop table that is a step (see
    // `held_from_s`): a step steer's input is complete at the end of its ramp; a table's when
    // it enters its held angle for good.
    let completion = match (&scenario.maneuver, &program) {
        (Maneuver::StepSteer { .. }, Some(p)) => Some(p.completion_time_s().unwrap_or(0.0)),
        (Maneuver::OpenLoopSteer { .. }, Some(_)) => held_from_s(t, delta),
        _ => None,
    };
    let step_response = completion.and_then(|c| {
        let steady_from = c + 0.6 * (scenario.duration_s - c);
        iso7401_step(t, delta, r, steady_from)
            .ok()
            .map(|m| StepSummary {
                response_time_s: m.response_time_s,
                peak_response_time_s: m.peak_response_time_s,
                overshoot_pct: m.overshoot_pct,
                steady_yaw_gain_per_s: m.steady_gain,
            })
    });
    let sine_with_dwell = match (&scenario.maneuver, &program) {
        (Maneuver::SineWithDwell { .. }, Some(p)) => p
            .completion_time_s()
            .and_then(|c| fmvss126_yaw_ratios(t, delta, r, c).ok())
            .map(|y| SineSummary {
                peak_yaw_rate_radps: y.peak_yaw_rate_radps,
                ratio_at_1_00_s: y.ratio_at_1_00_s,
                ratio_at_1_75_s: y.ratio_at_1_75_s,
            }),
        _ => None,
    };
    Summary {
        scenario: scenario.name.clone(),
        vehicle: vehicle_name.to_string(),
        controller,
        allocation: crate::assemble::allocation_name(&params.allocation).to_string(),
        reference: crate::assemble::reference_name(&params.reference).to_string(),
        outcome,
        simulated_s,
        max_yaw_rate_error_radps: yaw_err.max_abs,
        rms_yaw_rate_error_radps: yaw_err.rms,
        max_abs_sideslip_rad: max_abs(&beta),
        max_sideslip_error_rad: beta_err.max_abs,
        rms_sideslip_error_rad: beta_err.rms,
        max_lateral_error_m: has_path.then(|| max_abs(lat)),
        rms_lateral_error_m: has_path.then(|| rms(lat)),
        cones_hit,
        min_speed_mps: u.iter().copied().fold(f64::INFINITY, f64::min),
        max_speed_mps: u.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        peak_lateral_accel_mps2: max_abs(ay),
        step_response,
        sine_with_dwell,
        total_friction_work_j: wear.iter().map(|w| w.friction_work_j).sum(),
    }
}

/// E-drive against M-drive on the same scenario at the same speed (SPEC §9 E5): whether the
/// E-drive's numbers are smaller.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// E-drive max yaw-rate error below the M-drive's.
    pub smaller_max_yaw_rate_error: bool,
    /// E-drive RMS yaw-rate error below the M-drive's.
    pub smaller_rms_yaw_rate_error: bool,
    /// E-drive max |β| below the M-drive's.
    pub smaller_max_sideslip: bool,
    /// E-drive max lateral path error below the M-drive's; `None` without a path.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smaller_max_lateral_error: Option<bool>,
    /// E-drive RMS lateral path error below the M-drive's; `None` without a path.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smaller_rms_lateral_error: Option<bool>,
    /// The E-drive run completed, and either the M-drive run did not (it spun or left the
    /// course) or the E-drive's max and RMS yaw-rate error, max |β| and — where there is a
    /// path — max and RMS lateral error are all smaller.
    pub edrive_better: bool,
}

impl Comparison {
    /// Compares an E-drive and an M-drive summary.
    pub fn of(e: &Summary, m: &Summary) -> Self {
        let c = Self {
            smaller_max_yaw_rate_error: e.max_yaw_rate_error_radps < m.max_yaw_rate_error_radps,
            smaller_rms_yaw_rate_error: e.rms_yaw_rate_error_radps < m.rms_yaw_rate_error_radps,
            smaller_max_sideslip: e.max_abs_sideslip_rad < m.max_abs_sideslip_rad,
            smaller_max_lateral_error: less(e.max_lateral_error_m, m.max_lateral_error_m),
            smaller_rms_lateral_error: less(e.rms_lateral_error_m, m.rms_lateral_error_m),
            edrive_better: false,
        };
        // An E-drive run that completes where the M-drive spun or left the course is better
        // whatever the numbers up to the M-drive's failure say.
        let e_done = e.outcome == Outcome::Completed;
        let m_done = m.outcome == Outcome::Completed;
        let smaller = c.smaller_max_yaw_rate_error
            && c.smaller_rms_yaw_rate_error
            && c.smaller_max_sideslip
            && c.smaller_max_lateral_error.unwrap_or(true)
            && c.smaller_rms_lateral_error.unwrap_or(true);
        Self {
            edrive_better: e_done && (!m_done || smaller),
            ..c
        }
    }
}

/// The "completion of steer" \[s\] of an open-loop table that is a step: the input starts
/// at zero, rises (or falls) to one held angle without reversing or overshooting it by more
/// than [`STEP_BAND`], and stays within that band of the held angle (the mean of the last
/// tenth of the samples, at least [`MIN_STEP_RAD`]) for at least [`MIN_HELD_S`]. `None` for
/// any other input: a pulse, a reversal, a ramp that keeps moving, a hold too short or too
/// small to measure a response to.
fn held_from_s(t: &[f64], delta: &[f64]) -> Option<f64> {
    let n = t.len().min(delta.len());
    let tail = (n / 10).max(1);
    let held = delta.get(n.checked_sub(tail)?..n)?.iter().sum::<f64>() / tail as f64;
    if held.is_nan() || held.abs() < MIN_STEP_RAD {
        return None;
    }
    let band = STEP_BAND * held.abs();
    // Signed along the step: starts near 0, never reverses, never overshoots the band.
    let along = |d: f64| d * held.signum();
    let starts_at_zero = along(delta[0]).abs() <= band;
    let one_sided = delta[..n]
        .iter()
        .all(|&d| along(d) >= -band && along(d) <= held.abs() + band);
    if !(starts_at_zero && one_sided) {
        return None;
    }
    let last_out = delta[..n].iter().rposition(|d| (d - held).abs() > band);
    let from = last_out.map_or(t[0], |k| t[(k + 1).min(n - 1)]);
    (t[n - 1] - from >= MIN_HELD_S).then_some(from)
}

/// Shortest held steering for open-loop step metrics \[s\]: ISO 7401 judges the steady
/// response over the last part of the hold.
const MIN_HELD_S: f64 = 2.0;
/// Smallest held angle for open-loop step metrics \[rad\] (0.1°): below it the response is
/// within the noise of the steady state.
const MIN_STEP_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Band around the held angle that counts as held, as a fraction of it \[–\] (ISO 7401 asks
/// for a steady angle; 2 % admits a table's rounding and a little noise).
const STEP_BAND: f64 = 0.02;

/// `a < b` when both runs have the value (a path metric); `None` otherwise.
fn less(a: Option<f64>, b: Option<f64>) -> Option<bool> {
    Some(a? < b?)
}

/// The paper's comparison: the E-drive run, then the M-drive run following the E-drive's
/// speed trace (Fig. 11a). `options` apply to both runs (its speed trace, if any, to the
/// E-drive run).
pub fn run_both(
    scenario: &Scenario,
    vehicle: &Vehicle,
    options: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<(RunResult, RunResult, Comparison), RunError> {
    let params = controller_params(vehicle)?;
    run_both_with_params(scenario, vehicle, &params, options, progress)
}

/// [`run_both`] with the controller parameters given (e.g. another allocation or reference
/// model, see [`crate::assemble::DriveVariant`]).
pub fn run_both_with_params(
    scenario: &Scenario,
    vehicle: &Vehicle,
    params: &ControllerParams,
    options: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<(RunResult, RunResult, Comparison), RunError> {
    let e = run_with_params(
        scenario,
        vehicle,
        params,
        ControllerKind::Edrive,
        options,
        &mut |f| progress(0.5 * f),
    )?;
    // The trace of every controller period, not of the output interval, so that the M-drive's
    // run does not depend on how densely the E-drive's was written.
    let trace = e.metric_samples.speed_trace();
    let options = RunOptions {
        speed_trace: Some(trace),
        ..options.clone()
    };
    let m = run_with_params(
        scenario,
        vehicle,
        params,
        ControllerKind::Mdrive,
        &options,
        &mut |f| progress(0.5 + 0.5 * f),
    )?;
    let c = Comparison::of(&e.summary, &m.summary);
    Ok((e, m, c))
}

/// The (t, u) trace of a recorded run.
pub fn speed_trace(ts: &TimeSeries) -> Vec<(f64, f64)> {
    let t = ts.column("t_s").unwrap_or_default();
    let u = ts.column("u_mps").unwrap_or_default();
    t.into_iter().zip(u).collect()
}

#[cfg(test)]
mod tests {
    use super::held_from_s;

    /// Samples of `f` every 10 ms over [0, end] s.
    fn table(end: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=(end * 100.0).round() as usize)
            .map(|k| k as f64 * 0.01)
            .collect();
        let d = t.iter().map(|&t| f(t)).collect();
        (t, d)
    }

    fn ramp_hold(t: f64, at: f64, level: f64) -> f64 {
        level * ((t - 1.0) / (at - 1.0)).clamp(0.0, 1.0)
    }

    #[test]
    fn a_table_step_is_complete_when_it_reaches_its_hold() {
        let a = 3f64.to_radians();
        let (t, d) = table(6.0, |t| ramp_hold(t, 1.2, a));
        let c = held_from_s(&t, &d).unwrap();
        assert!((c - 1.2).abs() < 0.011, "{c}");
        // Either sign, and a little noise on the hold.
        let (t, d) = table(6.0, |t| {
            -ramp_hold(t, 1.2, a) * (1.0 + 0.015 * (37.0 * t).sin())
        });
        let c = held_from_s(&t, &d).unwrap();
        assert!((c - 1.2).abs() < 0.05, "{c}");
    }

    #[test]
    fn inputs_that_are_not_a_step_get_no_completion() {
        let a = 3f64.to_radians();
        type Input = Box<dyn Fn(f64) -> f64>;
        let cases: [(&str, Input); 6] = [
            (
                "pulse",
                Box::new(move |t| if (1.0..2.0).contains(&t) { a } else { 0.0 }),
            ),
            (
                "tiny hold",
                Box::new(move |t| if t < 2.0 { a } else { 1e-5 }),
            ),
            ("reversal", Box::new(move |t| if t < 2.0 { a } else { -a })),
            ("ramp", Box::new(move |t| a * t / 6.0)),
            (
                "overshoot",
                Box::new(move |t| {
                    if (1.0..1.5).contains(&t) {
                        2.0 * a
                    } else {
                        ramp_hold(t, 1.5, a)
                    }
                }),
            ),
            ("short hold", Box::new(move |t| ramp_hold(t, 4.5, a))),
        ];
        for (name, f) in cases {
            let (t, d) = table(6.0, f);
            assert_eq!(held_from_s(&t, &d), None, "{name}");
        }
        // Starting away from zero is not a step either.
        let (t, d) = table(6.0, |t| a + ramp_hold(t, 1.2, a));
        assert_eq!(held_from_s(&t, &d), None, "offset start");
    }
}
