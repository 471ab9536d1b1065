//! Upper-level controller (SPEC §4, paper eqs. (6)–(22)): fuzzy-blended feed-forward, the
//! reference model and the speed-scheduled LQR feedback on the error to it.

use multiaxle_core::{LinearVehicle, StateSpace};

use crate::care::{self, CareError, Mat2};
use crate::fuzzy::{gain_relation, FuzzyConfig, FuzzyEngine};
use crate::ConfigError;

/// Largest number of speeds in the LQR gain table.
pub const MAX_SCHEDULE: usize = 64;

/// Number of speeds sampled to find the largest |G_ff1|, |G_ff2| (SPEC §4, G1_ref, G2_ref).
const REFERENCE_SAMPLES: usize = 481;

/// LQR weights of J = ∫ (q_β Δβ² + q_r Δr² + R M_fb²) dt (paper eq. (20)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrWeights {
    /// q_β \[1/rad²\].
    pub q_beta: f64,
    /// q_r \[s²/rad²\].
    pub q_r: f64,
    /// R \[1/(N·m)²\].
    pub r: f64,
}

impl LqrWeights {
    /// Bryson's rule: each term is 1 when its variable reaches its largest acceptable value,
    /// q_β = 1/β_max², q_r = 1/r_max², R = 1/M_max² (β_max \[rad\], r_max \[rad/s\], M_max \[N·m\]).
    pub fn bryson(beta_max_rad: f64, yaw_rate_max_rad_s: f64, yaw_moment_max_nm: f64) -> Self {
        Self {
            q_beta: 1.0 / (beta_max_rad * beta_max_rad),
            q_r: 1.0 / (yaw_rate_max_rad_s * yaw_rate_max_rad_s),
            r: 1.0 / (yaw_moment_max_nm * yaw_moment_max_nm),
        }
    }

    fn is_valid(&self) -> bool {
        [self.q_beta, self.q_r, self.r]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0)
    }
}

/// Default largest acceptable sideslip error in Bryson's rule \[rad\] (2°).
pub const DEFAULT_BETA_MAX_RAD: f64 = 2.0 * core::f64::consts::PI / 180.0;
/// Default largest acceptable yaw-rate error in Bryson's rule \[rad/s\] (≈ 5.7°/s).
pub const DEFAULT_YAW_RATE_MAX_RAD_S: f64 = 0.1;

/// Gravitational acceleration used by the friction limit of [`ReferenceModel::FrictionLimited`]
/// \[m/s²\] (the vehicle files' default).
pub const GRAVITY_MPS2: f64 = 9.81;

/// Which target the LQR feedback tracks.
///
/// The paper's reference model (16) is linear: in a hard turn on a slippery road it asks for
/// a yaw rate no tire can give, and the feedback then spends the whole yaw moment chasing
/// it. Production stability control bounds the target by what the road allows (Rajamani,
/// *Vehicle Dynamics and Control*, 2nd ed., §8: the target yaw rate limited to
/// 0.85 μ g / V_x, the target slip angle to tan⁻¹(0.02 μ g); van Zanten, "Bosch ESP systems:
/// 5 years of experience", SAE 2000-01-1633: nominal yaw rate from the single-track model
/// limited by the friction coefficient, and the sideslip kept small).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum ReferenceModel {
    /// The paper's reference model (14)–(16), unbounded (SPEC §4).
    #[default]
    Paper,
    /// The same model's state, bounded by the friction limit: with
    /// r_max = margin · μ g / u, the target is s · [β_d, r_d] with s = min(1, r_max / |r_d|)
    /// (the whole reference shrinks towards zero, keeping its β/r ratio), and the sideslip
    /// target is further clamped to |β| ≤ tan⁻¹(0.02 μ g). μ is the load-weighted mean of
    /// the wheels' measured road μ: the controller assumes it is told the road's friction (an
    /// ideal estimator). The model's own state is not bounded (it is a linear filter of δ
    /// alone, so nothing winds up).
    FrictionLimited {
        /// Fraction of μ g / u allowed \[–\], in (0, 2\] (Rajamani uses 0.85).
        margin: f64,
    },
}

impl ReferenceModel {
    /// The friction-limited reference with Rajamani's margin 0.85.
    pub fn friction_limited() -> Self {
        ReferenceModel::FrictionLimited { margin: 0.85 }
    }

    /// Whether the settings are usable.
    pub fn is_valid(&self) -> bool {
        match *self {
            ReferenceModel::Paper => true,
            ReferenceModel::FrictionLimited { margin } => margin > 0.0 && margin <= 2.0,
        }
    }

    /// The target \[β (rad), r (rad/s)\] for the reference-model state `x_d` at model speed
    /// u \[m/s\] (> 0) and road friction μ \[–\] (a non-finite or negative μ counts as 0).
    pub fn target(&self, x_d: [f64; 2], u_mps: f64, mu: f64) -> [f64; 2] {
        match *self {
            ReferenceModel::Paper => x_d,
            ReferenceModel::FrictionLimited { margin } => {
                let mu = if mu.is_finite() && mu > 0.0 { mu } else { 0.0 };
                let r_max = margin * mu * GRAVITY_MPS2 / u_mps;
                let r = x_d[1].abs();
                let s = if r > r_max { r_max / r } else { 1.0 };
                let s = if s.is_finite() { s } else { 0.0 };
                let beta_max = libm::atan(0.02 * mu * GRAVITY_MPS2);
                [(s * x_d[0]).clamp(-beta_max, beta_max), s * x_d[1]]
            }
        }
    }
}

/// Settings of the upper level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpperParams {
    /// Memberships and rules of the weight a (SPEC §4).
    pub fuzzy: FuzzyConfig,
    /// LQR weights.
    pub weights: LqrWeights,
    /// Lowest model speed \[m/s\]. The model divides by u, so below it the gains, the
    /// feed-forward and the reference model are held at this speed and the total yaw moment
    /// is faded linearly to zero at standstill (and is zero when reversing).
    pub min_speed_mps: f64,
    /// Highest scheduled speed \[m/s\]; above it the gains are held.
    pub max_speed_mps: f64,
    /// Number of speeds in the gain table, 2..=[`MAX_SCHEDULE`], evenly spaced.
    pub schedule_points: usize,
    /// Guard on |G_ff1| \[N·m/rad\] (G_ff1 has a pole where a12 = 0, SPEC §4).
    pub g_ff1_limit_nm_per_rad: f64,
    /// Fixed cap on |M_z| \[N·m\] (may be +∞); the controller also caps M_z at what the
    /// wheels can make this sample (`ControllerParams::yaw_limit`: by default the motor
    /// envelope and the grip).
    pub yaw_moment_max_nm: f64,
}

impl UpperParams {
    /// Defaults for `vehicle` whose wheels can make about `yaw_moment_capacity_nm` \[N·m\] of yaw
    /// moment (e.g. Σ μ F_z |y| at a nominal μ):
    /// SPEC §4 fuzzy table; Bryson weights with β_max = 2°, r_max = 0.1 rad/s and
    /// M_max = that capacity; speeds 2–40 m/s on a 1 m/s grid; |G_ff1| limited so that 1° of
    /// steering asks for at most the whole capacity; no fixed M_z cap.
    pub fn defaults(yaw_moment_capacity_nm: f64) -> Self {
        Self {
            fuzzy: FuzzyConfig::default(),
            weights: LqrWeights::bryson(
                DEFAULT_BETA_MAX_RAD,
                DEFAULT_YAW_RATE_MAX_RAD_S,
                yaw_moment_capacity_nm,
            ),
            min_speed_mps: 2.0,
            max_speed_mps: 40.0,
            schedule_points: 39,
            g_ff1_limit_nm_per_rad: yaw_moment_capacity_nm / (1.0_f64.to_radians()),
            yaw_moment_max_nm: f64::INFINITY,
        }
    }
}

/// The feed-forward quantities at one speed (SPEC §4, eqs. (9), (12), (13)).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FeedForward {
    /// Speed the model was evaluated at \[m/s\] (the measured one, held at the minimum).
    pub model_speed_mps: f64,
    /// G_ff1 after its guard \[N·m/rad\].
    pub g_ff1: f64,
    /// G_ff2 \[N·m/rad\].
    pub g_ff2: f64,
    /// Gain relation r12 \[–\].
    pub r12: f64,
    /// Fuzzy weight a \[–\].
    pub weight_a: f64,
    /// G_ff = a G_ff1 + (1 − a) G_ff2 \[N·m/rad\].
    pub g_ff: f64,
}

/// One row of the gains table (Figs. 5, 7, 8 and the scheduled LQR gains).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainsRow {
    /// Speed \[m/s\].
    pub speed_mps: f64,
    /// Feed-forward data at that speed.
    pub feed_forward: FeedForward,
    /// Steady yaw-rate gain r/δ_f of the reference model (2-DOF with M_z = G_ff δ_f) \[1/s\].
    pub yaw_gain_ff: f64,
    /// Steady sideslip gain β/δ_f of the reference model \[–\].
    pub sideslip_gain_ff: f64,
    /// Scheduled (interpolated) LQR gain on Δβ \[N·m/rad\].
    pub lqr_k_beta: f64,
    /// Scheduled LQR gain on Δr \[N·m·s/rad\].
    pub lqr_k_r: f64,
}

/// Everything the upper level computed in one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct UpperOutput {
    /// Feed-forward data.
    pub feed_forward: FeedForward,
    /// Target sideslip β_d \[rad\] the error was taken against: the reference model's state
    /// ([`ReferenceModel::Paper`]) or its friction-limited target.
    pub beta_d_rad: f64,
    /// Target yaw rate r_d \[rad/s\] (as `beta_d_rad`).
    pub r_d_rad_s: f64,
    /// The reference model's own sideslip state \[rad\] (equal to `beta_d_rad` for the
    /// paper's reference).
    pub beta_model_rad: f64,
    /// The reference model's own yaw-rate state \[rad/s\].
    pub r_model_rad_s: f64,
    /// Road μ the target was bounded with \[–\] (0 for the paper's reference, which has none).
    pub mu: f64,
    /// Sideslip error Δβ = β − β_d \[rad\].
    pub beta_error_rad: f64,
    /// Yaw-rate error Δr = r − r_d \[rad/s\].
    pub yaw_rate_error_rad_s: f64,
    /// LQR gains used \[N·m/rad, N·m·s/rad\].
    pub k: [f64; 2],
    /// Low-speed fade factor applied to M_z \[–\].
    pub fade: f64,
    /// M_ff = G_ff δ_f (after the fade) \[N·m\].
    pub m_ff_nm: f64,
    /// M_fb = −K E (after the fade) \[N·m\].
    pub m_fb_nm: f64,
}

/// The upper level: parameters derived once, plus the reference-model state.
#[derive(Clone, Copy, Debug)]
pub struct UpperLevel {
    vehicle: LinearVehicle,
    params: UpperParams,
    fuzzy: FuzzyEngine,
    g1_ref: f64,
    g2_ref: f64,
    speeds: [f64; MAX_SCHEDULE],
    gains: [[f64; 2]; MAX_SCHEDULE],
    x_d: [f64; 2],
    initialised: bool,
    reference: ReferenceModel,
}

impl UpperLevel {
    /// Builds the upper level: validates the settings, finds G1_ref and G2_ref over the speed
    /// range and solves the CARE at every scheduled speed.
    pub fn new(vehicle: LinearVehicle, params: &UpperParams) -> Result<Self, ConfigError> {
        let fuzzy = FuzzyEngine::new(params.fuzzy).ok_or(ConfigError::Fuzzy)?;
        if !params.weights.is_valid() {
            return Err(ConfigError::LqrWeights);
        }
        let (u0, u1) = (params.min_speed_mps, params.max_speed_mps);
        let range_ok = u0.is_finite() && u1.is_finite() && u0 > 0.0 && u1 > u0;
        if !(range_ok && (2..=MAX_SCHEDULE).contains(&params.schedule_points)) {
            return Err(ConfigError::SpeedRange);
        }
        if !(params.g_ff1_limit_nm_per_rad > 0.0) || params.g_ff1_limit_nm_per_rad.is_nan() {
            return Err(ConfigError::YawMomentLimit);
        }
        if !(params.yaw_moment_max_nm > 0.0) {
            return Err(ConfigError::YawMomentLimit);
        }
        let mut s = Self {
            vehicle,
            params: *params,
            fuzzy,
            g1_ref: 1.0,
            g2_ref: 1.0,
            speeds: [0.0; MAX_SCHEDULE],
            gains: [[0.0; 2]; MAX_SCHEDULE],
            x_d: [0.0; 2],
            initialised: false,
            reference: ReferenceModel::Paper,
        };
        // G1_ref, G2_ref: 10 % of the largest |G_ff1| (guarded), |G_ff2| over the range.
        let (mut m1, mut m2) = (0.0f64, 0.0f64);
        for i in 0..REFERENCE_SAMPLES {
            let u = u0 + (u1 - u0) * i as f64 / (REFERENCE_SAMPLES - 1) as f64;
            let (g1, g2) = s.raw_gains(u);
            m1 = m1.max(g1.abs());
            m2 = m2.max(g2.abs());
        }
        if !(m1 > 0.0 && m2 > 0.0 && m1.is_finite() && m2.is_finite()) {
            return Err(ConfigError::FeedForward);
        }
        s.g1_ref = 0.1 * m1;
        s.g2_ref = 0.1 * m2;
        let n = params.schedule_points;
        for i in 0..n {
            let u = u0 + (u1 - u0) * i as f64 / (n - 1) as f64;
            let k = s.lqr_gain_direct(u).map_err(|e| ConfigError::Care {
                speed_mps: u,
                error: e,
            })?;
            s.speeds[i] = u;
            s.gains[i] = k;
        }
        Ok(s)
    }

    /// The settings in use.
    pub fn params(&self) -> &UpperParams {
        &self.params
    }

    /// The linear vehicle model in use.
    pub fn vehicle(&self) -> &LinearVehicle {
        &self.vehicle
    }

    /// The fuzzy engine of the weight a.
    pub fn fuzzy(&self) -> &FuzzyEngine {
        &self.fuzzy
    }

    /// (G1_ref, G2_ref) of the gain relation \[N·m/rad\] (SPEC §4).
    pub fn gain_references(&self) -> (f64, f64) {
        (self.g1_ref, self.g2_ref)
    }

    /// The fuzzy weight a(r12, speed) \[–\] for r12 \[–\] and speed \[km/h\] (Fig. 7 surface).
    pub fn fuzzy_weight(&self, r12: f64, speed_kmh: f64) -> f64 {
        self.fuzzy.evaluate(r12, speed_kmh)
    }

    /// The scheduled speeds \[m/s\] and the tabulated gains \[k_β (N·m/rad), k_r (N·m·s/rad)\].
    pub fn schedule(&self) -> (&[f64], &[[f64; 2]]) {
        let n = self.params.schedule_points;
        (
            self.speeds.get(..n).unwrap_or(&[]),
            self.gains.get(..n).unwrap_or(&[]),
        )
    }

    fn model_speed(&self, u_mps: f64) -> f64 {
        if u_mps.is_finite() {
            u_mps.max(self.params.min_speed_mps)
        } else {
            self.params.min_speed_mps
        }
    }

    fn state_space(&self, u_mps: f64) -> StateSpace {
        let u = self.model_speed(u_mps);
        // The speed is finite and > 0 by construction of model_speed, so this is Some; the
        // fallback only keeps the code free of unwrap.
        self.vehicle.state_space(u).unwrap_or(StateSpace {
            speed_mps: u,
            a: [[-1.0, 0.0], [0.0, -1.0]],
            b: [0.0, 0.0],
            h2: 0.0,
        })
    }

    /// (G_ff1 guarded, G_ff2) at a model speed.
    fn raw_gains(&self, u: f64) -> (f64, f64) {
        let g1 = guard_g_ff1(
            self.vehicle.g_ff1(u).unwrap_or(0.0),
            self.params.g_ff1_limit_nm_per_rad,
        );
        let g2 = self.vehicle.g_ff2(u).unwrap_or(0.0);
        let g2 = if g2.is_finite() { g2 } else { 0.0 };
        (g1, g2)
    }

    /// Feed-forward gains and fuzzy weight at speed u \[m/s\] (held at the minimum speed below
    /// it).
    pub fn feed_forward(&self, u_mps: f64) -> FeedForward {
        let u = self.model_speed(u_mps);
        let (g1, g2) = self.raw_gains(u);
        let r12 = gain_relation(g1, g2, self.g1_ref, self.g2_ref);
        // The fuzzy speed input is the measured speed (clamped to its universe), not the
        // held model speed.
        let v_kmh = if u_mps.is_finite() { u_mps * 3.6 } else { 0.0 };
        self.blend(u, g1, g2, r12, self.fuzzy.evaluate(r12, v_kmh))
    }

    /// Feed-forward gains at speed u \[m/s\] with the weight a \[–\] given instead of inferred
    /// (a = 1 targets the ideal sideslip gain, a = 0 the neutral-steer yaw gain).
    pub fn feed_forward_with_weight(&self, u_mps: f64, weight_a: f64) -> FeedForward {
        let u = self.model_speed(u_mps);
        let (g1, g2) = self.raw_gains(u);
        let r12 = gain_relation(g1, g2, self.g1_ref, self.g2_ref);
        self.blend(u, g1, g2, r12, weight_a)
    }

    fn blend(&self, u: f64, g1: f64, g2: f64, r12: f64, a: f64) -> FeedForward {
        FeedForward {
            model_speed_mps: u,
            g_ff1: g1,
            g_ff2: g2,
            r12,
            weight_a: a,
            g_ff: a * g1 + (1.0 - a) * g2,
        }
    }

    /// LQR gain \[k_β, k_r\] from a direct CARE solution at speed u \[m/s\] (no table).
    pub fn lqr_gain_direct(&self, u_mps: f64) -> Result<[f64; 2], CareError> {
        let ss = self.state_space(u_mps);
        let w = &self.params.weights;
        let q: Mat2 = [[w.q_beta, 0.0], [0.0, w.q_r]];
        care::solve_care(&ss.a, &[0.0, ss.h2], &q, w.r).map(|s| s.k)
    }

    /// Scheduled LQR gain \[k_β, k_r\] at speed u \[m/s\]: linear interpolation in the table, held
    /// outside it.
    pub fn lqr_gain(&self, u_mps: f64) -> [f64; 2] {
        let n = self.params.schedule_points;
        let (u0, u1) = (self.params.min_speed_mps, self.params.max_speed_mps);
        let u = self.model_speed(u_mps).clamp(u0, u1);
        let pos = (u - u0) / (u1 - u0) * (n - 1) as f64;
        let i = libm::floor(pos);
        let i = if i.is_finite() && i > 0.0 {
            i as usize
        } else {
            0
        };
        let i = i.min(n.saturating_sub(2));
        let t = (pos - i as f64).clamp(0.0, 1.0);
        let (Some(ka), Some(kb)) = (self.gains.get(i), self.gains.get(i + 1)) else {
            return [0.0, 0.0];
        };
        [ka[0] + t * (kb[0] - ka[0]), ka[1] + t * (kb[1] - ka[1])]
    }

    /// Gains-table row at speed u \[m/s\]; `None` unless u is finite and > 0.
    pub fn gains_at(&self, u_mps: f64) -> Option<GainsRow> {
        if !(u_mps.is_finite() && u_mps > 0.0) {
            return None;
        }
        let ff = self.feed_forward(u_mps);
        let ss = self.vehicle.state_space(u_mps)?;
        let k = self.lqr_gain(u_mps);
        Some(GainsRow {
            speed_mps: u_mps,
            feed_forward: ff,
            yaw_gain_ff: ss.yaw_gain(ff.g_ff),
            sideslip_gain_ff: ss.sideslip_gain(ff.g_ff),
            lqr_k_beta: k[0],
            lqr_k_r: k[1],
        })
    }

    /// Forgets the reference state; the next [`UpperLevel::step`] starts it at the measured
    /// state (bumpless start after a fault).
    pub fn reset(&mut self) {
        self.initialised = false;
        self.x_d = [0.0; 2];
    }

    /// The reference-model state \[β_d (rad), r_d (rad/s)\].
    pub fn reference_state(&self) -> [f64; 2] {
        self.x_d
    }

    /// The target in use.
    pub fn reference_model(&self) -> ReferenceModel {
        self.reference
    }

    /// Chooses the target the feedback tracks.
    pub fn set_reference_model(&mut self, reference: ReferenceModel) -> Result<(), ConfigError> {
        if !reference.is_valid() {
            return Err(ConfigError::Reference);
        }
        self.reference = reference;
        Ok(())
    }

    /// One upper-level step at sample time `dt_s` \[s\] with measured u \[m/s\], β \[rad\], r \[rad/s\],
    /// first-axle steering δ_f \[rad\] (all finite: the caller validates) and road μ \[–\] (used
    /// only by [`ReferenceModel::FrictionLimited`]).
    ///
    /// The error is taken against the target of the reference state at this instant
    /// ([`ReferenceModel::target`]); the reference then
    /// advances one sample by the exact zero-order-hold discretisation of (16) at the current
    /// speed (matrix exponential), so it is stable whenever A is.
    pub fn step(
        &mut self,
        u_mps: f64,
        beta_rad: f64,
        r_rad_s: f64,
        delta_f_rad: f64,
        mu: f64,
        dt_s: f64,
    ) -> UpperOutput {
        let ff = self.feed_forward(u_mps);
        let ss = self.state_space(u_mps);
        if !self.initialised {
            self.x_d = [beta_rad, r_rad_s];
            self.initialised = true;
        }
        let target = self.reference.target(self.x_d, ss.speed_mps, mu);
        let e = [beta_rad - target[0], r_rad_s - target[1]];
        let k = self.lqr_gain(u_mps);
        // Fade: the 2-DOF model is invalid near standstill and when reversing.
        let fade = if u_mps.is_finite() {
            (u_mps / self.params.min_speed_mps).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let m_ff = fade * ff.g_ff * delta_f_rad;
        let m_fb = -fade * (k[0] * e[0] + k[1] * e[1]);
        let out = UpperOutput {
            feed_forward: ff,
            beta_d_rad: target[0],
            r_d_rad_s: target[1],
            beta_model_rad: self.x_d[0],
            r_model_rad_s: self.x_d[1],
            mu: match self.reference {
                ReferenceModel::Paper => 0.0,
                ReferenceModel::FrictionLimited { .. } => mu,
            },
            beta_error_rad: e[0],
            yaw_rate_error_rad_s: e[1],
            k,
            fade,
            m_ff_nm: m_ff,
            m_fb_nm: m_fb,
        };
        // Reference model (16): B_d = [b1, b2 + h2 G_ff].
        let bd = [ss.b[0], ss.b[1] + ss.h2 * ff.g_ff];
        let (phi, psi) = zoh(&ss.a, dt_s);
        let gamma = [
            psi[0][0] * bd[0] + psi[0][1] * bd[1],
            psi[1][0] * bd[0] + psi[1][1] * bd[1],
        ];
        let next = [
            phi[0][0] * self.x_d[0] + phi[0][1] * self.x_d[1] + gamma[0] * delta_f_rad,
            phi[1][0] * self.x_d[0] + phi[1][1] * self.x_d[1] + gamma[1] * delta_f_rad,
        ];
        if next[0].is_finite() && next[1].is_finite() {
            self.x_d = next;
        } else {
            self.x_d = [beta_rad, r_rad_s];
        }
        out
    }
}

/// The guard on G_ff1 (SPEC §4) \[N·m/rad\]: G_ff1 = N / (h2 a12) has a pole where a12 = 0
/// (an understeering vehicle's speed u² = −Σ k_i x_i / m), across which it changes sign. A clamp
/// at ±L jumps from +L to −L there, and a vehicle slowing through that speed in a turn made
/// the feed-forward chatter between the two (the car's 40 km/h step steer, at 23 km/h). The
/// guard folds the gain back beyond the limit instead,
///
/// ```text
/// G_guarded = G          for |G| ≤ L
///           = L² / G     for |G| > L
/// ```
///
/// which is exact up to the limit, continuous, bounded by L, and passes through 0 at the pole
/// itself (where the yaw moment cannot move β, SPEC §4): near the pole, where |a12| < a_L
/// (a_L the a12 at which |G| = L), the reciprocal 1/a12 is replaced by a12/a_L². A non-finite
/// G (exactly at the pole) gives 0.
pub fn guard_g_ff1(g_nm_per_rad: f64, limit_nm_per_rad: f64) -> f64 {
    let l = limit_nm_per_rad;
    let g = if g_nm_per_rad.abs() <= l {
        g_nm_per_rad
    } else {
        l * l / g_nm_per_rad
    };
    if g.is_finite() {
        g
    } else {
        0.0
    }
}

fn mul2(x: &Mat2, y: &Mat2) -> Mat2 {
    [
        [
            x[0][0] * y[0][0] + x[0][1] * y[1][0],
            x[0][0] * y[0][1] + x[0][1] * y[1][1],
        ],
        [
            x[1][0] * y[0][0] + x[1][1] * y[1][0],
            x[1][0] * y[0][1] + x[1][1] * y[1][1],
        ],
    ]
}

/// (1/k!, 1/(k+1)!) for k = 1..=14, the coefficients of the series in [`zoh`]. Built at compile
/// time by the same divisions in the same order as a run-time loop would use, so the values
/// are bit-identical; it saves a chain of 28 divisions per step.
const TAYLOR_COEFFICIENTS: [(f64, f64); 14] = {
    let mut c = [(0.0, 0.0); 14];
    let mut inv_fact = 1.0;
    let mut k = 1;
    while k < 15 {
        inv_fact /= k as f64;
        c[k - 1] = (inv_fact, inv_fact / (k + 1) as f64);
        k += 1;
    }
    c
};

/// Zero-order-hold discretisation: Φ = e^{A T} and Ψ = ∫₀ᵀ e^{Aτ} dτ (so Γ = Ψ B), by a Taylor
/// series on T / 2^s with ‖A T / 2^s‖ ≤ 1/2, then s doublings Φ ← Φ², Ψ ← Ψ + Φ Ψ.
pub fn zoh(a: &Mat2, dt_s: f64) -> (Mat2, Mat2) {
    let id: Mat2 = [[1.0, 0.0], [0.0, 1.0]];
    let norm = (a[0][0].abs() + a[0][1].abs() + a[1][0].abs() + a[1][1].abs()) * dt_s;
    if !(norm.is_finite()) || !(dt_s > 0.0) {
        return (id, [[0.0; 2]; 2]);
    }
    let mut s = 0u32;
    let mut scaled = norm;
    while scaled > 0.5 && s < 60 {
        scaled *= 0.5;
        s += 1;
    }
    // 2^s exactly (s ≤ 60), without a pow call.
    let tau = dt_s / (1u64 << s) as f64;
    let m = [
        [a[0][0] * tau, a[0][1] * tau],
        [a[1][0] * tau, a[1][1] * tau],
    ];
    // E = Σ M^k / k!, F = Σ M^k / (k+1)!; 14 terms reach rounding for ‖M‖ ≤ 1/2.
    let mut term = id;
    let mut e = id;
    let mut f = id;
    for &(inv_fact, inv_fact1) in TAYLOR_COEFFICIENTS.iter() {
        term = mul2(&term, &m);
        for i in 0..2 {
            for j in 0..2 {
                e[i][j] += term[i][j] * inv_fact;
                f[i][j] += term[i][j] * inv_fact1;
            }
        }
    }
    let mut phi = e;
    let mut psi = [
        [f[0][0] * tau, f[0][1] * tau],
        [f[1][0] * tau, f[1][1] * tau],
    ];
    for _ in 0..s {
        let pp = mul2(&phi, &psi);
        for i in 0..2 {
            for j in 0..2 {
                psi[i][j] += pp[i][j];
            }
        }
        phi = mul2(&phi, &phi);
    }
    (phi, psi)
}
