//! Small dense matrices for the optimal preview driver's design (a few tens of states): the
//! products, a Gauss–Jordan inverse, the matrix exponential for the zero-order-hold
//! discretisation and the discrete algebraic Riccati equation (DARE).
//!
//! Sizes are fixed by the caller; a size mismatch is a programming error inside this crate,
//! so the functions are private to it and assume consistent shapes.

/// A dense row-major matrix.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Mat {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Mat {
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    pub fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = 1.0;
        }
        m
    }

    pub fn transpose(&self) -> Self {
        let mut t = Self::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                t[(j, i)] = self[(i, j)];
            }
        }
        t
    }

    /// The product self·b. Each entry sums a_ik b_kj in increasing k, skipping a_ik = 0; the
    /// loops run over whole rows (no index arithmetic, no bounds checks) so that the
    /// compiler vectorises across j, which leaves every entry's sequence of operations, and
    /// so its bits, unchanged.
    ///
    /// Each row k of b is run over only from its first to its last non-zero column (the
    /// Riccati iterates of the preview driver are block-sparse: its delay register is a
    /// shift register). A term left out is a finite a_ik times an exact zero, ±0, and adding
    /// ±0 leaves every sum as it was: a sum starts at +0 and, rounding to nearest, can only
    /// become −0 by adding −0 to −0, so it never is −0 and x + (±0) = x for every x (NaN and
    /// ±∞ included). A non-finite a_ik runs over the whole row, so that ∞·0 still gives NaN.
    pub fn mul(&self, b: &Mat) -> Mat {
        let mut c = Mat::zeros(self.rows, b.cols);
        if self.cols == 0 || b.cols == 0 {
            return c;
        }
        let spans = nonzero_spans(b);
        let rows = self.data.chunks_exact(self.cols);
        for (arow, crow) in rows.zip(c.data.chunks_exact_mut(b.cols)) {
            let terms = arow.iter().zip(b.data.chunks_exact(b.cols)).zip(&spans);
            for ((&a, brow), &(lo, hi)) in terms {
                if a == 0.0 {
                    continue;
                }
                let (lo, hi) = if a.is_finite() { (lo, hi) } else { (0, b.cols) };
                for (cj, bj) in crow[lo..hi].iter_mut().zip(&brow[lo..hi]) {
                    *cj += a * bj;
                }
            }
        }
        c
    }

    pub fn add(&self, b: &Mat) -> Mat {
        let mut c = self.clone();
        for (x, y) in c.data.iter_mut().zip(&b.data) {
            *x += y;
        }
        c
    }

    pub fn sub(&self, b: &Mat) -> Mat {
        let mut c = self.clone();
        for (x, y) in c.data.iter_mut().zip(&b.data) {
            *x -= y;
        }
        c
    }

    pub fn scale(&self, s: f64) -> Mat {
        let mut c = self.clone();
        c.data.iter_mut().for_each(|x| *x *= s);
        c
    }

    /// Largest absolute row sum (the induced ∞-norm).
    pub fn norm_inf(&self) -> f64 {
        (0..self.rows)
            .map(|i| (0..self.cols).map(|j| self[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// (A + Aᵀ)/2: keeps Riccati iterates exactly symmetric against round-off drift.
    /// One pass, with the operations of `self.add(&self.transpose()).scale(0.5)` per entry.
    pub fn symmetrised(&self) -> Mat {
        let n = self.rows;
        let mut c = Mat::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                c.data[i * n + j] = (self.data[i * n + j] + self.data[j * n + i]) * 0.5;
            }
        }
        c
    }

    /// The inverse by Gauss–Jordan elimination with partial pivoting; `None` when a pivot is
    /// below 1e-14 of the matrix norm (numerically singular) or a value is not finite.
    ///
    /// The reduced matrix is kept only right of the current pivot column: once column k has
    /// been eliminated, columns ≤ k of it are never read again (pivot search, scaling and
    /// updates of later steps read columns > k only), so not updating them leaves every
    /// value that is read, and so the inverse, bit for bit as with whole rows.
    pub fn inverse(&self) -> Option<Mat> {
        let n = self.rows;
        let mut a = self.clone();
        let mut inv = Mat::identity(n);
        let tiny = 1e-14 * self.norm_inf().max(f64::MIN_POSITIVE);
        let (mut pivot_a, mut pivot_inv) = (vec![0.0; n], vec![0.0; n]);
        for col in 0..n {
            let (pivot, best) = (col..n)
                .map(|r| (r, a[(r, col)].abs()))
                .fold((col, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            if !(best > tiny && best.is_finite()) {
                return None;
            }
            if pivot != col {
                for j in 0..n {
                    a.data.swap(col * n + j, pivot * n + j);
                    inv.data.swap(col * n + j, pivot * n + j);
                }
            }
            let p = a[(col, col)];
            a.data[col * n + col..(col + 1) * n]
                .iter_mut()
                .for_each(|x| *x /= p);
            inv.data[col * n..(col + 1) * n]
                .iter_mut()
                .for_each(|x| *x /= p);
            // The pivot rows do not change while the other rows are reduced, so copies of
            // them give the same values and let the row updates run over whole slices.
            pivot_a[col + 1..].copy_from_slice(&a.data[col * n + col + 1..(col + 1) * n]);
            pivot_inv.copy_from_slice(&inv.data[col * n..(col + 1) * n]);
            let rows = a.data.chunks_exact_mut(n).zip(inv.data.chunks_exact_mut(n));
            for (r, (ar, ir)) in rows.enumerate() {
                let f = ar[col];
                if r == col || f == 0.0 {
                    continue;
                }
                for (x, p) in ar[col + 1..].iter_mut().zip(&pivot_a[col + 1..]) {
                    *x -= f * p;
                }
                for (x, p) in ir.iter_mut().zip(&pivot_inv) {
                    *x -= f * p;
                }
            }
        }
        Some(inv)
    }

    /// e^A by scaling and squaring: A / 2^s has norm ≤ 1/2, where the Taylor series to
    /// order 20 is exact to round-off (the remainder is below 0.5^21 / 21! ≈ 1e-26).
    pub fn expm(&self) -> Mat {
        let norm = self.norm_inf();
        let s = if norm > 0.5 {
            (norm / 0.5).log2().ceil() as i32
        } else {
            0
        };
        let a = self.scale(0.5f64.powi(s));
        let n = self.rows;
        let mut sum = Mat::identity(n);
        let mut term = Mat::identity(n);
        for k in 1..=20 {
            term = term.mul(&a).scale(1.0 / k as f64);
            sum = sum.add(&term);
        }
        for _ in 0..s {
            sum = sum.mul(&sum);
        }
        sum
    }

    pub fn is_finite(&self) -> bool {
        self.data.iter().all(|v| v.is_finite())
    }
}

/// For each row of `m`, the columns \[lo, hi) from its first to its last non-zero entry
/// (NaN counts as non-zero); (0, 0) for a row of zeros.
fn nonzero_spans(m: &Mat) -> Vec<(usize, usize)> {
    m.data
        .chunks_exact(m.cols)
        .map(|r| match r.iter().position(|x| *x != 0.0) {
            None => (0, 0),
            Some(lo) => (
                lo,
                r.len() - r.iter().rev().take_while(|x| **x == 0.0).count(),
            ),
        })
        .collect()
}

/// A matrix stored by its non-zero entries, row by row in increasing column: for products
/// with a vector that is applied many times (the preview series), where a dense row loop
/// would spend most of its time testing the zeros of a sparse matrix.
pub(crate) struct SparseRows {
    /// Start of each row's entries in `entries`, and the end of the last.
    starts: Vec<usize>,
    /// (column, value) of the non-zero entries.
    entries: Vec<(usize, f64)>,
}

impl SparseRows {
    /// The non-zero entries of `m` (NaN counts as non-zero).
    pub fn of(m: &Mat) -> Self {
        let mut starts = Vec::with_capacity(m.rows + 1);
        let mut entries = Vec::new();
        starts.push(0);
        if m.cols > 0 {
            for row in m.data.chunks_exact(m.cols) {
                let nz = row.iter().enumerate().filter(|(_, a)| **a != 0.0);
                entries.extend(nz.map(|(k, &a)| (k, a)));
                starts.push(entries.len());
            }
        } else {
            starts.resize(m.rows + 1, 0);
        }
        Self { starts, entries }
    }

    /// out = M·x, each entry summed from +0 over the non-zero a_ik in increasing k: the
    /// operations, and so the bits, of [`Mat::mul`] by the column x.
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        for (o, w) in out.iter_mut().zip(self.starts.windows(2)) {
            let mut c = 0.0;
            for &(k, a) in &self.entries[w[0]..w[1]] {
                c += a * x[k];
            }
            *o = c;
        }
    }
}

impl core::ops::Index<(usize, usize)> for Mat {
    type Output = f64;
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.data[i * self.cols + j]
    }
}

impl core::ops::IndexMut<(usize, usize)> for Mat {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.data[i * self.cols + j]
    }
}

/// The stabilising solution P of the DARE P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q for a
/// single input (B a column, R a positive scalar), by the structure-preserving doubling
/// algorithm (SDA; Chu, Fan, Lin & Wang 2004, "Structure-preserving algorithms for periodic
/// discrete-time algebraic Riccati equations", Int. J. Control 77(8)):
///
/// ```text
/// A₀ = A, G₀ = B R⁻¹ Bᵀ, H₀ = Q
/// W = I + G_k H_k
/// A_{k+1} = A_k W⁻¹ A_k,  G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k
/// ```
///
/// H_k → P quadratically (each step doubles the horizon of the equivalent Riccati
/// difference equation), so 60 steps reach any horizon of interest. `None` if an inverse
/// fails or the iteration has not settled to a relative change of 1e-13.
pub(crate) fn dare_single_input(a: &Mat, b: &Mat, q: &Mat, r: f64) -> Option<Mat> {
    let n = a.rows;
    let mut ak = a.clone();
    let mut gk = b.mul(&b.transpose()).scale(1.0 / r);
    let mut hk = q.clone();
    for _ in 0..60 {
        let w_inv = Mat::identity(n).add(&gk.mul(&hk)).inverse()?;
        let ak_t = ak.transpose();
        let h_next = hk.add(&ak_t.mul(&hk).mul(&w_inv).mul(&ak)).symmetrised();
        let change = h_next.sub(&hk).norm_inf();
        let size = h_next.norm_inf();
        hk = h_next;
        if !hk.is_finite() {
            return None;
        }
        if change <= 1e-13 * size {
            return Some(hk);
        }
        // A_{k+1} and G_{k+1} only when the iteration goes on (the last step needs H only).
        let a_w = ak.mul(&w_inv);
        gk = gk.add(&a_w.mul(&gk).mul(&ak_t)).symmetrised();
        ak = a_w.mul(&ak);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(rows: usize, cols: usize, v: &[f64]) -> Mat {
        Mat {
            rows,
            cols,
            data: v.to_vec(),
        }
    }

    /// The row-slice product gives the bits of the plain indexed triple loop (same order of
    /// operations per entry, zeros of the left factor skipped), here on a 7 × 5 by 5 × 3
    /// product with zeros and values of mixed magnitude.
    #[test]
    fn product_matches_the_indexed_loop_to_the_bit() {
        let v = |i: usize| ((i * 37 % 11) as f64 - 5.0) * 10f64.powi((i % 7) as i32 - 3) / 3.0;
        let a = Mat {
            rows: 7,
            cols: 5,
            data: (0..35)
                .map(|i| if i % 4 == 0 { 0.0 } else { v(i) })
                .collect(),
        };
        let b = Mat {
            rows: 5,
            cols: 3,
            data: (0..15).map(|i| v(i + 50)).collect(),
        };
        let mut want = Mat::zeros(7, 3);
        for i in 0..7 {
            for k in 0..5 {
                if a[(i, k)] != 0.0 {
                    for j in 0..3 {
                        want[(i, j)] += a[(i, k)] * b[(k, j)];
                    }
                }
            }
        }
        let got = a.mul(&b);
        assert!(got
            .data
            .iter()
            .zip(&want.data)
            .all(|(g, w)| g.to_bits() == w.to_bits()));
    }

    /// The plain triple loop over every term (no zero skipped) against the span-limited
    /// product and the sparse matrix-vector product, on block-sparse factors with zero rows,
    /// zero columns, signed zeros and values of mixed magnitude: the same bits.
    #[test]
    fn structured_products_match_the_plain_product_to_the_bit() {
        let v = |i: usize| ((i * 37 % 11) as f64 - 5.0) * 10f64.powi((i % 7) as i32 - 3) / 3.0;
        // A shift-register-like pattern: a dense top-left block, a sub-diagonal, a last
        // column, an empty row and −0 entries.
        let n = 9;
        let pattern = |i: usize, j: usize| {
            (i < 3 && j < 3) || (i > 3 && j + 1 == i) || (i < 3 && j == n - 1) || (i + j) % 5 == 0
        };
        let make = |seed: usize, neg_zero: bool| Mat {
            rows: n,
            cols: n,
            data: (0..n * n)
                .map(|e| {
                    let (i, j) = (e / n, e % n);
                    if i == 3 {
                        0.0
                    } else if pattern(i, j) {
                        v(e + seed)
                    } else if neg_zero && e % 3 == 0 {
                        -0.0
                    } else {
                        0.0
                    }
                })
                .collect(),
        };
        let plain = |a: &Mat, b: &Mat| {
            let mut c = Mat::zeros(a.rows, b.cols);
            for i in 0..a.rows {
                for j in 0..b.cols {
                    let mut s = 0.0;
                    for k in 0..a.cols {
                        s += a[(i, k)] * b[(k, j)];
                    }
                    c[(i, j)] = s;
                }
            }
            c
        };
        let bits = |m: &Mat| m.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (sa, sb) in [(0, 5), (3, 8), (1, 1)] {
            for neg in [false, true] {
                let (a, b) = (make(sa, neg), make(sb, !neg));
                assert_eq!(bits(&a.mul(&b)), bits(&plain(&a, &b)));
                assert_eq!(
                    bits(&b.transpose().mul(&a)),
                    bits(&plain(&b.transpose(), &a))
                );
                // The sparse matrix-vector product against the product by a column.
                let x = Mat {
                    rows: n,
                    cols: 1,
                    data: (0..n)
                        .map(|k| if k % 4 == 1 { 0.0 } else { v(k + sb) })
                        .collect(),
                };
                let mut out = vec![f64::NAN; n];
                SparseRows::of(&a).mul_vec(&x.data, &mut out);
                let want = plain(&a, &x);
                assert_eq!(
                    out.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    bits(&want)
                );
            }
        }
        // A non-finite factor still meets the zeros it multiplies (∞·0 = NaN).
        let mut a = make(0, false);
        a[(0, 4)] = f64::INFINITY;
        let b = make(5, false);
        let (got, want) = (a.mul(&b), plain(&a, &b));
        assert!(got
            .data
            .iter()
            .zip(&want.data)
            .all(|(g, w)| g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan())));
    }

    /// Gauss–Jordan on whole rows (the elimination before the reduced matrix was kept right
    /// of the pivot only), as the reference for the bits of [`Mat::inverse`].
    fn inverse_whole_rows(m: &Mat) -> Option<Mat> {
        let n = m.rows;
        let (mut a, mut inv) = (m.clone(), Mat::identity(n));
        let tiny = 1e-14 * m.norm_inf().max(f64::MIN_POSITIVE);
        for col in 0..n {
            let (pivot, best) = (col..n)
                .map(|r| (r, a[(r, col)].abs()))
                .fold((col, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            if !(best > tiny && best.is_finite()) {
                return None;
            }
            for j in 0..n {
                a.data.swap(col * n + j, pivot * n + j);
                inv.data.swap(col * n + j, pivot * n + j);
            }
            let p = a[(col, col)];
            for j in 0..n {
                a[(col, j)] /= p;
                inv[(col, j)] /= p;
            }
            for r in 0..n {
                let f = a[(r, col)];
                if r == col || f == 0.0 {
                    continue;
                }
                for j in 0..n {
                    let (pa, pi) = (a[(col, j)], inv[(col, j)]);
                    a[(r, j)] -= f * pa;
                    inv[(r, j)] -= f * pi;
                }
            }
        }
        Some(inv)
    }

    #[test]
    fn inverse_matches_whole_row_elimination_to_the_bit() {
        let v = |i: usize| ((i * 37 % 11) as f64 - 5.0) * 10f64.powi((i % 7) as i32 - 3) / 3.0;
        for (n, seed) in [(1, 0), (5, 3), (9, 7), (21, 1)] {
            // Diagonally weighted, with zeros and negative pivots (signed zeros in the rows).
            let m = Mat {
                rows: n,
                cols: n,
                data: (0..n * n)
                    .map(|e| {
                        let (i, j) = (e / n, e % n);
                        match (i == j, (e + seed) % 3) {
                            (true, _) => -4.0 - v(e + seed).abs(),
                            (false, 0) => 0.0,
                            _ => v(e + seed),
                        }
                    })
                    .collect(),
            };
            let (got, want) = (m.inverse().unwrap(), inverse_whole_rows(&m).unwrap());
            let bits = |m: &Mat| m.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "n {n}");
        }
    }

    /// Uniform in [−1, 1) from a fixed seed (SplitMix64), so the matrices below are the same
    /// on every run without a random-number dependency.
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// `m` with its diagonal replaced by ±(Σ_{j≠i} |m_ij| + 1 + w_i), w_i ∈ [0, 2), signs
    /// alternating: strictly diagonally dominant by rows with a margin of at least 1.
    fn dominant(mut m: Mat, state: &mut u64) -> Mat {
        for i in 0..m.rows {
            let off: f64 = (0..m.cols)
                .filter(|&j| j != i)
                .map(|j| m[(i, j)].abs())
                .sum();
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            m[(i, i)] = sign * (off + 2.0 + uniform(state));
        }
        m
    }

    /// The plain triple loop (independent of [`Mat::mul`]).
    /// A dense `n`×`n` matrix of uniform entries made diagonally dominant ([`dominant`]).
    fn dense_dominant(n: usize, state: &mut u64) -> Mat {
        let mut m = Mat::zeros(n, n);
        for x in &mut m.data {
            *x = uniform(state);
        }
        dominant(m, state)
    }

    fn plain_product(a: &Mat, b: &Mat) -> Mat {
        let mut c = Mat::zeros(a.rows, b.cols);
        for i in 0..a.rows {
            for j in 0..b.cols {
                c[(i, j)] = (0..a.cols).map(|k| a[(i, k)] * b[(k, j)]).sum();
            }
        }
        c
    }

    /// A·A⁻¹ = I and A⁻¹·A = I within the round-off the condition number allows, for 21 × 21
    /// matrices of the design's size: a dense one and one with the design's exact-zero
    /// blocks (a dense plant block fed by the last column, a shift register below it).
    ///
    /// The bound: a strictly row-diagonally-dominant A with margin δ = min_i (|a_ii| −
    /// Σ_{j≠i} |a_ij|) has ‖A⁻¹‖∞ ≤ 1/δ (Varah 1975), so κ∞(A) ≤ ‖A‖∞/δ. The computed inverse X
    /// of an elimination with a growth factor ≤ 2 (so it is for diagonal dominance) has a
    /// residual ‖AX − I‖∞ of order n ε κ∞; the tolerance is 4 n ε ‖A‖∞/δ (5e-13 for the
    /// dense matrix, whose κ∞ bound is 26; 1.3e-13 for the block one, 7). A wrong inverse
    /// leaves a residual of order 1.
    #[test]
    fn inverse_times_the_matrix_is_the_identity_within_its_condition() {
        let n = 21;
        let mut state = 0x5EED_2026;
        let dense = dense_dominant(n, &mut state);
        // The pattern of I − Φ_cᵀ and of I + G H: plant rows 0..6 dense and fed by the
        // oldest command (column n − 1); row 6 the newest command (its diagonal only); the
        // register below it a sub-diagonal; every other entry an exact zero.
        let mut blocks = Mat::zeros(n, n);
        for i in 0..6 {
            for j in 0..6 {
                blocks[(i, j)] = uniform(&mut state);
            }
            blocks[(i, n - 1)] = uniform(&mut state);
        }
        for i in 7..n {
            blocks[(i, i - 1)] = uniform(&mut state);
        }
        let blocks = dominant(blocks, &mut state);
        // The zeros are still exact (only the diagonal was set): 71 non-zero entries.
        assert_eq!(
            blocks.data.iter().filter(|x| **x == 0.0).count(),
            441 - 36 - 6 - 15 - 14
        );
        for (name, a) in [("dense", &dense), ("blocks", &blocks)] {
            let margin = (0..n)
                .map(|i| {
                    let off: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
                    a[(i, i)].abs() - off
                })
                .fold(f64::INFINITY, f64::min);
            assert!(margin >= 1.0, "{name}: margin {margin}");
            let kappa_bound = a.norm_inf() / margin;
            let tol = 4.0 * n as f64 * f64::EPSILON * kappa_bound;
            let x = a.inverse().unwrap();
            let eye = Mat::identity(n);
            for (side, p) in [("A·X", plain_product(a, &x)), ("X·A", plain_product(&x, a))] {
                let residual = p.sub(&eye).norm_inf();
                assert!(residual <= tol, "{name} {side}: {residual:e} > {tol:e}");
            }
        }
    }

    /// Singular and non-finite matrices of the design's size give `None`, as the docs
    /// promise: an exact zero column (a state that nothing feeds), a row that is a
    /// combination of two others (a pivot of round-off size, far below 1e-14 of the norm)
    /// and a NaN or an infinity.
    #[test]
    fn singular_or_non_finite_matrices_have_no_inverse() {
        let n = 21;
        let a = dense_dominant(n, &mut 0x5EED_2027);
        assert!(a.inverse().is_some(), "the matrix the others are made from");
        let mut zero_column = a.clone();
        (0..n).for_each(|i| zero_column[(i, 9)] = 0.0);
        let mut combination = a.clone();
        for j in 0..n {
            combination[(20, j)] = 2.0 * a[(3, j)] - 0.5 * a[(11, j)];
        }
        let mut nan = a.clone();
        nan[(5, 7)] = f64::NAN;
        let mut inf = a.clone();
        inf[(0, 0)] = f64::INFINITY;
        for (name, m) in [
            ("zero column", zero_column),
            ("combination", combination),
            ("NaN", nan),
            ("infinity", inf),
        ] {
            assert!(m.inverse().is_none(), "{name}");
        }
    }

    #[test]
    fn inverse_of_a_known_matrix() {
        // [[4, 7], [2, 6]]⁻¹ = [[0.6, −0.7], [−0.2, 0.4]] (det 10).
        let inv = mat(2, 2, &[4.0, 7.0, 2.0, 6.0]).inverse().unwrap();
        let want = [0.6, -0.7, -0.2, 0.4];
        for (g, w) in inv.data.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{g} vs {w}");
        }
        assert!(mat(2, 2, &[1.0, 2.0, 2.0, 4.0]).inverse().is_none());
    }

    #[test]
    fn expm_of_a_rotation_generator_and_a_nilpotent() {
        // exp([[0, −w], [w, 0]] t) is the rotation by w t.
        let th = 2.7;
        let e = mat(2, 2, &[0.0, -th, th, 0.0]).expm();
        let want = [th.cos(), -th.sin(), th.sin(), th.cos()];
        for (g, w) in e.data.iter().zip(want) {
            assert!((g - w).abs() < 1e-13, "{g} vs {w}");
        }
        // exp([[0, 1], [0, 0]] t) = [[1, t], [0, 1]] exactly.
        let e = mat(2, 2, &[0.0, 3.0, 0.0, 0.0]).expm();
        assert!((e[(0, 1)] - 3.0).abs() < 1e-14 && (e[(0, 0)] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn scalar_dare_matches_its_closed_form() {
        // n = 1: p = a² p − a² p² b² / (r + b² p) + q  ⇔  b² p² + (r − a² r − q b²) p − q r = 0.
        let (a, b, q, r) = (1.2, 0.5, 2.0, 0.3);
        let p = dare_single_input(&mat(1, 1, &[a]), &mat(1, 1, &[b]), &mat(1, 1, &[q]), r).unwrap()
            [(0, 0)];
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let want = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!((p - want).abs() < 1e-12 * want, "{p} vs {want}");
    }
}
