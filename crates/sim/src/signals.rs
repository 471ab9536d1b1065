//! The signals of one instant of a closed-loop run, and the one place where the name of each
//! time-series column is defined.
//!
//! A column is a *channel*: a name with its SI unit in it (`yaw_rate_radps`) and a function
//! that reads the value from a [`Signals`] view. Body channels give one column; wheel channels
//! give one column per wheel, suffixed `_1l`, `_1r`, `_2l`, … (axle from the front, then
//! side). The order of [`CHANNELS`] is the column order of `timeseries.csv`; new channels are
//! appended, so that a script that reads columns by position keeps working.

use multiaxle_plant::{BodyOutput, WheelOutput};

/// The controller's outputs of its last sample, held between samples (zero-order hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlSignals {
    /// Reference sideslip β_d \[rad\] (the paper's reference model, eq. (16)).
    pub beta_ref_rad: f64,
    /// Reference yaw rate r_d \[rad/s\].
    pub yaw_rate_ref_radps: f64,
    /// Direct yaw moment applied M_z \[N·m\] (0 for the M-drive).
    pub mz_nm: f64,
    /// Feed-forward part of M_z \[N·m\] (0 for the M-drive).
    pub mz_ff_nm: f64,
    /// Feedback part of M_z \[N·m\] (0 for the M-drive).
    pub mz_fb_nm: f64,
    /// Fuzzy weight a of the blended feed-forward \[–\].
    pub weight_a: f64,
}

/// Everything recorded about one instant of a run, borrowed from the simulation's state.
#[derive(Clone, Copy, Debug)]
pub struct Signals<'a> {
    /// Scenario time \[s\].
    pub t_s: f64,
    /// The vehicle body.
    pub body: &'a BodyOutput,
    /// The wheels, 1L, 1R, 2L, …
    pub wheels: &'a [WheelOutput],
    /// First-axle road-wheel angle commanded to the steering actuator δ₁ \[rad\].
    pub delta1_command_rad: f64,
    /// First-axle road-wheel angle the actuator has delivered \[rad\].
    pub delta1_delivered_rad: f64,
    /// The controller's held outputs.
    pub control: ControlSignals,
    /// Signed lateral distance from the reference path \[m\], positive left (0 without a path).
    pub lateral_error_m: f64,
    /// The driver's total drive-force demand \[N\].
    pub drive_force_demand_n: f64,
}

/// How a channel reads its value.
#[derive(Clone, Copy)]
pub enum Read {
    /// One value per instant.
    Body(fn(&Signals) -> f64),
    /// One value per wheel.
    Wheel(fn(&WheelOutput) -> f64),
}

/// The time-series channels, in column order: (name with unit, reader).
pub const CHANNELS: &[(&str, Read)] = &[
    ("t_s", Read::Body(|s| s.t_s)),
    ("x_m", Read::Body(|s| s.body.cg_position_m[0])),
    ("y_m", Read::Body(|s| s.body.cg_position_m[1])),
    ("psi_rad", Read::Body(|s| s.body.yaw_rad)),
    ("u_mps", Read::Body(|s| s.body.u_mps)),
    ("v_mps", Read::Body(|s| s.body.v_mps)),
    ("yaw_rate_radps", Read::Body(|s| s.body.r_radps)),
    ("beta_rad", Read::Body(|s| s.body.beta_rad)),
    ("ay_mps2", Read::Body(|s| s.body.ay_mps2)),
    ("delta1_rad", Read::Body(|s| s.delta1_command_rad)),
    (
        "delta1_delivered_rad",
        Read::Body(|s| s.delta1_delivered_rad),
    ),
    (
        "yaw_rate_ref_radps",
        Read::Body(|s| s.control.yaw_rate_ref_radps),
    ),
    ("beta_ref_rad", Read::Body(|s| s.control.beta_ref_rad)),
    ("mz_nm", Read::Body(|s| s.control.mz_nm)),
    ("mz_ff_nm", Read::Body(|s| s.control.mz_ff_nm)),
    ("mz_fb_nm", Read::Body(|s| s.control.mz_fb_nm)),
    ("weight_a", Read::Body(|s| s.control.weight_a)),
    ("lateral_error_m", Read::Body(|s| s.lateral_error_m)),
    (
        "drive_force_demand_n",
        Read::Body(|s| s.drive_force_demand_n),
    ),
    ("fz_n", Read::Wheel(|w| w.fz_n)),
    ("fx_n", Read::Wheel(|w| w.fx_n)),
    ("fy_n", Read::Wheel(|w| w.fy_n)),
    ("torque_nm", Read::Wheel(|w| w.torque_nm)),
    ("omega_radps", Read::Wheel(|w| w.omega_radps)),
    ("kappa", Read::Wheel(|w| w.kappa)),
    ("alpha_rad", Read::Wheel(|w| w.alpha_rad)),
    ("steer_rad", Read::Wheel(|w| w.steer_rad)),
    ("roll_rad", Read::Body(|s| s.body.roll_rad)),
    ("pitch_rad", Read::Body(|s| s.body.pitch_rad)),
    ("camber_rad", Read::Wheel(|w| w.gamma_rad)),
];

/// Wheel suffix: `1l`, `1r`, `2l`, … for wheel index `i` (axle from the front, then side).
pub fn wheel_label(i: usize) -> String {
    format!("{}{}", i / 2 + 1, if i % 2 == 0 { "l" } else { "r" })
}

/// Column names of the time series for `wheels` wheels.
pub fn columns(wheels: usize) -> Vec<String> {
    let mut names = Vec::new();
    for (name, read) in CHANNELS {
        match read {
            Read::Body(_) => names.push(name.to_string()),
            Read::Wheel(_) => {
                names.extend((0..wheels).map(|i| format!("{name}_{}", wheel_label(i))))
            }
        }
    }
    names
}

impl Signals<'_> {
    /// Appends this instant's values to `row`, in the order of [`columns`].
    pub fn write_row(&self, row: &mut Vec<f64>) {
        for (_, read) in CHANNELS {
            match read {
                Read::Body(f) => row.push(f(self)),
                Read::Wheel(f) => row.extend(self.wheels.iter().map(f)),
            }
        }
    }

    /// This instant's values as (column name, value) pairs, in the order of [`columns`].
    pub fn named(&self) -> Vec<(String, f64)> {
        let mut row = Vec::new();
        self.write_row(&mut row);
        columns(self.wheels.len()).into_iter().zip(row).collect()
    }
}
