//! In-wheel motor with hub reducer (issue 3 item 3): torque–speed envelope, first-order
//! torque lag, reducer ratio and efficiency.
//!
//! Envelope at the motor shaft, speed ω_m = i·|ω_wheel|: T_peak up to the base speed, then
//! P_max/ω_m (constant power), zero beyond the maximum speed; the same in regeneration. At the
//! wheel the limit is η·i·T_max when motoring (power flows to the wheel, the reducer loses
//! (1 − η)) and i·T_max/η when regenerating (the wheel must supply the reducer loss too).
//! The delivered wheel torque follows the clamped command with a first-order lag, solved
//! exactly over a step, and is clamped to the envelope again so a speed rise cuts it at once.
//!
//! A motor fault ([`MotorFault`], applied as a [`MotorCondition`]) acts in this torque-shaping
//! stage: a failed motor's envelope is zero, a derated one's is scaled, and a stuck one
//! follows its frozen torque instead of the command (still within the envelope at the
//! current speed: the machine cannot exceed it whatever its inverter does).

use crate::params::MotorParams;

/// Shaft torque limit at shaft speed `motor_speed_radps` \[N·m\] (envelope above).
#[inline]
pub fn shaft_torque_limit_nm(m: &MotorParams, motor_speed_radps: f64) -> f64 {
    let w = motor_speed_radps.abs();
    if w > m.max_speed_radps {
        0.0
    } else if w <= m.base_speed_radps {
        m.peak_torque_nm
    } else {
        let t = m.max_power_w / w;
        if t < m.peak_torque_nm {
            t
        } else {
            m.peak_torque_nm
        }
    }
}

/// Wheel-side torque limits (lower, upper) at wheel speed `omega_radps` \[N·m\]: motoring in
/// the direction of rotation is scaled by η·i, regeneration by i/η. At standstill both
/// directions count as motoring.
#[inline]
pub fn wheel_torque_limits_nm(m: &MotorParams, omega_radps: f64) -> (f64, f64) {
    if m.failed {
        return (0.0, 0.0);
    }
    let t = shaft_torque_limit_nm(m, m.reducer_ratio * omega_radps);
    let motoring = m.reducer_efficiency * m.reducer_ratio * t;
    let regen = m.reducer_ratio * t / m.reducer_efficiency;
    if omega_radps > 0.0 {
        (-regen, motoring)
    } else if omega_radps < 0.0 {
        (-motoring, regen)
    } else {
        (-motoring, motoring)
    }
}

/// A motor fault the plant can be told to act on (for example a scenario's fault event).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MotorFault {
    /// Zero torque, whatever is commanded.
    Failed,
    /// The delivered torque freezes at its value when the fault is applied, whatever is
    /// commanded.
    Stuck,
    /// The torque envelope scaled by `fraction` ∈ \[0, 1\].
    Derated {
        /// Remaining fraction of the envelope \[–\].
        fraction: f64,
    },
}

/// The condition a motor is in, as the plant applies it: healthy or one fault with its data.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum MotorCondition {
    /// The full envelope, following the command.
    #[default]
    Healthy,
    /// Zero torque.
    Failed,
    /// Follows this frozen wheel torque \[N·m\] instead of the command.
    Stuck {
        /// The frozen wheel torque \[N·m\].
        torque_nm: f64,
    },
    /// The envelope scaled by this fraction \[–\].
    Derated {
        /// Remaining fraction of the envelope \[–\].
        fraction: f64,
    },
}

impl MotorCondition {
    /// Wheel-side torque limits (lower, upper) \[N·m\] under this condition, from the healthy
    /// motor's `limits` at the same speed.
    #[inline]
    pub fn limits(self, limits: (f64, f64)) -> (f64, f64) {
        match self {
            MotorCondition::Healthy | MotorCondition::Stuck { .. } => limits,
            MotorCondition::Failed => (0.0, 0.0),
            MotorCondition::Derated { fraction } => (limits.0 * fraction, limits.1 * fraction),
        }
    }

    /// The torque the motor follows \[N·m\]: the command `cmd_nm`, or the frozen torque of a
    /// stuck motor.
    #[inline]
    pub fn command(self, cmd_nm: f64) -> f64 {
        match self {
            MotorCondition::Stuck { torque_nm } => torque_nm,
            _ => cmd_nm,
        }
    }
}

/// Clamps `x` into \[lo, hi\] letting NaN through (so a bad command is caught by the state
/// check instead of being hidden, and never panics like `f64::clamp` with NaN bounds).
#[inline]
pub fn clamp_nan(x: f64, lo: f64, hi: f64) -> f64 {
    if x > hi {
        hi
    } else if x < lo {
        lo
    } else {
        x
    }
}

/// Shaft (electrical-side mechanical) power and reducer loss for a delivered wheel torque
/// `t_wheel_nm` at wheel speed `omega_radps` \[W, W\]. Wheel power P_w = T·ω; motoring
/// P_shaft = P_w/η, regenerating P_shaft = η·P_w; loss = P_shaft − P_w ≥ 0 in both cases.
#[inline]
pub fn shaft_power_and_loss_w(m: &MotorParams, t_wheel_nm: f64, omega_radps: f64) -> (f64, f64) {
    let pw = t_wheel_nm * omega_radps;
    let ps = if pw >= 0.0 {
        pw / m.reducer_efficiency
    } else {
        pw * m.reducer_efficiency
    };
    (ps, ps - pw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor() -> MotorParams {
        MotorParams {
            peak_torque_nm: 1000.0,
            base_speed_radps: 100.0,
            max_power_w: 100e3,
            max_speed_radps: 600.0,
            reducer_ratio: 10.0,
            reducer_efficiency: 0.95,
            time_constant_s: 0.01,
            rotor_inertia_kg_m2: 0.25,
            failed: false,
        }
    }

    #[test]
    fn envelope() {
        let m = motor();
        assert_eq!(shaft_torque_limit_nm(&m, 50.0), 1000.0);
        assert!((shaft_torque_limit_nm(&m, 200.0) - 500.0).abs() < 1e-9);
        assert_eq!(shaft_torque_limit_nm(&m, 601.0), 0.0);
        let (lo, hi) = wheel_torque_limits_nm(&m, 5.0);
        assert!((hi - 9500.0).abs() < 1e-9);
        assert!((lo + 10000.0 / 0.95).abs() < 1e-9);
        let mut f = m;
        f.failed = true;
        assert_eq!(wheel_torque_limits_nm(&f, 5.0), (0.0, 0.0));
        let (ps, loss) = shaft_power_and_loss_w(&m, 100.0, 10.0);
        assert!((ps - 1000.0 / 0.95).abs() < 1e-9 && loss > 0.0);
        let (ps, loss) = shaft_power_and_loss_w(&m, -100.0, 10.0);
        assert!((ps + 950.0).abs() < 1e-9 && (loss - 50.0).abs() < 1e-9);
        assert!(clamp_nan(f64::NAN, -1.0, 1.0).is_nan());
    }

    #[test]
    fn fault_conditions_shape_limits_and_command() {
        let healthy = wheel_torque_limits_nm(&motor(), 5.0);
        assert_eq!(MotorCondition::Healthy.limits(healthy), healthy);
        assert_eq!(MotorCondition::Failed.limits(healthy), (0.0, 0.0));
        let (lo, hi) = MotorCondition::Derated { fraction: 0.25 }.limits(healthy);
        assert!((hi - 0.25 * 9500.0).abs() < 1e-9 && (lo + 0.25 * 10000.0 / 0.95).abs() < 1e-9);
        let stuck = MotorCondition::Stuck { torque_nm: 321.0 };
        assert_eq!(stuck.limits(healthy), healthy);
        assert_eq!(stuck.command(-5000.0), 321.0);
        assert_eq!(MotorCondition::Healthy.command(-5000.0), -5000.0);
    }
}
