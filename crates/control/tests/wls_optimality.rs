//! The optimal allocation is optimal: on random feasible and infeasible demands its objective
//! equals that of an independent interior-point QP solver (Clarabel) within 1e-8 relative,
//! its bounds are never violated, and it satisfies the KKT conditions.
//!
//! The reference problem is built here from the objective as `WlsSettings` documents it, not
//! from the controller's own problem data.

// Dense matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use multiaxle_control::lower::{
    Allocation, AllocationInput, AllocationOutput, AllocationState, ForceBound,
    InitialDistribution, WlsSettings,
};
use multiaxle_control::wls::{self, ActiveSet, BoxWls, SolveStatus};
use proptest::prelude::*;
use proptest::test_runner::TestRng;

/// min ½ xᵀ P x + cᵀ x subject to lo ≤ x ≤ hi, by Clarabel at tight tolerances.
fn clarabel_box_qp(p: &[Vec<f64>], c: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let m = c.len();
    let upper: Vec<Vec<f64>> = (0..m)
        .map(|i| (0..m).map(|j| if j >= i { p[i][j] } else { 0.0 }).collect())
        .collect();
    let pm = CscMatrix::from(upper.iter().map(|r| r.iter()));
    // x ≤ hi and −x ≤ −lo.
    let mut a = vec![vec![0.0; m]; 2 * m];
    let mut b = vec![0.0; 2 * m];
    for k in 0..m {
        a[k][k] = 1.0;
        b[k] = hi[k];
        a[m + k][k] = -1.0;
        b[m + k] = -lo[k];
    }
    let am = CscMatrix::from(a.iter().map(|r| r.iter()));
    let cones = [NonnegativeConeT(2 * m)];
    // The tightest tolerances Clarabel reaches on the problem.
    for tol in [1e-13, 1e-11, 1e-9] {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(500)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .tol_ktratio(1e-8)
            .build()
            .unwrap();
        let mut solver = DefaultSolver::new(&pm, c, &am, &b, &cones, settings).unwrap();
        solver.solve();
        if matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            // Interior-point iterates sit strictly inside; project the rounding onto the box.
            return solver
                .solution
                .x
                .iter()
                .zip(lo.iter().zip(hi))
                .map(|(x, (l, h))| x.clamp(*l, *h))
                .collect();
        }
    }
    panic!("clarabel did not solve the problem");
}

/// P and c of J = Σ_i w_i (b_i·x − v_i)² + Σ q_k (x_k − p_k)² written as ½ xᵀPx + cᵀx + const.
fn quadratic_form(p: &BoxWls<'_>) -> (Vec<Vec<f64>>, Vec<f64>) {
    let m = p.len();
    let mut pm = vec![vec![0.0; m]; m];
    let mut c = vec![0.0; m];
    for i in 0..2 {
        let (w, b, v) = (p.row_weight[i], p.rows[i], p.target[i]);
        for k in 0..m {
            for l in 0..m {
                pm[k][l] += 2.0 * w * b[k] * b[l];
            }
            c[k] -= 2.0 * w * v * b[k];
        }
    }
    for k in 0..m {
        pm[k][k] += 2.0 * p.diagonal[k];
        c[k] -= 2.0 * p.diagonal[k] * p.preferred[k];
    }
    (pm, c)
}

/// The KKT conditions of the box QP at x, checked independently of the solver: the gradient
/// vanishes on free variables and points out of the box on bound ones, up to the rounding of
/// its evaluation (1e-9 of the terms it is summed from before they cancel).
fn assert_kkt(p: &BoxWls<'_>, x: &[f64]) {
    let m = p.len();
    let r = p.residual(x);
    let mag = |i: usize| {
        p.row_weight[i]
            * (p.target[i].abs() + (0..m).map(|k| (p.rows[i][k] * x[k]).abs()).sum::<f64>())
    };
    let (m0, m1) = (mag(0), mag(1));
    for k in 0..m {
        let g = 2.0
            * (p.row_weight[0] * p.rows[0][k] * r[0]
                + p.row_weight[1] * p.rows[1][k] * r[1]
                + p.diagonal[k] * (x[k] - p.preferred[k]));
        let scale = 2.0
            * (p.rows[0][k].abs() * m0
                + p.rows[1][k].abs() * m1
                + p.diagonal[k] * (x[k].abs() + p.preferred[k].abs()));
        let tol = 1e-9 * scale;
        if x[k] == p.lower[k] && p.upper[k] > p.lower[k] {
            assert!(g >= -tol, "var {k} at lower bound, gradient {g}, tol {tol}");
        } else if x[k] == p.upper[k] && p.upper[k] > p.lower[k] {
            assert!(g <= tol, "var {k} at upper bound, gradient {g}, tol {tol}");
        } else if p.upper[k] > p.lower[k] {
            assert!(g.abs() <= tol, "free var {k}, gradient {g}, tol {tol}");
        }
    }
}

/// Solves A x = b by Gaussian elimination with partial pivoting (dense, test only).
fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col] == 0.0 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            for k in col..n {
                a[r][k] -= f * a[col][k];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Polishes an interior-point solution (as OSQP's "solution polishing" does): takes the
/// bounds Clarabel's point is (almost) on as active, solves the equality-constrained problem
/// on the rest exactly with a dense solve, and keeps the result if it is feasible and its
/// objective is lower. Interior-point methods stop at a duality gap, not at the vertex of the
/// active set, which alone limits their objective to about 1e-8 relative here.
fn polish(pm: &[Vec<f64>], c: &[f64], lo: &[f64], hi: &[f64], x: &[f64], rel_tol: f64) -> Vec<f64> {
    let m = c.len();
    let mut fixed: Vec<Option<f64>> = vec![None; m];
    for k in 0..m {
        let tol = rel_tol * (hi[k] - lo[k]).max(1e-300);
        if hi[k] <= lo[k] || x[k] - lo[k] <= tol {
            fixed[k] = Some(lo[k]);
        } else if hi[k] - x[k] <= tol {
            fixed[k] = Some(hi[k]);
        }
    }
    let free: Vec<usize> = (0..m).filter(|&k| fixed[k].is_none()).collect();
    let a: Vec<Vec<f64>> = free
        .iter()
        .map(|&i| free.iter().map(|&j| pm[i][j]).collect())
        .collect();
    let b: Vec<f64> = free
        .iter()
        .map(|&i| {
            -c[i]
                - (0..m)
                    .filter_map(|j| fixed[j].map(|v| pm[i][j] * v))
                    .sum::<f64>()
        })
        .collect();
    let Some(xf) = dense_solve(a, b) else {
        return x.to_vec();
    };
    let mut out: Vec<f64> = (0..m).map(|k| fixed[k].unwrap_or(0.0)).collect();
    for (&k, v) in free.iter().zip(xf) {
        if !(v >= lo[k] && v <= hi[k]) {
            return x.to_vec();
        }
        out[k] = v;
    }
    out
}

/// Compares our point's objective with the reference's (Clarabel, polished): equal within
/// 1e-8 relative. Returns both objectives.
fn compare_with_clarabel(p: &BoxWls<'_>, x: &[f64]) -> (f64, f64) {
    let (pm, c) = quadratic_form(p);
    let xc = clarabel_box_qp(&pm, &c, p.lower, p.upper);
    // The active set is read from the interior point at several thresholds; the best
    // feasible polish counts.
    let jc = [1e-9, 1e-7, 1e-5, 1e-3]
        .iter()
        .map(|&t| p.objective(&polish(&pm, &c, p.lower, p.upper, &xc, t)))
        .fold(p.objective(&xc), f64::min);
    let jo = p.objective(x);
    let rel = (jo - jc).abs() / jc.abs().max(1e-300);
    assert!(
        rel <= 1e-8,
        "objective {jo} against clarabel {jc} (rel {rel:e})"
    );
    (jo, jc)
}

struct RandomProblem {
    b0: Vec<f64>,
    b1: Vec<f64>,
    q: Vec<f64>,
    p: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    v: [f64; 2],
    w: [f64; 2],
}

impl RandomProblem {
    fn new(rng: &mut TestRng, m: usize, infeasible: bool) -> Self {
        let b0: Vec<f64> = (0..m).map(|_| rng.random_range(0.02..0.2)).collect();
        let b1: Vec<f64> = (0..m).map(|_| rng.random_range(-0.2..0.2)).collect();
        let q: Vec<f64> = (0..m)
            .map(|_| 10f64.powf(rng.random_range(-7.0..0.0)))
            .collect();
        let p: Vec<f64> = (0..m).map(|_| rng.random_range(-1.5..1.5)).collect();
        let lo: Vec<f64> = (0..m).map(|_| rng.random_range(-1.0..0.0)).collect();
        let hi: Vec<f64> = lo
            .iter()
            .map(|l| {
                if rng.random_bool(0.1) {
                    *l // a fixed variable
                } else {
                    l + rng.random_range(0.01..2.0)
                }
            })
            .collect();
        // A feasible target is B x* for some x* in the box; an infeasible one lies beyond.
        let xs: Vec<f64> = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| l + rng.random_range(0.0..=1.0) * (h - l))
            .collect();
        let dot = |b: &[f64]| b.iter().zip(&xs).map(|(a, x)| a * x).sum::<f64>();
        let mut v = [dot(&b0), dot(&b1)];
        if infeasible {
            let s0: f64 = b0.iter().map(|b| b.abs() * 1.0).sum::<f64>() + 0.5;
            v[0] += if rng.random_bool(0.5) { s0 } else { -s0 };
            v[1] *= rng.random_range(3.0..30.0);
        }
        let w = [
            10f64.powf(rng.random_range(-1.0..2.0)),
            10f64.powf(rng.random_range(-1.0..2.0)),
        ];
        Self {
            b0,
            b1,
            q,
            p,
            lo,
            hi,
            v,
            w,
        }
    }

    fn problem(&self) -> BoxWls<'_> {
        BoxWls {
            rows: [&self.b0, &self.b1],
            target: self.v,
            row_weight: self.w,
            diagonal: &self.q,
            preferred: &self.p,
            lower: &self.lo,
            upper: &self.hi,
        }
    }
}

#[test]
fn the_active_set_solver_matches_clarabel_cold_and_warm() {
    let mut rng = TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha);
    let mut worst = 0.0f64;
    for case in 0..400 {
        let m = [1, 2, 3, 5, 8, 12, 16, 16, 16, 32][case % 10];
        let infeasible = case % 3 == 0;
        let rp = RandomProblem::new(&mut rng, m, infeasible);
        let p = rp.problem();
        // Cold start, then a warm start from an unrelated working set.
        let mut cold = ActiveSet::EMPTY;
        let rep = wls::solve(&p, 200, &mut cold);
        assert_eq!(rep.status, SolveStatus::Solved, "case {case}");
        let mut warm = ActiveSet::EMPTY;
        for k in 0..m {
            warm.working[k] = [-1, 0, 1][(k + case) % 3];
            warm.x[k] = rng.random_range(-3.0..3.0);
        }
        warm.valid = true;
        assert_eq!(wls::solve(&p, 200, &mut warm).status, SolveStatus::Solved);
        for x in [&cold.x[..m], &warm.x[..m]] {
            for k in 0..m {
                assert!(x[k] >= rp.lo[k] && x[k] <= rp.hi[k], "case {case}: bound");
            }
            assert_kkt(&p, x);
            let (jo, jc) = compare_with_clarabel(&p, x);
            worst = worst.max(((jo - jc) / jc).abs());
        }
    }
    println!("largest |J_wls − J_clarabel| / J_clarabel: {worst:e}");
}

/// Random wheel data for the allocation stage at `n` wheels.
struct Wheels {
    lambda: Vec<f64>,
    fz: Vec<f64>,
    fy: Vec<f64>,
    mu: Vec<f64>,
    vx: Vec<f64>,
    motor: Vec<f64>,
    avail: Vec<f64>,
    design: Vec<f64>,
    fixed: Vec<f64>,
}

impl Wheels {
    fn new(rng: &mut TestRng, n: usize, faults: bool) -> Self {
        let mut w = Wheels {
            lambda: vec![0.0; n],
            fz: vec![0.0; n],
            fy: vec![0.0; n],
            mu: vec![0.0; n],
            vx: vec![0.0; n],
            motor: vec![0.0; n],
            avail: vec![1.0; n],
            design: vec![1.0; n],
            fixed: vec![0.0; n],
        };
        for j in 0..n {
            let side = if j % 2 == 0 { 1.0 } else { -1.0 };
            let x = 6.0 - 12.0 * (j / 2) as f64 / (n / 2).max(1) as f64;
            let d: f64 = rng.random_range(-0.5..0.5);
            w.lambda[j] = x * d.sin() - side * 1.45 * d.cos();
            w.fz[j] = rng.random_range(5e3..6e4);
            w.mu[j] = rng.random_range(0.2..1.0);
            w.fy[j] = rng.random_range(-1.1..1.1) * w.mu[j] * w.fz[j];
            w.vx[j] = rng.random_range(0.0..30.0);
            w.motor[j] = rng.random_range(2e3..3e4);
            if faults {
                match rng.random_range(0..6) {
                    0 => {
                        w.avail[j] = 0.0; // failed
                        w.motor[j] = 0.0;
                    }
                    1 => {
                        w.avail[j] = 0.0; // stuck
                        w.fixed[j] = rng.random_range(-1.0..1.0) * w.motor[j];
                        w.motor[j] = 0.0;
                    }
                    2 => {
                        let f = rng.random_range(0.0..1.0);
                        w.avail[j] = f;
                        w.motor[j] *= f;
                    }
                    3 => {
                        w.design[j] = 0.0; // undriven
                        w.avail[j] = 0.0;
                        w.motor[j] = 0.0;
                    }
                    _ => {}
                }
            }
        }
        w
    }

    fn input(&self, demand: f64, reduction: f64, m_z: f64) -> AllocationInput<'_> {
        AllocationInput {
            drive_force_n: demand,
            safety_reduction_n: reduction,
            yaw_moment_nm: m_z,
            initial_distribution: InitialDistribution::Equal,
            lever_arm_m: &self.lambda,
            normal_load_n: &self.fz,
            lateral_force_n: &self.fy,
            road_mu: &self.mu,
            wheel_speed_mps: &self.vx,
            motor_limit_n: &self.motor,
            availability: &self.avail,
            design_availability: &self.design,
            fixed_force_n: &self.fixed,
        }
    }
}

/// The documented objective as a box QP in x_k = F_k / c_k over the adjustable wheels, built
/// from the wheel data and the settings alone. Returns (problem data, wheel of each variable,
/// c of each variable).
#[allow(clippy::type_complexity)]
fn documented_problem(
    s: &WlsSettings,
    w: &Wheels,
    force_target: f64,
    m_z: f64,
) -> (RandomProblem, Vec<usize>, Vec<f64>) {
    let n = w.lambda.len();
    let (mut idx, mut c) = (Vec::new(), Vec::new());
    let (mut f_rest, mut m_rest) = (force_target, m_z);
    for j in 0..n {
        let cap = if w.avail[j] > 0.0 {
            let grip = w.mu[j] * w.fz[j];
            let ellipse = (grip * grip - w.fy[j] * w.fy[j]).max(0.0).sqrt();
            match s.bound {
                ForceBound::MotorAndEllipse => w.motor[j].min(ellipse),
                ForceBound::MotorAndGrip => w.motor[j].min(grip),
                ForceBound::Motor => w.motor[j],
            }
        } else {
            0.0
        };
        if cap > 0.0 {
            idx.push(j);
            c.push(cap);
        } else {
            f_rest -= w.fixed[j];
            m_rest -= w.lambda[j] * w.fixed[j];
        }
    }
    let f_s: f64 = c.iter().sum();
    let m_s: f64 = idx
        .iter()
        .zip(&c)
        .map(|(j, c)| w.lambda[*j].abs() * c)
        .sum();
    let p_hat: f64 = idx
        .iter()
        .zip(&c)
        .map(|(j, c)| w.vx[*j] / w.fz[*j] * c * c)
        .sum();
    let x_p = f_rest / f_s;
    let m = idx.len();
    let mut rp = RandomProblem {
        b0: c.iter().map(|c| c / f_s).collect(),
        b1: idx
            .iter()
            .zip(&c)
            .map(|(j, c)| w.lambda[*j] * c / m_s)
            .collect(),
        q: vec![0.0; m],
        p: vec![0.0; m],
        lo: vec![-1.0; m],
        hi: vec![1.0; m],
        v: [f_rest / f_s, m_rest / m_s],
        w: [s.drive_force_weight, s.yaw_moment_weight],
    };
    // ε (x − x_p)² + η x² = (ε + η)(x − ε x_p / (ε + η))² + const.
    for k in 0..m {
        let j = idx[k];
        let eta = s.wear_weight * (w.vx[j] / w.fz[j]) * c[k] * c[k] / p_hat;
        rp.q[k] = s.effort_weight + eta;
        rp.p[k] = s.effort_weight * x_p / rp.q[k];
    }
    (rp, idx, c)
}

fn check_stage(rng: &mut TestRng, n: usize, faults: bool, infeasible: bool, wear: f64) -> f64 {
    let w = Wheels::new(rng, n, faults);
    let s = WlsSettings {
        wear_weight: wear,
        bound: [
            ForceBound::MotorAndEllipse,
            ForceBound::MotorAndGrip,
            ForceBound::Motor,
        ][rng.random_range(0..3)],
        ..WlsSettings::default()
    };
    // A demand inside the capacity, or well beyond it.
    let cap: f64 = w.motor.iter().sum::<f64>().max(1.0);
    let scale = if infeasible { 3.0 } else { 0.3 };
    let demand = rng.random_range(-1.0..1.0) * scale * cap;
    let reduction = rng.random_range(0.0..0.05) * cap;
    let m_z = rng.random_range(-1.0..1.0) * scale * cap * 1.5;
    let input = w.input(demand, reduction, m_z);
    let mut out = AllocationOutput::ZERO;
    let mut state = AllocationState::EMPTY;
    let rep = Allocation::Wls(s).allocate(&input, &mut state, &mut out);
    // Bounds: fixed wheels exactly at their known force, the others in their box.
    let (rp, idx, c) = documented_problem(&s, &w, demand - reduction, m_z);
    for j in 0..n {
        let f = out.force_n[j];
        assert!(f.is_finite());
        match idx.iter().position(|&i| i == j) {
            Some(k) => assert!(f.abs() <= c[k], "wheel {j}: |{f}| > {}", c[k]),
            None => assert_eq!(f, if w.avail[j] > 0.0 { 0.0 } else { w.fixed[j] }),
        }
    }
    if idx.is_empty() {
        return 0.0;
    }
    assert_eq!(rep.status, multiaxle_control::AllocationStatus::Solved);
    let x: Vec<f64> = idx
        .iter()
        .zip(&c)
        .map(|(j, c)| out.force_n[*j] / c)
        .collect();
    let p = rp.problem();
    let (jo, jc) = compare_with_clarabel(&p, &x);
    // Feasible demands are met almost exactly (when nothing binds) and never flagged.
    if !infeasible && !faults && wear == 0.0 && rp.v[0].abs() < 0.25 && rp.v[1].abs() < 0.25 {
        assert!(!rep.saturated, "{rep:?}");
    }
    ((jo - jc) / jc).abs()
}

#[test]
fn the_allocation_stage_is_optimal_for_the_documented_objective() {
    let mut rng = TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha);
    let mut worst = 0.0f64;
    for case in 0..300 {
        let n = [16, 16, 16, 4, 8, 12][case % 6];
        let faults = case % 4 == 1;
        let infeasible = case % 3 == 2;
        let wear = [0.0, 0.0, 1e-3, 0.1, 1.0][case % 5];
        worst = worst.max(check_stage(&mut rng, n, faults, infeasible, wear));
    }
    println!("largest |J_wls − J_clarabel| / J_clarabel: {worst:e}");
}

#[test]
fn an_infeasible_demand_gets_the_least_squares_answer_and_the_flag() {
    let mut rng = TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha);
    let w = Wheels::new(&mut rng, 16, false);
    let cap: f64 = w.motor.iter().sum();
    let input = w.input(5.0 * cap, 0.0, 0.0);
    let mut out = AllocationOutput::ZERO;
    let mut state = AllocationState::EMPTY;
    let rep = Allocation::wls().allocate(&input, &mut state, &mut out);
    assert!(rep.saturated);
    // Least squares on the drive force with nothing else asked: every wheel at its upper
    // bound (no wheel can add more), within the documented box.
    for j in 0..16 {
        let (lo, hi) = out.bounds_n[j];
        assert!(lo <= hi && out.force_n[j] <= hi && out.force_n[j] >= lo);
    }
    let total: f64 = out.force_n[..16].iter().sum();
    let his: f64 = out.bounds_n[..16].iter().map(|b| b.1).sum();
    // The yaw row (weight 10) keeps the forces from all reaching their upper bounds only if
    // that would leave a yaw moment; the drive force is at least the box's yaw-free share.
    assert!(total > 0.5 * his, "{total} of {his}");
    assert!(rep.force_error_n < 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Warm starts from the previous sample give the same optimum as a cold start on a
    /// slowly changing demand.
    #[test]
    fn warm_start_reaches_the_cold_optimum(seed in any::<u64>(), n in 2usize..=16) {
        let mut rng = TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::ChaCha,
            &seed.to_le_bytes().repeat(4),
        );
        let n = 2 * (n / 2).max(1);
        let w = Wheels::new(&mut rng, n, true);
        let cap: f64 = w.motor.iter().sum::<f64>().max(1.0);
        let mut warm = AllocationState::EMPTY;
        let alloc = Allocation::wls();
        for k in 0..20 {
            let t = k as f64 / 20.0;
            let input = w.input(0.8 * cap * t, 0.0, 2.0 * cap * (3.0 * t).sin());
            let (mut a, mut b) = (AllocationOutput::ZERO, AllocationOutput::ZERO);
            alloc.allocate(&input, &mut warm, &mut a);
            let mut cold = AllocationState::EMPTY;
            alloc.allocate(&input, &mut cold, &mut b);
            for j in 0..n {
                let scale = a.bounds_n[j].1.abs().max(1.0);
                prop_assert!((a.force_n[j] - b.force_n[j]).abs() <= 1e-6 * scale,
                    "step {k} wheel {j}: {} vs {}", a.force_n[j], b.force_n[j]);
            }
        }
    }
}
