//! The fixed-rate controller (E-drive, SPEC §4–§5), the M-drive baseline and their shared
//! measurement and output types.

use multiaxle_core::{LinearVehicle, MAX_WHEELS};

use crate::allocation::{
    Allocation, AllocationInput, AllocationOutput, AllocationReport, AllocationState, MotorHealth,
};
use crate::lower::{
    self, InitialDistribution, Instability, MotorEnvelope, SafetyParams, SlipControlParams, SlipPid,
};
use crate::upper::{GainsRow, ReferenceModel, UpperLevel, UpperOutput, UpperParams};
use crate::ConfigError;

/// Road friction assumed when sizing defaults (Bryson's M_max, the G_ff1 guard) \[–\].
pub const NOMINAL_MU: f64 = 0.8;

/// One wheel as the controller sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelParams {
    /// Longitudinal position of the contact point from the whole-vehicle CG, + ahead \[m\].
    pub x_m: f64,
    /// Lateral position from the CG, + left (ISO) \[m\].
    pub y_m: f64,
    /// 0-based index of the axle the wheel belongs to.
    pub axle: usize,
    /// Rolling radius \[m\].
    pub rolling_radius_m: f64,
    /// Static vertical load \[N\] (sizes the defaults; the step uses the measured load).
    pub static_load_n: f64,
    /// The wheel's motor and reducer; `None` for an undriven (free-rolling) wheel, which then
    /// always gets zero torque while the driven wheels share the drive force and the yaw
    /// moment.
    pub motor: Option<MotorEnvelope>,
}

/// Plausibility limits on measurements; anything outside (or non-finite) is a fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementLimits {
    /// Largest |u| \[m/s\].
    pub max_speed_mps: f64,
    /// Largest |β| \[rad\].
    pub max_sideslip_rad: f64,
    /// Largest |r| \[rad/s\].
    pub max_yaw_rate_rad_s: f64,
    /// Largest |δ| of the first axle and of any wheel \[rad\].
    pub max_steer_rad: f64,
    /// Largest vertical load of one wheel \[N\] (negative loads are faults too).
    pub max_normal_load_n: f64,
    /// Largest |F_y| of one wheel \[N\].
    pub max_lateral_force_n: f64,
    /// Largest |ω| of one wheel \[rad/s\].
    pub max_spin_rad_s: f64,
    /// Largest road μ \[–\] (negative μ is a fault too).
    pub max_mu: f64,
    /// Largest |driver demand| \[N\].
    pub max_drive_force_n: f64,
}

impl MeasurementLimits {
    /// Limits for a vehicle with total static load `total_load_n` \[N\]: 100 m/s, 1 rad of
    /// sideslip, 5 rad/s of yaw rate, 1.2 rad of steering, one wheel carrying the whole
    /// vehicle, lateral force up to that, 1000 rad/s of spin, μ up to 2, demand up to twice
    /// the weight. Generous on purpose: they catch broken sensors, not hard driving.
    pub fn for_load(total_load_n: f64) -> Self {
        Self {
            max_speed_mps: 100.0,
            max_sideslip_rad: 1.0,
            max_yaw_rate_rad_s: 5.0,
            max_steer_rad: 1.2,
            max_normal_load_n: total_load_n,
            max_lateral_force_n: total_load_n,
            max_spin_rad_s: 1000.0,
            max_mu: 2.0,
            max_drive_force_n: 2.0 * total_load_n,
        }
    }

    fn is_valid(&self) -> bool {
        [
            self.max_speed_mps,
            self.max_sideslip_rad,
            self.max_yaw_rate_rad_s,
            self.max_steer_rad,
            self.max_normal_load_n,
            self.max_lateral_force_n,
            self.max_spin_rad_s,
            self.max_mu,
            self.max_drive_force_n,
        ]
        .iter()
        .all(|v| *v > 0.0 && !v.is_nan())
    }
}

/// Everything the controller is built from. [`ControllerParams::new`] fills the defaults;
/// every field may then be changed before [`Controller::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerParams {
    /// The linear 2-DOF model (whole-vehicle mass, yaw inertia, axles).
    pub vehicle: LinearVehicle,
    /// The wheels; only the first `wheel_count` are used.
    pub wheels: [WheelParams; MAX_WHEELS],
    /// Number of wheels.
    pub wheel_count: usize,
    /// Controller sample time \[s\].
    pub sample_time_s: f64,
    /// Upper-level settings (fuzzy table, Q/R, speed range, limits).
    pub upper: UpperParams,
    /// Safety-reduction constants (c1 via u_top, c2, d2, c3, d3).
    pub safety: SafetyParams,
    /// Wheel-slip PID.
    pub slip: SlipControlParams,
    /// How the driver's demand is shared before the yaw adjustment.
    pub initial_distribution: InitialDistribution,
    /// The allocation strategy: the paper's rules or the optimal (WLS) allocation.
    pub allocation: Allocation,
    /// The target the feedback tracks: the paper's reference model or its friction-limited
    /// form.
    pub reference: ReferenceModel,
    /// How |M_z| is capped: Σ_j |λ_j| F_j with the per-wheel force F_j of this rule
    /// (SPEC §4; see [`YawMomentLimit`]).
    pub yaw_limit: YawMomentLimit,
    /// Plausibility limits on measurements.
    pub limits: MeasurementLimits,
    /// Time constant \[s\] with which a held driver demand decays to zero while the demand
    /// measurement itself is faulty.
    pub fault_demand_decay_s: f64,
}

/// The per-wheel longitudinal force F_j that caps the yaw-moment demand,
/// |M_z| ≤ Σ_j |λ_j| F_j (SPEC §4): what the lower level can make this sample.
///
/// The default, [`YawMomentLimit::MotorAndGrip`], takes the smaller of the motor envelope
/// at the wheel's speed (through the reducer) and the grip μ F_z. The friction ellipse's
/// remainder √((μF_z)² − F_y²) (SPEC §4's reading) is a variant, not the default: it falls to
/// zero when every tire is saturated sideways — exactly when yaw control is needed — and
/// switched the controller off in a spinning lane change (an independent review found it;
/// the test `crates/control/tests/yaw_limit.rs` shows the cap at the grip limit). A direct
/// yaw moment at the limit trades lateral force for longitudinal force; a lateral force
/// already used is no bound on that trade.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum YawMomentLimit {
    /// F_j = min(F_motor,j(ω_j), μ_j F_z,j). At the grip limit this is an upper bound: the
    /// lateral force a wheel gives up to drive or brake also had a yaw moment (Σ x_j ΔF_y,j).
    #[default]
    MotorAndGrip,
    /// F_j = min(F_motor,j(ω_j), √((μ_j F_z,j)² − F_y,j²)).
    MotorAndEllipse,
    /// F_j = μ_j F_z,j: friction only, the motors ignored (a cap that let the default
    /// vehicle's feedback ask for 2.5 MN·m at 80 km/h where its motors make about 60 kN·m).
    Grip,
    /// No cap from the wheels (only `UpperParams::yaw_moment_max_nm`).
    None,
}

impl YawMomentLimit {
    /// F_j \[N\] from the motor's force limit `motor_n` \[N\], road μ, vertical load `fz_n`
    /// \[N\] (negative loads count as 0) and lateral force `fy_n` \[N\].
    pub fn wheel_force_n(self, motor_n: f64, mu: f64, fz_n: f64, fy_n: f64) -> f64 {
        let grip = mu * fz_n.max(0.0);
        match self {
            YawMomentLimit::MotorAndGrip => motor_n.min(grip),
            YawMomentLimit::MotorAndEllipse => {
                motor_n.min(libm::sqrt((grip * grip - fy_n * fy_n).max(0.0)))
            }
            YawMomentLimit::Grip => grip,
            YawMomentLimit::None => f64::INFINITY,
        }
    }
}

/// Σ μ_nom F_z,j |y_j| \[N·m\] over the driven wheels: the yaw moment they can make straight
/// ahead at nominal μ.
fn nominal_yaw_capacity(wheels: &[WheelParams]) -> f64 {
    wheels
        .iter()
        .filter(|w| w.motor.is_some())
        .map(|w| NOMINAL_MU * w.static_load_n * w.y_m.abs())
        .sum()
}

impl ControllerParams {
    /// Parameters with every default: SPEC §4 fuzzy table; Bryson weights (β_max = 2°,
    /// r_max = 0.1 rad/s, M_max = Σ μ_nom F_z |y| with μ_nom = [`NOMINAL_MU`]); speeds 2–40 m/s;
    /// default safety and slip constants; equal initial split; rule-based allocation; the
    /// paper's reference model; M_z capped at what the motors and the tires can realise;
    /// limits from the total static load; 1 s demand decay in a fault.
    /// Fails on a wheel count outside 2..=[`MAX_WHEELS`].
    pub fn new(
        vehicle: LinearVehicle,
        wheels: &[WheelParams],
        sample_time_s: f64,
    ) -> Result<Self, ConfigError> {
        if wheels.len() < 2 || wheels.len() > MAX_WHEELS {
            return Err(ConfigError::WheelCount);
        }
        let mut stored = [wheels[0]; MAX_WHEELS];
        stored[..wheels.len()].copy_from_slice(wheels);
        let cap = nominal_yaw_capacity(wheels);
        let total: f64 = wheels.iter().map(|w| w.static_load_n).sum();
        Ok(Self {
            vehicle,
            wheels: stored,
            wheel_count: wheels.len(),
            sample_time_s,
            upper: UpperParams::defaults(cap),
            safety: SafetyParams::default(),
            slip: SlipControlParams::default(),
            initial_distribution: InitialDistribution::Equal,
            allocation: Allocation::RuleBased,
            reference: ReferenceModel::Paper,
            yaw_limit: YawMomentLimit::MotorAndGrip,
            limits: MeasurementLimits::for_load(total),
            fault_demand_decay_s: 1.0,
        })
    }

    /// The wheels in use.
    pub fn wheels(&self) -> &[WheelParams] {
        self.wheels.get(..self.wheel_count).unwrap_or(&[])
    }

    /// Σ μ_nom F_z,j |y_j| \[N·m\] of the static loads of the driven wheels (the default Bryson
    /// M_max).
    pub fn nominal_yaw_moment_capacity_nm(&self) -> f64 {
        nominal_yaw_capacity(self.wheels())
    }

    fn validate_wheels(&self) -> Result<(), ConfigError> {
        if self.wheel_count < 2 || self.wheel_count > MAX_WHEELS {
            return Err(ConfigError::WheelCount);
        }
        let axles = self.vehicle.axles().len();
        for (j, w) in self.wheels().iter().enumerate() {
            let ok = w.x_m.is_finite()
                && w.y_m.is_finite()
                && w.axle < axles
                && w.rolling_radius_m.is_finite()
                && w.rolling_radius_m > 0.0
                && w.static_load_n.is_finite()
                && w.static_load_n > 0.0;
            if !ok {
                return Err(ConfigError::Wheel(j));
            }
            if w.motor.is_some_and(|m| !m.is_valid()) {
                return Err(ConfigError::Motor(j));
            }
        }
        if self.wheels().iter().all(|w| w.motor.is_none()) {
            return Err(ConfigError::NoDrivenWheel);
        }
        if !(self.sample_time_s > 0.0 && self.sample_time_s <= 1.0) {
            return Err(ConfigError::SampleTime);
        }
        if !self.limits.is_valid() || !(self.fault_demand_decay_s > 0.0) {
            return Err(ConfigError::Limits);
        }
        Ok(())
    }
}

/// Measurements of one wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelMeasurement {
    /// Road-wheel steering angle δ_j, + left \[rad\].
    pub steer_rad: f64,
    /// Vertical load estimate F_z,j \[N\].
    pub normal_load_n: f64,
    /// Lateral tire force estimate F_y,j \[N\].
    pub lateral_force_n: f64,
    /// Wheel spin speed ω_j, + rolling forward \[rad/s\].
    pub spin_rad_s: f64,
    /// Road friction estimate μ under the wheel \[–\].
    pub road_mu: f64,
    /// The motor's health as the controller is told it (fault detection is not the
    /// controller's job). Ignored for an undriven wheel.
    pub motor: MotorHealth,
}

/// The controller's inputs at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// Forward speed u \[m/s\].
    pub speed_mps: f64,
    /// Body sideslip β \[rad\].
    pub sideslip_rad: f64,
    /// Yaw rate r \[rad/s\].
    pub yaw_rate_rad_s: f64,
    /// First-axle road-wheel angle δ_f = δ_1 \[rad\].
    pub steer_rad: f64,
    /// The driver's total drive-force demand \[N\] (negative: braking by regeneration).
    pub drive_force_demand_n: f64,
    /// Number of wheels filled in; must equal the controller's.
    pub wheel_count: usize,
    /// Per-wheel measurements; only the first `wheel_count` are read.
    pub wheels: [WheelMeasurement; MAX_WHEELS],
}

impl Measurements {
    /// All zero for `wheel_count` wheels, with road μ = 1 under every wheel and every motor
    /// healthy.
    pub fn new(wheel_count: usize) -> Self {
        Self {
            speed_mps: 0.0,
            sideslip_rad: 0.0,
            yaw_rate_rad_s: 0.0,
            steer_rad: 0.0,
            drive_force_demand_n: 0.0,
            wheel_count,
            wheels: [WheelMeasurement {
                steer_rad: 0.0,
                normal_load_n: 0.0,
                lateral_force_n: 0.0,
                spin_rad_s: 0.0,
                road_mu: 1.0,
                motor: MotorHealth::Healthy,
            }; MAX_WHEELS],
        }
    }
}

/// Fault and status flags of a step (a bit set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Faults(pub u32);

impl Faults {
    /// Speed non-finite or out of range.
    pub const SPEED: Faults = Faults(1);
    /// Sideslip non-finite or out of range.
    pub const SIDESLIP: Faults = Faults(1 << 1);
    /// Yaw rate non-finite or out of range.
    pub const YAW_RATE: Faults = Faults(1 << 2);
    /// First-axle steering angle non-finite or out of range.
    pub const STEER: Faults = Faults(1 << 3);
    /// Driver demand non-finite or out of range (the last valid one is held, decaying).
    pub const DEMAND: Faults = Faults(1 << 4);
    /// The measurement's wheel count differs from the controller's.
    pub const WHEEL_COUNT: Faults = Faults(1 << 5);
    /// A wheel steering angle is bad.
    pub const WHEEL_STEER: Faults = Faults(1 << 6);
    /// A wheel vertical load is bad.
    pub const WHEEL_LOAD: Faults = Faults(1 << 7);
    /// A wheel lateral force is bad.
    pub const WHEEL_LATERAL: Faults = Faults(1 << 8);
    /// A wheel spin speed is bad.
    pub const WHEEL_SPIN: Faults = Faults(1 << 9);
    /// A road μ is bad.
    pub const WHEEL_MU: Faults = Faults(1 << 10);
    /// A motor-health entry is bad (a non-finite stuck torque, a fraction outside \[0, 1\]).
    pub const WHEEL_MOTOR: Faults = Faults(1 << 11);
    /// Status, not a fault: the safety reduction had no yaw-free split and was skipped.
    pub const SAFETY_SPLIT: Faults = Faults(1 << 16);
    /// Status: an internal value went non-finite and the torque was replaced by zero.
    pub const NON_FINITE: Faults = Faults(1 << 17);
    /// Status: at least one wheel hit its motor envelope (rule-based allocation), or the
    /// demand was infeasible and the optimal allocation returned its least-squares answer.
    pub const SATURATED: Faults = Faults(1 << 18);
    /// Status: the optimal allocation hit its iteration cap (its forces are still within
    /// their bounds).
    pub const ITERATION_LIMIT: Faults = Faults(1 << 19);

    /// No flag set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether every flag of `other` is set.
    pub fn contains(self, other: Faults) -> bool {
        self.0 & other.0 == other.0
    }

    /// Whether a measurement fault put the step in safe mode (no yaw moment).
    pub fn is_safe_mode(self) -> bool {
        self.0 & 0xFFFF != 0
    }

    fn set(&mut self, other: Faults) {
        self.0 |= other.0;
    }
}

/// The controller's output: one wheel torque per wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelTorques {
    /// Number of wheels.
    pub count: usize,
    /// Wheel torque \[N·m\], + driving forward; always finite.
    pub torque_nm: [f64; MAX_WHEELS],
    /// Fault and status flags of this step.
    pub faults: Faults,
}

impl WheelTorques {
    /// The torques in use \[N·m\].
    pub fn as_slice(&self) -> &[f64] {
        self.torque_nm.get(..self.count).unwrap_or(&[])
    }
}

/// What happened at one wheel in the last step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WheelReport {
    /// Lever arm λ_j \[m\].
    pub lever_arm_m: f64,
    /// Initial share F_x0,j \[N\].
    pub f_x0_n: f64,
    /// Yaw-moment adjustment ΔF_a,j \[N\].
    pub delta_f_a_n: f64,
    /// Safety reduction ΔF_b,j \[N\].
    pub delta_f_b_n: f64,
    /// Force limit F_lim,j from the motor envelope, times the motor's availability \[N\].
    pub force_limit_n: f64,
    /// Torque limit \[N·m\].
    pub torque_limit_nm: f64,
    /// F_x,j = F_x0 + ΔF_a − ΔF_b after the envelope clamp (rules) or the WLS force \[N\].
    pub force_n: f64,
    /// Lower end of the box the allocation held F_x,j in \[N\].
    pub lower_bound_n: f64,
    /// Upper end of that box \[N\].
    pub upper_bound_n: f64,
    /// Controller slip ratio κ_j \[–\].
    pub slip: f64,
    /// Slip target \[–\].
    pub slip_target: f64,
    /// Fraction of the torque cut by the slip PID \[–\].
    pub slip_cut: f64,
    /// Final torque \[N·m\].
    pub torque_nm: f64,
}

/// Everything a report plots, from the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Upper-level data (M_ff, M_fb, G_ff, a, β_d, r_d, errors, gains).
    pub upper: UpperOutput,
    /// M_ff + M_fb before the cap \[N·m\].
    pub m_z_request_nm: f64,
    /// Cap on |M_z| this step \[N·m\].
    pub m_z_limit_nm: f64,
    /// M_z after the cap \[N·m\].
    pub m_z_nm: f64,
    /// Instability coefficient p and its factors.
    pub instability: Instability,
    /// F_x,max of eq. (26) \[N\].
    pub f_x_max_n: f64,
    /// ΔF_b = p F_x,max actually applied \[N\].
    pub delta_f_b_n: f64,
    /// Σ ΔF_a,j \[N\] (the rule changes the total drive force, SPEC §5).
    pub sum_delta_f_a_n: f64,
    /// The allocation stage's report (status, iterations, residuals).
    pub allocation: AllocationReport,
    /// Flags of the step.
    pub faults: Faults,
    /// Number of wheels.
    pub wheel_count: usize,
    /// Per-wheel data.
    pub wheels: [WheelReport; MAX_WHEELS],
}

impl StepReport {
    fn empty(n: usize) -> Self {
        Self {
            upper: UpperOutput::default(),
            m_z_request_nm: 0.0,
            m_z_limit_nm: 0.0,
            m_z_nm: 0.0,
            instability: Instability::default(),
            f_x_max_n: 0.0,
            delta_f_b_n: 0.0,
            sum_delta_f_a_n: 0.0,
            allocation: AllocationReport::default(),
            faults: Faults::default(),
            wheel_count: n,
            wheels: [WheelReport::default(); MAX_WHEELS],
        }
    }

    /// Sets everything except `wheel_count` and the per-wheel data to the values of
    /// [`StepReport::empty`], with flags `faults`.
    fn clear_totals(&mut self, faults: Faults) {
        self.upper = UpperOutput::default();
        self.m_z_request_nm = 0.0;
        self.m_z_limit_nm = 0.0;
        self.m_z_nm = 0.0;
        self.instability = Instability::default();
        self.f_x_max_n = 0.0;
        self.delta_f_b_n = 0.0;
        self.sum_delta_f_a_n = 0.0;
        self.allocation = AllocationReport::default();
        self.faults = faults;
    }

    /// The wheels in use.
    pub fn wheels(&self) -> &[WheelReport] {
        self.wheels.get(..self.wheel_count).unwrap_or(&[])
    }

    /// Feed-forward yaw moment M_ff \[N·m\].
    pub fn m_ff_nm(&self) -> f64 {
        self.upper.m_ff_nm
    }

    /// Feedback yaw moment M_fb \[N·m\].
    pub fn m_fb_nm(&self) -> f64 {
        self.upper.m_fb_nm
    }

    /// Fuzzy weight a \[–\].
    pub fn weight_a(&self) -> f64 {
        self.upper.feed_forward.weight_a
    }

    /// G_ff \[N·m/rad\].
    pub fn g_ff(&self) -> f64 {
        self.upper.feed_forward.g_ff
    }

    /// Reference sideslip β_d \[rad\].
    pub fn beta_d_rad(&self) -> f64 {
        self.upper.beta_d_rad
    }

    /// Reference yaw rate r_d \[rad/s\].
    pub fn r_d_rad_s(&self) -> f64 {
        self.upper.r_d_rad_s
    }

    /// Instability coefficient p \[–\].
    pub fn p(&self) -> f64 {
        self.instability.p
    }
}

/// Per-wheel data derived once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Wheel {
    x: f64,
    y: f64,
    radius: f64,
    /// Whether the wheel has a motor (`motor` is then its envelope; otherwise unused).
    driven: bool,
    motor: MotorEnvelope,
}

impl Wheel {
    /// Placeholder for the unused entries n.. (never read in a step).
    const UNUSED: Wheel = Wheel {
        x: 0.0,
        y: 0.0,
        radius: 1.0,
        driven: false,
        motor: MotorEnvelope {
            peak_torque_nm: 0.0,
            base_speed_rad_s: 1.0,
            max_speed_rad_s: 1.0,
            reducer_ratio: 1.0,
            reducer_efficiency: 1.0,
        },
    };

    fn from_params(p: &WheelParams) -> Wheel {
        Wheel {
            x: p.x_m,
            y: p.y_m,
            radius: p.rolling_radius_m,
            driven: p.motor.is_some(),
            motor: p.motor.unwrap_or(Wheel::UNUSED.motor),
        }
    }

    /// Largest wheel torque \[N·m\] of a healthy motor at spin ω \[rad/s\]; 0 if undriven.
    fn torque_limit_nm(&self, spin_rad_s: f64) -> f64 {
        if self.driven {
            self.motor.wheel_torque_limit_nm(spin_rad_s)
        } else {
            0.0
        }
    }

    /// (availability, commandable force limit \[N\], fixed force \[N\], fixed torque \[N·m\])
    /// of the wheel with health `h` and healthy torque limit `t_lim` \[N·m\] (SPEC §5 limits,
    /// scaled by the health): a stuck motor's torque is clamped to the envelope, as the plant
    /// does.
    fn health_limits(&self, h: MotorHealth, t_lim: f64) -> (f64, f64, f64, f64) {
        if !self.driven {
            return (0.0, 0.0, 0.0, 0.0);
        }
        let f_lim = t_lim / self.radius;
        match h {
            MotorHealth::Healthy => (1.0, f_lim, 0.0, 0.0),
            MotorHealth::Stuck { torque_nm } if torque_nm.is_finite() => {
                let t = torque_nm.clamp(-t_lim, t_lim);
                (0.0, 0.0, t / self.radius, t)
            }
            _ => {
                let a = h.availability();
                (a, f_lim * a, 0.0, 0.0)
            }
        }
    }
}

fn in_range(v: f64, max: f64) -> bool {
    v.abs() <= finite_cap(max)
}

/// `max` capped at the largest finite f64. For a non-NaN `max` (the limits are validated),
/// |v| ≤ finite_cap(max) is false for ±∞ and NaN and equals |v| ≤ max otherwise, so it is
/// `v.is_finite() && |v| ≤ max` in one comparison.
fn finite_cap(max: f64) -> f64 {
    max.min(f64::MAX)
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// Checks the measurements against the limits; returns the flags and whether the wheel count
/// matches.
fn validate(m: &Measurements, n: usize, lim: &MeasurementLimits) -> Faults {
    let mut f = Faults::default();
    if !in_range(m.speed_mps, lim.max_speed_mps) {
        f.set(Faults::SPEED);
    }
    if !in_range(m.sideslip_rad, lim.max_sideslip_rad) {
        f.set(Faults::SIDESLIP);
    }
    if !in_range(m.yaw_rate_rad_s, lim.max_yaw_rate_rad_s) {
        f.set(Faults::YAW_RATE);
    }
    if !in_range(m.steer_rad, lim.max_steer_rad) {
        f.set(Faults::STEER);
    }
    if !in_range(m.drive_force_demand_n, lim.max_drive_force_n) {
        f.set(Faults::DEMAND);
    }
    if m.wheel_count != n {
        f.set(Faults::WHEEL_COUNT);
    }
    // Whether every wheel passes each check, accumulated with `&` rather than `&&` and `if`:
    // every test is a side-effect-free comparison, and the straight-line loop costs less than a
    // branch per test (the flags only record that some wheel failed, not which one).
    let (c_steer, c_load, c_lateral) = (
        finite_cap(lim.max_steer_rad),
        finite_cap(lim.max_normal_load_n),
        finite_cap(lim.max_lateral_force_n),
    );
    let (c_spin, c_mu) = (finite_cap(lim.max_spin_rad_s), finite_cap(lim.max_mu));
    let (mut steer, mut load, mut lateral, mut spin, mut mu) = (true, true, true, true, true);
    let mut motor = true;
    for w in m.wheels.iter().take(n) {
        steer &= w.steer_rad.abs() <= c_steer;
        load &= (w.normal_load_n >= 0.0) & (w.normal_load_n <= c_load);
        lateral &= w.lateral_force_n.abs() <= c_lateral;
        spin &= w.spin_rad_s.abs() <= c_spin;
        mu &= (w.road_mu >= 0.0) & (w.road_mu <= c_mu);
        motor &= w.motor.is_valid();
    }
    for (ok, flag) in [
        (steer, Faults::WHEEL_STEER),
        (load, Faults::WHEEL_LOAD),
        (lateral, Faults::WHEEL_LATERAL),
        (spin, Faults::WHEEL_SPIN),
        (mu, Faults::WHEEL_MU),
        (motor, Faults::WHEEL_MOTOR),
    ] {
        if !ok {
            f.set(flag);
        }
    }
    f
}

impl Controller {
    /// The upper level's reference alone (the reference model (16), the fuzzy weight and the
    /// feed-forward gain) on the measurements `m`, as [`Controller::step`] would compute it:
    /// the result, the reference state after it and [`StepReport::upper`] are bit-identical
    /// to those of a full step on the same measurements, at a fraction of its cost (no
    /// allocation, no slip control). For a drive that only needs the reference to judge
    /// against, such as the M-drive baseline's observer. A measurement that would put the
    /// full step into safe mode resets the reference and gives the safe step's empty report.
    /// The rest of the step report is left as it was. Never panics.
    pub fn step_reference(&mut self, m: &Measurements) -> &UpperOutput {
        let n = self.n;
        let faults = validate(m, n, &self.params.limits);
        if faults.is_safe_mode() {
            self.upper.reset();
            self.report.upper = UpperOutput::default();
        } else {
            self.report.upper = self.upper.step(
                m.speed_mps,
                m.sideslip_rad,
                m.yaw_rate_rad_s,
                m.steer_rad,
                mean_road_mu(m, n.min(MAX_WHEELS)),
                self.params.sample_time_s,
            );
        }
        &self.report.upper
    }
}

/// The load-weighted mean road μ \[–\] of the first `nw` wheels (the plain mean if no wheel
/// is loaded), summed in the order of `wheel_inputs`, so that the two agree to the bit.
fn mean_road_mu(m: &Measurements, nw: usize) -> f64 {
    let (mut mu_fz, mut fz_sum, mut mu_sum) = (0.0, 0.0, 0.0);
    for wm in m.wheels.iter().take(nw) {
        mu_fz += wm.road_mu * wm.normal_load_n;
        fz_sum += wm.normal_load_n;
        mu_sum += wm.road_mu;
    }
    if fz_sum > 0.0 {
        mu_fz / fz_sum
    } else {
        mu_sum / nw.max(1) as f64
    }
}

/// Driver demand with hold-and-decay while the measurement is faulty.
#[derive(Clone, Copy, Debug, PartialEq)]
struct DemandHold {
    last: f64,
}

impl DemandHold {
    fn update(&mut self, m: &Measurements, lim: &MeasurementLimits, decay_s: f64, dt: f64) -> f64 {
        if in_range(m.drive_force_demand_n, lim.max_drive_force_n) {
            self.last = m.drive_force_demand_n;
        } else {
            // Exact first-order decay over one sample.
            self.last *= libm::exp(-dt / decay_s);
            self.last = finite_or_zero(self.last);
        }
        self.last
    }
}

/// The hierarchical E-drive controller (SPEC §4–§5). Build once with [`Controller::new`], then
/// call [`Controller::step`] at the configured sample time.
#[derive(Clone, Debug)]
pub struct Controller {
    params: ControllerParams,
    upper: UpperLevel,
    n: usize,
    wheels: [Wheel; MAX_WHEELS],
    pids: [SlipPid; MAX_WHEELS],
    demand: DemandHold,
    report: StepReport,
    scratch: Scratch,
    allocation: AllocationState,
}

/// Per-wheel working arrays of [`Controller::step`]. Kept in the controller so a step does not
/// zero MAX_WHEELS-sized arrays on the stack; only entries 0..n are used, and each is
/// written before it is read in the same step, so stale values never leak into a result.
#[derive(Clone, Copy, Debug)]
struct Scratch {
    lambda: [f64; MAX_WHEELS],
    sin_delta: [f64; MAX_WHEELS],
    cos_delta: [f64; MAX_WHEELS],
    fz: [f64; MAX_WHEELS],
    mu: [f64; MAX_WHEELS],
    fy: [f64; MAX_WHEELS],
    /// Hub speed along the wheel's heading \[m/s\].
    vx: [f64; MAX_WHEELS],
    /// Commandable force limit: envelope × availability \[N\].
    flim: [f64; MAX_WHEELS],
    /// Motor availability and its design value (1 driven, 0 undriven).
    avail: [f64; MAX_WHEELS],
    design: [f64; MAX_WHEELS],
    /// Known force and torque of a stuck motor \[N, N·m\].
    fixed: [f64; MAX_WHEELS],
    fixed_torque: [f64; MAX_WHEELS],
    out: AllocationOutput,
}

impl Scratch {
    const ZERO: Scratch = Scratch {
        lambda: [0.0; MAX_WHEELS],
        sin_delta: [0.0; MAX_WHEELS],
        cos_delta: [1.0; MAX_WHEELS],
        fz: [0.0; MAX_WHEELS],
        mu: [0.0; MAX_WHEELS],
        fy: [0.0; MAX_WHEELS],
        vx: [0.0; MAX_WHEELS],
        flim: [0.0; MAX_WHEELS],
        avail: [0.0; MAX_WHEELS],
        design: [0.0; MAX_WHEELS],
        fixed: [0.0; MAX_WHEELS],
        fixed_torque: [0.0; MAX_WHEELS],
        out: AllocationOutput::ZERO,
    };
}

impl Controller {
    /// Validates `params` and derives everything the step needs (fuzzy references, the LQR
    /// gain table).
    pub fn new(params: &ControllerParams) -> Result<Self, ConfigError> {
        params.validate_wheels()?;
        if !params.safety.is_valid() {
            return Err(ConfigError::Safety);
        }
        if !params.slip.is_valid() {
            return Err(ConfigError::SlipControl);
        }
        if !params.allocation.is_valid() {
            return Err(ConfigError::Allocation);
        }
        let mut upper = UpperLevel::new(params.vehicle, &params.upper)?;
        upper.set_reference_model(params.reference)?;
        let n = params.wheel_count;
        let mut wheels = [Wheel::UNUSED; MAX_WHEELS];
        for (w, p) in wheels.iter_mut().zip(params.wheels()) {
            *w = Wheel::from_params(p);
        }
        Ok(Self {
            params: *params,
            upper,
            n,
            wheels,
            pids: [SlipPid::default(); MAX_WHEELS],
            demand: DemandHold { last: 0.0 },
            report: StepReport::empty(n),
            scratch: Scratch::ZERO,
            allocation: AllocationState::EMPTY,
        })
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The upper level (feed-forward, fuzzy, gain schedule, reference state).
    pub fn upper(&self) -> &UpperLevel {
        &self.upper
    }

    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.n
    }

    /// Introspection of the last step.
    pub fn last_step(&self) -> &StepReport {
        &self.report
    }

    /// Gains-table row at speed u \[m/s\] (r12, a, G_ff, reference-model steady gains, LQR
    /// gains); `None` unless u is finite and > 0.
    pub fn gains_at(&self, speed_mps: f64) -> Option<GainsRow> {
        self.upper.gains_at(speed_mps)
    }

    /// The fuzzy weight a \[–\] at r12 \[–\] and speed \[km/h\].
    pub fn fuzzy_weight(&self, r12: f64, speed_kmh: f64) -> f64 {
        self.upper.fuzzy_weight(r12, speed_kmh)
    }

    /// Back to the state just after construction.
    pub fn reset(&mut self) {
        self.upper.reset();
        for p in self.pids.iter_mut() {
            p.reset();
        }
        self.demand = DemandHold { last: 0.0 };
        self.report = StepReport::empty(self.n);
        self.allocation.reset();
    }

    /// One controller step: measurements in, wheel torques out. Never panics; the torques are
    /// always finite. A bad measurement gives the safe output (no yaw moment, the driver demand
    /// split evenly, held and decaying if the demand itself is bad) and a fault flag.
    pub fn step(&mut self, m: &Measurements) -> WheelTorques {
        let n = self.n;
        let dt = self.params.sample_time_s;
        let faults = validate(m, n, &self.params.limits);
        let demand =
            self.demand
                .update(m, &self.params.limits, self.params.fault_demand_decay_s, dt);
        if faults.is_safe_mode() {
            return self.safe_step(m, faults, demand);
        }
        // The report and the per-wheel arrays are updated in place rather than rebuilt: every
        // entry 0..n is overwritten below and entries n.. never change from their construction
        // values, so re-zeroing MAX_WHEELS-sized arrays each step would be wasted work.
        let Self {
            params,
            upper,
            wheels,
            pids,
            report: rep,
            scratch: s,
            allocation: state,
            ..
        } = self;
        let nw = n.min(MAX_WHEELS);
        rep.faults = faults;
        let (yaw_cap, mu_mean) = wheel_inputs(params, wheels, m, s, nw);

        // Upper level (SPEC §4): M_z = M_ff + M_fb, capped.
        let up = upper.step(
            m.speed_mps,
            m.sideslip_rad,
            m.yaw_rate_rad_s,
            m.steer_rad,
            mu_mean,
            dt,
        );
        let request = up.m_ff_nm + up.m_fb_nm;
        let cap = params.upper.yaw_moment_max_nm.min(yaw_cap);
        let m_z = finite_or_zero(request.clamp(-cap, cap));
        rep.upper = up;
        rep.m_z_request_nm = request;
        rep.m_z_limit_nm = cap;
        rep.m_z_nm = m_z;

        // Lower level: the allocation stage (rules (23)–(27) or WLS) with ΔF_b = p F_x,max.
        let inst =
            params
                .safety
                .instability(m.speed_mps, up.beta_error_rad, up.yaw_rate_error_rad_s);
        let fx_max = lower::longitudinal_capacity(&s.mu[..nw], &s.fz[..nw], &s.fy[..nw]);
        let input = AllocationInput {
            drive_force_n: demand,
            safety_reduction_n: inst.p * fx_max,
            yaw_moment_nm: m_z,
            initial_distribution: params.initial_distribution,
            lever_arm_m: &s.lambda[..nw],
            normal_load_n: &s.fz[..nw],
            lateral_force_n: &s.fy[..nw],
            road_mu: &s.mu[..nw],
            wheel_speed_mps: &s.vx[..nw],
            motor_limit_n: &s.flim[..nw],
            availability: &s.avail[..nw],
            design_availability: &s.design[..nw],
            fixed_force_n: &s.fixed[..nw],
        };
        let ar = params.allocation.allocate(&input, state, &mut s.out);
        for (cond, flag) in [
            (ar.safety_split_failed, Faults::SAFETY_SPLIT),
            (ar.saturated, Faults::SATURATED),
            (
                ar.status == crate::AllocationStatus::IterationLimit,
                Faults::ITERATION_LIMIT,
            ),
        ] {
            if cond {
                rep.faults.set(flag);
            }
        }
        rep.instability = inst;
        rep.f_x_max_n = fx_max;
        rep.delta_f_b_n = ar.safety_reduction_n;
        rep.sum_delta_f_a_n = ar.sum_delta_f_a_n;
        rep.allocation = ar;
        let out = wheel_outputs(params, wheels, pids, m, s, rep, nw);
        WheelTorques {
            count: n,
            torque_nm: out,
            faults: rep.faults,
        }
    }

    /// Safe output: no yaw moment, no slip control, the demand split over the commandable
    /// wheels and limited by each motor's envelope (times its availability) at the fastest
    /// credible wheel speed (the same speed for every wheel, so equal motors stay symmetric
    /// and add no yaw moment); a stuck motor keeps its torque (within the envelope at its own
    /// speed), an unusable health entry counts as a failed motor.
    fn safe_step(&mut self, m: &Measurements, faults: Faults, demand: f64) -> WheelTorques {
        let n = self.n;
        self.upper.reset();
        self.allocation.reset();
        for p in self.pids.iter_mut() {
            p.reset();
        }
        let omega_ref = common_wheel_speed(m, n, self.params.limits.max_spin_rad_s);
        // In place, as in `step`: wheel entries 0..n are overwritten whole below.
        let rep = &mut self.report;
        rep.clear_totals(faults);
        let mut out = [0.0; MAX_WHEELS];
        let health = |j: usize| m.wheels.get(j).map_or(MotorHealth::Failed, |w| w.motor);
        let usable = (0..n)
            .filter(|&j| self.wheels[j].driven && health(j).availability() > 0.0)
            .count();
        let share = demand / usable.max(1) as f64;
        for (j, ((w, o), wr)) in self
            .wheels
            .iter()
            .zip(out.iter_mut())
            .zip(rep.wheels.iter_mut())
            .take(n)
            .enumerate()
        {
            let tlim = w.torque_limit_nm(omega_ref);
            let (avail, flim, _, _) = w.health_limits(health(j), tlim);
            // A stuck motor is not commanded: it delivers its torque within the envelope at
            // its own speed, as the plant does (a non-finite speed reads as the maximum).
            let own = m.wheels.get(j).map_or(f64::NAN, |wm| wm.spin_rad_s);
            let (_, _, _, fixed_t) = w.health_limits(health(j), w.torque_limit_nm(own));
            let fx = if avail > 0.0 {
                finite_or_zero(share.clamp(-flim, flim))
            } else {
                0.0
            };
            if avail > 0.0 && fx != share {
                rep.faults.set(Faults::SATURATED);
            }
            let t = finite_or_zero(if avail > 0.0 { fx * w.radius } else { fixed_t });
            *o = t;
            *wr = WheelReport {
                f_x0_n: share,
                force_limit_n: flim,
                torque_limit_nm: if avail > 0.0 { tlim * avail } else { 0.0 },
                force_n: fx,
                lower_bound_n: -flim,
                upper_bound_n: flim,
                torque_nm: t,
                ..WheelReport::default()
            };
        }
        WheelTorques {
            count: n,
            torque_nm: out,
            faults: rep.faults,
        }
    }
}

/// The per-wheel inputs of a step (SPEC §5): lever arms from the measured steering, loads,
/// lateral forces, μ, hub speeds, the motor limits scaled by each motor's health. Returns the
/// wheels' yaw-moment capacity Σ |λ_j| F_j \[N·m\] (`ControllerParams::yaw_limit`) and the
/// load-weighted mean road μ \[–\].
fn wheel_inputs(
    params: &ControllerParams,
    wheels: &[Wheel; MAX_WHEELS],
    m: &Measurements,
    s: &mut Scratch,
    nw: usize,
) -> (f64, f64) {
    let mut yaw_cap = 0.0;
    let (mut mu_fz, mut fz_sum, mut mu_sum) = (0.0, 0.0, 0.0);
    let (u, r) = (m.speed_mps, m.yaw_rate_rad_s);
    let v = u * libm::tan(m.sideslip_rad);
    // (bits of δ, sin δ, cos δ) of the previous wheel: both wheels of an axle normally share
    // δ, so sincos is reused when the bit pattern repeats (the same input gives the same
    // output, so this is exact).
    let mut last_angle: Option<(u64, f64, f64)> = None;
    for j in 0..nw {
        let (Some(w), Some(wm)) = (wheels.get(j), m.wheels.get(j)) else {
            break;
        };
        let delta = wm.steer_rad;
        let (sn, c) = match last_angle {
            Some((bits, sn, c)) if bits == delta.to_bits() => (sn, c),
            // Unsteered wheel: sin ±0 = ±0 and cos ±0 = 1 exactly, no call needed.
            _ if delta == 0.0 => (delta, 1.0),
            _ => libm::sincos(delta),
        };
        last_angle = Some((delta.to_bits(), sn, c));
        s.sin_delta[j] = sn;
        s.cos_delta[j] = c;
        s.lambda[j] = lower::lever_arm(w.x, w.y, sn, c);
        s.fz[j] = wm.normal_load_n;
        s.mu[j] = wm.road_mu;
        s.fy[j] = wm.lateral_force_n;
        // Hub velocity in the wheel frame: body velocity plus r × position, rotated by δ_j.
        let vx_body = u - r * w.y;
        let vy_body = v + r * w.x;
        s.vx[j] = vx_body * c + vy_body * sn;
        let t_lim = w.torque_limit_nm(wm.spin_rad_s);
        let (avail, flim, fixed, fixed_t) = w.health_limits(wm.motor, t_lim);
        s.avail[j] = avail;
        s.design[j] = if w.driven { 1.0 } else { 0.0 };
        s.flim[j] = flim;
        s.fixed[j] = fixed;
        s.fixed_torque[j] = fixed_t;
        yaw_cap += s.lambda[j].abs()
            * params
                .yaw_limit
                .wheel_force_n(s.flim[j], s.mu[j], s.fz[j], s.fy[j]);
        mu_fz += wm.road_mu * wm.normal_load_n;
        fz_sum += wm.normal_load_n;
        mu_sum += wm.road_mu;
    }
    let mu_mean = if fz_sum > 0.0 {
        mu_fz / fz_sum
    } else {
        mu_sum / nw.max(1) as f64
    };
    (yaw_cap, mu_mean)
}

/// The wheel torques from the allocated forces (SPEC §5 "Actuator limits", "Wheel-slip
/// control"): T = F r, cut by the slip PID on commandable wheels; an undriven or failed wheel
/// gets 0 and a stuck one its known torque, without slip control (it cannot act). Fills the
/// per-wheel report.
fn wheel_outputs(
    params: &ControllerParams,
    wheels: &[Wheel; MAX_WHEELS],
    pids: &mut [SlipPid; MAX_WHEELS],
    m: &Measurements,
    s: &Scratch,
    rep: &mut StepReport,
    nw: usize,
) -> [f64; MAX_WHEELS] {
    let dt = params.sample_time_s;
    let slip_p = params.slip;
    let mut out = [0.0; MAX_WHEELS];
    for j in 0..nw {
        let (Some(w), Some(wm), Some(pid), Some(o), Some(wr)) = (
            wheels.get(j),
            m.wheels.get(j),
            pids.get_mut(j),
            out.get_mut(j),
            rep.wheels.get_mut(j),
        ) else {
            break;
        };
        let a = &s.out;
        let fx_cl = a.force_n[j];
        let flim = s.flim[j];
        let commandable = s.avail[j] > 0.0;
        let t_cmd = if commandable {
            fx_cl * w.radius
        } else {
            s.fixed_torque[j]
        };
        let kappa = slip_p.slip(wm.spin_rad_s, w.radius, s.vx[j]);
        let target = slip_p.target(s.mu[j]);
        let cut = if slip_p.enabled && commandable {
            let dir = if t_cmd > 0.0 {
                1.0
            } else if t_cmd < 0.0 {
                -1.0
            } else {
                0.0
            };
            let excess = if dir == 0.0 {
                -target
            } else {
                dir * kappa - target
            };
            pid.step(&slip_p, excess, dt)
        } else {
            pid.reset();
            0.0
        };
        let mut t = t_cmd * (1.0 - cut);
        if !t.is_finite() {
            t = 0.0;
            rep.faults.set(Faults::NON_FINITE);
        }
        *o = t;
        *wr = WheelReport {
            lever_arm_m: s.lambda[j],
            f_x0_n: a.initial_n[j],
            delta_f_a_n: a.yaw_adjustment_n[j],
            delta_f_b_n: a.reduction_n[j],
            force_limit_n: flim,
            torque_limit_nm: flim * w.radius,
            force_n: fx_cl,
            lower_bound_n: a.bounds_n[j].0,
            upper_bound_n: a.bounds_n[j].1,
            slip: kappa,
            slip_target: target,
            slip_cut: cut,
            torque_nm: t,
        };
    }
    out
}

/// The largest credible |ω| among the wheels \[rad/s\]; NaN (the envelope's most conservative
/// reading) if none is credible.
fn common_wheel_speed(m: &Measurements, n: usize, max: f64) -> f64 {
    let mut best = f64::NAN;
    for w in m.wheels.iter().take(n) {
        if in_range(w.spin_rad_s, max) {
            let s = w.spin_rad_s.abs();
            if !(s <= best) {
                best = s;
            }
        }
    }
    best
}

/// The M-drive baseline (SPEC §5, paper Section 5 case 1): a mechanical driveline splits the
/// driver's demand evenly over the driven wheels (undriven ones get nothing); no yaw-moment
/// control, no slip control. The equal torque is limited by the motor envelopes at the mean
/// wheel speed (all wheels alike, so the split stays even) to keep the comparison with the
/// E-drive at the same available power. Motor health is ignored: a mechanical driveline has
/// no per-wheel motors to redistribute (a fault the plant applies still acts).
#[derive(Clone, Debug)]
pub struct MDrive {
    n: usize,
    /// Number of driven wheels (≥ 1).
    driven: usize,
    wheels: [Wheel; MAX_WHEELS],
    mean_radius: f64,
    limits: MeasurementLimits,
    decay_s: f64,
    dt: f64,
    demand: DemandHold,
}

impl MDrive {
    /// Builds the baseline from the same parameters as the E-drive (uses the wheels, the
    /// sample time, the limits and the fault decay).
    pub fn new(params: &ControllerParams) -> Result<Self, ConfigError> {
        params.validate_wheels()?;
        let mut wheels = [Wheel::UNUSED; MAX_WHEELS];
        let (mut sum_r, mut driven) = (0.0, 0usize);
        for (w, p) in wheels.iter_mut().zip(params.wheels()) {
            *w = Wheel::from_params(p);
            if w.driven {
                sum_r += p.rolling_radius_m;
                driven += 1;
            }
        }
        // validate_wheels refuses a vehicle without a driven wheel, so driven ≥ 1.
        let driven = driven.max(1);
        Ok(Self {
            n: params.wheel_count,
            driven,
            wheels,
            mean_radius: sum_r / driven as f64,
            limits: params.limits,
            decay_s: params.fault_demand_decay_s,
            dt: params.sample_time_s,
            demand: DemandHold { last: 0.0 },
        })
    }

    /// One step: equal torque T = F_demand r̄ / n on each of the n driven wheels \[N·m\] (r̄
    /// their mean rolling radius), 0 on undriven ones. Bad measurements set flags; a bad
    /// demand is held and decays; torques are always finite.
    pub fn step(&mut self, m: &Measurements) -> WheelTorques {
        let n = self.n;
        let faults = validate(m, n, &self.limits);
        let demand = self.demand.update(m, &self.limits, self.decay_s, self.dt);
        // Mean credible wheel speed.
        let (mut sum, mut cnt) = (0.0, 0usize);
        for w in m.wheels.iter().take(n) {
            if in_range(w.spin_rad_s, self.limits.max_spin_rad_s) {
                sum += w.spin_rad_s.abs();
                cnt += 1;
            }
        }
        let omega = if cnt > 0 { sum / cnt as f64 } else { f64::NAN };
        let t_lim = self
            .wheels
            .iter()
            .take(n)
            .filter(|w| w.driven)
            .map(|w| w.motor.wheel_torque_limit_nm(omega))
            .fold(f64::INFINITY, f64::min);
        let t_req = demand * self.mean_radius / self.driven as f64;
        let t = finite_or_zero(t_req.clamp(-t_lim, t_lim));
        let mut f = faults;
        if t != t_req {
            f.set(Faults::SATURATED);
        }
        let mut out = [0.0; MAX_WHEELS];
        for (o, w) in out.iter_mut().zip(self.wheels.iter()).take(n) {
            *o = if w.driven { t } else { 0.0 };
        }
        WheelTorques {
            count: n,
            torque_nm: out,
            faults: f,
        }
    }
}

/// Either drive, so a scenario runner can hold one without generics.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum DriveController {
    /// The hierarchical E-drive controller.
    EDrive(Controller),
    /// The mechanical-driveline baseline.
    MDrive(MDrive),
}

impl DriveController {
    /// One step of whichever drive it holds.
    pub fn step(&mut self, m: &Measurements) -> WheelTorques {
        match self {
            DriveController::EDrive(c) => c.step(m),
            DriveController::MDrive(c) => c.step(m),
        }
    }

    /// The E-drive's last-step introspection; `None` for the M-drive.
    pub fn last_step(&self) -> Option<&StepReport> {
        match self {
            DriveController::EDrive(c) => Some(c.last_step()),
            DriveController::MDrive(_) => None,
        }
    }
}
