//! Scenarios built as typed values (for programs that make scenarios, such as the paper's
//! experiments), with the defaults a scenario file gets for every field it leaves out.

use multiaxle_driver::{HoldRule, OptimalPreviewParams, SteeringParams};
use multiaxle_world::Road;

use crate::scenario::{Maneuver, Scenario, SpeedGains, SpeedSpec, SteeringLaw};

impl Scenario {
    /// A scenario at constant target speed with every optional setting at its file default
    /// (SPEC §7): the pedal-hold speed procedure with its default rule, the default optimal
    /// preview driver, no faults, no description, a row every 10 ms. `file` labels it in
    /// messages; `duration_s` \[s\], `speed_mps` the initial and target speed \[m/s\].
    ///
    /// The values are taken as given, not checked as a file's are: the runner still refuses
    /// a duration or output interval out of range; the maneuver is the caller's to get right.
    /// The test `typed_defaults_match_the_file_reader` keeps the defaults equal to those of
    /// [`Scenario::from_source`].
    pub fn with_defaults(
        file: &str,
        name: &str,
        duration_s: f64,
        speed_mps: f64,
        road: Road,
        maneuver: Maneuver,
    ) -> Self {
        Self {
            file: file.to_string(),
            name: name.to_string(),
            description: String::new(),
            duration_s,
            initial_speed_mps: speed_mps,
            target_speed_mps: speed_mps,
            output_interval_s: 0.01,
            road,
            speed: SpeedSpec::PedalHold(HoldRule::default()),
            speed_gains: SpeedGains::default(),
            // A file without a `[speed]` table gets the table's derived default: off.
            speed_feedforward: false,
            steering_law: SteeringLaw::default(),
            steering: SteeringParams::default(),
            optimal: OptimalPreviewParams::default(),
            wheelbase_overridden: false,
            max_angle_overridden: false,
            maneuver,
            faults: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The typed constructor and the file reader agree on a file that sets only what the
    /// constructor takes.
    #[test]
    fn typed_defaults_match_the_file_reader() {
        let text = "name = \"n\"\nduration_s = 12.0\ninitial_speed_kmh = 36.0\n\
                    [road]\nmu = 0.7\n\
                    [maneuver]\nkind = \"step_steer\"\nangle_deg = 2.5\n\
                    start_time_s = 0.5\nramp_time_s = 0.2\n";
        let read = Scenario::from_source("f", text, Path::new(".")).unwrap();
        let built = Scenario::with_defaults(
            "f",
            "n",
            12.0,
            36.0 / 3.6,
            Road::Uniform { mu: 0.7 },
            Maneuver::StepSteer {
                angle_rad: 2.5f64.to_radians(),
                start_s: 0.5,
                ramp_s: 0.2,
            },
        );
        assert_eq!(built, read);
    }
}
