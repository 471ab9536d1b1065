//! The plant's parameters: one plain struct, SI units, every field documented (SPEC §2).

use multiaxle_tire::{Tire, TireModel};

/// Everything that can go wrong when building or running the plant.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A parameter is out of its physical range.
    #[error("invalid plant parameter {field}: {message}")]
    InvalidParams {
        /// Field path, e.g. `axles[2].spring_rate_n_per_m`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The input vector does not have one torque per wheel.
    #[error("expected {expected} wheel torque commands, got {got}")]
    InputLength {
        /// Number of wheels (2 per axle).
        expected: usize,
        /// Number of commands given.
        got: usize,
    },
    /// A state went non-finite (NaN or ±∞); the run is stopped.
    #[error("state {state} became non-finite at t = {time_s} s")]
    NonFinite {
        /// Simulation time at the end of the failed step \[s\].
        time_s: f64,
        /// Name of the first offending state, e.g. `wheel[3].torque_nm`.
        state: String,
    },
    /// The static equilibrium could not be found.
    #[error("static equilibrium not found: {0}")]
    Settle(String),
}

/// An optional progressive bump stop acting in parallel with the spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BumpStop {
    /// Compression travel from the design position at which the stop engages \[m\], ≥ 0.
    pub clearance_m: f64,
    /// Stop stiffness once engaged (force = rate · (travel − clearance)) \[N/m\].
    pub rate_n_per_m: f64,
}

/// One in-wheel motor with its hub reducer (issue 3 item 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorParams {
    /// Peak torque at the motor shaft, available from 0 to the base speed \[N·m\].
    pub peak_torque_nm: f64,
    /// Base speed of the motor shaft: end of the constant-torque range \[rad/s\].
    pub base_speed_radps: f64,
    /// Maximum shaft power in the constant-power range, motoring and regenerating \[W\].
    pub max_power_w: f64,
    /// Maximum shaft speed; no torque beyond it \[rad/s\].
    pub max_speed_radps: f64,
    /// Hub reducer ratio i = motor speed / wheel speed \[–\].
    pub reducer_ratio: f64,
    /// Reducer efficiency η in (0, 1] \[–\]: wheel torque = η·i·T_shaft when motoring,
    /// i·T_shaft/η when regenerating.
    pub reducer_efficiency: f64,
    /// First-order lag of the delivered torque \[s\] (0 = no lag).
    pub time_constant_s: f64,
    /// Rotor inertia about its own axis \[kg·m²\]; the wheel sees i²·J_rotor.
    pub rotor_inertia_kg_m2: f64,
    /// A failed motor delivers no torque.
    pub failed: bool,
}

/// One axle: two wheels, left (y = +B/2) and right (y = −B/2).
#[derive(Clone, Debug, PartialEq)]
pub struct AxleParams {
    /// Longitudinal position of the axle from the body reference point, forward positive \[m\].
    pub x_m: f64,
    /// Track B_i \[m\].
    pub track_m: f64,
    /// Whether the axle's wheels are steered (SPEC §2 turn-centre form).
    pub steered: bool,
    /// Unsprung mass per wheel (wheel, hub, motor, part of the links) \[kg\].
    pub unsprung_mass_kg: f64,
    /// Linear spring rate per wheel along the wheel's travel direction \[N/m\].
    pub spring_rate_n_per_m: f64,
    /// Spring force at the design position (body level, sprung CG at `sprung_cg_height_m`)
    /// \[N\]. Equal preloads with equal rates mean equal free lengths. The plant settles to
    /// its own static equilibrium, which is the design position only when the preloads
    /// balance the sprung weight.
    pub spring_preload_n: f64,
    /// Linear damper rate per wheel \[N·s/m\].
    pub damper_ns_per_m: f64,
    /// Optional bump stop.
    pub bump_stop: Option<BumpStop>,
    /// Roll-centre height above the ground at design position \[m\], 0 ≤ h < B/2·10.
    /// Realised by inclining each wheel's travel so that lines through the contact points
    /// normal to the travel meet at this height on the centre line (module docs).
    pub roll_centre_height_m: f64,
    /// Spin inertia per wheel of wheel, tire and hub, without the motor rotor \[kg·m²\].
    pub wheel_spin_inertia_kg_m2: f64,
    /// Tire model of both wheels (vertical stiffness/damping, radius, relaxation lengths and
    /// rolling resistance come from its properties).
    pub tire: Tire,
    /// Motors, \[left, right\].
    pub motors: [MotorParams; 2],
    /// Roll stiffness of the axle's anti-roll bar \[N·m/rad\], ≥ 0 (0: none). The bar adds
    /// the force K / B² · (s_own − s_other) along each wheel's travel, compression positive
    /// (module docs of the crate, (P1b)).
    pub anti_roll_stiffness_nm_per_rad: f64,
    /// Camber of both wheels at the design position \[rad\], mirror-symmetric: > 0 when the
    /// wheel top leans outward (ISO inclination −camber on the left, +camber on the right).
    pub static_camber_rad: f64,
    /// Camber change per metre of the wheel's bump travel \[rad/m\], same sign rule.
    pub camber_gain_rad_per_m: f64,
}

/// Steering linkage (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteeringParams {
    /// 0-based index of the non-steered reference axle k through whose lateral line the turn
    /// centre passes (the paper's axle 5 is index 4).
    pub reference_axle_index: usize,
    /// Optional first-order lag of the first-axle road-wheel angle \[s\].
    pub actuator_time_constant_s: Option<f64>,
}

/// Aerodynamic drag, acting along the heading at the sprung CG's longitudinal position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroParams {
    /// Drag coefficient times frontal area C_d·A \[m²\].
    pub drag_area_m2: f64,
    /// Air density \[kg/m³\].
    pub air_density_kg_per_m3: f64,
    /// Height of the centre of pressure above the ground at design position \[m\].
    pub centre_of_pressure_height_m: f64,
}

/// How one fixed step advances the state (see the crate docs, (P12)). Both schemes take one
/// force evaluation per step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IntegrationScheme {
    /// First order: semi-implicit (symplectic) Euler for the body and the suspension,
    /// backward Euler for wheel spin and tire relaxation.
    SemiImplicitEuler,
    /// Second order: Adams–Bashforth 2 for the accelerations, trapezoidal positions and
    /// angles, Crank–Nicolson for wheel spin and tire relaxation with the body-driven slip
    /// velocities extrapolated to mid-step (an IMEX CN/AB2 scheme).
    #[default]
    ImexAb2,
}

/// Integration settings (issue 3 item 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegrationParams {
    /// Fixed time step \[s\]. Default 2 ms (justified by the convergence test); a plant
    /// built from a vehicle file takes the vehicle's default, [`crate::default_step_s`].
    pub step_s: f64,
    /// Integration scheme. Default [`IntegrationScheme::ImexAb2`].
    pub scheme: IntegrationScheme,
    /// Speed below which the slip denominators |V_x| are held at this value \[m/s\]: the
    /// relaxation equations stay defined at standstill and the tire behaves as a stiff
    /// damped spring there instead of a singular slip. Default 0.5 m/s.
    pub low_speed_mps: f64,
}

impl Default for IntegrationParams {
    fn default() -> Self {
        Self {
            step_s: 2e-3,
            scheme: IntegrationScheme::default(),
            low_speed_mps: 0.5,
        }
    }
}

/// All parameters of the plant \[SI\]. Body x forward, y left, z up (ISO 8855).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantParams {
    /// Sprung (body) mass \[kg\].
    pub sprung_mass_kg: f64,
    /// Sprung-body roll inertia about its CG, body x axis \[kg·m²\].
    pub sprung_roll_inertia_kg_m2: f64,
    /// Sprung-body pitch inertia about its CG, body y axis \[kg·m²\].
    pub sprung_pitch_inertia_kg_m2: f64,
    /// Sprung-body yaw inertia about its CG, body z axis \[kg·m²\].
    pub sprung_yaw_inertia_kg_m2: f64,
    /// Longitudinal position of the sprung CG from the body reference, forward positive \[m\].
    pub sprung_cg_x_m: f64,
    /// Height of the sprung CG above the ground at the design position \[m\].
    pub sprung_cg_height_m: f64,
    /// Axles from the front (index 0 = axle 1).
    pub axles: Vec<AxleParams>,
    /// Steering linkage.
    pub steering: SteeringParams,
    /// Aerodynamic drag.
    pub aero: AeroParams,
    /// Gravitational acceleration \[m/s²\].
    pub gravity_mps2: f64,
    /// Integration settings.
    pub integration: IntegrationParams,
}

fn bad(field: impl Into<String>, message: impl Into<String>) -> PlantError {
    PlantError::InvalidParams {
        field: field.into(),
        message: message.into(),
    }
}

fn positive(field: &str, v: f64) -> Result<(), PlantError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(field, format!("must be finite and > 0, got {v}")))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), PlantError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(field, format!("must be finite and ≥ 0, got {v}")))
    }
}

impl PlantParams {
    /// Number of wheels, 2 per axle; wheel index = 2·axle + (0 left, 1 right).
    pub fn wheel_count(&self) -> usize {
        2 * self.axles.len()
    }

    /// Total mass m: sprung plus all unsprung masses \[kg\].
    pub fn total_mass_kg(&self) -> f64 {
        self.sprung_mass_kg
            + self
                .axles
                .iter()
                .map(|a| 2.0 * a.unsprung_mass_kg)
                .sum::<f64>()
    }

    /// Longitudinal position of the whole-vehicle CG from the body reference at design
    /// position \[m\].
    pub fn whole_cg_x_m(&self) -> f64 {
        let mx = self.sprung_mass_kg * self.sprung_cg_x_m
            + self
                .axles
                .iter()
                .map(|a| 2.0 * a.unsprung_mass_kg * a.x_m)
                .sum::<f64>();
        mx / self.total_mass_kg()
    }

    /// Checks every parameter; the error names the field.
    pub fn validate(&self) -> Result<(), PlantError> {
        self.validate_body()?;
        if self.axles.is_empty() {
            return Err(bad("axles", "at least one axle is needed"));
        }
        for (i, a) in self.axles.iter().enumerate() {
            self.validate_axle(i, a)?;
        }
        self.validate_steering()
    }

    /// The sprung body's mass, inertias and CG, gravity, the integration settings and the
    /// aerodynamic drag terms.
    fn validate_body(&self) -> Result<(), PlantError> {
        positive("sprung_mass_kg", self.sprung_mass_kg)?;
        positive("sprung_roll_inertia_kg_m2", self.sprung_roll_inertia_kg_m2)?;
        positive(
            "sprung_pitch_inertia_kg_m2",
            self.sprung_pitch_inertia_kg_m2,
        )?;
        positive("sprung_yaw_inertia_kg_m2", self.sprung_yaw_inertia_kg_m2)?;
        if !self.sprung_cg_x_m.is_finite() {
            return Err(bad("sprung_cg_x_m", "must be finite"));
        }
        positive("sprung_cg_height_m", self.sprung_cg_height_m)?;
        positive("gravity_mps2", self.gravity_mps2)?;
        positive("integration.step_s", self.integration.step_s)?;
        if self.integration.step_s > 0.01 {
            return Err(bad("integration.step_s", "must be ≤ 0.01 s"));
        }
        positive("integration.low_speed_mps", self.integration.low_speed_mps)?;
        non_negative("aero.drag_area_m2", self.aero.drag_area_m2)?;
        non_negative(
            "aero.air_density_kg_per_m3",
            self.aero.air_density_kg_per_m3,
        )?;
        non_negative(
            "aero.centre_of_pressure_height_m",
            self.aero.centre_of_pressure_height_m,
        )?;
        Ok(())
    }

    /// Axle `i`: its geometry, suspension, wheel, tire and motors. The tire checks use
    /// the gravity and sprung CG height because the static wheel-centre height depends on
    /// them.
    fn validate_axle(&self, i: usize, a: &AxleParams) -> Result<(), PlantError> {
        let f = |name: &str| format!("axles[{i}].{name}");
        if !a.x_m.is_finite() {
            return Err(bad(f("x_m"), "must be finite"));
        }
        positive(&f("track_m"), a.track_m)?;
        positive(&f("unsprung_mass_kg"), a.unsprung_mass_kg)?;
        positive(&f("spring_rate_n_per_m"), a.spring_rate_n_per_m)?;
        if !a.spring_preload_n.is_finite() {
            return Err(bad(f("spring_preload_n"), "must be finite"));
        }
        non_negative(&f("damper_ns_per_m"), a.damper_ns_per_m)?;
        if let Some(b) = a.bump_stop {
            non_negative(&f("bump_stop.clearance_m"), b.clearance_m)?;
            non_negative(&f("bump_stop.rate_n_per_m"), b.rate_n_per_m)?;
        }
        non_negative(&f("roll_centre_height_m"), a.roll_centre_height_m)?;
        if a.roll_centre_height_m > 5.0 * a.track_m {
            return Err(bad(
                f("roll_centre_height_m"),
                "must be below 5 tracks (travel nearly horizontal)",
            ));
        }
        positive(&f("wheel_spin_inertia_kg_m2"), a.wheel_spin_inertia_kg_m2)?;
        non_negative(
            &f("anti_roll_stiffness_nm_per_rad"),
            a.anti_roll_stiffness_nm_per_rad,
        )?;
        for (name, v) in [
            ("static_camber_rad", a.static_camber_rad),
            ("camber_gain_rad_per_m", a.camber_gain_rad_per_m),
        ] {
            if !v.is_finite() {
                return Err(bad(f(name), "must be finite"));
            }
        }
        let p = a.tire.properties();
        positive(&f("tire.unloaded_radius_m"), p.unloaded_radius_m)?;
        positive(
            &f("tire.vertical_stiffness_n_per_m"),
            p.vertical_stiffness_n_per_m,
        )?;
        non_negative(
            &f("tire.vertical_damping_ns_per_m"),
            p.vertical_damping_ns_per_m,
        )?;
        non_negative(&f("tire.relaxation_length_x_m"), p.relaxation_length_x_m)?;
        non_negative(&f("tire.relaxation_length_y_m"), p.relaxation_length_y_m)?;
        non_negative(&f("tire.rolling_resistance"), p.rolling_resistance)?;
        let centre = p.unloaded_radius_m
            - (a.spring_preload_n + a.unsprung_mass_kg * self.gravity_mps2)
                / p.vertical_stiffness_n_per_m;
        if centre <= 0.0 {
            return Err(bad(
                f("spring_preload_n"),
                "preload and unsprung weight flatten the tire below its rim",
            ));
        }
        if centre >= self.sprung_cg_height_m + 5.0 {
            return Err(bad(f("tire.unloaded_radius_m"), "implausibly large"));
        }
        for (side, m) in a.motors.iter().enumerate() {
            validate_motor(i, side, m)?;
        }
        Ok(())
    }

    /// The steering reference axle and actuator: the steering kinematics measure every
    /// axle's angle from the reference axle, so it must exist, not steer, and lie behind
    /// the first (steered) axle.
    fn validate_steering(&self) -> Result<(), PlantError> {
        let k = self.steering.reference_axle_index;
        if k >= self.axles.len() {
            return Err(bad(
                "steering.reference_axle_index",
                format!("{k} is not an axle index (0..{})", self.axles.len()),
            ));
        }
        if self.axles[k].steered {
            return Err(bad(
                "steering.reference_axle_index",
                "the reference axle must not steer",
            ));
        }
        if self.axles.iter().any(|a| a.steered) {
            if !self.axles[0].steered {
                return Err(bad(
                    "axles[0].steered",
                    "the steering input is the first axle's angle: axle 1 must steer",
                ));
            }
            if self.axles[0].x_m - self.axles[k].x_m <= 0.0 {
                return Err(bad(
                    "steering.reference_axle_index",
                    "axle 1 must lie ahead of the reference axle (L_1k > 0)",
                ));
            }
        }
        if let Some(t) = self.steering.actuator_time_constant_s {
            non_negative("steering.actuator_time_constant_s", t)?;
        }
        Ok(())
    }
}

/// Motor `side` (0 left, 1 right) of axle `i`: torque, speed and power limits, reducer
/// and the torque lag.
fn validate_motor(i: usize, side: usize, m: &MotorParams) -> Result<(), PlantError> {
    let g = |name: &str| format!("axles[{i}].motors[{side}].{name}");
    non_negative(&g("peak_torque_nm"), m.peak_torque_nm)?;
    positive(&g("base_speed_radps"), m.base_speed_radps)?;
    non_negative(&g("max_power_w"), m.max_power_w)?;
    positive(&g("max_speed_radps"), m.max_speed_radps)?;
    if m.max_speed_radps < m.base_speed_radps {
        return Err(bad(g("max_speed_radps"), "must be ≥ base_speed_radps"));
    }
    positive(&g("reducer_ratio"), m.reducer_ratio)?;
    if !(m.reducer_efficiency > 0.0 && m.reducer_efficiency <= 1.0) {
        return Err(bad(g("reducer_efficiency"), "must be in (0, 1]"));
    }
    non_negative(&g("time_constant_s"), m.time_constant_s)?;
    non_negative(&g("rotor_inertia_kg_m2"), m.rotor_inertia_kg_m2)?;
    Ok(())
}
