//! Reference paths on the ground plane (SPEC §7) and the ISO 3888-1 cone layout.
//!
//! Axes are ISO 8855 (SPEC §1): world x forward along the course, y to the left, heading ψ
//! measured from +x, positive to the left. All lengths are metres, angles radians.
//!
//! A path is addressed by its *station*: the arc length for [`Line`] and [`Circle`], and the
//! world x coordinate for the paths given as a lateral offset y(x) ([`SmoothDlc`],
//! [`Iso3888Layout`]). Those graph paths are what the lane-change maneuvers need: the
//! vehicle never turns back, and a function of x keeps the reference and its derivatives
//! exact and cheap.

use std::f64::consts::PI;

/// A pose on the ground plane: position of the vehicle's reference point and heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// World x \[m\].
    pub x_m: f64,
    /// World y \[m\] (positive left).
    pub y_m: f64,
    /// Heading ψ \[rad\] from world +x, positive to the left.
    pub psi_rad: f64,
}

/// One point of a reference path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Station \[m\]: arc length for lines and circles, world x for graph paths.
    pub station_m: f64,
    /// World x \[m\].
    pub x_m: f64,
    /// World y \[m\].
    pub y_m: f64,
    /// Tangent direction \[rad\] from world +x, positive to the left.
    pub heading_rad: f64,
    /// Signed curvature \[1/m\], positive when the path turns left.
    pub curvature_per_m: f64,
}

/// The nearest path point to a query point and the signed distance to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// The path point nearest the query point.
    pub point: PathPoint,
    /// Signed lateral distance \[m\] of the query point from the path, positive when the
    /// query point lies to the left of the path (ISO: +y side of the tangent).
    pub lateral_error_m: f64,
}

/// A straight line through a point with a given direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// World x of the point at station 0 \[m\].
    pub x0_m: f64,
    /// World y of the point at station 0 \[m\].
    pub y0_m: f64,
    /// Direction \[rad\] from world +x.
    pub heading_rad: f64,
}

impl Line {
    /// The world x axis (y = 0, heading 0).
    pub const X_AXIS: Line = Line {
        x0_m: 0.0,
        y0_m: 0.0,
        heading_rad: 0.0,
    };
}

/// A circle entered at a point with a given heading; radius signed, positive turning left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// World x of the point at station 0 \[m\].
    pub x0_m: f64,
    /// World y of the point at station 0 \[m\].
    pub y0_m: f64,
    /// Tangent direction at station 0 \[rad\].
    pub heading0_rad: f64,
    /// Signed radius \[m\]: > 0 turns left (centre on the +y side), < 0 turns right.
    pub radius_m: f64,
}

impl Circle {
    /// A circle through the origin, tangent to world +x, of signed radius `radius_m` \[m\].
    pub fn from_origin(radius_m: f64) -> Self {
        Self {
            x0_m: 0.0,
            y0_m: 0.0,
            heading0_rad: 0.0,
            radius_m,
        }
    }

    /// World position of the centre \[m\].
    pub fn centre_m(&self) -> (f64, f64) {
        let (s, c) = self.heading0_rad.sin_cos();
        (self.x0_m - self.radius_m * s, self.y0_m + self.radius_m * c)
    }
}

/// `atanh(0.9)`: the tanh argument at which a transition has covered 95 % of its offset
/// (from −0.9 to +0.9 is the 5 %…95 % span that defines the transition length).
pub const TANH_95: f64 = 1.472_219_489_583_220_3;

/// Largest value of |d²/dz² tanh z| = 4 / (3√3), reached where tanh z = ±1/√3.
pub const TANH_PEAK_SECOND_DERIVATIVE: f64 = 0.769_800_358_919_501;

/// The smooth double lane change: two tanh-shaped lateral transitions of the same offset,
/// out and back (SPEC §7, "a documented smooth reference path").
///
/// ```text
/// y(x) = (w/2) [ tanh(a (x − c1)) − tanh(a (x − c2)) ]
/// a  = 2 atanh(0.9) / L            (L: 5 %…95 % length of one transition)
/// c1 = x_start + L/2,   c2 = c1 + L + hold
/// ```
///
/// For one transition y'' peaks at (w/2) a² · 4/(3√3), so at speed u the reference lateral
/// acceleration u²κ peaks at about
///
/// ```text
/// a_y,peak ≈ u² (|w|/2) a² 4/(3√3)   ⇔   L = 2 atanh(0.9) · sqrt( u² (|w|/2) 4/(3√3) / a_y,peak )
/// ```
///
/// (small-slope form; the exact curvature y''/(1+y'²)^{3/2} is slightly lower, see
/// [`SmoothDlc::peak_lateral_accel_mps2`]). The issue asks for a peak of 0.6–0.8 μg: feasible,
/// but demanding for the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothDlc {
    /// World x where the first transition has covered 5 % of its offset \[m\].
    pub start_x_m: f64,
    /// Signed lateral offset w \[m\]: > 0 moves left first.
    pub lateral_offset_m: f64,
    /// Length L of each transition from 5 % to 95 % of the offset \[m\].
    pub transition_length_m: f64,
    /// Distance between the 95 % point of the first transition and the 95 % point (counted
    /// from the far side, i.e. 5 % of the return) of the second \[m\].
    pub hold_length_m: f64,
}

impl SmoothDlc {
    /// The transition length L \[m\] for which one tanh transition of offset `w` \[m\] gives a
    /// reference peak lateral acceleration `ay_mps2` \[m/s²\] at speed `u_mps` \[m/s\] (the
    /// small-slope formula above). Returns `None` for non-positive or non-finite inputs.
    pub fn transition_length_for_peak_ay(w_m: f64, u_mps: f64, ay_mps2: f64) -> Option<f64> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(w_m.abs()) && ok(u_mps) && ok(ay_mps2)) {
            return None;
        }
        let a = (ay_mps2 / (u_mps * u_mps * 0.5 * w_m.abs() * TANH_PEAK_SECOND_DERIVATIVE)).sqrt();
        Some(2.0 * TANH_95 / a)
    }

    /// Shape parameter a \[1/m\] of the tanh.
    pub fn shape_per_m(&self) -> f64 {
        2.0 * TANH_95 / self.transition_length_m
    }

    /// Centres (c1, c2) of the two transitions \[m\].
    pub fn centres_m(&self) -> (f64, f64) {
        let c1 = self.start_x_m + 0.5 * self.transition_length_m;
        (c1, c1 + self.transition_length_m + self.hold_length_m)
    }

    /// World x where the return transition has covered 95 % \[m\]: the end of the maneuver.
    pub fn end_x_m(&self) -> f64 {
        self.centres_m().1 + 0.5 * self.transition_length_m
    }

    /// Small-slope peak reference lateral acceleration at speed `u_mps` \[m/s²\]: the closed
    /// form u² (|w|/2) a² 4/(3√3) of one transition.
    pub fn nominal_peak_lateral_accel_mps2(&self, u_mps: f64) -> f64 {
        let a = self.shape_per_m();
        u_mps * u_mps * 0.5 * self.lateral_offset_m.abs() * a * a * TANH_PEAK_SECOND_DERIVATIVE
    }

    /// Peak of u²|κ(x)| over the whole path at speed `u_mps` \[m/s²\], with the exact curvature
    /// of both transitions (found on a dense grid, then refined by golden-section search).
    pub fn peak_lateral_accel_mps2(&self, u_mps: f64) -> f64 {
        let l = self.transition_length_m;
        let x0 = self.start_x_m - l;
        let x1 = self.end_x_m() + l;
        peak_abs(|x| graph_curvature(self.y_derivs(x)), x0, x1, 4000) * u_mps * u_mps
    }

    /// y(x) \[m\] alone: the first value of `y_derivs`, to the bit.
    fn y_at(&self, x: f64) -> f64 {
        match self.one_exp_form() {
            Some(f) => f.y(x),
            None => self.y_derivs_tanh(x).0,
        }
    }

    /// y, dy/dx, d²y/dx² at world x.
    fn y_derivs(&self, x: f64) -> (f64, f64, f64) {
        match self.one_exp_form() {
            Some(f) => f.derivs(x),
            None => self.y_derivs_tanh(x),
        }
    }

    /// The constants of [`OneExpDlc`]; `None` for D ≥ [`MAX_ONE_EXP_D`] (a hold some 70
    /// transition lengths long) or a degenerate path.
    fn one_exp_form(&self) -> Option<OneExpDlc> {
        let a = self.shape_per_m();
        let (c1, c2) = self.centres_m();
        let d = a * (c2 - c1);
        if !(d.is_finite() && d > 0.0 && d < MAX_ONE_EXP_D && a.is_finite()) {
            return None;
        }
        let big_e = (-d).exp();
        let h = 0.5 * self.lateral_offset_m;
        Some(OneExpDlc {
            a,
            c_sum: c1 + c2,
            big_e,
            k: 2.0 * h * (1.0 - big_e * big_e),
        })
    }

    /// y, y', y'' straight from the two tanh of the definition (the fallback of
    /// [`SmoothDlc::one_exp_form`], and the reference its tests compare with).
    fn y_derivs_tanh(&self, x: f64) -> (f64, f64, f64) {
        let a = self.shape_per_m();
        let (c1, c2) = self.centres_m();
        let h = 0.5 * self.lateral_offset_m;
        let t1 = (a * (x - c1)).tanh();
        let t2 = (a * (x - c2)).tanh();
        let d1 = a * (1.0 - t1 * t1);
        let d2 = a * (1.0 - t2 * t2);
        let dd1 = -2.0 * a * t1 * d1;
        let dd2 = -2.0 * a * t2 * d2;
        (h * (t1 - t2), h * (d1 - d2), h * (dd1 - dd2))
    }
}

/// Largest D = a (c2 − c1) the one-exponential form is used for \[–\]: its error grows as
/// about D·ε·|w| (S carries the rounding of D near the transitions), 1e-14 of |w| at 200,
/// and P² in y'' leaves the normal range past D ≈ 354. Longer holds take the tanh form.
const MAX_ONE_EXP_D: f64 = 200.0;

/// The smooth double lane change y(x) = h [tanh A − tanh B], A = a (x − c1), B = a (x − c2),
/// h = w/2, written with one exponential per point: tanh A − tanh B = sinh D / (cosh A cosh B)
/// and 2 cosh A cosh B = cosh S + cosh D, with D = A − B = a (c2 − c1) > 0 (a constant) and
/// S = A + B = a (2x − c1 − c2). With e = exp(−|S|), E = exp(−D), P = (e + E)(1 + e E) and
/// σ = sign S:
///
/// ```text
/// y   =  2 h (1 − E²) e / P
/// y'  = −4 a h σ E (1 − E²)(1 − e²) e / P²
/// y'' = −8 a² h (1 − E²) E e [(1 + e²) P − 2 E (1 − e²)²] / P³
/// ```
///
/// The same path to within rounding (about D·ε·|w|, below 1e-14 of |w| up to
/// [`MAX_ONE_EXP_D`]; the tests compare it with the tanh form), for one `exp` per point
/// besides E where the tanh form takes two `tanh`, and without the tanh form's cancellation
/// in the tails, where both tanh round to ±1.
#[derive(Clone, Copy, Debug)]
struct OneExpDlc {
    /// a \[1/m\].
    a: f64,
    /// c1 + c2 \[m\].
    c_sum: f64,
    /// E = exp(−D) \[–\].
    big_e: f64,
    /// 2 h (1 − E²) \[m\].
    k: f64,
}

impl OneExpDlc {
    /// e, P and σ at world x.
    #[inline(always)]
    fn parts(&self, x: f64) -> (f64, f64, f64) {
        let s = self.a * (2.0 * x - self.c_sum);
        let e = (-s.abs()).exp();
        let p = (e + self.big_e) * (1.0 + e * self.big_e);
        (e, p, if s < 0.0 { -1.0 } else { 1.0 })
    }

    /// y at world x \[m\] (the first value of [`OneExpDlc::derivs`], to the bit).
    #[inline(always)]
    fn y(&self, x: f64) -> f64 {
        let (e, p, _) = self.parts(x);
        self.k * e / p
    }

    /// y, y', y'' at world x.
    fn derivs(&self, x: f64) -> (f64, f64, f64) {
        let (e, p, sigma) = self.parts(x);
        let big_e = self.big_e;
        let one_m_e2 = 1.0 - e * e;
        let y = self.k * e / p;
        // k = 2h(1 − E²): y' = −2 a σ E (1 − e²) y / P, y'' from the same y.
        let d1 = -2.0 * self.a * sigma * big_e * one_m_e2 * y / p;
        let d2 = -4.0
            * self.a
            * self.a
            * big_e
            * y
            * ((1.0 + e * e) * p - 2.0 * big_e * one_m_e2 * one_m_e2)
            / (p * p);
        (y, d1, d2)
    }
}

/// Which boundary of a lane a cone marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The +y boundary (left in the direction of travel).
    Left,
    /// The −y boundary.
    Right,
}

impl Side {
    /// `"L"` or `"R"`.
    pub fn letter(self) -> &'static str {
        match self {
            Side::Left => "L",
            Side::Right => "R",
        }
    }
}

/// One cone of a lane boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// World x \[m\].
    pub x_m: f64,
    /// World y \[m\].
    pub y_m: f64,
    /// ISO 3888-1 section the cone bounds: 1 (entry lane), 3 (offset lane) or 5 (exit lane,
    /// which here also covers the standard's section 6).
    pub section: u8,
    /// Which boundary of that lane.
    pub side: Side,
}

/// A lane of the ISO 3888-1 course: x span and the y of its two boundaries \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gate {
    /// ISO 3888-1 section number (1, 3 or 5).
    pub section: u8,
    /// World x of the lane entry \[m\].
    pub x_start_m: f64,
    /// World x of the lane exit \[m\].
    pub x_end_m: f64,
    /// World y of the right (−y) boundary \[m\].
    pub y_right_m: f64,
    /// World y of the left (+y) boundary \[m\].
    pub y_left_m: f64,
}

impl Gate {
    /// World y of the lane centre \[m\].
    pub fn centre_y_m(&self) -> f64 {
        0.5 * (self.y_left_m + self.y_right_m)
    }
}

/// ISO 3888-1 section lengths \[m\]: 1 entry lane, 2 lane change, 3 offset lane, 4 lane change
/// back, 5 exit lane, 6 exit lane continued (the standard's layout).
pub const ISO3888_SECTION_LENGTHS_M: [f64; 6] = [15.0, 30.0, 25.0, 25.0, 15.0, 15.0];

/// The ISO 3888-1 double-lane-change course, scaled by the vehicle width b as the standard
/// does: lane widths 1.1·b + 0.25 (section 1), 1.2·b + 0.25 (section 3) and 1.3·b + 0.25
/// (sections 5–6); sections 15, 30, 25, 25, 15 and 15 m long; the offset lane is shifted by
/// `lane_offset_m` (3.5 m in the standard), measured here between the right-hand boundaries
/// of sections 1 and 3 for a left-first course; the exit lane shares its right-hand
/// boundary with the entry lane. A right-first course is the mirror image (y → −y).
///
/// The standard is written for passenger cars; with a 12.5 m, 3.4 m wide vehicle its 30 m
/// and 25 m transitions are short, which is why the maneuver is run at lower speeds.
///
/// The reference centreline follows the lane centres and changes lanes across the whole of
/// sections 2 and 4 with a quintic smoothstep (continuous y, y', y'').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso3888Layout {
    /// Overall vehicle width b \[m\].
    pub vehicle_width_m: f64,
    /// World x of the entry of section 1 \[m\].
    pub start_x_m: f64,
    /// Lateral offset between the right-hand boundaries of sections 1 and 3 \[m\] (3.5).
    pub lane_offset_m: f64,
    /// `true`: the offset lane is to the left (+y).
    pub first_turn_left: bool,
    /// Largest spacing of the cones along a lane boundary \[m\]; cones stand at both ends of
    /// every lane and evenly between.
    pub cone_spacing_m: f64,
    /// Radius of a cone's base \[m\], used by the hit check.
    pub cone_radius_m: f64,
}

impl Iso3888Layout {
    /// The standard's layout for vehicle width `vehicle_width_m` \[m\] starting at world x
    /// `start_x_m` \[m\], left first, offset 3.5 m, cones at most 2.5 m apart, base radius
    /// 0.15 m (a 750 mm traffic cone).
    pub fn standard(vehicle_width_m: f64, start_x_m: f64) -> Self {
        Self {
            vehicle_width_m,
            start_x_m,
            lane_offset_m: 3.5,
            first_turn_left: true,
            cone_spacing_m: 2.5,
            cone_radius_m: 0.15,
        }
    }

    /// Lane widths \[m\] of sections 1, 3 and 5: 1.1·b + 0.25, 1.2·b + 0.25, 1.3·b + 0.25.
    pub fn lane_widths_m(&self) -> [f64; 3] {
        let b = self.vehicle_width_m;
        [1.1 * b + 0.25, 1.2 * b + 0.25, 1.3 * b + 0.25]
    }

    /// World x of the boundaries between sections: entry of 1, …, exit of 6 (7 values) \[m\].
    pub fn section_bounds_m(&self) -> [f64; 7] {
        let mut out = [self.start_x_m; 7];
        for i in 0..6 {
            out[i + 1] = out[i] + ISO3888_SECTION_LENGTHS_M[i];
        }
        out
    }

    /// World x of the end of the course (exit of section 6) \[m\].
    pub fn end_x_m(&self) -> f64 {
        self.section_bounds_m()[6]
    }

    /// The three lanes (sections 1, 3 and 5–6).
    pub fn gates(&self) -> [Gate; 3] {
        let [wa, wb, wc] = self.lane_widths_m();
        let x = self.section_bounds_m();
        let s = if self.first_turn_left { 1.0 } else { -1.0 };
        // Left-first geometry, then mirrored: the right boundary of lane 1 is −wa/2.
        let lanes = [
            (1u8, x[0], x[1], -0.5 * wa, 0.5 * wa),
            (
                3,
                x[2],
                x[3],
                -0.5 * wa + self.lane_offset_m,
                -0.5 * wa + self.lane_offset_m + wb,
            ),
            (5, x[4], x[6], -0.5 * wa, -0.5 * wa + wc),
        ];
        lanes.map(|(section, x0, x1, yr, yl)| {
            let (a, b) = (s * yr, s * yl);
            Gate {
                section,
                x_start_m: x0,
                x_end_m: x1,
                y_right_m: a.min(b),
                y_left_m: a.max(b),
            }
        })
    }

    /// All cones, lane by lane, right boundary then left.
    pub fn cones(&self) -> Vec<Cone> {
        let spacing = if self.cone_spacing_m.is_finite() && self.cone_spacing_m > 0.0 {
            self.cone_spacing_m
        } else {
            ISO3888_SECTION_LENGTHS_M[0]
        };
        let mut out = Vec::new();
        for g in self.gates() {
            let len = g.x_end_m - g.x_start_m;
            // At most a few hundred cones even for silly spacings.
            let n = ((len / spacing).ceil() as usize).clamp(1, 400);
            for (side, y) in [(Side::Right, g.y_right_m), (Side::Left, g.y_left_m)] {
                for k in 0..=n {
                    out.push(Cone {
                        x_m: g.x_start_m + len * k as f64 / n as f64,
                        y_m: y,
                        section: g.section,
                        side,
                    });
                }
            }
        }
        out
    }

    /// y, dy/dx, d²y/dx² of the reference centreline at world x.
    fn y_derivs(&self, x: f64) -> (f64, f64, f64) {
        let g = self.gates();
        let b = self.section_bounds_m();
        let (ya, yb, yc) = (g[0].centre_y_m(), g[1].centre_y_m(), g[2].centre_y_m());
        let blend = |x0: f64, x1: f64, y0: f64, y1: f64| {
            let l = x1 - x0;
            let (s, ds, dds) = smoothstep5((x - x0) / l);
            (
                y0 + (y1 - y0) * s,
                (y1 - y0) * ds / l,
                (y1 - y0) * dds / (l * l),
            )
        };
        if x <= b[2] {
            blend(b[1], b[2], ya, yb)
        } else {
            blend(b[3], b[4], yb, yc)
        }
    }
}

/// Quintic smoothstep s(ξ) = 10ξ³ − 15ξ⁴ + 6ξ⁵ on \[0, 1\] (clamped outside) and its first two
/// derivatives with respect to ξ.
fn smoothstep5(xi: f64) -> (f64, f64, f64) {
    if xi <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if xi >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let x2 = xi * xi;
    (
        x2 * xi * (10.0 - 15.0 * xi + 6.0 * x2),
        30.0 * x2 * (1.0 - xi) * (1.0 - xi),
        60.0 * xi * (1.0 - xi) * (1.0 - 2.0 * xi),
    )
}

/// Curvature of a graph y(x) from (y, y', y'').
fn graph_curvature((_, d, dd): (f64, f64, f64)) -> f64 {
    dd / (1.0 + d * d).powf(1.5)
}

/// Largest |f| on \[x0, x1\]: a grid of `n` intervals, then golden-section refinement around
/// the best grid point.
fn peak_abs(f: impl Fn(f64) -> f64, x0: f64, x1: f64, n: usize) -> f64 {
    let h = (x1 - x0) / n as f64;
    let (mut best_x, mut best) = (x0, f(x0).abs());
    for i in 1..=n {
        let x = x0 + h * i as f64;
        let v = f(x).abs();
        if v > best {
            best = v;
            best_x = x;
        }
    }
    let (mut a, mut b) = (best_x - h, best_x + h);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c).abs() > f(d).abs() {
            b = d;
        } else {
            a = c;
        }
    }
    best.max(f(0.5 * (a + b)).abs())
}

/// A reference path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Path {
    /// A straight line.
    Line(Line),
    /// A circle.
    Circle(Circle),
    /// The smooth tanh double lane change (graph path, station = world x).
    SmoothDlc(SmoothDlc),
    /// The centreline of the ISO 3888-1 course (graph path, station = world x).
    Iso3888(Iso3888Layout),
}

impl Path {
    /// The path point at station `station_m` \[m\].
    pub fn point_at(&self, station_m: f64) -> PathPoint {
        match self {
            Path::Line(l) => {
                let (s, c) = l.heading_rad.sin_cos();
                PathPoint {
                    station_m,
                    x_m: l.x0_m + station_m * c,
                    y_m: l.y0_m + station_m * s,
                    heading_rad: l.heading_rad,
                    curvature_per_m: 0.0,
                }
            }
            Path::Circle(c) => {
                let (cx, cy) = c.centre_m();
                let heading = c.heading0_rad + station_m / c.radius_m;
                let (s, co) = heading.sin_cos();
                PathPoint {
                    station_m,
                    x_m: cx + c.radius_m * s,
                    y_m: cy - c.radius_m * co,
                    heading_rad: heading,
                    curvature_per_m: 1.0 / c.radius_m,
                }
            }
            Path::SmoothDlc(p) => graph_point(station_m, p.y_derivs(station_m)),
            Path::Iso3888(p) => graph_point(station_m, p.y_derivs(station_m)),
        }
    }

    /// The world position (x, y) \[m\] at station `station_m` \[m\]: [`Path::point_at`]
    /// without the heading and curvature (cheaper where only the position is needed).
    pub fn position_at(&self, station_m: f64) -> (f64, f64) {
        match self {
            Path::SmoothDlc(p) => (station_m, p.y_at(station_m)),
            _ => {
                let p = self.point_at(station_m);
                (p.x_m, p.y_m)
            }
        }
    }

    /// Station per unit length along the path's tangent at `p` \[–\]: 1 for paths whose
    /// station is the arc length (lines, circles), cos θ for graph paths whose station is
    /// world x (the smooth lane change, the ISO 3888-1 course).
    pub fn station_per_tangent_length(&self, p: PathPoint) -> f64 {
        match self {
            Path::Line(_) | Path::Circle(_) => 1.0,
            Path::SmoothDlc(_) | Path::Iso3888(_) => p.heading_rad.cos(),
        }
    }

    /// The path point nearest to world point (`x_m`, `y_m`) and the signed lateral distance.
    ///
    /// Graph paths are solved by Newton's method on the distance from the point, starting at
    /// the point's own x; for the paths here (curvature radius ≫ distance from the path)
    /// it converges in a few steps.
    pub fn project(&self, x_m: f64, y_m: f64) -> Projection {
        match self {
            Path::Line(l) => {
                let (s, c) = l.heading_rad.sin_cos();
                let (dx, dy) = (x_m - l.x0_m, y_m - l.y0_m);
                Projection {
                    point: self.point_at(dx * c + dy * s),
                    lateral_error_m: -dx * s + dy * c,
                }
            }
            Path::Circle(c) => {
                let (cx, cy) = c.centre_m();
                let (dx, dy) = (x_m - cx, y_m - cy);
                let d = dx.hypot(dy);
                let sign = c.radius_m.signum();
                // Heading of the circle at the point's polar angle: ±90° from the radius.
                let heading = if d > 0.0 {
                    dy.atan2(dx) + sign * 0.5 * PI
                } else {
                    c.heading0_rad
                };
                let turned = wrap_0_2pi(sign * (heading - c.heading0_rad));
                let station = turned * c.radius_m.abs();
                Projection {
                    point: self.point_at(station),
                    lateral_error_m: sign * (c.radius_m.abs() - d),
                }
            }
            Path::SmoothDlc(_) => self.sampler().project(x_m, y_m),
            Path::Iso3888(p) => project_graph(|x| p.y_derivs(x), x_m, y_m),
        }
    }

    /// The path with what every point of it needs worked out once ([`PathSampler`]): for a
    /// caller that reads it at many stations, such as the preview driver (about 40 points
    /// and one projection per decision).
    pub fn sampler(&self) -> PathSampler {
        PathSampler {
            path: *self,
            dlc: match self {
                Path::SmoothDlc(p) => p.one_exp_form(),
                _ => None,
            },
        }
    }
}

/// A [`Path`] with the constants of its points worked out once ([`Path::sampler`]): its
/// positions and projections are those of the path, to the bit.
#[derive(Clone, Copy, Debug)]
pub struct PathSampler {
    path: Path,
    /// The one-exponential form's constants, for a smooth lane change that has one.
    dlc: Option<OneExpDlc>,
}

impl PathSampler {
    /// The path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// [`Path::position_at`] \[m\].
    #[inline]
    pub fn position_at(&self, station_m: f64) -> (f64, f64) {
        match &self.dlc {
            Some(f) => (station_m, f.y(station_m)),
            None => self.path.position_at(station_m),
        }
    }

    /// [`Path::project`].
    pub fn project(&self, x_m: f64, y_m: f64) -> Projection {
        match (&self.path, &self.dlc) {
            (Path::SmoothDlc(_), Some(f)) => project_graph(|x| f.derivs(x), x_m, y_m),
            (Path::SmoothDlc(p), None) => project_graph(|x| p.y_derivs_tanh(x), x_m, y_m),
            (path, _) => path.project(x_m, y_m),
        }
    }
}

fn wrap_0_2pi(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r.is_finite() {
        r
    } else {
        0.0
    }
}

fn graph_point(x: f64, (y, d, dd): (f64, f64, f64)) -> PathPoint {
    PathPoint {
        station_m: x,
        x_m: x,
        y_m: y,
        heading_rad: d.atan(),
        curvature_per_m: graph_curvature((y, d, dd)),
    }
}

fn project_graph(f: impl Fn(f64) -> (f64, f64, f64), px: f64, py: f64) -> Projection {
    let mut x = if px.is_finite() { px } else { 0.0 };
    for _ in 0..8 {
        let (y, d, dd) = f(x);
        // g = d/dx of half the squared distance; its root is the foot point.
        let g = (x - px) + (y - py) * d;
        let dg = 1.0 + d * d + (y - py) * dd;
        // Far from the path the Hessian can turn negative: fall back to a gradient step.
        let step = if dg > 0.1 { g / dg } else { g };
        let step = step.clamp(-5.0, 5.0);
        x -= step;
        if step.abs() < 1e-10 {
            break;
        }
    }
    let point = graph_point(x, f(x));
    let (s, c) = point.heading_rad.sin_cos();
    Projection {
        point,
        lateral_error_m: -(px - point.x_m) * s + (py - point.y_m) * c,
    }
}

/// The vehicle body seen from above as a rectangle fixed to the reference point of the
/// trajectory (usually the centre of mass), aligned with the heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyRect {
    /// Overall length \[m\].
    pub length_m: f64,
    /// Overall width \[m\].
    pub width_m: f64,
    /// Distance from the reference point forward to the front face \[m\].
    pub front_m: f64,
}

impl BodyRect {
    /// A body of `length_m` × `width_m` \[m\] whose front face is `front_overhang_m` \[m\] ahead
    /// of the first axle, with the reference point `reference_behind_first_axle_m` \[m\]
    /// behind the first axle.
    pub fn new(
        length_m: f64,
        width_m: f64,
        front_overhang_m: f64,
        reference_behind_first_axle_m: f64,
    ) -> Self {
        Self {
            length_m,
            width_m,
            front_m: front_overhang_m + reference_behind_first_axle_m,
        }
    }

    /// World positions of the four corners at `pose`: front-left, front-right, rear-right,
    /// rear-left \[m\].
    pub fn corners(&self, pose: &Pose) -> [(f64, f64); 4] {
        let (s, c) = pose.psi_rad.sin_cos();
        let rear = self.front_m - self.length_m;
        let hw = 0.5 * self.width_m;
        [
            (self.front_m, hw),
            (self.front_m, -hw),
            (rear, -hw),
            (rear, hw),
        ]
        .map(|(bx, by)| (pose.x_m + bx * c - by * s, pose.y_m + bx * s + by * c))
    }

    /// Whether a disc of radius `r_m` at world (`x_m`, `y_m`) overlaps the body at `pose`
    /// (the rectangle grown by `r_m` on every side: conservative by at most 0.41·r at the
    /// corners).
    pub fn touches(&self, pose: &Pose, x_m: f64, y_m: f64, r_m: f64) -> bool {
        let (s, c) = pose.psi_rad.sin_cos();
        let (dx, dy) = (x_m - pose.x_m, y_m - pose.y_m);
        let bx = dx * c + dy * s;
        let by = -dx * s + dy * c;
        bx <= self.front_m + r_m
            && bx >= self.front_m - self.length_m - r_m
            && by.abs() <= 0.5 * self.width_m + r_m
    }
}

/// A cone struck by the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConeHit {
    /// Index of the cone in the list passed to [`cones_hit`].
    pub cone: usize,
    /// The first trajectory sample at which it was struck.
    pub sample: usize,
}

/// The cones a vehicle body would strike along `trajectory` (poses of the body's reference
/// point, in time order). A cone of base radius `cone_radius_m` \[m\] counts as hit when its
/// base overlaps the body rectangle (corners and edges alike) at a sample or at a pose
/// interpolated between two samples (so that a body sweeping between samples is not
/// missed). Each cone is reported once, at its first hit; the result is ordered by
/// cone index.
pub fn cones_hit(
    cones: &[Cone],
    body: &BodyRect,
    trajectory: &[Pose],
    cone_radius_m: f64,
) -> Vec<ConeHit> {
    let r = if cone_radius_m.is_finite() {
        cone_radius_m.max(0.0)
    } else {
        0.0
    };
    let reach =
        body.front_m.abs().max((body.length_m - body.front_m).abs()) + 0.5 * body.width_m.abs() + r;
    let mut first: Vec<Option<usize>> = vec![None; cones.len()];
    // Between samples the body is also tested at interpolated poses no farther apart than
    // max(2r, 0.1 m), so that a fast body cannot jump over a cone.
    let max_gap = (2.0 * r).max(0.1);
    let mut previous: Option<Pose> = None;
    for (k, pose) in trajectory.iter().enumerate() {
        let prev = previous.unwrap_or(*pose);
        let moved = (pose.x_m - prev.x_m).hypot(pose.y_m - prev.y_m);
        let turned = (pose.psi_rad - prev.psi_rad).abs() * reach;
        let sub = if moved.is_finite() && turned.is_finite() {
            (((moved.max(turned)) / max_gap).ceil() as usize).clamp(1, 10_000)
        } else {
            1
        };
        for (i, cone) in cones.iter().enumerate() {
            if first[i].is_some() {
                continue;
            }
            // Cheap reject: the cone is farther than the body can reach, even sweeping.
            let far = (cone.x_m - pose.x_m).abs().max((cone.y_m - pose.y_m).abs());
            if far > reach + moved {
                continue;
            }
            let hit = (1..=sub).any(|j| {
                let w = j as f64 / sub as f64;
                let p = Pose {
                    x_m: prev.x_m + w * (pose.x_m - prev.x_m),
                    y_m: prev.y_m + w * (pose.y_m - prev.y_m),
                    psi_rad: prev.psi_rad + w * (pose.psi_rad - prev.psi_rad),
                };
                body.touches(&p, cone.x_m, cone.y_m, r)
            });
            if hit {
                first[i] = Some(k);
            }
        }
        previous = Some(*pose);
    }
    first
        .iter()
        .enumerate()
        .filter_map(|(cone, s)| s.map(|sample| ConeHit { cone, sample }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dlc() -> SmoothDlc {
        SmoothDlc {
            start_x_m: 50.0,
            lateral_offset_m: 3.5,
            transition_length_m: 45.0,
            hold_length_m: 25.0,
        }
    }

    #[test]
    fn dlc_reaches_its_offset_and_returns() {
        let p = Path::SmoothDlc(dlc());
        let (c1, c2) = dlc().centres_m();
        let mid = 0.5 * (c1 + c2);
        // The tanh tails overlap: over a 25 m hold the plateau reaches 98 % of w.
        assert!((p.point_at(mid).y_m - 3.5).abs() < 0.1);
        assert!(p.point_at(0.0).y_m.abs() < 1e-3);
        assert!(p.point_at(dlc().end_x_m() + 100.0).y_m.abs() < 1e-3);
        // 5 % point where the definition puts it (the return is still far away).
        assert!((p.point_at(50.0).y_m / 3.5 - 0.05).abs() < 1e-3);
    }

    /// The one-exponential form is the tanh definition to within rounding, for y, y' and
    /// y'' over the whole course and far beyond, for the shipped lane change's shape and for
    /// short and long transitions and holds, either direction.
    #[test]
    fn the_one_exponential_form_is_the_tanh_form() {
        let shapes = [
            dlc(),
            SmoothDlc {
                start_x_m: 100.0,
                lateral_offset_m: 3.5,
                transition_length_m: 46.3,
                hold_length_m: 30.0,
            },
            SmoothDlc {
                start_x_m: -20.0,
                lateral_offset_m: -2.0,
                transition_length_m: 5.0,
                hold_length_m: 0.0,
            },
            SmoothDlc {
                start_x_m: 0.0,
                lateral_offset_m: 1.0,
                transition_length_m: 200.0,
                hold_length_m: 2000.0,
            },
            // D = 195, just inside the form's limit.
            SmoothDlc {
                start_x_m: 0.0,
                lateral_offset_m: 3.5,
                transition_length_m: 5.0,
                hold_length_m: 5.0 * 195.0 / (2.0 * TANH_95) - 5.0,
            },
        ];
        for d in shapes {
            let w = d.lateral_offset_m.abs();
            let a = d.shape_per_m();
            assert!(d.one_exp_form().is_some(), "{d:?}");
            for k in 0..20_000 {
                let x = d.start_x_m - 500.0 + 0.173 * k as f64;
                let (y, d1, d2) = d.y_derivs(x);
                let (ty, td1, td2) = d.y_derivs_tanh(x);
                assert!((y - ty).abs() <= 1e-14 * w, "{d:?} y at {x}: {y} vs {ty}");
                assert!(
                    (d1 - td1).abs() <= 2e-14 * w * a,
                    "{d:?} y' at {x}: {d1} vs {td1}"
                );
                assert!(
                    (d2 - td2).abs() <= 4e-14 * w * a * a,
                    "{d:?} y'' at {x}: {d2} vs {td2}"
                );
                assert_eq!(d.y_at(x).to_bits(), y.to_bits(), "y_at is y_derivs' y");
            }
        }
        // Holds long enough that D passes the limit take the tanh form, which stays finite
        // where P² in y'' would leave the normal range (D past about 354).
        for hold_length_m in [700.0, 1300.0, 1e6] {
            let long = SmoothDlc {
                transition_length_m: 5.0,
                hold_length_m,
                ..dlc()
            };
            assert!(long.one_exp_form().is_none(), "{long:?}");
            // Bounds of the definition: |y| ≤ |w|, |y'| ≤ a|w|/2, |y''| ≤ a²|w|·4/(3√3)/2.
            let (w, a) = (long.lateral_offset_m.abs(), long.shape_per_m());
            let peak = TANH_PEAK_SECOND_DERIVATIVE * (1.0 + 1e-12);
            for k in 0..2000 {
                let x = 40.0 + 0.37 * k as f64;
                let (y, d1, d2) = long.y_derivs(x);
                assert!(y.is_finite() && y.abs() <= w, "{x}: {y}");
                assert!(
                    d1.is_finite() && d1.abs() <= 0.5 * a * w * (1.0 + 1e-12),
                    "{x}: {d1}"
                );
                assert!(
                    d2.is_finite() && d2.abs() <= 0.5 * a * a * w * peak,
                    "{x}: {d2}"
                );
            }
        }
    }

    #[test]
    fn the_sampler_reads_what_position_at_reads() {
        let paths = [
            Path::SmoothDlc(dlc()),
            Path::Circle(Circle::from_origin(-40.0)),
            Path::Iso3888(Iso3888Layout::standard(2.0, 10.0)),
        ];
        for p in paths {
            let sampler = p.sampler();
            for k in 0..400 {
                let s = -20.0 + 0.7 * k as f64;
                let (a, b) = (sampler.position_at(s), p.position_at(s));
                assert_eq!(
                    (a.0.to_bits(), a.1.to_bits()),
                    (b.0.to_bits(), b.1.to_bits())
                );
            }
        }
    }

    #[test]
    fn position_at_is_the_position_of_point_at() {
        let paths = [
            Path::SmoothDlc(dlc()),
            Path::Line(Line {
                y0_m: 1.0,
                heading_rad: 0.3,
                ..Line::X_AXIS
            }),
            Path::Circle(Circle::from_origin(-40.0)),
            Path::Iso3888(Iso3888Layout::standard(2.0, 10.0)),
        ];
        for p in paths {
            for k in 0..400 {
                let s = -20.0 + 0.7 * k as f64;
                let q = p.point_at(s);
                assert_eq!(p.position_at(s), (q.x_m, q.y_m), "{p:?} at {s}");
            }
        }
    }

    #[test]
    fn dlc_peak_ay_matches_numerical_second_derivative() {
        // Independent of the analytic derivatives: central differences on y(x) from
        // point_at, curvature from the finite-difference y' and y''.
        let d = dlc();
        let p = Path::SmoothDlc(d);
        let u = 80.0 / 3.6;
        let h = 0.01;
        let mut peak: f64 = 0.0;
        let mut x = 0.0;
        while x < d.end_x_m() + 50.0 {
            let y0 = p.point_at(x - h).y_m;
            let y1 = p.point_at(x).y_m;
            let y2 = p.point_at(x + h).y_m;
            let d1 = (y2 - y0) / (2.0 * h);
            let d2 = (y2 - 2.0 * y1 + y0) / (h * h);
            peak = peak.max(u * u * d2.abs() / (1.0 + d1 * d1).powf(1.5));
            x += 0.05;
        }
        let exact = d.peak_lateral_accel_mps2(u);
        assert!((exact - peak).abs() / peak < 2e-3, "{exact} vs {peak}");
        let nominal = d.nominal_peak_lateral_accel_mps2(u);
        assert!((nominal - peak).abs() / peak < 0.02, "{nominal} vs {peak}");
    }

    #[test]
    fn transition_length_gives_the_asked_peak() {
        let u = 80.0 / 3.6;
        let ay = 0.7 * 0.4 * 9.81;
        let l = SmoothDlc::transition_length_for_peak_ay(3.5, u, ay).unwrap();
        let d = SmoothDlc {
            transition_length_m: l,
            ..dlc()
        };
        let got = d.peak_lateral_accel_mps2(u);
        assert!((got / ay - 1.0).abs() < 0.02, "{got} vs {ay}");
        assert!(SmoothDlc::transition_length_for_peak_ay(3.5, -1.0, ay).is_none());
    }

    #[test]
    fn projection_is_perpendicular_and_signed() {
        let p = Path::SmoothDlc(dlc());
        for &(x, y) in &[(60.0, 2.0), (80.0, 0.5), (140.0, 4.0), (10.0, -1.0)] {
            let pr = p.project(x, y);
            let q = pr.point;
            // The offset vector is along the normal.
            let (s, c) = q.heading_rad.sin_cos();
            let along = (x - q.x_m) * c + (y - q.y_m) * s;
            assert!(along.abs() < 1e-6, "{along}");
            let dist = (x - q.x_m).hypot(y - q.y_m);
            assert!((dist - pr.lateral_error_m.abs()).abs() < 1e-9);
            assert_eq!(pr.lateral_error_m > 0.0, y > q.y_m);
        }
        let c = Path::Circle(Circle::from_origin(-20.0));
        let pr = c.project(0.0, 1.0);
        assert!((pr.lateral_error_m - 1.0).abs() < 1e-12);
        let pr = c.project(20.0, -20.0);
        assert!((pr.point.station_m - 0.5 * PI * 20.0).abs() < 1e-9);
        assert!(pr.lateral_error_m.abs() < 1e-9);
    }

    #[test]
    fn iso_lane_widths_and_offset() {
        let l = Iso3888Layout::standard(2.0, 10.0);
        let [a, b, c] = l.lane_widths_m();
        assert!((a - 2.45).abs() < 1e-12 && (b - 2.65).abs() < 1e-12 && (c - 2.85).abs() < 1e-12);
        let g = l.gates();
        assert!((g[1].y_right_m - g[0].y_right_m - 3.5).abs() < 1e-12);
        assert!((g[2].y_right_m - g[0].y_right_m).abs() < 1e-12);
        assert_eq!(l.end_x_m(), 135.0);
        let m = Iso3888Layout {
            first_turn_left: false,
            ..l
        };
        assert!((m.gates()[1].y_left_m + g[1].y_right_m).abs() < 1e-12);
        // The centreline runs through the lane centres.
        let p = Path::Iso3888(l);
        assert!((p.point_at(60.0).y_m - g[1].centre_y_m()).abs() < 1e-12);
        assert!((p.point_at(120.0).y_m - g[2].centre_y_m()).abs() < 1e-12);
    }

    fn drive(path: &Path, x0: f64, x1: f64, shift: f64) -> Vec<Pose> {
        let mut out = Vec::new();
        let mut x = x0;
        while x <= x1 {
            let q = path.point_at(x);
            out.push(Pose {
                x_m: x,
                y_m: q.y_m + shift,
                psi_rad: q.heading_rad,
            });
            x += 0.1;
        }
        out
    }

    #[test]
    fn cone_check_passes_the_middle_and_flags_a_cut() {
        // A short, narrow body so that the centreline itself is clean.
        let l = Iso3888Layout::standard(1.8, 0.0);
        let body = BodyRect::new(4.5, 1.8, 0.9, 1.5);
        let cones = l.cones();
        let path = Path::Iso3888(l);
        let clean = drive(&path, -20.0, l.end_x_m() + 10.0, 0.0);
        assert!(cones_hit(&cones, &body, &clean, l.cone_radius_m).is_empty());
        // The same path 0.6 m to the right: the right boundary of lane 1 is 1.115 m from
        // the centre, the body half width 0.9 m.
        let cut = drive(&path, -20.0, l.end_x_m() + 10.0, -0.6);
        let hits = cones_hit(&cones, &body, &cut, l.cone_radius_m);
        assert!(!hits.is_empty());
        assert!(hits.iter().all(|h| cones[h.cone].side == Side::Right));
        assert!(hits.iter().any(|h| cones[h.cone].section == 1));
    }

    #[test]
    fn fast_sweep_between_samples_is_caught() {
        let cones = [Cone {
            x_m: 10.0,
            y_m: 0.0,
            section: 1,
            side: Side::Left,
        }];
        let body = BodyRect {
            length_m: 1.0,
            width_m: 1.0,
            front_m: 0.5,
        };
        let traj = [
            Pose {
                x_m: 0.0,
                y_m: 0.0,
                psi_rad: 0.0,
            },
            Pose {
                x_m: 20.0,
                y_m: 0.0,
                psi_rad: 0.0,
            },
        ];
        assert_eq!(cones_hit(&cones, &body, &traj, 0.1).len(), 1);
    }
}
