//! The UA tire of ADAMS: Gim & Nikravesh's analytical brush model with combined slip.
//!
//! Sources: G. Gim and P. E. Nikravesh, "An analytical model of pneumatic tyres for vehicle
//! dynamic simulations", Int. J. Vehicle Design 11 (1990) 589–618 (pure slips) and 12 (1991)
//! 19–39 (comprehensive slips); the ADAMS "UA tire" uses the same parameters (CSLIP, CALPHA,
//! CGAMMA, UMIN, UMAX). The derivation below is ours, in ISO signs.
//!
//! # Slips
//!
//! Gim bounds both slip ratios by normalising the sliding velocity with the larger of the
//! wheel-centre speed and the tread speed, max(|ω r|, |V_x|). With the plant's κ
//! (ω r = V_x (1 + κ) moving forwards) that is n = max(|1 + κ|, 1) and
//!
//! - longitudinal slip ratio S_s = κ / n (braking: S_s = κ ∈ \[−1, 0\]; driving:
//!   S_s = κ / (1 + κ) ∈ [0, 1)), limited to ±1;
//! - lateral slip ratio S_α = tan α / n (braking: tan α; driving: (1 − S_s) tan α);
//! - comprehensive slip S = min(1, √(S_s² + S_α²)).
//!
//! Rolling backwards, the state is mirrored first (crate doc), so the same formulas hold.
//!
//! # Friction
//!
//! The friction coefficient falls linearly with comprehensive slip (Gim; ADAMS UA):
//! μ(S) = UMAX − (UMAX − UMIN)·S, scaled by μ_road / μ₀, where μ₀ is the peak of the tire's
//! own pure-lateral curve at the rated load (below UMAX, since μ falls before the patch
//! slides entirely; [`pure_lateral_peak`]). So on a road of friction μ_road the tire's peak
//! lateral force at the rated load is μ_road·F_z, the same meaning μ has for the Magic
//! Formula and for the controller (see [`crate::TireInput::mu`]).
//!
//! # Brush with parabolic pressure
//!
//! Let u ∈ \[0, 1\] run from the leading edge (u = 0) to the trailing edge (u = 1) of a contact
//! patch of length 2a. The pressure is parabolic, q(u) = 6 F_z u (1 − u) per unit u (it
//! integrates to F_z). A tread element entering at the leading edge sticks to the road and
//! its deflection grows linearly with the distance it has travelled: the elastic shear
//! force per unit u is e(u) = 2u·E with
//!
//!   E = (C_s S_s, C_α S_α − C_γ γ)
//!
//! so that a patch that sticks everywhere produces ∫₀¹ 2u du·E = E: the stiffnesses C_s,
//! C_α are exactly the slopes at zero slip. (Camber adds the thrust −C_γ γ to the lateral
//! deformation as an equivalent slip, Gim's camber term to first order.)
//!
//! **Camber sign.** C_γ (CGAMMA) is a magnitude, ≥ 0 for a real tire. With the ISO
//! inclination γ (> 0 when the wheel top leans toward −y, crate doc) a leaning tire pushes
//! toward the side it leans to, so at zero slip F_y ≈ −C_γ γ (SPEC §1). ADAMS writes the
//! UA camber term as +C_γ γ because its tire axes are SAE (y to the right, γ > 0 leaning
//! right); copied into ISO axes that sign would give camber thrust away from the lean.
//! Through the equivalent slip the camber thrust also shares the slip angle's pneumatic
//! trail: the aligning moment it adds is −t·ΔF_y (t > 0, the force acting behind the
//! contact centre), the same ISO relation as for a slip angle. The model has no overturning
//! moment M_x. The element sticks
//! while |e(u)| ≤ μ q(u), i.e. 2u|E| ≤ 6 μ F_z u (1 − u): up to the break-away point
//!
//!   u = l, l = max(0, 1 − |E| / (3 μ F_z))       (normalised adhesion length)
//!
//! Behind it the element slides and transmits μ q(u) in the sliding direction d, the unit
//! vector of (S_s, S_α) (the direction of the slip velocity; with no slip at all, the
//! direction of E). Integrating:
//!
//! - adhesion force: ∫₀ˡ 2u du·E = l²·E;
//! - sliding force: μ F_z ∫ₗ¹ 6u(1 − u) du·d = μ F_z (1 − 3l² + 2l³)·d;
//!
//!   **F = l²·E + μ F_z (1 − 3l² + 2l³)·d.**
//!
//! With |E| = 3 μ F_z (1 − l) while l > 0, the two magnitudes add up to μ F_z (1 − l³), so
//! by the triangle inequality |F| ≤ μ(S) F_z ≤ μ_peak F_z for every slip: the model stays
//! inside its friction circle by construction, and at full sliding (l = 0) |F| = μ(S) F_z
//! exactly. In pure lateral slip (S_s = 0, γ = 0) E and d are both along y, and with
//! H = l = 1 − C_α |tan α| / (3 μ F_z) the lateral force is F_y = sgn(α) μ F_z (1 − H³):
//! the Fiala formula ([`crate::fiala`]). Near zero slip F ≈ E (since 1 − l³ ≈ 3(1 − l)).
//!
//! # Aligning moment
//!
//! The element at u sits at x = a (1 − 2u) ahead of the patch centre, and its lateral force
//! contributes x·f_y to M_z (z up). Integrating the two parts:
//!
//! - adhesion: a·E_y ∫₀ˡ 2u (1 − 2u) du = a·E_y·(l² − 4l³/3);
//! - sliding: a μ F_z d_y ∫ₗ¹ 6u(1 − u)(1 − 2u) du = −3 a μ F_z d_y l² (1 − l)².
//!
//! In pure lateral slip this is M_z = −a μ F_z (1 − H) H³ sgn(α), Fiala's moment with
//! a = 2·R2. The moment of F_x about the laterally deflected tread (Gim's second M_z term)
//! is left out: it needs the carcass lateral stiffness, which the UA parameters do not give.
//!
//! The half contact length a is `contact_half_length_m` if given, else the chord of the
//! unloaded circle at the static deflection δ = F_z / k_z: a = √(2 R δ − δ²).
//!
//! # Load dependence
//!
//! ADAMS takes CSLIP and CALPHA constant. Here they are the values at the rated load F_z0,
//! with C(F_z) = C(F_z0) (F_z / F_z0)^e; the exponents default to 0 (ADAMS). An exponent
//! between 0 and 1 gives a cornering stiffness that grows less than the load (degressive),
//! as measured tires do; CGAMMA scales like CALPHA.

use crate::fiala::exponent;
use crate::{
    input_ok, positive, tan_alpha, TireError, TireEvaluation, TireForces, TireInput, TireModel,
    TireProperties,
};
use serde::Deserialize;

/// UA tire parameters (ADAMS names, lower case) \[SI\].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UaTire {
    /// Carcass and rolling data.
    #[serde(flatten)]
    pub properties: TireProperties,
    /// CSLIP: longitudinal slip stiffness ∂F_x/∂S_s at zero slip and the rated load \[N\].
    pub cslip: f64,
    /// CALPHA: cornering stiffness ∂F_y/∂α at zero slip and the rated load \[N/rad\].
    pub calpha: f64,
    /// CGAMMA: camber stiffness at zero slip and the rated load, as a magnitude (≥ 0 for a
    /// real tire) \[N/rad\]. With ISO inclination γ (> 0 top toward −y) the camber thrust
    /// is F_y ≈ −CGAMMA·γ: ∂F_y/∂γ = −CGAMMA (module doc, "Camber sign"; ADAMS writes
    /// +CGAMMA·γ in its SAE axes).
    #[serde(default)]
    pub cgamma: f64,
    /// UMIN: friction coefficient at comprehensive slip 1 (full sliding) \[–\].
    pub umin: f64,
    /// UMAX: friction coefficient at zero slip \[–\].
    pub umax: f64,
    /// Exponent e of C_s(F_z) = CSLIP·(F_z/F_z0)^e \[–\]; default 0 (ADAMS: constant).
    #[serde(default)]
    pub cslip_load_exponent: f64,
    /// Exponent e of C_α(F_z) = CALPHA·(F_z/F_z0)^e (and of CGAMMA) \[–\]; default 0 (ADAMS:
    /// constant).
    #[serde(default)]
    pub calpha_load_exponent: f64,
    /// Half length of the contact patch for the aligning moment \[m\]; default: the chord of
    /// the unloaded radius at the static deflection (module doc).
    #[serde(default)]
    pub contact_half_length_m: Option<f64>,
    /// μ₀ (module doc), computed by [`UaTire::prepared`]; 0 until then (UMAX is used).
    #[serde(skip)]
    mu_nominal: f64,
    /// Reciprocals for the evaluation, computed by [`UaTire::prepared`].
    #[serde(skip)]
    inv: Reciprocals,
}

/// Reciprocals of parameters, each with the value it was taken of, so that a parameter
/// changed after [`UaTire::prepared`] is divided by again instead of using a stale value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Reciprocals {
    rated_load_n: f64,
    inv_rated_load: f64,
    vertical_stiffness: f64,
    inv_vertical_stiffness: f64,
    /// 1/μ₀ (0 until prepared: μ₀ = UMAX is divided by).
    inv_mu_nominal: f64,
}

/// Peak of the brush model's pure-lateral friction μ(t)·(1 − H³), H = max(0, 1 − C t /
/// (3 μ(t) F_z)), μ(t) = UMAX − (UMAX − UMIN)·min(t, 1), over t = tan α ≥ 0, with C the
/// cornering stiffness at load F_z \[–\]. Shared by the UA and Fiala models (their pure
/// lateral curves are the same). A scan then a golden-section refinement: the function is
/// unimodal on the bracket found.
pub fn pure_lateral_peak(c_alpha: f64, fz: f64, umax: f64, umin: f64) -> f64 {
    let f = |t: f64| {
        let mu = umax - (umax - umin) * t.min(1.0);
        let h = (1.0 - c_alpha * t / (3.0 * mu * fz)).max(0.0);
        mu * (1.0 - h * h * h)
    };
    // Full sliding at constant μ is reached at t = 3 UMAX F_z / C; beyond t = 1 μ is
    // constant, so the peak lies below max of both.
    let t_end = (3.0 * umax * fz / c_alpha).max(1.0) * 1.01;
    const N: usize = 400;
    let mut best = (0.0, 0usize);
    for i in 1..=N {
        let v = f(t_end * i as f64 / N as f64);
        if v > best.0 {
            best = (v, i);
        }
    }
    let (mut lo, mut hi) = (
        t_end * (best.1 as f64 - 1.0) / N as f64,
        t_end * ((best.1 + 1).min(N) as f64) / N as f64,
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(a) > f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    f(0.5 * (lo + hi)).max(best.0)
}

impl UaTire {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), TireError> {
        self.properties.validate()?;
        positive("cslip", self.cslip)?;
        positive("calpha", self.calpha)?;
        // A magnitude: the ISO sign of the camber thrust is in the formula (module doc).
        if !(self.cgamma.is_finite() && self.cgamma >= 0.0) {
            return Err(TireError::Invalid {
                field: "cgamma".into(),
                message: format!(
                    "must be finite and ≥ 0 (a magnitude: F_y ≈ −cgamma·γ in ISO axes), is {}",
                    self.cgamma
                ),
            });
        }
        positive("umin", self.umin)?;
        positive("umax", self.umax)?;
        if self.umin > self.umax {
            return Err(TireError::Invalid {
                field: "umin".into(),
                message: format!("UMIN {} must not exceed UMAX {}", self.umin, self.umax),
            });
        }
        exponent("cslip_load_exponent", self.cslip_load_exponent)?;
        exponent("calpha_load_exponent", self.calpha_load_exponent)?;
        if let Some(a) = self.contact_half_length_m {
            positive("contact_half_length_m", a)?;
        }
        Ok(())
    }

    /// The tire with μ₀ computed (module doc); [`crate::TireSpec::build`] calls it.
    pub fn prepared(mut self) -> Self {
        let fz0 = self.properties.rated_load_n;
        let kz = self.properties.vertical_stiffness_n_per_m;
        self.inv = Reciprocals {
            rated_load_n: fz0,
            inv_rated_load: 1.0 / fz0,
            vertical_stiffness: kz,
            inv_vertical_stiffness: 1.0 / kz,
            inv_mu_nominal: 0.0,
        };
        self.mu_nominal =
            pure_lateral_peak(self.cornering_stiffness(fz0), fz0, self.umax, self.umin);
        self.inv.inv_mu_nominal = 1.0 / self.mu_nominal;
        self
    }

    /// F_z / F_z0.
    #[inline]
    fn load_ratio(&self, fz: f64) -> f64 {
        if self.inv.rated_load_n == self.properties.rated_load_n {
            fz * self.inv.inv_rated_load
        } else {
            fz / self.properties.rated_load_n
        }
    }

    /// F_z / k_z.
    #[inline]
    fn static_deflection(&self, fz: f64) -> f64 {
        let kz = self.properties.vertical_stiffness_n_per_m;
        if self.inv.vertical_stiffness == kz {
            fz * self.inv.inv_vertical_stiffness
        } else {
            fz / kz
        }
    }

    /// μ_road / μ₀.
    #[inline]
    fn friction_scale(&self, mu: f64) -> f64 {
        if self.inv.inv_mu_nominal > 0.0 {
            mu * self.inv.inv_mu_nominal
        } else {
            mu / self.mu_nominal()
        }
    }

    /// μ₀: the peak of the pure-lateral curve at the rated load with the file's UMAX, UMIN
    /// (module doc) \[–\].
    pub fn mu_nominal(&self) -> f64 {
        self.friction_law().nominal()
    }

    /// Radius of the friction circle on a road of friction `mu` \[–\]: the scaled UMAX.
    pub fn peak_mu(&self, mu: f64) -> f64 {
        self.friction_law().peak(mu)
    }

    /// Friction coefficient at comprehensive slip `s` on road `mu` \[–\].
    #[inline]
    pub fn friction(&self, s: f64, mu: f64) -> f64 {
        self.friction_law().at(s, mu)
    }

    fn friction_law(&self) -> crate::FrictionLaw {
        crate::FrictionLaw {
            umin: self.umin,
            umax: self.umax,
            mu_nominal: self.mu_nominal,
        }
    }

    /// Gim's slip ratios (S_s, S_α) for forward rolling \[–\] (module doc).
    #[inline]
    pub fn slip_ratios(kappa: f64, alpha_rad: f64) -> (f64, f64) {
        let n = (1.0 + kappa).abs().max(1.0);
        ((kappa / n).clamp(-1.0, 1.0), tan_alpha(alpha_rad) / n)
    }

    /// Half contact length at load `fz_n` \[m\].
    #[inline]
    pub fn contact_half_length(&self, fz_n: f64) -> f64 {
        match self.contact_half_length_m {
            Some(a) => a,
            None => {
                let r = self.properties.unloaded_radius_m;
                let d = self.static_deflection(fz_n).clamp(0.0, r);
                (d * (2.0 * r - d)).sqrt()
            }
        }
    }

    /// Camber stiffness C_γ at load `fz_n`, a magnitude: ∂F_y/∂γ = −C_γ at zero slip
    /// (ISO γ, module doc) \[N/rad\].
    pub fn camber_stiffness(&self, fz_n: f64) -> f64 {
        self.stiffnesses(fz_n).2
    }
}

/// Bound on the slip ratios inside the formulas: far past full sliding, small enough that
/// squares of stiffness × slip stay finite.
const SLIP_MAX: f64 = 1e100;

impl UaTire {
    /// (C_s, C_α, C_γ) at load `fz` \[N, N/rad, N/rad\]: the load laws of
    /// [`TireModel::slip_stiffness`], [`TireModel::cornering_stiffness`] and
    /// [`UaTire::camber_stiffness`] with one logarithm shared between them.
    #[inline]
    fn stiffnesses(&self, fz: f64) -> (f64, f64, f64) {
        if fz.is_nan() || fz <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (es, ea) = (self.cslip_load_exponent, self.calpha_load_exponent);
        if es == 0.0 && ea == 0.0 {
            return (self.cslip, self.calpha, self.cgamma);
        }
        let ln_r = self.load_ratio(fz).ln();
        let fs = if es == 0.0 { 1.0 } else { (es * ln_r).exp() };
        let fa = if ea == 0.0 { 1.0 } else { (ea * ln_r).exp() };
        (self.cslip * fs, self.calpha * fa, self.cgamma * fa)
    }

    /// (C_s, C_α, C_γ) at load `fz_n` \[N, N/rad, N/rad\]: the load laws of
    /// [`TireModel::slip_stiffness`], [`TireModel::cornering_stiffness`] and
    /// [`UaTire::camber_stiffness`], bit for bit. With
    /// [`UaTire::forces_and_stiffness_with`] it splits
    /// [`TireModel::forces_and_stiffness`] in two, so that a caller with many tires can take
    /// the load laws of all of them first (short independent iterations overlap on an
    /// out-of-order processor).
    #[inline]
    pub fn load_stiffnesses(&self, fz_n: f64) -> (f64, f64, f64) {
        self.stiffnesses(fz_n)
    }

    /// [`TireModel::forces_and_stiffness`] given the stiffnesses `stiffnesses` =
    /// [`UaTire::load_stiffnesses`]`(input.fz_n)`; the same result bit for bit.
    #[inline]
    pub fn forces_and_stiffness_with(
        &self,
        input: &TireInput,
        tan_alpha: f64,
        stiffnesses: (f64, f64, f64),
    ) -> TireEvaluation {
        self.eval_with(input, tan_alpha, stiffnesses)
    }

    /// Forces and stiffnesses at `input` with tan α = `ta` (module doc).
    #[inline]
    fn eval(&self, input: &TireInput, ta: f64) -> TireEvaluation {
        self.eval_with(input, ta, self.stiffnesses(input.fz_n))
    }

    /// [`UaTire::eval`] with the stiffnesses at `input.fz_n` given.
    #[inline(always)]
    fn eval_with(
        &self,
        input: &TireInput,
        ta: f64,
        (cs, ca, cg): (f64, f64, f64),
    ) -> TireEvaluation {
        let fz = input.fz_n;
        let none = TireEvaluation {
            forces: TireForces::default(),
            cornering_stiffness: ca,
            slip_stiffness: cs,
        };
        if !input_ok(input) || ta.is_nan() {
            return none;
        }
        let reverse = input.vx_mps < 0.0;
        let kappa = if reverse { -input.kappa } else { input.kappa };
        // With g = |(κ, tan α)| and n = max(|1 + κ|, 1): S_s = κ/n, S_α = tan α/n, S = g/n
        // and the sliding direction d = (κ, tan α)/g, so one division 1/(n g) gives both
        // 1/n and 1/g. Exact unless the slip ratio is limited (κ < −1) or there is no slip.
        let g2 = kappa * kappa + ta * ta;
        if !(kappa >= -1.0 && g2 > 1e-300 && g2 < 1e200) {
            return self.eval_general(input, ta, kappa, reverse, cs, ca, cg, none);
        }
        let g = g2.sqrt();
        let n = (1.0 + kappa).abs().max(1.0);
        let inv_ng = 1.0 / (n * g);
        let inv_n = g * inv_ng;
        let inv_g = n * inv_ng;
        let ss = kappa * inv_n;
        let sa = ta * inv_n;
        let s_mag = g * inv_n;
        let mu_fz = self.friction_fast(s_mag.min(1.0), input.mu) * fz;
        let ex = cs * ss;
        // ISO camber thrust −C_γ γ (module doc, "Camber sign").
        let ey = ca * sa - cg * input.gamma_rad;
        let e_mag = (ex * ex + ey * ey).sqrt();
        if e_mag.is_nan() || e_mag <= 0.0 {
            return none;
        }
        let direction = (kappa * inv_g, ta * inv_g);
        self.brush(fz, mu_fz, (ex, ey), e_mag, direction, reverse, (cs, ca))
    }

    /// Gim's brush forces (module doc) from the deformation (e_x, e_y) with magnitude
    /// `e_mag` > 0, the friction force μF_z and the unit sliding direction (d_x, d_y).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn brush(
        &self,
        fz: f64,
        mu_fz: f64,
        (ex, ey): (f64, f64),
        e_mag: f64,
        (dx, dy): (f64, f64),
        reverse: bool,
        (cs, ca): (f64, f64),
    ) -> TireEvaluation {
        // Normalised adhesion length (module doc).
        let l = (1.0 - e_mag / (3.0 * mu_fz)).max(0.0);
        let l2 = l * l;
        let sliding = mu_fz * (1.0 - 3.0 * l2 + 2.0 * l2 * l);
        let fx = l2 * ex + sliding * dx;
        let fy = l2 * ey + sliding * dy;
        let a = self.contact_half_length(fz);
        let one_l = 1.0 - l;
        let mz = a * (ey * (l2 - 4.0 / 3.0 * l2 * l) - 3.0 * mu_fz * dy * l2 * one_l * one_l);
        TireEvaluation {
            forces: crate::in_rolling_direction(reverse, fx, fy, mz),
            cornering_stiffness: ca,
            slip_stiffness: cs,
        }
    }

    /// [`UaTire::friction`] with the reciprocal of μ₀.
    #[inline]
    fn friction_fast(&self, s: f64, mu: f64) -> f64 {
        self.friction_scale(mu) * (self.umax - (self.umax - self.umin) * s.clamp(0.0, 1.0))
    }

    /// [`UaTire::eval`] for every input: no slip at all, κ < −1 (the slip ratio limited),
    /// slips beyond 1e100.
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn eval_general(
        &self,
        input: &TireInput,
        ta: f64,
        kappa: f64,
        reverse: bool,
        cs: f64,
        ca: f64,
        cg: f64,
        none: TireEvaluation,
    ) -> TireEvaluation {
        let fz = input.fz_n;
        // Gim's slip ratios (S_s, S_α), as [`UaTire::slip_ratios`].
        let inv_n = 1.0 / (1.0 + kappa).abs().max(1.0);
        let ss = (kappa * inv_n).clamp(-1.0, 1.0);
        let sa = (ta * inv_n).clamp(-SLIP_MAX, SLIP_MAX);
        let s_mag = (ss * ss + sa * sa).sqrt();
        let mu_fz = self.friction_fast(s_mag.min(1.0), input.mu) * fz;
        let ex = cs * ss;
        // ISO camber thrust −C_γ γ (module doc, "Camber sign").
        let ey = ca * sa - cg * input.gamma_rad;
        let e_mag = (ex * ex + ey * ey).sqrt();
        if e_mag.is_nan() || e_mag <= 0.0 {
            return none;
        }
        // Sliding direction: the slip velocity; with no slip (camber alone), the deformation.
        let direction = if s_mag > 1e-300 {
            let inv = 1.0 / s_mag;
            (ss * inv, sa * inv)
        } else {
            let inv = 1.0 / e_mag;
            (ex * inv, ey * inv)
        };
        self.brush(fz, mu_fz, (ex, ey), e_mag, direction, reverse, (cs, ca))
    }
}

impl TireModel for UaTire {
    fn forces(&self, input: &TireInput) -> TireForces {
        if !input_ok(input) {
            return TireForces::default();
        }
        self.eval(input, tan_alpha(input.alpha_rad)).forces
    }
    #[inline]
    fn forces_and_stiffness(&self, input: &TireInput, tan_alpha: f64) -> TireEvaluation {
        self.eval(input, tan_alpha)
    }
    fn cornering_stiffness(&self, fz_n: f64) -> f64 {
        self.stiffnesses(fz_n).1
    }
    fn slip_stiffness(&self, fz_n: f64) -> f64 {
        self.stiffnesses(fz_n).0
    }
    fn properties(&self) -> &TireProperties {
        &self.properties
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast path of the evaluation (one division for 1/n and 1/g) agrees with the
    /// general one to rounding wherever it is taken.
    #[test]
    fn fast_path_matches_the_general_evaluation() {
        let Some(crate::Tire::Ua(t)) = crate::builtin("heavy-ua") else {
            panic!("heavy-ua is a UA tire");
        };
        let mut worst = 0.0_f64;
        for &fz in &[1e3, 3e4, 5e4, 9e4] {
            for &kappa in &[-1.0, -0.3, -0.01, 0.0, 1e-6, 0.02, 0.3, 2.0, 50.0] {
                for &ta in &[-3.0_f64, -0.1, -1e-4, 0.0, 1e-7, 0.05, 0.8, 20.0] {
                    for &gamma in &[0.0, -0.02] {
                        for &mu in &[0.3, 0.9] {
                            let input = TireInput {
                                fz_n: fz,
                                kappa,
                                alpha_rad: ta.atan(),
                                gamma_rad: gamma,
                                vx_mps: 10.0,
                                mu,
                            };
                            let (cs, ca, cg) = t.stiffnesses(fz);
                            let none = TireEvaluation {
                                forces: TireForces::default(),
                                cornering_stiffness: ca,
                                slip_stiffness: cs,
                            };
                            let fast = t.eval(&input, ta).forces;
                            let general = t
                                .eval_general(&input, ta, kappa, false, cs, ca, cg, none)
                                .forces;
                            let scale = mu * fz;
                            for (a, b) in [
                                (fast.fx_n, general.fx_n),
                                (fast.fy_n, general.fy_n),
                                (fast.mz_nm, general.mz_nm),
                            ] {
                                let d = (a - b).abs() / scale;
                                assert!(d < 1e-13, "{input:?}: {a} vs {b}");
                                worst = worst.max(d);
                            }
                        }
                    }
                }
            }
        }
        println!("largest difference / (μ F_z): {worst:.2e}");
    }
}
