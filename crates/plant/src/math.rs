//! Hand-written 3-vector, 3×3 and 6×6 maths: all the plant needs, no allocation.
// Index loops mirror the matrix notation of the derivation.
#![allow(clippy::needless_range_loop)]

use core::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A 3-vector \[units of whatever it holds\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

impl V3 {
    /// Builds a vector from its components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }
    /// The zero vector.
    pub const ZERO: V3 = V3::new(0.0, 0.0, 0.0);
    /// Dot product.
    #[inline]
    pub fn dot(self, o: V3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product self × o.
    #[inline]
    pub fn cross(self, o: V3) -> V3 {
        V3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// As an array.
    #[inline]
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline]
    fn add(self, o: V3) -> V3 {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl AddAssign for V3 {
    #[inline]
    fn add_assign(&mut self, o: V3) {
        self.x += o.x;
        self.y += o.y;
        self.z += o.z;
    }
}
impl Sub for V3 {
    type Output = V3;
    #[inline]
    fn sub(self, o: V3) -> V3 {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for V3 {
    type Output = V3;
    #[inline]
    fn neg(self) -> V3 {
        V3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for V3 {
    type Output = V3;
    #[inline]
    fn mul(self, s: f64) -> V3 {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}

/// A 3×3 matrix, row-major.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct M3(pub [[f64; 3]; 3]);

impl M3 {
    /// The identity.
    pub const IDENTITY: M3 = M3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    /// The zero matrix.
    pub const ZERO: M3 = M3([[0.0; 3]; 3]);
    /// M v.
    #[inline]
    pub fn mul_v(&self, v: V3) -> V3 {
        let m = &self.0;
        V3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
    }
    /// Mᵀ v.
    #[inline]
    pub fn tmul_v(&self, v: V3) -> V3 {
        let m = &self.0;
        V3::new(
            m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z,
            m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
            m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z,
        )
    }
    /// Matrix product self · o.
    #[cfg(test)]
    pub fn mul_m(&self, o: &M3) -> M3 {
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = self.0[i][0] * o.0[0][j] + self.0[i][1] * o.0[1][j] + self.0[i][2] * o.0[2][j];
            }
        }
        M3(r)
    }
    /// The skew (cross-product) matrix \[v\]× with \[v\]× w = v × w.
    #[inline]
    pub fn skew(v: V3) -> M3 {
        M3([[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]])
    }
    /// I − e eᵀ for a unit vector e: the projector onto the plane normal to e.
    pub fn perp_projector(e: V3) -> M3 {
        let a = e.to_array();
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = if i == j { 1.0 } else { 0.0 } - a[i] * a[j];
            }
        }
        M3(r)
    }
    /// Rotation world ← body for ZYX (yaw ψ, pitch θ, roll φ) Tait–Bryan angles (ISO 8855).
    #[cfg(test)]
    pub fn from_euler(roll: f64, pitch: f64, yaw: f64) -> M3 {
        M3::from_euler_trig(&EulerTrig::new(roll, pitch, yaw))
    }

    /// [`M3::from_euler`] from the sines and cosines of the angles.
    #[inline]
    pub fn from_euler_trig(t: &EulerTrig) -> M3 {
        let EulerTrig {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        } = *t;
        M3([
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ])
    }
}

/// Sines and cosines of the ZYX Euler angles (roll φ, pitch θ, yaw ψ), taken once per
/// evaluation and reused by everything that needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerTrig {
    /// sin φ.
    pub sf: f64,
    /// cos φ.
    pub cf: f64,
    /// sin θ.
    pub st: f64,
    /// cos θ.
    pub ct: f64,
    /// sin ψ.
    pub sp: f64,
    /// cos ψ.
    pub cp: f64,
}

impl EulerTrig {
    /// The sines and cosines of roll, pitch and yaw \[rad\].
    #[inline]
    pub fn new(roll: f64, pitch: f64, yaw: f64) -> Self {
        let (sf, cf) = roll.sin_cos();
        let (st, ct) = pitch.sin_cos();
        let (sp, cp) = yaw.sin_cos();
        Self {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        }
    }
}

/// atan x: for |x| ≤ 0.1 (the slip angles of ordinary driving) its Taylor series to x¹⁷
/// (truncation below 1e−18 relative, the result within an ulp or two of the library's),
/// beyond that the library function.
#[inline]
pub fn atan(x: f64) -> f64 {
    if x.abs() <= 0.1 {
        let s = x * x;
        let p = -1.0 / 3.0
            + s * (1.0 / 5.0
                + s * (-1.0 / 7.0
                    + s * (1.0 / 9.0
                        + s * (-1.0 / 11.0
                            + s * (1.0 / 13.0 + s * (-1.0 / 15.0 + s * (1.0 / 17.0)))))));
        x + x * s * p
    } else {
        x.atan()
    }
}

/// Cholesky factorisation M = L Lᵀ of a symmetric positive-definite 6×6 matrix in place: L in
/// the lower triangle of `m`, the reciprocals of its diagonal in `inv_d`, so that the
/// factorisation and both substitutions take six divisions. Returns false if M is not
/// positive definite; a non-finite entry gives a non-finite factor (and result, caught by the
/// plant's state check), never a panic. Kept apart from [`substitute_spd6`] so that a factor can serve several
/// right-hand sides (the plant's re-evaluation after an actuator jump, whose mass matrix is
/// unchanged). Inlined into the evaluation, its only caller in a step (out of line it cost a
/// call per step).
#[inline(always)]
pub fn factor_spd6(m: &mut [[f64; 6]; 6], inv_d: &mut [f64; 6]) -> bool {
    factor_columns(m, inv_d, 0..6)
}

/// [`factor_spd6`] of a matrix whose leading 3×3 block is factored already (its L and the
/// reciprocals of its diagonal in `m` and `inv_d[..3]`, as [`factor_spd6`] leaves them): the
/// rest of the factor, bit for bit the same. For a leading block that does not change between
/// factorisations (the plant's translational mass matrix). Reads the lower triangle only.
#[inline(always)]
pub fn factor_spd6_after_block3(m: &mut [[f64; 6]; 6], inv_d: &mut [f64; 6]) -> bool {
    // Columns 0..3 below the block, as `factor_spd6` computes them (each entry from the
    // entries to its left and the block's, in the same order).
    for j in 0..3 {
        for i in 3..6 {
            let mut s = m[i][j];
            for k in 0..j {
                s -= m[i][k] * m[j][k];
            }
            m[i][j] = s * inv_d[j];
        }
    }
    factor_columns(m, inv_d, 3..6)
}

/// The Cholesky columns `columns` of [`factor_spd6`], the columns left of them done: each
/// column's diagonal, then its entries below. False at a diagonal that is not positive.
#[inline(always)]
fn factor_columns(
    m: &mut [[f64; 6]; 6],
    inv_d: &mut [f64; 6],
    columns: std::ops::Range<usize>,
) -> bool {
    for j in columns {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        m[j][j] = d;
        let inv = 1.0 / d;
        inv_d[j] = inv;
        for i in (j + 1)..6 {
            let mut s = m[i][j];
            for k in 0..j {
                s -= m[i][k] * m[j][k];
            }
            m[i][j] = s * inv;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place (b is overwritten by x) with the factor of [`factor_spd6`]:
/// forward, then backward substitution.
#[inline(always)]
pub fn substitute_spd6(l: &[[f64; 6]; 6], inv_d: &[f64; 6], b: &mut [f64; 6]) {
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * b[k];
        }
        b[i] = s * inv_d[i];
    }
    for i in (0..6).rev() {
        let mut s = b[i];
        for k in (i + 1)..6 {
            s -= l[k][i] * b[k];
        }
        b[i] = s * inv_d[i];
    }
}

/// Solves a dense n×n system by Gaussian elimination with partial pivoting (used only when
/// settling, not in the step). Returns None if singular.
pub fn solve_dense(a: &mut [Vec<f64>], b: &mut [f64]) -> Option<()> {
    let n = b.len();
    for c in 0..n {
        let mut p = c;
        for r in (c + 1)..n {
            if a[r][c].abs() > a[p][c].abs() {
                p = r;
            }
        }
        if a[p][c].abs() < 1e-300 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in (c + 1)..n {
            let f = a[r][c] / a[c][c];
            if f != 0.0 {
                for k in c..n {
                    a[r][k] -= f * a[c][k];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for k in (r + 1)..n {
            s -= a[r][k] * b[k];
        }
        b[r] = s / a[r][r];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves() {
        let mut m = [[0.0; 6]; 6];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = if i == j {
                    10.0
                } else {
                    1.0 / (1.0 + (i + j) as f64)
                };
            }
        }
        let x = [1.0, -2.0, 3.0, 0.5, -0.25, 4.0];
        let mut b = [0.0; 6];
        for i in 0..6 {
            b[i] = (0..6).map(|j| m[i][j] * x[j]).sum();
        }
        let mut mm = m;
        let mut inv_d = [0.0; 6];
        assert!(factor_spd6(&mut mm, &mut inv_d));
        substitute_spd6(&mm, &inv_d, &mut b);
        // The factor from a factored leading block is the same to the bit.
        let mut block = [[0.0; 6]; 6];
        let mut block_inv_d = [0.0; 6];
        for i in 0..3 {
            block[i][..3].copy_from_slice(&mm[i][..3]);
        }
        block_inv_d[..3].copy_from_slice(&inv_d[..3]);
        block[3..6].copy_from_slice(&m[3..6]);
        assert!(factor_spd6_after_block3(&mut block, &mut block_inv_d));
        for i in 0..6 {
            assert_eq!(block[i][..=i], mm[i][..=i]);
        }
        assert_eq!(block_inv_d, inv_d);
        for i in 0..6 {
            assert!((b[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn atan_agrees_with_the_library() {
        let mut worst = 0.0_f64;
        for k in -100_000..=100_000 {
            let x = 0.12 * k as f64 / 100_000.0;
            let d = (atan(x) - x.atan()).abs() / x.atan().abs().max(1e-300);
            worst = worst.max(d);
        }
        assert!(worst < 4.0 * f64::EPSILON, "{worst:e}");
        assert!(atan(f64::NAN).is_nan() && atan(0.0) == 0.0);
        assert_eq!(atan(f64::INFINITY), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn euler_rotation_is_orthonormal() {
        let r = M3::from_euler(0.1, -0.2, 2.0);
        let p = r.mul_m(&M3([0, 1, 2].map(|i| [0, 1, 2].map(|j| r.0[j][i]))));
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((p.0[i][j] - e).abs() < 1e-14);
            }
        }
    }
}
