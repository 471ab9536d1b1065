//! The vehicle file format: what a person writes, field by field (SPEC §2).
//!
//! These structs mirror the TOML one to one; they are checked and turned into a
//! [`crate::Vehicle`] by [`crate::load`]. Units are in the field names; SI except where a name
//! says otherwise (`_deg`, `_rpm`, `_kw`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A whole vehicle file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Short name, e.g. `paper-8x8`.
    pub name: String,
    /// One line saying what the vehicle is.
    #[serde(default)]
    pub description: String,
    /// Gravitational acceleration \[m/s²\].
    #[serde(default = "default_gravity")]
    pub gravity_mps2: f64,
    /// The sprung body.
    pub body: BodySpec,
    /// The steering linkage.
    pub steering: SteeringSpec,
    /// Aerodynamic drag.
    pub aero: AeroSpec,
    /// The axles, front to rear (at least two).
    pub axles: Vec<AxleSpec>,
    /// Tire sets by name; each axle names one. A set is `builtin = "NAME"` (other fields in
    /// the table override the built-in's; a built-in `.tir` tire takes only
    /// `friction_circle_clamp`), `file = "PATH"` (a TOML tire table), or a tire table inline
    /// (`model = "ua" | "fiala" | "linear" | "magic_formula"`, see the tire crate; a Magic
    /// Formula set is `file = "x.tir"` with the optional `friction_circle_clamp = true`,
    /// default false: standard MF 5.2).
    pub tires: BTreeMap<String, toml::Table>,
    /// In-wheel motor types by name; each driven axle names one (an axle that names none is
    /// undriven).
    #[serde(default)]
    pub motors: BTreeMap<String, MotorSpec>,
    /// Settings of the direct-yaw-moment controller for this vehicle; every field has a
    /// default.
    #[serde(default)]
    pub controller: ControllerSpec,
}

/// Controller settings a vehicle file may give (SPEC §4). The LQR weights follow Bryson's
/// rule: q_β = 1/β_max², q_r = 1/r_max², R = 1/M_max².
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// Controller sample time \[s\].
    pub sample_time_s: f64,
    /// Largest acceptable sideslip error β_max in Bryson's rule \[deg\].
    pub lqr_sideslip_max_deg: f64,
    /// Largest acceptable yaw-rate error r_max in Bryson's rule \[rad/s\].
    pub lqr_yaw_rate_max_rad_s: f64,
    /// Largest acceptable feedback yaw moment M_max in Bryson's rule \[N·m\]; absent: the yaw
    /// moment the wheels can make straight ahead, Σ 0.8 F_z |y|.
    pub lqr_yaw_moment_max_nm: Option<f64>,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self {
            sample_time_s: 0.01,
            lqr_sideslip_max_deg: 2.0,
            lqr_yaw_rate_max_rad_s: 0.1,
            lqr_yaw_moment_max_nm: None,
        }
    }
}

fn default_gravity() -> f64 {
    9.81
}

/// The sprung body (everything carried by the suspension springs).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Sprung mass \[kg\].
    pub mass_kg: f64,
    /// Sprung centre of mass, distance behind the first axle \[m\].
    pub cg_behind_first_axle_m: f64,
    /// Sprung centre of mass height above the ground at static ride height \[m\].
    pub cg_height_m: f64,
    /// Roll inertia of the sprung body alone about the sprung CG \[kg·m²\] (the unsprung
    /// masses are separate bodies of the plant).
    pub roll_inertia_kg_m2: f64,
    /// Pitch inertia of the sprung body alone about the sprung CG \[kg·m²\].
    pub pitch_inertia_kg_m2: f64,
    /// Yaw inertia of the sprung body alone about the sprung CG \[kg·m²\]: do not include
    /// the wheels. The whole-vehicle I_z that the linear model and the controller use adds
    /// the unsprung masses as point masses at their wheel centres, Σ m_u (x² + y²), and the
    /// body's own offset from the whole-vehicle CG (parallel axes; SPEC §1).
    pub yaw_inertia_kg_m2: f64,
}

/// The steering linkage (SPEC §2, paper eq. (3)).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringSpec {
    /// 1-based number of the non-steered axle through which the kinematic turn centre passes
    /// (the paper's axle 5).
    pub reference_axle: usize,
    /// Largest first-axle road-wheel angle the linkage allows \[deg\].
    #[serde(default = "default_max_angle")]
    pub max_angle_deg: f64,
    /// Time constant of the steering actuator, 0 for none \[s\].
    #[serde(default)]
    pub actuator_time_constant_s: f64,
}

fn default_max_angle() -> f64 {
    35.0
}

/// Aerodynamic drag F = ½ ρ C_d A u², acting at `centre_height_m`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Drag coefficient times frontal area C_d·A \[m²\].
    pub drag_area_m2: f64,
    /// Air density \[kg/m³\].
    #[serde(default = "default_air_density")]
    pub air_density_kg_m3: f64,
    /// Height of the centre of pressure above the ground \[m\].
    pub centre_height_m: f64,
}

fn default_air_density() -> f64 {
    1.2
}

/// One axle with its two wheels (left and right are mirror images).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AxleSpec {
    /// Distance behind the first axle \[m\]; 0 for the first axle, increasing to the rear.
    pub position_m: f64,
    /// Track: distance between the left and right contact points \[m\].
    pub track_m: f64,
    /// Whether the axle steers (through the linkage; axles behind the reference axle steer
    /// opposite to the front).
    pub steered: bool,
    /// Unsprung mass per wheel (wheel, hub, motor, upright share) \[kg\].
    pub unsprung_mass_kg: f64,
    /// Suspension spring rate per wheel, at the wheel \[N/m\].
    pub spring_n_per_m: f64,
    /// Suspension damping per wheel, at the wheel \[N·s/m\].
    pub damper_ns_per_m: f64,
    /// Roll-centre height above the ground \[m\]: where horizontal tire forces reach the body.
    pub roll_centre_height_m: f64,
    /// Spin inertia of one wheel with its hub, without the motor rotor \[kg·m²\].
    pub wheel_inertia_kg_m2: f64,
    /// Name of the tire set in `[tires]`.
    pub tire: String,
    /// Name of the motor type in `[motors]`; leave the field out for an undriven axle. Its
    /// wheels then roll freely (no motor torque, no rotor inertia), the E-drive allocates the
    /// drive force and the yaw moment over the driven wheels only and the M-drive splits its
    /// even torque over them. At least one axle must be driven.
    #[serde(default)]
    pub motor: Option<String>,
    /// Compression travel from the static position at which a bump stop engages \[m\]; give it
    /// with `bump_stop_rate_n_per_m`, or neither for no bump stop.
    #[serde(default)]
    pub bump_stop_clearance_m: Option<f64>,
    /// Stiffness of the bump stop once engaged \[N/m\].
    #[serde(default)]
    pub bump_stop_rate_n_per_m: Option<f64>,
    /// Roll stiffness of the axle's anti-roll bar \[N·m/rad\], ≥ 0; default 0 (no bar). The
    /// bar pushes the two wheels' travels toward each other with the force
    /// K / B² · (s_L − s_R) along each travel (B the track), which adds K to the axle's
    /// suspension roll stiffness k_s B²/2 (Gillespie, *Fundamentals of Vehicle Dynamics*,
    /// ch. 9), in series with the tires. (CommonRoad's `K_tsf`, `K_tsr` write the same
    /// stiffness with a negative sign: enter its magnitude.)
    #[serde(default)]
    pub anti_roll_stiffness_nm_per_rad: f64,
    /// Camber of both wheels at the design position \[deg\], mirror-symmetric: > 0 when the
    /// wheel top leans outward, away from the vehicle's centre line; default 0. In ISO
    /// inclination (> 0: top toward −y) that is γ = −camber on the left wheel and +camber on
    /// the right one.
    #[serde(default)]
    pub static_camber_deg: f64,
    /// Camber change per metre of the wheel's own bump travel \[deg/m\], same sign rule as
    /// `static_camber_deg` (a double wishbone whose wheel top moves inward in bump has a
    /// negative gain, typically −10 to −30 deg/m); default 0. The tire sees the body's lean
    /// plus static camber plus gain × travel.
    #[serde(default)]
    pub camber_gain_deg_per_m: f64,
}

/// An in-wheel motor with its hub reducer.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// Peak torque at the motor shaft, below base speed \[N·m\].
    pub peak_torque_nm: f64,
    /// Peak power at the motor shaft \[kW\]; with the peak torque it sets the base speed.
    pub peak_power_kw: f64,
    /// Highest motor speed \[rpm\].
    pub max_speed_rpm: f64,
    /// Hub reducer ratio, motor speed over wheel speed \[–\].
    pub reducer_ratio: f64,
    /// Hub reducer efficiency in (0, 1] \[–\].
    pub reducer_efficiency: f64,
    /// First-order torque response time constant \[s\].
    pub time_constant_s: f64,
    /// Rotor inertia at the motor shaft \[kg·m²\].
    pub rotor_inertia_kg_m2: f64,
}
