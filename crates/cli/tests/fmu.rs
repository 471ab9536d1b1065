//! `multiaxle fmu export`: finds the FMU library cargo built beside the binary, writes the
//! FMU, and says clearly what is wrong when the library is missing or an option does not fit.

mod common;

use common::{bin, multiaxle, ok, temp_dir};

#[test]
fn export_finds_the_library_beside_the_binary_and_writes_an_fmu() {
    let dir = temp_dir("fmu", "export");
    let out = dir.join("car-controller.fmu");
    let o = multiaxle(&[
        "fmu",
        "export",
        "--what",
        "controller",
        "--vehicle",
        "car-2axle",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = ok(&o);
    assert!(
        stdout.contains("controller FMU") && stdout.contains("variables"),
        "{stdout}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_library_or_a_misplaced_scenario_is_a_clear_error() {
    let dir = temp_dir("fmu", "errors");
    let out = dir.join("v.fmu");
    let o = bin()
        .args([
            "fmu",
            "export",
            "--what",
            "vehicle",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("MULTIAXLE_FMU_LIB", dir.join("missing.so"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot read the FMU library") && err.contains("missing.so"),
        "{err}"
    );
    let o = multiaxle(&[
        "fmu",
        "export",
        "--what",
        "controller",
        "--scenario",
        "x.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("no scenario"), "{err}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
