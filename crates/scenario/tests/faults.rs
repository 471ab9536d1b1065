//! `[[faults]]` in scenario files: read into timed events, and every wrong field named.

use std::path::Path;

use multiaxle_scenario::{FaultEvent, FaultKind, Scenario};

const HEAD: &str = "name = \"f\"\nduration_s = 10.0\ninitial_speed_kmh = 80.0\n\
    [road]\nmu = 0.4\n[maneuver]\nkind = \"double_lane_change\"\n";

fn read(faults: &str) -> Result<Scenario, multiaxle_scenario::FileError> {
    Scenario::from_source("f.toml", &format!("{HEAD}{faults}"), Path::new("."))
}

#[test]
fn faults_are_read_in_file_order() {
    let s = read(
        "[[faults]]\nwheel = \"3l\"\nat_s = 4.0\nkind = \"zero_torque\"\n\
         [[faults]]\nwheel = \"8R\"\nat_s = 0.0\nkind = \"derated\"\nfraction = 0.25\ndetected = false\n\
         [[faults]]\nwheel = \"1r\"\nat_s = 9.5\nkind = \"stuck\"\n",
    )
    .unwrap();
    assert_eq!(
        s.faults,
        vec![
            FaultEvent {
                wheel: 4,
                at_s: 4.0,
                kind: FaultKind::ZeroTorque,
                detected: true
            },
            FaultEvent {
                wheel: 15,
                at_s: 0.0,
                kind: FaultKind::Derated { fraction: 0.25 },
                detected: false
            },
            FaultEvent {
                wheel: 1,
                at_s: 9.5,
                kind: FaultKind::Stuck,
                detected: true
            },
        ]
    );
    assert!(read("").unwrap().faults.is_empty());
}

#[test]
fn a_wrong_fault_field_is_named_with_its_line() {
    let cases = [
        (
            "wheel = \"3x\"\nat_s = 1.0\nkind = \"stuck\"\n",
            "faults[0].wheel",
            "l or r",
        ),
        (
            "wheel = \"0l\"\nat_s = 1.0\nkind = \"stuck\"\n",
            "faults[0].wheel",
            "axle number",
        ),
        (
            "wheel = \"2l\"\nat_s = 10.0\nkind = \"stuck\"\n",
            "faults[0].at_s",
            "duration_s",
        ),
        (
            "wheel = \"3é\"\nat_s = 1.0\nkind = \"stuck\"\n",
            "faults[0].wheel",
            "l or r",
        ),
        (
            "wheel = \"2l\"\nat_s = nan\nkind = \"stuck\"\n",
            "faults[0].at_s",
            "[0, duration_s",
        ),
        (
            "wheel = \"2l\"\nat_s = 1.0\nkind = \"derated\"\n",
            "faults[0].fraction",
            "needs",
        ),
        (
            "wheel = \"2l\"\nat_s = 1.0\nkind = \"derated\"\nfraction = 1.0\n",
            "faults[0].fraction",
            "[0, 1)",
        ),
        (
            "wheel = \"2l\"\nat_s = 1.0\nkind = \"stuck\"\nfraction = 0.5\n",
            "faults[0].fraction",
            "only",
        ),
        (
            "wheel = \"2l\"\nat_s = 1.0\nkind = \"melted\"\n",
            "faults[0].kind",
            "zero_torque",
        ),
        (
            "wheel = \"2l\"\nat_s = 1.0\nkind = \"stuck\"\nwhen = 3\n",
            "faults[0]",
            "when",
        ),
    ];
    for (body, field, words) in cases {
        let e = read(&format!("[[faults]]\n{body}")).unwrap_err();
        let text = e.to_string();
        assert!(e.field.starts_with(field), "{field}: {text}");
        assert!(text.contains(words), "{field}: `{words}` not in {text}");
        assert!(text.contains("f.toml"), "{text}");
    }
    let twice = "[[faults]]\nwheel = \"2l\"\nat_s = 1.0\nkind = \"stuck\"\n\
                 [[faults]]\nwheel = \"2L\"\nat_s = 2.0\nkind = \"zero_torque\"\n";
    let e = read(twice).unwrap_err();
    assert_eq!(e.field, "faults[1].wheel", "{e}");
    assert!(e.position.is_some(), "{e}");
}
