//! Motor faults as timed scenario events: from its time on, a wheel's motor gives no torque,
//! stays stuck at the torque it had, or is derated to a fraction of its envelope. The plant
//! acts on every fault; the controller is told of it from the same time on unless the event
//! says `detected = false` (fault *detection* is out of scope: the controller is either told
//! or not).
//!
//! ```toml
//! [[faults]]
//! wheel = "3l"          # axle number from the front, then l or r
//! at_s = 4.0            # scenario time [s]
//! kind = "zero_torque"  # zero_torque | stuck | derated
//! fraction = 0.5        # derated only: the share of the torque envelope left, in [0, 1)
//! detected = true       # optional, default true: the controller knows from at_s on
//! ```

use serde::Deserialize;

use multiaxle_vehicle::FileError;

/// Most fault events a scenario may list.
pub const MAX_FAULTS: usize = 64;

/// What fails.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// The motor gives no torque (the wheel rolls free).
    ZeroTorque,
    /// The motor holds the torque it had at the fault time, whatever is commanded.
    Stuck,
    /// The motor's torque envelope is scaled by `fraction` in [0, 1).
    Derated {
        /// Share of the envelope left \[–\].
        fraction: f64,
    },
}

/// One timed motor fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultEvent {
    /// Wheel index: 0 = 1L, 1 = 1R, 2 = 2L, …
    pub wheel: usize,
    /// Scenario time of the fault \[s\].
    pub at_s: f64,
    /// What fails.
    pub kind: FaultKind,
    /// Whether the controller is told of the fault from `at_s` on.
    pub detected: bool,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "snake_case")]
pub(crate) enum FaultKindFile {
    ZeroTorque,
    Stuck,
    Derated,
}

/// One `[[faults]]` entry as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct FaultFile {
    wheel: String,
    at_s: f64,
    kind: FaultKindFile,
    fraction: Option<f64>,
    #[serde(default = "yes")]
    detected: bool,
}

fn yes() -> bool {
    true
}

/// Wheel index of a label `"3l"` / `"3R"` (axle from 1, then side), or why not.
pub fn parse_wheel_label(label: &str) -> Result<usize, String> {
    let l = label.trim().to_ascii_lowercase();
    let mut chars = l.chars();
    let side = match chars.next_back() {
        Some('l') => 0,
        Some('r') => 1,
        _ => {
            return Err(format!(
                "`{label}`: a wheel is its axle number and l or r, e.g. \"3l\""
            ))
        }
    };
    let axle = chars.as_str();
    let plain = !axle.starts_with('0') && axle.bytes().all(|b| b.is_ascii_digit());
    match axle.parse::<usize>() {
        Ok(a) if plain && (1..=multiaxle_core::MAX_WHEELS / 2).contains(&a) => {
            Ok(2 * (a - 1) + side)
        }
        _ => Err(format!(
            "`{label}`: the axle number must be 1 to {} (from the front)",
            multiaxle_core::MAX_WHEELS / 2
        )),
    }
}

/// Checks the `[[faults]]` entries of a scenario of `duration_s` \[s\]; `err(field, message)`
/// makes a file error.
pub(crate) fn check(
    faults: &[FaultFile],
    duration_s: f64,
    err: &impl Fn(&str, String) -> FileError,
) -> Result<Vec<FaultEvent>, FileError> {
    if faults.len() > MAX_FAULTS {
        return Err(err(
            "faults",
            format!("{} fault events; at most {MAX_FAULTS}", faults.len()),
        ));
    }
    let mut out: Vec<FaultEvent> = Vec::with_capacity(faults.len());
    for (i, f) in faults.iter().enumerate() {
        let field = |name: &str| format!("faults[{i}].{name}");
        let wheel = parse_wheel_label(&f.wheel).map_err(|m| err(&field("wheel"), m))?;
        if !(f.at_s.is_finite() && (0.0..duration_s).contains(&f.at_s)) {
            return Err(err(
                &field("at_s"),
                format!(
                    "must lie in [0, duration_s = {duration_s}) s, got {}",
                    f.at_s
                ),
            ));
        }
        let kind = match (f.kind, f.fraction) {
            (FaultKindFile::ZeroTorque, None) => FaultKind::ZeroTorque,
            (FaultKindFile::Stuck, None) => FaultKind::Stuck,
            (FaultKindFile::Derated, Some(x)) if x.is_finite() && (0.0..1.0).contains(&x) => {
                FaultKind::Derated { fraction: x }
            }
            (FaultKindFile::Derated, Some(x)) => {
                return Err(err(
                    &field("fraction"),
                    format!("the share of the envelope left must lie in [0, 1), got {x}"),
                ))
            }
            (FaultKindFile::Derated, None) => {
                return Err(err(
                    &field("fraction"),
                    "a derated motor needs `fraction`, the share of its envelope left".into(),
                ))
            }
            (_, Some(_)) => {
                return Err(err(
                    &field("fraction"),
                    "only kind = \"derated\" takes a fraction".into(),
                ))
            }
        };
        if let Some(prev) = out.iter().find(|e| e.wheel == wheel) {
            return Err(err(
                &field("wheel"),
                format!(
                    "wheel `{}` already fails at {} s: one fault per wheel",
                    f.wheel, prev.at_s
                ),
            ));
        }
        out.push(FaultEvent {
            wheel,
            at_s: f.at_s,
            kind,
            detected: f.detected,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_labels_count_axles_from_the_front_then_left_right() {
        assert_eq!(parse_wheel_label("1l"), Ok(0));
        assert_eq!(parse_wheel_label("1R"), Ok(1));
        assert_eq!(parse_wheel_label("8r"), Ok(15));
        for bad in [
            "", "l", "0l", "3x", "33", "-1l", "99l", "+3l", "03l", "3é", "é", "３l",
        ] {
            assert!(parse_wheel_label(bad).is_err(), "{bad}");
        }
    }
}
