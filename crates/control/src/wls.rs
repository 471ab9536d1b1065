//! Box-constrained weighted least squares with two "virtual control" rows, solved by a primal
//! active-set method: the optimiser behind [`crate::lower::Allocation::Wls`].
//!
//! The problem, for m variables x (m ≤ [`MAX_WHEELS`]):
//!
//! ```text
//! minimise   J(x) = Σ_{i=0,1} w_i (b_i·x − v_i)²  +  Σ_k q_k (x_k − p_k)²
//! subject to lo_k ≤ x_k ≤ hi_k
//! ```
//!
//! with row weights w_i > 0 and a diagonal weight q_k > 0, so J is strictly convex and the
//! optimum unique. This is the WLS control-allocation problem of Härkegård (2002), "Efficient
//! active set algorithms for solving constrained least squares problems in aircraft control
//! allocation", Proc. 41st IEEE CDC, with W_u = diag(√q) and two virtual controls (total
//! drive force and yaw moment); the iteration is his active-set algorithm for WLS (a primal
//! active-set method, Nocedal & Wright, *Numerical Optimization*, §16.5): keep a feasible
//! point and a working set of variables held at a bound, solve the problem with only the free
//! variables, and either step towards that solution until a bound blocks (the bound joins the
//! working set) or, if it is feasible, drop the working-set bound with the most negative
//! Lagrange multiplier; stop when every multiplier is ≥ 0 (the KKT conditions).
//!
//! What makes it fast here is the structure: the equality-constrained sub-problem over the
//! free set F has the normal equations (Bᵀ W B + Q) x = Bᵀ W v + Q p, and by the
//! Sherman–Morrison–Woodbury identity its solution is
//!
//! ```text
//! x_F = p_F + Q_F⁻¹ B_Fᵀ S⁻¹ (v − B_X x_X − B_F p_F),    S = W⁻¹ + B_F Q_F⁻¹ B_Fᵀ  (2×2, SPD)
//! ```
//!
//! (X the working set). One iteration is a few passes over the variables and a 2-unknown
//! solve, O(m), computed in a backward-stable form (Gram–Schmidt on the two scaled rows and
//! Givens rotations, see `free_optimum` in the source); no factorisation is updated and
//! nothing is allocated. The working set and the point
//! of the last solve are the warm start of the next ([`ActiveSet`]): between controller
//! samples the bounds move little, so the solve usually ends in one or two iterations.

use multiaxle_core::MAX_WHEELS;

/// How a solve ended (the solver never fails; it always returns a feasible point).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolveStatus {
    /// The KKT conditions hold: the point is the optimum.
    #[default]
    Solved,
    /// The iteration cap was hit; the point is feasible and no worse than the warm start's
    /// projection, but may not be optimal.
    IterationLimit,
}

/// One box-constrained WLS problem (see the module documentation). All slices have the
/// variables' length m; a shorter slice shortens the problem to its length.
#[derive(Clone, Copy, Debug)]
pub struct BoxWls<'a> {
    /// The two rows b_0, b_1 of B.
    pub rows: [&'a [f64]; 2],
    /// The targets v_0, v_1 of the rows.
    pub target: [f64; 2],
    /// The row weights w_0, w_1 (finite, > 0).
    pub row_weight: [f64; 2],
    /// The diagonal weights q_k (finite, > 0).
    pub diagonal: &'a [f64],
    /// The preferred point p_k.
    pub preferred: &'a [f64],
    /// Lower bounds lo_k.
    pub lower: &'a [f64],
    /// Upper bounds hi_k (≥ lo_k; equal bounds fix the variable).
    pub upper: &'a [f64],
}

impl BoxWls<'_> {
    /// Number of variables: the shortest slice.
    pub fn len(&self) -> usize {
        self.rows[0]
            .len()
            .min(self.rows[1].len())
            .min(self.diagonal.len())
            .min(self.preferred.len())
            .min(self.lower.len())
            .min(self.upper.len())
            .min(MAX_WHEELS)
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The row residuals b_i·x − v_i.
    pub fn residual(&self, x: &[f64]) -> [f64; 2] {
        let n = self.len().min(x.len());
        let mut r = [-self.target[0], -self.target[1]];
        for k in 0..n {
            r[0] += self.rows[0][k] * x[k];
            r[1] += self.rows[1][k] * x[k];
        }
        r
    }

    /// J(x) of the module documentation.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let n = self.len().min(x.len());
        let r = self.residual(x);
        let mut j = self.row_weight[0] * r[0] * r[0] + self.row_weight[1] * r[1] * r[1];
        for k in 0..n {
            let d = x[k] - self.preferred[k];
            j += self.diagonal[k] * d * d;
        }
        j
    }
}

/// The warm-start state of the solver: which variables were held at a bound (−1 lower, +1
/// upper, 0 free) and the last solution. Indexed by the caller's variable numbering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveSet {
    /// −1: held at the lower bound, +1: at the upper bound, 0: free.
    pub working: [i8; MAX_WHEELS],
    /// The last point.
    pub x: [f64; MAX_WHEELS],
    /// Whether `x` holds a previous solution (otherwise the solve starts from p).
    pub valid: bool,
}

impl Default for ActiveSet {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl ActiveSet {
    /// No working set and no previous point (a cold start).
    pub const EMPTY: ActiveSet = ActiveSet {
        working: [0; MAX_WHEELS],
        x: [0.0; MAX_WHEELS],
        valid: false,
    };
}

/// What a solve returns besides the point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// How it ended.
    pub status: SolveStatus,
    /// Active-set iterations used (sub-problem solves).
    pub iterations: u32,
}

/// Relative size below which a negative Lagrange multiplier counts as rounding: freeing a
/// bound for it would only make the iteration cycle.
const MULTIPLIER_TOLERANCE: f64 = 1e-12;

/// Iterations a warm start gets before the solver compares it with a projected cold start.
const WARM_START_PATIENCE: u32 = 4;

/// Solves `p` by the active-set method, starting from the warm start in `state` (made
/// feasible and consistent with its working set first), for at most `max_iterations`
/// iterations. Writes the point to `state.x` and leaves its working set there for the next
/// solve. The result is always within the bounds.
pub fn solve(p: &BoxWls<'_>, max_iterations: u32, state: &mut ActiveSet) -> SolveReport {
    let n = p.len();
    let mut inv_sqrt_q = [0.0; MAX_WHEELS];
    for k in 0..n {
        inv_sqrt_q[k] = 1.0 / libm::sqrt(p.diagonal[k]);
    }
    let mut candidate = [0.0; MAX_WHEELS];
    let mut warm = state.valid;
    if warm {
        start(p, state, n);
    } else {
        projected_start(p, state, &inv_sqrt_q, n, &mut candidate);
    }
    for it in 1..=max_iterations {
        // A warm start that has not converged after a few iterations is stale (the demand
        // jumped): restart once from the projection, which needs fewer (worst case seen 28 →
        // 12 iterations at 16 wheels) and costs nothing when the warm start is good.
        if warm && it > WARM_START_PATIENCE {
            warm = false;
            let mut projected = ActiveSet::EMPTY;
            projected_start(p, &mut projected, &inv_sqrt_q, n, &mut candidate);
            if p.objective(&projected.x[..n]) < p.objective(&state.x[..n]) {
                *state = projected;
            }
        }
        free_optimum(p, state, &inv_sqrt_q, n, &mut candidate);
        match blocking_step(p, state, &candidate, n) {
            Some((k, side, alpha)) => {
                for j in 0..n {
                    if state.working[j] == 0 {
                        let x = state.x[j] + alpha * (candidate[j] - state.x[j]);
                        state.x[j] = x.clamp(p.lower[j], p.upper[j]);
                    }
                }
                state.working[k] = side;
                state.x[k] = if side < 0 { p.lower[k] } else { p.upper[k] };
            }
            None => {
                for j in 0..n {
                    if state.working[j] == 0 {
                        state.x[j] = candidate[j];
                    }
                }
                match most_negative_multiplier(p, state, n) {
                    Some(k) => state.working[k] = 0,
                    None => {
                        state.valid = true;
                        return SolveReport {
                            status: SolveStatus::Solved,
                            iterations: it,
                        };
                    }
                }
            }
        }
    }
    state.valid = true;
    SolveReport {
        status: SolveStatus::IterationLimit,
        iterations: max_iterations,
    }
}

/// Makes the warm start feasible and consistent with its working set: held variables sit on
/// their bound, free ones keep their last value clamped into the box; variables with equal
/// bounds are held.
fn start(p: &BoxWls<'_>, state: &mut ActiveSet, n: usize) {
    for k in 0..n {
        let (lo, hi) = (p.lower[k], p.upper[k]);
        if !(hi > lo) {
            state.working[k] = -1;
            state.x[k] = lo;
            continue;
        }
        state.x[k] = match state.working[k] {
            -1 => lo,
            1 => hi,
            _ => {
                let x = if state.x[k].is_finite() {
                    state.x[k]
                } else {
                    p.preferred[k]
                };
                state.working[k] = 0;
                x.clamp(lo, hi)
            }
        };
    }
}

/// A cold start: the unconstrained optimum projected onto the box, every clamped variable in
/// the working set. An infeasible demand ends with most variables on a bound; starting there
/// instead of at the preferred point saves about one iteration per such variable (33 → a
/// few for 16 wheels).
fn projected_start(
    p: &BoxWls<'_>,
    state: &mut ActiveSet,
    inv_sqrt_q: &[f64; MAX_WHEELS],
    n: usize,
    scratch: &mut [f64; MAX_WHEELS],
) {
    for k in 0..n {
        state.working[k] = if p.upper[k] > p.lower[k] { 0 } else { -1 };
        state.x[k] = p.lower[k];
    }
    free_optimum(p, state, inv_sqrt_q, n, scratch);
    for k in 0..n {
        if state.working[k] != 0 {
            continue;
        }
        let x = scratch[k];
        (state.working[k], state.x[k]) = if x >= p.upper[k] {
            (1, p.upper[k])
        } else if x <= p.lower[k] {
            (-1, p.lower[k])
        } else if x.is_finite() {
            (0, x)
        } else {
            (0, p.preferred[k].clamp(p.lower[k], p.upper[k]))
        };
    }
}

/// The optimum over the free variables with the held ones at their bounds, written to `out`
/// for the free variables.
///
/// In scaled variables z = √Q (x − p) the sub-problem is min |A z − d|² + |z|² with the two
/// rows a_i = √w_i b_i Q^{-1/2} and d_i = √w_i (v_i − B_X x_X − B_F p_F), whose solution lies in
/// the span of a_0, a_1 (the Woodbury form of the module documentation). That span gets an
/// orthonormal basis e_0, e_1 by Gram–Schmidt with one re-orthogonalisation (Aᵀ = E R), and
/// the remaining 2-unknown problem [Rᵀ; I] ζ ≈ [d; 0] is solved by Givens rotations, so the
/// whole solve is backward stable even when Q ≪ W makes the normal equations ill-conditioned
/// (an explicit 2×2 inverse lost up to 8 digits of the gradient there).
fn free_optimum(
    p: &BoxWls<'_>,
    state: &ActiveSet,
    inv_sqrt_q: &[f64; MAX_WHEELS],
    n: usize,
    out: &mut [f64; MAX_WHEELS],
) {
    let (b0, b1) = (p.rows[0], p.rows[1]);
    let (sw0, sw1) = (libm::sqrt(p.row_weight[0]), libm::sqrt(p.row_weight[1]));
    let (mut r0, mut r1) = (p.target[0], p.target[1]);
    let mut e0 = [0.0; MAX_WHEELS];
    let mut e1 = [0.0; MAX_WHEELS];
    let (mut n0, mut a01, mut a11) = (0.0, 0.0, 0.0);
    for k in 0..n {
        if state.working[k] == 0 {
            e0[k] = sw0 * b0[k] * inv_sqrt_q[k];
            e1[k] = sw1 * b1[k] * inv_sqrt_q[k];
            n0 += e0[k] * e0[k];
            a01 += e0[k] * e1[k];
            a11 += e1[k] * e1[k];
            r0 -= b0[k] * p.preferred[k];
            r1 -= b1[k] * p.preferred[k];
        } else {
            r0 -= b0[k] * state.x[k];
            r1 -= b1[k] * state.x[k];
        }
    }
    let d = [sw0 * r0, sw1 * r1];
    let n0 = libm::sqrt(n0);
    let inv_n0 = if n0 > 0.0 { 1.0 / n0 } else { 0.0 };
    let c = a01 * inv_n0;
    // e1 ← a1 − (e0·a1) e0; repeated only if that cancelled more than half of |a1|
    // (Kahan's "twice is enough" criterion), which a second pass then repairs.
    let (mut c2, mut n1) = (0.0, 0.0);
    for k in 0..n {
        e0[k] *= inv_n0;
        e1[k] -= c * e0[k];
        c2 += e0[k] * e1[k];
        n1 += e1[k] * e1[k];
    }
    if n1 < 0.5 * a11 {
        n1 = 0.0;
        for k in 0..n {
            e1[k] -= c2 * e0[k];
            n1 += e1[k] * e1[k];
        }
    } else {
        c2 = 0.0;
    }
    let n1 = libm::sqrt(n1);
    let zeta = small_ridge([[n0, 0.0], [c + c2, n1]], d);
    let inv_n1 = if n1 > 0.0 { 1.0 / n1 } else { 0.0 };
    for k in 0..n {
        if state.working[k] == 0 {
            let z = zeta[0] * e0[k] + zeta[1] * inv_n1 * e1[k];
            out[k] = p.preferred[k] + z * inv_sqrt_q[k];
        }
    }
}

/// min |L ζ − d|² + |ζ|² for a 2×2 lower-triangular L, by Givens rotations on the stacked
/// 4×2 system [L; I] ζ ≈ [d; 0].
fn small_ridge(l: [[f64; 2]; 2], d: [f64; 2]) -> [f64; 2] {
    // Rows of the stacked system: (m0, m1 | rhs).
    let mut rows = [
        [l[0][0], l[0][1], d[0]],
        [l[1][0], l[1][1], d[1]],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    // Zero column 0 below row 0, then column 1 below row 1.
    for (col, others) in [(0usize, [1usize, 2]), (1, [2, 3])] {
        let pivot = col;
        for r in others {
            let (a, b) = (rows[pivot][col], rows[r][col]);
            let h = libm::sqrt(a * a + b * b);
            if !(h > 0.0) {
                continue;
            }
            let (cs, sn) = (a / h, b / h);
            for k in 0..3 {
                let (x, y) = (rows[pivot][k], rows[r][k]);
                rows[pivot][k] = cs * x + sn * y;
                rows[r][k] = -sn * x + cs * y;
            }
        }
    }
    // Both diagonal entries are ≥ 1 in size (the identity rows), so the division is safe.
    let z1 = rows[1][2] / rows[1][1];
    let z0 = (rows[0][2] - rows[0][1] * z1) / rows[0][0];
    [z0, z1]
}

/// If the step from the current point to `candidate` leaves the box, the first bound it meets:
/// (variable, side, step fraction α ∈ [0, 1)). `None` when the candidate is feasible.
fn blocking_step(
    p: &BoxWls<'_>,
    state: &ActiveSet,
    candidate: &[f64; MAX_WHEELS],
    n: usize,
) -> Option<(usize, i8, f64)> {
    let mut best: Option<(usize, i8, f64)> = None;
    for k in 0..n {
        if state.working[k] != 0 {
            continue;
        }
        let (x, c) = (state.x[k], candidate[k]);
        let (side, alpha) = if c > p.upper[k] {
            (1, (p.upper[k] - x) / (c - x))
        } else if c < p.lower[k] {
            (-1, (p.lower[k] - x) / (c - x))
        } else {
            continue;
        };
        // A non-finite candidate (never for valid data) blocks at once rather than poisoning x.
        let alpha = if alpha.is_finite() {
            alpha.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if best.is_none_or(|(_, _, a)| alpha < a) {
            best = Some((k, side, alpha));
        }
    }
    best
}

/// The held variable whose Lagrange multiplier is the most negative (beyond rounding), if any.
/// With g = ∇J, a variable on its lower bound needs g_k ≥ 0 and one on its upper bound
/// g_k ≤ 0 (KKT); the multiplier is μ_k = −side·g_k. "Rounding" is measured against the
/// size of the terms g is summed from before they cancel (|b_ik| w_i (Σ_l |b_il x_l| + |v_i|)
/// and q_k (|x_k| + |p_k|)): that is the error any floating-point evaluation of g carries.
fn most_negative_multiplier(p: &BoxWls<'_>, state: &ActiveSet, n: usize) -> Option<usize> {
    let r = p.residual(&state.x[..n]);
    let e0 = p.row_weight[0] * r[0];
    let e1 = p.row_weight[1] * r[1];
    let (mut m0, mut m1) = (p.target[0].abs(), p.target[1].abs());
    for k in 0..n {
        m0 += (p.rows[0][k] * state.x[k]).abs();
        m1 += (p.rows[1][k] * state.x[k]).abs();
    }
    let (m0, m1) = (p.row_weight[0] * m0, p.row_weight[1] * m1);
    let mut best: Option<(usize, f64)> = None;
    for k in 0..n {
        let side = state.working[k];
        if side == 0 || !(p.upper[k] > p.lower[k]) {
            continue;
        }
        let (b0, b1) = (p.rows[0][k], p.rows[1][k]);
        let (x, pk, q) = (state.x[k], p.preferred[k], p.diagonal[k]);
        let g = 2.0 * (b0 * e0 + b1 * e1 + q * (x - pk));
        let mu = -f64::from(side) * g;
        let scale = 2.0 * (b0.abs() * m0 + b1.abs() * m1 + q * (x.abs() + pk.abs()));
        if mu < -MULTIPLIER_TOLERANCE * scale && best.is_none_or(|(_, b)| mu < b) {
            best = Some((k, mu));
        }
    }
    best.map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconstrained_optimum_matches_the_normal_equations() {
        // One variable per row, no bound active: x = p + Q⁻¹Bᵀ(W⁻¹ + BQ⁻¹Bᵀ)⁻¹(v − Bp).
        let rows = [&[1.0, 1.0][..], &[1.0, -1.0][..]];
        let q = [1.0, 1.0];
        let p0 = [0.0, 0.0];
        let wide = [-10.0, -10.0];
        let wide_hi = [10.0, 10.0];
        let prob = BoxWls {
            rows,
            target: [2.0, 0.0],
            row_weight: [1.0, 1.0],
            diagonal: &q,
            preferred: &p0,
            lower: &wide,
            upper: &wide_hi,
        };
        let mut st = ActiveSet::EMPTY;
        let rep = solve(&prob, 10, &mut st);
        assert_eq!(rep.status, SolveStatus::Solved);
        // Normal equations (BᵀB + I) x = Bᵀv: [[3, 0], [0, 3]] x = [2, 2] → x = 2/3 each.
        assert!((st.x[0] - 2.0 / 3.0).abs() < 1e-15);
        assert!((st.x[1] - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn a_bound_blocks_and_the_rest_takes_over() {
        let rows = [&[1.0, 1.0, 1.0][..], &[0.0, 0.0, 0.0][..]];
        let q = [1e-6; 3];
        let p0 = [0.0; 3];
        let lo = [-1.0; 3];
        let hi = [0.5, 2.0, 2.0];
        let prob = BoxWls {
            rows,
            target: [3.0, 0.0],
            row_weight: [1.0, 1.0],
            diagonal: &q,
            preferred: &p0,
            lower: &lo,
            upper: &hi,
        };
        let mut st = ActiveSet::EMPTY;
        let rep = solve(&prob, 10, &mut st);
        assert_eq!(rep.status, SolveStatus::Solved);
        assert_eq!(st.x[0], 0.5);
        assert_eq!(st.working[0], 1);
        assert!((st.x[1] - 1.25).abs() < 1e-5 && (st.x[2] - 1.25).abs() < 1e-5);
    }
}
