//! SPEC §6 check 3: whole-vehicle moment balance about the ground point below the CG, in
//! steady cornering and steady acceleration, roll and pitch, every term of §6.3.
//!
//! All terms are computed here from the outputs and the parameters, in vector form about
//! P = (x_G, y_G, 0) and resolved in the heading frame:
//!
//! Σ (c_j − P) × F_j + Σ (M_y,j ŷ_w,j + M_z,j ẑ) + (cp − P) × F_drag
//!   = m h_G ẑ × a_G + Σ_j (H'_j ŷ_w,j + ω × H_j) + [steady rotation of the mass
//!     distribution: Σ m_i ρ_i × (Ω × (Ω × ρ_i)) + ω × I ω]
//!
//! whose roll and pitch components are the two equations of SPEC §6.3 (the bracket is the
//! centripetal product-of-inertia term, tens of N·m, kept because it is real).
mod common;

use multiaxle_plant::{Plant, PlantInputs, PlantParams};

type V = [f64; 3];
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn rot(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let (sp, cp) = yaw.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}
fn mv(m: &[[f64; 3]; 3], v: V) -> V {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}
fn mtv(m: &[[f64; 3]; 3], v: V) -> V {
    [0, 1, 2].map(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

/// Returns (roll residual, pitch residual, largest roll term, largest pitch term).
fn balance(p: &PlantParams, plant: &Plant, label: &str) -> (f64, f64, f64, f64) {
    let o = plant.outputs();
    let b = &o.body;
    let m = p.total_mass_kg();
    let g_pos = b.cg_position_m;
    let pp = [g_pos[0], g_pos[1], 0.0];
    let (sy, cy) = b.yaw_rad.sin_cos();
    let to_h = |v: V| [cy * v[0] + sy * v[1], -sy * v[0] + cy * v[1], v[2]];
    let r = rot(b.roll_rad, b.pitch_rad, b.yaw_rad);
    let w_body = b.angular_velocity_body_radps;
    let w_world = mv(&r, w_body);
    let mut t_fz = [0.0; 3];
    let mut t_road_m = [0.0; 3];
    let mut t_hdot = [0.0; 3];
    let mut t_gyro = [0.0; 3];
    let mut t_rot = [0.0; 3];
    for (j, w) in o.wheels.iter().enumerate() {
        let ax = &p.axles[j / 2];
        let motor = ax.motors[j % 2];
        let h_coef = ax.wheel_spin_inertia_kg_m2 + motor.reducer_ratio * motor.rotor_inertia_kg_m2;
        let rel = sub(w.contact_m, pp);
        let tire_frame_x = {
            // heading of the tire: ŷ_t = ẑ × x̂_t, x̂_t = ŷ_w-perpendicular on the road.
            let a = w.axle_direction;
            let n = (a[0] * a[0] + a[1] * a[1]).sqrt();
            [a[1] / n, -a[0] / n, 0.0]
        };
        let y_t = [-tire_frame_x[1], tire_frame_x[0], 0.0];
        let f = add(
            add(scale(tire_frame_x, w.fx_n), scale(y_t, w.fy_n)),
            [0.0, 0.0, w.fz_n],
        );
        t_fz = add(t_fz, cross(rel, f));
        t_road_m = add(
            t_road_m,
            add(
                scale(w.axle_direction, w.rolling_resistance_nm),
                [0.0, 0.0, w.mz_nm],
            ),
        );
        let hv = scale(w.axle_direction, h_coef * w.omega_radps);
        t_hdot = add(t_hdot, scale(w.axle_direction, h_coef * w.omega_dot_radps2));
        t_gyro = add(t_gyro, cross(w_world, hv));
        let rho = sub(w.centre_m, g_pos);
        let omega = [0.0, 0.0, b.r_radps];
        t_rot = add(
            t_rot,
            scale(
                cross(rho, cross(omega, cross(omega, rho))),
                ax.unsprung_mass_kg,
            ),
        );
    }
    // Sprung body: its CG offset and its own rotated inertia.
    let rho_s = sub(b.sprung_cg_position_m, g_pos);
    let omega = [0.0, 0.0, b.r_radps];
    t_rot = add(
        t_rot,
        scale(
            cross(rho_s, cross(omega, cross(omega, rho_s))),
            p.sprung_mass_kg,
        ),
    );
    let iw_body = [
        p.sprung_roll_inertia_kg_m2 * w_body[0],
        p.sprung_pitch_inertia_kg_m2 * w_body[1],
        p.sprung_yaw_inertia_kg_m2 * w_body[2],
    ];
    t_rot = add(t_rot, cross(w_world, mv(&r, iw_body)));
    let _ = mtv;
    // Drag along the heading at the centre-of-pressure height.
    let x_h = [cy, sy, 0.0];
    let t_drag = cross([0.0, 0.0, b.drag_cp_height_m], scale(x_h, -b.drag_force_n));
    // m h_G ẑ × a_G with a_G in the heading frame → rotate back.
    let a_world = [
        cy * b.ax_mps2 - sy * b.ay_mps2,
        sy * b.ax_mps2 + cy * b.ay_mps2,
        0.0,
    ];
    let t_inert = scale(cross([0.0, 0.0, 1.0], a_world), m * g_pos[2]);
    let (t_fz, t_road_m, t_drag, t_inert, t_hdot, t_gyro, t_rot) = (
        to_h(t_fz),
        to_h(t_road_m),
        to_h(t_drag),
        to_h(t_inert),
        to_h(t_hdot),
        to_h(t_gyro),
        to_h(t_rot),
    );
    let mut res = [0.0; 2];
    let mut big = [0.0_f64; 2];
    for c in 0..2 {
        let lhs = t_fz[c] + t_road_m[c] + t_drag[c];
        let rhs = t_inert[c] + t_hdot[c] + t_gyro[c] + t_rot[c];
        res[c] = lhs - rhs;
        for t in [
            t_fz[c],
            t_road_m[c],
            t_drag[c],
            t_inert[c],
            t_hdot[c],
            t_gyro[c],
            t_rot[c],
        ] {
            big[c] = big[c].max(t.abs());
        }
        println!(
            "{label} {}: ΣF_z-lever {:.1}, tire M {:.1}, drag {:.1} | m h_G a {:.1}, H' {:.1}, r×H {:.1}, rotation {:.2} | residual {:.3} N·m = {:.4} % of largest",
            if c == 0 { "roll " } else { "pitch" },
            t_fz[c], t_road_m[c], t_drag[c], t_inert[c], t_hdot[c], t_gyro[c], t_rot[c],
            res[c], 100.0 * res[c].abs() / big[c]
        );
    }
    (res[0], res[1], big[0], big[1])
}

fn cornering(p: PlantParams, label: &str, kmh: f64, delta: f64) {
    let mut plant = Plant::new(p.clone()).unwrap();
    let u = kmh / 3.6;
    plant.set_forward_speed(u);
    let mut hold = common::SpeedHold::new(&plant, u);
    common::run_hold(&mut plant, &mut hold, 15_000, &|t| {
        delta * (t / 2.0).min(1.0)
    })
    .unwrap();
    println!(
        "{label}: a_y = {:.3} g",
        plant.outputs().body.ay_mps2 / p.gravity_mps2
    );
    assert!(plant.outputs().body.ay_mps2 > 0.25 * p.gravity_mps2);
    let (rr, rp, br, bp) = balance(&p, &plant, label);
    assert!(rr.abs() < 0.01 * br && rp.abs() < 0.01 * bp);
}

fn accelerating(p: PlantParams, label: &str, torque: f64) {
    let mut plant = Plant::new(p.clone()).unwrap();
    plant.set_forward_speed(20.0 / 3.6);
    let mut input = PlantInputs::zeros(plant.wheel_count());
    input.wheel_torque_nm.iter_mut().for_each(|t| *t = torque);
    for _ in 0..((4.0 / plant.step_s()).round() as usize) {
        plant.step(&input).unwrap();
    }
    println!(
        "{label}: a_x = {:.3} m/s² at {:.1} km/h",
        plant.outputs().body.ax_mps2,
        plant.outputs().body.u_mps * 3.6
    );
    assert!(plant.outputs().body.ax_mps2 > 1.0);
    let (rr, rp, br, bp) = balance(&p, &plant, label);
    assert!(rr.abs() <= 0.01 * br.max(1e-9) + 1e-6 && rp.abs() < 0.01 * bp);
}

#[test]
fn steady_cornering_8x8() {
    cornering(
        multiaxle_plant::examples::paper_8x8(),
        "8x8 cornering 60 km/h",
        60.0,
        0.07,
    );
}

#[test]
fn steady_cornering_car() {
    cornering(
        multiaxle_plant::examples::car_2axle(),
        "car cornering 80 km/h",
        80.0,
        0.02,
    );
}

#[test]
fn steady_acceleration_8x8() {
    accelerating(
        multiaxle_plant::examples::paper_8x8(),
        "8x8 accelerating",
        2800.0,
    );
}

#[test]
fn steady_acceleration_car() {
    accelerating(
        multiaxle_plant::examples::car_2axle(),
        "car accelerating",
        350.0,
    );
}
