//! Scenario files (SPEC §7): a TOML description of one run — duration, speeds, road
//! friction, the speed procedure, driver overrides and the maneuver — read with errors that
//! name the file, the field and line:column.
//!
//! Units are SI except in fields whose name says otherwise (`_kmh`, `_deg`), as SPEC §1
//! allows for files a person writes. Relative file names (CSV tables) are resolved against
//! the scenario file's directory.
//!
//! ```toml
//! name = "step-steer-40kmh-mu08"
//! description = "Step steer, 15 deg first-axle inner angle at 40 km/h on mu 0.8 (Fig. 12)"
//! duration_s = 8.0
//! initial_speed_kmh = 40.0
//! target_speed_kmh = 40.0        # optional, default: the initial speed
//! output_interval_s = 0.01       # optional, default 0.01
//!
//! [road]
//! mu = 0.8                       # uniform; or [road.split] / [[road.patches]]
//!
//! [speed]                        # optional, default: pedal_hold with the default rule
//! mode = "pedal_hold"            # pedal_hold | trace | ramp | open_loop | coast
//! hold_at_t_s = 0.5
//!
//! [driver]                       # optional overrides of the driver defaults
//! law = "optimal_preview"        # optimal_preview (default) | pure_pursuit
//! preview_time_s = 2.0           # preview horizon of the chosen law
//! ```
//!
//! The `[speed]` modes (`mode`, default `pedal_hold`):
//!
//! - `pedal_hold`: PI to `target_speed_kmh`, then the pedal held constant (the paper's
//!   procedure) by the first rule that fires: `hold_band_kmh` (0.5) kept for
//!   `settle_time_s` (2, unless `hold_when_settled = false`), `hold_at_x_m`, `hold_at_t_s`.
//! - `trace`: PI tracking of the speed in `file` (CSV `t_s, speed_mps`), with the m·du/dt
//!   feed-forward unless `feedforward = false`.
//! - `ramp`: a trace from the initial to the target speed over `ramp_time_s` \[s\], from
//!   `ramp_start_s` \[s\] (0).
//! - `open_loop`: the drive force from `file` (CSV `t_s, drive_force_n`), no feedback.
//! - `coast`: no drive demand and no PI. The vehicle rolls from `initial_speed_kmh` and slows
//!   by aerodynamic drag and rolling resistance: with the M-drive every wheel rolls free; the
//!   E-drive still adds its yaw-moment adjustments and its (in straight running negligible)
//!   safety reduction. No other `[speed]` field is allowed.
//!
//! `kp_n_per_mps`, `ki_n_per_m` and `max_force_n` override the speed controller's gains and
//! force limit (every mode but `coast`).
//!
//! The `[driver]` fields (all optional):
//!
//! - `law`: the closed-loop steering law. `"optimal_preview"` (default) is the
//!   linear-quadratic preview driver designed on the vehicle's own linear model
//!   ([`multiaxle_driver::optimal`]); `"pure_pursuit"` the single-point kinematic law
//!   ([`multiaxle_driver::PreviewDriver`]).
//! - `preview_time_s` \[s\]: the preview horizon T_p of the optimal law (default 2.0) or the
//!   preview time of the pure-pursuit point (default 1.2).
//! - `reaction_delay_s` \[s\] (0.15), `neuromuscular_lag_s` \[s\] (0.1), `steering_ratio`
//!   \[–\] (20), `max_road_wheel_angle_deg` (the vehicle's limit),
//!   `max_steering_wheel_rate_deg_per_s` (600): both laws.
//! - `sample_time_s` \[s\] (0.01), `accel_weight_s4_per_m2` \[s⁴/m²\] (0.0025),
//!   `min_speed_mps` \[m/s\] (2), `hand_rate_weight_s2` \[s²\] (3.6e-4), `internal_model` (`"vehicle"`, the default: the
//!   vehicle's own linear model; or `"controlled"`: the vehicle as its yaw-moment
//!   controller's reference model describes it, as if the controller's whole feed-forward
//!   were delivered): the optimal law only (see [`multiaxle_driver::OptimalPreviewParams`]).
//! - `min_preview_m` \[m\] (8), `wheelbase_m` \[m\] (the vehicle's L_1k), `path_gain` \[–\] (1):
//!   the pure-pursuit law only.
//!
//! A field that the chosen law does not use is an error, not silently ignored.
//!
//! ```toml
//!
//! [maneuver]
//! kind = "step_steer"
//! angle_deg = 15.0
//! start_time_s = 1.0
//! ramp_time_s = 0.3
//! ```

use std::path::{Path as FsPath, PathBuf};

use multiaxle_vehicle::load::{from_table, from_toml_str};
use multiaxle_vehicle::FileError;
use serde::Deserialize;

use multiaxle_core::LinearVehicle;
use multiaxle_driver::driver::{
    sine_with_dwell_amplitude_rad, Driver, DriverError, HoldRule, PreviewDriver, SpeedController,
    SpeedMode, SpeedParams, SteerProgram, Steering, SteeringParams,
};
use multiaxle_driver::optimal::{
    DesignVehicle, InternalModel, OptimalPreviewDriver, OptimalPreviewParams, YawFeedForward,
};
use multiaxle_driver::table::{parse_csv, TimeTable};
use multiaxle_driver::DesignCache;
use multiaxle_world::path::{BodyRect, Circle, Cone, Iso3888Layout, Line, Path, SmoothDlc};

/// Standard gravity \[m/s²\] (for μg in the lane-change sizing).
pub const G: f64 = 9.806_65;

/// Longest scenario `duration_s` \[s\]: 10 minutes, 5× the longest shipped scenario; at the
/// plant's 2 ms step that is 300,000 steps, a few minutes of computing for the 8-axle vehicle.
pub const MAX_DURATION_S: f64 = 600.0;

/// Most time-series rows one run records (`duration_s / output_interval_s`) \[–\]: about
/// 100 MB of samples for a 16-wheel vehicle (131 columns of 8 bytes).
pub const MAX_OUTPUT_ROWS: usize = 100_000;

/// Smallest non-zero speed a scenario may ask for \[km/h\]: below it the path-frame
/// quantities (lateral error over a distance travelled) lose all precision.
pub const MIN_SPEED_KMH: f64 = 0.1;

/// Checks that a name that becomes a file or folder name (a scenario's `name`, a sweep plan's
/// `name`) stays inside its output folder: not empty, no path separator, not `.` or `..`, no
/// control characters. Returns what is wrong.
pub fn check_file_name(name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err("must not be empty: it names the output folder".into());
    }
    if name.contains(['/', '\\']) || name.contains("..") || name == "." {
        return Err(format!(
            "`{name}` becomes a folder name and must not contain `/`, `\\` or `..`"
        ));
    }
    if name.chars().any(|c| c.is_control() || c == ':') {
        return Err(format!(
            "`{}` becomes a folder name and must not contain control characters or `:`",
            name.escape_debug()
        ));
    }
    if name.len() > 200 {
        return Err(format!(
            "is {} bytes long; a folder name may have at most 200",
            name.len()
        ));
    }
    Ok(())
}

/// The maneuver kinds a scenario may name in `maneuver.kind`.
pub const MANEUVER_KINDS: [&str; 7] = [
    "double_lane_change",
    "iso3888_double_lane_change",
    "step_steer",
    "steady_state_circle",
    "slowly_increasing_steer",
    "sine_with_dwell",
    "open_loop_steer",
];

// ---------------------------------------------------------------------------------------
// The file format (private: the checked, resolved form below is the API).

fn default_output_interval() -> f64 {
    0.01
}
fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}
fn pos_inf() -> f64 {
    f64::INFINITY
}
fn yes() -> bool {
    true
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    duration_s: f64,
    initial_speed_kmh: f64,
    target_speed_kmh: Option<f64>,
    #[serde(default = "default_output_interval")]
    output_interval_s: f64,
    road: RoadFile,
    #[serde(default)]
    speed: SpeedFile,
    #[serde(default)]
    driver: DriverFile,
    maneuver: toml::Table,
    #[serde(default)]
    faults: Vec<crate::faults::FaultFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RoadFile {
    mu: Option<f64>,
    split: Option<SplitFile>,
    #[serde(default)]
    patches: Vec<PatchFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SplitFile {
    left_mu: f64,
    right_mu: f64,
    #[serde(default)]
    point_x_m: f64,
    #[serde(default)]
    point_y_m: f64,
    #[serde(default)]
    heading_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PatchFile {
    mu: f64,
    #[serde(default = "neg_inf")]
    x_min_m: f64,
    #[serde(default = "pos_inf")]
    x_max_m: f64,
    #[serde(default = "neg_inf")]
    y_min_m: f64,
    #[serde(default = "pos_inf")]
    y_max_m: f64,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "snake_case")]
enum SpeedModeFile {
    #[default]
    PedalHold,
    Trace,
    Ramp,
    OpenLoop,
    Coast,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SpeedFile {
    #[serde(default)]
    mode: SpeedModeFile,
    hold_band_kmh: Option<f64>,
    settle_time_s: Option<f64>,
    hold_when_settled: Option<bool>,
    hold_at_x_m: Option<f64>,
    hold_at_t_s: Option<f64>,
    file: Option<String>,
    ramp_start_s: Option<f64>,
    ramp_time_s: Option<f64>,
    #[serde(default = "yes")]
    feedforward: bool,
    kp_n_per_mps: Option<f64>,
    ki_n_per_m: Option<f64>,
    max_force_n: Option<f64>,
}

#[derive(Deserialize, Default, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "snake_case")]
enum LawFile {
    #[default]
    OptimalPreview,
    PurePursuit,
}

/// `driver.internal_model`: which vehicle the optimal preview driver's model describes.
#[derive(Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum InternalModelFile {
    Vehicle,
    Controlled,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct DriverFile {
    #[serde(default)]
    law: LawFile,
    sample_time_s: Option<f64>,
    accel_weight_s4_per_m2: Option<f64>,
    min_speed_mps: Option<f64>,
    hand_rate_weight_s2: Option<f64>,
    internal_model: Option<InternalModelFile>,
    preview_time_s: Option<f64>,
    min_preview_m: Option<f64>,
    wheelbase_m: Option<f64>,
    path_gain: Option<f64>,
    steering_ratio: Option<f64>,
    reaction_delay_s: Option<f64>,
    neuromuscular_lag_s: Option<f64>,
    max_road_wheel_angle_deg: Option<f64>,
    max_steering_wheel_rate_deg_per_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DlcFile {
    #[serde(default = "dlc_start")]
    start_x_m: f64,
    #[serde(default = "dlc_offset")]
    lateral_offset_m: f64,
    #[serde(default = "dlc_hold")]
    hold_length_m: f64,
    transition_length_m: Option<f64>,
    peak_ay_mu_fraction: Option<f64>,
    #[serde(default = "yes")]
    left_first: bool,
}
fn dlc_start() -> f64 {
    100.0
}
fn dlc_offset() -> f64 {
    3.5
}
fn dlc_hold() -> f64 {
    30.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IsoFile {
    #[serde(default = "dlc_start")]
    start_x_m: f64,
    #[serde(default = "iso_width")]
    vehicle_width_m: f64,
    #[serde(default = "iso_length")]
    vehicle_length_m: f64,
    #[serde(default = "iso_overhang")]
    front_overhang_m: f64,
    #[serde(default = "iso_ref")]
    reference_behind_first_axle_m: f64,
    #[serde(default = "dlc_offset")]
    lane_offset_m: f64,
    #[serde(default = "yes")]
    left_first: bool,
    #[serde(default = "iso_spacing")]
    cone_spacing_m: f64,
    #[serde(default = "iso_radius")]
    cone_radius_m: f64,
}
fn iso_width() -> f64 {
    3.4
}
fn iso_length() -> f64 {
    12.5
}
fn iso_overhang() -> f64 {
    1.0
}
fn iso_ref() -> f64 {
    5.669
}
fn iso_spacing() -> f64 {
    2.5
}
fn iso_radius() -> f64 {
    0.15
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StepFile {
    angle_deg: f64,
    #[serde(default = "one")]
    start_time_s: f64,
    #[serde(default = "step_ramp")]
    ramp_time_s: f64,
}
fn one() -> f64 {
    1.0
}
fn step_ramp() -> f64 {
    0.3
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleFile {
    radius_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SlowSteerFile {
    rate_deg_per_s: f64,
    max_angle_deg: f64,
    #[serde(default = "two")]
    start_time_s: f64,
}
fn two() -> f64 {
    2.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SineFile {
    #[serde(default = "sine_f")]
    frequency_hz: f64,
    #[serde(default = "sine_dwell")]
    dwell_s: f64,
    amplitude_deg: Option<f64>,
    angle_at_0_3g_deg: Option<f64>,
    #[serde(default = "sine_scale")]
    amplitude_scale: f64,
    #[serde(default = "one")]
    start_time_s: f64,
    #[serde(default = "yes")]
    left_first: bool,
}
fn sine_f() -> f64 {
    0.7
}
fn sine_dwell() -> f64 {
    0.5
}
fn sine_scale() -> f64 {
    5.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OpenLoopFile {
    file: Option<String>,
}

// ---------------------------------------------------------------------------------------
// The checked form.

// The plant's own road description (SPEC §6), so a scenario's road goes to the plant as it is.
use multiaxle_world::{FrictionPatch, Road};

/// How the sine-with-dwell amplitude is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SineAmplitude {
    /// A given first-axle amplitude \[rad\].
    Angle(f64),
    /// `scale` × the angle that gives 0.3 g (FMVSS 126), that angle given in the file \[rad\].
    ScaledFrom0_3g {
        /// The angle at 0.3 g \[rad\].
        angle_at_0_3g_rad: f64,
        /// The scale \[–\].
        scale: f64,
    },
    /// `scale` × the angle at 0.3 g that the runner supplies (from the vehicle's own gain).
    ScaledFromVehicle {
        /// The scale \[–\].
        scale: f64,
    },
}

/// The maneuver of a scenario, checked and in SI units.
#[derive(Clone, Debug, PartialEq)]
pub enum Maneuver {
    /// The smooth tanh double lane change followed by the preview driver (Fig. 11).
    DoubleLaneChange(SmoothDlc),
    /// The ISO 3888-1 course followed by the preview driver, cones checked against `body`.
    Iso3888 {
        /// The course.
        layout: Iso3888Layout,
        /// The vehicle body for the cone check.
        body: BodyRect,
    },
    /// An open-loop step of δ₁ (ISO 7401; Figs. 12–13).
    StepSteer {
        /// First-axle inner-wheel angle \[rad\], > 0 left.
        angle_rad: f64,
        /// Start of the ramp \[s\].
        start_s: f64,
        /// Ramp time \[s\].
        ramp_s: f64,
    },
    /// A circle of signed radius \[m\] driven by the preview driver (ISO 4138 constant
    /// radius), the speed slowly increased by the speed procedure.
    SteadyStateCircle {
        /// Signed radius \[m\], > 0 left.
        radius_m: f64,
    },
    /// Open-loop slowly increasing δ₁ at constant speed (ISO 4138 constant speed).
    SlowlyIncreasingSteer {
        /// δ₁ rate \[rad/s\], > 0 left.
        rate_rad_s: f64,
        /// Largest |δ₁| \[rad\].
        max_rad: f64,
        /// Start \[s\].
        start_s: f64,
    },
    /// FMVSS 126 sine with dwell (open loop).
    SineWithDwell {
        /// Amplitude rule.
        amplitude: SineAmplitude,
        /// Frequency \[Hz\].
        frequency_hz: f64,
        /// Dwell \[s\].
        dwell_s: f64,
        /// Start \[s\].
        start_s: f64,
        /// First lobe to the left.
        left_first: bool,
    },
    /// δ₁(t) from a CSV table (`t_s, delta1_rad`).
    OpenLoopSteer {
        /// The table file as resolved.
        file: PathBuf,
        /// The table.
        table: TimeTable,
    },
}

/// The speed procedure, independent of the vehicle (gains are resolved with its mass).
#[derive(Clone, Debug, PartialEq)]
pub enum SpeedSpec {
    /// Pedal controller to the target speed, then held (the paper's procedure).
    PedalHold(HoldRule),
    /// Follow a speed trace \[m/s\] against time.
    Trace(TimeTable),
    /// Drive force \[N\] against time, no feedback.
    OpenLoop(TimeTable),
    /// No drive demand and no PI: the vehicle rolls freely from the initial speed.
    Coast,
}

/// Optional gain overrides of the speed controller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpeedGains {
    /// k_p \[N per m/s\].
    pub kp_n_per_mps: Option<f64>,
    /// k_i \[N per m\].
    pub ki_n_per_m: Option<f64>,
    /// Force limit \[N\].
    pub max_force_n: Option<f64>,
}

/// The closed-loop steering law of a scenario (`driver.law`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SteeringLaw {
    /// The linear-quadratic optimal preview driver ([`multiaxle_driver::optimal`]), the default.
    #[default]
    OptimalPreview,
    /// The single-point pure-pursuit driver ([`PreviewDriver`]).
    PurePursuit,
}

/// What the runner knows about the vehicle and the integration, needed to build the driver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverContext {
    /// The vehicle's linear 2-DOF model (SPEC §3): the optimal preview driver's internal
    /// model.
    pub linear: LinearVehicle,
    /// Time constant of the vehicle's steering actuator \[s\], 0 for none (the optimal
    /// preview driver's internal model).
    pub steering_lag_s: f64,
    /// Total vehicle mass \[kg\] (speed gains, trace feed-forward).
    pub mass_kg: f64,
    /// Kinematic wheelbase L_1k \[m\] (used unless the scenario overrides it).
    pub wheelbase_m: f64,
    /// Largest first-axle angle \[rad\] (used unless the scenario overrides it).
    pub max_road_wheel_rad: f64,
    /// Smallest time step the runner will use \[s\] (sizes the delay buffer).
    pub min_step_s: f64,
    /// The first-axle angle that gives 0.3 g at the scenario's speed \[rad\], for a sine with
    /// dwell whose file does not give it.
    pub angle_at_0_3g_rad: Option<f64>,
    /// The yaw-moment feed-forward of the vehicle's direct-yaw-moment controller, if it has
    /// one (the E-drive), for a driver whose internal model is the controlled vehicle
    /// ([`InternalModel::Controlled`]); `None` for a vehicle without one.
    pub yaw_feedforward: Option<YawFeedForward>,
}

/// A checked scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The file as named (or the label given to [`Scenario::from_source`]).
    pub file: String,
    /// Scenario name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Simulated time \[s\].
    pub duration_s: f64,
    /// Initial forward speed \[m/s\].
    pub initial_speed_mps: f64,
    /// Target speed \[m/s\].
    pub target_speed_mps: f64,
    /// Interval between output rows \[s\].
    pub output_interval_s: f64,
    /// Road friction.
    pub road: Road,
    /// Speed procedure.
    pub speed: SpeedSpec,
    /// Speed-controller overrides.
    pub speed_gains: SpeedGains,
    /// Whether a trace is followed with the m·du/dt feed-forward.
    pub speed_feedforward: bool,
    /// The closed-loop steering law.
    pub steering_law: SteeringLaw,
    /// Driver parameters: defaults with the file's overrides (the wheelbase and angle limit
    /// are replaced by the vehicle's in [`Scenario::build_driver`] unless overridden). Its
    /// pure-pursuit fields are unused under the optimal preview law.
    pub steering: SteeringParams,
    /// Parameters of the optimal preview law: defaults with the file's overrides.
    pub optimal: OptimalPreviewParams,
    /// Whether the file set `driver.wheelbase_m`.
    pub wheelbase_overridden: bool,
    /// Whether the file set `driver.max_road_wheel_angle_deg`.
    pub max_angle_overridden: bool,
    /// The maneuver.
    pub maneuver: Maneuver,
    /// Motor faults, in file order (`[[faults]]`, see [`crate::faults`]).
    pub faults: Vec<crate::faults::FaultEvent>,
}

type Fe = FileError;

/// Appends the field a "missing field `x`" message names to the error's path, so that the
/// error points at the field itself rather than its table.
fn sharpen(mut e: FileError) -> FileError {
    if let Some(rest) = e.message.strip_prefix("missing field `") {
        if let Some((name, _)) = rest.split_once('`') {
            e.field = if e.field.is_empty() {
                name.to_string()
            } else {
                format!("{}.{name}", e.field)
            };
        }
    }
    e
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn from_file(path: &FsPath) -> Result<Self, FileError> {
        let (file, source) = multiaxle_vehicle::load::read_source(path)?;
        let base = path.parent().unwrap_or(FsPath::new("."));
        Self::from_source(&file, &source, base)
    }

    /// Parses and checks `source`, the text of `file`; `base_dir` resolves relative table
    /// files.
    pub fn from_source(file: &str, source: &str, base_dir: &FsPath) -> Result<Self, FileError> {
        let f: ScenarioFile = from_toml_str(file, source).map_err(sharpen)?;
        let err = |field: &str, message: String| FileError::at(file, source, field, message);
        let finite = |field: &str, v: f64| -> Result<f64, Fe> {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(field, format!("must be a finite number, got {v}")))
            }
        };

        if f.name.trim().is_empty() {
            return Err(err("name", "must not be empty".into()));
        }
        check_file_name(&f.name).map_err(|m| err("name", m))?;
        let duration_s = finite("duration_s", f.duration_s)?;
        if duration_s <= 0.0 {
            return Err(err(
                "duration_s",
                format!("must be > 0 s, got {duration_s}"),
            ));
        }
        if duration_s > MAX_DURATION_S {
            return Err(err(
                "duration_s",
                format!("must be at most {MAX_DURATION_S} s (one run's limit), got {duration_s}"),
            ));
        }
        let speed_kmh = |field: &str, v: f64| -> Result<f64, Fe> {
            let v = finite(field, v)?;
            if v < 0.0 {
                return Err(err(field, format!("a speed must be >= 0 km/h, got {v}")));
            }
            if v > 250.0 {
                return Err(err(
                    field,
                    format!("{v} km/h is beyond any vehicle here (<= 250)"),
                ));
            }
            if v > 0.0 && v < MIN_SPEED_KMH {
                return Err(err(
                    field,
                    format!("a speed must be 0 or at least {MIN_SPEED_KMH} km/h, got {v}"),
                ));
            }
            Ok(v / 3.6)
        };
        let initial_speed_mps = speed_kmh("initial_speed_kmh", f.initial_speed_kmh)?;
        let target_speed_mps = match f.target_speed_kmh {
            Some(v) => speed_kmh("target_speed_kmh", v)?,
            None => initial_speed_mps,
        };
        let output_interval_s = finite("output_interval_s", f.output_interval_s)?;
        if !(output_interval_s > 0.0 && output_interval_s <= duration_s) {
            return Err(err(
                "output_interval_s",
                format!("must be > 0 and <= duration_s ({duration_s} s), got {output_interval_s}"),
            ));
        }
        if duration_s / output_interval_s > MAX_OUTPUT_ROWS as f64 {
            return Err(err(
                "output_interval_s",
                format!(
                    "duration_s / output_interval_s = {:.0} rows; at most {MAX_OUTPUT_ROWS} are \
                     recorded: make the interval at least {} s",
                    duration_s / output_interval_s,
                    duration_s / MAX_OUTPUT_ROWS as f64
                ),
            ));
        }

        let road = Self::road(&f.road, &err)?;
        let (speed, speed_gains, speed_feedforward) = Self::speed(
            &f.speed,
            initial_speed_mps,
            target_speed_mps,
            file,
            base_dir,
            &err,
        )?;
        let (steering, wheelbase_overridden, max_angle_overridden) =
            Self::steering(&f.driver, &err)?;
        let (steering_law, optimal) = Self::law(&f.driver, &err)?;
        let maneuver = Self::maneuver(
            file,
            source,
            base_dir,
            f.maneuver,
            target_speed_mps,
            road.min_mu(),
            &err,
        )?;
        let faults = crate::faults::check(&f.faults, duration_s, &err)?;
        Ok(Self {
            file: file.to_string(),
            faults,
            name: f.name,
            description: f.description,
            duration_s,
            initial_speed_mps,
            target_speed_mps,
            output_interval_s,
            road,
            speed,
            speed_gains,
            speed_feedforward,
            steering_law,
            steering,
            optimal,
            wheelbase_overridden,
            max_angle_overridden,
            maneuver,
        })
    }

    fn road(r: &RoadFile, err: &impl Fn(&str, String) -> Fe) -> Result<Road, Fe> {
        let mu_ok = |field: &str, mu: f64| -> Result<f64, Fe> {
            if mu.is_finite() && mu > 0.0 && mu <= 1.5 {
                Ok(mu)
            } else {
                Err(err(
                    field,
                    format!("friction coefficient must lie in (0, 1.5], got {mu}"),
                ))
            }
        };
        if let Some(s) = &r.split {
            if r.mu.is_some() || !r.patches.is_empty() {
                return Err(err(
                    "road.split",
                    "a split-mu road takes its mu from `left_mu` and `right_mu`: remove `road.mu` and `road.patches`".into(),
                ));
            }
            for (field, v) in [
                ("road.split.point_x_m", s.point_x_m),
                ("road.split.point_y_m", s.point_y_m),
                ("road.split.heading_deg", s.heading_deg),
            ] {
                if !v.is_finite() {
                    return Err(err(field, format!("must be finite, got {v}")));
                }
            }
            return Ok(Road::SplitMu {
                x0_m: s.point_x_m,
                y0_m: s.point_y_m,
                heading_rad: s.heading_deg.to_radians(),
                mu_left: mu_ok("road.split.left_mu", s.left_mu)?,
                mu_right: mu_ok("road.split.right_mu", s.right_mu)?,
            });
        }
        let Some(mu) = r.mu else {
            return Err(err(
                "road.mu",
                "missing: give the road's friction coefficient `mu` (or a `[road.split]` table)"
                    .into(),
            ));
        };
        let mu = mu_ok("road.mu", mu)?;
        if r.patches.is_empty() {
            return Ok(Road::Uniform { mu });
        }
        let mut patches = Vec::new();
        for (i, p) in r.patches.iter().enumerate() {
            let field = |name: &str| format!("road.patches[{i}].{name}");
            let pmu = mu_ok(&field("mu"), p.mu)?;
            if p.x_min_m.is_nan() || p.x_max_m.is_nan() || p.x_min_m >= p.x_max_m {
                return Err(err(
                    &field("x_max_m"),
                    format!("must be > x_min_m ({} m), got {}", p.x_min_m, p.x_max_m),
                ));
            }
            if p.y_min_m.is_nan() || p.y_max_m.is_nan() || p.y_min_m >= p.y_max_m {
                return Err(err(
                    &field("y_max_m"),
                    format!("must be > y_min_m ({} m), got {}", p.y_min_m, p.y_max_m),
                ));
            }
            patches.push(FrictionPatch {
                x_min_m: p.x_min_m,
                x_max_m: p.x_max_m,
                y_min_m: p.y_min_m,
                y_max_m: p.y_max_m,
                mu: pmu,
            });
        }
        Ok(Road::Patches {
            base_mu: mu,
            patches,
        })
    }

    fn speed(
        s: &SpeedFile,
        u0: f64,
        target: f64,
        file: &str,
        base_dir: &FsPath,
        err: &impl Fn(&str, String) -> Fe,
    ) -> Result<(SpeedSpec, SpeedGains, bool), Fe> {
        let opt_nonneg = |field: &str, v: Option<f64>, strict: bool| -> Result<Option<f64>, Fe> {
            match v {
                Some(x) if !x.is_finite() || x < 0.0 || (strict && x == 0.0) => Err(err(
                    field,
                    format!("must be {} 0, got {x}", if strict { ">" } else { ">=" }),
                )),
                other => Ok(other),
            }
        };
        let gains = SpeedGains {
            kp_n_per_mps: opt_nonneg("speed.kp_n_per_mps", s.kp_n_per_mps, false)?,
            ki_n_per_m: opt_nonneg("speed.ki_n_per_m", s.ki_n_per_m, false)?,
            max_force_n: opt_nonneg("speed.max_force_n", s.max_force_n, true)?,
        };
        // Fields that only make sense for some modes: say so rather than ignore them.
        let only = |field: &str, present: bool, modes: &str| -> Result<(), Fe> {
            if present {
                Err(err(
                    &format!("speed.{field}"),
                    format!("only used with mode {modes}"),
                ))
            } else {
                Ok(())
            }
        };
        let hold_fields = s.hold_band_kmh.is_some()
            || s.settle_time_s.is_some()
            || s.hold_at_x_m.is_some()
            || s.hold_at_t_s.is_some();
        let read_table = |header: [&str; 2]| -> Result<TimeTable, Fe> {
            let Some(name) = &s.file else {
                return Err(err(
                    "speed.file",
                    format!(
                        "missing: this mode needs a CSV file with columns `{}, {}`",
                        header[0], header[1]
                    ),
                ));
            };
            read_csv_relative(file, base_dir, name, header, "speed.file", err)
        };
        let spec = match s.mode {
            SpeedModeFile::PedalHold => {
                only("file", s.file.is_some(), "trace or open_loop")?;
                only("ramp_time_s", s.ramp_time_s.is_some(), "ramp")?;
                let d = HoldRule::default();
                let band = opt_nonneg("speed.hold_band_kmh", s.hold_band_kmh, false)?
                    .map_or(d.band_mps, |v| v / 3.6);
                let settle =
                    opt_nonneg("speed.settle_time_s", s.settle_time_s, false)?.or(d.settle_s);
                let settle = if s.hold_when_settled == Some(false) {
                    None
                } else {
                    settle
                };
                for (field, v) in [
                    ("speed.hold_at_x_m", s.hold_at_x_m),
                    ("speed.hold_at_t_s", s.hold_at_t_s),
                ] {
                    if v.is_some_and(|x| !x.is_finite()) {
                        return Err(err(field, "must be finite".into()));
                    }
                }
                SpeedSpec::PedalHold(HoldRule {
                    band_mps: band,
                    settle_s: settle,
                    at_x_m: s.hold_at_x_m,
                    at_t_s: s.hold_at_t_s,
                })
            }
            SpeedModeFile::Trace => {
                only(
                    "hold_band_kmh/settle_time_s/hold_at_x_m/hold_at_t_s",
                    hold_fields,
                    "pedal_hold",
                )?;
                let t = read_table(["t_s", "speed_mps"])?;
                if let Some((_, v)) = t.samples().find(|(_, v)| *v < 0.0) {
                    return Err(err(
                        "speed.file",
                        format!("speeds must be >= 0, the trace has {v} m/s"),
                    ));
                }
                SpeedSpec::Trace(t)
            }
            SpeedModeFile::OpenLoop => {
                only(
                    "hold_band_kmh/settle_time_s/hold_at_x_m/hold_at_t_s",
                    hold_fields,
                    "pedal_hold",
                )?;
                SpeedSpec::OpenLoop(read_table(["t_s", "drive_force_n"])?)
            }
            SpeedModeFile::Coast => Self::coast(s, &only)?,
            SpeedModeFile::Ramp => {
                only("file", s.file.is_some(), "trace or open_loop")?;
                let start = opt_nonneg("speed.ramp_start_s", s.ramp_start_s, false)?.unwrap_or(0.0);
                let Some(len) = opt_nonneg("speed.ramp_time_s", s.ramp_time_s, true)? else {
                    return Err(err(
                        "speed.ramp_time_s",
                        "missing: a ramp needs its duration in s".into(),
                    ));
                };
                let t = TimeTable::new(&[(start, u0), (start + len, target)])
                    .map_err(|e| err("speed.ramp_time_s", e.to_string()))?;
                SpeedSpec::Trace(t)
            }
        };
        Ok((spec, gains, s.feedforward))
    }

    /// The `coast` mode: nothing regulates the speed, so every field of another mode and the
    /// speed controller's gains would be ignored; each is an error (`only` names it).
    fn coast(
        s: &SpeedFile,
        only: &dyn Fn(&str, bool, &str) -> Result<(), Fe>,
    ) -> Result<SpeedSpec, Fe> {
        only("file", s.file.is_some(), "trace or open_loop")?;
        let hold = s.hold_band_kmh.is_some()
            || s.settle_time_s.is_some()
            || s.hold_when_settled.is_some()
            || s.hold_at_x_m.is_some()
            || s.hold_at_t_s.is_some();
        only(
            "hold_band_kmh/settle_time_s/hold_when_settled/hold_at_x_m/hold_at_t_s",
            hold,
            "pedal_hold",
        )?;
        only(
            "ramp_start_s/ramp_time_s",
            s.ramp_start_s.is_some() || s.ramp_time_s.is_some(),
            "ramp",
        )?;
        only(
            "kp_n_per_mps/ki_n_per_m/max_force_n",
            s.kp_n_per_mps.is_some() || s.ki_n_per_m.is_some() || s.max_force_n.is_some(),
            "pedal_hold, trace, ramp or open_loop (coast has no speed controller)",
        )?;
        Ok(SpeedSpec::Coast)
    }

    fn steering(
        d: &DriverFile,
        err: &impl Fn(&str, String) -> Fe,
    ) -> Result<(SteeringParams, bool, bool), Fe> {
        let mut p = SteeringParams::default();
        let set = |v: Option<f64>, target: &mut f64| {
            if let Some(v) = v {
                *target = v;
            }
        };
        if d.law == LawFile::PurePursuit {
            set(d.preview_time_s, &mut p.preview_time_s);
        }
        set(d.min_preview_m, &mut p.min_preview_m);
        set(d.wheelbase_m, &mut p.wheelbase_m);
        set(d.path_gain, &mut p.path_gain);
        set(d.steering_ratio, &mut p.steering_ratio);
        set(d.reaction_delay_s, &mut p.reaction_delay_s);
        set(d.neuromuscular_lag_s, &mut p.neuromuscular_lag_s);
        set(
            d.max_road_wheel_angle_deg.map(f64::to_radians),
            &mut p.max_road_wheel_rad,
        );
        set(
            d.max_steering_wheel_rate_deg_per_s.map(f64::to_radians),
            &mut p.max_steering_wheel_rate_rad_s,
        );
        p.validate().map_err(
            |DriverError::BadParameter {
                 name,
                 value,
                 reason,
             }| {
                // Report in the file's own field names and units.
                let (field, value) = match name {
                    "max_road_wheel_rad" => ("max_road_wheel_angle_deg", value.to_degrees()),
                    "max_steering_wheel_rate_rad_s" => {
                        ("max_steering_wheel_rate_deg_per_s", value.to_degrees())
                    }
                    n => (n, value),
                };
                let reason = if field == "max_road_wheel_angle_deg" {
                    "must be in (0, 85] deg"
                } else {
                    reason
                };
                err(&format!("driver.{field}"), format!("{value}: {reason}"))
            },
        )?;
        Ok((
            p,
            d.wheelbase_m.is_some(),
            d.max_road_wheel_angle_deg.is_some(),
        ))
    }

    /// The steering law and the optimal law's parameters; a field the chosen law does not use
    /// is an error naming it.
    fn law(
        d: &DriverFile,
        err: &impl Fn(&str, String) -> Fe,
    ) -> Result<(SteeringLaw, OptimalPreviewParams), Fe> {
        let only = |field: &str, present: bool, law: &str| -> Result<(), Fe> {
            if present {
                Err(err(
                    &format!("driver.{field}"),
                    format!("only used with law = \"{law}\""),
                ))
            } else {
                Ok(())
            }
        };
        let mut o = OptimalPreviewParams::default();
        if d.law == LawFile::PurePursuit {
            only(
                "sample_time_s",
                d.sample_time_s.is_some(),
                "optimal_preview",
            )?;
            only(
                "accel_weight_s4_per_m2",
                d.accel_weight_s4_per_m2.is_some(),
                "optimal_preview",
            )?;
            only(
                "min_speed_mps",
                d.min_speed_mps.is_some(),
                "optimal_preview",
            )?;
            only(
                "internal_model",
                d.internal_model.is_some(),
                "optimal_preview",
            )?;
            only(
                "hand_rate_weight_s2",
                d.hand_rate_weight_s2.is_some(),
                "optimal_preview",
            )?;
            return Ok((SteeringLaw::PurePursuit, o));
        }
        only("min_preview_m", d.min_preview_m.is_some(), "pure_pursuit")?;
        only("wheelbase_m", d.wheelbase_m.is_some(), "pure_pursuit")?;
        only("path_gain", d.path_gain.is_some(), "pure_pursuit")?;
        for (v, target) in [
            (d.preview_time_s, &mut o.preview_time_s),
            (d.sample_time_s, &mut o.sample_time_s),
            (d.accel_weight_s4_per_m2, &mut o.accel_weight_s4_per_m2),
            (d.min_speed_mps, &mut o.min_speed_mps),
            (d.hand_rate_weight_s2, &mut o.hand_rate_weight_s2),
        ] {
            if let Some(v) = v {
                *target = v;
            }
        }
        if let Some(m) = d.internal_model {
            o.internal_model = match m {
                InternalModelFile::Vehicle => InternalModel::Vehicle,
                InternalModelFile::Controlled => InternalModel::Controlled,
            };
        }
        o.validate().map_err(
            |DriverError::BadParameter {
                 name,
                 value,
                 reason,
             }| err(&format!("driver.{name}"), format!("{value}: {reason}")),
        )?;
        Ok((SteeringLaw::OptimalPreview, o))
    }

    #[allow(clippy::too_many_arguments)]
    fn maneuver(
        file: &str,
        source: &str,
        base_dir: &FsPath,
        mut table: toml::Table,
        target_speed_mps: f64,
        min_mu: f64,
        err: &impl Fn(&str, String) -> Fe,
    ) -> Result<Maneuver, Fe> {
        let kind = maneuver_kind(&mut table, err)?;
        fn parse<T: serde::de::DeserializeOwned>(
            file: &str,
            source: &str,
            table: toml::Table,
        ) -> Result<T, FileError> {
            from_table(file, source, "maneuver", table).map_err(sharpen)
        }
        let c = ManeuverChecks { err };
        match kind.as_str() {
            "double_lane_change" => {
                double_lane_change(parse(file, source, table)?, target_speed_mps, min_mu, &c)
            }
            "iso3888_double_lane_change" => iso3888(parse(file, source, table)?, &c),
            "step_steer" => step_steer(parse(file, source, table)?, &c),
            "steady_state_circle" => steady_state_circle(parse(file, source, table)?, &c),
            "slowly_increasing_steer" => slowly_increasing_steer(parse(file, source, table)?, &c),
            "sine_with_dwell" => sine_with_dwell(parse(file, source, table)?, &c),
            "open_loop_steer" => open_loop_steer(file, base_dir, parse(file, source, table)?, err),
            _ => unreachable_kind(&kind, err),
        }
    }

    /// The reference path: the lane change or circle the driver follows, or the straight
    /// start line (world x axis) for open-loop maneuvers, against which the lateral error is
    /// reported.
    pub fn reference_path(&self) -> Path {
        match &self.maneuver {
            Maneuver::DoubleLaneChange(d) => Path::SmoothDlc(*d),
            Maneuver::Iso3888 { layout, .. } => Path::Iso3888(*layout),
            Maneuver::SteadyStateCircle { radius_m } => {
                Path::Circle(Circle::from_origin(*radius_m))
            }
            _ => Path::Line(Line::X_AXIS),
        }
    }

    /// Whether the preview driver steers (otherwise the steering is an open-loop program).
    pub fn is_closed_loop_steering(&self) -> bool {
        matches!(
            self.maneuver,
            Maneuver::DoubleLaneChange(_)
                | Maneuver::Iso3888 { .. }
                | Maneuver::SteadyStateCircle { .. }
        )
    }

    /// The open-loop δ₁ program, `None` for closed-loop maneuvers. For a sine with dwell
    /// whose file gives neither amplitude nor angle at 0.3 g, `angle_at_0_3g_rad` \[rad\] must
    /// be supplied (e.g. from the linear model: [`multiaxle_driver::driver::angle_for_lateral_accel_rad`]).
    pub fn steer_program(
        &self,
        angle_at_0_3g_rad: Option<f64>,
    ) -> Result<Option<SteerProgram>, DriverError> {
        Ok(Some(match &self.maneuver {
            Maneuver::DoubleLaneChange(_)
            | Maneuver::Iso3888 { .. }
            | Maneuver::SteadyStateCircle { .. } => return Ok(None),
            Maneuver::StepSteer {
                angle_rad,
                start_s,
                ramp_s,
            } => SteerProgram::Step {
                angle_rad: *angle_rad,
                start_s: *start_s,
                ramp_s: *ramp_s,
            },
            Maneuver::SlowlyIncreasingSteer {
                rate_rad_s,
                max_rad,
                start_s,
            } => SteerProgram::Ramp {
                rate_rad_s: *rate_rad_s,
                start_s: *start_s,
                max_rad: *max_rad,
            },
            Maneuver::SineWithDwell {
                amplitude,
                frequency_hz,
                dwell_s,
                start_s,
                left_first,
            } => {
                let a = match *amplitude {
                    SineAmplitude::Angle(a) => a,
                    SineAmplitude::ScaledFrom0_3g {
                        angle_at_0_3g_rad,
                        scale,
                    } => sine_with_dwell_amplitude_rad(angle_at_0_3g_rad, scale),
                    SineAmplitude::ScaledFromVehicle { scale } => {
                        let base = angle_at_0_3g_rad
                            .filter(|a| a.is_finite() && *a != 0.0)
                            .ok_or(DriverError::BadParameter {
                            name: "angle_at_0_3g_rad",
                            value: angle_at_0_3g_rad.unwrap_or(f64::NAN),
                            reason:
                                "the scenario scales the sine from the angle at 0.3 g: supply it",
                        })?;
                        sine_with_dwell_amplitude_rad(base.abs(), scale)
                    }
                };
                SteerProgram::SineWithDwell {
                    amplitude_rad: if *left_first { a } else { -a },
                    frequency_hz: *frequency_hz,
                    dwell_s: *dwell_s,
                    start_s: *start_s,
                }
            }
            Maneuver::OpenLoopSteer { table, .. } => SteerProgram::Table(table.clone()),
        }))
    }

    /// The cones of an ISO 3888-1 course (empty for other maneuvers).
    pub fn cones(&self) -> Vec<Cone> {
        match &self.maneuver {
            Maneuver::Iso3888 { layout, .. } => layout.cones(),
            _ => Vec::new(),
        }
    }

    /// The speed controller for a vehicle of mass `mass_kg` \[kg\]: the file's gains where
    /// given, else [`SpeedParams::for_mass`].
    pub fn speed_controller(&self, mass_kg: f64) -> Result<SpeedController, DriverError> {
        let d = SpeedParams::for_mass(mass_kg);
        let params = SpeedParams {
            kp_n_per_mps: self.speed_gains.kp_n_per_mps.unwrap_or(d.kp_n_per_mps),
            ki_n_per_m: self.speed_gains.ki_n_per_m.unwrap_or(d.ki_n_per_m),
            max_force_n: self.speed_gains.max_force_n.unwrap_or(d.max_force_n),
        };
        let mode = match &self.speed {
            SpeedSpec::PedalHold(hold) => SpeedMode::PedalHold {
                target_mps: self.target_speed_mps,
                hold: *hold,
            },
            SpeedSpec::Trace(t) => SpeedMode::Trace {
                speed: t.clone(),
                feedforward_mass_kg: self.speed_feedforward.then_some(mass_kg),
            },
            SpeedSpec::OpenLoop(t) => SpeedMode::OpenLoop { force: t.clone() },
            SpeedSpec::Coast => SpeedMode::Coast,
        };
        SpeedController::new(mode, params)
    }

    /// The complete driver for this scenario and vehicle.
    pub fn build_driver(&self, ctx: &DriverContext) -> Result<Driver, DriverError> {
        self.build_driver_sharing(ctx, None)
    }

    /// [`Scenario::build_driver`] with an optimal preview driver's gain designs, its set-up
    /// design included, taken from and kept in `designs` (see [`DesignCache`]): the same
    /// driver, bit for bit, and the same error for a vehicle the law cannot handle.
    pub fn build_driver_sharing(
        &self,
        ctx: &DriverContext,
        designs: Option<std::sync::Arc<DesignCache>>,
    ) -> Result<Driver, DriverError> {
        let mut p = self.steering;
        if !self.wheelbase_overridden {
            p.wheelbase_m = ctx.wheelbase_m;
        }
        if !self.max_angle_overridden {
            p.max_road_wheel_rad = ctx.max_road_wheel_rad;
        }
        let steering = match self.steer_program(ctx.angle_at_0_3g_rad)? {
            None if self.steering_law == SteeringLaw::PurePursuit => Steering::Preview(
                PreviewDriver::new(p, self.reference_path(), ctx.min_step_s)?,
            ),
            None => Steering::OptimalPreview(Box::new(OptimalPreviewDriver::sharing_designs(
                p,
                self.optimal,
                DesignVehicle {
                    linear: ctx.linear,
                    actuator_lag_s: ctx.steering_lag_s,
                    yaw_feedforward: match self.optimal.internal_model {
                        InternalModel::Vehicle => None,
                        InternalModel::Controlled => ctx.yaw_feedforward,
                    },
                },
                self.reference_path(),
                designs,
            )?)),
            Some(program) => {
                p.validate()?;
                Steering::OpenLoop {
                    program,
                    steering_ratio: p.steering_ratio,
                    path: self.reference_path(),
                }
            }
        };
        Ok(Driver {
            steering,
            speed: self.speed_controller(ctx.mass_kg)?,
        })
    }
}

/// Takes `maneuver.kind` out of the table and checks it names a known maneuver, suggesting
/// the nearest known name for a typo.
fn maneuver_kind(table: &mut toml::Table, err: &impl Fn(&str, String) -> Fe) -> Result<String, Fe> {
    let known = MANEUVER_KINDS.map(|k| format!("`{k}`")).join(", ");
    let kind = match table.remove("kind") {
        None => {
            return Err(err(
                "maneuver.kind",
                format!("missing: name the maneuver, one of {known}"),
            ))
        }
        Some(toml::Value::String(s)) => s,
        Some(other) => {
            return Err(err(
                "maneuver.kind",
                format!("must be a string, one of {known}; got {other}"),
            ))
        }
    };
    if !MANEUVER_KINDS.contains(&kind.as_str()) {
        let best = MANEUVER_KINDS
            .iter()
            .map(|k| (edit_distance(&kind, k), *k))
            .min()
            .filter(|(d, _)| *d <= 4);
        let hint = best.map_or(String::new(), |(_, k)| format!("; did you mean `{k}`?"));
        return Err(err(
            "maneuver.kind",
            format!("unknown maneuver `{kind}`{hint} (known: {known})"),
        ));
    }
    Ok(kind)
}

/// The range checks shared by the maneuver kinds; each error names `maneuver.<field>`.
struct ManeuverChecks<'a, E: Fn(&str, String) -> Fe> {
    err: &'a E,
}

impl<E: Fn(&str, String) -> Fe> ManeuverChecks<'_, E> {
    fn finite(&self, field: &str, v: f64) -> Result<f64, Fe> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err((self.err)(
                &format!("maneuver.{field}"),
                format!("must be finite, got {v}"),
            ))
        }
    }

    fn positive(&self, field: &str, v: f64) -> Result<f64, Fe> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err((self.err)(
                &format!("maneuver.{field}"),
                format!("must be > 0, got {v}"),
            ))
        }
    }

    fn nonneg(&self, field: &str, v: f64) -> Result<f64, Fe> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err((self.err)(
                &format!("maneuver.{field}"),
                format!("must be >= 0, got {v}"),
            ))
        }
    }
}

/// `double_lane_change`: the smooth lane change, its transition given as a length or sized
/// so that the peak lateral acceleration is a fraction of μ g at the target speed.
fn double_lane_change(
    m: DlcFile,
    target_speed_mps: f64,
    min_mu: f64,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let err = c.err;
    c.finite("start_x_m", m.start_x_m)?;
    let w = c.positive("lateral_offset_m", m.lateral_offset_m)?;
    if w > 20.0 {
        return Err(err(
            "maneuver.lateral_offset_m",
            format!("{w} m is not a lane change (<= 20 m)"),
        ));
    }
    c.nonneg("hold_length_m", m.hold_length_m)?;
    let length = match (m.transition_length_m, m.peak_ay_mu_fraction) {
        (Some(_), Some(_)) => {
            return Err(err(
                "maneuver.peak_ay_mu_fraction",
                "give either `transition_length_m` or `peak_ay_mu_fraction`, not both".into(),
            ))
        }
        (Some(l), None) => c.positive("transition_length_m", l)?,
        (None, frac) => {
            let frac = frac.unwrap_or(0.7);
            if !(frac.is_finite() && frac > 0.0 && frac <= 1.2) {
                return Err(err(
                    "maneuver.peak_ay_mu_fraction",
                    format!("must lie in (0, 1.2], got {frac}"),
                ));
            }
            SmoothDlc::transition_length_for_peak_ay(w, target_speed_mps, frac * min_mu * G).ok_or_else(|| {
                err(
                    "target_speed_kmh",
                    "sizing the lane change by `peak_ay_mu_fraction` needs a target speed > 0 (or give `maneuver.transition_length_m`)".into(),
                )
            })?
        }
    };
    Ok(Maneuver::DoubleLaneChange(SmoothDlc {
        start_x_m: m.start_x_m,
        lateral_offset_m: if m.left_first { w } else { -w },
        transition_length_m: length,
        hold_length_m: m.hold_length_m,
    }))
}

/// `iso3888_double_lane_change`: the ISO 3888-1 cone layout sized by the vehicle width and
/// the body rectangle the cone check uses.
fn iso3888(
    m: IsoFile,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let err = c.err;
    c.finite("start_x_m", m.start_x_m)?;
    let b = c.positive("vehicle_width_m", m.vehicle_width_m)?;
    if b > 6.0 {
        return Err(err(
            "maneuver.vehicle_width_m",
            format!("{b} m is wider than any road vehicle (<= 6 m)"),
        ));
    }
    let l = c.positive("vehicle_length_m", m.vehicle_length_m)?;
    c.nonneg("front_overhang_m", m.front_overhang_m)?;
    c.nonneg(
        "reference_behind_first_axle_m",
        m.reference_behind_first_axle_m,
    )?;
    if m.front_overhang_m + m.reference_behind_first_axle_m > l {
        return Err(err(
            "maneuver.reference_behind_first_axle_m",
            format!(
                "the reference point lies behind the body ({} + {} > {l} m)",
                m.front_overhang_m, m.reference_behind_first_axle_m
            ),
        ));
    }
    c.positive("lane_offset_m", m.lane_offset_m)?;
    c.positive("cone_spacing_m", m.cone_spacing_m)?;
    c.nonneg("cone_radius_m", m.cone_radius_m)?;
    Ok(Maneuver::Iso3888 {
        layout: Iso3888Layout {
            vehicle_width_m: b,
            start_x_m: m.start_x_m,
            lane_offset_m: m.lane_offset_m,
            first_turn_left: m.left_first,
            cone_spacing_m: m.cone_spacing_m,
            cone_radius_m: m.cone_radius_m,
        },
        body: BodyRect::new(l, b, m.front_overhang_m, m.reference_behind_first_axle_m),
    })
}

/// `step_steer`: a ramped step of the first-axle inner steering angle.
fn step_steer(
    m: StepFile,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let a = c.finite("angle_deg", m.angle_deg)?;
    if a == 0.0 || a.abs() > 45.0 {
        return Err((c.err)(
            "maneuver.angle_deg",
            format!("the first-axle inner angle must be non-zero and at most 45 deg in size (> 0 steers left), got {a}"),
        ));
    }
    Ok(Maneuver::StepSteer {
        angle_rad: a.to_radians(),
        start_s: c.nonneg("start_time_s", m.start_time_s)?,
        ramp_s: c.nonneg("ramp_time_s", m.ramp_time_s)?,
    })
}

/// `steady_state_circle`: a circle of signed radius (> 0 turns left).
fn steady_state_circle(
    m: CircleFile,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let r = c.finite("radius_m", m.radius_m)?;
    if r.abs() < 5.0 {
        return Err((c.err)(
            "maneuver.radius_m",
            format!("|radius| must be >= 5 m (> 0 turns left), got {r}"),
        ));
    }
    Ok(Maneuver::SteadyStateCircle { radius_m: r })
}

/// `slowly_increasing_steer`: a steering ramp at a constant rate up to a maximum angle.
fn slowly_increasing_steer(
    m: SlowSteerFile,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let rate = c.finite("rate_deg_per_s", m.rate_deg_per_s)?;
    if rate == 0.0 || rate.abs() > 10.0 {
        return Err((c.err)(
            "maneuver.rate_deg_per_s",
            format!("must be non-zero and at most 10 deg/s in size, got {rate}"),
        ));
    }
    let max = c.positive("max_angle_deg", m.max_angle_deg)?;
    if max > 45.0 {
        return Err((c.err)(
            "maneuver.max_angle_deg",
            format!("must be at most 45 deg, got {max}"),
        ));
    }
    Ok(Maneuver::SlowlyIncreasingSteer {
        rate_rad_s: rate.to_radians(),
        max_rad: max.to_radians(),
        start_s: c.nonneg("start_time_s", m.start_time_s)?,
    })
}

/// `sine_with_dwell`: the sine-with-dwell steer, its amplitude given as an angle, scaled
/// from the angle at 0.3 g, or scaled from the vehicle's own 0.3 g angle.
fn sine_with_dwell(
    m: SineFile,
    c: &ManeuverChecks<'_, impl Fn(&str, String) -> Fe>,
) -> Result<Maneuver, Fe> {
    let err = c.err;
    let f = c.positive("frequency_hz", m.frequency_hz)?;
    let dwell = c.nonneg("dwell_s", m.dwell_s)?;
    let scale = c.positive("amplitude_scale", m.amplitude_scale)?;
    let angle_ok = |field: &str, v: f64| -> Result<f64, Fe> {
        if v.is_finite() && v > 0.0 && v <= 45.0 {
            Ok(v.to_radians())
        } else {
            Err(err(
                &format!("maneuver.{field}"),
                format!("must lie in (0, 45] deg (the sign comes from `left_first`), got {v}"),
            ))
        }
    };
    let amplitude = match (m.amplitude_deg, m.angle_at_0_3g_deg) {
        (Some(_), Some(_)) => {
            return Err(err(
                "maneuver.amplitude_deg",
                "give either `amplitude_deg` or `angle_at_0_3g_deg`, not both".into(),
            ))
        }
        (Some(a), None) => SineAmplitude::Angle(angle_ok("amplitude_deg", a)?),
        (None, Some(a)) => SineAmplitude::ScaledFrom0_3g {
            angle_at_0_3g_rad: angle_ok("angle_at_0_3g_deg", a)?,
            scale,
        },
        (None, None) => SineAmplitude::ScaledFromVehicle { scale },
    };
    Ok(Maneuver::SineWithDwell {
        amplitude,
        frequency_hz: f,
        dwell_s: dwell,
        start_s: c.nonneg("start_time_s", m.start_time_s)?,
        left_first: m.left_first,
    })
}

/// `open_loop_steer`: a steering table (`t_s, delta1_rad`) read from a CSV file relative to
/// the scenario file.
fn open_loop_steer(
    file: &str,
    base_dir: &FsPath,
    m: OpenLoopFile,
    err: &impl Fn(&str, String) -> Fe,
) -> Result<Maneuver, Fe> {
    let Some(name) = m.file else {
        return Err(err(
            "maneuver.file",
            "missing: give the CSV table (`t_s, delta1_rad`) relative to this file".into(),
        ));
    };
    let table = read_csv_relative(
        file,
        base_dir,
        &name,
        ["t_s", "delta1_rad"],
        "maneuver.file",
        err,
    )?;
    if let Some((t, v)) = table.samples().find(|(_, v)| v.abs() > 1.0) {
        return Err(err("maneuver.file", format!("the table steers {v} rad at t = {t} s: beyond 1 rad (57 deg); are the angles in degrees?")));
    }
    Ok(Maneuver::OpenLoopSteer {
        file: base_dir.join(&name),
        table,
    })
}

fn unreachable_kind(kind: &str, err: &impl Fn(&str, String) -> Fe) -> Result<Maneuver, Fe> {
    // Guarded by the MANEUVER_KINDS check above; kept as an error rather than a panic.
    Err(err("maneuver.kind", format!("unknown maneuver `{kind}`")))
}

fn read_csv_relative(
    file: &str,
    base_dir: &FsPath,
    name: &str,
    header: [&str; 2],
    field: &str,
    err: &impl Fn(&str, String) -> Fe,
) -> Result<TimeTable, Fe> {
    let path = base_dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        err(
            field,
            format!(
                "cannot read `{}` (relative to the scenario file {file}): {e}",
                path.display()
            ),
        )
    })?;
    parse_csv(&path.display().to_string(), &text, header)
}
