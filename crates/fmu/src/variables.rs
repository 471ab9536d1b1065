//! The variables of each FMU, generated from the vehicle (its wheel count is fixed at export)
//! and, for the vehicle FMU, from the scenario. One table serves both the modelDescription.xml
//! and the running instance: a variable's value reference is its index in the table, so the
//! two cannot disagree.
//!
//! Names are those of the time-series columns of `simulate` (see
//! [`multiaxle_sim::signals::columns`]): a controller input and the vehicle output that feeds
//! it have the same name, and so have a vehicle torque input and the controller output that
//! drives it (`torque_command_nm_1l`, …), so a master can connect the two FMUs by name.

use multiaxle_control::ControllerParams;
use multiaxle_sim::signals::{columns, wheel_label, Read, CHANNELS};
use multiaxle_world::Road;

/// Which of the two FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuKind {
    /// The direct-yaw-moment controller (E-drive): measurements in, wheel torques out.
    Controller,
    /// The 38-DOF vehicle with the scenario's driver: steering and wheel torques in, the
    /// time-series channels out.
    Vehicle,
}

impl FmuKind {
    /// `controller` or `vehicle`, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FmuKind::Controller => "controller",
            FmuKind::Vehicle => "vehicle",
        }
    }

    /// The FMI model identifier: the name of the shared library inside the FMU.
    pub fn model_identifier(self) -> &'static str {
        match self {
            FmuKind::Controller => "multiaxle_controller",
            FmuKind::Vehicle => "multiaxle_vehicle",
        }
    }

    /// The kind named `name` (`controller` or `vehicle`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "controller" => Some(FmuKind::Controller),
            "vehicle" => Some(FmuKind::Vehicle),
            _ => None,
        }
    }
}

/// FMI causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before the model is built (FMI variability `fixed`).
    Parameter,
    /// Set by the master at every communication point.
    Input,
    /// Read by the master.
    Output,
}

/// FMI type of a variable (the instance stores every value as an `f64`; integers and
/// booleans are exact in it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean` (0 or 1).
    Boolean,
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name, as the CSV column where there is one.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Type.
    pub ty: VarType,
    /// Whether the value changes only at the controller's samples (FMI `discrete`) rather
    /// than continuously; parameters are `fixed` whatever this says.
    pub discrete: bool,
    /// FMI unit name (declared in the UnitDefinitions); `None` for a dimensionless value.
    pub unit: Option<&'static str>,
    /// One line for the modelDescription.
    pub description: String,
    /// Start value (parameters and inputs; ignored for outputs) in the variable's own unit.
    pub start: f64,
}

impl Variable {
    fn new(name: impl Into<String>, causality: Causality, description: impl Into<String>) -> Self {
        let name = name.into();
        Self {
            unit: unit_of(&name),
            name,
            causality,
            ty: VarType::Real,
            discrete: false,
            description: description.into(),
            start: 0.0,
        }
    }

    fn start(mut self, start: f64) -> Self {
        self.start = start;
        self
    }

    fn typed(mut self, ty: VarType) -> Self {
        self.ty = ty;
        self.discrete = true;
        self.unit = None;
        self
    }

    fn discrete(mut self) -> Self {
        self.discrete = true;
        self
    }

    fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
}

/// The units the variables use, as FMI `Unit` elements: (name, base-unit exponents as
/// (kg, m, s, rad)).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("s", [0, 0, 1, 0]),
    ("m", [0, 1, 0, 0]),
    ("rad", [0, 0, 0, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("m/s2", [0, 1, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("rad-2", [0, 0, 0, -2]),
    ("s2/rad2", [0, 0, 2, -2]),
    ("1/(N.m)2", [-2, -4, 4, 0]),
];

/// The unit of a column from the unit suffix of its channel name (`_mps`, `_radps`, …).
fn unit_of(name: &str) -> Option<&'static str> {
    let base = channel_base(name);
    let suffix = base.rsplit('_').next().unwrap_or("");
    Some(match suffix {
        "s" => "s",
        "m" => "m",
        "rad" => "rad",
        "mps" => "m/s",
        "radps" => "rad/s",
        "mps2" => "m/s2",
        "n" => "N",
        "nm" => "N.m",
        _ => return None,
    })
}

/// The channel name of a column: the name without its wheel suffix (`fz_n_3l` → `fz_n`).
fn channel_base(name: &str) -> &str {
    match name.rsplit_once('_') {
        Some((base, label)) if is_wheel_label(label) => base,
        _ => name,
    }
}

fn is_wheel_label(s: &str) -> bool {
    let (digits, side) = s.split_at(s.len().saturating_sub(1));
    !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) && (side == "l" || side == "r")
}

/// What each time-series channel is, for the modelDescription; `None` for a channel this
/// table does not know yet (a test fails then, so that a new channel gets a description).
pub fn channel_description(channel: &str) -> Option<&'static str> {
    Some(match channel {
        "t_s" => "Scenario time",
        "x_m" => "CG position, world x",
        "y_m" => "CG position, world y (left)",
        "psi_rad" => "Yaw angle",
        "u_mps" => "Forward speed u (body frame)",
        "v_mps" => "Lateral speed v (body frame, left)",
        "yaw_rate_radps" => "Yaw rate r",
        "beta_rad" => "Body sideslip beta = atan(v/u)",
        "ay_mps2" => "Lateral acceleration",
        "delta1_rad" => "First-axle road-wheel angle commanded to the steering actuator in the last period",
        "delta1_delivered_rad" => "First-axle road-wheel angle the actuator has delivered (what the controller measures)",
        "yaw_rate_ref_radps" => "Reference yaw rate r_d of the built-in E-drive's reference model (its last sample)",
        "beta_ref_rad" => "Reference sideslip beta_d of the built-in E-drive's reference model (its last sample)",
        "mz_nm" => "Direct yaw moment of the built-in E-drive controller (its last sample; applied only when torques_from_input = false)",
        "mz_ff_nm" => "Feed-forward part of the built-in E-drive's yaw moment (its last sample)",
        "mz_fb_nm" => "Feedback part of the built-in E-drive's yaw moment (its last sample)",
        "weight_a" => "Fuzzy weight a of the built-in E-drive's blended feed-forward (its last sample)",
        "lateral_error_m" => "Signed lateral distance from the scenario's reference path, + left (0 without a path)",
        "drive_force_demand_n" => "The scenario driver's total drive-force demand (speed controller)",
        "fz_n" => "Tire vertical load",
        "fx_n" => "Tire longitudinal force",
        "fy_n" => "Tire lateral force",
        "torque_nm" => "Wheel torque the motor delivered in the last plant step (after its envelope)",
        "omega_radps" => "Wheel spin speed",
        "kappa" => "Longitudinal slip ratio",
        "alpha_rad" => "Slip angle",
        "steer_rad" => "Road-wheel steering angle",
        "roll_rad" => "Body roll angle",
        "pitch_rad" => "Body pitch angle",
        "camber_rad" => "Tire inclination to the road (ISO: > 0 leans the wheel top toward -y)",
        _ => return None,
    })
}

/// Indices (value references) of the controller FMU's variables, for `n` wheels, in the
/// order of [`controller_variables`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ControllerLayout {
    /// Number of wheels.
    pub n: usize,
}

impl ControllerLayout {
    /// Parameter `sample_time_s`.
    pub const SAMPLE_TIME: usize = 0;
    /// Parameter `lqr_q_beta`.
    pub const Q_BETA: usize = 1;
    /// Parameter `lqr_q_r`.
    pub const Q_R: usize = 2;
    /// Parameter `lqr_r`.
    pub const R: usize = 3;
    /// Input `u_mps`.
    pub const SPEED: usize = 4;
    /// Input `beta_rad`.
    pub const SIDESLIP: usize = 5;
    /// Input `yaw_rate_radps`.
    pub const YAW_RATE: usize = 6;
    /// Input `delta1_delivered_rad`.
    pub const STEER: usize = 7;
    /// Input `drive_force_demand_n`.
    pub const DEMAND: usize = 8;
    const WHEELS: usize = 9;
    /// Per-wheel input blocks, in order: steer, load, lateral force, spin, μ.
    pub const WHEEL_INPUTS: usize = 5;

    /// Input of wheel `j` in per-wheel block `block` (0 steer, 1 F_z, 2 F_y, 3 ω, 4 μ).
    pub fn wheel_input(self, block: usize, j: usize) -> usize {
        Self::WHEELS + block * self.n + j
    }

    /// Output `torque_command_nm_<wheel j>`.
    pub fn torque(self, j: usize) -> usize {
        Self::WHEELS + Self::WHEEL_INPUTS * self.n + j
    }

    /// First of the scalar outputs after the torques, in the order of
    /// [`CONTROLLER_SCALAR_OUTPUTS`].
    pub fn scalar_outputs(self) -> usize {
        self.torque(self.n)
    }

    /// Output `faults`.
    pub fn faults(self) -> usize {
        self.scalar_outputs() + CONTROLLER_SCALAR_OUTPUTS.len()
    }

    /// Output `safe_mode`.
    pub fn safe_mode(self) -> usize {
        self.faults() + 1
    }
}

/// The controller's real-valued outputs after the torques: (name, description).
pub const CONTROLLER_SCALAR_OUTPUTS: [(&str, &str); 6] = [
    ("mz_nm", "Direct yaw moment M_z after its cap"),
    ("mz_ff_nm", "Feed-forward yaw moment M_ff"),
    ("mz_fb_nm", "Feedback yaw moment M_fb (LQR)"),
    (
        "yaw_rate_ref_radps",
        "Reference yaw rate r_d (reference model)",
    ),
    (
        "beta_ref_rad",
        "Reference sideslip beta_d (reference model)",
    ),
    ("weight_a", "Fuzzy weight a of the blended feed-forward"),
];

const WHEEL_INPUT_NAMES: [(&str, &str); ControllerLayout::WHEEL_INPUTS] = [
    ("steer_rad", "Measured road-wheel steering angle"),
    ("fz_n", "Vertical load estimate"),
    ("fy_n", "Lateral tire force estimate"),
    ("omega_radps", "Wheel spin speed"),
    ("mu", "Road friction estimate under the wheel"),
];

/// The controller FMU's variables for the controller built from `params` (defaults from the
/// vehicle file): parameters, then inputs, then outputs.
pub fn controller_variables(params: &ControllerParams) -> Vec<Variable> {
    use Causality::{Input, Output, Parameter};
    let n = params.wheel_count;
    let w = params.upper.weights;
    let mut v = vec![
        Variable::new("sample_time_s", Parameter, "Controller sample period")
            .start(params.sample_time_s),
        Variable::new(
            "lqr_q_beta",
            Parameter,
            "LQR weight on the sideslip error q_beta (paper eq. (20))",
        )
        .unit("rad-2")
        .start(w.q_beta),
        Variable::new("lqr_q_r", Parameter, "LQR weight on the yaw-rate error q_r")
            .unit("s2/rad2")
            .start(w.q_r),
        Variable::new(
            "lqr_r",
            Parameter,
            "LQR weight on the feedback yaw moment R",
        )
        .unit("1/(N.m)2")
        .start(w.r),
        Variable::new("u_mps", Input, "Forward speed u"),
        Variable::new("beta_rad", Input, "Body sideslip beta"),
        Variable::new("yaw_rate_radps", Input, "Yaw rate r"),
        Variable::new(
            "delta1_delivered_rad",
            Input,
            "First-axle road-wheel angle delivered by the actuator",
        ),
        Variable::new(
            "drive_force_demand_n",
            Input,
            "The driver's total drive-force demand (negative: regenerative braking)",
        ),
    ];
    for (name, what) in WHEEL_INPUT_NAMES {
        for (j, wheel) in params.wheels().iter().enumerate() {
            let start = match name {
                "fz_n" => wheel.static_load_n,
                "mu" => 1.0,
                _ => 0.0,
            };
            let label = wheel_label(j);
            v.push(
                Variable::new(
                    format!("{name}_{label}"),
                    Input,
                    format!("{what}, wheel {label}"),
                )
                .start(start),
            );
        }
    }
    for j in 0..n {
        let label = wheel_label(j);
        v.push(
            Variable::new(
                format!("torque_command_nm_{label}"),
                Output,
                format!("Wheel torque command, + driving forward, wheel {label}"),
            )
            .unit("N.m")
            .discrete(),
        );
    }
    for (name, what) in CONTROLLER_SCALAR_OUTPUTS {
        v.push(Variable::new(name, Output, what).discrete());
    }
    v.push(
        Variable::new(
            "faults",
            Output,
            "Fault and status bits of the last sample (1 speed, 2 sideslip, 4 yaw rate, 8 steer, \
             16 demand, 32 wheel count, 64..1024 wheel steer/load/lateral/spin/mu; 65536 no \
             yaw-free safety split, 131072 non-finite torque replaced by 0, 262144 a motor \
             envelope reached)",
        )
        .typed(VarType::Integer),
    );
    v.push(
        Variable::new(
            "safe_mode",
            Output,
            "A measurement fault put the last sample in safe mode (no yaw moment, demand split evenly)",
        )
        .typed(VarType::Boolean),
    );
    v
}

/// Indices (value references) of the vehicle FMU's variables, in the order of
/// [`vehicle_variables`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VehicleLayout {
    /// Number of wheels.
    pub n: usize,
    /// Parameter `road_mu` (only for a scenario with a uniform road).
    pub road_mu: Option<usize>,
    /// Parameter `initial_speed_mps`.
    pub initial_speed: usize,
    /// Parameter `steer_from_input`.
    pub steer_from_input: usize,
    /// Parameter `torques_from_input`.
    pub torques_from_input: usize,
    /// Input `delta1_command_rad`.
    pub steer: usize,
    /// First torque input, `torque_command_nm_1l`.
    pub torques: usize,
    /// First time-series output (the column after `t_s`); outputs follow in column order.
    pub columns: usize,
    /// Number of time-series outputs (the columns less `t_s`).
    pub column_count: usize,
    /// First per-wheel road-μ output, `mu_1l`.
    pub mu: usize,
}

impl VehicleLayout {
    /// The layout for `n` wheels, with a `road_mu` parameter or not.
    pub fn new(n: usize, has_road_mu: bool) -> Self {
        let first = usize::from(has_road_mu);
        let columns = first + 3 + 1 + n;
        let column_count = multiaxle_sim::signals::columns(n).len() - 1;
        Self {
            n,
            road_mu: has_road_mu.then_some(0),
            initial_speed: first,
            steer_from_input: first + 1,
            torques_from_input: first + 2,
            steer: first + 3,
            torques: first + 4,
            columns,
            column_count,
            mu: columns + column_count,
        }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.mu + self.n
    }

    /// Whether there are no variables (never: kept for clippy's `len` rule).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The uniform μ of `road`, if it is uniform.
pub fn uniform_mu(road: &Road) -> Option<f64> {
    match road {
        Road::Uniform { mu } => Some(*mu),
        _ => None,
    }
}

/// The vehicle FMU's variables for `n` wheels on a scenario whose road has uniform friction
/// `mu` (`None`: split μ or patches, and no `road_mu` parameter) and whose initial speed is
/// `initial_speed_mps` \[m/s\].
pub fn vehicle_variables(n: usize, mu: Option<f64>, initial_speed_mps: f64) -> Vec<Variable> {
    use Causality::{Input, Output, Parameter};
    let mut v = Vec::new();
    if let Some(mu) = mu {
        v.push(
            Variable::new(
                "road_mu",
                Parameter,
                "Road friction coefficient (uniform road)",
            )
            .start(mu),
        );
    }
    v.push(
        Variable::new(
            "initial_speed_mps",
            Parameter,
            "Initial forward speed (the scenario's speed program still applies after the start)",
        )
        .start(initial_speed_mps),
    );
    v.push(
        Variable::new(
            "steer_from_input",
            Parameter,
            "true: delta1_command_rad steers; false: the scenario's driver steers",
        )
        .typed(VarType::Boolean),
    );
    v.push(
        Variable::new(
            "torques_from_input",
            Parameter,
            "true: the torque_command_nm_* inputs drive the wheels; false: the built-in E-drive controller does",
        )
        .typed(VarType::Boolean)
        .start(1.0),
    );
    v.push(Variable::new(
        "delta1_command_rad",
        Input,
        "First-axle road-wheel angle command to the steering actuator (used when steer_from_input)",
    ));
    for j in 0..n {
        let label = wheel_label(j);
        v.push(
            Variable::new(
                format!("torque_command_nm_{label}"),
                Input,
                format!("Wheel torque command, + driving forward, wheel {label} (used when torques_from_input; the motor envelope applies)"),
            )
            .unit("N.m"),
        );
    }
    for name in columns(n).into_iter().skip(1) {
        let base = channel_base(&name);
        let what = channel_description(base).unwrap_or("");
        let what = match name.strip_prefix(base).and_then(|s| s.strip_prefix('_')) {
            Some(label) if is_per_wheel(base) => format!("{what}, wheel {label}"),
            _ => what.to_string(),
        };
        v.push(Variable::new(name, Output, what));
    }
    for j in 0..n {
        let label = wheel_label(j);
        v.push(Variable::new(
            format!("mu_{label}"),
            Output,
            format!("Road friction at the contact point, wheel {label}"),
        ));
    }
    v
}

fn is_per_wheel(channel: &str) -> bool {
    CHANNELS
        .iter()
        .any(|(name, read)| *name == channel && matches!(read, Read::Wheel(_)))
}
