//! The model-based optimal preview steering driver (SPEC §7, turn 2): discrete-time
//! linear-quadratic (LQ) preview control whose gains come from the vehicle's own linear
//! N-axle model at the current speed, so that one set of human parameters (preview horizon,
//! reaction delay, neuromuscular lag, cost weight) serves a car and an 8-axle vehicle alike.
//!
//! **Sources.** The law is the optimal linear preview controller of Sharp, Casanova & Symonds
//! (2000, "A mathematical model for driver steering control, with design, tuning and
//! performance results", Vehicle System Dynamics 33(5)) and Sharp & Valtetsiotis (2001,
//! "Optimal preview car steering control", VSD 35 suppl.): the road ahead is a shift register
//! of sampled lateral offsets appended to the vehicle's discrete state, and the infinite-horizon
//! LQ regulator of the joint system is the driver. The decomposition of that regulator into a
//! small Riccati equation for the vehicle states and a series for the preview gains is
//! Tomizuka's (1975, "Optimal continuous finite preview problem", IEEE TAC 20(3); 1976,
//! "Optimum linear preview control with application to vehicle suspension", ASME J. Basic
//! Eng.). The reaction delay as a register of the driver's own past commands (an efference
//! copy: the driver knows what it has already sent) follows Cole, Pick & Odhams (2006,
//! "Predictive and linear quadratic methods for potential application to modelling driver
//! steering control", VSD 44(3)); the path is read in the frame of its own tangent at the
//! CG's foot point (see "Path frame").
//!
//! **Internal model** at forward speed u (continuous time, then discretised exactly with a
//! zero-order hold at the design sample Δt):
//!
//! ```text
//! [β, r]' = A(u) [β, r] + B(u) δ_a        (SPEC §3, LinearVehicle::state_space(u))
//! y'      = u (ψ + β)                      (lateral position of the whole-vehicle CG)
//! ψ'      = r
//! τ_a δ_a' = δ_n − δ_a                     (the vehicle's steering actuator; absent if τ_a = 0)
//! τ_n δ_n' = c(t − τ_d) − δ_n              (the driver's neuromuscular lag; absent if τ_n = 0)
//! ```
//!
//! with δ_a the delivered first-axle road-wheel angle and c the driver's central command.
//! The delay τ_d is n_d = round(τ_d / Δt) samples: a register [c_{k−1} … c_{k−n_d}].
//! The road is the register w = [y_r,0 … y_r,N] of path offsets at distances u·j·Δt ahead
//! (N = round(T_p / Δt), T_p the preview horizon); it shifts by one each sample, and the
//! road beyond the horizon is taken to continue at the last offset seen (y_r,N held). Sharp
//! and Tomizuka let the unseen road be zero (the register's last entry is fed by an unknown
//! zero-mean input); in a frame attached to the vehicle or to the path's tangent, zero means
//! "the road continues straight along this frame's x axis", a bias toward going straight that
//! a short horizon turns into a large path error (in development, with a zero tail and
//! T_p = 1.4 s, the 8-axle vehicle missed the μ 0.8 lane change by 1.5 m; with the held tail
//! by 0.25 m). Holding the last offset removes that bias: the law is then
//! exactly translation invariant (moving vehicle and road sideways together changes
//! nothing: the gain on y equals minus the sum of the preview gains) and the horizon only
//! sets how much of the road's shape the driver uses.
//!
//! **Cost** (per sample): J = Σ (y − y_r,0)² + ρ a_c², where a_c = u·(r/δ)_ss·c is the
//! steady lateral acceleration the command would produce on the linear model ((r/δ)_ss
//! from SPEC §3 eq. (10); the kinematic u²/L_1k where that gain is not finite and positive,
//! i.e. above an oversteering vehicle's critical speed). Weighting the command through the
//! vehicle's own gain, rather than as a raw angle, is what lets one ρ describe the same
//! driver in a car (small angles) and an 8-axle vehicle (large angles): the driver trades
//! metres of path error against m/s² of lateral acceleration asked for.
//!
//! A third term, ρ_h (i δ_n')², weights the hand's steering-wheel rate (i the steering ratio,
//! δ_n' = (c(t − τ_d) − δ_n)/τ_n the rate of the neuromuscular state, which is the hand): a
//! human turns the wheel at a bounded rate (the rate limit of the output chain), and a law
//! that does not know it asks for more than the hand can give, falls behind and, in a quick
//! lane change at low speed, rocks itself into a growing oscillation (the 8-axle vehicle on
//! the ISO 3888 course at 40 km/h did). The delayed command is the oldest entry of the delay
//! register, a state, so the term is a state weight; without a delay it is c itself and the
//! term brings a cross term x'N c, removed by the usual substitution c = v − N'x/R.
//!
//! **Solution** (Tomizuka's decomposition). With the vehicle-side discrete model (Φ, Γ) of
//! the states x = [β, r, y, ψ, (δ_a), (δ_n), c_{k−1} … c_{k−n_d}], C picking y, q = 1,
//! R = ρ (u (r/δ)_ss)² and the hand-rate weight folded into Q (and N, R without a delay;
//! then Φ below stands for Φ − Γ N'/R, Q for Q − N N'/R, and K_x gains N'/R):
//!
//! ```text
//! P  = DARE(Φ, Γ, Q, R)              g = (R + ΓᵀPΓ)⁻¹
//! K_x = g ΓᵀPΦ                        Φ_c = Φ − Γ K_x
//! K_w,0 = 0,   K_w,j = −g q Γᵀ (Φ_cᵀ)^{j−1} Cᵀ   (j = 1 … N−1)
//! K_w,N = −g q Γᵀ (I − Φ_cᵀ)⁻¹ (Φ_cᵀ)^{N−1} Cᵀ   (the held tail: the sum of the rest)
//! c_k = −K_x x_k − Σ_j K_w,j y_r,j
//! ```
//!
//! The preview gains are the impulse response of the closed-loop vehicle read backwards;
//! they decay with j, and a horizon long enough for them to reach ~0 is "full" preview.
//! The road's shift register with the held tail is D (D_{j,j+1} = 1, D_{N,N} = 1); the
//! cross term P₁₂ of the joint Riccati solution solves P₁₂ = Φ_cᵀ P₁₂ D − q CᵀE (E picking
//! y_r,0) column by column, which gives the series above.
//!
//! **Path frame.** At each sample the state and the road are expressed in the frame of the
//! path's tangent at the foot point F of the CG (origin F, x along the path): y is the CG's
//! lateral error, ψ the heading error wrapped to (−π, π], and the preview offsets are the
//! path's lateral offsets from that tangent at stations s_F + u·j·Δt ahead. For small errors
//! this is nearly the same linear problem as in the vehicle's own frame (Cole, Pick & Odhams
//! 2006; only the held tail differs), but it stays meaningful when the vehicle has turned far
//! off the path's direction: a
//! vehicle-frame preview taken along a heading past the perpendicular reads nearly the same
//! offset everywhere, and a launch 30 m beside a line looped around before settling. The
//! measured β (from the lateral velocity) and r enter; the neuromuscular state is the
//! driver's own output and the actuator state its internal copy of the vehicle's actuator
//! lag.
//!
//! **Speed schedule.** Gains are designed on a grid of 0.5 m/s from [`OptimalPreviewParams::
//! min_speed_mps`] (below it the gains of that speed are held and the preview distances are
//! those of that speed, so a launch from standstill stays finite) and interpolated linearly;
//! each grid speed is designed when first needed and kept (deterministic: the result does
//! not depend on the order in which speeds are visited). Runs of one vehicle can share
//! their designs through a [`DesignCache`] ([`OptimalPreviewDriver::sharing_designs`]),
//! which gives the bits of a fresh design.
//!
//! **Cost of a design.** The doubling Riccati iteration and the preview series run on the
//! structure of the model: the delay register is a shift register, so the iterates are
//! block-sparse and the products skip their exact-zero blocks (see `linalg`), with the
//! operations, and so the bits, of the dense products for every entry that is computed.
//!
//! **Output chain** (as for the pure-pursuit law): the command (never more than the angle
//! limit) passes the reaction delay, the neuromuscular lag, the angle limit and the
//! steering-wheel rate limit; the steering ratio gives the steering-wheel angle.
//!
//! **Limitations.** The design is linear: it knows neither the tire limit nor the hard
//! steering-wheel rate limit (only its hand-rate cost, which keeps the law from asking for
//! rates the hand cannot give: without it the 8-axle vehicle on the ISO 3888-1 course at
//! 40 km/h rocked into a growing oscillation, 5.6 m off the path; with it, 0.14 m). By default
//! its model is the uncontrolled vehicle; [`InternalModel::Controlled`] uses the yaw
//! controller's reference model instead, which assumes the controller's whole feed-forward is
//! delivered — not realisable where the motors saturate (the default vehicle at 80 km/h:
//! the driver then steers up to the angle limit and the E-drive spins). The path frame and
//! the vehicle frame give the same law only for small heading errors: the held tail is
//! frame-dependent, by 0.1–10 % of the heading gain.

use crate::cache::DesignCache;
use crate::driver::{
    check, hand_output, usable_step, within_limit_or_zero, DriverError, DriverInputs,
    SteeringOutput, SteeringParams,
};
use crate::linalg::{dare_single_input, Mat, SparseRows};
use multiaxle_core::LinearVehicle;
use multiaxle_world::path::{Path, PathSampler};
use std::sync::Arc;

/// Spacing of the speed grid the gains are designed on \[m/s\].
pub const SPEED_GRID_MPS: f64 = 0.5;
/// Highest design speed \[m/s\] (250 km/h rounded up); faster, the gains of this speed hold.
pub const MAX_DESIGN_SPEED_MPS: f64 = 70.0;

/// Parameters of the optimal preview law (the shared delay, lag, limits and ratio are in
/// [`SteeringParams`]).
///
/// Defaults (with τ_d = 0.15 s and τ_n = 0.1 s from [`SteeringParams`]: the reaction delay
/// and neuromuscular lag of an attentive driver, cf. McRuer's crossover-model effective
/// delays of 0.1–0.2 s and the ~0.1 s arm–steering lag of Pick & Cole 2008, "A
/// mathematical model of driver steering control including neuromuscular dynamics", ASME J.
/// Dyn. Sys. Meas. Control 130), chosen once against the sanity criteria of the issue (path error, steering limit
/// and lateral-acceleration overshoot on the μ 0.8 double lane change with the uncontrolled
/// vehicles) and not against any E-drive/M-drive comparison:
/// - `preview_time_s` 2.0 s: Sharp, Casanova & Symonds (2000) and Sharp & Valtetsiotis (2001)
///   find the optimal preview gains of a car fall to near zero within 1–2 s of preview at
///   normal speeds, i.e. a longer horizon adds nothing; 2 s also covers the slower yaw
///   response of a long vehicle (Cole et al. 2006 use horizons of that order);
/// - `sample_time_s` 0.01 s: the runner's driver sample; fine enough that the sampled law is
///   effectively continuous (the weights are per sample, only their ratio matters);
/// - `accel_weight_s4_per_m2` ρ = 0.0025 s⁴/m² = (0.1 m / 2 m/s²)², Bryson's rule: the
///   driver counts a 0.1 m path error (a small fraction of the ~1 m of spare lane width in
///   a lane change) as bad as asking for 2 m/s² (about 0.2 g, the lateral acceleration that
///   ordinary drivers keep to in curves, e.g. Reymond et al. 2001, "Role of lateral
///   acceleration in curve driving", Human Factors 43(3)); chosen on the μ 0.8 lane change
///   from 0.001 … 0.03 (all of which pass its criteria) as the value with this reading;
/// - `min_speed_mps` 2 m/s: walking pace, below which the linear model's 1/u terms
///   dominate and steering does little;
/// - `hand_rate_weight_s2` ρ_h = 3.6e-4 s² = (0.1 m / 5.24 rad/s)², Bryson's rule again: a
///   0.1 m path error counts as much as turning the steering wheel at 300 °/s, half the
///   600 °/s rate limit of the output chain (a brisk hand-over-hand rate); chosen on the
///   uncontrolled vehicles (the ISO 3888 course and the μ 0.8 lane change), 1e-4 … 1e-3 all
///   completing both;
/// - `internal_model` [`InternalModel::Vehicle`]: the vehicle's own linear model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimalPreviewParams {
    /// Preview horizon T_p \[s\].
    pub preview_time_s: f64,
    /// Design sample Δt \[s\]; the driver decides once per sample.
    pub sample_time_s: f64,
    /// Weight ρ \[s⁴/m²\] on the squared steady lateral acceleration the command asks for,
    /// relative to a unit weight on the squared lateral path error \[m²\]: ρ = (e / a)²
    /// makes an error of e metres cost as much as asking for a m/s².
    pub accel_weight_s4_per_m2: f64,
    /// Speed below which the gains of this speed are held \[m/s\].
    pub min_speed_mps: f64,
    /// Weight ρ_h \[s²\] on the squared steering-wheel rate of the hand, relative to a unit
    /// weight on the squared path error \[m²\]: ρ_h = (e / ω)² makes e metres cost as much as
    /// turning the wheel at ω rad/s. 0 switches the term off (it needs τ_n > 0).
    pub hand_rate_weight_s2: f64,
    /// Which vehicle the internal model describes.
    pub internal_model: InternalModel,
}

impl Default for OptimalPreviewParams {
    fn default() -> Self {
        Self {
            preview_time_s: 2.0,
            sample_time_s: 0.01,
            accel_weight_s4_per_m2: 0.0025,
            min_speed_mps: 2.0,
            hand_rate_weight_s2: 3.6e-4,
            internal_model: InternalModel::Vehicle,
        }
    }
}

impl OptimalPreviewParams {
    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<(), DriverError> {
        check(
            "sample_time_s",
            self.sample_time_s,
            (0.001..=0.1).contains(&self.sample_time_s),
            "must be in [0.001, 0.1] s",
        )?;
        check(
            "preview_time_s",
            self.preview_time_s,
            self.preview_time_s >= self.sample_time_s && self.preview_time_s <= 10.0,
            "must be in [sample_time_s, 10] s",
        )?;
        check(
            "preview_time_s",
            self.preview_time_s,
            self.preview_time_s / self.sample_time_s <= 2000.0,
            "is more than 2000 design samples: lengthen sample_time_s",
        )?;
        check(
            "accel_weight_s4_per_m2",
            self.accel_weight_s4_per_m2,
            self.accel_weight_s4_per_m2 > 0.0,
            "must be > 0",
        )?;
        check(
            "min_speed_mps",
            self.min_speed_mps,
            (0.1..=MAX_DESIGN_SPEED_MPS).contains(&self.min_speed_mps),
            "must be in [0.1, 70] m/s",
        )?;
        check(
            "hand_rate_weight_s2",
            self.hand_rate_weight_s2,
            self.hand_rate_weight_s2 >= 0.0,
            "must be ≥ 0",
        )?;
        Ok(())
    }

    /// Number of preview samples N = round(T_p / Δt).
    pub fn preview_samples(&self) -> usize {
        (self.preview_time_s / self.sample_time_s).round().max(1.0) as usize
    }
}

/// What the driver's internal model knows of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignVehicle {
    /// The linear 2-DOF N-axle model (SPEC §3).
    pub linear: LinearVehicle,
    /// Time constant of the vehicle's steering actuator τ_a \[s\], 0 for none.
    pub actuator_lag_s: f64,
    /// A yaw-moment feed-forward M_z = G(u)·δ₁ the vehicle's own controller adds, if the
    /// driver's model includes it ([`InternalModel::Controlled`]): the model's steering input
    /// matrix becomes [b1, b2 + h2·G(u)], i.e. the controller's reference model (eq. (16)).
    pub yaw_feedforward: Option<YawFeedForward>,
}

/// Which vehicle the optimal preview driver's internal model describes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InternalModel {
    /// The vehicle's own linear model without any yaw-moment control (the default; for an
    /// uncontrolled vehicle it is the vehicle as it is).
    #[default]
    Vehicle,
    /// The vehicle as its direct-yaw-moment controller means to make it: the linear model
    /// with the controller's feed-forward yaw moment, i.e. the controller's reference model
    /// (eq. (16)). A driver who has learned the controlled vehicle; with no controller (the
    /// M-drive) it is the same as `Vehicle`.
    Controlled,
}

/// Largest number of speeds in a [`YawFeedForward`] table.
pub const MAX_FEEDFORWARD_POINTS: usize = 64;

/// A yaw-moment feed-forward gain G(u) \[N·m/rad\] tabulated against speed \[m/s\] on an even
/// grid from 0, linearly interpolated and held beyond the last speed. Fixed size, so the
/// driver's context stays a plain `Copy` value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawFeedForward {
    max_speed_mps: f64,
    len: usize,
    gains: [f64; MAX_FEEDFORWARD_POINTS],
}

impl YawFeedForward {
    /// Samples `gain(u)` at `points` (2..=[`MAX_FEEDFORWARD_POINTS`]) even speeds from 0 to
    /// `max_speed_mps` \[m/s\]; `None` for a bad size or range or a non-finite gain.
    pub fn sample(max_speed_mps: f64, points: usize, gain: impl Fn(f64) -> f64) -> Option<Self> {
        let ok = max_speed_mps.is_finite() && max_speed_mps > 0.0;
        if !(ok && (2..=MAX_FEEDFORWARD_POINTS).contains(&points)) {
            return None;
        }
        let mut gains = [0.0; MAX_FEEDFORWARD_POINTS];
        for (i, g) in gains.iter_mut().take(points).enumerate() {
            *g = gain(max_speed_mps * i as f64 / (points - 1) as f64);
            if !g.is_finite() {
                return None;
            }
        }
        Some(Self {
            max_speed_mps,
            len: points,
            gains,
        })
    }

    /// Calls `bit` with the exact bits of every field, in a fixed order: the number of
    /// speeds, the highest speed, then the gains. Two tables give the same sequence exactly
    /// when every field is bit-equal, and the count comes first, so no table's sequence is a
    /// prefix of another's.
    ///
    /// A cached design's key is built from this (`DesignKey`): the fields are private, and
    /// reading them through accessors would let a field added later stay out of the key
    /// unnoticed (one vehicle's gains handed to another). The whole-struct destructuring
    /// below fails to compile until a new field is listed. The gains past `len` are not
    /// listed: only [`Self::sample`] writes them (always 0) and nothing reads them.
    pub(crate) fn for_each_bits(&self, mut bit: impl FnMut(u64)) {
        let Self {
            max_speed_mps,
            len,
            gains,
        } = self;
        bit(*len as u64);
        bit(max_speed_mps.to_bits());
        for g in &gains[..*len] {
            bit(g.to_bits());
        }
    }

    /// G(u) \[N·m/rad\] at speed `u_mps` \[m/s\] (|u| used; held beyond the table).
    pub fn at(&self, u_mps: f64) -> f64 {
        let step = self.max_speed_mps / (self.len - 1) as f64;
        let s = (u_mps.abs() / step).min((self.len - 1) as f64);
        if !s.is_finite() {
            return self.gains[self.len - 1];
        }
        let i = (s.floor() as usize).min(self.len - 2);
        let w = s - i as f64;
        self.gains[i] + w * (self.gains[i + 1] - self.gains[i])
    }
}

/// The gains of the law at one speed: c = −Σ `state`ᵢ xᵢ − Σ `preview`ⱼ y_r,j.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewGains {
    /// Design speed \[m/s\].
    pub speed_mps: f64,
    /// Gains on x = [β (rad), r (rad/s), y (m), ψ (rad), δ_a (rad, if τ_a > 0), δ_n (rad, if
    /// τ_n > 0), c_{k−1} … c_{k−n_d} (rad)] in \[rad per unit of the state\].
    pub state: Vec<f64>,
    /// Gains on the preview offsets y_r,0 … y_r,N \[rad/m\] (y_r,0 at the CG; its gain is 0).
    pub preview: Vec<f64>,
    /// The preview gains gathered onto the knots j = 0, S, 2S, …, N (S =
    /// [`PREVIEW_KNOT_STRIDE`]) for offsets interpolated linearly between knots \[rad/m\]:
    /// Σ_j K_j y_r,j with y_r,j read off the knots equals Σ_m K̂_m y_r(j_m) exactly.
    pub knots: Vec<f64>,
}

/// Spacing of the preview knots in design samples: the road is read at every S-th preview
/// point and interpolated linearly between (the offsets of a road are smooth on that scale:
/// 0.05 s is 1.1 m at 80 km/h, where the interpolation error of a lane change's offsets is
/// about (1/8) κ h² ≈ 2 mm), which cuts the path evaluations per decision by S.
pub const PREVIEW_KNOT_STRIDE: usize = 5;

/// Knot positions 0, S, 2S, … and N (the last, which also carries the held tail).
fn knot_positions(n: usize) -> Vec<usize> {
    let mut k: Vec<usize> = (0..n).step_by(PREVIEW_KNOT_STRIDE).collect();
    k.push(n);
    k
}

/// The hat-function gathering of `preview` onto [`knot_positions`].
fn gather_on_knots(preview: &[f64]) -> Vec<f64> {
    let n = preview.len() - 1;
    let pos = knot_positions(n);
    let mut out = vec![0.0; pos.len()];
    for m in 0..pos.len() - 1 {
        let (a, b) = (pos[m], pos[m + 1]);
        for (j, g) in preview.iter().enumerate().take(b).skip(a) {
            let t = (j - a) as f64 / (b - a) as f64;
            out[m] += g * (1.0 - t);
            out[m + 1] += g * t;
        }
    }
    out[pos.len() - 1] += preview[n];
    out
}

/// Where the optional states sit in x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Layout {
    actuator: Option<usize>,
    neuromuscular: Option<usize>,
    /// Index of c_{k−1}; the register runs to `register + delay − 1`.
    register: usize,
    delay: usize,
    len: usize,
}

impl Layout {
    fn new(actuator_lag_s: f64, neuromuscular_lag_s: f64, delay: usize) -> Self {
        let mut n = 4;
        let mut next = |present: bool| {
            present.then(|| {
                n += 1;
                n - 1
            })
        };
        let actuator = next(actuator_lag_s > 0.0);
        let neuromuscular = next(neuromuscular_lag_s > 0.0);
        Self {
            actuator,
            neuromuscular,
            register: n,
            delay,
            len: n + delay,
        }
    }
}

/// The steady lateral acceleration per unit first-axle angle at speed u \[m/s² per rad\]:
/// u·(r/δ)_ss from the linear model, or the kinematic u²/L_1k where the former is not finite
/// and positive (above an oversteering vehicle's critical speed).
fn accel_gain(v: &DesignVehicle, u: f64) -> f64 {
    let lin = &v.linear;
    let kin = u * u / lin.wheelbase_to_reference_m().abs();
    let g = v.yaw_feedforward.map_or(0.0, |f| f.at(u));
    lin.state_space(u)
        .map(|ss| u * ss.yaw_gain(g))
        .filter(|g| g.is_finite() && *g > 0.0)
        .unwrap_or(kin)
}

/// The continuous vehicle + actuator + neuromuscular model at speed u: (A, B) on the
/// states [β, r, y, ψ, (δ_a), (δ_n)] with the delayed command as input.
fn continuous_model(v: &DesignVehicle, tau_n: f64, u: f64, l: &Layout) -> Option<(Mat, Mat)> {
    let ss = v.linear.state_space(u)?;
    let n = l.register;
    let (mut a, mut b) = (Mat::zeros(n, n), Mat::zeros(n, 1));
    a[(0, 0)] = ss.a[0][0];
    a[(0, 1)] = ss.a[0][1];
    a[(1, 0)] = ss.a[1][0];
    a[(1, 1)] = ss.a[1][1];
    a[(2, 0)] = u;
    a[(2, 3)] = u;
    a[(3, 1)] = 1.0;
    // The chain command → (δ_n) → (δ_a) → road wheel; a missing lag passes its input on.
    // `None` stands for the delayed command itself (the input column B).
    let mut add = |row: usize, source: Option<usize>, coef: f64| match source {
        Some(col) => a[(row, col)] += coef,
        None => b[(row, 0)] += coef,
    };
    let mut out = None;
    if let Some(inn) = l.neuromuscular {
        add(inn, inn.into(), -1.0 / tau_n);
        add(inn, out, 1.0 / tau_n);
        out = Some(inn);
    }
    if let Some(ia) = l.actuator {
        add(ia, ia.into(), -1.0 / v.actuator_lag_s);
        add(ia, out, 1.0 / v.actuator_lag_s);
        out = Some(ia);
    }
    let g = v.yaw_feedforward.map_or(0.0, |f| f.at(u));
    add(0, out, ss.b[0]);
    add(1, out, ss.b[1] + ss.h2 * g);
    Some((a, b))
}

/// The discrete model (Φ, Γ) on the full vehicle-side state x (module docs) at speed u:
/// exact zero-order hold, exp([[A, B], [0, 0]] Δt) = [[Φ_c, Γ_c], [0, 1]], then the delay
/// register.
fn discrete_model(
    v: &DesignVehicle,
    tau_n: f64,
    dt: f64,
    u: f64,
    l: &Layout,
) -> Option<(Mat, Mat)> {
    let (a, b) = continuous_model(v, tau_n, u, l)?;
    let nc = l.register;
    let mut m = Mat::zeros(nc + 1, nc + 1);
    for i in 0..nc {
        for j in 0..nc {
            m[(i, j)] = a[(i, j)] * dt;
        }
        m[(i, nc)] = b[(i, 0)] * dt;
    }
    let e = m.expm();
    let (mut phi, mut gamma) = (Mat::zeros(l.len, l.len), Mat::zeros(l.len, 1));
    for i in 0..nc {
        for j in 0..nc {
            phi[(i, j)] = e[(i, j)];
        }
    }
    if l.delay == 0 {
        for i in 0..nc {
            gamma[(i, 0)] = e[(i, nc)];
        }
    } else {
        let oldest = l.register + l.delay - 1;
        for i in 0..nc {
            phi[(i, oldest)] = e[(i, nc)];
        }
        gamma[(l.register, 0)] = 1.0;
        for k in 1..l.delay {
            phi[(l.register + k, l.register + k - 1)] = 1.0;
        }
    }
    (phi.is_finite() && gamma.is_finite()).then_some((phi, gamma))
}

/// Delay in design samples, n_d = round(τ_d / Δt).
fn delay_samples(p: &SteeringParams, o: &OptimalPreviewParams) -> usize {
    (p.reaction_delay_s / o.sample_time_s).round() as usize
}

/// The per-sample cost on the vehicle-side state x and the command c, x'Q x + 2 x'N c + R c²
/// (the road's part, −2 q y y_r,0 + q y_r,0², is handled by the preview series).
struct VehicleCost {
    q: Mat,
    n: Mat,
    r: f64,
}

/// The path-error, lateral-acceleration and hand-rate terms (module docs, "Cost").
fn vehicle_cost(
    v: &DesignVehicle,
    p: &SteeringParams,
    o: &OptimalPreviewParams,
    u: f64,
    l: &Layout,
) -> VehicleCost {
    let mut q = Mat::zeros(l.len, l.len);
    q[(2, 2)] = 1.0;
    let mut n = Mat::zeros(l.len, 1);
    let g_a = accel_gain(v, u);
    let mut r = o.accel_weight_s4_per_m2 * g_a * g_a;
    // Hand rate at the steering wheel, i·δ_n' = i (c_applied − δ_n) / τ_n, with c_applied
    // the oldest command of the delay register (a state), or c itself without a delay.
    if let (Some(inn), true) = (l.neuromuscular, o.hand_rate_weight_s2 > 0.0) {
        let w = o.hand_rate_weight_s2 * (p.steering_ratio / p.neuromuscular_lag_s).powi(2);
        let mut h = Mat::zeros(l.len, 1);
        h[(inn, 0)] = -1.0;
        if l.delay > 0 {
            h[(l.register + l.delay - 1, 0)] = 1.0;
        } else {
            n = h.scale(w);
            r += w;
        }
        q = q.add(&h.mul(&h.transpose()).scale(w));
    }
    VehicleCost { q, n, r }
}

/// Designs the gains at speed `u_mps` \[m/s\] (module docs, "Solution").
pub fn design_gains(
    v: &DesignVehicle,
    p: &SteeringParams,
    o: &OptimalPreviewParams,
    u_mps: f64,
) -> Result<PreviewGains, DriverError> {
    let fail = |reason| DriverError::BadParameter {
        name: "optimal preview design speed",
        value: u_mps,
        reason,
    };
    let l = Layout::new(v.actuator_lag_s, p.neuromuscular_lag_s, delay_samples(p, o));
    let (phi, gamma) = discrete_model(v, p.neuromuscular_lag_s, o.sample_time_s, u_mps, &l)
        .ok_or_else(|| fail("the linear model has no finite discrete form at this speed"))?;
    let c = vehicle_cost(v, p, o, u_mps, &l);
    // The cross term x'N c is removed by c = v − N'x / R (the standard transformation):
    // Φ̃ = Φ − Γ N'/R, Q̃ = Q − N N'/R, and the law for v has the same closed loop.
    let phi_t = phi.sub(&gamma.mul(&c.n.transpose()).scale(1.0 / c.r));
    let q_t =
        c.q.sub(&c.n.mul(&c.n.transpose()).scale(1.0 / c.r))
            .symmetrised();
    let r = c.r;
    let pm = dare_single_input(&phi_t, &gamma, &q_t, r)
        .ok_or_else(|| fail("the Riccati equation of the driver's model did not converge"))?;
    let gt = gamma.transpose();
    let g = 1.0 / (r + gt.mul(&pm).mul(&gamma)[(0, 0)]);
    let kv = gt.mul(&pm).mul(&phi_t).scale(g);
    let phi_c = phi_t.sub(&gamma.mul(&kv));
    let kx = kv.add(&c.n.transpose().scale(1.0 / r));
    let phi_ct = phi_c.transpose();
    let n = o.preview_samples();
    let mut preview = vec![0.0; n + 1];
    // s_j = (Φ_cᵀ)^{j−1} Cᵀ, C picking y (q = 1); the last offset also stands for the
    // whole unseen road beyond it, Σ_{j ≥ N} (Φ_cᵀ)^{j−1} Cᵀ = (I − Φ_cᵀ)⁻¹ s_N.
    // The N − 1 products by Φ_cᵀ (mostly zeros: the shift register) use its non-zero
    // entries only, with the operations, and so the bits, of the dense product.
    let (phi_ct_nz, gt_nz) = (SparseRows::of(&phi_ct), SparseRows::of(&gt));
    let mut s = Mat::zeros(l.len, 1);
    s[(2, 0)] = 1.0;
    let mut next = vec![0.0; l.len];
    let mut dot = [0.0];
    for gain in preview.iter_mut().take(n).skip(1) {
        gt_nz.mul_vec(&s.data, &mut dot);
        *gain = -g * dot[0];
        phi_ct_nz.mul_vec(&s.data, &mut next);
        core::mem::swap(&mut s.data, &mut next);
    }
    let tail = Mat::identity(l.len)
        .sub(&phi_ct)
        .inverse()
        .ok_or_else(|| fail("the driver's closed loop has a mode at 1 (not stabilised)"))?;
    preview[n] = -g * gt.mul(&tail.mul(&s))[(0, 0)];
    let state = kx.data;
    if !(state.iter().chain(&preview).all(|x| x.is_finite())) {
        return Err(fail("the gains are not finite"));
    }
    let knots = gather_on_knots(&preview);
    Ok(PreviewGains {
        speed_mps: u_mps,
        state,
        preview,
        knots,
    })
}

/// The optimal preview path-following driver (module docs).
#[derive(Clone, Debug)]
pub struct OptimalPreviewDriver {
    params: SteeringParams,
    optimal: OptimalPreviewParams,
    vehicle: DesignVehicle,
    /// The reference path, with its points' constants worked out once.
    path: PathSampler,
    layout: Layout,
    /// Gains per grid speed k·[`SPEED_GRID_MPS`], designed on first use.
    gains: Vec<Option<Arc<PreviewGains>>>,
    /// Where designs come from and go to when shared with other runs
    /// ([`OptimalPreviewDriver::sharing_designs`]); `None`: designed here.
    cache: Option<Arc<DesignCache>>,
    /// Past commands, newest first: c_{k−1} … c_{k−n_d}.
    register: Vec<f64>,
    /// Measured state at the current sample (scratch, no allocation per step).
    x: Vec<f64>,
    /// Preview offsets at the current sample (scratch).
    w: Vec<f64>,
    /// The delayed command entering the neuromuscular lag, held between samples \[rad\].
    applied_rad: f64,
    /// The driver's internal copy of the actuator's output δ_a \[rad\].
    actuator_rad: f64,
    lagged_rad: f64,
    out_rad: f64,
    samples: u64,
    first_sample_t: Option<f64>,
    command_rad: f64,
    last: SteeringOutput,
}

impl OptimalPreviewDriver {
    /// A driver following `path` with the internal model `vehicle`. The reaction delay, lag,
    /// limits and ratio come from `params` (its pure-pursuit fields are unused). Errors name a
    /// bad parameter, or report that the law cannot be designed for this vehicle at the
    /// lowest speed.
    pub fn new(
        params: SteeringParams,
        optimal: OptimalPreviewParams,
        vehicle: DesignVehicle,
        path: Path,
    ) -> Result<Self, DriverError> {
        Self::sharing_designs(params, optimal, vehicle, path, None)
    }

    /// [`OptimalPreviewDriver::new`] with the gain designs, the set-up design at the lowest
    /// speed included, taken from `designs` where another run has made them, and kept there
    /// otherwise (`None`: designed here). The gains are bit for bit those of a fresh design
    /// (see [`DesignCache`]) and a vehicle the law cannot handle fails here with the same
    /// error (failed designs are not kept), so neither the run nor its errors change.
    pub fn sharing_designs(
        params: SteeringParams,
        optimal: OptimalPreviewParams,
        vehicle: DesignVehicle,
        path: Path,
        designs: Option<Arc<DesignCache>>,
    ) -> Result<Self, DriverError> {
        params.validate()?;
        optimal.validate()?;
        check(
            "actuator_lag_s",
            vehicle.actuator_lag_s,
            (0.0..=2.0).contains(&vehicle.actuator_lag_s),
            "must be in [0, 2] s",
        )?;
        let layout = Layout::new(
            vehicle.actuator_lag_s,
            params.neuromuscular_lag_s,
            delay_samples(&params, &optimal),
        );
        let nodes = (MAX_DESIGN_SPEED_MPS / SPEED_GRID_MPS).round() as usize + 1;
        let mut d = Self {
            params,
            optimal,
            vehicle,
            path: path.sampler(),
            layout,
            gains: vec![None; nodes],
            cache: designs,
            register: vec![0.0; layout.delay],
            x: vec![0.0; layout.len],
            w: vec![0.0; knot_positions(optimal.preview_samples()).len()],
            applied_rad: 0.0,
            actuator_rad: 0.0,
            lagged_rad: 0.0,
            out_rad: 0.0,
            samples: 0,
            first_sample_t: None,
            command_rad: 0.0,
            last: SteeringOutput::default(),
        };
        // Design the lowest speed now: a vehicle the law cannot handle fails here, not
        // silently mid-run.
        let k0 = (optimal.min_speed_mps / SPEED_GRID_MPS).floor() as usize;
        d.node(k0)?;
        Ok(d)
    }

    /// The shared steering parameters in use.
    pub fn params(&self) -> &SteeringParams {
        &self.params
    }

    /// The optimal-preview parameters in use.
    pub fn optimal_params(&self) -> &OptimalPreviewParams {
        &self.optimal
    }

    /// The reference path.
    pub fn path(&self) -> &Path {
        self.path.path()
    }

    /// The reaction delay actually modelled and applied \[s\]: τ_d rounded to whole design
    /// samples.
    pub fn effective_delay_s(&self) -> f64 {
        self.layout.delay as f64 * self.optimal.sample_time_s
    }

    /// Makes sure the gains at grid node k (speed k·[`SPEED_GRID_MPS`], at least u_min) are
    /// designed; returns the node's index in the cache.
    fn node(&mut self, k: usize) -> Result<usize, DriverError> {
        let k = k.min(self.gains.len() - 1);
        if self.gains[k].is_none() {
            let u = (k as f64 * SPEED_GRID_MPS).max(self.optimal.min_speed_mps);
            let (v, p, o) = (&self.vehicle, &self.params, &self.optimal);
            self.gains[k] = Some(match &self.cache {
                Some(c) => c.gains(v, p, o, u)?,
                None => Arc::new(design_gains(v, p, o, u)?),
            });
        }
        Ok(k)
    }

    /// The speed the law is designed and previewed at: |u| within [u_min, u_max] (the law is
    /// for forward driving; reversing is treated as driving forward at |u|).
    fn design_speed(&self, u_mps: f64) -> f64 {
        u_mps
            .abs()
            .clamp(self.optimal.min_speed_mps, MAX_DESIGN_SPEED_MPS)
    }

    /// The path's lateral offsets in the vehicle frame at x = u·j·Δt, j = 0 … N, into `w`.
    /// Fills the path-frame state (y, ψ of the CG against the path's foot point F) and the
    /// preview offsets: the path at distances u·j·Δt along F's tangent, in its frame.
    /// Returns the CG's lateral error from the path \[m\] (the projection's, as computed).
    fn fill_preview(&mut self, i: &DriverInputs, u: f64) -> f64 {
        let foot = self.path.project(i.x_m, i.y_m);
        let f = foot.point;
        let (s, c) = f.heading_rad.sin_cos();
        let e = foot.lateral_error_m;
        self.x[2] = if e.is_finite() { e } else { 0.0 };
        // The heading error wrapped to (−π, π]: a vehicle turned past the perpendicular still
        // reads which way is back.
        let rel = (i.psi_rad - f.heading_rad)
            .sin()
            .atan2((i.psi_rad - f.heading_rad).cos());
        self.x[3] = if rel.is_finite() { rel } else { 0.0 };
        // Graph paths are parametrised by world x: a length d along the tangent is d·cos θ_F
        // of station there (second order in the slope, but 3 % on the ISO course's ramps).
        let step = u * self.optimal.sample_time_s * self.path.path().station_per_tangent_length(f);
        let n = self.optimal.preview_samples();
        for (m, wj) in self.w.iter_mut().enumerate() {
            let j = (m * PREVIEW_KNOT_STRIDE).min(n);
            let (qx, qy) = self.path.position_at(f.station_m + step * j as f64);
            let (gx, gy) = (qx - f.x_m, qy - f.y_m);
            let dy = -gx * s + gy * c;
            *wj = if dy.is_finite() { dy } else { 0.0 };
        }
        e
    }

    /// The command for the perceived state at one sample, from the gains at node `k`.
    fn command_at_node(&mut self, k: usize) -> Result<f64, DriverError> {
        let k = self.node(k)?;
        let Some(g) = &self.gains[k] else {
            return Ok(self.command_rad);
        };
        // Far from the path the linear law would turn the vehicle past the perpendicular and
        // circle (the lateral-error term outweighs any heading error): the lateral error it
        // sees is capped where its term asks for a 30° approach, K_y·y_cap = K_ψ·π/6, as a
        // driver aims back at the road at a bounded angle (45° still overshot the line into
        // a lasting weave when launched 30 m beside it).
        let cap = (g.state[3] / g.state[2]).abs() * core::f64::consts::FRAC_PI_6;
        let y = self.x[2];
        if cap.is_finite() {
            self.x[2] = y.clamp(-cap, cap);
        }
        let c: f64 = g.state.iter().zip(&self.x).map(|(a, b)| a * b).sum::<f64>()
            + g.knots.iter().zip(&self.w).map(|(a, b)| a * b).sum::<f64>();
        self.x[2] = y;
        Ok(-c)
    }

    /// The undelayed command c \[rad\] for the perceived state (within the angle limit) and
    /// the CG's lateral error from the path \[m\]. Also refreshes the scratch state and
    /// preview.
    fn decide(&mut self, i: &DriverInputs) -> (f64, f64) {
        let u = self.design_speed(i.u_mps);
        let l = self.layout;
        self.x.iter_mut().for_each(|v| *v = 0.0);
        let beta = (i.v_mps / u).atan();
        self.x[0] = if beta.is_finite() { beta } else { 0.0 };
        self.x[1] = if i.yaw_rate_radps.is_finite() {
            i.yaw_rate_radps
        } else {
            0.0
        };
        if let Some(ia) = l.actuator {
            self.x[ia] = self.actuator_rad;
        }
        if let Some(inn) = l.neuromuscular {
            self.x[inn] = self.out_rad;
        }
        self.x[l.register..l.register + l.delay].copy_from_slice(&self.register);
        let lateral_error_m = self.fill_preview(i, u);
        let pos = u / SPEED_GRID_MPS;
        let k = pos.floor() as usize;
        let frac = pos - k as f64;
        let lo = self.command_at_node(k);
        let hi = if frac > 0.0 {
            self.command_at_node(k + 1)
        } else {
            lo.clone()
        };
        let c = match (lo, hi) {
            (Ok(a), Ok(b)) => a + frac * (b - a),
            // A speed the model cannot be designed at (not expected for a valid vehicle):
            // hold the last command rather than steer at random.
            _ => self.command_rad,
        };
        let c = within_limit_or_zero(c, self.params.max_road_wheel_rad);
        (c, lateral_error_m)
    }

    /// Advances the driver by `dt_s` \[s\]. A new command is decided when the time since the
    /// first call reaches the next design sample (every call if `dt_s` ≥ Δt). A non-positive
    /// or non-finite step, or non-finite pose or speed, return the previous output unchanged.
    pub fn step(&mut self, dt_s: f64, i: &DriverInputs) -> SteeringOutput {
        if !usable_step(dt_s, i) {
            return self.last;
        }
        let t0 = *self.first_sample_t.get_or_insert(i.t_s);
        let next = t0 + self.samples as f64 * self.optimal.sample_time_s;
        // The lateral error of a sample that decides is its decision's own projection of the
        // same pose (a pure function of it: the same bits), not a second projection.
        let mut lateral_error_m = None;
        if i.t_s >= next - 1e-9 * self.optimal.sample_time_s.max(dt_s) {
            self.samples = ((i.t_s - t0) / self.optimal.sample_time_s + 1e-6).floor() as u64 + 1;
            let (c, e) = self.decide(i);
            lateral_error_m = Some(e);
            self.command_rad = c;
            self.applied_rad = match self.register.len() {
                0 => c,
                n => self.register[n - 1],
            };
            self.register.rotate_right(1);
            if let Some(first) = self.register.first_mut() {
                *first = c;
            }
        }
        let p = self.params;
        hand_output(
            &p,
            dt_s,
            self.applied_rad,
            &mut self.lagged_rad,
            &mut self.out_rad,
        );
        // The driver's copy of the actuator, fed by what it sends (exact first-order step).
        let tau_a = self.vehicle.actuator_lag_s;
        self.actuator_rad = if tau_a > 0.0 {
            self.actuator_rad + (1.0 - (-dt_s / tau_a).exp()) * (self.out_rad - self.actuator_rad)
        } else {
            self.out_rad
        };
        self.last = SteeringOutput {
            steering_wheel_rad: self.out_rad * p.steering_ratio,
            road_wheel_rad: self.out_rad,
            command_rad: self.command_rad,
            lateral_error_m: lateral_error_m
                .unwrap_or_else(|| self.path.project(i.x_m, i.y_m).lateral_error_m),
        };
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use multiaxle_core::LinearAxle;
    use multiaxle_world::path::{Circle, Line, SmoothDlc};

    /// A textbook car: 1500 kg, I_z 2500 kg m², front axle 1.2 m ahead with 100 kN/rad,
    /// rear 1.5 m behind with 120 kN/rad (understeer).
    fn car() -> LinearVehicle {
        let axle = |x_m, k, steer_ratio| LinearAxle {
            x_m,
            cornering_stiffness_n_per_rad: k,
            steer_ratio,
        };
        LinearVehicle::new(
            1500.0,
            2500.0,
            &[axle(1.2, 100_000.0, 1.0), axle(-1.5, 120_000.0, 0.0)],
            1,
        )
        .unwrap()
    }

    fn vehicle(actuator_lag_s: f64) -> DesignVehicle {
        DesignVehicle {
            linear: car(),
            actuator_lag_s,
            yaw_feedforward: None,
        }
    }

    fn small_design() -> (SteeringParams, OptimalPreviewParams) {
        let p = SteeringParams {
            reaction_delay_s: 0.1,
            neuromuscular_lag_s: 0.1,
            ..SteeringParams::default()
        };
        let o = OptimalPreviewParams {
            preview_time_s: 0.5,
            sample_time_s: 0.05,
            ..OptimalPreviewParams::default()
        };
        (p, o)
    }

    /// The model's right-hand side written out directly from the module docs (not from the
    /// matrix assembly), for the delayed command `c`.
    fn rhs(v: &DesignVehicle, tau_n: f64, u: f64, s: &[f64; 6], c: f64) -> [f64; 6] {
        let ss = v.linear.state_space(u).unwrap();
        let [beta, r, _y, psi, da, dn] = *s;
        [
            ss.a[0][0] * beta + ss.a[0][1] * r + ss.b[0] * da,
            ss.a[1][0] * beta + ss.a[1][1] * r + ss.b[1] * da,
            u * (psi + beta),
            r,
            (dn - da) / v.actuator_lag_s,
            (c - dn) / tau_n,
        ]
    }

    fn feedforward_bits(ff: &YawFeedForward) -> Vec<u64> {
        let mut out = Vec::new();
        ff.for_each_bits(|b| out.push(b));
        out
    }

    #[test]
    fn a_change_of_any_single_feedforward_field_changes_its_bits() {
        let base = YawFeedForward::sample(70.0, 8, |u| 1000.0 * u).unwrap();
        let same = YawFeedForward::sample(70.0, 8, |u| 1000.0 * u).unwrap();
        let b = feedforward_bits(&base);
        assert_eq!(b, feedforward_bits(&same));
        // Whole struct literals (no `..`): a field added to the struct fails to compile here
        // until the test changes it too.
        let YawFeedForward {
            max_speed_mps,
            len,
            gains,
        } = base;
        let next = |x: f64| f64::from_bits(x.to_bits() + 1);
        let mut variants = vec![
            (
                YawFeedForward {
                    max_speed_mps: next(max_speed_mps),
                    len,
                    gains,
                },
                "highest speed".to_string(),
            ),
            // One speed fewer (the last gain stays in its slot): only the count differs.
            (
                YawFeedForward {
                    max_speed_mps,
                    len: len - 1,
                    gains,
                },
                "count".to_string(),
            ),
        ];
        for i in 0..len {
            let mut g = gains;
            // The gain at speed 0 is 0.0: −0.0 is one bit away (the sign).
            g[i] = if g[i] == 0.0 { -g[i] } else { next(g[i]) };
            let changed = YawFeedForward {
                max_speed_mps,
                len,
                gains: g,
            };
            variants.push((changed, format!("gain {i}")));
        }
        for (v, what) in &variants {
            assert_ne!(feedforward_bits(v), b, "{what}");
        }
    }

    #[test]
    fn zero_order_hold_model_matches_a_fine_integration() {
        let v = vehicle(0.05);
        let (p, o) = small_design();
        let u = 20.0;
        let l = Layout::new(v.actuator_lag_s, p.neuromuscular_lag_s, 2);
        assert_eq!(
            (l.actuator, l.neuromuscular, l.register, l.len),
            (Some(4), Some(5), 6, 8)
        );
        let (phi, gamma) =
            discrete_model(&v, p.neuromuscular_lag_s, o.sample_time_s, u, &l).unwrap();
        // One design sample from an arbitrary state, the register holding c_{k−1}, c_{k−2}:
        // the input over the sample is c_{k−2}; RK4 with 1000 sub-steps is exact to ~1e-13.
        let x0 = [0.01, -0.05, 0.3, 0.02, 0.015, -0.01, 0.04, -0.03];
        let c_k = 0.07;
        let mut s = [x0[0], x0[1], x0[2], x0[3], x0[4], x0[5]];
        let n = 1000;
        let h = o.sample_time_s / n as f64;
        let add = |a: &[f64; 6], b: &[f64; 6], k: f64| core::array::from_fn(|i| a[i] + k * b[i]);
        for _ in 0..n {
            let f = |z: &[f64; 6]| rhs(&v, p.neuromuscular_lag_s, u, z, x0[7]);
            let k1 = f(&s);
            let k2 = f(&add(&s, &k1, 0.5 * h));
            let k3 = f(&add(&s, &k2, 0.5 * h));
            let k4 = f(&add(&s, &k3, h));
            s = core::array::from_fn(|i| {
                s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        let want = [s[0], s[1], s[2], s[3], s[4], s[5], c_k, x0[6]];
        for (i, w) in want.iter().enumerate() {
            let got: f64 = (0..8).map(|j| phi[(i, j)] * x0[j]).sum::<f64>() + gamma[(i, 0)] * c_k;
            assert!((got - w).abs() < 1e-11, "state {i}: {got} vs {w}");
        }
    }

    /// The joint (vehicle + road register) problem solved by brute force: the Riccati
    /// difference equation iterated to convergence on the full augmented system, an
    /// independent route to the gains Tomizuka's decomposition gives.
    fn brute_force_gains(
        v: &DesignVehicle,
        p: &SteeringParams,
        o: &OptimalPreviewParams,
        u: f64,
    ) -> Vec<f64> {
        let l = Layout::new(v.actuator_lag_s, p.neuromuscular_lag_s, delay_samples(p, o));
        let (phi, gamma) =
            discrete_model(v, p.neuromuscular_lag_s, o.sample_time_s, u, &l).unwrap();
        let n = o.preview_samples();
        let (nx, nt) = (l.len, l.len + n + 1);
        let (mut a, mut b, mut cq) = (Mat::zeros(nt, nt), Mat::zeros(nt, 1), Mat::zeros(1, nt));
        for i in 0..nx {
            for j in 0..nx {
                a[(i, j)] = phi[(i, j)];
            }
            b[(i, 0)] = gamma[(i, 0)];
        }
        for j in 0..n {
            a[(nx + j, nx + j + 1)] = 1.0; // the road moves one sample closer
        }
        a[(nx + n, nx + n)] = 1.0; // the unseen road continues at the last offset
        cq[(0, 2)] = 1.0; // y − y_r,0
        cq[(0, nx)] = -1.0;
        let mut q = cq.transpose().mul(&cq);
        let g_a = accel_gain(v, u);
        let mut r = o.accel_weight_s4_per_m2 * g_a * g_a;
        // The hand-rate term written out from the module docs: w (c_{k−n_d} − δ_n)², or
        // w (c − δ_n)² without a delay (then a cross term with the input).
        let mut nq = Mat::zeros(nt, 1);
        if let Some(inn) = l.neuromuscular {
            let w = o.hand_rate_weight_s2 * (p.steering_ratio / p.neuromuscular_lag_s).powi(2);
            let mut h = Mat::zeros(nt, 1);
            h[(inn, 0)] = -1.0;
            if l.delay > 0 {
                h[(l.register + l.delay - 1, 0)] = 1.0;
            } else {
                nq = h.scale(w);
                r += w;
            }
            q = q.add(&h.mul(&h.transpose()).scale(w));
        }
        // Value iteration with the cross term: K = (R + B'PB)⁻¹ (B'PA + N').
        let mut pm = q.clone();
        let gain = |pm: &Mat| {
            let btp = b.transpose().mul(pm);
            btp.mul(&a)
                .add(&nq.transpose())
                .scale(1.0 / (r + btp.mul(&b)[(0, 0)]))
        };
        for _ in 0..200_000 {
            let k = gain(&pm);
            let apb_n = a.transpose().mul(&pm).mul(&b).add(&nq);
            let next = q
                .add(&a.transpose().mul(&pm).mul(&a))
                .sub(&apb_n.mul(&k))
                .symmetrised();
            let change = next.sub(&pm).norm_inf();
            pm = next;
            if change < 1e-15 * pm.norm_inf() {
                break;
            }
        }
        gain(&pm).data
    }

    #[test]
    fn knot_gathering_is_exact_for_offsets_linear_between_knots() {
        // Any gains, any piecewise-linear road between the knots: the gathered sum equals the
        // full sum (here a road that bends at every knot), and a uniform shift is preserved.
        let n = 23; // not a multiple of the stride: the last interval is short
        let preview: Vec<f64> = (0..=n).map(|j| ((j * 7 % 11) as f64 - 4.0) * 0.3).collect();
        let knots = gather_on_knots(&preview);
        let pos = knot_positions(n);
        assert_eq!(knots.len(), pos.len());
        let at_knot: Vec<f64> = pos.iter().map(|&j| (j as f64 * 0.37).sin()).collect();
        let road = |j: usize| {
            let m = pos.partition_point(|&p| p <= j).min(pos.len() - 1).max(1) - 1;
            let (a, b) = (pos[m], pos[m + 1]);
            let t = (j - a) as f64 / (b - a) as f64;
            at_knot[m] * (1.0 - t) + at_knot[m + 1] * t
        };
        let full: f64 = (0..=n).map(|j| preview[j] * road(j)).sum();
        let gathered: f64 = knots.iter().zip(&at_knot).map(|(k, w)| k * w).sum();
        assert!((full - gathered).abs() < 1e-12, "{full} vs {gathered}");
        let (s1, s2): (f64, f64) = (preview.iter().sum(), knots.iter().sum());
        assert!((s1 - s2).abs() < 1e-12);
    }

    #[test]
    fn gains_equal_the_brute_force_joint_riccati_solution() {
        let (p0, o) = small_design();
        // With and without a reaction delay: without it the hand-rate term couples the state
        // with the command (a cross term).
        for (lag, u, delay) in [(0.05, 20.0, 0.1), (0.0, 8.0, 0.1), (0.05, 12.0, 0.0)] {
            let p = SteeringParams {
                reaction_delay_s: delay,
                ..p0
            };
            let v = vehicle(lag);
            let g = design_gains(&v, &p, &o, u).unwrap();
            let brute = brute_force_gains(&v, &p, &o, u);
            let ours: Vec<f64> = g.state.iter().chain(&g.preview).copied().collect();
            assert_eq!(ours.len(), brute.len());
            let scale = brute.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for (i, (a, b)) in ours.iter().zip(&brute).enumerate() {
                assert!((a - b).abs() < 1e-7 * scale, "u {u}, gain {i}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn translation_invariance_and_decaying_preview_gains() {
        // Moving vehicle and road sideways together changes nothing, so the gain on y is
        // minus the sum of the preview gains (exact with the held tail).
        let p = SteeringParams::default();
        let o = OptimalPreviewParams {
            preview_time_s: 10.0,
            ..OptimalPreviewParams::default()
        };
        let truck = multiaxle_vehicle::Vehicle::builtin("paper-8x8")
            .unwrap()
            .linear();
        for lin in [car(), truck] {
            let v = DesignVehicle {
                linear: lin,
                actuator_lag_s: 0.05,
                yaw_feedforward: None,
            };
            // Up to 80 km/h, the study's range (the 8-axle vehicle's critical speed is near 120 km/h,
            // where its closed loop slows and the gains reach further).
            for u in [5.0, 15.0, 22.5] {
                let g = design_gains(&v, &p, &o, u).unwrap();
                let sum: f64 = g.preview.iter().sum();
                assert!(
                    (g.state[2] + sum).abs() < 1e-9 * sum.abs(),
                    "u {u}: {} vs {sum}",
                    g.state[2]
                );
                // The driver's gains die out (the closed loop is stable): beyond 8 s of a
                // 10 s horizon every preview gain, the held tail included, is below 1 % of
                // the largest (0.7 % for the 8-axle vehicle at 5 m/s, whose hand-rate weight
                // slows it; 0.0 % without that weight).
                let peak = g.preview.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                let from = (8.0 / o.sample_time_s) as usize;
                let far = g.preview[from..]
                    .iter()
                    .fold(0.0_f64, |m, x| m.max(x.abs()));
                assert!(far < 1e-2 * peak, "u {u}: far {far} vs peak {peak}");
            }
        }
    }

    /// The linear car with its actuator at constant speed u, in world coordinates.
    struct LinearCar {
        beta: f64,
        r: f64,
        x: f64,
        y: f64,
        psi: f64,
        delta: f64,
    }

    fn drive(
        path: Path,
        u: f64,
        y0: f64,
        seconds: f64,
        mut each: impl FnMut(f64, &LinearCar, &SteeringOutput),
    ) {
        let v = vehicle(0.05);
        let mut d = OptimalPreviewDriver::new(
            SteeringParams::default(),
            OptimalPreviewParams::default(),
            v,
            path,
        )
        .unwrap();
        let ss = v.linear.state_space(u).unwrap();
        let mut c = LinearCar {
            beta: 0.0,
            r: 0.0,
            x: 0.0,
            y: y0,
            psi: 0.0,
            delta: 0.0,
        };
        let dt = 0.001;
        let mut out = SteeringOutput::default();
        for k in 0..(seconds / dt) as usize {
            let t = k as f64 * dt;
            if k % 10 == 0 {
                out = d.step(
                    0.01,
                    &DriverInputs {
                        t_s: t,
                        x_m: c.x,
                        y_m: c.y,
                        psi_rad: c.psi,
                        u_mps: u,
                        yaw_rate_radps: c.r,
                        v_mps: u * c.beta.tan(),
                    },
                );
            }
            let [db, dr] = ss.derivative([c.beta, c.r], c.delta, 0.0);
            c.delta += (out.road_wheel_rad - c.delta) * (1.0 - (-dt / 0.05f64).exp());
            c.beta += db * dt;
            c.r += dr * dt;
            let course = c.psi + c.beta;
            c.x += u * course.cos() * dt;
            c.y += u * course.sin() * dt;
            c.psi += c.r * dt;
            each(t + dt, &c, &out);
        }
    }

    #[test]
    fn converges_onto_a_straight_line_from_an_offset() {
        let mut late: f64 = 0.0;
        let mut peak: f64 = 0.0;
        drive(Path::Line(Line::X_AXIS), 20.0, 1.0, 12.0, |t, c, _| {
            peak = peak.max(c.y.abs());
            if t > 8.0 {
                late = late.max(c.y.abs()).max(20.0 * c.psi.abs());
            }
        });
        // Stated: no overshoot beyond the start and within 1 cm (and 0.5 mrad) after 8 s.
        assert!(peak <= 1.0 + 1e-9, "overshoot {peak}");
        assert!(late < 0.01, "late error {late}");
    }

    #[test]
    fn holds_a_circle() {
        // R = 150 m at 15 m/s: 1.5 m/s², a steady curve; the driver must sit on it within 5 cm
        // (a lane-keeping requirement, far inside a lane) once settled.
        for radius in [150.0, -150.0] {
            let mut late: f64 = 0.0;
            let path = Path::Circle(Circle::from_origin(radius));
            drive(path, 15.0, 0.0, 40.0, |t, c, _| {
                if t > 20.0 {
                    late = late.max(path.project(c.x, c.y).lateral_error_m.abs());
                }
            });
            assert!(late < 0.05, "R {radius}: {late}");
        }
    }

    #[test]
    fn mirrored_path_gives_mirrored_steering() {
        let dlc = |w| {
            Path::SmoothDlc(SmoothDlc {
                start_x_m: 30.0,
                lateral_offset_m: w,
                transition_length_m: 40.0,
                hold_length_m: 20.0,
            })
        };
        let mut left = Vec::new();
        drive(dlc(3.5), 20.0, 0.2, 10.0, |_, _, o| {
            left.push(o.road_wheel_rad)
        });
        let mut right = Vec::new();
        drive(dlc(-3.5), 20.0, -0.2, 10.0, |_, _, o| {
            right.push(o.road_wheel_rad)
        });
        let peak = left.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        assert!(peak > 0.01);
        for (a, b) in left.iter().zip(&right) {
            assert!((a + b).abs() <= 1e-12 * peak, "{a} vs {b}");
        }
    }

    #[test]
    fn starts_from_standstill_and_respects_the_angle_limit() {
        // A kinematic vehicle (the linear model is singular at u = 0) launched at 1 m/s² from
        // rest, 30 m beside a line: the command stays finite at u = 0 and within the angle
        // limit, the vehicle never turns much past the designed 30° approach (no loop, no
        // circling) and it settles on the line. With the default 35° limit the approach needs
        // at most 30° of lock; with a 17° limit the command must saturate and still settle.
        for (limit_deg, must_saturate) in [(35.0f64, false), (17.0, true)] {
            let p = SteeringParams {
                max_road_wheel_rad: limit_deg.to_radians(),
                ..SteeringParams::default()
            };
            let mut d = OptimalPreviewDriver::new(
                p,
                OptimalPreviewParams::default(),
                vehicle(0.0),
                Path::Line(Line::X_AXIS),
            )
            .unwrap();
            let (mut x, mut y, mut psi, mut u) = (0.0f64, 30.0f64, 0.0f64, 0.0f64);
            let dt = 0.01;
            let (mut worst_heading, mut saturated) = (0.0f64, false);
            for k in 0..6000 {
                let t = k as f64 * dt;
                let i = DriverInputs {
                    t_s: t,
                    x_m: x,
                    y_m: y,
                    psi_rad: psi,
                    u_mps: u,
                    ..DriverInputs::default()
                };
                let o = d.step(dt, &i);
                assert!(
                    o.road_wheel_rad.is_finite() && o.command_rad.is_finite(),
                    "t {t}"
                );
                assert!(
                    o.road_wheel_rad.abs() <= p.max_road_wheel_rad
                        && o.command_rad.abs() <= p.max_road_wheel_rad
                );
                saturated |= o.command_rad.abs() == p.max_road_wheel_rad;
                worst_heading = worst_heading.max(psi.abs());
                psi += u * o.road_wheel_rad.tan() / 2.7 * dt;
                x += u * psi.cos() * dt;
                y += u * psi.sin() * dt;
                u = (u + dt).min(10.0);
            }
            assert_eq!(saturated, must_saturate, "limit {limit_deg}°");
            assert!(
                worst_heading < 0.6,
                "limit {limit_deg}°: turned {worst_heading} rad off the line"
            );
            assert!(
                y.abs() < 0.05 && psi.abs() < 0.01,
                "limit {limit_deg}°: y {y}, psi {psi}"
            );
        }
    }
}
