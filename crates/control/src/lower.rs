//! Lower-level controller pieces (SPEC §5, paper eqs. (23)–(27) and Section 3.4): lever arms,
//! the yaw-moment distribution, the safety reduction, the motor envelope and the wheel-slip PID.
//!
//! All functions work on slices of equal length (one entry per wheel) and never index past the
//! shortest one, so a wrong wheel count cannot panic. The allocation stage that combines them
//! (the paper's rules or the optimal WLS allocation) is in [`crate::allocation`], re-exported
//! here.

pub use crate::allocation::{
    initial_distribution_weighted, Allocation, AllocationInput, AllocationOutput, AllocationReport,
    AllocationState, AllocationStatus, ForceBound, MotorHealth, WlsSettings,
};

/// Yaw moment per unit forward force of a wheel at (x, y) from the CG \[m\], steered by δ \[rad\],
/// in ISO signs (SPEC §5, Fig. 10): λ = x sin δ − y cos δ \[m\]. Takes (sin δ, cos δ).
pub fn lever_arm(x_m: f64, y_m: f64, sin_delta: f64, cos_delta: f64) -> f64 {
    x_m * sin_delta - y_m * cos_delta
}

/// How the driver's total drive force is shared before any yaw-moment adjustment (SPEC §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InitialDistribution {
    /// Equal shares over all wheels.
    #[default]
    Equal,
    /// In proportion to the measured vertical loads (equal shares if they sum to zero).
    ByLoad,
}

/// F_x0,j \[N\]: the total demand `demand_n` \[N\] shared over the wheels; `fz_n` \[N\] are the
/// vertical loads used by [`InitialDistribution::ByLoad`].
pub fn initial_distribution(
    how: InitialDistribution,
    demand_n: f64,
    fz_n: &[f64],
    out_n: &mut [f64],
) {
    let n = fz_n.len().min(out_n.len());
    if n == 0 {
        return;
    }
    let total: f64 = fz_n.iter().take(n).map(|f| f.max(0.0)).sum();
    let equal = demand_n / n as f64;
    for (o, &fz) in out_n.iter_mut().zip(fz_n.iter()) {
        *o = match how {
            InitialDistribution::ByLoad if total > 0.0 => demand_n * fz.max(0.0) / total,
            _ => equal,
        };
    }
}

/// Paper eqs. (23)–(25) in ISO signs (SPEC §5):
/// ΔF_a,j = sgn(M_z λ_j) (F_z,j / ΣF_z) ΔF_a0 with ΔF_a0 = |M_z| / Σ (F_z,j / ΣF_z) |λ_j|,
/// so that Σ λ_j ΔF_a,j = M_z. Writes ΔF_a,j \[N\] and returns ΔF_a0 \[N\]; all zero when there is
/// no load or no lever.
pub fn rule_based_distribution(
    m_z_nm: f64,
    lambda_m: &[f64],
    fz_n: &[f64],
    out_n: &mut [f64],
) -> f64 {
    for o in out_n.iter_mut() {
        *o = 0.0;
    }
    let total: f64 = fz_n.iter().map(|f| f.max(0.0)).sum();
    if !(total > 0.0) || !m_z_nm.is_finite() {
        return 0.0;
    }
    let lever: f64 = lambda_m
        .iter()
        .zip(fz_n.iter())
        .map(|(l, f)| f.max(0.0) / total * l.abs())
        .sum();
    if !(lever > 0.0) {
        return 0.0;
    }
    let f0 = m_z_nm.abs() / lever;
    for ((o, &l), &fz) in out_n.iter_mut().zip(lambda_m.iter()).zip(fz_n.iter()) {
        let s = m_z_nm * l;
        let sign = if s > 0.0 {
            1.0
        } else if s < 0.0 {
            -1.0
        } else {
            0.0
        };
        *o = sign * fz.max(0.0) / total * f0;
    }
    f0
}

/// The instability coefficient p = p1 p2 p3 of paper eq. (27) (SPEC §5) and its factors \[–\].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Instability {
    /// p1 = min(1, c1 u³) with c1 = 1 / u_top³.
    pub p1: f64,
    /// p2 = 1 / (1 + exp(−c2 (|Δβ| − d2))).
    pub p2: f64,
    /// p3 = 1 / (1 + exp(−c3 (|Δr| − d3))).
    pub p3: f64,
    /// p = p1 p2 p3.
    pub p: f64,
}

/// Constants of the safety reduction (SPEC §5, eq. (27)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyParams {
    /// Speed at which p1 reaches 1 \[m/s\]; c1 = 1 / u_top³.
    pub top_speed_mps: f64,
    /// Steepness of p2 \[1/rad\].
    pub c2_per_rad: f64,
    /// Sideslip-error threshold of p2 \[rad\].
    pub d2_rad: f64,
    /// Steepness of p3 \[s/rad\].
    pub c3_s_per_rad: f64,
    /// Yaw-rate-error threshold of p3 \[rad/s\].
    pub d3_rad_s: f64,
}

impl Default for SafetyParams {
    /// u_top = 120 km/h (the top of the speed universe); p2 centred on a 2° sideslip error and
    /// p3 on a 0.1 rad/s (≈ 5.7°/s) yaw-rate error, each rising from 10 % to 90 % over about a
    /// quarter of its threshold, so calm driving gives p ≈ 0 and a clearly lost vehicle p ≈ p1.
    fn default() -> Self {
        let d2 = 2.0_f64.to_radians();
        let d3 = 0.1;
        // 10 %–90 % width of a logistic is 2 ln 9 / c ≈ 4.39 / c; make it d/4.
        Self {
            top_speed_mps: 120.0 / 3.6,
            c2_per_rad: 4.39 / (0.25 * d2),
            d2_rad: d2,
            c3_s_per_rad: 4.39 / (0.25 * d3),
            d3_rad_s: d3,
        }
    }
}

impl SafetyParams {
    /// Whether every constant is finite and positive.
    pub fn is_valid(&self) -> bool {
        [
            self.top_speed_mps,
            self.c2_per_rad,
            self.d2_rad,
            self.c3_s_per_rad,
            self.d3_rad_s,
        ]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0)
    }

    /// p1, p2, p3 and p for speed u \[m/s\] and the errors Δβ \[rad\], Δr \[rad/s\] (eq. (27)).
    pub fn instability(&self, u_mps: f64, d_beta_rad: f64, d_r_rad_s: f64) -> Instability {
        let x = u_mps.abs() / self.top_speed_mps;
        let p1 = 1.0f64.min(x * x * x);
        let sig = |c: f64, e: f64, d: f64| 1.0 / (1.0 + libm::exp(-c * (e.abs() - d)));
        let p2 = sig(self.c2_per_rad, d_beta_rad, self.d2_rad);
        let p3 = sig(self.c3_s_per_rad, d_r_rad_s, self.d3_rad_s);
        let ok = |v: f64| if v.is_finite() { v } else { 0.0 };
        let (p1, p2, p3) = (ok(p1), ok(p2), ok(p3));
        Instability {
            p1,
            p2,
            p3,
            p: p1 * p2 * p3,
        }
    }
}

/// F_x,max = Σ sqrt(max(0, (μ_j F_z,j)² − F_y,j²)) \[N\] (eq. (26)): the longitudinal force the
/// tires have left.
pub fn longitudinal_capacity(mu: &[f64], fz_n: &[f64], fy_n: &[f64]) -> f64 {
    mu.iter()
        .zip(fz_n.iter())
        .zip(fy_n.iter())
        .map(|((m, fz), fy)| {
            let c = m * fz.max(0.0);
            libm::sqrt(0.0f64.max(c * c - fy * fy))
        })
        .sum()
}

/// Splits a total reduction ΔF_b \[N\] over the wheels without adding yaw moment (SPEC §5):
/// the groups λ ≥ 0 and λ < 0 take ΔF_+ and ΔF_− with ΔF_+ + ΔF_− = ΔF_b and
/// ΔF_+ Λ_+ + ΔF_− Λ_− = 0 (Λ the load-weighted mean lever of a group), shared by load inside
/// each group. Writes ΔF_b,j \[N\] and returns the reduction actually applied \[N\]: 0 when no
/// yaw-free split exists (one group has no load and a non-zero lever).
pub fn safety_reduction(
    delta_f_b_n: f64,
    lambda_m: &[f64],
    fz_n: &[f64],
    out_n: &mut [f64],
) -> f64 {
    for o in out_n.iter_mut() {
        *o = 0.0;
    }
    if !(delta_f_b_n.is_finite()) || delta_f_b_n == 0.0 {
        return 0.0;
    }
    let (mut wp, mut wm, mut mp, mut mm) = (0.0, 0.0, 0.0, 0.0);
    for (&l, &f) in lambda_m.iter().zip(fz_n.iter()) {
        let f = f.max(0.0);
        if l >= 0.0 {
            wp += f;
            mp += f * l;
        } else {
            wm += f;
            mm += f * l;
        }
    }
    if !(wp + wm > 0.0) {
        return 0.0;
    }
    let lp = if wp > 0.0 { mp / wp } else { 0.0 };
    let lm = if wm > 0.0 { mm / wm } else { 0.0 };
    let denom = lp - lm; // ≥ 0 because Λ_+ ≥ 0 > Λ_−
    let (fp, fm) = if denom > 1e-12 * (lp.abs() + lm.abs() + 1e-300) && denom > 0.0 {
        if wp > 0.0 && wm > 0.0 {
            (-delta_f_b_n * lm / denom, delta_f_b_n * lp / denom)
        } else {
            // One group is empty but the other has a lever: any reduction would yaw.
            return 0.0;
        }
    } else {
        // Every lever is zero: share by load over all wheels.
        let w = wp + wm;
        (delta_f_b_n * wp / w, delta_f_b_n * wm / w)
    };
    for ((o, &l), &f) in out_n.iter_mut().zip(lambda_m.iter()).zip(fz_n.iter()) {
        let f = f.max(0.0);
        *o = if l >= 0.0 {
            if wp > 0.0 {
                fp * f / wp
            } else {
                0.0
            }
        } else if wm > 0.0 {
            fm * f / wm
        } else {
            0.0
        };
    }
    delta_f_b_n
}

/// An in-wheel motor's torque–speed envelope and its hub reducer (SPEC §5 "Actuator limits",
/// paper Section 3.4): constant torque up to the base speed, then constant power, zero above
/// the maximum speed. The same envelope holds in regeneration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorEnvelope {
    /// Peak motor-shaft torque \[N·m\].
    pub peak_torque_nm: f64,
    /// Motor speed where constant torque gives way to constant power \[rad/s\].
    pub base_speed_rad_s: f64,
    /// Motor speed above which no torque is available \[rad/s\] (may be +∞).
    pub max_speed_rad_s: f64,
    /// Reducer ratio motor speed / wheel speed \[–\] (≥ 1 for a reduction).
    pub reducer_ratio: f64,
    /// Reducer efficiency (0, 1] \[–\].
    pub reducer_efficiency: f64,
}

impl MotorEnvelope {
    /// Whether the data make a usable envelope.
    pub fn is_valid(&self) -> bool {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        pos(self.peak_torque_nm)
            && pos(self.base_speed_rad_s)
            && self.max_speed_rad_s >= self.base_speed_rad_s
            && pos(self.reducer_ratio)
            && pos(self.reducer_efficiency)
            && self.reducer_efficiency <= 1.0
    }

    /// Largest wheel torque magnitude \[N·m\] at wheel spin speed ω \[rad/s\] (either sign).
    /// Non-finite ω gives the value at the maximum speed (the least the motor can do).
    pub fn wheel_torque_limit_nm(&self, wheel_speed_rad_s: f64) -> f64 {
        let wm = if wheel_speed_rad_s.is_finite() {
            wheel_speed_rad_s.abs() * self.reducer_ratio
        } else {
            self.max_speed_rad_s
        };
        let tm = if wm <= self.base_speed_rad_s {
            self.peak_torque_nm
        } else if wm <= self.max_speed_rad_s {
            self.peak_torque_nm * self.base_speed_rad_s / wm
        } else {
            0.0
        };
        let t = tm * self.reducer_ratio * self.reducer_efficiency;
        if t.is_finite() {
            t
        } else {
            0.0
        }
    }
}

/// Wheel-slip PID settings (SPEC §5 "Wheel-slip control"). The PID output is the fraction of
/// the commanded torque that is cut, in \[0, 1\], so the gains do not depend on the vehicle's
/// size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipControlParams {
    /// Whether slip control acts at all.
    pub enabled: bool,
    /// Proportional gain \[cut fraction per unit slip excess\].
    pub kp: f64,
    /// Integral gain \[cut fraction per (unit slip excess · s)\].
    pub ki: f64,
    /// Derivative gain \[cut fraction · s per unit slip excess\].
    pub kd: f64,
    /// Slip target at `mu_low` \[–\].
    pub target_at_mu_low: f64,
    /// Slip target at `mu_high` \[–\].
    pub target_at_mu_high: f64,
    /// Friction coefficient where the low target applies \[–\] (lower μ also uses it).
    pub mu_low: f64,
    /// Friction coefficient where the high target applies \[–\] (higher μ also uses it).
    pub mu_high: f64,
    /// ε in κ = (ω r − v_x) / max(|ω r|, |v_x|, ε) \[m/s\]: keeps κ finite near standstill.
    pub min_speed_mps: f64,
}

impl Default for SlipControlParams {
    /// Targets 0.06 at μ = 0.2 to 0.12 at μ = 1 (the peak of a typical μ–slip curve moves to
    /// smaller slip on slippery roads); kp = 5 cuts half the torque at 0.1 above the target,
    /// ki = 50 /s removes a standing excess in about 0.1 s, no derivative (κ is noisy).
    fn default() -> Self {
        Self {
            enabled: true,
            kp: 5.0,
            ki: 50.0,
            kd: 0.0,
            target_at_mu_low: 0.06,
            target_at_mu_high: 0.12,
            mu_low: 0.2,
            mu_high: 1.0,
            min_speed_mps: 0.5,
        }
    }
}

impl SlipControlParams {
    /// Whether the gains and targets are usable.
    pub fn is_valid(&self) -> bool {
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        nonneg(self.kp)
            && nonneg(self.ki)
            && nonneg(self.kd)
            && self.target_at_mu_low.is_finite()
            && self.target_at_mu_low > 0.0
            && self.target_at_mu_high.is_finite()
            && self.target_at_mu_high > 0.0
            && self.mu_low.is_finite()
            && self.mu_high.is_finite()
            && self.mu_high > self.mu_low
            && self.min_speed_mps.is_finite()
            && self.min_speed_mps > 0.0
    }

    /// Slip target \[–\] for road friction μ \[–\], linear between the two points.
    pub fn target(&self, mu: f64) -> f64 {
        let s = ((mu - self.mu_low) / (self.mu_high - self.mu_low)).clamp(0.0, 1.0);
        let s = if s.is_nan() { 0.0 } else { s };
        self.target_at_mu_low + s * (self.target_at_mu_high - self.target_at_mu_low)
    }

    /// Controller slip ratio κ = (ω r − v_x) / max(|ω r|, |v_x|, ε) \[–\] (SPEC §5).
    pub fn slip(&self, wheel_speed_rad_s: f64, radius_m: f64, v_x_mps: f64) -> f64 {
        let vw = wheel_speed_rad_s * radius_m;
        let den = vw.abs().max(v_x_mps.abs()).max(self.min_speed_mps);
        (vw - v_x_mps) / den
    }
}

/// The state of one wheel's slip PID.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SlipPid {
    integral: f64,
    previous_error: f64,
}

impl SlipPid {
    /// Clears the integrator and the derivative memory.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// One PID step. `excess` = |κ| − target in the torque's direction \[–\] (positive: slipping
    /// too much), `dt_s` the sample time \[s\]. Returns the cut fraction in \[0, 1\]. Anti-windup:
    /// the integrator is clamped to \[0, 1\] and frozen while the output is saturated in the
    /// direction the error pushes.
    pub fn step(&mut self, p: &SlipControlParams, excess: f64, dt_s: f64) -> f64 {
        let e = if excess.is_finite() { excess } else { 0.0 };
        let de = (e - self.previous_error) / dt_s;
        self.previous_error = e;
        let raw = p.kp * e + self.integral + p.kd * de;
        let saturated_high = raw >= 1.0 && e > 0.0;
        let saturated_low = raw <= 0.0 && e < 0.0;
        if !saturated_high && !saturated_low {
            self.integral = (self.integral + p.ki * e * dt_s).clamp(0.0, 1.0);
        }
        if !self.integral.is_finite() {
            self.integral = 0.0;
        }
        let out = p.kp * e + self.integral + p.kd * de;
        if out.is_finite() {
            out.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_shape() {
        let m = MotorEnvelope {
            peak_torque_nm: 1000.0,
            base_speed_rad_s: 100.0,
            max_speed_rad_s: 800.0,
            reducer_ratio: 10.0,
            reducer_efficiency: 0.9,
        };
        assert_eq!(m.wheel_torque_limit_nm(0.0), 9000.0);
        assert_eq!(m.wheel_torque_limit_nm(-10.0), 9000.0);
        assert!((m.wheel_torque_limit_nm(20.0) - 4500.0).abs() < 1e-9);
        assert_eq!(m.wheel_torque_limit_nm(100.0), 0.0);
        assert_eq!(m.wheel_torque_limit_nm(f64::NAN), 9000.0 * 100.0 / 800.0);
    }

    #[test]
    fn pid_cuts_and_recovers() {
        let p = SlipControlParams::default();
        let mut pid = SlipPid::default();
        let mut cut = 0.0;
        for _ in 0..1000 {
            cut = pid.step(&p, 0.3, 0.001);
        }
        assert_eq!(cut, 1.0);
        // Anti-windup: integrator did not run away, so recovery is immediate once slip drops.
        for _ in 0..100 {
            cut = pid.step(&p, -0.05, 0.001);
        }
        assert_eq!(cut, 0.0);
    }

    #[test]
    fn lever_arm_signs() {
        // Right wheel (y < 0), straight: more drive there turns left (M_z > 0).
        assert!(lever_arm(2.0, -1.0, 0.0, 1.0) > 0.0);
        // Left front wheel steered 30° left: x tan δ > y, the arm turns positive.
        let d = 30f64.to_radians();
        assert!(lever_arm(5.0, 1.45, d.sin(), d.cos()) > 0.0);
    }
}
