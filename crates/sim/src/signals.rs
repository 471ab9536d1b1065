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

/// Defines [`CHANNELS`] and the writer of a whole row ([`Signals::write_row`]) from one list,
/// so that the two cannot drift apart: the table holds a reader per channel for code that
/// looks channels up, the writer reads the same fields in the same order without a call
/// through a pointer per value (a row of the 8-axle vehicle is 165 values, one every output
/// period; the calls through the table cost the run as much again as the values).
macro_rules! channels {
    ($($name:literal : $kind:ident |$v:ident| $read:expr,)*) => {
        /// The time-series channels, in column order: (name with unit, reader).
        pub const CHANNELS: &[(&str, Read)] = &[$(($name, Read::$kind(|$v| $read))),*];

        /// Appends the values of `s`, in the order of [`CHANNELS`].
        fn write_channels(s: &Signals, row: &mut Vec<f64>) {
            $(channels!(@push $kind s row |$v| $read);)*
        }
    };
    (@push Body $s:ident $row:ident |$v:ident| $read:expr) => {{
        let $v = $s;
        $row.push($read);
    }};
    (@push Wheel $s:ident $row:ident |$v:ident| $read:expr) => {
        $row.extend($s.wheels.iter().map(|$v| $read))
    };
}

channels! {
    "t_s": Body |s| s.t_s,
    "x_m": Body |s| s.body.cg_position_m[0],
    "y_m": Body |s| s.body.cg_position_m[1],
    "psi_rad": Body |s| s.body.yaw_rad,
    "u_mps": Body |s| s.body.u_mps,
    "v_mps": Body |s| s.body.v_mps,
    "yaw_rate_radps": Body |s| s.body.r_radps,
    "beta_rad": Body |s| s.body.beta_rad,
    "ay_mps2": Body |s| s.body.ay_mps2,
    "delta1_rad": Body |s| s.delta1_command_rad,
    "delta1_delivered_rad": Body |s| s.delta1_delivered_rad,
    "yaw_rate_ref_radps": Body |s| s.control.yaw_rate_ref_radps,
    "beta_ref_rad": Body |s| s.control.beta_ref_rad,
    "mz_nm": Body |s| s.control.mz_nm,
    "mz_ff_nm": Body |s| s.control.mz_ff_nm,
    "mz_fb_nm": Body |s| s.control.mz_fb_nm,
    "weight_a": Body |s| s.control.weight_a,
    "lateral_error_m": Body |s| s.lateral_error_m,
    "drive_force_demand_n": Body |s| s.drive_force_demand_n,
    "fz_n": Wheel |w| w.fz_n,
    "fx_n": Wheel |w| w.fx_n,
    "fy_n": Wheel |w| w.fy_n,
    "torque_nm": Wheel |w| w.torque_nm,
    "omega_radps": Wheel |w| w.omega_radps,
    "kappa": Wheel |w| w.kappa,
    "alpha_rad": Wheel |w| w.alpha_rad,
    "steer_rad": Wheel |w| w.steer_rad,
    "roll_rad": Body |s| s.body.roll_rad,
    "pitch_rad": Body |s| s.body.pitch_rad,
    "camber_rad": Wheel |w| w.gamma_rad,
}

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
        row.reserve(CHANNELS.len() + CHANNELS.len() * self.wheels.len());
        write_channels(self, row);
    }

    /// This instant's values as (column name, value) pairs, in the order of [`columns`].
    pub fn named(&self) -> Vec<(String, f64)> {
        let mut row = Vec::new();
        self.write_row(&mut row);
        columns(self.wheels.len()).into_iter().zip(row).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row written directly holds, value for value, what the table's readers read, on
    /// an instant whose every field differs (so that a reader of the wrong field shows).
    #[test]
    fn the_row_is_what_the_table_reads() {
        let mut next = 0.0;
        let mut distinct = || {
            next += 1.25;
            next
        };
        let body = BodyOutput {
            cg_position_m: [distinct(), distinct(), distinct()],
            yaw_rad: distinct(),
            u_mps: distinct(),
            v_mps: distinct(),
            r_radps: distinct(),
            beta_rad: distinct(),
            ay_mps2: distinct(),
            roll_rad: distinct(),
            pitch_rad: distinct(),
            ..BodyOutput::default()
        };
        let wheels: Vec<WheelOutput> = (0..6)
            .map(|_| WheelOutput {
                fz_n: distinct(),
                fx_n: distinct(),
                fy_n: distinct(),
                torque_nm: distinct(),
                omega_radps: distinct(),
                kappa: distinct(),
                alpha_rad: distinct(),
                steer_rad: distinct(),
                gamma_rad: distinct(),
                ..WheelOutput::default()
            })
            .collect();
        let s = Signals {
            t_s: distinct(),
            body: &body,
            wheels: &wheels,
            delta1_command_rad: distinct(),
            delta1_delivered_rad: distinct(),
            control: ControlSignals {
                beta_ref_rad: distinct(),
                yaw_rate_ref_radps: distinct(),
                mz_nm: distinct(),
                mz_ff_nm: distinct(),
                mz_fb_nm: distinct(),
                weight_a: distinct(),
            },
            lateral_error_m: distinct(),
            drive_force_demand_n: distinct(),
        };
        let mut by_table = Vec::new();
        for (_, read) in CHANNELS {
            match read {
                Read::Body(f) => by_table.push(f(&s)),
                Read::Wheel(f) => by_table.extend(wheels.iter().map(f)),
            }
        }
        let mut row = vec![-1.0];
        s.write_row(&mut row);
        assert_eq!(row[0], -1.0, "appended, not overwritten");
        assert_eq!(row[1..], by_table[..]);
        assert_eq!(row.len() - 1, columns(wheels.len()).len());
        // Every field the channels read is one of the distinct values, and no two
        // channels read the same field.
        let mut sorted = by_table.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), by_table.len());
    }
}
