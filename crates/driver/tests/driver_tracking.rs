//! The preview driver steering a kinematic vehicle (no plant): it must converge onto a
//! straight line and hold a circle at low speed, through its reaction delay, lag and
//! limits.
//!
//! The stand-in vehicle is the kinematic single-track model of a vehicle whose turn centre
//! lies on the line of its reference axle: ψ' = u tan δ₁ / L, position of the reference
//! point integrated along the heading. Its wheelbase equals the driver's, as it would for a
//! vehicle whose L_1k the runner passes on.

use std::f64::consts::PI;

use multiaxle_driver::{DriverInputs, PreviewDriver, SteeringParams};
use multiaxle_world::path::{Circle, Line};
use multiaxle_world::Path;

struct Kinematic {
    x: f64,
    y: f64,
    psi: f64,
    l: f64,
}

impl Kinematic {
    fn step(&mut self, dt: f64, u: f64, delta: f64) {
        // Midpoint rule: second order, so the integration error stays well below the
        // tolerances tested.
        let r = u * delta.tan() / self.l;
        let psi_mid = self.psi + 0.5 * r * dt;
        self.x += u * psi_mid.cos() * dt;
        self.y += u * psi_mid.sin() * dt;
        self.psi += r * dt;
    }
}

fn run(
    path: Path,
    u: f64,
    start: (f64, f64, f64),
    seconds: f64,
    mut each: impl FnMut(f64, &Kinematic, f64),
) {
    let params = SteeringParams::default();
    let dt = 0.005;
    let mut d = PreviewDriver::new(params, path, dt).unwrap();
    let mut v = Kinematic {
        x: start.0,
        y: start.1,
        psi: start.2,
        l: params.wheelbase_m,
    };
    let n = (seconds / dt) as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let out = d.step(
            dt,
            &DriverInputs {
                t_s: t,
                x_m: v.x,
                y_m: v.y,
                psi_rad: v.psi,
                u_mps: u,
                yaw_rate_radps: 0.0,
                v_mps: 0.0,
            },
        );
        assert!(out.road_wheel_rad.abs() <= params.max_road_wheel_rad + 1e-12);
        v.step(dt, u, out.road_wheel_rad);
        each(t + dt, &v, path.project(v.x, v.y).lateral_error_m);
    }
}

#[test]
fn converges_onto_a_straight_line() {
    // Start 1.5 m left of the line, heading 5 deg further away, at 20 km/h.
    let u = 20.0 / 3.6;
    let mut worst_late: f64 = 0.0;
    let mut last = (0.0, 0.0);
    run(
        Path::Line(Line::X_AXIS),
        u,
        (0.0, 1.5, 5f64.to_radians()),
        40.0,
        |t, v, e| {
            if t > 20.0 {
                worst_late = worst_late.max(e.abs());
            }
            last = (e, v.psi);
        },
    );
    // Stated error: within 2 cm of the line and 0.1 deg of its heading after 20 s.
    assert!(worst_late < 0.02, "lateral error {worst_late} m");
    assert!(last.1.abs() < 0.1f64.to_radians(), "heading {}", last.1);
}

#[test]
fn holds_a_circle() {
    // A 40 m circle to the left at 15 km/h (a_y = 0.43 m/s^2), entered on the circle.
    for radius in [40.0, -40.0] {
        let u = 15.0 / 3.6;
        let mut worst_late: f64 = 0.0;
        let mut turned = 0.0;
        run(
            Path::Circle(Circle::from_origin(radius)),
            u,
            (0.0, 0.0, 0.0),
            90.0,
            |t, v, e| {
                if t > 30.0 {
                    worst_late = worst_late.max(e.abs());
                }
                turned = v.psi;
            },
        );
        // Stated error: within 5 cm of the circle once settled (more than a full lap).
        assert!(
            worst_late < 0.05,
            "R {radius}: lateral error {worst_late} m"
        );
        assert!(turned.abs() > 2.0 * PI && turned.signum() == radius.signum());
    }
}

#[test]
fn recovers_from_an_offset_onto_a_circle() {
    let u = 10.0 / 3.6;
    let mut worst_late: f64 = 0.0;
    run(
        Path::Circle(Circle::from_origin(30.0)),
        u,
        (0.0, -2.0, 0.0),
        80.0,
        |t, _, e| {
            if t > 40.0 {
                worst_late = worst_late.max(e.abs());
            }
        },
    );
    assert!(worst_late < 0.05, "lateral error {worst_late} m");
}

#[test]
fn follows_the_papers_lane_change_at_80_kmh() {
    // The kinematic vehicle has no tire limit, so this checks the driver's geometry and
    // timing only: with 1.2 s of preview it cuts the transitions a little.
    use multiaxle_world::SmoothDlc;
    let u = 80.0 / 3.6;
    let l = SmoothDlc::transition_length_for_peak_ay(3.5, u, 0.7 * 0.4 * 9.81).unwrap();
    let dlc = SmoothDlc {
        start_x_m: 100.0,
        lateral_offset_m: 3.5,
        transition_length_m: l,
        hold_length_m: 30.0,
    };
    let mut worst: f64 = 0.0;
    let mut last_e = 0.0;
    run(Path::SmoothDlc(dlc), u, (0.0, 0.0, 0.0), 14.0, |_, _, e| {
        worst = worst.max(e.abs());
        last_e = e;
    });
    // Stated error: within 0.5 m of the reference throughout, back on it at the end.
    assert!(worst < 0.5, "lateral error {worst} m");
    assert!(last_e.abs() < 0.02, "final error {last_e} m");
}
