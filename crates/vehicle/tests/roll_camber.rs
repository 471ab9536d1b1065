//! The anti-roll bar and camber fields of an axle: absent means none (every built-in keeps
//! its facts), bad values are refused naming the file, the field and the line, and the
//! derived roll stiffness and mode estimate include the bar.

use std::path::Path;

use multiaxle_tire::TireModel;
use multiaxle_vehicle::{Vehicle, BUILTINS};

const CAR: &str = BUILTINS[1].source;

/// The car with `extra` added to the first axle (after its `motor` line).
fn car_with(extra: &str) -> (String, usize) {
    let at = CAR.find("motor = \"wheel\"\n").unwrap() + "motor = \"wheel\"\n".len();
    let line = CAR[..at].matches('\n').count() + 1;
    (format!("{}{extra}{}", &CAR[..at], &CAR[at..]), line)
}

fn load(text: &str) -> Result<Vehicle, multiaxle_vehicle::FileError> {
    Vehicle::from_source("car.toml", text, Path::new("."))
}

#[test]
fn absent_fields_mean_no_bar_and_no_camber() {
    for b in BUILTINS {
        let v = Vehicle::builtin(b.name).unwrap();
        for a in &v.axles {
            assert_eq!(a.spec.anti_roll_stiffness_nm_per_rad, 0.0);
            assert_eq!(a.spec.static_camber_deg, 0.0);
            assert_eq!(a.spec.camber_gain_deg_per_m, 0.0);
        }
    }
}

#[test]
fn bad_values_name_the_field_and_line() {
    for (extra, field) in [
        (
            "anti_roll_stiffness_nm_per_rad = -5000.0\n",
            "axles[0].anti_roll_stiffness_nm_per_rad",
        ),
        ("static_camber_deg = 15.0\n", "axles[0].static_camber_deg"),
        (
            "camber_gain_deg_per_m = nan\n",
            "axles[0].camber_gain_deg_per_m",
        ),
        (
            "camber_gain_deg_per_m = -500.0\n",
            "axles[0].camber_gain_deg_per_m",
        ),
    ] {
        let (text, line) = car_with(extra);
        let e = load(&text).expect_err(extra);
        assert_eq!(e.field, field, "{e}");
        assert_eq!(e.position.map(|p| p.0), Some(line), "{e}");
        assert!(e.to_string().starts_with("car.toml"), "{e}");
    }
    let (typo, _) = car_with("anti_roll_stiffnes_nm_per_rad = 1.0\n");
    assert!(load(&typo)
        .unwrap_err()
        .to_string()
        .contains("did you mean `anti_roll_stiffness_nm_per_rad`"));
}

#[test]
fn the_roll_stiffness_and_the_roll_mode_include_the_bar() {
    let plain = load(CAR).unwrap();
    let (text, _) = car_with("anti_roll_stiffness_nm_per_rad = 30000.0\n");
    let barred = load(&text).unwrap();
    // Front axle: springs k_s B²/2 + bar, in series with the tires k_t B²/2.
    let a = &plain.axles[0].spec;
    let kt = plain.tire(0).properties().vertical_stiffness_n_per_m;
    let half_b2 = a.track_m * a.track_m / 2.0;
    let series = |ks: f64| 1.0 / (1.0 / ks + 1.0 / (kt * half_b2));
    let springs = a.spring_n_per_m * half_b2;
    for (v, k) in [(&plain, springs), (&barred, springs + 30000.0)] {
        let got = v.axle_roll_stiffness_nm_per_rad(0);
        assert!(
            (got / series(k) - 1.0).abs() < 1e-12,
            "{got} vs {}",
            series(k)
        );
    }
    // The rear axle has no bar: unchanged.
    assert_eq!(
        plain.axle_roll_stiffness_nm_per_rad(1),
        barred.axle_roll_stiffness_nm_per_rad(1)
    );
    // A bar far too stiff for the 2 ms plant step is refused by the mode estimate (the
    // anti-phase hop of the front wheels: √((k_s + k_t + 2 K / B²) / m_u)).
    let (text, _) = car_with("anti_roll_stiffness_nm_per_rad = 3.0e7\n");
    let e = load(&text).unwrap_err();
    assert!(e.to_string().contains("wheel-hop mode of axle 1"), "{e}");
}
