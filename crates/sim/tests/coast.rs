//! The `coast` speed mode (`[speed] mode = "coast"`): no drive demand and no PI. A vehicle
//! coasting straight ahead slows by aerodynamic drag and rolling resistance only, so its
//! speed follows the closed form of
//!
//!   m_eff du/dt = −(a u² + b),  a = ½ ρ C_dA,  b = Σ_wheels f_rr F_z = f_rr m g,
//!   m_eff = m + Σ_wheels J_spin / r²   (the spinning wheels and motor rotors, J_spin =
//!   J_wheel + i² J_rotor, slow with the vehicle at ω = u / r),
//!
//!   u(t) = √(b/a) · tan(atan(u₀ √(a/b)) − √(a b) t / m_eff).
//!
//! The plant adds only second-order losses to this (tire slip under the rolling-resistance
//! force, the dampers while the body pitches to the drag).

use std::path::Path;

use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{run, ControllerKind, Outcome, RunOptions};
use multiaxle_tire::TireModel;
use multiaxle_vehicle::Vehicle;

/// Straight ahead (δ₁ = 0 from a table) on μ 0.8, coasting from `speed_kmh`.
fn coast_scenario(speed_kmh: f64, duration_s: f64) -> Scenario {
    let dir = std::env::temp_dir().join(format!("multiaxle-coast-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("straight.csv"), "t_s,delta1_rad\n0,0\n1,0\n").unwrap();
    let text = format!(
        "name = \"coast\"\nduration_s = {duration_s}\ninitial_speed_kmh = {speed_kmh}\n\
         [road]\nmu = 0.8\n[speed]\nmode = \"coast\"\n\
         [maneuver]\nkind = \"open_loop_steer\"\nfile = \"straight.csv\"\n"
    );
    let s = Scenario::from_source("coast.toml", &text, &dir).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    s
}

/// The closed-form speed after `t_s` from `u0` \[m/s\] for a vehicle with rotating inertia
/// `m_eff` \[kg\] (module doc).
fn analytic_speed(v: &Vehicle, m_eff: f64, u0: f64, t_s: f64) -> f64 {
    let a = 0.5 * v.spec.aero.air_density_kg_m3 * v.spec.aero.drag_area_m2;
    let b: f64 = v
        .axles
        .iter()
        .enumerate()
        .map(|(i, ax)| 2.0 * v.tire(i).properties().rolling_resistance * ax.static_wheel_load_n)
        .sum();
    let k = (b / a).sqrt();
    k * ((u0 / k).atan() - (a * b).sqrt() * t_s / m_eff).tan()
}

/// m + Σ J_spin / r² \[kg\].
fn effective_mass(v: &Vehicle) -> f64 {
    let spin: f64 = (0..v.axles.len())
        .map(|i| {
            let rotor = v
                .motor(i)
                .map_or(0.0, |m| m.reducer_ratio.powi(2) * m.rotor_inertia_kg_m2);
            let j = v.axles[i].spec.wheel_inertia_kg_m2 + rotor;
            2.0 * j / v.rolling_radius_m(i).powi(2)
        })
        .sum();
    v.total_mass_kg + spin
}

#[test]
fn a_coasting_vehicle_slows_by_drag_and_rolling_resistance() {
    for (name, kmh) in [("paper-8x8", 80.0), ("car-2axle", 100.0)] {
        let v = Vehicle::builtin(name).unwrap();
        let duration = 20.0;
        let s = coast_scenario(kmh, duration);
        for kind in [ControllerKind::Mdrive, ControllerKind::Edrive] {
            let r = run(&s, &v, kind, &RunOptions::default()).unwrap();
            assert_eq!(r.summary.outcome, Outcome::Completed, "{name} {kind:?}");
            let demand = r.timeseries.column("drive_force_demand_n").unwrap();
            assert!(demand.iter().all(|&f| f == 0.0), "no drive demand");
            let t = r.timeseries.column("t_s").unwrap();
            let u = r.timeseries.column("u_mps").unwrap();
            let (t_end, u_end) = (*t.last().unwrap(), *u.last().unwrap());
            let u0 = kmh / 3.6;
            let expected = analytic_speed(&v, effective_mass(&v), u0, t_end);
            let lost = u0 - expected;
            let error = (u0 - u_end) - lost;
            // Bracketed by the closed form without the rotating inertia (slower still)...
            let without_spin = analytic_speed(&v, v.total_mass_kg, u0, t_end);
            assert!(
                u_end > without_spin,
                "{name} {kind:?}: {u_end} vs {without_spin}"
            );
            // ...and within 0.5 % of the speed lost by the closed form with it (measured:
            // 0.05 % for the 8-axle vehicle, 0.01 % for the car).
            assert!(
                error.abs() < 0.005 * lost,
                "{name} {kind:?}: lost {:.4} m/s in {t_end} s, closed form {lost:.4} m/s",
                u0 - u_end
            );
            // The speed falls monotonically (no controller pushes it back up).
            assert!(u.windows(2).skip(10).all(|w| w[1] <= w[0] + 1e-9));
        }
    }
}

#[test]
fn coast_refuses_the_fields_of_other_modes() {
    for (extra, field) in [
        ("file = \"x.csv\"\n", "speed.file"),
        ("kp_n_per_mps = 100.0\n", "kp_n_per_mps"),
        ("hold_at_t_s = 1.0\n", "hold_at_t_s"),
        ("ramp_time_s = 3.0\n", "ramp_time_s"),
    ] {
        let text = format!(
            "name = \"c\"\nduration_s = 1.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
             [speed]\nmode = \"coast\"\n{extra}\
             [maneuver]\nkind = \"step_steer\"\nangle_deg = 1.0\nstart_time_s = 0.0\n"
        );
        let e = Scenario::from_source("c.toml", &text, Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.toml") && e.contains(field), "{field}: {e}");
    }
}
