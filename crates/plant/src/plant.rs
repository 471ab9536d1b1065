//! The plant itself: state, one fixed step, static equilibrium. The equations are derived in
//! the crate docs; comments here point to the numbered equations there, (P1)–(P12).
// Index loops mirror the matrix notation of the derivation.
#![allow(clippy::needless_range_loop)]

use multiaxle_tire::{
    FialaTire, LinearTire, Tire, TireEvaluation, TireInput, TireModel, TireSide, UaTire,
};

use crate::math::{
    atan, factor_spd6, factor_spd6_after_block3, solve_dense, substitute_spd6, EulerTrig, M3, V3,
};
use crate::motor::{clamp_nan, shaft_torque_limit_nm, MotorCondition, MotorFault};
use crate::params::{BumpStop, IntegrationScheme, MotorParams, PlantError, PlantParams};
use crate::steering::wheel_angle_cos_sin;
use multiaxle_world::Road;

/// Width of the sign blend of the rolling-resistance moment around zero rolling speed
/// \[m/s\]: the moment reverses smoothly instead of chattering at standstill.
const ROLLING_RESISTANCE_BLEND_MPS: f64 = 0.1;

/// What drives the plant during one step.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantInputs {
    /// Commanded first-axle inner road-wheel angle δ_1 \[rad\] (SPEC §1: δ_f), > 0 steers left.
    pub steer_rad: f64,
    /// Commanded torque per wheel at the wheel (after the reducer) \[N·m\], > 0 drives forward;
    /// wheel index = 2·axle + (0 left, 1 right). Clamped to the motor envelope.
    pub wheel_torque_nm: Vec<f64>,
}

impl PlantInputs {
    /// Straight ahead, no torque, for `wheel_count` wheels.
    pub fn zeros(wheel_count: usize) -> Self {
        Self {
            steer_rad: 0.0,
            wheel_torque_nm: vec![0.0; wheel_count],
        }
    }
}

/// Integrated state of one wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelState {
    /// Suspension travel along the wheel's travel direction from the design position,
    /// bump (wheel up relative to the body) positive \[m\].
    pub travel_m: f64,
    /// Travel rate \[m/s\].
    pub travel_rate_mps: f64,
    /// Spin rate relative to the wheel carrier, forward rolling positive \[rad/s\].
    pub omega_radps: f64,
    /// Transient longitudinal slip κ' (relaxation state) \[–\].
    pub kappa: f64,
    /// Transient lateral slip tan α' (relaxation state) \[–\].
    pub tan_alpha: f64,
    /// Torque delivered at the wheel by motor and reducer \[N·m\].
    pub torque_nm: f64,
}

/// The full integrated state (6 + 2N + 2N DOF plus relaxation, motor-lag and steering-lag
/// states).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Simulation time \[s\].
    pub time_s: f64,
    /// Sprung CG position in the world frame \[m\] (z: height above the road).
    pub position_m: [f64; 3],
    /// Roll angle φ (ZYX Tait–Bryan, ISO 8855) \[rad\].
    pub roll_rad: f64,
    /// Pitch angle θ, nose down positive \[rad\].
    pub pitch_rad: f64,
    /// Yaw angle ψ (heading) \[rad\].
    pub yaw_rad: f64,
    /// Sprung CG velocity, world frame \[m/s\].
    pub velocity_mps: [f64; 3],
    /// Sprung-body angular velocity (p, q, r) in body axes \[rad/s\].
    pub angular_velocity_radps: [f64; 3],
    /// Delivered first-axle road-wheel angle δ_1 (after the actuator lag) \[rad\].
    pub steer_rad: f64,
    /// Per-wheel states.
    pub wheels: Vec<WheelState>,
}

/// Body quantities at the output instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyOutput {
    /// Whole-vehicle CG position, world frame \[m\].
    pub cg_position_m: [f64; 3],
    /// Sprung CG position, world frame \[m\].
    pub sprung_cg_position_m: [f64; 3],
    /// Roll angle \[rad\].
    pub roll_rad: f64,
    /// Pitch angle \[rad\].
    pub pitch_rad: f64,
    /// Yaw angle ψ \[rad\].
    pub yaw_rad: f64,
    /// Heave of the sprung CG relative to its static height \[m\].
    pub heave_m: f64,
    /// Roll rate φ' \[rad/s\].
    pub roll_rate_radps: f64,
    /// Pitch rate θ' \[rad/s\].
    pub pitch_rate_radps: f64,
    /// Heave rate of the sprung CG (world vertical velocity) \[m/s\].
    pub heave_rate_mps: f64,
    /// Longitudinal velocity u of the whole-vehicle CG in the heading frame \[m/s\].
    pub u_mps: f64,
    /// Lateral velocity v of the whole-vehicle CG in the heading frame \[m/s\].
    pub v_mps: f64,
    /// Yaw rate r = ψ' \[rad/s\].
    pub r_radps: f64,
    /// Body sideslip β = atan(v/u) at the whole-vehicle CG \[rad\] (0 when u = 0).
    pub beta_rad: f64,
    /// Longitudinal acceleration a_x = u' − v r of the whole-vehicle CG \[m/s²\].
    pub ax_mps2: f64,
    /// Lateral acceleration a_y = v' + u r of the whole-vehicle CG \[m/s²\].
    pub ay_mps2: f64,
    /// Vertical acceleration of the whole-vehicle CG \[m/s²\].
    pub az_mps2: f64,
    /// Sprung CG velocity, world frame \[m/s\].
    pub sprung_velocity_mps: [f64; 3],
    /// Sprung-body angular velocity in body axes \[rad/s\].
    pub angular_velocity_body_radps: [f64; 3],
    /// Aerodynamic drag force magnitude along the heading (positive resists forward
    /// motion) \[N\].
    pub drag_force_n: f64,
    /// Current height of the centre of pressure above the road \[m\].
    pub drag_cp_height_m: f64,
    /// Power of the drag force on the vehicle (≤ 0 when moving) \[W\].
    pub drag_power_w: f64,
}

/// Per-wheel quantities at the output instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelOutput {
    /// Suspension travel, bump positive \[m\].
    pub travel_m: f64,
    /// Suspension travel rate \[m/s\].
    pub travel_rate_mps: f64,
    /// Spring (and bump stop) force along the travel, compression positive \[N\].
    pub spring_force_n: f64,
    /// Damper force along the travel, resisting bump positive \[N\].
    pub damper_force_n: f64,
    /// Tire radial deflection r_0 − z_wheel-centre (negative: off the ground) \[m\].
    pub tire_deflection_m: f64,
    /// Tire deflection rate \[m/s\].
    pub tire_deflection_rate_mps: f64,
    /// Vertical load F_z ≥ 0 \[N\].
    pub fz_n: f64,
    /// Longitudinal tire force F_x applied this step, tire frame \[N\].
    pub fx_n: f64,
    /// Lateral tire force F_y applied this step, tire frame \[N\].
    pub fy_n: f64,
    /// Aligning moment M_z \[N·m\].
    pub mz_nm: f64,
    /// Rolling-resistance moment of the road on the wheel about its axle \[N·m\].
    pub rolling_resistance_nm: f64,
    /// Spin rate ω \[rad/s\].
    pub omega_radps: f64,
    /// Spin acceleration used this step \[rad/s²\].
    pub omega_dot_radps2: f64,
    /// Spin angular momentum H = (J_wheel + i·J_rotor)·ω about the axle \[N·m·s\].
    pub spin_momentum_nms: f64,
    /// Transient longitudinal slip κ' fed to the tire \[–\].
    pub kappa: f64,
    /// Transient slip angle α' fed to the tire \[rad\].
    pub alpha_rad: f64,
    /// Longitudinal speed of the contact point in the tire frame V_x \[m/s\].
    pub vx_mps: f64,
    /// Longitudinal slip velocity V_sx = V_x − ω r (r = loaded radius) \[m/s\].
    pub slip_velocity_x_mps: f64,
    /// Lateral slip velocity V_sy of the contact point \[m/s\].
    pub slip_velocity_y_mps: f64,
    /// Loaded (and slip) radius r \[m\].
    pub radius_m: f64,
    /// Delivered wheel torque \[N·m\].
    pub torque_nm: f64,
    /// Envelope at the current speed at the wheel (lower, upper) \[N·m\].
    pub torque_limits_nm: (f64, f64),
    /// Motor shaft power (positive motoring) \[W\].
    pub motor_shaft_power_w: f64,
    /// Reducer loss ≥ 0 \[W\].
    pub reducer_loss_w: f64,
    /// Road-wheel steering angle δ_j \[rad\].
    pub steer_rad: f64,
    /// Contact point, world frame \[m\].
    pub contact_m: [f64; 3],
    /// Wheel centre, world frame \[m\].
    pub centre_m: [f64; 3],
    /// Wheel-centre velocity, world frame \[m/s\].
    pub centre_velocity_mps: [f64; 3],
    /// Axle (spin-axis) unit vector, world frame \[–\].
    pub axle_direction: [f64; 3],
    /// Road friction at the contact point \[–\].
    pub mu: f64,
    /// Inclination γ passed to the tire \[rad\], ISO (> 0: the wheel top leans toward −y):
    /// the body's lean plus the wheel's camber relative to the body (P1b).
    pub gamma_rad: f64,
    /// Anti-roll bar force along the travel, compression positive \[N\] (P1b); acts with
    /// `spring_force_n` and `damper_force_n`.
    pub anti_roll_force_n: f64,
}

/// Everything reported by one step. Forces, accelerations and the kinematics they were
/// evaluated with refer to the same instant `time_s`: the plant's current time, the end of
/// the step just taken (and the instant the next step starts from).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantOutputs {
    /// Instant of the evaluation \[s\].
    pub time_s: f64,
    /// Body.
    pub body: BodyOutput,
    /// Wheels, index 2·axle + (0 left, 1 right).
    pub wheels: Vec<WheelOutput>,
}

#[derive(Clone, Debug)]
struct WheelConst {
    /// Design wheel-centre position relative to the sprung CG, body frame \[m\].
    a: V3,
    /// Unit travel direction (bump), body frame.
    e: V3,
    /// n = e × a = e × ρ (independent of the travel).
    n: V3,
    /// The y and z components of e (its x component is zero, see (P1)).
    ey: f64,
    ez: f64,
    m_u: f64,
    inv_m_u: f64,
    k_s: f64,
    c_s: f64,
    preload: f64,
    bump: Option<BumpStop>,
    k_t: f64,
    c_t: f64,
    r0: f64,
    sigma_x: f64,
    sigma_y: f64,
    f_rr: f64,
    /// Spin inertia seen by ω: J_wheel + i² J_rotor.
    j_spin: f64,
    /// Angular-momentum coefficient: J_wheel + i J_rotor.
    h_coef: f64,
    steered: bool,
    l_ik: f64,
    y_design: f64,
    motor: MotorParams,
    /// 1 / reducer efficiency.
    inv_efficiency: f64,
    /// Wheel-side envelope factors: η·i (motoring) and i/η (regenerating).
    k_motoring: f64,
    k_regen: f64,
    motor_lag: f64,
    /// Factor of the motor lag's mean over one step: T̄ = T_n + (T* − T_n)·factor.
    motor_mean: f64,
    /// 1 / j_spin.
    inv_j_spin: f64,
    /// Fault condition of the motor ([`Plant::set_motor_fault`]).
    condition: MotorCondition,
    /// Anti-roll bar rate on the travel difference, K_bar / B² \[N/m\] (P1b); 0 for none.
    k_bar: f64,
    /// ISO inclination this wheel's camber adds at the design position \[rad\] and per
    /// metre of bump travel \[rad/m\] (P1b): −camber on the left, +camber on the right.
    gamma_static: f64,
    gamma_gain: f64,
    /// Whether the wheel has any camber (static or gain): otherwise the inclination is the
    /// body's alone, computed as before the camber existed.
    has_camber: bool,
}

impl WheelConst {
    /// Wheel-side torque limits (lower, upper) at spin rate `omega` \[N·m\]: as
    /// [`crate::motor::wheel_torque_limits_nm`], with the reducer factors taken once.
    #[inline]
    fn torque_limits(&self, omega: f64) -> (f64, f64) {
        let m = &self.motor;
        if m.failed {
            return (0.0, 0.0);
        }
        let t = shaft_torque_limit_nm(m, m.reducer_ratio * omega);
        let motoring = self.k_motoring * t;
        let regen = self.k_regen * t;
        let limits = if omega > 0.0 {
            (-regen, motoring)
        } else if omega < 0.0 {
            (-motoring, regen)
        } else {
            (-motoring, motoring)
        };
        self.condition.limits(limits)
    }
}

/// Per-wheel intermediate results of one evaluation, passed between its loops.
#[derive(Clone, Copy, Debug, Default)]
struct Scratch {
    rho: V3,
    /// Horizontal tire heading x̂_t (x, y).
    xt: (f64, f64),
    yw: V3,
    zc: f64,
    r_g: f64,
    /// r, the model's (F_x, F_y), κ' and tan α' of the previous evaluation (the AB2
    /// history).
    r_g_prev: f64,
    f_prev: (f64, f64),
    kappa_prev: f64,
    tan_alpha_prev: f64,
    g_y: f64,
    tin: TireInput,
    /// The tire input before a re-evaluation after an actuator jump (see
    /// [`Plant::reevaluate_after_actuator_jump`]).
    tin_before_jump: TireInput,
    /// UA load laws (C_s, C_α, C_γ) at this F_z.
    stiffnesses: (f64, f64, f64),
    tire: TireEvaluation,
    travel_base: f64,
    steer_cos: f64,
    steer_sin: f64,
    steer_angle: f64,
    travel_acc: f64,
    limits: (f64, f64),
    /// Rolling-resistance moment of the evaluation and of the previous one \[N·m\], and the
    /// previous spin rate \[rad/s\] (the AB2 history).
    m_rr: f64,
    m_rr_prev: f64,
    omega_prev: f64,
    /// Carried contact-point velocity (V_x, V_y) in the tire frame at this and the previous
    /// evaluation (the AB2 history).
    v_tire: (f64, f64),
    v_tire_prev: (f64, f64),
    /// s̈ of the previous step (the AB2 history).
    travel_acc_prev: f64,
    /// Anti-roll bar force along the travel, compression positive \[N\] (P1b).
    bar_force: f64,
}

/// The nonlinear N-axle vehicle (SPEC §6).
#[derive(Clone, Debug)]
pub struct Plant {
    params: PlantParams,
    road: Road,
    wc: Vec<WheelConst>,
    tires: TireSet,
    state: PlantState,
    scratch: Vec<Scratch>,
    outputs: PlantOutputs,
    h: f64,
    inv_h: f64,
    steer_lag: f64,
    inertia: V3,
    total_mass: f64,
    l_1k: f64,
    track_1: f64,
    cp_offset: V3,
    static_height: f64,
    steer_cache: f64,
    acc_v: V3,
    acc_w: V3,
    /// Whether any axle has an anti-roll bar (P1b).
    has_bars: bool,
    /// Rotation world ← body of the last evaluation (reused by the update).
    rot: M3,
    /// Sines and cosines of the body angles of the last evaluation.
    trig: EulerTrig,
    /// The factored mass matrix of the last evaluation.
    mass: MassFactor,
    /// Σ m_u e nᵀ with n = e × a (constant, see the evaluation).
    e_n_const: M3,
    /// Upper triangle (00 01 02 11 12 22) of Σ m_u n nᵀ.
    nn_const: [f64; 6],
    failed: Option<PlantError>,
    scheme: IntegrationScheme,
    /// Whether the previous step's accelerations are the history of the current state.
    history_valid: bool,
    /// World-frame V̇ and body ω̇ of the previous step (the AB2 history).
    dv_prev: V3,
    acc_w_prev: V3,
}

impl Plant {
    /// Builds the plant on a uniform μ = 0.8 road and settles it to static equilibrium.
    pub fn new(params: PlantParams) -> Result<Plant, PlantError> {
        Self::with_road(params, Road::default())
    }

    /// Builds the plant on `road` and settles it to static equilibrium.
    pub fn with_road(params: PlantParams, road: Road) -> Result<Plant, PlantError> {
        params.validate()?;
        let h = params.integration.step_s;
        let x_k = params.axles[params.steering.reference_axle_index].x_m;
        let (wc, a_const) = Self::wheel_constants(&params);
        let n = wc.len();
        let (e_n_const, nn_const) = Self::coupling_constants(&wc);
        let tires = Self::mounted_tires(&params);
        let state = PlantState {
            time_s: 0.0,
            position_m: [0.0, 0.0, params.sprung_cg_height_m],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            yaw_rad: 0.0,
            velocity_mps: [0.0; 3],
            angular_velocity_radps: [0.0; 3],
            steer_rad: 0.0,
            wheels: vec![WheelState::default(); n],
        };
        let mut plant = Plant {
            h,
            inv_h: 1.0 / h,
            steer_lag: lag_factor(
                h,
                lag_resolved(h, params.steering.actuator_time_constant_s.unwrap_or(0.0)),
            ),
            inertia: V3::new(
                params.sprung_roll_inertia_kg_m2,
                params.sprung_pitch_inertia_kg_m2,
                params.sprung_yaw_inertia_kg_m2,
            ),
            total_mass: params.total_mass_kg(),
            l_1k: params.axles[0].x_m - x_k,
            track_1: params.axles[0].track_m,
            cp_offset: V3::new(
                0.0,
                0.0,
                params.aero.centre_of_pressure_height_m - params.sprung_cg_height_m,
            ),
            static_height: params.sprung_cg_height_m,
            steer_cache: f64::NAN,
            acc_v: V3::ZERO,
            acc_w: V3::ZERO,
            has_bars: params
                .axles
                .iter()
                .any(|a| a.anti_roll_stiffness_nm_per_rad != 0.0),
            rot: M3::IDENTITY,
            trig: EulerTrig::new(0.0, 0.0, 0.0),
            mass: MassFactor::new(&a_const),
            e_n_const,
            nn_const,
            failed: None,
            scheme: params.integration.scheme,
            history_valid: false,
            dv_prev: V3::ZERO,
            acc_w_prev: V3::ZERO,
            road,
            wc,
            tires,
            state,
            scratch: vec![Scratch::default(); n],
            outputs: PlantOutputs {
                time_s: 0.0,
                body: BodyOutput::default(),
                wheels: vec![WheelOutput::default(); n],
            },
            params,
        };
        plant.settle()?;
        Ok(plant)
    }

    /// The per-wheel constants in wheel order (2·axle + side, left first) and the constant
    /// part of the translational mass matrix, m_s I + Σ m_u (I − e eᵀ): each unsprung mass
    /// moves with the body except along its travel direction e (SPEC §6 plant structure).
    fn wheel_constants(params: &PlantParams) -> (Vec<WheelConst>, M3) {
        let mut wc = Vec::with_capacity(params.wheel_count());
        let mut a_const = M3::IDENTITY;
        for r in a_const.0.iter_mut() {
            for c in r.iter_mut() {
                *c *= params.sprung_mass_kg;
            }
        }
        for ax in &params.axles {
            for side in 0..2 {
                let w = Self::wheel_const(params, ax, side);
                let p_perp = M3::perp_projector(w.e);
                for (r, row) in p_perp.0.iter().enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        a_const.0[r][c] += ax.unsprung_mass_kg * v;
                    }
                }
                wc.push(w);
            }
        }
        (wc, a_const)
    }

    /// The constants of wheel `side` (0 left, 1 right) of axle `ax`.
    fn wheel_const(
        params: &PlantParams,
        ax: &crate::params::AxleParams,
        side: usize,
    ) -> WheelConst {
        let g = params.gravity_mps2;
        let h = params.integration.step_s;
        let x_k = params.axles[params.steering.reference_axle_index].x_m;
        let tp = *ax.tire.properties();
        let sgn = if side == 0 { 1.0 } else { -1.0 };
        let y = sgn * 0.5 * ax.track_m;
        // (P1) travel inclined in the body y–z plane so that the normal to the travel
        // through the contact point meets the centre line at the roll-centre height:
        // tan γ = 2 h_rc / B, the wheel moves outward as it rises on both sides.
        let tan_g = 2.0 * ax.roll_centre_height_m / ax.track_m;
        let cg = 1.0 / (1.0 + tan_g * tan_g).sqrt();
        let e = V3::new(0.0, sgn * tan_g * cg, cg);
        let zc = tp.unloaded_radius_m
            - (ax.spring_preload_n + ax.unsprung_mass_kg * g) / tp.vertical_stiffness_n_per_m;
        let m = ax.motors[side];
        let motor_tau = lag_resolved(h, m.time_constant_s);
        let j_spin =
            ax.wheel_spin_inertia_kg_m2 + m.reducer_ratio * m.reducer_ratio * m.rotor_inertia_kg_m2;
        WheelConst {
            a: V3::new(
                ax.x_m - params.sprung_cg_x_m,
                y,
                zc - params.sprung_cg_height_m,
            ),
            e,
            n: e.cross(V3::new(
                ax.x_m - params.sprung_cg_x_m,
                y,
                zc - params.sprung_cg_height_m,
            )),
            ey: e.y,
            ez: e.z,
            m_u: ax.unsprung_mass_kg,
            inv_m_u: 1.0 / ax.unsprung_mass_kg,
            k_s: ax.spring_rate_n_per_m,
            c_s: ax.damper_ns_per_m,
            preload: ax.spring_preload_n,
            bump: ax.bump_stop,
            k_t: tp.vertical_stiffness_n_per_m,
            c_t: tp.vertical_damping_ns_per_m,
            r0: tp.unloaded_radius_m,
            sigma_x: tp.relaxation_length_x_m,
            sigma_y: tp.relaxation_length_y_m,
            f_rr: tp.rolling_resistance,
            j_spin,
            h_coef: ax.wheel_spin_inertia_kg_m2 + m.reducer_ratio * m.rotor_inertia_kg_m2,
            steered: ax.steered,
            l_ik: ax.x_m - x_k,
            y_design: y,
            motor: m,
            inv_efficiency: 1.0 / m.reducer_efficiency,
            k_motoring: m.reducer_efficiency * m.reducer_ratio,
            k_regen: m.reducer_ratio / m.reducer_efficiency,
            motor_lag: lag_factor(h, motor_tau),
            motor_mean: match params.integration.scheme {
                IntegrationScheme::SemiImplicitEuler => lag_factor(h, motor_tau),
                IntegrationScheme::ImexAb2 => lag_mean_factor(h, motor_tau),
            },
            inv_j_spin: 1.0 / j_spin,
            condition: MotorCondition::Healthy,
            k_bar: ax.anti_roll_stiffness_nm_per_rad / (ax.track_m * ax.track_m),
            // ISO γ > 0 leans the top toward −y: outward camber is −γ on the left.
            gamma_static: -sgn * ax.static_camber_rad,
            gamma_gain: -sgn * ax.camber_gain_rad_per_m,
            has_camber: ax.static_camber_rad != 0.0 || ax.camber_gain_rad_per_m != 0.0,
        }
    }

    /// Σ m_u e nᵀ and the upper triangle (00 01 02 11 12 22) of Σ m_u n nᵀ with n = e × a,
    /// the state-independent parts of the body–wheel coupling (see the evaluation).
    fn coupling_constants(wc: &[WheelConst]) -> (M3, [f64; 6]) {
        let mut e_n_const = M3::ZERO;
        let mut nn_const = [0.0; 6];
        for c in wc {
            let ea = c.e.to_array();
            let na = c.e.cross(c.a).to_array();
            for a in 0..3 {
                for b in 0..3 {
                    e_n_const.0[a][b] += c.m_u * ea[a] * na[b];
                }
            }
            let mut k = 0;
            for a in 0..3 {
                for b in a..3 {
                    nn_const[k] += c.m_u * (na[a] * na[b]);
                    k += 1;
                }
            }
        }
        (e_n_const, nn_const)
    }

    /// One tire per wheel, in wheel order (2·axle + side), each mounted on its own side: a
    /// `.tir` tire on the side other than its TYRESIDE is the file's mirror image (tire crate,
    /// mf52 doc). Built once, so the step has no side logic.
    fn mounted_tires(params: &PlantParams) -> TireSet {
        TireSet::new(
            params
                .axles
                .iter()
                .flat_map(|a| {
                    [
                        a.tire.mounted_on(TireSide::Left),
                        a.tire.mounted_on(TireSide::Right),
                    ]
                })
                .collect(),
        )
    }

    /// The parameters the plant was built with.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }
    /// The road.
    pub fn road(&self) -> &Road {
        &self.road
    }
    /// Replaces the road (friction map).
    pub fn set_road(&mut self, road: Road) {
        self.road = road;
        // The outputs and the next step start from an evaluation on the new road; its
        // forces may jump (another μ under a wheel).
        self.reevaluate_after_jump();
    }
    /// The current integrated state (at `time_s()`).
    pub fn state(&self) -> &PlantState {
        &self.state
    }
    /// Outputs of the last evaluation (see [`PlantOutputs`] for the instant).
    pub fn outputs(&self) -> &PlantOutputs {
        &self.outputs
    }
    /// Current simulation time \[s\].
    pub fn time_s(&self) -> f64 {
        self.state.time_s
    }
    /// Fixed time step \[s\].
    pub fn step_s(&self) -> f64 {
        self.h
    }
    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.wc.len()
    }
    /// Marks the motor of `wheel` failed (zero torque from the next step on) or repaired.
    /// Out-of-range indices are ignored.
    pub fn set_motor_failed(&mut self, wheel: usize, failed: bool) {
        if let Some(w) = self.wc.get_mut(wheel) {
            w.motor.failed = failed;
            // The motor envelope of the outputs and of the next step: refresh it.
            self.refresh_limits();
            self.evaluate();
        }
    }

    /// Applies a motor fault to `wheel` from the next step on (`None` repairs it): a failed
    /// motor delivers zero torque, a stuck one keeps the torque it delivers now whatever is
    /// commanded, a derated one has its envelope scaled (see [`crate::motor`]). Returns the
    /// condition applied (a stuck motor's frozen torque). An undriven wheel stays without
    /// torque. Errors name the bad argument: a wheel index out of range or a fraction outside
    /// \[0, 1\].
    pub fn set_motor_fault(
        &mut self,
        wheel: usize,
        fault: Option<MotorFault>,
    ) -> Result<MotorCondition, PlantError> {
        let n = self.wc.len();
        let Some(torque_nm) = self.state.wheels.get(wheel).map(|w| w.torque_nm) else {
            return Err(PlantError::InvalidParams {
                field: "motor_fault.wheel".into(),
                message: format!("wheel index {wheel} is out of range 0..{n}"),
            });
        };
        let condition = match fault {
            None => MotorCondition::Healthy,
            Some(MotorFault::Failed) => MotorCondition::Failed,
            Some(MotorFault::Stuck) => MotorCondition::Stuck { torque_nm },
            Some(MotorFault::Derated { fraction }) if (0.0..=1.0).contains(&fraction) => {
                MotorCondition::Derated { fraction }
            }
            Some(MotorFault::Derated { fraction }) => {
                return Err(PlantError::InvalidParams {
                    field: "motor_fault.fraction".into(),
                    message: format!("must be in [0, 1], got {fraction}"),
                })
            }
        };
        if let Some(w) = self.wc.get_mut(wheel) {
            w.condition = condition;
        }
        self.refresh_limits();
        self.evaluate();
        Ok(condition)
    }

    /// The fault condition of `wheel`'s motor; `None` for an index out of range.
    pub fn motor_condition(&self, wheel: usize) -> Option<MotorCondition> {
        self.wc.get(wheel).map(|w| w.condition)
    }

    /// Puts the vehicle at forward speed `speed_mps` along its heading with every wheel
    /// freely rolling, keeping the static suspension state. Slip and motor states reset.
    pub fn set_forward_speed(&mut self, speed_mps: f64) {
        self.reset_history();
        let (s, c) = self.state.yaw_rad.sin_cos();
        self.state.velocity_mps = [c * speed_mps, s * speed_mps, 0.0];
        self.state.angular_velocity_radps = [0.0; 3];
        self.evaluate();
        for (w, o) in self.state.wheels.iter_mut().zip(self.outputs.wheels.iter()) {
            w.omega_radps = speed_mps / o.radius_m;
            w.kappa = 0.0;
            w.tan_alpha = 0.0;
            w.torque_nm = 0.0;
            w.travel_rate_mps = 0.0;
        }
        self.reset_history();
        self.evaluate();
    }

    /// Finds the static equilibrium at the current x, y and yaw: zero velocities, and heave,
    /// roll, pitch and every suspension travel such that all accelerations vanish (Newton's
    /// method on the plant's own force model, finite-difference Jacobian). Resets slip,
    /// spin, steering and motor states.
    pub fn settle(&mut self) -> Result<(), PlantError> {
        self.state.velocity_mps = [0.0; 3];
        self.state.angular_velocity_radps = [0.0; 3];
        self.state.steer_rad = 0.0;
        for w in self.state.wheels.iter_mut() {
            *w = WheelState {
                travel_m: w.travel_m,
                ..WheelState::default()
            };
        }
        self.reset_history();
        let n = self.wc.len();
        let dim = 3 + n;
        let mut q = vec![0.0; dim];
        q[0] = self.state.position_m[2];
        q[1] = self.state.roll_rad;
        q[2] = self.state.pitch_rad;
        for j in 0..n {
            q[3 + j] = self.state.wheels[j].travel_m;
        }
        let mut res = vec![0.0; dim];
        let mut res_p = vec![0.0; dim];
        let mut jac = vec![vec![0.0; dim]; dim];
        let scale_ok = 1e-10 * self.params.gravity_mps2;
        for _iter in 0..30 {
            self.static_residual(&q, &mut res);
            let worst = res.iter().fold(0.0_f64, |m, r| m.max(r.abs()));
            if !worst.is_finite() {
                return Err(PlantError::Settle("non-finite residual".into()));
            }
            if worst < scale_ok {
                self.apply_static(&q);
                self.state.velocity_mps = [0.0; 3];
                self.static_height = q[0];
                self.reset_history();
                self.evaluate();
                return Ok(());
            }
            for c in 0..dim {
                let dq = if c == 1 || c == 2 { 1e-7 } else { 1e-6 };
                let keep = q[c];
                q[c] = keep + dq;
                self.static_residual(&q, &mut res_p);
                q[c] = keep;
                for r in 0..dim {
                    jac[r][c] = (res_p[r] - res[r]) / dq;
                }
            }
            let mut step: Vec<f64> = res.iter().map(|r| -r).collect();
            if solve_dense(&mut jac, &mut step).is_none() {
                return Err(PlantError::Settle("singular Jacobian".into()));
            }
            for (qi, s) in q.iter_mut().zip(step.iter()) {
                *qi += s;
            }
        }
        Err(PlantError::Settle(
            "Newton iteration did not converge in 30 steps".into(),
        ))
    }

    /// Motor envelopes at the current spin rates (a step keeps them up to date; this is for
    /// the state changes made outside a step).
    fn refresh_limits(&mut self) {
        for ((c, w), s) in self
            .wc
            .iter()
            .zip(self.state.wheels.iter())
            .zip(self.scratch.iter_mut())
        {
            s.limits = c.torque_limits(w.omega_radps);
        }
    }

    /// Forgets the multistep history (the next step starts the scheme afresh) after the state
    /// was changed outside a step, and refreshes the motor envelopes.
    fn reset_history(&mut self) {
        self.history_valid = false;
        self.refresh_limits();
    }

    fn apply_static(&mut self, q: &[f64]) {
        self.state.position_m[2] = q[0];
        self.state.roll_rad = q[1];
        self.state.pitch_rad = q[2];
        for (j, w) in self.state.wheels.iter_mut().enumerate() {
            w.travel_m = q[3 + j];
        }
    }

    fn static_residual(&mut self, q: &[f64], res: &mut [f64]) {
        self.apply_static(q);
        self.evaluate();
        res[0] = self.rot.mul_v(self.acc_v).z;
        res[1] = self.acc_w.x;
        res[2] = self.acc_w.y;
        for j in 0..self.wc.len() {
            res[3 + j] = self.scratch[j].travel_acc;
        }
    }

    /// Advances one fixed step with `inputs` held over it (zero-order hold).
    pub fn step(&mut self, inputs: &PlantInputs) -> Result<&PlantOutputs, PlantError> {
        self.advance(inputs)?;
        // Forces, accelerations and outputs at the new state: the start of the next step.
        self.evaluate();
        Ok(&self.outputs)
    }

    /// The part of [`Plant::step`] before the closing evaluation: the actuators, the implicit
    /// spin and slip, the body and suspension update and the state check. The state is then
    /// at the end of the step but the outputs are not; [`Plant::step`] evaluates next.
    #[inline(always)]
    pub(crate) fn advance(&mut self, inputs: &PlantInputs) -> Result<(), PlantError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let n = self.wc.len();
        if inputs.wheel_torque_nm.len() != n {
            return Err(PlantError::InputLength {
                expected: n,
                got: inputs.wheel_torque_nm.len(),
            });
        }
        let h = self.h;
        let inv_h = self.inv_h;
        let v_low = self.params.integration.low_speed_mps;
        let second_order = self.scheme == IntegrationScheme::ImexAb2;
        // (P11) A lag-free actuator takes the held command at once. The last evaluation (at
        // the end of the previous step) saw the previous angle or torque: repeat it at the new
        // one, only when a command changed (`!=`, so that −0 and +0 are one command and a NaN
        // is always taken, to fail the step).
        let mut jump = false;
        if self.steer_lag >= 1.0 && inputs.steer_rad != self.state.steer_rad {
            self.state.steer_rad = inputs.steer_rad;
            jump = true;
        }
        for ((c, ws), (sc, &cmd)) in self
            .wc
            .iter()
            .zip(self.state.wheels.iter_mut())
            .zip(self.scratch.iter().zip(inputs.wheel_torque_nm.iter()))
        {
            if c.motor_lag >= 1.0 {
                let t = clamp_nan(c.condition.command(cmd), sc.limits.0, sc.limits.1);
                if t != ws.torque_nm {
                    ws.torque_nm = t;
                    jump = true;
                }
            }
        }
        if jump {
            #[cfg(test)]
            let full = jump_reuse::FORCE_FULL.with(|f| f.get());
            #[cfg(not(test))]
            let full = false;
            if full {
                self.reevaluate_after_jump();
            } else {
                self.reevaluate_after_actuator_jump();
            }
        }
        let (c0, c1) = if second_order && self.history_valid {
            (1.5, -0.5)
        } else {
            (1.0, 0.0)
        };
        // Actuator lags are solved exactly over the step (P11).
        let steer_next =
            self.state.steer_rad + (inputs.steer_rad - self.state.steer_rad) * self.steer_lag;

        // Weight of the new velocity in the position update: 1 (Euler) or 1/2 (trapezoid).
        let (pw_new, pw_old) = if second_order { (0.5, 0.5) } else { (1.0, 0.0) };

        // Per wheel, in one pass over the wheel states:
        // (P7)–(P8) spin and slip, implicit with weight θ (1 backward Euler, 1/2
        // Crank–Nicolson; X_θ = θ X + (1 − θ) X_n), forced by the body-driven slip
        // velocities at t_n (Euler) or extrapolated to mid-step (AB2), with the evaluation's
        // tire force linearised by its own slopes; then (P12) the wheel's own states take
        // their new values (travel as the body below).
        let theta = if second_order { 0.5 } else { 1.0 };
        // The wheel states' part of the finiteness check, while they are at hand: x·0 is 0
        // for finite x and NaN otherwise.
        let mut wheel_acc = 0.0;
        for (((c, ws), sc), &cmd) in self
            .wc
            .iter()
            .zip(self.state.wheels.iter_mut())
            .zip(self.scratch.iter_mut())
            .zip(inputs.wheel_torque_nm.iter())
        {
            // The spin equation takes the torque over the step: its mean (AB2) or its end
            // value (Euler), see `motor_mean`, within the motor envelope at the spin rate of
            // the same instant (on a power limit the envelope moves with ω).
            let w = c0 - 1.0;
            let omega_mid = ws.omega_radps + w * (ws.omega_radps - sc.omega_prev);
            let (lo, hi) = if w == 0.0 {
                sc.limits
            } else {
                c.torque_limits(omega_mid)
            };
            let target = clamp_nan(c.condition.command(cmd), lo, hi);
            let torque = clamp_nan(
                ws.torque_nm + (target - ws.torque_nm) * c.motor_mean,
                lo,
                hi,
            );
            let (vx, vy) = sc.v_tire;
            let (vxp, vyp) = sc.v_tire_prev;
            let vx_hat = c0 * vx + c1 * vxp;
            let vsy_hat = c0 * vy + c1 * vyp + ws.omega_radps * sc.g_y;
            let f = sc.tire.forces;
            let cx = sc.tire.slip_stiffness;
            let cy = sc.tire.cornering_stiffness;
            // The rolling radius too is extrapolated to mid-step: in the slip velocity
            // V_x − ω r it multiplies a large ω, so its change over a step (the body pitching
            // and heaving) matters as much as that of V_x.
            let r_g = c0 * sc.r_g + c1 * sc.r_g_prev;
            // Rolling resistance at mid-step too (it follows the load).
            let m_rr = c0 * sc.m_rr + c1 * sc.m_rr_prev;
            let g_y = sc.g_y;
            // (P6) the low-speed slip denominator at the same instant as the slip velocities:
            // it multiplies the slip states, and the speed changes over a step when driving
            // or braking.
            let ve = if vx_hat.abs() > v_low {
                vx_hat.abs()
            } else {
                v_low
            };
            // (P7) lateral relaxation: σ_y (A − A_n)/h + V_e A_θ = −V_sy.
            let ta = ws.tan_alpha;
            let sy = c.sigma_y * inv_h;
            let ta_next = ((sy - (1.0 - theta) * ve) * ta - vsy_hat) / (sy + theta * ve);
            // The force over the step. The slopes are the model's slopes at zero slip, which
            // keep the stiff loop stable but over-estimate a partly sliding tire's tangent, so
            // the linearised change F_n + C (X_θ − X_n) alone is first order. With AB2 history
            // the force's own change over the last step is extrapolated to mid-step instead,
            // and the slope term only corrects how much this step's slip change differs from
            // that extrapolation (second order; stable for any tangent between 0 and C):
            // F̄ = F_n + w (F_n − F_{n−1} − C (X_n − X_{n−1})) + θ C (X_{n+1} − X_n),
            // w = 1/2 with history, 0 otherwise.
            let (fx_prev, fy_prev) = sc.f_prev;
            let cy_ta = cy / (1.0 + ta * ta);
            let fy_known = f.fy_n + w * ((f.fy_n - fy_prev) - cy_ta * (ta - sc.tan_alpha_prev));
            let fy = fy_known + theta * cy_ta * (ta_next - ta);
            let fx_known = f.fx_n + w * ((f.fx_n - fx_prev) - cx * (ws.kappa - sc.kappa_prev));
            // (P8) longitudinal relaxation and spin together (2×2 solve):
            // σ_x (K − κ_n)/h + V_e K_θ = −(V_x − W_θ r),
            // J (W − ω_n)/h = T + M_rr + g_y F̄_y − r F̄_x.
            let sx = c.sigma_x * inv_h;
            let jh = c.j_spin * inv_h;
            let a11 = sx + theta * ve;
            let a12 = -theta * r_g;
            let b1 = (sx - (1.0 - theta) * ve) * ws.kappa - vx_hat
                + (1.0 - theta) * r_g * ws.omega_radps;
            let a21 = theta * cx * r_g;
            let a22 = jh;
            let b2 = jh * ws.omega_radps + torque + m_rr + g_y * fy
                - r_g * (fx_known - theta * cx * ws.kappa);
            let inv_det = 1.0 / (a11 * a22 - a12 * a21);
            let mut k_next = (b1 * a22 - a12 * b2) * inv_det;
            let mut w_next = (a11 * b2 - a21 * b1) * inv_det;
            let fx = fx_known + theta * cx * (k_next - ws.kappa);
            // The initial slope over-estimates the tangent of a saturated tire: never let
            // the linearisation push the force beyond the larger of the model's current
            // force and the friction limit. Where it would, the capped force is applied and
            // spin and slip follow it explicitly (no stiffness left to destabilise them).
            // Compared as squares; the roots are taken only when capping.
            let mu_fz = sc.tin.mu * sc.tin.fz_n;
            let cap2 = (f.fx_n * f.fx_n + f.fy_n * f.fy_n).max(mu_fz * mu_fz);
            let mag2 = fx * fx + fy * fy;
            if mag2 > cap2 {
                let spin = SpinLoad {
                    omega: ws.omega_radps,
                    torque: torque + m_rr,
                    g_y,
                    r_g,
                    jh,
                };
                (w_next, k_next) = capped(fx, fy, cap2 / mag2, spin, b1, a12, a11);
            }

            // The delivered torque at the end of the step: the lag towards the same mid-step
            // target, within the envelope at the end of the step (kept for the outputs and
            // the next step).
            let (lo_end, hi_end) = c.torque_limits(w_next);
            sc.limits = (lo_end, hi_end);
            let torque_next = clamp_nan(
                ws.torque_nm + (target - ws.torque_nm) * c.motor_lag,
                lo_end,
                hi_end,
            );

            // (P12) the travel as the body's velocities and positions (below); spin and
            // slip states take their implicit values.
            let rate_old = ws.travel_rate_mps;
            ws.travel_rate_mps += h * (c0 * sc.travel_acc + c1 * sc.travel_acc_prev);
            ws.travel_m += h * (pw_new * ws.travel_rate_mps + pw_old * rate_old);
            sc.travel_acc_prev = sc.travel_acc;
            sc.v_tire_prev = sc.v_tire;
            sc.r_g_prev = sc.r_g;
            sc.m_rr_prev = sc.m_rr;
            sc.omega_prev = ws.omega_radps;
            sc.f_prev = (f.fx_n, f.fy_n);
            sc.kappa_prev = ws.kappa;
            sc.tan_alpha_prev = ws.tan_alpha;
            ws.omega_radps = w_next;
            ws.kappa = k_next;
            ws.tan_alpha = ta_next;
            ws.torque_nm = torque_next;
            wheel_acc += (ws.travel_m
                + ws.travel_rate_mps
                + ws.omega_radps
                + ws.kappa
                + ws.tan_alpha
                + ws.torque_nm)
                * 0.0;
        }

        // (P12) velocities from the accelerations (Euler: at t_n; AB2: extrapolated to
        // mid-step), positions from the mean of old and new velocities (Euler: the new
        // ones).
        let dv = self.rot.mul_v(self.acc_v);
        let dv_eff = dv * c0 + self.dv_prev * c1;
        let aw_eff = self.acc_w * c0 + self.acc_w_prev * c1;
        self.dv_prev = dv;
        self.acc_w_prev = self.acc_w;
        self.history_valid = true;
        self.state.steer_rad = steer_next;
        let st = &mut self.state;
        let dv_eff = dv_eff.to_array();
        for k in 0..3 {
            let v_old = st.velocity_mps[k];
            st.velocity_mps[k] += h * dv_eff[k];
            st.position_m[k] += h * (pw_new * st.velocity_mps[k] + pw_old * v_old);
        }
        let aw = aw_eff.to_array();
        let w_old = st.angular_velocity_radps;
        for k in 0..3 {
            st.angular_velocity_radps[k] += h * aw[k];
        }
        let w_new = st.angular_velocity_radps;
        let [p, q, rr] = [0, 1, 2].map(|k| pw_new * w_new[k] + pw_old * w_old[k]);
        // Euler-angle rates (ZYX): the angles have not moved since the evaluation, so its
        // sines and cosines serve. The second-order scheme takes the rates at the predicted
        // mid-step roll and pitch, turning the sines and cosines by the small half-step
        // increments (series exact to rounding for increments below 1e-2 rad).
        let EulerTrig {
            sf,
            cf,
            st: stt,
            ct,
            ..
        } = self.trig;
        let (sf, cf, stt, ct) = if second_order {
            let [p0, q0, r0] = w_old;
            let yaw0 = (q0 * sf + r0 * cf) / ct;
            let d_roll = 0.5 * h * (p0 + yaw0 * stt);
            let d_pitch = 0.5 * h * (q0 * cf - r0 * sf);
            let (sd, cd) = small_sin_cos(d_roll);
            let (sp, cp) = small_sin_cos(d_pitch);
            (
                sf * cd + cf * sd,
                cf * cd - sf * sd,
                stt * cp + ct * sp,
                ct * cp - stt * sp,
            )
        } else {
            (sf, cf, stt, ct)
        };
        let yaw_rate = (q * sf + rr * cf) / ct;
        st.roll_rad += h * (p + yaw_rate * stt);
        st.pitch_rad += h * (q * cf - rr * sf);
        st.yaw_rad += h * yaw_rate;
        st.time_s += h;
        if let Some(name) = self.first_non_finite(wheel_acc) {
            let e = PlantError::NonFinite {
                time_s: self.state.time_s,
                state: name,
            };
            self.failed = Some(e.clone());
            return Err(e);
        }
        Ok(())
    }

    /// Evaluates again after an input changed the state discontinuously at this instant
    /// (a lag-free actuator's step, a new road). The tire forces turn with the wheels, so accelerations and
    /// tire-frame slip velocities jump; extrapolating across the jump would cost an O(h)
    /// error. The multistep history is shifted by the jump instead, so that only the smooth
    /// part of the motion is extrapolated. Used for a new road (a lag-free actuator's jump
    /// takes [`Plant::reevaluate_after_actuator_jump`]), so kept out of the step's code.
    #[cold]
    #[inline(never)]
    fn reevaluate_after_jump(&mut self) {
        self.shift_history(-1.0);
        self.evaluate();
        self.shift_history(1.0);
    }

    /// [`Plant::reevaluate_after_jump`] when only lag-free actuators jumped (the steer angle,
    /// wheel torques) and the rest of the state is that of the last evaluation: the same
    /// results bit for bit, without repeating what the jump leaves unchanged. The body angles'
    /// sines and cosines, the rotation and the mass matrix's factor are those of the last
    /// evaluation; a wheel the jump did not turn (unsteered, or the steer angle unchanged)
    /// keeps its kinematics and tire input, updating only its torque outputs, and a turned
    /// one keeps its centre, centre velocity and load ([`Plant::turned_wheel_kinematics`]);
    /// a tire whose input is unchanged to the bit keeps its forces (the model is a function
    /// of its input and tan α', which does not jump), and its load laws when the load is
    /// unchanged. In a car with lag-free actuators this runs at every controller sample: the
    /// full repeat cost 7 % of its run.
    #[cold]
    #[inline(never)]
    fn reevaluate_after_actuator_jump(&mut self) {
        // The caches are those of the last evaluation: it must be of this very state (every
        // method that changes the state or the parameters ends with a full evaluation).
        debug_assert_eq!(
            self.outputs.time_s.to_bits(),
            self.state.time_s.to_bits(),
            "the last evaluation is not of the current state"
        );
        for s in self.scratch.iter_mut() {
            s.tin_before_jump = s.tin;
        }
        self.shift_history(-1.0);
        self.evaluate_as::<true>();
        self.shift_history(1.0);
    }

    /// Adds `sign` × the current evaluation's values to their history (the extrapolated
    /// quantities of the second-order scheme).
    fn shift_history(&mut self, sign: f64) {
        self.dv_prev += self.rot.mul_v(self.acc_v) * sign;
        self.acc_w_prev += self.acc_w * sign;
        for s in self.scratch.iter_mut() {
            s.travel_acc_prev += sign * s.travel_acc;
            s.v_tire_prev.0 += sign * s.v_tire.0;
            s.v_tire_prev.1 += sign * s.v_tire.1;
            s.f_prev.0 += sign * s.tire.forces.fx_n;
            s.f_prev.1 += sign * s.tire.forces.fy_n;
            s.r_g_prev += sign * s.r_g;
            s.m_rr_prev += sign * s.m_rr;
        }
    }

    /// The first non-finite state, by name. `wheel_acc` is the sum of (Σ wheel states)·0
    /// over the wheels, taken by the caller. Inlined into the step like before the step was
    /// cut into phases (its fast path is a few additions).
    #[inline(always)]
    fn first_non_finite(&self, wheel_acc: f64) -> Option<String> {
        let st = &self.state;
        // Fast path: x·0 is 0 for finite x and NaN otherwise.
        let mut acc = wheel_acc
            + (st.steer_rad * 0.0 + st.roll_rad * 0.0 + st.pitch_rad * 0.0 + st.yaw_rad * 0.0);
        for k in 0..3 {
            acc += st.position_m[k] * 0.0
                + st.velocity_mps[k] * 0.0
                + st.angular_velocity_radps[k] * 0.0;
        }
        if acc == 0.0 {
            return None;
        }
        // Slow path: name the first offender, inputs-driven states first so that a bad
        // command is reported where it entered.
        if !st.steer_rad.is_finite() {
            return Some("steer_rad".into());
        }
        for (j, w) in st.wheels.iter().enumerate() {
            if !w.torque_nm.is_finite() {
                return Some(format!("wheel[{j}].torque_nm"));
            }
        }
        let body: [(&str, f64); 13] = [
            ("position_m.x", st.position_m[0]),
            ("position_m.y", st.position_m[1]),
            ("position_m.z", st.position_m[2]),
            ("roll_rad", st.roll_rad),
            ("pitch_rad", st.pitch_rad),
            ("yaw_rad", st.yaw_rad),
            ("velocity_mps.x", st.velocity_mps[0]),
            ("velocity_mps.y", st.velocity_mps[1]),
            ("velocity_mps.z", st.velocity_mps[2]),
            ("angular_velocity_radps.p", st.angular_velocity_radps[0]),
            ("angular_velocity_radps.q", st.angular_velocity_radps[1]),
            ("angular_velocity_radps.r", st.angular_velocity_radps[2]),
            ("time_s", st.time_s),
        ];
        for (name, v) in body {
            if !v.is_finite() {
                return Some(name.into());
            }
        }
        for (j, w) in st.wheels.iter().enumerate() {
            let fields = [
                ("travel_m", w.travel_m),
                ("travel_rate_mps", w.travel_rate_mps),
                ("omega_radps", w.omega_radps),
                ("kappa", w.kappa),
                ("tan_alpha", w.tan_alpha),
            ];
            for (name, v) in fields {
                if !v.is_finite() {
                    return Some(format!("wheel[{j}].{name}"));
                }
            }
        }
        Some("unknown (overflow)".into())
    }

    /// Evaluates forces and accelerations at the current state (P2)–(P10) and fills the
    /// outputs. Does not change the integrated state. In three parts: kinematics and tire
    /// inputs, the tire model, loads on the body.
    fn evaluate(&mut self) {
        self.evaluate_as::<false>();
    }

    /// [`Plant::evaluate`] in full (`AFTER_JUMP` false) or, right after the last evaluation,
    /// repeated for a jump of the lag-free actuators alone (see
    /// [`Plant::reevaluate_after_actuator_jump`]).
    #[inline(always)]
    fn evaluate_as<const AFTER_JUMP: bool>(&mut self) {
        let k = self.evaluate_kinematics::<AFTER_JUMP>();
        self.tire_pass::<AFTER_JUMP>();
        self.evaluate_loads::<AFTER_JUMP>(&k);
    }

    /// The first part of the evaluation: body rotation and pass 1 per wheel, kinematics
    /// (P2)–(P5) and the tire inputs. Returns the body quantities the last part needs.
    /// `AFTER_JUMP`: the body angles are those of the last evaluation and pass 1 is
    /// [`Plant::turned_wheel_kinematics`] (see [`Plant::evaluate_as`]).
    #[inline(always)]
    pub(crate) fn evaluate_kinematics<const AFTER_JUMP: bool>(&mut self) -> BodyKinematics {
        let g = self.params.gravity_mps2;
        let st = &self.state;
        // Every sine and cosine of the body angles, once per evaluation (after a jump the
        // angles have not moved: the last evaluation's).
        let (trig, r) = if AFTER_JUMP {
            debug_assert_eq!(
                self.trig,
                EulerTrig::new(st.roll_rad, st.pitch_rad, st.yaw_rad)
            );
            (self.trig, self.rot)
        } else {
            let trig = EulerTrig::new(st.roll_rad, st.pitch_rad, st.yaw_rad);
            (trig, M3::from_euler_trig(&trig))
        };
        let w_b = V3::new(
            st.angular_velocity_radps[0],
            st.angular_velocity_radps[1],
            st.angular_velocity_radps[2],
        );
        let omega_w = r.mul_v(w_b);
        let v = V3::new(st.velocity_mps[0], st.velocity_mps[1], st.velocity_mps[2]);
        let pos = V3::new(st.position_m[0], st.position_m[1], st.position_m[2]);
        let g_b = r.tmul_v(V3::new(0.0, 0.0, -g));

        // Steering geometry only changes with δ_1: recompute the wheel angles (and their
        // atan2, which costs more than the rest of the wheel) only then.
        let steer_moved = st.steer_rad.to_bits() != self.steer_cache.to_bits();
        if steer_moved {
            let t1 = st.steer_rad.tan();
            for (c, s) in self.wc.iter().zip(self.scratch.iter_mut()) {
                let (cd, sd) = if c.steered {
                    wheel_angle_cos_sin(t1, self.l_1k, self.track_1, c.l_ik, c.y_design)
                } else {
                    (1.0, 0.0)
                };
                s.steer_cos = cd;
                s.steer_sin = sd;
                // The angle from its tangent where the wheel points forward (the series
                // `atan` is cheaper than atan2, and δ_1 changes every step under a lag).
                s.steer_angle = if cd > 0.0 {
                    atan(sd / cd)
                } else {
                    sd.atan2(cd)
                };
            }
            self.steer_cache = st.steer_rad;
        }

        let col0 = V3::new(r.0[0][0], r.0[1][0], r.0[2][0]);
        let col1 = V3::new(r.0[0][1], r.0[1][1], r.0[2][1]);
        let col2 = V3::new(r.0[0][2], r.0[1][2], r.0[2][2]);
        let uniform_mu = match self.road {
            Road::Uniform { mu } => Some(mu),
            _ => None,
        };
        let straight = {
            let inv_nh = 1.0 / (col0.x * col0.x + col0.y * col0.y).sqrt();
            (col0.x * inv_nh, col0.y * inv_nh, col1)
        };

        if AFTER_JUMP {
            self.turned_wheel_kinematics(steer_moved, omega_w, col0, col1);
            return BodyKinematics {
                trig,
                r,
                w_b,
                omega_w,
                v,
                pos,
                g_b,
            };
        }
        // Pass 1, per wheel: kinematics (P2)–(P5) and the tire input. The passes are split
        // so that each loop body stays small (no register spills around the tire model).
        for (((c, ws), sc), out) in self
            .wc
            .iter()
            .zip(st.wheels.iter())
            .zip(self.scratch.iter_mut())
            .zip(self.outputs.wheels.iter_mut())
        {
            // (P2) kinematics of the wheel centre.
            // e = (0, e_y, e_z) (P1).
            let rho = V3::new(
                c.a.x,
                c.a.y + c.ey * ws.travel_m,
                c.a.z + c.ez * ws.travel_m,
            );
            // V_w = V + R(ω × ρ + ṡ e) = V + ω_w × (Rρ) + ṡ (R e), R e = e_y R ŷ + e_z R ẑ.
            let r_rho = r.mul_v(rho);
            let wpos = pos + r_rho;
            let r_e = col1 * c.ey + col2 * c.ez;
            let vw = v + omega_w.cross(r_rho) + r_e * ws.travel_rate_mps;
            // (P3) tire vertical force: radial spring-damper, no pull-down.
            let ground = self.road.height_m(wpos.x, wpos.y);
            let zc = wpos.z - ground;
            let pen = c.r0 - zc;
            let pen_rate = -vw.z;
            let fz = if pen > 0.0 {
                let f = c.k_t * pen + c.c_t * pen_rate;
                if f > 0.0 {
                    f
                } else {
                    0.0
                }
            } else {
                0.0
            };
            // (P4) tire frame: heading of the steered wheel projected on the road.
            // x̂_t = (xtx, xty, 0), ŷ_t = (−xty, xtx, 0). Unsteered wheels share one frame.
            let (xtx, xty, yw) = if c.steered {
                let (cd, sd) = (sc.steer_cos, sc.steer_sin);
                let xw = col0 * cd + col1 * sd;
                let inv_nh = 1.0 / (xw.x * xw.x + xw.y * xw.y).sqrt();
                (xw.x * inv_nh, xw.y * inv_nh, col1 * cd - col0 * sd)
            } else {
                straight
            };
            // Contact point directly below the centre: d = contact − centre = (0, 0, −zc).
            // g = ŷ_w × d = zc (−ŷ_w,y, ŷ_w,x, 0): contact-point velocity per unit spin.
            let (gx, gy) = (-zc * yw.y, zc * yw.x);
            // (P5) slip kinematics (ISO 8855): carried contact velocity
            // V_c = V_w + ω_w × d, slip velocity V_c + ω g.
            let vcx = vw.x - omega_w.y * zc;
            let vcy = vw.y + omega_w.x * zc;
            let vx = vcx * xtx + vcy * xty;
            let vy = vcy * xtx - vcx * xty;
            let r_g = -(gx * xtx + gy * xty);
            let g_y = gy * xtx - gx * xty;
            let vsx = vx - ws.omega_radps * r_g;
            let vsy = vy + ws.omega_radps * g_y;
            sc.v_tire = (vx, vy);
            let mu = match uniform_mu {
                Some(m) => m,
                None => self.road.mu(wpos.x, wpos.y),
            };
            sc.rho = rho;
            sc.xt = (xtx, xty);
            sc.yw = yw;
            sc.zc = zc;
            sc.r_g = r_g;
            sc.g_y = g_y;
            let alpha = atan(ws.tan_alpha);
            // (P1b) the body's lean plus the wheel's camber relative to the body.
            let gamma = if c.has_camber {
                yw.z + c.gamma_static + c.gamma_gain * ws.travel_m
            } else {
                yw.z
            };
            sc.tin = TireInput {
                fz_n: fz,
                kappa: ws.kappa,
                alpha_rad: alpha,
                gamma_rad: gamma,
                vx_mps: vx,
                mu,
            };
            // The outputs known here; pass 3 adds the forces.
            out.travel_m = ws.travel_m;
            out.travel_rate_mps = ws.travel_rate_mps;
            out.tire_deflection_m = pen;
            out.tire_deflection_rate_mps = pen_rate;
            out.fz_n = fz;
            out.omega_radps = ws.omega_radps;
            out.spin_momentum_nms = c.h_coef * ws.omega_radps;
            out.kappa = ws.kappa;
            out.alpha_rad = alpha;
            out.vx_mps = vx;
            out.slip_velocity_x_mps = vsx;
            out.slip_velocity_y_mps = vsy;
            out.radius_m = r_g;
            out.torque_limits_nm = sc.limits;
            motor_outputs(c, ws, out);
            out.steer_rad = sc.steer_angle;
            out.contact_m = [wpos.x, wpos.y, ground];
            out.centre_m = wpos.to_array();
            out.centre_velocity_mps = vw.to_array();
            out.axle_direction = yw.to_array();
            out.mu = mu;
            out.gamma_rad = gamma;
        }
        BodyKinematics {
            trig,
            r,
            w_b,
            omega_w,
            v,
            pos,
            g_b,
        }
    }

    /// Pass 1 of [`Plant::evaluate_kinematics`] after a jump of the lag-free actuators: a wheel
    /// the jump did not turn (unsteered, or the steer angle unchanged) keeps everything but
    /// its torque outputs; a turned wheel keeps its centre, centre velocity and load and
    /// takes its new heading (P4), slip kinematics (P5) and tire input. The same operations
    /// on the same operands as the full pass (the unit test compares the two).
    #[inline(always)]
    fn turned_wheel_kinematics(&mut self, steer_moved: bool, omega_w: V3, col0: V3, col1: V3) {
        for (((c, ws), sc), out) in self
            .wc
            .iter()
            .zip(self.state.wheels.iter())
            .zip(self.scratch.iter_mut())
            .zip(self.outputs.wheels.iter_mut())
        {
            motor_outputs(c, ws, out);
            if !(c.steered && steer_moved) {
                continue;
            }
            let [vw_x, vw_y, _] = out.centre_velocity_mps;
            let zc = sc.zc;
            // (P4) the steered heading, (P5) the slip kinematics, as in the full pass.
            let (cd, sd) = (sc.steer_cos, sc.steer_sin);
            let xw = col0 * cd + col1 * sd;
            let inv_nh = 1.0 / (xw.x * xw.x + xw.y * xw.y).sqrt();
            let (xtx, xty, yw) = (xw.x * inv_nh, xw.y * inv_nh, col1 * cd - col0 * sd);
            let (gx, gy) = (-zc * yw.y, zc * yw.x);
            let vcx = vw_x - omega_w.y * zc;
            let vcy = vw_y + omega_w.x * zc;
            let vx = vcx * xtx + vcy * xty;
            let vy = vcy * xtx - vcx * xty;
            let r_g = -(gx * xtx + gy * xty);
            let g_y = gy * xtx - gx * xty;
            sc.v_tire = (vx, vy);
            sc.xt = (xtx, xty);
            sc.yw = yw;
            sc.r_g = r_g;
            sc.g_y = g_y;
            let gamma = if c.has_camber {
                yw.z + c.gamma_static + c.gamma_gain * ws.travel_m
            } else {
                yw.z
            };
            sc.tin.gamma_rad = gamma;
            sc.tin.vx_mps = vx;
            out.vx_mps = vx;
            out.slip_velocity_x_mps = vx - ws.omega_radps * r_g;
            out.slip_velocity_y_mps = vy + ws.omega_radps * g_y;
            out.radius_m = r_g;
            out.steer_rad = sc.steer_angle;
            out.axle_direction = yw.to_array();
            out.gamma_rad = gamma;
        }
    }

    /// Pass 2 of the evaluation: the tire model, forces and slopes from one call, given
    /// tan α'. `AFTER_JUMP`: only for the inputs the jump changed (see
    /// [`Plant::reevaluate_after_actuator_jump`]).
    #[inline(always)]
    pub(crate) fn tire_pass<const AFTER_JUMP: bool>(&mut self) {
        let st = &self.state;
        match &self.tires {
            TireSet::Linear(t) => tire_pass::<_, AFTER_JUMP>(t, &st.wheels, &mut self.scratch),
            TireSet::Fiala(t) => tire_pass::<_, AFTER_JUMP>(t, &st.wheels, &mut self.scratch),
            TireSet::Ua(t) => {
                // The load laws of all tires first: short independent iterations.
                for (tire, sc) in t.iter().zip(self.scratch.iter_mut()) {
                    if !AFTER_JUMP || sc.tin.fz_n.to_bits() != sc.tin_before_jump.fz_n.to_bits() {
                        sc.stiffnesses = tire.load_stiffnesses(sc.tin.fz_n);
                    }
                }
                for ((tire, ws), sc) in t.iter().zip(st.wheels.iter()).zip(self.scratch.iter_mut())
                {
                    if !AFTER_JUMP || !same_bits(&sc.tin, &sc.tin_before_jump) {
                        sc.tire =
                            tire.forces_and_stiffness_with(&sc.tin, ws.tan_alpha, sc.stiffnesses);
                    }
                }
            }
            TireSet::Mixed(t) => tire_pass::<_, AFTER_JUMP>(t, &st.wheels, &mut self.scratch),
        }
    }

    /// The last part of the evaluation, after the tire pass: anti-roll bars, pass 3 (loads
    /// on the body (P9)–(P10)), the 6×6 solve, travel accelerations and the outputs.
    /// `AFTER_JUMP`: the mass matrix, the drag and the body's positions and velocities are
    /// those of the last evaluation (none depends on the steer angles or torques): the
    /// matrix's factor and those outputs are kept.
    #[inline(always)]
    pub(crate) fn evaluate_loads<const AFTER_JUMP: bool>(&mut self, k: &BodyKinematics) {
        let m_s = self.params.sprung_mass_kg;
        let st = &self.state;
        let BodyKinematics {
            trig,
            r,
            w_b,
            omega_w,
            v,
            pos,
            g_b,
        } = *k;

        // (P1b) anti-roll bars: each wheel is pushed along its travel by K/B² times its
        // travel less its partner's (wheel 2·axle + side, partner index ^ 1).
        if self.has_bars {
            for (i, sc) in self.scratch.iter_mut().enumerate() {
                let ds = st.wheels[i].travel_m - st.wheels[i ^ 1].travel_m;
                sc.bar_force = self.wc[i].k_bar * ds;
            }
        }

        // Pass 3: implicit slip and spin (P6)–(P8), loads on the body (P9)–(P10), outputs.
        let inertia = self.inertia;
        let iw = V3::new(inertia.x * w_b.x, inertia.y * w_b.y, inertia.z * w_b.z);
        let mut rhs_t = g_b * m_s;
        let mut rhs_r = -w_b.cross(iw);
        let mut sum_m_rho = V3::ZERO;
        // |ω|² for ω × (ω × ρ) = ω (ω·ρ) − ρ |ω|².
        let ww = w_b.dot(w_b);
        // Σ m ṡ e, for the CG velocity.
        let mut sum_m_sd_e = V3::ZERO;
        // Upper triangle of Σ m (ρρᵀ + n nᵀ) (symmetric): 00 01 02 11 12 22.
        let mut sum_sym = [0.0; 6];
        let mut sum_mj_w = V3::ZERO;
        let mut sum_h_yw = V3::ZERO;
        for (((c, ws), sc), out) in self
            .wc
            .iter()
            .zip(st.wheels.iter())
            .zip(self.scratch.iter_mut())
            .zip(self.outputs.wheels.iter_mut())
        {
            let f = sc.tire.forces;
            let fz = sc.tin.fz_n;
            let (r_g, g_y) = (sc.r_g, sc.g_y);
            let (xtx, xty) = sc.xt;
            let yw = sc.yw;
            let zc = sc.zc;
            let rho = sc.rho;
            let vroll = ws.omega_radps * r_g;
            let m_rr = -c.f_rr * fz * r_g * vroll
                / (vroll * vroll + ROLLING_RESISTANCE_BLEND_MPS * ROLLING_RESISTANCE_BLEND_MPS)
                    .sqrt();
            sc.m_rr = m_rr;
            // The body takes the tire model's force at the current slip state and the spin
            // acceleration it gives with the delivered torque; spin and slip are advanced
            // implicitly by the step.
            let (fx, fy) = (f.fx_n, f.fy_n);
            let omega_dot = (ws.torque_nm + m_rr + g_y * fy - r_g * fx) * c.inv_j_spin;
            // Road force on the wheel, world frame: x̂_t F_x + ŷ_t F_y + ẑ F_z.
            let fw = V3::new(xtx * fx - xty * fy, xty * fx + xtx * fy, fz);
            let fb = r.tmul_v(fw);
            let f_ext_b = fb + g_b * c.m_u;
            // (P9) moment the wheel assembly passes to the body through its carrier:
            // d × F + M_y ŷ_w + M_z ẑ − H ω̇ ŷ_w − ω_w × H ŷ_w ω, d × F = zc (F_y, −F_x, 0).
            // The gyroscopic part −ω_w × H ŷ_w ω is summed as −ω_w × Σ H ω ŷ_w.
            let h_w = c.h_coef * ws.omega_radps;
            sum_h_yw += yw * h_w;
            let mut mj = yw * (m_rr - c.h_coef * omega_dot);
            mj.x += zc * fw.y;
            mj.y -= zc * fw.x;
            mj.z += f.mz_nm;
            // Suspension force along the travel (compression positive).
            let mut f_spring = c.preload + c.k_s * ws.travel_m;
            if let Some(b) = c.bump {
                if ws.travel_m > b.clearance_m {
                    f_spring += b.rate_n_per_m * (ws.travel_m - b.clearance_m);
                }
            }
            let f_damp = c.c_s * ws.travel_rate_mps;
            let f_s = if c.k_bar != 0.0 {
                f_spring + sc.bar_force + f_damp
            } else {
                f_spring + f_damp
            };
            // (P10) contributions to the body equations; P⊥ v = v − e (e·v).
            // c_j = ω × (ω × ρ) + 2 ṡ ω × e, with e = (0, e_y, e_z).
            let (ey, ez) = (c.ey, c.ez);
            let w_x_e = V3::new(w_b.y * ez - w_b.z * ey, -(w_b.x * ez), w_b.x * ey);
            let c_j = w_b * w_b.dot(rho) - rho * ww + w_x_e * (2.0 * ws.travel_rate_mps);
            let fq = f_ext_b - c_j * c.m_u;
            let k_e = f_s - (ey * fq.y + ez * fq.z);
            let q = V3::new(fq.x, fq.y + ey * k_e, fq.z + ez * k_e);
            rhs_t += q;
            rhs_r += rho.cross(q);
            // The carrier moments are summed in world axes and rotated once.
            sum_mj_w += mj;
            // Mass-matrix sums without 3×3 products: with n = e × ρ,
            // P⊥[ρ]× = [ρ]× − e nᵀ and [ρ]× P⊥ [ρ]× = ρρᵀ − |ρ|² I + n nᵀ, so
            // B = −[Σ m ρ]× + Σ m e nᵀ and D = I − Σ m (ρρᵀ − |ρ|² I + n nᵀ). As
            // n = e × (a + s e) = e × a does not depend on the travel, Σ m e nᵀ and
            // Σ m n nᵀ are constants of the vehicle (`e_n_const`, `nn_const`).
            let mu_ = c.m_u;
            let m_rho = rho * mu_;
            sum_m_rho += m_rho;
            let m_sd = mu_ * ws.travel_rate_mps;
            sum_m_sd_e.y += ey * m_sd;
            sum_m_sd_e.z += ez * m_sd;
            sum_sym[0] += m_rho.x * rho.x;
            sum_sym[1] += m_rho.x * rho.y;
            sum_sym[2] += m_rho.x * rho.z;
            sum_sym[3] += m_rho.y * rho.y;
            sum_sym[4] += m_rho.y * rho.z;
            sum_sym[5] += m_rho.z * rho.z;

            // s̈ = (e·F_ext − F_s)/m_u − e·c_j − e·V̇_b + ω̇·n (n = e × ρ): the part known
            // before the body accelerations, (e·F_ext − F_s)/m_u − e·c_j = −k_e/m_u.
            sc.travel_base = -k_e * c.inv_m_u;

            out.spring_force_n = f_spring;
            out.damper_force_n = f_damp;
            out.anti_roll_force_n = sc.bar_force;
            out.fx_n = fx;
            out.fy_n = fy;
            out.mz_nm = f.mz_nm;
            out.rolling_resistance_nm = m_rr;
            out.omega_dot_radps2 = omega_dot;
        }

        rhs_r += r.tmul_v(sum_mj_w - omega_w.cross(sum_h_yw));

        // Aerodynamic drag along the heading at the centre of pressure (after a jump: the
        // velocities have not moved, the last evaluation's drag).
        let (sp, cp) = (trig.sp, trig.cp);
        let x_h = V3::new(cp, sp, 0.0);
        // After a jump `u_a` is not needed: the drag power is an output the jump path leaves
        // as it is (it returns before the outputs are written).
        let (f_d, u_a) = if AFTER_JUMP {
            (self.outputs.body.drag_force_n, f64::NAN)
        } else {
            let v_cp = v + r.mul_v(w_b.cross(self.cp_offset));
            let u_a = v_cp.dot(x_h);
            let aero = &self.params.aero;
            let f_d = 0.5 * aero.air_density_kg_per_m3 * aero.drag_area_m2 * u_a * u_a.abs();
            (f_d, u_a)
        };
        let fa_b = r.tmul_v(x_h * (-f_d));
        rhs_t += fa_b;
        rhs_r += self.cp_offset.cross(fa_b);

        // (P10) the 6×6 articulated mass matrix [[A, B], [Bᵀ, D]], factored (after a jump:
        // unchanged, the last evaluation's factor).
        if !AFTER_JUMP {
            self.mass
                .factor(&self.e_n_const, &self.nn_const, inertia, sum_m_rho, sum_sym);
        }
        let mut x = [rhs_t.x, rhs_t.y, rhs_t.z, rhs_r.x, rhs_r.y, rhs_r.z];
        if self.mass.ok {
            substitute_spd6(&self.mass.l, &self.mass.inv_d, &mut x);
        } else {
            // Only reachable with non-finite state; poison so the state check reports it.
            x = [f64::NAN; 6];
        }
        self.rot = r;
        self.trig = trig;
        self.acc_v = V3::new(x[0], x[1], x[2]);
        self.acc_w = V3::new(x[3], x[4], x[5]);

        // Travel accelerations, and the whole-vehicle CG acceleration from every mass's
        // acceleration V̇_b + ω̇ × ρ + c + s̈ e, summed in body axes and rotated once:
        // Σ m a = M V̇_b + ω̇ × Σ m ρ + Σ m c + Σ m s̈ e.
        let (acc_v, acc_w) = (self.acc_v, self.acc_w);
        let mut sum_m_sdd_e = V3::ZERO;
        for (c, s) in self.wc.iter().zip(self.scratch.iter_mut()) {
            let sdd = s.travel_base - (c.ey * acc_v.y + c.ez * acc_v.z) + acc_w.dot(c.n);
            s.travel_acc = sdd;
            let msdd = c.m_u * sdd;
            sum_m_sdd_e.y += c.ey * msdd;
            sum_m_sdd_e.z += c.ez * msdd;
        }
        // Σ m c_j = ω (ω·Σ m ρ) − |ω|² Σ m ρ + 2 ω × Σ m ṡ e.
        let sum_m_cj = w_b * w_b.dot(sum_m_rho) - sum_m_rho * ww + w_b.cross(sum_m_sd_e) * 2.0;
        let cg_acc_b = acc_v * self.total_mass + acc_w.cross(sum_m_rho) + sum_m_cj + sum_m_sdd_e;
        let inv_m = 1.0 / self.total_mass;
        let cg_acc = r.mul_v(cg_acc_b) * inv_m;
        let ax = cg_acc.dot(x_h);
        let ay = -sp * cg_acc.x + cp * cg_acc.y;
        if AFTER_JUMP {
            // Positions and velocities have not moved: of the body outputs only the
            // accelerations change.
            let b = &mut self.outputs.body;
            (b.ax_mps2, b.ay_mps2, b.az_mps2) = (ax, ay, cg_acc.z);
            return;
        }
        // Σ m w_j = M p + R Σ m ρ and Σ m V_j = M V + R (ω × Σ m ρ + Σ m ṡ e).
        let cg_pos = pos + r.mul_v(sum_m_rho) * inv_m;
        let cg_vel = v + r.mul_v(w_b.cross(sum_m_rho) + sum_m_sd_e) * inv_m;
        let u = cg_vel.dot(x_h);
        let vv = cg_vel.x * -sp + cg_vel.y * cp;
        let (sf, cf) = (trig.sf, trig.cf);
        let (stt, ct) = (trig.st, trig.ct);
        let yaw_rate = (w_b.y * sf + w_b.z * cf) / ct;
        let b = &mut self.outputs.body;
        *b = BodyOutput {
            cg_position_m: cg_pos.to_array(),
            sprung_cg_position_m: pos.to_array(),
            roll_rad: st.roll_rad,
            pitch_rad: st.pitch_rad,
            yaw_rad: st.yaw_rad,
            heave_m: pos.z - self.static_height,
            roll_rate_radps: w_b.x + yaw_rate * stt,
            pitch_rate_radps: w_b.y * cf - w_b.z * sf,
            heave_rate_mps: v.z,
            u_mps: u,
            v_mps: vv,
            r_radps: yaw_rate,
            beta_rad: if u != 0.0 { (vv / u).atan() } else { 0.0 },
            ax_mps2: ax,
            ay_mps2: ay,
            az_mps2: cg_acc.z,
            sprung_velocity_mps: v.to_array(),
            angular_velocity_body_radps: w_b.to_array(),
            drag_force_n: f_d,
            drag_cp_height_m: pos.z + r.mul_v(self.cp_offset).z,
            drag_power_w: -f_d * u_a,
        };
        self.outputs.time_s = st.time_s;
    }
}

/// The factored 6×6 articulated mass matrix of an evaluation (P10).
#[derive(Clone, Debug)]
struct MassFactor {
    /// Cholesky factor L in the lower triangle ([`factor_spd6`]); the upper triangle is
    /// unused. Its leading 3×3 block, the factor of the constant A, is computed once.
    l: [[f64; 6]; 6],
    /// Reciprocals of L's diagonal.
    inv_d: [f64; 6],
    /// Whether A is positive definite (it is for positive masses).
    a_ok: bool,
    /// Whether the whole matrix was positive definite (L and `inv_d` are valid).
    ok: bool,
}

impl MassFactor {
    /// The factor of the constant translational block `a_const` (A), once: the leading
    /// block of every factorisation, bit for bit what [`factor_spd6`] computes for it (its
    /// first three columns above row 3 read A alone).
    fn new(a_const: &M3) -> Self {
        let mut l = [[0.0; 6]; 6];
        for (a, row) in a_const.0.iter().enumerate() {
            l[a][..3].copy_from_slice(row);
        }
        // Any positive-definite completion: the block's factor does not depend on it.
        for (i, row) in l.iter_mut().enumerate().skip(3) {
            row[i] = 1.0;
        }
        let mut inv_d = [0.0; 6];
        let a_ok = factor_spd6(&mut l, &mut inv_d);
        Self {
            l,
            inv_d,
            a_ok,
            ok: false,
        }
    }

    /// Completes the mass matrix [[A, B], [Bᵀ, D]] (P10) from Σ m e nᵀ and Σ m n nᵀ (upper
    /// triangle), the body inertia \[kg·m²\], Σ m ρ \[kg·m\] and the upper triangle
    /// (00 01 02 11 12 22) of Σ m ρρᵀ \[kg·m²\], and factors it. Only the lower triangle
    /// below A is written: the factorisation reads no other entry.
    #[inline(always)]
    fn factor(
        &mut self,
        e_n_const: &M3,
        nn_const: &[f64; 6],
        inertia: V3,
        sum_m_rho: V3,
        mut sum_sym: [f64; 6],
    ) {
        let sk = M3::skew(sum_m_rho);
        let iner = inertia.to_array();
        // Σ m |ρ|²: the trace of Σ m ρρᵀ; then add Σ m n nᵀ.
        let sum_m_rho2 = sum_sym[0] + sum_sym[3] + sum_sym[5];
        for (s, n) in sum_sym.iter_mut().zip(nn_const.iter()) {
            *s += n;
        }
        const SYM: [[usize; 3]; 3] = [[0, 1, 2], [1, 3, 4], [2, 4, 5]];
        let m6 = &mut self.l;
        for a in 0..3 {
            for b in 0..3 {
                // Bᵀ below A, and the lower triangle of D.
                m6[3 + b][a] = -sk.0[a][b] + e_n_const.0[a][b];
                if b <= a {
                    let diag = if a == b { iner[a] + sum_m_rho2 } else { 0.0 };
                    m6[3 + a][3 + b] = diag - sum_sym[SYM[a][b]];
                }
            }
        }
        self.ok = self.a_ok && factor_spd6_after_block3(m6, &mut self.inv_d);
    }
}

/// The body quantities of one evaluation that its first part (kinematics) hands to its last
/// (loads): the rotation, its sines and cosines, the velocities and gravity in body axes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyKinematics {
    trig: EulerTrig,
    r: M3,
    /// Body angular velocity, body axes \[rad/s\].
    w_b: V3,
    /// Body angular velocity, world axes \[rad/s\].
    omega_w: V3,
    /// Sprung CG velocity, world frame \[m/s\].
    v: V3,
    /// Sprung CG position, world frame \[m\].
    pos: V3,
    /// Gravity in body axes \[m/s²\].
    g_b: V3,
}

/// The tires per wheel (index 2·axle + (0 left, 1 right)), each mounted on its side. When
/// every wheel has the same simple model the set holds that model itself, so that the tire
/// pass is compiled for it (inlined, no dispatch per wheel).
#[derive(Clone, Debug)]
enum TireSet {
    Linear(Vec<LinearTire>),
    Fiala(Vec<FialaTire>),
    Ua(Vec<UaTire>),
    Mixed(Vec<Tire>),
}

impl TireSet {
    fn new(tires: Vec<Tire>) -> Self {
        // Every tire of one model, as that model's own type (None if any tire differs).
        fn all<T: Copy>(tires: &[Tire], pick: fn(&Tire) -> Option<T>) -> Option<Vec<T>> {
            tires.iter().map(pick).collect()
        }
        if let Some(v) = all(&tires, |t| match t {
            Tire::Linear(x) => Some(*x),
            _ => None,
        }) {
            return TireSet::Linear(v);
        }
        if let Some(v) = all(&tires, |t| match t {
            Tire::Fiala(x) => Some(*x),
            _ => None,
        }) {
            return TireSet::Fiala(v);
        }
        if let Some(v) = all(&tires, |t| match t {
            Tire::Ua(x) => Some(*x),
            _ => None,
        }) {
            return TireSet::Ua(v);
        }
        TireSet::Mixed(tires)
    }
}

/// Pass 2 of the evaluation: the tire model, forces and slopes from one call, given tan α'.
/// `AFTER_JUMP`: only where the input changed (see [`Plant::tire_pass`]).
#[inline(always)]
fn tire_pass<T: TireModel, const AFTER_JUMP: bool>(
    tires: &[T],
    wheels: &[WheelState],
    scratch: &mut [Scratch],
) {
    for ((tire, ws), sc) in tires.iter().zip(wheels.iter()).zip(scratch.iter_mut()) {
        if !AFTER_JUMP || !same_bits(&sc.tin, &sc.tin_before_jump) {
            sc.tire = tire.forces_and_stiffness(&sc.tin, ws.tan_alpha);
        }
    }
}

/// The wheel outputs of the delivered torque: the torque, the motor's shaft power and the
/// reducer's loss \[W\] (at the reducer efficiency η: P_shaft = P_wheel/η motoring,
/// η P_wheel regenerating).
#[inline(always)]
fn motor_outputs(c: &WheelConst, ws: &WheelState, out: &mut WheelOutput) {
    let pw = ws.torque_nm * ws.omega_radps;
    let ps_w = if pw >= 0.0 {
        pw * c.inv_efficiency
    } else {
        pw * c.motor.reducer_efficiency
    };
    out.torque_nm = ws.torque_nm;
    out.motor_shaft_power_w = ps_w;
    out.reducer_loss_w = ps_w - pw;
}

/// Whether two tire inputs are equal to the bit (so that a model gives the same result for
/// both; `==` would take −0 for +0 and never a NaN for itself).
#[inline(always)]
fn same_bits(a: &TireInput, b: &TireInput) -> bool {
    // Destructured whole, so that a field added to the input fails to compile here until
    // it is compared too.
    let bits = |&TireInput {
                    fz_n,
                    kappa,
                    alpha_rad,
                    gamma_rad,
                    vx_mps,
                    mu,
                }: &TireInput| {
        [fz_n, kappa, alpha_rad, gamma_rad, vx_mps, mu].map(f64::to_bits)
    };
    bits(a) == bits(b)
}

/// What drives a wheel's spin besides the tire force: torque (motor + rolling resistance)
/// \[N·m\], the levers g_y and r of F_y and F_x \[m\], and J/h \[kg·m²/s\].
#[derive(Clone, Copy)]
struct SpinLoad {
    omega: f64,
    torque: f64,
    g_y: f64,
    r_g: f64,
    jh: f64,
}

/// Spin and slip (ω_{n+1}, κ'_{n+1}) under the capped tire force (P8): (F_x, F_y) scaled by
/// √`ratio2` onto the cap, spin and slip explicit in it. Rarely taken, so kept out of line
/// (no wasted divisions in the loop).
#[cold]
#[inline(never)]
fn capped(fx: f64, fy: f64, ratio2: f64, s: SpinLoad, b1: f64, a12: f64, a11: f64) -> (f64, f64) {
    let k = ratio2.sqrt();
    let (fx, fy) = (fx * k, fy * k);
    let w = s.omega + (s.torque + s.g_y * fy - s.r_g * fx) / s.jh;
    (w, (b1 - a12 * w) / a11)
}

/// sin and cos of a small angle x (|x| ≲ 1e-2 rad: the first omitted terms are x⁷/5040 and
/// x⁸/40320) \[–\].
#[inline]
fn small_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > 1e-2 {
        return x.sin_cos();
    }
    let x2 = x * x;
    (
        x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)),
        1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0)),
    )
}

/// The time constant a step of `h` resolves: a lag no longer than the step is taken as no lag
/// (the actuator steps to its command at the start of the step, see [`Plant::step`]), since
/// starting the step from the old value would delay the actuator by about a step.
fn lag_resolved(h: f64, tau: f64) -> f64 {
    if tau > h {
        tau
    } else {
        0.0
    }
}

/// Exact discrete factor of a first-order lag over one step: 1 − exp(−h/τ) (1 for τ = 0).
fn lag_factor(h: f64, tau: f64) -> f64 {
    if tau > 0.0 {
        1.0 - (-h / tau).exp()
    } else {
        1.0
    }
}

/// Factor of the mean of a first-order lag over one step: with the command held, the mean
/// output is y_n + (u − y_n)·(1 − (τ/h)(1 − exp(−h/τ))) (1 for τ = 0).
fn lag_mean_factor(h: f64, tau: f64) -> f64 {
    if tau > 0.0 {
        1.0 - tau / h * (-(-h / tau).exp_m1())
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples;

    /// The car with lag-free steering and motors on `tire` (its own linear tire for `None`,
    /// a UA tire on the rear axle only for a mixed set), half a second into a driven turn.
    fn turning_lag_free_car(tire: Option<&str>, mixed: bool) -> Plant {
        let mut p = examples::car_2axle();
        if let Some(name) = tire {
            let t = multiaxle_tire::builtin(name).unwrap();
            let axles = if mixed { 1 } else { 0 };
            p.axles
                .iter_mut()
                .skip(axles)
                .for_each(|a| a.tire = t.clone());
        }
        lag_free(&mut p, true);
        let mut plant = Plant::new(p).unwrap();
        plant.set_forward_speed(70.0 / 3.6);
        let mut input = PlantInputs::zeros(plant.wheel_count());
        for k in 0..((0.5 / plant.step_s()).round() as usize) {
            let t = k as f64 * plant.step_s();
            input.steer_rad = 0.03 * (t / 0.2).min(1.0);
            for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
                *tq = 20.0 + 2.0 * j as f64 + 10.0 * t;
            }
            plant.step(&input).unwrap();
        }
        plant
    }

    /// Steering without lag, and the motors too if `motors`: every command a jump.
    pub(super) fn lag_free(p: &mut PlantParams, motors: bool) {
        p.steering.actuator_time_constant_s = None;
        if motors {
            for a in p.axles.iter_mut() {
                a.motors.iter_mut().for_each(|m| m.time_constant_s = 0.0);
            }
        }
    }

    /// Everything an evaluation leaves for the outputs and the next step, as text (Debug
    /// prints every f64 so that it reads back to the same bits).
    pub(super) fn evaluation_record(p: &Plant) -> String {
        let scratch: Vec<Scratch> = p
            .scratch
            .iter()
            .map(|s| Scratch {
                tin_before_jump: TireInput::default(),
                ..*s
            })
            .collect();
        format!(
            "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
            p.outputs, p.state, scratch, p.acc_v, p.acc_w, p.dv_prev, p.acc_w_prev, p.rot
        )
    }

    /// The re-evaluation after a jump of the lag-free actuators gives what the full one
    /// gives, bit for bit: with the steer angle and the torques jumping, each alone, and
    /// with a linear, a UA and two mixed tire sets (the Magic Formula tires are one).
    #[test]
    fn actuator_jump_reevaluation_matches_the_full_one() {
        let sets = [
            (None, false),
            (Some("car-ua"), false),
            (Some("heavy-mf52"), false),
            (Some("car-ua"), true),
        ];
        for (tire, mixed) in sets {
            for (steer, torque) in [(true, true), (false, true), (true, false)] {
                let mut a = turning_lag_free_car(tire, mixed);
                if steer {
                    a.state.steer_rad += 0.01;
                }
                if torque {
                    a.state.wheels[1].torque_nm -= 25.0;
                    a.state.wheels[2].torque_nm += 5.0;
                }
                let mut b = a.clone();
                a.reevaluate_after_actuator_jump();
                b.reevaluate_after_jump();
                let what = format!("{tire:?} mixed {mixed}, steer {steer}, torque {torque}");
                assert!(
                    evaluation_record(&a) == evaluation_record(&b),
                    "{what}: the records differ"
                );
                // The outputs differ from those before the jump (the test sees a change).
                let before = turning_lag_free_car(tire, mixed);
                assert!(
                    format!("{:?}", a.outputs) != format!("{:?}", before.outputs),
                    "{what}"
                );
            }
        }
    }
}

/// The re-evaluation after a lag-free actuator's jump that keeps what the jump leaves
/// (`reevaluate_after_actuator_jump`) against the full one (`reevaluate_after_jump`): two
/// plants stepped side by side, one with each, over 2000 steps of changing steer and torque
/// commands (some wheels keeping theirs, the steer angle through +0.0 and −0.0), with motor
/// faults, a new road, a failed motor, a new speed and a settle on the way, must agree to
/// the bit in every output, state, tire scratch and history value, on every tire model, both integration
/// schemes, with camber and anti-roll bars, on the car and the 8-axle vehicle.
#[cfg(test)]
mod jump_reuse {
    use super::tests::{evaluation_record, lag_free};
    use super::*;
    use crate::examples;
    use crate::motor::MotorFault;
    use std::cell::Cell;

    thread_local! {
        /// Whether `advance` takes the full re-evaluation after a jump (the reference).
        pub(super) static FORCE_FULL: Cell<bool> = const { Cell::new(false) };
    }

    fn fiala() -> Tire {
        let spec = "model = \"fiala\"\nunloaded_radius_m = 0.31\n\
            vertical_stiffness_n_per_m = 250e3\nvertical_damping_ns_per_m = 100.0\n\
            rated_load_n = 4500\nrelaxation_length_x_m = 0.12\nrelaxation_length_y_m = 0.25\n\
            rolling_resistance = 0.012\ncslip = 9e4\ncalpha = 7e4\numin = 0.7\numax = 0.9\n\
            r2_m = 0.05\ncalpha_load_exponent = 0.7\ncslip_load_exponent = 0.9\n";
        toml::from_str::<multiaxle_tire::TireSpec>(spec)
            .unwrap()
            .build(std::path::Path::new("."))
            .unwrap()
    }

    fn tire(name: &str) -> Tire {
        match name {
            "fiala" => fiala(),
            "car" => examples::car_tire(),
            n => multiaxle_tire::builtin(n).unwrap(),
        }
    }

    /// The car with lag-free steering and motors (`extras`: anti-roll bars and camber).
    fn car(front: &str, rear: &str, euler: bool, extras: bool) -> PlantParams {
        let mut p = examples::car_2axle();
        p.axles[0].tire = tire(front);
        p.axles[1].tire = tire(rear);
        lag_free(&mut p, true);
        for a in p.axles.iter_mut() {
            if extras {
                a.anti_roll_stiffness_nm_per_rad = 20e3;
                a.static_camber_rad = -0.01;
                a.camber_gain_rad_per_m = -0.5;
            }
        }
        if euler {
            p.integration.scheme = IntegrationScheme::SemiImplicitEuler;
        }
        p
    }

    /// The 8-axle vehicle with lag-free steering (and motors).
    fn eight(lag_free_motors: bool) -> PlantParams {
        let mut p = examples::paper_8x8();
        lag_free(&mut p, lag_free_motors);
        p
    }

    /// The inputs of step `k` (commands change every 10 steps) and the events before it.
    fn prepare(plant: &mut Plant, input: &mut PlantInputs, k: usize, torque_scale: f64) {
        let t = k as f64 * plant.step_s();
        if k % 10 == 0 {
            input.steer_rad = 0.03 * (3.0 * t).sin();
            if k % 40 == 0 {
                input.steer_rad = if k % 80 == 0 { 0.0 } else { -0.0 };
            }
            for (j, tq) in input.wheel_torque_nm.iter_mut().enumerate() {
                // Some wheels keep their command (no jump there).
                if (j + k / 10) % 3 != 0 {
                    *tq = torque_scale * (1.0 + 0.8 * (j as f64 + 5.0 * t).sin());
                }
            }
        }
        match k {
            300 => {
                plant.set_motor_fault(1, Some(MotorFault::Stuck)).unwrap();
            }
            500 => {
                plant
                    .set_motor_fault(2, Some(MotorFault::Derated { fraction: 0.5 }))
                    .unwrap();
            }
            700 => plant.set_road(Road::SplitMu {
                x0_m: 0.0,
                y0_m: 0.3,
                heading_rad: 0.0,
                mu_left: 0.3,
                mu_right: 0.9,
            }),
            800 => plant.set_motor_failed(3, true),
            900 => plant.set_forward_speed(15.0),
            1000 => {
                plant.set_motor_fault(1, None).unwrap();
            }
            1200 => {
                plant.settle().unwrap();
                plant.set_forward_speed(18.0);
            }
            _ => {}
        }
    }

    /// Steps a plant with the kept-value re-evaluation and one with the full one side by
    /// side; returns the steps compared.
    fn compare(what: &str, p: PlantParams, torque_scale: f64) -> usize {
        let mut plants = [Plant::new(p.clone()).unwrap(), Plant::new(p).unwrap()];
        let n = plants[0].wheel_count();
        let mut inputs = [PlantInputs::zeros(n), PlantInputs::zeros(n)];
        for plant in plants.iter_mut() {
            plant.set_forward_speed(20.0);
        }
        for k in 0..2000usize {
            let mut records = [String::new(), String::new()];
            let mut failed = false;
            for (i, full) in [false, true].into_iter().enumerate() {
                prepare(&mut plants[i], &mut inputs[i], k, torque_scale);
                FORCE_FULL.with(|f| f.set(full));
                let stepped = plants[i].step(&inputs[i]).map(|_| ());
                FORCE_FULL.with(|f| f.set(false));
                failed = stepped.is_err();
                records[i] = match stepped {
                    Ok(()) => evaluation_record(&plants[i]),
                    Err(e) => format!("{e}"),
                };
            }
            assert!(
                records[0] == records[1],
                "{what}: step {k} differs\n{}\n{}",
                records[0],
                records[1]
            );
            if failed {
                return k;
            }
        }
        2000
    }

    #[test]
    fn every_car_tire_set_agrees_with_the_full_reevaluation() {
        let names = ["car", "fiala", "car-ua", "heavy-mf52"];
        for f in names {
            for r in names {
                for euler in [false, true] {
                    for extras in [false, true] {
                        let heavy = f == "heavy-mf52" || r == "heavy-mf52";
                        let scale = if heavy { 300.0 } else { 60.0 };
                        let what = format!("car {f}/{r} euler {euler} extras {extras}");
                        let steps = compare(&what, car(f, r, euler, extras), scale);
                        assert!(steps > 1500, "{what}: only {steps} steps");
                    }
                }
            }
        }
    }

    #[test]
    fn the_eight_axle_vehicle_agrees_with_the_full_reevaluation() {
        assert_eq!(compare("8x8 lag-free steer", eight(false), 1500.0), 2000);
        assert_eq!(
            compare("8x8 lag-free steer+motors", eight(true), 1500.0),
            2000
        );
        let mut p = eight(true);
        let t = multiaxle_tire::builtin("heavy-ua").unwrap();
        p.axles.iter_mut().for_each(|a| a.tire = t.clone());
        assert_eq!(compare("8x8 UA lag-free", p, 1500.0), 2000);
    }
}
