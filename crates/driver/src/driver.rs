//! The driver (SPEC §7): two closed-loop path followers with reaction delay and
//! neuromuscular lag acting on the first-axle road-wheel angle δ₁ through a steering ratio —
//! the model-based optimal preview law of [`crate::optimal`] (the default for closed-loop
//! scenarios) and the single-point pure-pursuit law below —, open-loop steering programs for
//! the open-loop maneuvers, and a longitudinal controller that produces the total
//! drive-force demand.
//!
//! Signs are ISO 8855 (SPEC §1): δ > 0 steers left, drive force > 0 drives forward and < 0
//! brakes.
//!
//! **Pure-pursuit steering law.** The preview point P lies a distance L_p = max(L_min, u·T_p) ahead of the
//! vehicle along its heading. Its foot point Q on the reference path is the target; with
//! (Δx, Δy) the position of Q in the vehicle frame, the driver asks for the curvature of the
//! circle through the vehicle, tangent to its heading, that passes through Q, and the
//! kinematic first-axle angle that yields it about the turn centre on the reference axle
//! (SPEC §2, eq. (3)):
//!
//! ```text
//! κ_cmd = 2 Δy / (Δx² + Δy²)          δ_cmd = atan(g · L_1k · κ_cmd)
//! ```
//!
//! (a pure-pursuit form of single-point preview: exact on circles, no steady error on a
//! straight line). The command then passes a reaction delay τ_d (a ring buffer of fixed
//! capacity, chosen at construction), a first-order neuromuscular lag τ_n, the angle limit
//! and the rate limit.

use crate::optimal::OptimalPreviewDriver;
use crate::table::TimeTable;
use multiaxle_world::path::Path;

/// Standard gravity \[m/s²\], for the default force limit.
const G: f64 = 9.806_65;

/// Parameters of the steering driver. The reaction delay, neuromuscular lag, steering ratio
/// and limits serve both laws; `preview_time_s`, `min_preview_m`, `wheelbase_m` and
/// `path_gain` only the pure-pursuit law (the optimal law has its own
/// [`crate::optimal::OptimalPreviewParams`]).
///
/// The defaults suit a 12–20 m, 8-axle heavy vehicle such as the default vehicle:
/// - `preview_time_s` 1.2 s: long vehicles need 1–1.5 s of preview to stay stable with
///   their slow yaw response (a car driver uses 0.5–1 s); at 80 km/h that is 27 m, about
///   twice the vehicle length;
/// - `min_preview_m` 8 m: at walking pace the preview must still reach beyond the front
///   axle group, or the law becomes a high-gain, twitchy one;
/// - `wheelbase_m` 6.15 m: L_15 of the default vehicle (axle 1 to the non-steered reference
///   axle 5), the kinematic wheelbase of the linkage; use the vehicle's own L_1k;
/// - `steering_ratio` 20: heavy-truck steering gears are 18–25 : 1;
/// - `reaction_delay_s` 0.15 s and `neuromuscular_lag_s` 0.1 s: the usual values for an
///   attentive driver in a closed-course test;
/// - `max_road_wheel_rad` 35°: the default vehicle's largest inner angle of axle 1;
/// - `max_steering_wheel_rate_rad_s` 600 °/s: a brisk but human hand-over-hand rate (30 °/s
///   at the road wheel through the ratio).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteeringParams {
    /// Preview time T_p \[s\].
    pub preview_time_s: f64,
    /// Smallest preview distance L_min \[m\].
    pub min_preview_m: f64,
    /// Kinematic wheelbase L_1k from the first axle to the reference axle \[m\].
    pub wheelbase_m: f64,
    /// Gain g on the commanded curvature \[–\] (1: purely kinematic).
    pub path_gain: f64,
    /// Steering-wheel angle per road-wheel angle of axle 1 \[–\].
    pub steering_ratio: f64,
    /// Reaction delay τ_d \[s\].
    pub reaction_delay_s: f64,
    /// Neuromuscular first-order lag τ_n \[s\].
    pub neuromuscular_lag_s: f64,
    /// Largest |δ₁| \[rad\].
    pub max_road_wheel_rad: f64,
    /// Largest steering-wheel rate \[rad/s\].
    pub max_steering_wheel_rate_rad_s: f64,
}

impl Default for SteeringParams {
    fn default() -> Self {
        Self {
            preview_time_s: 1.2,
            min_preview_m: 8.0,
            wheelbase_m: 6.15,
            path_gain: 1.0,
            steering_ratio: 20.0,
            reaction_delay_s: 0.15,
            neuromuscular_lag_s: 0.1,
            max_road_wheel_rad: 35f64.to_radians(),
            max_steering_wheel_rate_rad_s: 600f64.to_radians(),
        }
    }
}

/// A driver parameter that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DriverError {
    /// A parameter is out of its range.
    #[error("driver parameter `{name}` = {value}: {reason}")]
    BadParameter {
        /// Field name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
}

pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), DriverError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(DriverError::BadParameter {
            name,
            value,
            reason,
        })
    }
}

impl SteeringParams {
    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<(), DriverError> {
        check(
            "preview_time_s",
            self.preview_time_s,
            self.preview_time_s > 0.0,
            "must be > 0",
        )?;
        check(
            "min_preview_m",
            self.min_preview_m,
            self.min_preview_m > 0.0,
            "must be > 0",
        )?;
        check(
            "wheelbase_m",
            self.wheelbase_m,
            self.wheelbase_m > 0.0,
            "must be > 0",
        )?;
        check(
            "path_gain",
            self.path_gain,
            self.path_gain > 0.0,
            "must be > 0",
        )?;
        check(
            "steering_ratio",
            self.steering_ratio,
            self.steering_ratio > 0.0,
            "must be > 0",
        )?;
        check(
            "reaction_delay_s",
            self.reaction_delay_s,
            (0.0..=2.0).contains(&self.reaction_delay_s),
            "must be in [0, 2] s",
        )?;
        check(
            "neuromuscular_lag_s",
            self.neuromuscular_lag_s,
            (0.0..=2.0).contains(&self.neuromuscular_lag_s),
            "must be in [0, 2] s",
        )?;
        check(
            "max_road_wheel_rad",
            self.max_road_wheel_rad,
            self.max_road_wheel_rad > 0.0 && self.max_road_wheel_rad < 1.5,
            "must be in (0, 1.5) rad",
        )?;
        check(
            "max_steering_wheel_rate_rad_s",
            self.max_steering_wheel_rate_rad_s,
            self.max_steering_wheel_rate_rad_s > 0.0,
            "must be > 0",
        )?;
        Ok(())
    }
}

/// What the driver perceives at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriverInputs {
    /// Time since the start of the run \[s\].
    pub t_s: f64,
    /// World x of the vehicle's reference point (centre of mass) \[m\].
    pub x_m: f64,
    /// World y of the reference point \[m\].
    pub y_m: f64,
    /// Heading ψ \[rad\].
    pub psi_rad: f64,
    /// Longitudinal speed u \[m/s\].
    pub u_mps: f64,
    /// Yaw rate r \[rad/s\] (used by the optimal preview law; the single-point law does not).
    pub yaw_rate_radps: f64,
    /// Lateral velocity v of the reference point in the vehicle frame \[m/s\], positive left
    /// (the optimal preview law's sideslip β = atan(v / u); the single-point law does not
    /// use it).
    pub v_mps: f64,
}

/// Steering output of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SteeringOutput {
    /// Steering-wheel angle \[rad\] (road-wheel angle × steering ratio).
    pub steering_wheel_rad: f64,
    /// First-axle (inner-wheel) road-wheel angle δ₁ \[rad\], after delay, lag and limits.
    pub road_wheel_rad: f64,
    /// The undelayed, unfiltered command δ_cmd \[rad\] (0 for open-loop steering).
    pub command_rad: f64,
    /// Signed lateral distance of the vehicle from the reference path \[m\], positive left.
    pub lateral_error_m: f64,
}

/// Fixed-capacity delay line of time-stamped samples: the capacity is chosen at
/// construction so that stepping never allocates.
#[derive(Clone, Debug)]
struct DelayLine {
    t: Vec<f64>,
    v: Vec<f64>,
    head: usize,
    len: usize,
    wrapped: bool,
}

impl DelayLine {
    fn new(capacity: usize) -> Self {
        let capacity = capacity.max(2);
        Self {
            t: vec![0.0; capacity],
            v: vec![0.0; capacity],
            head: 0,
            len: 0,
            wrapped: false,
        }
    }

    fn push(&mut self, t: f64, v: f64) {
        let cap = self.t.len();
        self.t[self.head] = t;
        self.v[self.head] = v;
        self.head = (self.head + 1) % cap;
        if self.len < cap {
            self.len += 1;
        } else {
            self.wrapped = true;
        }
    }

    /// Value at time `tq`, linearly interpolated. Before the first sample: `initial`; if the
    /// buffer has overwritten the samples needed (steps smaller than planned), the oldest
    /// kept sample, i.e. a slightly shorter delay.
    fn at(&self, tq: f64, initial: f64) -> f64 {
        let cap = self.t.len();
        let idx = |k: usize| (self.head + cap - 1 - k) % cap; // k = 0: newest
        if self.len == 0 {
            return initial;
        }
        let mut newer = idx(0);
        if tq >= self.t[newer] {
            return self.v[newer];
        }
        for k in 1..self.len {
            let i = idx(k);
            if self.t[i] <= tq {
                let (t0, t1) = (self.t[i], self.t[newer]);
                let w = if t1 > t0 { (tq - t0) / (t1 - t0) } else { 1.0 };
                return self.v[i] + (self.v[newer] - self.v[i]) * w;
            }
            newer = i;
        }
        if self.wrapped {
            self.v[idx(self.len - 1)]
        } else {
            initial
        }
    }
}

/// The driver's hand and the steering gear, shared by both laws: the (already delayed)
/// command `input_rad` \[rad\] through the neuromuscular first-order lag (state `lagged_rad`),
/// the angle limit and the steering-wheel rate limit (state `out_rad`, the road-wheel angle),
/// over one step of `dt_s` \[s\].
/// A command `v` \[rad\] within ±`limit_rad`; 0 if it is not finite.
pub(crate) fn within_limit_or_zero(v: f64, limit_rad: f64) -> f64 {
    if v.is_finite() {
        v.clamp(-limit_rad, limit_rad)
    } else {
        0.0
    }
}

/// Whether a driver step can be taken: a positive finite step and a finite pose and speed.
pub(crate) fn usable_step(dt_s: f64, i: &DriverInputs) -> bool {
    let finite = [i.t_s, i.x_m, i.y_m, i.psi_rad, i.u_mps]
        .iter()
        .all(|v| v.is_finite());
    dt_s > 0.0 && dt_s.is_finite() && finite
}

pub(crate) fn hand_output(
    p: &SteeringParams,
    dt_s: f64,
    input_rad: f64,
    lagged_rad: &mut f64,
    out_rad: &mut f64,
) {
    // Exact discretisation of τ ẏ = u − y over the step (stable for any dt).
    let alpha = if p.neuromuscular_lag_s > 0.0 {
        1.0 - (-dt_s / p.neuromuscular_lag_s).exp()
    } else {
        1.0
    };
    *lagged_rad += alpha * (input_rad - *lagged_rad);
    let target = lagged_rad.clamp(-p.max_road_wheel_rad, p.max_road_wheel_rad);
    let max_step = p.max_steering_wheel_rate_rad_s / p.steering_ratio * dt_s;
    *out_rad += (target - *out_rad).clamp(-max_step, max_step);
    // The limits act on the hand itself, which is the lag's state: a lag state left running
    // ahead of a rate-limited hand would keep pulling it on after the need has passed (the
    // windup of a rate limiter), and in a quick lane change that grows into an oscillation.
    *lagged_rad = *out_rad;
}

/// The single-point preview path-following driver (see the module docs for the law).
#[derive(Clone, Debug)]
pub struct PreviewDriver {
    params: SteeringParams,
    path: Path,
    delay: DelayLine,
    lagged_rad: f64,
    out_rad: f64,
    last: SteeringOutput,
}

impl PreviewDriver {
    /// A driver following `path`. `min_step_s` \[s\] is the smallest time step `step` will be
    /// called with; it sizes the delay buffer (capacity ⌈τ_d / min_step⌉ + 2).
    pub fn new(params: SteeringParams, path: Path, min_step_s: f64) -> Result<Self, DriverError> {
        params.validate()?;
        check(
            "min_step_s",
            min_step_s,
            min_step_s > 1e-6,
            "must be > 1e-6 s",
        )?;
        let n = (params.reaction_delay_s / min_step_s).ceil();
        check(
            "min_step_s",
            min_step_s,
            n <= 1.0e6,
            "too small for the reaction delay (more than 10^6 buffered samples)",
        )?;
        Ok(Self {
            params,
            path,
            delay: DelayLine::new(n as usize + 2),
            lagged_rad: 0.0,
            out_rad: 0.0,
            last: SteeringOutput::default(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &SteeringParams {
        &self.params
    }

    /// The reference path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Preview distance at speed `u_mps` \[m\]: max(L_min, |u|·T_p).
    pub fn preview_distance_m(&self, u_mps: f64) -> f64 {
        let u = if u_mps.is_finite() { u_mps.abs() } else { 0.0 };
        self.params
            .min_preview_m
            .max(u * self.params.preview_time_s)
    }

    /// The undelayed command δ_cmd \[rad\] for the perceived state.
    pub fn command_rad(&self, i: &DriverInputs) -> f64 {
        let lp = self.preview_distance_m(i.u_mps);
        let (s, c) = i.psi_rad.sin_cos();
        let q = self.path.project(i.x_m + lp * c, i.y_m + lp * s).point;
        let (gx, gy) = (q.x_m - i.x_m, q.y_m - i.y_m);
        let dx = gx * c + gy * s;
        let dy = -gx * s + gy * c;
        let d2 = dx * dx + dy * dy;
        if d2.is_nan() || d2 <= 1e-9 {
            return 0.0;
        }
        let kappa = 2.0 * dy / d2;
        let delta = (self.params.path_gain * self.params.wheelbase_m * kappa).atan();
        within_limit_or_zero(delta, self.params.max_road_wheel_rad)
    }

    /// Advances the driver by `dt_s` \[s\]. A non-positive or non-finite step, or non-finite
    /// inputs, return the previous output unchanged.
    pub fn step(&mut self, dt_s: f64, i: &DriverInputs) -> SteeringOutput {
        if !usable_step(dt_s, i) {
            return self.last;
        }
        let p = self.params;
        let command = self.command_rad(i);
        self.delay.push(i.t_s, command);
        let delayed = self.delay.at(i.t_s - p.reaction_delay_s, 0.0);
        hand_output(&p, dt_s, delayed, &mut self.lagged_rad, &mut self.out_rad);
        self.last = SteeringOutput {
            steering_wheel_rad: self.out_rad * p.steering_ratio,
            road_wheel_rad: self.out_rad,
            command_rad: command,
            lateral_error_m: self.path.project(i.x_m, i.y_m).lateral_error_m,
        };
        self.last
    }
}

/// An open-loop first-axle steering program δ₁(t) \[rad\] (the robot inputs of the open-loop
/// maneuvers). Positive angles steer left.
#[derive(Clone, Debug, PartialEq)]
pub enum SteerProgram {
    /// δ₁ = 0 throughout.
    Zero,
    /// ISO 7401 step: 0 until `start_s`, a linear ramp of `ramp_s` to `angle_rad`, then held.
    Step {
        /// Final angle \[rad\].
        angle_rad: f64,
        /// Start of the ramp \[s\].
        start_s: f64,
        /// Ramp duration \[s\] (0: a true step).
        ramp_s: f64,
    },
    /// ISO 4138 slowly increasing steer: 0 until `start_s`, then `rate_rad_s`·(t − start),
    /// limited to |δ| ≤ `max_rad`.
    Ramp {
        /// Steer rate \[rad/s\] (its sign sets the direction).
        rate_rad_s: f64,
        /// Start \[s\].
        start_s: f64,
        /// Largest |δ₁| \[rad\].
        max_rad: f64,
    },
    /// FMVSS 126 sine with dwell: A·sin(2πf τ) for τ = t − start in \[0, 3/(4f)\], held at
    /// −A for the dwell, then the last quarter period back to 0; 0 otherwise. The first lobe
    /// has the sign of A.
    SineWithDwell {
        /// Amplitude A \[rad\].
        amplitude_rad: f64,
        /// Sine frequency f \[Hz\] (0.7 in FMVSS 126).
        frequency_hz: f64,
        /// Dwell \[s\] (0.5 in FMVSS 126).
        dwell_s: f64,
        /// Start \[s\].
        start_s: f64,
    },
    /// δ₁(t) from a table (linear interpolation, held beyond its ends).
    Table(TimeTable),
}

impl SteerProgram {
    /// δ₁ at time `t_s` \[rad\].
    pub fn at(&self, t_s: f64) -> f64 {
        match self {
            SteerProgram::Zero => 0.0,
            SteerProgram::Step {
                angle_rad,
                start_s,
                ramp_s,
            } => {
                if t_s < *start_s {
                    0.0
                } else if *ramp_s > 0.0 && t_s < start_s + ramp_s {
                    angle_rad * (t_s - start_s) / ramp_s
                } else {
                    *angle_rad
                }
            }
            SteerProgram::Ramp {
                rate_rad_s,
                start_s,
                max_rad,
            } => {
                if t_s < *start_s {
                    0.0
                } else {
                    (rate_rad_s * (t_s - start_s)).clamp(-max_rad.abs(), max_rad.abs())
                }
            }
            SteerProgram::SineWithDwell {
                amplitude_rad,
                frequency_hz,
                dwell_s,
                start_s,
            } => {
                let tau = t_s - start_s;
                let period = 1.0 / frequency_hz;
                let w = 2.0 * std::f64::consts::PI * frequency_hz;
                if tau < 0.0 || !(tau.is_finite() && period.is_finite()) {
                    0.0
                } else if tau < 0.75 * period {
                    amplitude_rad * (w * tau).sin()
                } else if tau < 0.75 * period + dwell_s {
                    -amplitude_rad
                } else if tau < period + dwell_s {
                    amplitude_rad * (w * (tau - dwell_s)).sin()
                } else {
                    0.0
                }
            }
            SteerProgram::Table(t) => t.at(t_s),
        }
    }

    /// Time \[s\] at which the input reaches 50 % of its step (ISO 7401's time origin); for a
    /// sine with dwell, the time the steering changes sign (FMVSS 126's reference for the
    /// yaw-rate peak). `None` for the other programs.
    pub fn reference_time_s(&self) -> Option<f64> {
        match self {
            SteerProgram::Step {
                start_s, ramp_s, ..
            } => Some(start_s + 0.5 * ramp_s),
            SteerProgram::SineWithDwell {
                frequency_hz,
                start_s,
                ..
            } => Some(start_s + 0.5 / frequency_hz),
            _ => None,
        }
    }

    /// Time \[s\] at which the steering input is complete: end of the ramp of a step, end of
    /// the last quarter period of a sine with dwell (FMVSS 126 "completion of steer"); `None`
    /// for the other programs.
    pub fn completion_time_s(&self) -> Option<f64> {
        match self {
            SteerProgram::Step {
                start_s, ramp_s, ..
            } => Some(start_s + ramp_s),
            SteerProgram::SineWithDwell {
                frequency_hz,
                dwell_s,
                start_s,
                ..
            } => Some(start_s + 1.0 / frequency_hz + dwell_s),
            _ => None,
        }
    }
}

/// FMVSS 126 amplitude: `scale` × the angle that produces 0.3 g in slowly increasing steer.
/// (The rule uses the steering-wheel angle and scales of 1.5 … 6.5, capped at 270°; the
/// same ratio applies at the road wheel through a constant steering ratio.)
pub fn sine_with_dwell_amplitude_rad(angle_at_0_3g_rad: f64, scale: f64) -> f64 {
    angle_at_0_3g_rad * scale
}

/// The first-axle angle \[rad\] that gives steady lateral acceleration `ay_mps2` \[m/s²\] at
/// speed `u_mps` \[m/s\] for a steady yaw-rate gain `yaw_gain_per_s` = r/δ₁ \[1/s\] (e.g. from
/// the linear model, SPEC §3 eq. (10)): a_y = u r ⇒ δ₁ = a_y / (u · r/δ₁).
pub fn angle_for_lateral_accel_rad(ay_mps2: f64, u_mps: f64, yaw_gain_per_s: f64) -> Option<f64> {
    let d = ay_mps2 / (u_mps * yaw_gain_per_s);
    (d.is_finite() && u_mps > 0.0).then_some(d)
}

/// Gains and limit of the longitudinal PI controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedParams {
    /// Proportional gain \[N per m/s\].
    pub kp_n_per_mps: f64,
    /// Integral gain \[N per m\] (per (m/s)·s).
    pub ki_n_per_m: f64,
    /// Largest |drive force| \[N\], drive and brake alike.
    pub max_force_n: f64,
}

impl SpeedParams {
    /// Gains for a vehicle of mass `mass_kg` \[kg\]: the PI loop around m·u' = F is then
    /// m s² + k_p s + k_i with ω_n = 0.5 rad/s and ζ = 1 (k_i = m ω_n², k_p = 2 ζ m ω_n):
    /// gentle enough not to pitch a heavy vehicle, quick enough to settle in ~10 s. The
    /// force limit is 0.3·m·g, less than the drive can do on dry road but about what a
    /// driver uses.
    pub fn for_mass(mass_kg: f64) -> Self {
        let m = if mass_kg.is_finite() && mass_kg > 0.0 {
            mass_kg
        } else {
            48_000.0
        };
        let wn = 0.5;
        Self {
            kp_n_per_mps: 2.0 * m * wn,
            ki_n_per_m: m * wn * wn,
            max_force_n: 0.3 * m * G,
        }
    }
}

impl Default for SpeedParams {
    /// [`SpeedParams::for_mass`] of the default 48 t vehicle.
    fn default() -> Self {
        Self::for_mass(48_000.0)
    }
}

/// When the pedal controller stops regulating and holds its pedal (the paper's procedure:
/// "accelerates to 80 km/h by pushing the accelerator pedal, then keeps the pedal
/// constant"). The first rule that fires wins; with none set the pedal never holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldRule {
    /// Hold once |u − target| ≤ this band \[m/s\] has lasted `settle_s`.
    pub band_mps: f64,
    /// How long the speed must stay in the band \[s\]; `None` disables this rule.
    pub settle_s: Option<f64>,
    /// Hold once the vehicle's x reaches this \[m\] (e.g. a little before the maneuver).
    pub at_x_m: Option<f64>,
    /// Hold from this time on \[s\].
    pub at_t_s: Option<f64>,
}

impl Default for HoldRule {
    /// Band 0.5 km/h held for 2 s: the speed has settled, not merely crossed the target.
    fn default() -> Self {
        Self {
            band_mps: 0.5 / 3.6,
            settle_s: Some(2.0),
            at_x_m: None,
            at_t_s: None,
        }
    }
}

/// What the longitudinal controller does.
#[derive(Clone, Debug, PartialEq)]
pub enum SpeedMode {
    /// PI to `target_mps` \[m/s\], then the pedal held constant by `hold`.
    PedalHold {
        /// Target speed \[m/s\].
        target_mps: f64,
        /// When to hold.
        hold: HoldRule,
    },
    /// PI tracking of a recorded speed trace u(t) \[m/s\] (the M-drive run following the
    /// E-drive's speed, Fig. 11a), with an optional feed-forward m·du/dt.
    Trace {
        /// Speed against time \[m/s\].
        speed: TimeTable,
        /// Mass for the feed-forward \[kg\]; `None`: no feed-forward.
        feedforward_mass_kg: Option<f64>,
    },
    /// The drive force taken from a table against time \[N\], no feedback.
    OpenLoop {
        /// Force against time \[N\].
        force: TimeTable,
    },
    /// Coasting: no drive demand at all and no PI; the vehicle rolls from its initial speed
    /// and slows by drag and rolling resistance (and any force its drive controller adds).
    Coast,
}

/// Longitudinal output of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpeedOutput {
    /// Total drive-force demand \[N\]: > 0 drives, < 0 brakes; within ±max_force_n.
    pub drive_force_n: f64,
    /// The speed aimed at \[m/s\] (NaN in open loop and when coasting).
    pub target_mps: f64,
    /// Whether the pedal is being held.
    pub held: bool,
}

/// The longitudinal driver: PI with anti-windup, pedal hold, trace following, open loop or
/// coasting.
#[derive(Clone, Debug)]
pub struct SpeedController {
    mode: SpeedMode,
    params: SpeedParams,
    integral_m: f64,
    in_band_s: f64,
    held_n: Option<f64>,
    last: SpeedOutput,
}

impl SpeedController {
    /// A controller; errors name a bad gain or limit.
    pub fn new(mode: SpeedMode, params: SpeedParams) -> Result<Self, DriverError> {
        check(
            "kp_n_per_mps",
            params.kp_n_per_mps,
            params.kp_n_per_mps >= 0.0,
            "must be >= 0",
        )?;
        check(
            "ki_n_per_m",
            params.ki_n_per_m,
            params.ki_n_per_m >= 0.0,
            "must be >= 0",
        )?;
        check(
            "max_force_n",
            params.max_force_n,
            params.max_force_n > 0.0,
            "must be > 0",
        )?;
        if let SpeedMode::PedalHold { target_mps, hold } = &mode {
            check(
                "target_mps",
                *target_mps,
                *target_mps >= 0.0,
                "must be >= 0",
            )?;
            check(
                "band_mps",
                hold.band_mps,
                hold.band_mps >= 0.0,
                "must be >= 0",
            )?;
        }
        Ok(Self {
            mode,
            params,
            integral_m: 0.0,
            in_band_s: 0.0,
            held_n: None,
            last: SpeedOutput::default(),
        })
    }

    /// The mode in use.
    pub fn mode(&self) -> &SpeedMode {
        &self.mode
    }

    /// Presets the integral so that at zero speed error the demand is `force_n` \[N\] (e.g. the
    /// estimated drag and rolling resistance at the initial speed), avoiding a start-up sag.
    pub fn preset_force(&mut self, force_n: f64) {
        if self.params.ki_n_per_m > 0.0 && force_n.is_finite() {
            let f = force_n.clamp(-self.params.max_force_n, self.params.max_force_n);
            self.integral_m = f / self.params.ki_n_per_m;
        }
    }

    /// Advances by `dt_s` \[s\] at time `t_s` \[s\] with the vehicle at world x `x_m` \[m\] moving
    /// at `u_mps` \[m/s\]. Bad (non-finite, non-positive dt) input returns the last output.
    pub fn step(&mut self, dt_s: f64, t_s: f64, x_m: f64, u_mps: f64) -> SpeedOutput {
        if !(dt_s > 0.0
            && dt_s.is_finite()
            && t_s.is_finite()
            && x_m.is_finite()
            && u_mps.is_finite())
        {
            return self.last;
        }
        let fmax = self.params.max_force_n;
        let out = match &self.mode {
            SpeedMode::OpenLoop { force } => SpeedOutput {
                drive_force_n: force.at(t_s).clamp(-fmax, fmax),
                target_mps: f64::NAN,
                held: false,
            },
            SpeedMode::Coast => SpeedOutput {
                drive_force_n: 0.0,
                target_mps: f64::NAN,
                held: false,
            },
            SpeedMode::PedalHold { target_mps, hold } => {
                let (target, hold) = (*target_mps, *hold);
                if let Some(f) = self.held_n {
                    SpeedOutput {
                        drive_force_n: f,
                        target_mps: target,
                        held: true,
                    }
                } else {
                    let e = target - u_mps;
                    let f = self.pi(dt_s, e, 0.0);
                    self.in_band_s = if e.abs() <= hold.band_mps {
                        self.in_band_s + dt_s
                    } else {
                        0.0
                    };
                    let settled = hold.settle_s.is_some_and(|s| self.in_band_s >= s);
                    let at_x = hold.at_x_m.is_some_and(|x| x_m >= x);
                    let at_t = hold.at_t_s.is_some_and(|t| t_s >= t);
                    if settled || at_x || at_t {
                        self.held_n = Some(f);
                    }
                    SpeedOutput {
                        drive_force_n: f,
                        target_mps: target,
                        held: self.held_n.is_some(),
                    }
                }
            }
            SpeedMode::Trace {
                speed,
                feedforward_mass_kg,
            } => {
                let target = speed.at(t_s);
                let ff = feedforward_mass_kg.map_or(0.0, |m| m * speed.slope(t_s));
                let f = self.pi(dt_s, target - u_mps, ff);
                SpeedOutput {
                    drive_force_n: f,
                    target_mps: target,
                    held: false,
                }
            }
        };
        self.last = out;
        out
    }

    /// PI with conditional integration (anti-windup): the integral only moves when the
    /// output is not saturated, or when moving it would pull the output off the limit.
    fn pi(&mut self, dt: f64, e: f64, ff: f64) -> f64 {
        let p = self.params;
        let fmax = p.max_force_n;
        let unclamped = p.kp_n_per_mps * e + p.ki_n_per_m * self.integral_m + ff;
        let saturated_high = unclamped > fmax && e > 0.0;
        let saturated_low = unclamped < -fmax && e < 0.0;
        if !(saturated_high || saturated_low) {
            self.integral_m += e * dt;
        }
        let f = p.kp_n_per_mps * e + p.ki_n_per_m * self.integral_m + ff;
        if f.is_finite() {
            f.clamp(-fmax, fmax)
        } else {
            0.0
        }
    }
}

/// How the steering is produced.
#[derive(Clone, Debug)]
pub enum Steering {
    /// The closed-loop single-point (pure-pursuit) preview driver.
    Preview(PreviewDriver),
    /// The closed-loop optimal (linear-quadratic) preview driver, [`crate::optimal`].
    OptimalPreview(Box<OptimalPreviewDriver>),
    /// An open-loop program of δ₁(t), passed through the steering ratio for the
    /// steering-wheel output; no delay, lag or limits (the maneuver defines exact inputs;
    /// the plant applies the vehicle's own steering limit). `path` is only used to report
    /// the lateral error.
    OpenLoop {
        /// δ₁(t).
        program: SteerProgram,
        /// Steering ratio \[–\] for the steering-wheel output.
        steering_ratio: f64,
        /// Reference for the lateral error (usually the straight start line).
        path: Path,
    },
}

/// Everything the driver outputs in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriverOutput {
    /// Steering-wheel angle \[rad\].
    pub steering_wheel_rad: f64,
    /// First-axle road-wheel angle δ₁ \[rad\] (the plant's steering input).
    pub road_wheel_rad: f64,
    /// Total drive-force demand \[N\]: > 0 drive, < 0 brake.
    pub drive_force_n: f64,
    /// Signed lateral distance from the reference path \[m\], positive left.
    pub lateral_error_m: f64,
    /// Target speed \[m/s\] (NaN in open loop).
    pub target_speed_mps: f64,
    /// Whether the pedal is held.
    pub pedal_held: bool,
}

/// The complete driver: steering and speed.
#[derive(Clone, Debug)]
pub struct Driver {
    /// Steering part.
    pub steering: Steering,
    /// Longitudinal part.
    pub speed: SpeedController,
}

impl Driver {
    /// Advances both parts by `dt_s` \[s\].
    pub fn step(&mut self, dt_s: f64, i: &DriverInputs) -> DriverOutput {
        let s = match &mut self.steering {
            Steering::Preview(d) => d.step(dt_s, i),
            Steering::OptimalPreview(d) => d.step(dt_s, i),
            Steering::OpenLoop {
                program,
                steering_ratio,
                path,
            } => {
                let d = program.at(i.t_s);
                let d = if d.is_finite() { d } else { 0.0 };
                SteeringOutput {
                    steering_wheel_rad: d * *steering_ratio,
                    road_wheel_rad: d,
                    command_rad: 0.0,
                    lateral_error_m: path.project(i.x_m, i.y_m).lateral_error_m,
                }
            }
        };
        let v = self.speed.step(dt_s, i.t_s, i.x_m, i.u_mps);
        DriverOutput {
            steering_wheel_rad: s.steering_wheel_rad,
            road_wheel_rad: s.road_wheel_rad,
            drive_force_n: v.drive_force_n,
            lateral_error_m: s.lateral_error_m,
            target_speed_mps: v.target_mps,
            pedal_held: v.held,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use multiaxle_world::path::Line;

    #[test]
    fn delay_line_delays_by_the_asked_time() {
        let mut d = DelayLine::new(20);
        for k in 0..100 {
            let t = k as f64 * 0.01;
            d.push(t, t);
            let got = d.at(t - 0.15, -1.0);
            if t >= 0.15 {
                assert!((got - (t - 0.15)).abs() < 1e-12);
            } else {
                assert_eq!(got, -1.0);
            }
        }
    }

    #[test]
    fn lag_and_rate_limit_shape_a_step() {
        let params = SteeringParams {
            reaction_delay_s: 0.0,
            ..SteeringParams::default()
        };
        // Path 1 m to the left: a constant left command.
        let path = Path::Line(Line {
            y0_m: 1.0,
            ..Line::X_AXIS
        });
        let mut d = PreviewDriver::new(params, path, 0.001).unwrap();
        let i = DriverInputs {
            u_mps: 10.0,
            ..DriverInputs::default()
        };
        let cmd = d.command_rad(&i);
        assert!(cmd > 0.0);
        let rate = params.max_steering_wheel_rate_rad_s / params.steering_ratio;
        let mut prev = 0.0;
        for k in 1..2000 {
            let out = d.step(
                0.001,
                &DriverInputs {
                    t_s: k as f64 * 0.001,
                    ..i
                },
            );
            assert!(out.road_wheel_rad - prev <= rate * 0.001 + 1e-15);
            assert!((out.steering_wheel_rad - 20.0 * out.road_wheel_rad).abs() < 1e-12);
            prev = out.road_wheel_rad;
        }
        // After 2 s = 20 lags the output has reached the command.
        assert!((prev - cmd).abs() < 1e-6 * cmd.abs().max(1.0));
    }

    #[test]
    fn sine_with_dwell_shape() {
        let p = SteerProgram::SineWithDwell {
            amplitude_rad: 0.1,
            frequency_hz: 0.7,
            dwell_s: 0.5,
            start_s: 1.0,
        };
        let q = 1.0 / 0.7 / 4.0;
        assert_eq!(p.at(0.5), 0.0);
        assert!((p.at(1.0 + q) - 0.1).abs() < 1e-12);
        assert!((p.at(1.0 + 3.0 * q + 0.25) + 0.1).abs() < 1e-12);
        assert!(p.at(1.0 + 4.0 * q + 0.5 - 1e-6).abs() < 1e-5);
        assert_eq!(p.at(5.0), 0.0);
        assert!((p.completion_time_s().unwrap() - (1.0 + 4.0 * q + 0.5)).abs() < 1e-12);
        // Continuous at the ends of the dwell.
        let t1 = 1.0 + 3.0 * q;
        assert!((p.at(t1 - 1e-9) - p.at(t1 + 1e-9)).abs() < 1e-6);
        assert!((p.at(t1 + 0.5 - 1e-9) - p.at(t1 + 0.5 + 1e-9)).abs() < 1e-6);
    }

    #[test]
    fn pedal_holds_after_settling_and_pi_reaches_target() {
        // A point mass with resistance: m u' = F − 8 kN.
        let m = 48_000.0;
        let mut c = SpeedController::new(
            SpeedMode::PedalHold {
                target_mps: 20.0,
                hold: HoldRule::default(),
            },
            SpeedParams::for_mass(m),
        )
        .unwrap();
        let (mut u, mut x, dt) = (15.0, 0.0, 0.01);
        let mut held_at = None;
        let mut u_at_hold = f64::NAN;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let out = c.step(dt, t, x, u);
            if out.held && held_at.is_none() {
                held_at = Some((t, out.drive_force_n));
                u_at_hold = u;
            }
            if let Some((_, f)) = held_at {
                assert_eq!(out.drive_force_n, f);
            }
            u += (out.drive_force_n - 8000.0) / m * dt;
            x += u * dt;
        }
        let (t, f) = held_at.expect("the pedal is held");
        assert!(t > 2.0 && t < 40.0, "{t}");
        assert!(
            (u_at_hold - 20.0).abs() <= HoldRule::default().band_mps + 1e-9,
            "{u_at_hold}"
        );
        // Held near the resistance force: the speed then drifts by less than 0.03 m/s².
        assert!((f - 8000.0).abs() / m < 0.03, "{f}");
    }

    #[test]
    fn trace_following_and_clamp() {
        let m = 48_000.0;
        let trace = TimeTable::new(&[(0.0, 10.0), (20.0, 20.0), (40.0, 20.0)]).unwrap();
        let mut c = SpeedController::new(
            SpeedMode::Trace {
                speed: trace.clone(),
                feedforward_mass_kg: Some(m),
            },
            SpeedParams::for_mass(m),
        )
        .unwrap();
        let (mut u, dt) = (10.0, 0.01);
        let mut worst: f64 = 0.0;
        for k in 0..4000 {
            let t = k as f64 * dt;
            let f = c.step(dt, t, 0.0, u).drive_force_n;
            assert!(f.abs() <= SpeedParams::for_mass(m).max_force_n);
            u += f / m * dt;
            worst = worst.max((u - trace.at(t + dt)).abs());
        }
        assert!(worst < 0.1, "{worst}");
        let mut o = SpeedController::new(
            SpeedMode::OpenLoop {
                force: TimeTable::constant(1e9),
            },
            SpeedParams::default(),
        )
        .unwrap();
        assert_eq!(
            o.step(0.01, 0.0, 0.0, 0.0).drive_force_n,
            SpeedParams::default().max_force_n
        );
    }

    #[test]
    fn coasting_demands_no_force_whatever_the_speed() {
        let mut c = SpeedController::new(SpeedMode::Coast, SpeedParams::default()).unwrap();
        // A preset (the runner presets drag and rolling resistance) and any speed error
        // change nothing: there is no PI.
        c.preset_force(8000.0);
        for (k, u) in [0.0, 5.0, 30.0, 60.0].into_iter().enumerate() {
            let out = c.step(0.01, k as f64 * 0.01, 0.0, u);
            assert_eq!(out.drive_force_n, 0.0);
            assert!(out.target_mps.is_nan() && !out.held);
        }
    }
}
