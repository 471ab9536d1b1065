//! A small allocation-free Mamdani fuzzy engine for the feed-forward weight a (SPEC §4, paper
//! Table 1 and Figs. 6–7).
//!
//! Two inputs (the gain relation r12 \[–\] and the speed \[km/h\]), one output (a \[–\]).
//! AND = min, implication = min (clip), aggregation = max, centroid defuzzification. The
//! aggregate of clipped trapezoids is piecewise linear, so the centroid is integrated exactly:
//! every point where the aggregate can bend (set corners, clip points, crossings of two edges,
//! an edge meeting a clip level) is collected, and between two such points the aggregate is one
//! straight line whose area and first moment have closed forms.

/// Largest number of fuzzy sets per variable.
pub const MAX_SETS: usize = 7;

/// A trapezoidal membership function with corners a ≤ b ≤ c ≤ d (a triangle has b = c), in the
/// units of its variable. μ = 0 outside \[a, d\], 1 on \[b, c\], linear in between. A vertical edge
/// (a = b or c = d) is allowed: the set then starts or ends at full membership.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Membership {
    /// Left foot \[variable units\].
    pub a: f64,
    /// Left shoulder \[variable units\].
    pub b: f64,
    /// Right shoulder \[variable units\].
    pub c: f64,
    /// Right foot \[variable units\].
    pub d: f64,
}

impl Membership {
    /// A trapezoid with feet a, d and shoulders b, c \[variable units\].
    pub const fn trapezoid(a: f64, b: f64, c: f64, d: f64) -> Self {
        Self { a, b, c, d }
    }

    /// A triangle with feet a, c and peak b \[variable units\].
    pub const fn triangle(a: f64, b: f64, c: f64) -> Self {
        Self { a, b, c: b, d: c }
    }

    /// Membership degree μ(x) in \[0, 1\] at `x` \[variable units\].
    pub fn degree(&self, x: f64) -> f64 {
        if x < self.a || x > self.d {
            0.0
        } else if x < self.b {
            (x - self.a) / (self.b - self.a)
        } else if x <= self.c {
            1.0
        } else {
            (self.d - x) / (self.d - self.c)
        }
    }

    fn is_valid(&self) -> bool {
        [self.a, self.b, self.c, self.d]
            .iter()
            .all(|v| v.is_finite())
            && self.a <= self.b
            && self.b <= self.c
            && self.c <= self.d
            && self.a < self.d
    }

    /// Rising edge as μ = s·y + t on \[a, b\], if it is not vertical.
    fn rising(&self) -> Option<Edge> {
        (self.b > self.a).then(|| {
            let s = 1.0 / (self.b - self.a);
            Edge {
                s,
                t: -self.a * s,
                lo: self.a,
                hi: self.b,
            }
        })
    }

    /// Falling edge as μ = s·y + t on \[c, d\], if it is not vertical.
    fn falling(&self) -> Option<Edge> {
        (self.d > self.c).then(|| {
            let s = -1.0 / (self.d - self.c);
            Edge {
                s,
                t: -self.d * s,
                lo: self.c,
                hi: self.d,
            }
        })
    }
}

#[derive(Clone, Copy)]
struct Edge {
    s: f64,
    t: f64,
    lo: f64,
    hi: f64,
}

/// One fuzzy variable: its universe and up to [`MAX_SETS`] sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyVariable {
    /// Lower end of the universe \[variable units\]; inputs below it are clamped to it.
    pub min: f64,
    /// Upper end of the universe \[variable units\].
    pub max: f64,
    /// The sets; only the first `count` are used.
    pub sets: [Membership; MAX_SETS],
    /// Number of sets in use, 1..=[`MAX_SETS`].
    pub count: usize,
}

impl FuzzyVariable {
    /// A variable on \[min, max\] with the given sets (at most [`MAX_SETS`]; extra ones are
    /// dropped, and [`FuzzyConfig::validate`] then reports the table as inconsistent).
    pub fn new(min: f64, max: f64, sets: &[Membership]) -> Self {
        let mut stored = [Membership::triangle(0.0, 0.0, 0.0); MAX_SETS];
        let n = sets.len().min(MAX_SETS);
        stored[..n].copy_from_slice(&sets[..n]);
        Self {
            min,
            max,
            sets: stored,
            count: n,
        }
    }

    fn active(&self) -> &[Membership] {
        self.sets.get(..self.count).unwrap_or(&[])
    }

    fn clamp(&self, x: f64) -> f64 {
        if x.is_nan() {
            // A NaN cannot be placed; the universe's middle is the least committal reading.
            0.5 * (self.min + self.max)
        } else {
            x.clamp(self.min, self.max)
        }
    }

    fn is_valid(&self) -> bool {
        self.min.is_finite()
            && self.max.is_finite()
            && self.min < self.max
            && (1..=MAX_SETS).contains(&self.count)
            && self.active().iter().all(Membership::is_valid)
    }
}

/// Configuration of the weight-a fuzzy system: memberships and the rule table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyConfig {
    /// Input 1: the gain relation r12 \[–\] (SPEC §4: OS, EZ, SS on \[−1, 1\]).
    pub r12: FuzzyVariable,
    /// Input 2: the forward speed \[km/h\] (SPEC §4: LS, MS, HS on \[0, 120\]).
    pub speed_kmh: FuzzyVariable,
    /// Output: the weight a \[–\] (SPEC §4: ZR, SM, RS, MD, RB, BG on \[0, 1\]).
    pub weight: FuzzyVariable,
    /// `rules[i][j]` = index of the output set fired by speed set i AND r12 set j.
    pub rules: [[u8; MAX_SETS]; MAX_SETS],
    /// Output \[–\] used if no rule fires at all (possible only with a user table that leaves
    /// gaps in an input universe).
    pub fallback: f64,
}

impl Default for FuzzyConfig {
    /// The memberships and rule table of SPEC §4.
    fn default() -> Self {
        let r12 = FuzzyVariable::new(
            -1.0,
            1.0,
            &[
                Membership::trapezoid(-1.0, -1.0, -0.6, 0.0), // OS
                Membership::triangle(-0.5, 0.0, 0.5),         // EZ
                Membership::trapezoid(0.0, 0.6, 1.0, 1.0),    // SS
            ],
        );
        let speed = FuzzyVariable::new(
            0.0,
            120.0,
            &[
                Membership::trapezoid(0.0, 0.0, 15.0, 40.0),     // LS
                Membership::triangle(20.0, 50.0, 80.0),          // MS
                Membership::trapezoid(60.0, 85.0, 120.0, 120.0), // HS
            ],
        );
        let weight = FuzzyVariable::new(
            0.0,
            1.0,
            &[
                Membership::triangle(0.0, 0.0, 0.2), // ZR
                Membership::triangle(0.0, 0.2, 0.4), // SM
                Membership::triangle(0.2, 0.4, 0.6), // RS
                Membership::triangle(0.4, 0.6, 0.8), // MD
                Membership::triangle(0.6, 0.8, 1.0), // RB
                Membership::triangle(0.8, 1.0, 1.0), // BG
            ],
        );
        let mut rules = [[0u8; MAX_SETS]; MAX_SETS];
        // Table 1 (SPEC §4): rows LS, MS, HS; columns OS, EZ, SS.
        rules[0][..3].copy_from_slice(&[1, 2, 3]); // LS: SM RS MD
        rules[1][..3].copy_from_slice(&[2, 3, 4]); // MS: RS MD RB
        rules[2][..3].copy_from_slice(&[3, 4, 5]); // HS: MD RB BG
        Self {
            r12,
            speed_kmh: speed,
            weight,
            rules,
            fallback: 0.5,
        }
    }
}

impl FuzzyConfig {
    /// Whether every variable is well formed and every rule names an existing output set.
    pub fn validate(&self) -> bool {
        if !(self.r12.is_valid()
            && self.speed_kmh.is_valid()
            && self.weight.is_valid()
            && self.fallback.is_finite())
        {
            return false;
        }
        let (ni, nj, no) = (self.speed_kmh.count, self.r12.count, self.weight.count);
        self.rules
            .iter()
            .take(ni)
            .all(|row| row.iter().take(nj).all(|&o| (o as usize) < no))
    }
}

/// Largest number of candidate breakpoints of the aggregate: corners, clip points, edge–edge
/// crossings and edge–level meetings of up to [`MAX_SETS`] sets, plus the universe ends.
const MAX_BREAKS: usize =
    2 + 6 * MAX_SETS + 4 * MAX_SETS * (MAX_SETS - 1) / 2 + 2 * MAX_SETS * MAX_SETS;

/// The Mamdani engine. Holds a validated [`FuzzyConfig`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyEngine {
    config: FuzzyConfig,
}

impl FuzzyEngine {
    /// Builds the engine; `None` if the configuration fails [`FuzzyConfig::validate`].
    pub fn new(config: FuzzyConfig) -> Option<Self> {
        config.validate().then_some(Self { config })
    }

    /// The configuration in use.
    pub fn config(&self) -> &FuzzyConfig {
        &self.config
    }

    /// Firing strength of each output set for inputs r12 \[–\] and speed \[km/h\] (clamped to
    /// their universes): max over rules of min(μ_r12, μ_speed).
    pub fn firing(&self, r12: f64, speed_kmh: f64) -> [f64; MAX_SETS] {
        let c = &self.config;
        let x1 = c.r12.clamp(r12);
        let x2 = c.speed_kmh.clamp(speed_kmh);
        let mut w = [0.0f64; MAX_SETS];
        for (row, ms) in c.rules.iter().zip(c.speed_kmh.active()) {
            let mu2 = ms.degree(x2);
            if mu2 <= 0.0 {
                continue;
            }
            for (&out, mr) in row.iter().zip(c.r12.active()) {
                let fire = mu2.min(mr.degree(x1));
                if let Some(slot) = w.get_mut(out as usize) {
                    *slot = slot.max(fire);
                }
            }
        }
        w
    }

    /// The weight a \[–\] for r12 \[–\] and speed \[km/h\]: Mamdani inference with the exact
    /// centroid.
    pub fn evaluate(&self, r12: f64, speed_kmh: f64) -> f64 {
        let w = self.firing(r12, speed_kmh);
        self.centroid(&w)
    }

    /// Exact centroid \[output units\] of the aggregate max_k min(w_k, μ_k(y)) over the output
    /// universe, for firing strengths `w` (one per output set; values outside \[0, 1\] are
    /// clamped).
    pub fn centroid(&self, w: &[f64; MAX_SETS]) -> f64 {
        let out = &self.config.weight;
        let (lo, hi) = (out.min, out.max);
        // The sets that fire, in set order, with their clip levels and edges computed once:
        // inactive sets contribute neither breakpoints nor aggregate values.
        let mut act = [ActiveSet::NONE; MAX_SETS];
        let mut na = 0usize;
        for (m, &wi) in out.active().iter().zip(w.iter()) {
            let wk = if wi.is_nan() { 0.0 } else { wi.clamp(0.0, 1.0) };
            if wk > 0.0 {
                if let Some(slot) = act.get_mut(na) {
                    *slot = ActiveSet {
                        set: *m,
                        level: wk,
                        edges: [m.rising(), m.falling()],
                    };
                    na += 1;
                }
            }
        }
        let act = act.get(..na).unwrap_or(&[]);

        let mut pts = [0.0; MAX_BREAKS];
        let mut n = 0usize;
        let mut push = |y: f64| {
            if y.is_finite() && y > lo && y < hi {
                if let Some(slot) = pts.get_mut(n) {
                    *slot = y;
                    n += 1;
                }
            }
        };
        // (The universe ends themselves are the integration limits, never interior points.)
        for (k, ak) in act.iter().enumerate() {
            let m = &ak.set;
            push(m.a);
            push(m.b);
            push(m.c);
            push(m.d);
            for e in ak.edges.iter().flatten() {
                // Where this edge meets any active clip level (its own included).
                for al in act {
                    let y = (al.level - e.t) / e.s;
                    if y >= e.lo && y <= e.hi {
                        push(y);
                    }
                }
                // Crossings with the edges of the later active sets.
                for al in act.iter().skip(k + 1) {
                    for f in al.edges.iter().flatten() {
                        if e.s != f.s {
                            let y = (f.t - e.t) / (e.s - f.s);
                            if y >= e.lo && y <= e.hi && y >= f.lo && y <= f.hi {
                                push(y);
                            }
                        }
                    }
                }
            }
        }
        let pts = pts.get_mut(..n).unwrap_or(&mut []);
        insertion_sort(pts);

        let agg = |y: f64| {
            // Plain comparisons instead of f64::min/max: every operand is a finite
            // non-negative number (a membership degree or a clip level in (0, 1]), so the NaN
            // handling of min/max is never needed and the result is the same.
            let mut v = 0.0f64;
            for a in act {
                let d = a.set.degree(y);
                let c = if d < a.level { d } else { a.level };
                if c > v {
                    v = c;
                }
            }
            v
        };
        let mut area = 0.0;
        let mut moment = 0.0;
        let mut y0 = lo;
        for &y1 in pts.iter().chain(core::iter::once(&hi)) {
            let h = y1 - y0;
            if h > 0.0 {
                // The aggregate is one line on (y0, y1); two interior samples give its end
                // values even where a vertical edge makes it jump at y0 or y1.
                let fa = agg(y0 + 0.25 * h);
                let fb = agg(y0 + 0.75 * h);
                let f0 = 1.5 * fa - 0.5 * fb;
                let f1 = 1.5 * fb - 0.5 * fa;
                area += 0.5 * h * (f0 + f1);
                moment += h / 6.0 * (y0 * (2.0 * f0 + f1) + y1 * (f0 + 2.0 * f1));
            }
            y0 = y1;
        }
        if area > 1e-300 {
            (moment / area).clamp(lo, hi)
        } else {
            self.config.fallback
        }
    }
}

/// An output set that fires, as [`FuzzyEngine::centroid`] uses it.
#[derive(Clone, Copy)]
struct ActiveSet {
    set: Membership,
    /// Clip level in (0, 1].
    level: f64,
    /// Rising and falling edge (absent where vertical).
    edges: [Option<Edge>; 2],
}

impl ActiveSet {
    const NONE: ActiveSet = ActiveSet {
        set: Membership::triangle(0.0, 0.0, 0.0),
        level: 0.0,
        edges: [None, None],
    };
}

/// Stable in-place sort of a short slice (a few dozen breakpoints): shifts instead of swapping.
fn insertion_sort(v: &mut [f64]) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > x {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// The gain relation of SPEC §4:
/// r12 = sgn(G_ff1·G_ff2) · min(1, |G_ff1| / G1_ref, |G_ff2| / G2_ref) ∈ \[−1, 1\] \[–\].
/// Gains in N·m/rad; the references are > 0. Returns 0 for non-finite input.
pub fn gain_relation(g_ff1: f64, g_ff2: f64, g1_ref: f64, g2_ref: f64) -> f64 {
    let s = g_ff1 * g_ff2;
    if !s.is_finite() || s == 0.0 || !(g1_ref > 0.0) || !(g2_ref > 0.0) {
        return 0.0;
    }
    let mag = 1.0f64.min((g_ff1.abs() / g1_ref).min(g_ff2.abs() / g2_ref));
    if s > 0.0 {
        mag
    } else {
        -mag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn engine() -> FuzzyEngine {
        FuzzyEngine::new(FuzzyConfig::default()).unwrap()
    }

    /// Midpoint-rule centroid on a very fine grid.
    fn numeric_centroid(e: &FuzzyEngine, w: &[f64; MAX_SETS]) -> f64 {
        let out = &e.config().weight;
        let n = 400_000;
        let h = (out.max - out.min) / n as f64;
        let (mut a, mut m) = (0.0, 0.0);
        for i in 0..n {
            let y = out.min + (i as f64 + 0.5) * h;
            let mut v = 0.0f64;
            for (s, &wk) in out.active().iter().zip(w.iter()) {
                v = v.max(wk.min(s.degree(y)));
            }
            a += v * h;
            m += v * y * h;
        }
        m / a
    }

    #[test]
    fn single_rule_values() {
        let e = engine();
        assert!((e.evaluate(-1.0, 0.0) - 0.2).abs() < 1e-12);
        assert!((e.evaluate(0.0, 50.0) - 0.6).abs() < 1e-12);
        assert!((e.evaluate(1.0, 120.0) - 2.8 / 3.0).abs() < 1e-12);
        // Clamping: beyond the universes the corner rules still fire alone.
        assert!((e.evaluate(-7.0, -30.0) - 0.2).abs() < 1e-12);
        assert!((e.evaluate(3.0, 300.0) - 2.8 / 3.0).abs() < 1e-12);
        assert!(e.evaluate(f64::NAN, f64::NAN).is_finite());
    }

    #[test]
    fn surface_stays_within_rule_values() {
        let e = engine();
        for i in 0..=200 {
            for j in 0..=240 {
                let r12 = -1.0 + 0.01 * i as f64;
                let v = 0.5 * j as f64;
                let a = e.evaluate(r12, v);
                assert!(
                    (0.2 - 1e-12..=2.8 / 3.0 + 1e-12).contains(&a),
                    "a({r12}, {v}) = {a}"
                );
            }
        }
        // Overall rise (not strict monotonicity, SPEC §4).
        assert!(e.evaluate(1.0, 100.0) > e.evaluate(-1.0, 10.0));
    }

    #[test]
    fn vertical_edge_sets_are_integrated_exactly() {
        // Output sets with vertical edges inside the universe (crisp blocks).
        let c = FuzzyConfig {
            weight: FuzzyVariable::new(
                0.0,
                1.0,
                &[
                    Membership::trapezoid(0.1, 0.1, 0.3, 0.3),
                    Membership::trapezoid(0.5, 0.5, 0.9, 1.0),
                ],
            ),
            rules: [[0; MAX_SETS]; MAX_SETS],
            ..FuzzyConfig::default()
        };
        let e = FuzzyEngine::new(c).unwrap();
        let mut w = [0.0; MAX_SETS];
        w[0] = 1.0;
        w[1] = 0.5;
        let exact = e.centroid(&w);
        assert!((exact - numeric_centroid(&e, &w)).abs() < 1e-5);
        // Hand value: block [0.1,0.3] height 1, plus 0.5·[0.5,0.9] and the ramp 0.9..1.0 clipped
        // at 0.5 from 0.9 to 0.95 then falling to 0 at 1.0.
        let parts = [
            (0.2, 0.2 * 1.0),
            (0.7, 0.4 * 0.5),
            (0.925, 0.05 * 0.5),
            (0.95 + 0.05 / 3.0, 0.5 * 0.05 * 0.5),
        ];
        let area: f64 = parts.iter().map(|p| p.1).sum();
        let mom: f64 = parts.iter().map(|p| p.0 * p.1).sum();
        assert!((exact - mom / area).abs() < 1e-12);
    }

    #[test]
    fn gain_relation_reads_the_sign_and_zero() {
        assert_eq!(gain_relation(5.0, -5.0, 1.0, 1.0), -1.0);
        assert_eq!(gain_relation(5.0, 5.0, 1.0, 1.0), 1.0);
        assert_eq!(gain_relation(0.0, 5.0, 1.0, 1.0), 0.0);
        assert!((gain_relation(0.5, 5.0, 1.0, 1.0) - 0.5).abs() < 1e-15);
        assert_eq!(gain_relation(f64::NAN, 5.0, 1.0, 1.0), 0.0);
    }

    proptest! {
        #[test]
        fn exact_centroid_matches_fine_integral(w in proptest::array::uniform6(0.0f64..1.0),
                                                zero_mask in 0u8..64) {
            let e = engine();
            let mut ws = [0.0; MAX_SETS];
            for k in 0..6 {
                if zero_mask & (1 << k) == 0 { ws[k] = w[k]; }
            }
            prop_assume!(ws.iter().any(|&x| x > 1e-3));
            let exact = e.centroid(&ws);
            let num = numeric_centroid(&e, &ws);
            prop_assert!((exact - num).abs() < 1e-5, "exact {exact} numeric {num}");
        }

        #[test]
        fn rule_firings_from_inputs(r12 in -1.2f64..1.2, v in -10.0f64..130.0) {
            let e = engine();
            let w = e.firing(r12, v);
            let exact = e.evaluate(r12, v);
            prop_assert!((exact - numeric_centroid(&e, &w)).abs() < 1e-5);
        }
    }
}
