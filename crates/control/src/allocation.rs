//! The allocation stage of the lower level: from the driver's drive-force demand, the safety
//! reduction and the yaw moment M_z to each wheel's total longitudinal force F_x,j.
//!
//! Two strategies ([`Allocation`]):
//!
//! - [`Allocation::RuleBased`], the paper's rules (SPEC §5, eqs. (23)–(27)): equal (or
//!   load-proportional) initial shares, the yaw moment shared by vertical load with signs
//!   from the lever arms, the yaw-free safety reduction, then a clamp at the motor envelope.
//! - [`Allocation::Wls`], an optimal allocation: box-constrained weighted least squares
//!   (Härkegård 2002, see [`crate::wls`]) that realises the total drive force and M_z with
//!   every wheel inside its motor envelope and its friction limit, and optionally penalises
//!   the tires' friction power (wear).
//!
//! Both know each wheel's motor health ([`MotorHealth`]) and whether it is driven at all: a
//! wheel without a motor, a failed motor or one derated to zero carries no force; a stuck
//! motor is a known, fixed contribution; the other wheels take over the drive force and the
//! yaw moment.

use multiaxle_core::MAX_WHEELS;

use crate::lower::{
    initial_distribution, rule_based_distribution, safety_reduction, InitialDistribution,
};
use crate::wls::{self, ActiveSet, BoxWls, SolveStatus};

/// A wheel motor's health as the controller is told it. Fault detection is out of scope: the
/// caller (e.g. a scenario's fault events) says what failed and from when.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum MotorHealth {
    /// Full envelope.
    #[default]
    Healthy,
    /// No torque at all.
    Failed,
    /// The motor delivers this wheel torque \[N·m\] whatever is commanded (within its
    /// envelope): a known, fixed contribution.
    Stuck {
        /// The frozen wheel torque \[N·m\], + driving forward.
        torque_nm: f64,
    },
    /// The envelope scaled by `fraction` ∈ \[0, 1\] \[–\].
    Derated {
        /// Remaining fraction of the torque envelope \[–\].
        fraction: f64,
    },
}

impl MotorHealth {
    /// Whether the data are usable: a finite stuck torque, a fraction in \[0, 1\].
    pub fn is_valid(&self) -> bool {
        match *self {
            MotorHealth::Healthy | MotorHealth::Failed => true,
            MotorHealth::Stuck { torque_nm } => torque_nm.is_finite(),
            MotorHealth::Derated { fraction } => (0.0..=1.0).contains(&fraction),
        }
    }

    /// The share of the envelope the controller may command \[–\]: 1 healthy, the fraction
    /// when derated, 0 when failed or stuck (a stuck motor is not commandable) or invalid.
    pub fn availability(&self) -> f64 {
        match *self {
            MotorHealth::Healthy => 1.0,
            MotorHealth::Derated { fraction } if (0.0..=1.0).contains(&fraction) => fraction,
            _ => 0.0,
        }
    }
}

/// Which friction limit bounds a wheel's longitudinal force in the optimal allocation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForceBound {
    /// |F_x| ≤ min(F_motor, √((μ F_z)² − F_y²)): the motor envelope and what the friction
    /// ellipse leaves beside the measured lateral force.
    #[default]
    MotorAndEllipse,
    /// |F_x| ≤ min(F_motor, μ F_z): the motor and the whole grip (a wheel may trade lateral
    /// force for longitudinal force).
    MotorAndGrip,
    /// |F_x| ≤ F_motor only.
    Motor,
}

impl ForceBound {
    /// The bound \[N\] for a motor limit `motor_n` \[N\], road μ \[–\], vertical load `fz_n`
    /// \[N\] (negative counts as 0) and lateral force `fy_n` \[N\].
    pub fn force_n(self, motor_n: f64, mu: f64, fz_n: f64, fy_n: f64) -> f64 {
        let grip = mu * fz_n.max(0.0);
        match self {
            ForceBound::MotorAndEllipse => {
                motor_n.min(libm::sqrt((grip * grip - fy_n * fy_n).max(0.0)))
            }
            ForceBound::MotorAndGrip => motor_n.min(grip),
            ForceBound::Motor => motor_n,
        }
    }
}

/// Settings of the optimal allocation. The objective, in wheel forces F_j with each wheel's
/// box half-width c_j (the [`ForceBound`]), F_s = Σ c_j and M_s = Σ |λ_j| c_j over the
/// adjustable wheels, is
///
/// ```text
/// J = w_F ((Σ F_j − F_d) / F_s)² + w_M ((Σ λ_j F_j − M_z) / M_s)²
///   + ε Σ ((F_j − p_j) / c_j)²  +  w_W Σ P_j / Σ P̂_j
/// ```
///
/// F_d the driver's demand less the safety reduction, p_j = F_d' c_j / F_s the equal-
/// utilisation split (every wheel at the same fraction of its capacity), P_j ∝ F_j² |v_x,j| /
/// F_z,j the friction-power estimate and P̂_j the same at F_j = c_j (see
/// [`WlsSettings::wear_weight`]). Normalised this way, the weights are dimensionless and do
/// not depend on the vehicle's size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WlsSettings {
    /// w_F, weight of the normalised drive-force error \[–\].
    pub drive_force_weight: f64,
    /// w_M, weight of the normalised yaw-moment error \[–\].
    pub yaw_moment_weight: f64,
    /// ε, weight of the normalised deviation from the equal-utilisation split \[–\]; small, so
    /// that a feasible demand is met almost exactly (relative error ≈ m ε / w) and only the
    /// freedom left decides the split.
    pub effort_weight: f64,
    /// w_W, weight of the friction-power (wear) estimate \[–\]; 0 is the plain WLS.
    ///
    /// Model: a tire's friction power is F_x V_sx (SPEC §8). With a linear slip stiffness
    /// C_κ, κ ≈ F_x / C_κ and V_sx ≈ κ v_x, so P ≈ F_x² v_x / C_κ (the brush/linear-slip
    /// regime, e.g. Pacejka, *Tire and Vehicle Dynamics*, §3.2), and with C_κ ∝ F_z (the
    /// UA tires here scale it as F_z^0.9) P_j ∝ F_j² |v_x,j| / F_z,j. The unknown constant
    /// cancels in the normalisation by Σ P̂_j, the power with every wheel at its capacity.
    /// A small weight (10⁻³) already picks the least-power split among those that meet the
    /// demand; weights near w_F and w_M trade tracking for wear.
    pub wear_weight: f64,
    /// Friction limit of each wheel's box.
    pub bound: ForceBound,
    /// Iteration cap of the active-set solver (≥ 1).
    pub max_iterations: u32,
    /// A normalised residual (force error / F_s or yaw error / M_s) above this, with at least
    /// one wheel at its bound, counts as an infeasible demand and sets the saturation flag
    /// \[–\] (a residual with no bound active is the wear trade-off, not a lack of capacity).
    pub saturation_tolerance: f64,
}

impl Default for WlsSettings {
    /// w_F = 1, w_M = 10 (at the limit the yaw moment, i.e. stability, comes before the
    /// drive force), ε = 10⁻⁶, no wear term, motor ∩ friction ellipse, 64 iterations (four
    /// times the 16 wheels; warm-started solves take one to three), 10⁻³ tolerance.
    fn default() -> Self {
        Self {
            drive_force_weight: 1.0,
            yaw_moment_weight: 10.0,
            effort_weight: 1e-6,
            wear_weight: 0.0,
            bound: ForceBound::MotorAndEllipse,
            max_iterations: 64,
            saturation_tolerance: 1e-3,
        }
    }
}

impl WlsSettings {
    /// The defaults with a wear weight w_W \[–\] (the wear-aware allocation).
    pub fn wear_aware(wear_weight: f64) -> Self {
        Self {
            wear_weight,
            ..Self::default()
        }
    }

    /// Whether the settings are usable: positive finite weights (w_W ≥ 0), a cap ≥ 1 and a
    /// positive tolerance.
    pub fn is_valid(&self) -> bool {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        pos(self.drive_force_weight)
            && pos(self.yaw_moment_weight)
            && pos(self.effort_weight)
            && self.wear_weight.is_finite()
            && self.wear_weight >= 0.0
            && self.max_iterations >= 1
            && pos(self.saturation_tolerance)
    }
}

/// The allocation strategy. Each variant is dispatched in [`Allocation::allocate`]; the
/// controller around it stays the same.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Allocation {
    /// The paper's rules (23)–(27) (SPEC §5). With all motors healthy, bit-identical to the
    /// paper's scheme.
    #[default]
    RuleBased,
    /// Box-constrained weighted least squares; a wear weight > 0 makes it wear-aware.
    Wls(WlsSettings),
}

impl Allocation {
    /// The optimal allocation with default settings.
    pub fn wls() -> Self {
        Allocation::Wls(WlsSettings::default())
    }

    /// The wear-aware optimal allocation with wear weight w_W \[–\].
    pub fn wear_aware(wear_weight: f64) -> Self {
        Allocation::Wls(WlsSettings::wear_aware(wear_weight))
    }

    /// Whether the settings are usable.
    pub fn is_valid(&self) -> bool {
        match self {
            Allocation::RuleBased => true,
            Allocation::Wls(s) => s.is_valid(),
        }
    }
}

/// What the allocation stage sees, one entry per wheel in each slice (all of one length n).
#[derive(Clone, Copy, Debug)]
pub struct AllocationInput<'a> {
    /// The driver's total drive-force demand \[N\].
    pub drive_force_n: f64,
    /// The total safety reduction ΔF_b = p F_x,max wanted \[N\] (eq. (26)–(27)).
    pub safety_reduction_n: f64,
    /// Yaw moment to produce M_z \[N·m\].
    pub yaw_moment_nm: f64,
    /// How the rules share the demand before the yaw adjustment.
    pub initial_distribution: InitialDistribution,
    /// Signed lever arms λ_j \[m\].
    pub lever_arm_m: &'a [f64],
    /// Vertical loads F_z,j \[N\].
    pub normal_load_n: &'a [f64],
    /// Lateral tire forces F_y,j \[N\].
    pub lateral_force_n: &'a [f64],
    /// Road μ under each wheel \[–\].
    pub road_mu: &'a [f64],
    /// Longitudinal speed of each wheel's hub in its own heading \[m/s\] (wear estimate).
    pub wheel_speed_mps: &'a [f64],
    /// Commandable force limit \[N\]: the motor envelope at the wheel speed times the
    /// availability (0 for an undriven, failed or stuck wheel).
    pub motor_limit_n: &'a [f64],
    /// Availability a_j ∈ \[0, 1\] of each wheel's motor ([`MotorHealth::availability`]; 0
    /// for an undriven wheel).
    pub availability: &'a [f64],
    /// Availability by design: 1 for a driven wheel, 0 for an undriven one.
    pub design_availability: &'a [f64],
    /// Known force of a wheel that is not commandable (a stuck motor) \[N\]; 0 otherwise.
    pub fixed_force_n: &'a [f64],
}

impl AllocationInput<'_> {
    fn len(&self) -> usize {
        [
            self.lever_arm_m.len(),
            self.normal_load_n.len(),
            self.lateral_force_n.len(),
            self.road_mu.len(),
            self.wheel_speed_mps.len(),
            self.motor_limit_n.len(),
            self.availability.len(),
            self.design_availability.len(),
            self.fixed_force_n.len(),
        ]
        .iter()
        .fold(MAX_WHEELS, |a, &b| a.min(b))
    }

    /// Whether any wheel differs from its design (a fault) or carries a fixed force.
    fn any_fault(&self, n: usize) -> bool {
        (0..n).any(|j| {
            self.availability[j] != self.design_availability[j] || self.fixed_force_n[j] != 0.0
        })
    }
}

/// Per-wheel results of the allocation stage \[N\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationOutput {
    /// Initial share F_x0,j (rules) or the equal-utilisation preference p_j (WLS).
    pub initial_n: [f64; MAX_WHEELS],
    /// Yaw adjustment ΔF_a,j (rules) or F_j − p_j (WLS).
    pub yaw_adjustment_n: [f64; MAX_WHEELS],
    /// Safety reduction ΔF_b,j (rules; 0 for WLS, which folds it into the force target).
    pub reduction_n: [f64; MAX_WHEELS],
    /// The wheel's total force F_x,j, within its bounds.
    pub force_n: [f64; MAX_WHEELS],
    /// The box the force was held in: (lower, upper).
    pub bounds_n: [(f64, f64); MAX_WHEELS],
}

impl AllocationOutput {
    /// All zero.
    pub const ZERO: AllocationOutput = AllocationOutput {
        initial_n: [0.0; MAX_WHEELS],
        yaw_adjustment_n: [0.0; MAX_WHEELS],
        reduction_n: [0.0; MAX_WHEELS],
        force_n: [0.0; MAX_WHEELS],
        bounds_n: [(0.0, 0.0); MAX_WHEELS],
    };
}

/// How the allocation of one sample ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AllocationStatus {
    /// Rules applied, or the optimum found.
    #[default]
    Solved,
    /// The WLS iteration cap was hit: the forces are within their bounds but may not be
    /// optimal.
    IterationLimit,
}

/// What the allocation stage reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AllocationReport {
    /// How it ended.
    pub status: AllocationStatus,
    /// Active-set iterations (0 for the rules).
    pub iterations: u32,
    /// Whether a wheel hit its motor envelope (rules) or the demand was infeasible (WLS).
    pub saturated: bool,
    /// The total safety reduction applied \[N\].
    pub safety_reduction_n: f64,
    /// Whether the rules found no yaw-free split for the wanted reduction (it was skipped).
    pub safety_split_failed: bool,
    /// Σ ΔF_a,j \[N\] (the paper's rule changes the total drive force, SPEC §5).
    pub sum_delta_f_a_n: f64,
    /// Σ F_j − (demand − reduction) \[N\].
    pub force_error_n: f64,
    /// Σ λ_j F_j − M_z \[N·m\] (for the rules this includes the initial split's own moment).
    pub yaw_moment_error_nm: f64,
}

/// The strategies' memory between samples: the WLS warm start (per wheel).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AllocationState {
    active: ActiveSet,
}

impl AllocationState {
    /// A cold start.
    pub const EMPTY: AllocationState = AllocationState {
        active: ActiveSet::EMPTY,
    };

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        *self = Self::EMPTY;
    }
}

impl Allocation {
    /// Allocates one sample: writes every wheel's force (and its parts) to `out` and returns
    /// the report. `state` carries the warm start between samples. Never panics; with finite
    /// inputs every force is finite and inside its bounds.
    pub fn allocate(
        &self,
        input: &AllocationInput<'_>,
        state: &mut AllocationState,
        out: &mut AllocationOutput,
    ) -> AllocationReport {
        match self {
            Allocation::RuleBased => rule_based(input, out),
            Allocation::Wls(s) => optimal(s, input, &mut state.active, out),
        }
    }
}

/// F_x0,j \[N\]: the demand `demand_n` \[N\] shared over the wheels in proportion to the
/// weights a_j ([`InitialDistribution::Equal`]) or to a_j F_z,j
/// ([`InitialDistribution::ByLoad`], equal shares if those sum to zero). With every a_j = 1
/// it is bit-identical to [`crate::lower::initial_distribution`].
pub fn initial_distribution_weighted(
    how: InitialDistribution,
    demand_n: f64,
    fz_n: &[f64],
    weight: &[f64],
    out_n: &mut [f64],
) {
    let n = fz_n.len().min(weight.len()).min(out_n.len());
    let total_w: f64 = weight.iter().take(n).sum();
    let total: f64 = fz_n
        .iter()
        .zip(weight)
        .take(n)
        .map(|(f, w)| (f * w).max(0.0))
        .sum();
    for ((o, &fz), &w) in out_n.iter_mut().zip(fz_n).zip(weight).take(n) {
        *o = match how {
            InitialDistribution::ByLoad if total > 0.0 => demand_n * (fz * w).max(0.0) / total,
            _ if total_w > 0.0 => demand_n * w / total_w,
            _ => 0.0,
        };
    }
}

/// The paper's rules over the available wheels. A fault (a wheel whose availability differs
/// from its design, or a stuck motor) removes that wheel from the shares by zeroing its
/// effective load a_j F_z,j, and the yaw moment handed to eq. (23) is corrected by the moment
/// the fault moves: Σ λ_j (F_x0,j + F_fixed,j − F_x0,j^design), so that the wheels together
/// make the same yaw moment as the healthy vehicle would. Without a fault every step is the
/// paper's, bit for bit.
fn rule_based(input: &AllocationInput<'_>, out: &mut AllocationOutput) -> AllocationReport {
    let n = input.len();
    let lambda = &input.lever_arm_m[..n];
    let (fz, how) = (&input.normal_load_n[..n], input.initial_distribution);
    // Every motor fully available (the paper's case): the paper's functions on the measured
    // loads, nothing else. Otherwise the loads are weighted by availability.
    let all_available = input.availability[..n].iter().all(|&a| a == 1.0);
    let mut fz_weighted = [0.0; MAX_WHEELS];
    let fz_eff = if all_available {
        initial_distribution(how, input.drive_force_n, fz, &mut out.initial_n[..n]);
        fz
    } else {
        for j in 0..n {
            fz_weighted[j] = fz[j] * input.availability[j];
        }
        &fz_weighted[..n]
    };
    let mut m_z = input.yaw_moment_nm;
    if !all_available {
        let fixed = &input.fixed_force_n[..n];
        let fault = input.any_fault(n);
        let demand = if fault {
            input.drive_force_n - fixed.iter().sum::<f64>()
        } else {
            input.drive_force_n
        };
        let (avail, design) = (input.availability, input.design_availability);
        initial_distribution_weighted(how, demand, fz, avail, &mut out.initial_n[..n]);
        if fault {
            let mut by_design = [0.0; MAX_WHEELS];
            initial_distribution_weighted(how, input.drive_force_n, fz, design, &mut by_design);
            for j in 0..n {
                m_z -= lambda[j] * (out.initial_n[j] + fixed[j] - by_design[j]);
            }
        }
    }
    rule_based_distribution(m_z, lambda, fz_eff, &mut out.yaw_adjustment_n[..n]);
    let want = input.safety_reduction_n;
    let applied = safety_reduction(want, lambda, fz_eff, &mut out.reduction_n[..n]);
    let (mut saturated, mut f_sum, mut m_sum) = (false, 0.0, 0.0);
    for j in 0..n {
        let (lim, fixed) = (input.motor_limit_n[j], input.fixed_force_n[j]);
        let ((lo, hi), fx) = if input.availability[j] > 0.0 {
            let fx = out.initial_n[j] + out.yaw_adjustment_n[j] - out.reduction_n[j];
            ((-lim, lim), fx)
        } else {
            ((fixed, fixed), fixed)
        };
        let fx_cl = clamp_box(fx, lo, hi);
        saturated |= fx != fx_cl;
        out.force_n[j] = fx_cl;
        out.bounds_n[j] = (lo, hi);
        f_sum += fx_cl;
        m_sum += lambda[j] * fx_cl;
    }
    AllocationReport {
        saturated,
        safety_reduction_n: applied,
        safety_split_failed: want != 0.0 && applied == 0.0,
        sum_delta_f_a_n: out.yaw_adjustment_n[..n].iter().sum(),
        force_error_n: f_sum - (input.drive_force_n - applied),
        yaw_moment_error_nm: m_sum - input.yaw_moment_nm,
        ..AllocationReport::default()
    }
}

/// `x` clamped into \[lo, hi\] like `f64::clamp`, but without its panic on NaN or crossed
/// bounds (a NaN stays NaN and is caught by the controller's finiteness check).
fn clamp_box(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// The residuals of the allocated forces against the force target and M_z.
fn report_errors(
    input: &AllocationInput<'_>,
    out: &AllocationOutput,
    n: usize,
    force_target_n: f64,
) -> AllocationReport {
    let (mut f, mut m) = (0.0, 0.0);
    for j in 0..n {
        f += out.force_n[j];
        m += input.lever_arm_m[j] * out.force_n[j];
    }
    AllocationReport {
        force_error_n: f - force_target_n,
        yaw_moment_error_nm: m - input.yaw_moment_nm,
        ..AllocationReport::default()
    }
}

/// The problem data of the optimal allocation in normalised variables x_k = F_k / c_k over
/// the m adjustable wheels (see [`WlsSettings`]).
struct WlsData {
    /// Wheel index of adjustable variable k.
    wheel: [usize; MAX_WHEELS],
    /// Box half-width c_k \[N\].
    c: [f64; MAX_WHEELS],
    b0: [f64; MAX_WHEELS],
    b1: [f64; MAX_WHEELS],
    q: [f64; MAX_WHEELS],
    p: [f64; MAX_WHEELS],
    m: usize,
    /// F_s, M_s \[N, N·m\].
    scale: [f64; 2],
    /// Normalised targets of the two rows.
    target: [f64; 2],
    /// The equal-utilisation fraction x_p.
    x_pref: f64,
}

/// The optimal allocation (see [`WlsSettings`]): fixed wheels (undriven, failed, stuck, or
/// with no capacity) keep their known force; the rest solve the box-constrained WLS.
fn optimal(
    s: &WlsSettings,
    input: &AllocationInput<'_>,
    active: &mut ActiveSet,
    out: &mut AllocationOutput,
) -> AllocationReport {
    let n = input.len();
    let force_target = input.drive_force_n - input.safety_reduction_n;
    let data = wls_data(s, input, n, force_target);
    let mut local = ActiveSet::EMPTY;
    local.valid = active.valid;
    for k in 0..data.m {
        local.working[k] = active.working[data.wheel[k]];
        local.x[k] = active.x[data.wheel[k]];
    }
    let (lo, hi) = ([-1.0; MAX_WHEELS], [1.0; MAX_WHEELS]);
    let m = data.m;
    let problem = BoxWls {
        rows: [&data.b0[..m], &data.b1[..m]],
        target: data.target,
        row_weight: [s.drive_force_weight, s.yaw_moment_weight],
        diagonal: &data.q[..m],
        preferred: &data.p[..m],
        lower: &lo[..m],
        upper: &hi[..m],
    };
    let solved = if m > 0 {
        wls::solve(&problem, s.max_iterations, &mut local)
    } else {
        wls::SolveReport::default()
    };
    *active = ActiveSet::EMPTY;
    active.valid = local.valid;
    for j in 0..n {
        let fixed = if input.availability[j] > 0.0 {
            0.0
        } else {
            input.fixed_force_n[j]
        };
        out.initial_n[j] = fixed;
        out.yaw_adjustment_n[j] = 0.0;
        out.reduction_n[j] = 0.0;
        out.force_n[j] = fixed;
        out.bounds_n[j] = (fixed, fixed);
    }
    for k in 0..m {
        let (j, c) = (data.wheel[k], data.c[k]);
        active.working[j] = local.working[k];
        active.x[j] = local.x[k];
        let f = c * local.x[k].clamp(-1.0, 1.0);
        out.initial_n[j] = c * data.x_pref;
        out.yaw_adjustment_n[j] = f - out.initial_n[j];
        out.force_n[j] = f;
        out.bounds_n[j] = (-c, c);
    }
    let mut rep = report_errors(input, out, n, force_target);
    rep.status = match solved.status {
        SolveStatus::Solved => AllocationStatus::Solved,
        SolveStatus::IterationLimit => AllocationStatus::IterationLimit,
    };
    rep.iterations = solved.iterations;
    // Infeasible: a wheel is at its bound and the demand is still missed. Without a bound
    // active the optimum is the unconstrained one, whose residual is the chosen trade-off
    // (ε, or the wear weight), not a lack of capacity.
    let tol = s.saturation_tolerance;
    let at_bound = local.working[..m].iter().any(|&w| w != 0);
    let missed = rep.force_error_n.abs() > tol * data.scale[0]
        || rep.yaw_moment_error_nm.abs() > tol * data.scale[1];
    rep.saturated = missed && (at_bound || m == 0);
    rep.safety_reduction_n = input.safety_reduction_n;
    rep.sum_delta_f_a_n = out.yaw_adjustment_n[..n].iter().sum();
    rep
}

/// Builds the normalised WLS problem: boxes, rows, targets, the diagonal weights (effort and
/// wear) and the preferred point.
fn wls_data(s: &WlsSettings, input: &AllocationInput<'_>, n: usize, force_target: f64) -> WlsData {
    let mut d = WlsData {
        wheel: [0; MAX_WHEELS],
        c: [0.0; MAX_WHEELS],
        b0: [0.0; MAX_WHEELS],
        b1: [0.0; MAX_WHEELS],
        q: [0.0; MAX_WHEELS],
        p: [0.0; MAX_WHEELS],
        m: 0,
        scale: [0.0; 2],
        target: [0.0; 2],
        x_pref: 0.0,
    };
    let (mut f_rest, mut m_rest) = (force_target, input.yaw_moment_nm);
    let (mut f_s, mut m_s) = (0.0, 0.0);
    for j in 0..n {
        let c = if input.availability[j] > 0.0 {
            let (mu, fz, fy) = (
                input.road_mu[j],
                input.normal_load_n[j],
                input.lateral_force_n[j],
            );
            s.bound.force_n(input.motor_limit_n[j], mu, fz, fy)
        } else {
            0.0
        };
        if c > 0.0 && c.is_finite() {
            d.wheel[d.m] = j;
            d.c[d.m] = c;
            d.m += 1;
            f_s += c;
            m_s += input.lever_arm_m[j].abs() * c;
        } else if !(input.availability[j] > 0.0) {
            f_rest -= input.fixed_force_n[j];
            m_rest -= input.lever_arm_m[j] * input.fixed_force_n[j];
        }
    }
    // No lever at all (never for a real vehicle): the yaw row is then all zero and any scale
    // keeps it harmless.
    if !(m_s > 0.0) {
        m_s = f_s.max(1.0);
    }
    let f_s_safe = f_s.max(f64::MIN_POSITIVE);
    d.scale = [f_s, m_s];
    d.target = [f_rest / f_s_safe, m_rest / m_s];
    d.x_pref = d.target[0];
    // Wear: P_k ∝ F_k² |v_x| / F_z; in x, η_k = w_W e_k c_k² / Σ e c² with e = |v_x| / F_z.
    let mut e = [0.0; MAX_WHEELS];
    let mut p_hat = 0.0;
    for k in 0..d.m {
        let j = d.wheel[k];
        let fz = input.normal_load_n[j];
        e[k] = if fz > 0.0 {
            input.wheel_speed_mps[j].abs() / fz
        } else {
            0.0
        };
        if !e[k].is_finite() {
            e[k] = 0.0;
        }
        p_hat += e[k] * d.c[k] * d.c[k];
    }
    for k in 0..d.m {
        let (j, c) = (d.wheel[k], d.c[k]);
        d.b0[k] = c / f_s_safe;
        d.b1[k] = input.lever_arm_m[j] * c / m_s;
        let wear = if s.wear_weight > 0.0 && p_hat > 0.0 {
            s.wear_weight * e[k] * c * c / p_hat
        } else {
            0.0
        };
        d.q[k] = s.effort_weight + wear;
        d.p[k] = s.effort_weight * d.x_pref / d.q[k];
    }
    d
}
