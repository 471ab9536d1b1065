//! `export`: the archive, its modelDescription's variable tables per vehicle, the files a
//! vehicle and a scenario reference carried in resources/, and clear errors.

mod common;

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use common::*;
use multiaxle_fmu::resources::{write_resources, Resources};
use multiaxle_fmu::variables::{channel_description, Causality, CONTROLLER_SCALAR_OUTPUTS};
use multiaxle_fmu::{export, ExportRequest, FmuKind};
use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{run, ControllerKind, RunOptions};
use multiaxle_sim::signals::CHANNELS;
use multiaxle_vehicle::Vehicle;

/// The shared library cargo built from this crate, beside the test executable.
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let lib = deps.join(multiaxle_fmu::export::library_file_name());
    assert!(lib.is_file(), "{} not built", lib.display());
    lib
}

fn request<'a>(kind: FmuKind, vehicle: &'a str, lib: &'a Path, out: &'a Path) -> ExportRequest<'a> {
    ExportRequest {
        kind,
        vehicle,
        scenario: None,
        library: lib,
        out,
    }
}

#[test]
fn the_same_inputs_give_the_same_fmu_byte_for_byte() {
    let dir = temp_dir("export");
    let lib = library();
    for kind in [FmuKind::Controller, FmuKind::Vehicle] {
        let (a, b) = (dir.join("a.fmu"), dir.join("b.fmu"));
        let ea = export(&request(kind, "paper-8x8", &lib, &a)).unwrap();
        let eb = export(&request(kind, "paper-8x8", &lib, &b)).unwrap();
        let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(ba, bb, "{kind:?}");
        assert_eq!(ea.guid, eb.guid);
        assert_eq!(&ba[..4], b"PK\x03\x04");
        let id = kind.model_identifier();
        assert_eq!(ea.entries[0], "modelDescription.xml");
        assert_eq!(ea.entries[1], format!("binaries/linux64/{id}.so"));
        assert!(ea.entries.contains(&"resources/vehicle.toml".to_string()));
        assert_eq!(
            ea.entries.contains(&"resources/scenario.toml".to_string()),
            kind == FmuKind::Vehicle
        );
    }
    // Only the staged folders' leftovers would show here.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn clear_errors_for_a_missing_library_a_bad_name_and_a_scenario_without_a_vehicle_fmu() {
    let dir = temp_dir("export-err");
    let lib = library();
    let out = dir.join("c.fmu");
    let missing = dir.join("nothing.so");
    let e = export(&request(FmuKind::Controller, "paper-8x8", &missing, &out)).unwrap_err();
    assert!(
        e.contains("cannot read the FMU library") && e.contains("--lib"),
        "{e}"
    );
    let not_a_lib = dir.join("fake.so");
    std::fs::write(&not_a_lib, b"\x7fELF not really").unwrap();
    let e = export(&request(FmuKind::Controller, "paper-8x8", &not_a_lib, &out)).unwrap_err();
    assert!(e.contains("no fmi2DoStep"), "{e}");
    let e = export(&request(
        FmuKind::Controller,
        "paper-8x8",
        &lib,
        &dir.join("c.zip"),
    ))
    .unwrap_err();
    assert!(e.contains(".fmu"), "{e}");
    let sc = scenarios().join("step-steer-40kmh-mu08.toml");
    let mut r = request(FmuKind::Controller, "paper-8x8", &lib, &out);
    r.scenario = Some(&sc);
    let e = export(&r).unwrap_err();
    assert!(e.contains("controller FMU has no scenario"), "{e}");
    let e = export(&request(FmuKind::Vehicle, "no-such-vehicle", &lib, &out)).unwrap_err();
    assert!(e.contains("no built-in vehicle"), "{e}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn variables_follow_the_wheel_count_and_connect_by_name() {
    for (vehicle, n) in [("paper-8x8", 16), ("car-2axle", 4)] {
        let load = |kind| {
            let dir = temp_dir("vars").join("resources");
            write_resources(kind, vehicle, None, &dir).unwrap();
            let r = Resources::load(&dir).unwrap();
            let _ = std::fs::remove_dir_all(dir.parent().unwrap());
            r
        };
        let (ctl, veh) = (load(FmuKind::Controller), load(FmuKind::Vehicle));
        for r in [&ctl, &veh] {
            let names: HashSet<_> = r.variables.iter().map(|v| &v.name).collect();
            assert_eq!(names.len(), r.variables.len(), "names are unique");
        }
        let count = |r: &Resources, c| r.variables.iter().filter(|v| v.causality == c).count();
        assert_eq!(count(&ctl, Causality::Input), 5 + 5 * n);
        assert_eq!(
            count(&ctl, Causality::Output),
            n + CONTROLLER_SCALAR_OUTPUTS.len() + 2
        );
        assert_eq!(count(&veh, Causality::Input), 1 + n);
        // Every controller input is a vehicle output of the same name and unit; every
        // vehicle torque input a controller output.
        let find = |r: &Resources, name: &str| r.variables.iter().find(|v| v.name == name).cloned();
        for v in ctl
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            let out =
                find(&veh, &v.name).unwrap_or_else(|| panic!("{} is no vehicle output", v.name));
            assert_eq!(
                (out.causality, out.unit),
                (Causality::Output, v.unit),
                "{}",
                v.name
            );
        }
        for v in veh
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .skip(1)
        {
            let out =
                find(&ctl, &v.name).unwrap_or_else(|| panic!("{} is no controller output", v.name));
            assert_eq!(
                (out.causality, out.unit),
                (Causality::Output, v.unit),
                "{}",
                v.name
            );
        }
        let xml = &veh.model_description;
        assert!(
            xml.contains(&format!("name=\"fz_n_{}{}\"", n / 2, "r")),
            "last wheel"
        );
        assert!(xml.contains("<Unit name=\"N.m\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/></Unit>"));
    }
    for (name, _) in CHANNELS {
        assert!(
            channel_description(name).is_some(),
            "channel {name} has no description"
        );
    }
}

/// The car with its rear tire set read from a tire file in a subfolder.
fn car_with_a_tire_file(dir: &Path) -> PathBuf {
    let car = Vehicle::builtin("car-2axle").unwrap();
    assert_eq!(car.name(), "car-2axle");
    let source = multiaxle_vehicle::BUILTINS
        .iter()
        .find(|b| b.name == "car-2axle")
        .unwrap()
        .source;
    let edited = source.replace(
        "[tires.car_rear]\nbuiltin = \"car-ua\"\ncalpha = 8.0e4",
        "[tires.car_rear]\nfile = \"sub/rear tire.toml\"",
    );
    assert_ne!(edited, source);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let tire = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tires/car-ua.toml"),
    )
    .unwrap();
    std::fs::write(dir.join("sub/rear tire.toml"), tire).unwrap();
    let path = dir.join("car.toml");
    std::fs::write(&path, edited).unwrap();
    path
}

#[test]
fn referenced_files_travel_in_resources_and_the_fmu_runs_them_as_the_native_loop() {
    let dir = temp_dir("refs");
    let car = car_with_a_tire_file(&dir);
    let scenario = scenarios().join("open-loop-example.toml");
    let res_dir = dir.join("resources");
    write_resources(
        FmuKind::Vehicle,
        car.to_str().unwrap(),
        Some(&scenario),
        &res_dir,
    )
    .unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&res_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(
        names.iter().any(|n| n.ends_with("-rear_tire.toml")),
        "{names:?}"
    );
    assert!(
        names.iter().any(|n| n.ends_with("-open-loop-example.csv")),
        "{names:?}"
    );
    // The FMU's own loop (built-in driver and E-drive) against the native run of the
    // original files.
    let stop = 3.0;
    let f = Fmu::new(FmuKind::Vehicle, car.to_str().unwrap(), Some(&scenario));
    assert_eq!(f.setup(0.0, Some(stop)), OK);
    assert_eq!(f.set_bool("torques_from_input", false), OK);
    assert_eq!(f.enter_init(), OK);
    assert_eq!(f.exit_init(), OK);
    let v = Vehicle::from_file(&car).unwrap();
    let mut sc = Scenario::from_file(&scenario).unwrap();
    sc.duration_s = stop;
    let native = run(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let r = native.timeseries.column("yaw_rate_radps").unwrap();
    for (k, want) in r.iter().enumerate().skip(1) {
        assert_eq!(f.do_step((k - 1) as f64 * 0.01, 0.01), OK);
        assert_eq!(
            f.real("yaw_rate_radps").to_bits(),
            want.to_bits(),
            "row {k}"
        );
    }
    assert!(r.iter().any(|x| x.abs() > 0.05), "the table steers");
    let _ = std::fs::remove_dir_all(&dir);
}
