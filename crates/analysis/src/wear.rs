//! Tire wear (SPEC §8, the paper's eqs. (28)–(32)): friction work and the wear index per
//! wheel, accumulated step by step during a run, and the `wear.csv` writer.
//!
//! Friction work (28)–(31): the power dissipated in the contact patch is −F·V_slip, so
//!
//! ```text
//! W_f = ∫ |F_x V_sx + F_y V_sy| dt ≥ 0
//! ```
//!
//! with V_sx = V_x − ω r_e and V_sy = −tan α · |V_x| (ISO signs; the tire model supplies
//! both from its own slip definition). The wear index (32):
//!
//! ```text
//! W = C0 + ε (S0/S) (P/P0)^n [ (∫ F_x κ b_x ds)² + (∫ F_y α b_y ds)² ]
//! ```
//!
//! with ds = |V_x| dt the distance the wheel centre travels, S the total distance, P the
//! tire's mean vertical load over the run (time average) and P0 its rated load. Units of the
//! index with ε = b_x = b_y = 1: N²·m².

use std::io::{self, Write};

use multiaxle_world::Side;

/// Coefficients of the wear index (32). Defaults (SPEC §8): C0 = 0, ε = b_x = b_y = 1,
/// S0 = S (the run's own distance, so S0/S = 1), n = 1.88 (belted tire; 1.76 for bias).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WearParams {
    /// Constant term C0 \[N²·m²\].
    pub c0: f64,
    /// Scale ε \[–\].
    pub epsilon: f64,
    /// Longitudinal coefficient b_x \[–\].
    pub b_x: f64,
    /// Lateral coefficient b_y \[–\].
    pub b_y: f64,
    /// Reference distance S0 \[m\]; `None`: S0 = S.
    pub s0_m: Option<f64>,
    /// Vertical-load index n \[–\]: 1.88 belted, 1.76 bias.
    pub load_index: f64,
    /// Rated load P0 \[N\] (the vehicle file's tire `rated_load_n`).
    pub rated_load_n: f64,
}

impl WearParams {
    /// Load index of a belted (radial) tire.
    pub const BELTED: f64 = 1.88;
    /// Load index of a bias-ply tire.
    pub const BIAS: f64 = 1.76;

    /// The SPEC §8 defaults for a belted tire of rated load `rated_load_n` \[N\].
    pub fn belted(rated_load_n: f64) -> Self {
        Self {
            c0: 0.0,
            epsilon: 1.0,
            b_x: 1.0,
            b_y: 1.0,
            s0_m: None,
            load_index: Self::BELTED,
            rated_load_n,
        }
    }
}

/// One step's contact quantities of one tire (ISO signs, SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WearSample {
    /// Longitudinal force on the tire from the road F_x \[N\].
    pub fx_n: f64,
    /// Lateral force F_y \[N\].
    pub fy_n: f64,
    /// Longitudinal sliding velocity V_sx = V_x − ω r_e \[m/s\].
    pub vsx_mps: f64,
    /// Lateral sliding velocity V_sy = −tan α · |V_x| \[m/s\].
    pub vsy_mps: f64,
    /// Vertical load F_z \[N\].
    pub fz_n: f64,
    /// Longitudinal slip κ \[–\] (the tire model's definition).
    pub kappa: f64,
    /// Slip angle α \[rad\].
    pub alpha_rad: f64,
    /// Longitudinal speed of the wheel centre V_x \[m/s\].
    pub vx_mps: f64,
}

/// Running totals for one wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelWear {
    /// Axle number, 1-based from the front.
    pub axle: usize,
    /// Side of the vehicle.
    pub side: Side,
    /// Friction work W_f so far \[J\].
    pub friction_work_j: f64,
    /// Distance travelled by the wheel centre S \[m\].
    pub distance_m: f64,
    /// ∫ F_z dt \[N·s\], for the mean load.
    pub fz_time_integral_ns: f64,
    /// Time accumulated \[s\].
    pub time_s: f64,
    /// ∫ F_x κ b_x ds without b_x (applied in the index) \[N·m\].
    pub longitudinal_integral_nm: f64,
    /// ∫ F_y α ds without b_y \[N·m\].
    pub lateral_integral_nm: f64,
}

impl WheelWear {
    /// Empty totals for wheel `side` of axle `axle` (1-based).
    pub fn new(axle: usize, side: Side) -> Self {
        Self {
            axle,
            side,
            friction_work_j: 0.0,
            distance_m: 0.0,
            fz_time_integral_ns: 0.0,
            time_s: 0.0,
            longitudinal_integral_nm: 0.0,
            lateral_integral_nm: 0.0,
        }
    }

    /// Adds one step of length `dt_s` \[s\] (rectangle rule: the caller passes the values
    /// over the step). Steps with a non-positive dt or any non-finite value are skipped, so
    /// one bad sample cannot poison the totals; returns whether the step was added.
    pub fn add(&mut self, dt_s: f64, s: &WearSample) -> bool {
        // x·0 is 0 for finite x and NaN otherwise: one comparison checks all eight values
        // (no branch per value on the per-step path).
        let zero = (s.fx_n * 0.0 + s.fy_n * 0.0)
            + (s.vsx_mps * 0.0 + s.vsy_mps * 0.0)
            + (s.fz_n * 0.0 + s.kappa * 0.0)
            + (s.alpha_rad * 0.0 + s.vx_mps * 0.0);
        if !(dt_s > 0.0 && dt_s.is_finite() && zero == 0.0) {
            return false;
        }
        let ds = s.vx_mps.abs() * dt_s;
        // (28)–(31): the dissipated power is −F·V_slip; its magnitude is the work rate.
        self.friction_work_j += (s.fx_n * s.vsx_mps + s.fy_n * s.vsy_mps).abs() * dt_s;
        self.distance_m += ds;
        self.fz_time_integral_ns += s.fz_n * dt_s;
        self.time_s += dt_s;
        self.longitudinal_integral_nm += s.fx_n * s.kappa * ds;
        self.lateral_integral_nm += s.fy_n * s.alpha_rad * ds;
        true
    }

    /// Mean vertical load over the time accumulated \[N\] (0 before any step).
    pub fn mean_fz_n(&self) -> f64 {
        if self.time_s > 0.0 {
            self.fz_time_integral_ns / self.time_s
        } else {
            0.0
        }
    }

    /// The wear index (32) \[N²·m²\]. With no distance travelled the bracket is zero and the
    /// index is C0; a non-positive rated load gives NaN-free C0 as well.
    pub fn wear_index(&self, p: &WearParams) -> f64 {
        let s = self.distance_m;
        if !(s > 0.0 && p.rated_load_n > 0.0) {
            return p.c0;
        }
        let s0 = p.s0_m.unwrap_or(s);
        let load = (self.mean_fz_n().max(0.0) / p.rated_load_n).powf(p.load_index);
        let ix = self.longitudinal_integral_nm * p.b_x;
        let iy = self.lateral_integral_nm * p.b_y;
        p.c0 + p.epsilon * (s0 / s) * load * (ix * ix + iy * iy)
    }

    /// The report row for this wheel.
    pub fn report(&self, p: &WearParams) -> WearReport {
        WearReport {
            axle: self.axle,
            side: self.side,
            friction_work_j: self.friction_work_j,
            wear_index: self.wear_index(p),
            mean_fz_n: self.mean_fz_n(),
            distance_m: self.distance_m,
        }
    }
}

/// The wear accumulators of a whole vehicle: wheels ordered axle 1 L, 1 R, 2 L, 2 R, …
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleWear {
    /// Per wheel, in the order above.
    pub wheels: Vec<WheelWear>,
}

impl VehicleWear {
    /// Accumulators for `axles` axles (two wheels each).
    pub fn new(axles: usize) -> Self {
        let wheels = (1..=axles)
            .flat_map(|a| {
                [
                    WheelWear::new(a, Side::Left),
                    WheelWear::new(a, Side::Right),
                ]
            })
            .collect();
        Self { wheels }
    }

    /// Adds one step for every wheel; `samples` in the wheel order (extra samples ignored,
    /// missing ones leave their wheels unchanged).
    pub fn add(&mut self, dt_s: f64, samples: &[WearSample]) {
        for (w, s) in self.wheels.iter_mut().zip(samples) {
            w.add(dt_s, s);
        }
    }

    /// Report rows, same order, with the same coefficients for every tire.
    pub fn reports(&self, p: &WearParams) -> Vec<WearReport> {
        self.wheels.iter().map(|w| w.report(p)).collect()
    }
}

/// One row of `wear.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WearReport {
    /// Axle number, 1-based from the front.
    pub axle: usize,
    /// Side.
    pub side: Side,
    /// Friction work W_f \[J\].
    pub friction_work_j: f64,
    /// Wear index (32) \[N²·m²\].
    pub wear_index: f64,
    /// Mean vertical load P \[N\].
    pub mean_fz_n: f64,
    /// Distance travelled S \[m\].
    pub distance_m: f64,
}

/// The header of `wear.csv`.
pub const WEAR_CSV_HEADER: &str = "axle,side,friction_work_j,wear_index,mean_fz_n,distance_m";

/// Writes `wear.csv`: the header [`WEAR_CSV_HEADER`] and one row per report, side as `L`/`R`,
/// numbers in Rust's shortest round-trip form.
pub fn write_wear_csv<W: Write>(mut out: W, reports: &[WearReport]) -> io::Result<()> {
    writeln!(out, "{WEAR_CSV_HEADER}")?;
    for r in reports {
        writeln!(
            out,
            "{},{},{},{},{},{}",
            r.axle,
            r.side.letter(),
            r.friction_work_j,
            r.wear_index,
            r.mean_fz_n,
            r.distance_m
        )?;
    }
    Ok(())
}

/// Turn direction of a maneuver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// Turning left (r > 0, δ > 0 in ISO signs).
    Left,
    /// Turning right.
    Right,
}

impl Turn {
    /// From the sign of a steering angle or yaw rate (ISO: > 0 left); `None` for 0 or NaN.
    pub fn from_sign(v: f64) -> Option<Self> {
        if v > 0.0 {
            Some(Turn::Left)
        } else if v < 0.0 {
            Some(Turn::Right)
        } else {
            None
        }
    }

    /// The outer side: right in a left turn, left in a right turn.
    pub fn outer_side(self) -> Side {
        match self {
            Turn::Left => Side::Right,
            Turn::Right => Side::Left,
        }
    }
}

/// The outer tire of every axle for a turn direction (Figs. 12–13), in axle order.
pub fn outer_wheels(reports: &[WearReport], turn: Turn) -> Vec<WearReport> {
    let side = turn.outer_side();
    let mut out: Vec<WearReport> = reports.iter().filter(|r| r.side == side).copied().collect();
    out.sort_by_key(|r| r.axle);
    out
}

/// Per-axle sums of friction work and wear index (both wheels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxleWear {
    /// Axle number, 1-based.
    pub axle: usize,
    /// Sum of the friction work of the axle's wheels \[J\].
    pub friction_work_j: f64,
    /// Sum of the wear indices \[N²·m²\].
    pub wear_index: f64,
}

/// Sums the reports axle by axle, in axle order.
pub fn per_axle(reports: &[WearReport]) -> Vec<AxleWear> {
    let mut out: Vec<AxleWear> = Vec::new();
    for r in reports {
        match out.iter_mut().find(|a| a.axle == r.axle) {
            Some(a) => {
                a.friction_work_j += r.friction_work_j;
                a.wear_index += r.wear_index;
            }
            None => out.push(AxleWear {
                axle: r.axle,
                friction_work_j: r.friction_work_j,
                wear_index: r.wear_index,
            }),
        }
    }
    out.sort_by_key(|a| a.axle);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locked_wheel_sliding_dissipates_mu_fz_distance() {
        // A locked wheel (ω = 0) sliding straight at 10 m/s on μ = 0.6 with F_z = 30 kN:
        // the road pushes back with F_x = −μ F_z and the slip velocity is V_x.
        let (mu, fz, v, dt) = (0.6, 30_000.0, 10.0, 0.001);
        let mut w = WheelWear::new(1, Side::Left);
        let s = WearSample {
            fx_n: -mu * fz,
            vsx_mps: v,
            fz_n: fz,
            kappa: -1.0,
            vx_mps: v,
            ..WearSample::default()
        };
        for _ in 0..5000 {
            assert!(w.add(dt, &s));
        }
        let d = v * 5.0;
        assert!((w.distance_m - d).abs() < 1e-9);
        assert!((w.friction_work_j - mu * fz * d).abs() / (mu * fz * d) < 1e-9);
        assert!((w.mean_fz_n() - fz).abs() < 1e-6);
        // Index: P = P0, S0 = S: (∫F_x κ ds)² = (μ F_z d)².
        let idx = w.wear_index(&WearParams::belted(fz));
        assert!((idx / (mu * fz * d).powi(2) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn pure_rolling_does_no_work() {
        let mut w = WheelWear::new(3, Side::Right);
        let s = WearSample {
            fz_n: 25_000.0,
            vx_mps: 20.0,
            ..WearSample::default()
        };
        for _ in 0..1000 {
            w.add(0.01, &s);
        }
        assert_eq!(w.friction_work_j, 0.0);
        assert_eq!(w.wear_index(&WearParams::belted(29_430.0)), 0.0);
        assert!((w.distance_m - 200.0).abs() < 1e-9);
        // A bad sample is skipped, not accumulated.
        assert!(!w.add(
            0.01,
            &WearSample {
                fx_n: f64::NAN,
                ..s
            }
        ));
        assert!((w.distance_m - 200.0).abs() < 1e-9);
        // So is an infinite value in any field.
        for field in 0..8 {
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let mut b = s;
                *[
                    &mut b.fx_n,
                    &mut b.fy_n,
                    &mut b.vsx_mps,
                    &mut b.vsy_mps,
                    &mut b.fz_n,
                    &mut b.kappa,
                    &mut b.alpha_rad,
                    &mut b.vx_mps,
                ][field] = bad;
                assert!(!w.add(0.01, &b), "field {field} = {bad}");
            }
        }
        assert!((w.distance_m - 200.0).abs() < 1e-9);
        // Huge but finite values are added, not mistaken for overflow.
        assert!(w.add(
            0.01,
            &WearSample {
                fx_n: 1e300,
                fy_n: 1e300,
                ..s
            }
        ));
    }

    #[test]
    fn index_scales_with_load_index() {
        let mut w = WheelWear::new(1, Side::Left);
        let s = WearSample {
            fy_n: 1000.0,
            alpha_rad: 0.01,
            fz_n: 2.0,
            vx_mps: 1.0,
            vsy_mps: -0.01,
            ..WearSample::default()
        };
        w.add(1.0, &s);
        let p = WearParams::belted(1.0);
        let expected = 2f64.powf(1.88) * (1000.0 * 0.01 * 1.0f64).powi(2);
        assert!((w.wear_index(&p) - expected).abs() < 1e-9);
        let p2 = WearParams {
            s0_m: Some(2.0),
            c0: 1.0,
            ..p
        };
        assert!((w.wear_index(&p2) - (1.0 + 2.0 * expected)).abs() < 1e-9);
    }

    #[test]
    fn csv_has_the_exact_columns_and_outer_wheels_are_picked() {
        let mut v = VehicleWear::new(2);
        v.wheels[3].friction_work_j = 5.0;
        let reports = v.reports(&WearParams::belted(1.0));
        let mut buf = Vec::new();
        write_wear_csv(&mut buf, &reports).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("axle,side,friction_work_j,wear_index,mean_fz_n,distance_m")
        );
        assert_eq!(lines.next(), Some("1,L,0,0,0,0"));
        assert_eq!(text.lines().count(), 5);
        let outer = outer_wheels(&reports, Turn::Left);
        assert_eq!(outer.len(), 2);
        assert!(outer.iter().all(|r| r.side == Side::Right));
        assert_eq!(outer[1].friction_work_j, 5.0);
        assert_eq!(
            Turn::from_sign(-0.1).map(Turn::outer_side),
            Some(Side::Left)
        );
        assert_eq!(per_axle(&reports)[1].friction_work_j, 5.0);
    }
}
