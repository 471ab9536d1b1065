//! `vehicle check` through the binary: a vehicle neutral to rounding is called neutral (no
//! characteristic speed of millions of km/h), and a fastest mode near the step limit is
//! warned about.

use std::path::PathBuf;

mod common;

use common::{multiaxle, ok};
use multiaxle_vehicle::{Vehicle, BUILTINS};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("vehicle-check", name)
}

const CAR: &str = BUILTINS[1].source;

/// The car with the front tires' `calpha` set to `c` \[N/rad\].
fn car_with_front_calpha(c: f64) -> String {
    CAR.replacen("calpha = 6.0e4", &format!("calpha = {c:?}"), 1)
}

fn stability_factor(source: &str) -> f64 {
    Vehicle::from_source("car.toml", source, std::path::Path::new("."))
        .unwrap()
        .linear()
        .stability_factor_s2_per_m2()
}

#[test]
fn a_vehicle_neutral_to_rounding_is_called_neutral() {
    // K changes sign with the front cornering stiffness: secant steps put it at
    // rounding level, which `vehicle check` used to print as an understeer with a
    // characteristic speed of millions of km/h.
    let (mut a, mut b) = (6.0e4, 9.0e4);
    let (mut ka, mut kb) = (
        stability_factor(&car_with_front_calpha(a)),
        stability_factor(&car_with_front_calpha(b)),
    );
    for _ in 0..30 {
        let c = b - kb * (b - a) / (kb - ka);
        (a, ka) = (b, kb);
        b = c;
        kb = stability_factor(&car_with_front_calpha(b));
        if kb.abs() < 1e-10 {
            break;
        }
    }
    assert!(kb.abs() < 1e-10, "K = {kb}");
    let dir = temp_dir("neutral");
    let file = dir.join("neutral.toml");
    std::fs::write(&file, car_with_front_calpha(b)).unwrap();
    let stdout = ok(&multiaxle(&["vehicle", "check", file.to_str().unwrap()]));
    let line = stdout
        .lines()
        .find(|l| l.starts_with("stability factor K"))
        .unwrap();
    assert!(line.contains("neutral"), "{line} (K = {kb:e})");
    for word in [
        "understeer",
        "oversteer",
        "characteristic speed",
        "critical speed",
    ] {
        assert!(!stdout.contains(word), "`{word}` in {stdout}");
    }
    // The builtins keep their verdicts.
    let car = ok(&multiaxle(&["vehicle", "check", "car-2axle"]));
    assert!(car.contains("(understeer)") && car.contains("characteristic speed"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fastest_mode_near_the_step_limit_is_warned_about() {
    let dir = temp_dir("mode");
    // Wheel hop of the rear axle at 200 rad/s: √((k_s + k_t)/m_u) with k_s = 1.4 MN/m,
    // k_t = 200 kN/m, m_u = 40 kg; |λ|·h = 0.4 at 2 ms, 80 % of the limit 0.5.
    let file = dir.join("stiff.toml");
    std::fs::write(
        &file,
        CAR.replace("spring_n_per_m = 28000.0", "spring_n_per_m = 1400000.0"),
    )
    .unwrap();
    let o = multiaxle(&["vehicle", "check", file.to_str().unwrap()]);
    ok(&o);
    let stderr = String::from_utf8_lossy(&o.stderr);
    for w in [
        "warning",
        "stiff.toml",
        "wheel-hop",
        "axles[1].unsprung_mass_kg",
        "0.400",
        "80 %",
    ] {
        assert!(stderr.contains(w), "`{w}` missing from {stderr}");
    }
    for b in BUILTINS {
        let o = multiaxle(&["vehicle", "check", b.name]);
        ok(&o);
        assert!(
            !String::from_utf8_lossy(&o.stderr).contains("warning"),
            "{}",
            b.name
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gains_refuses_what_vehicle_check_refuses_before_any_work() {
    let dir = temp_dir("gains");
    // A front tire so soft that its static deflection exceeds its radius: the file checks
    // pass, the controller cannot use the wheel (negative rolling radius). `gains` used to
    // fail with "car-2axle: controller: Wheel(0)", naming neither the file nor the field.
    let file = dir.join("flat.toml");
    std::fs::write(
        &file,
        CAR.replacen(
            "calpha = 6.0e4",
            "calpha = 6.0e4\nvertical_stiffness_n_per_m = 1.0e4",
            1,
        ),
    )
    .unwrap();
    let out = dir.join("out");
    for args in [
        vec!["vehicle", "check", file.to_str().unwrap()],
        vec![
            "gains",
            "--vehicle",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = multiaxle(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("flat.toml") && stderr.contains("field `axles[0]`"),
            "{args:?}: {stderr}"
        );
    }
    assert!(!out.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vehicle_check_says_how_road_mu_scales_each_tire_set() {
    // A `.tir` set: μ₀ is the file's PDY1 · LMUY (tires/heavy-mf52.tir: 0.8284 · 1.0), so on a
    // road of μ 0.8 its forces are 0.8 / 0.8284 of the file's; the check says so instead of
    // rescaling silently.
    let paper = BUILTINS[0].source;
    let at = paper.find("builtin = \"heavy-ua\"\ncalpha = 2.1e5\ncalpha_load_exponent = 0.3\n");
    let at = at.expect("the paper vehicle's tire set");
    let text = format!(
        "{}builtin = \"heavy-mf52\"\n{}",
        &paper[..at],
        &paper[at + "builtin = \"heavy-ua\"\ncalpha = 2.1e5\ncalpha_load_exponent = 0.3\n".len()..]
    );
    let dir = temp_dir("mu");
    let file = dir.join("mf.toml");
    std::fs::write(&file, text).unwrap();
    let stdout = ok(&multiaxle(&["vehicle", "check", file.to_str().unwrap()]));
    let line = stdout
        .lines()
        .find(|l| l.starts_with("tire set `heavy`"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.contains("magic_formula") && line.contains("μ₀ = 0.8284") && line.contains("μ/μ₀"),
        "{line}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
