//! The linear 2-DOF N-axle model (SPEC §3, paper eqs. (1)–(5)) and its steady-state and
//! feed-forward gains (paper eqs. (7)–(12)).
//!
//! Per axle i, with axle cornering stiffness k_i (both tires), position x_i from the CG and
//! steering ratio ρ_i = δ_i / δ_f:
//!
//! ```text
//! F_y,i  = k_i (ρ_i δ_f − β − x_i r / u)
//! m u (β' + r) = Σ F_y,i
//! I_z r'       = Σ x_i F_y,i + M_z
//! ```
//!
//! With the sums C0 = Σk, C1 = Σk x, C2 = Σk x², D0 = Σk ρ, D1 = Σk x ρ, the steady yaw gain is
//! r/δ_f = u / (L_eq (1 + K u²)) with K = −m C1 / (C0 C2 − C1²) (the stability factor) and
//! L_eq = (C0 C2 − C1²) / (C0 D1 − C1 D0) (the equivalent wheelbase).

use crate::MAX_AXLES;

/// One axle as the linear model sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearAxle {
    /// Longitudinal position of the axle relative to the whole-vehicle CG, positive ahead \[m\].
    pub x_m: f64,
    /// Cornering stiffness of the whole axle (both tires) at its static load \[N/rad\], > 0.
    pub cornering_stiffness_n_per_rad: f64,
    /// Linear steering ratio ρ_i = δ_i / δ_1 \[–\]; 1 for the first axle, 0 for a fixed axle.
    pub steer_ratio: f64,
}

/// Why a [`LinearVehicle`] could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinearError {
    /// Fewer than two axles, or more than [`MAX_AXLES`].
    AxleCount,
    /// Mass or yaw inertia not finite and positive.
    MassOrInertia,
    /// An axle position, stiffness or ratio is not finite, or a stiffness is not positive.
    /// Carries the 0-based axle index.
    Axle(usize),
    /// The reference axle index is out of range, or the reference axle coincides with axle 1.
    ReferenceAxle,
}

impl core::fmt::Display for LinearError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LinearError::AxleCount => write!(f, "a vehicle needs between 2 and {MAX_AXLES} axles"),
            LinearError::MassOrInertia => write!(f, "mass and yaw inertia must be finite and > 0"),
            LinearError::Axle(i) => write!(
                f,
                "axle {} has a non-finite value or a cornering stiffness that is not > 0",
                i + 1
            ),
            LinearError::ReferenceAxle => {
                write!(f, "the reference axle must exist and lie apart from axle 1")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for LinearError {}

/// The vehicle data of the linear 2-DOF model: whole-vehicle mass and yaw inertia and up to
/// [`MAX_AXLES`] axles, stored by value (no allocation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearVehicle {
    mass_kg: f64,
    yaw_inertia_kg_m2: f64,
    axles: [LinearAxle; MAX_AXLES],
    axle_count: usize,
    reference_axle: usize,
}

/// The continuous-time state-space form X' = A X + B δ_f + H M_z of the 2-DOF model at one
/// speed, X = \[β (rad), r (rad/s)\]ᵀ (SPEC §3). h1 = 0 always.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateSpace {
    /// Speed the matrices were built at \[m/s\].
    pub speed_mps: f64,
    /// A = [\[a11, a12\], \[a21, a22\]]: a11 \[1/s\], a12 \[–\], a21 \[1/s²\], a22 \[1/s\].
    pub a: [[f64; 2]; 2],
    /// B = \[b1 (1/s), b2 (1/s²)\]: response to the first-axle steering angle.
    pub b: [f64; 2],
    /// h2 = 1 / I_z \[1/(kg·m²)\]: response of r' to the yaw moment (h1 = 0).
    pub h2: f64,
}

impl LinearVehicle {
    /// Builds the model data. `reference_axle` is the 0-based index k of the non-steered axle
    /// through which the kinematic turn centre passes (the paper's axle 5 is index 4).
    pub fn new(
        mass_kg: f64,
        yaw_inertia_kg_m2: f64,
        axles: &[LinearAxle],
        reference_axle: usize,
    ) -> Result<Self, LinearError> {
        if axles.len() < 2 || axles.len() > MAX_AXLES {
            return Err(LinearError::AxleCount);
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(mass_kg) || !positive(yaw_inertia_kg_m2) {
            return Err(LinearError::MassOrInertia);
        }
        for (i, a) in axles.iter().enumerate() {
            if !a.x_m.is_finite()
                || !positive(a.cornering_stiffness_n_per_rad)
                || !a.steer_ratio.is_finite()
            {
                return Err(LinearError::Axle(i));
            }
        }
        if reference_axle >= axles.len() || axles[0].x_m == axles[reference_axle].x_m {
            return Err(LinearError::ReferenceAxle);
        }
        let mut stored = [LinearAxle::default(); MAX_AXLES];
        stored[..axles.len()].copy_from_slice(axles);
        Ok(Self {
            mass_kg,
            yaw_inertia_kg_m2,
            axles: stored,
            axle_count: axles.len(),
            reference_axle,
        })
    }

    /// Whole-vehicle mass m \[kg\].
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Whole-vehicle yaw inertia I_z about the CG \[kg·m²\].
    pub fn yaw_inertia_kg_m2(&self) -> f64 {
        self.yaw_inertia_kg_m2
    }

    /// The axles, front to rear.
    pub fn axles(&self) -> &[LinearAxle] {
        &self.axles[..self.axle_count]
    }

    /// 0-based index k of the reference axle.
    pub fn reference_axle(&self) -> usize {
        self.reference_axle
    }

    /// Calls `bit` with the exact bits of every field, in a fixed order: the axle count and
    /// the reference axle, mass, yaw inertia, then each axle's position, cornering stiffness
    /// and steering ratio, front to rear. Two vehicles give the same sequence exactly when
    /// every field is bit-equal (0.0 and −0.0 differ), and the count comes before the values
    /// it counts, so no vehicle's sequence is a prefix of another's.
    ///
    /// This is what a key of results computed from the vehicle (a cache of designs) is built
    /// from: the fields are private, and reading them through the getters would let a field
    /// added later stay out of such a key unnoticed (one vehicle's result handed to
    /// another). The whole-struct destructuring below fails to compile until a new field is
    /// listed. The axle slots past the count are not listed: only [`Self::new`] writes them
    /// (always the default) and nothing reads them.
    pub fn for_each_bits(&self, mut bit: impl FnMut(u64)) {
        let Self {
            mass_kg,
            yaw_inertia_kg_m2,
            axles,
            axle_count,
            reference_axle,
        } = self;
        bit(*axle_count as u64);
        bit(*reference_axle as u64);
        bit(mass_kg.to_bits());
        bit(yaw_inertia_kg_m2.to_bits());
        for &LinearAxle {
            x_m,
            cornering_stiffness_n_per_rad,
            steer_ratio,
        } in &axles[..*axle_count]
        {
            bit(x_m.to_bits());
            bit(cornering_stiffness_n_per_rad.to_bits());
            bit(steer_ratio.to_bits());
        }
    }

    /// L_1k = x_1 − x_k: first axle to reference axle \[m\] (paper's L_15).
    pub fn wheelbase_to_reference_m(&self) -> f64 {
        self.axles[0].x_m - self.axles[self.reference_axle].x_m
    }

    /// l_k = −x_k: distance of the reference axle behind the CG \[m\] (paper's l_5), eq. (8).
    pub fn reference_axle_behind_cg_m(&self) -> f64 {
        -self.axles[self.reference_axle].x_m
    }

    /// The sums (C0, C1, C2, D0, D1) = (Σk, Σk x, Σk x², Σk ρ, Σk x ρ).
    fn sums(&self) -> [f64; 5] {
        let mut s = [0.0; 5];
        for a in self.axles() {
            let k = a.cornering_stiffness_n_per_rad;
            s[0] += k;
            s[1] += k * a.x_m;
            s[2] += k * a.x_m * a.x_m;
            s[3] += k * a.steer_ratio;
            s[4] += k * a.x_m * a.steer_ratio;
        }
        s
    }

    /// Stability factor K \[s²/m²\]: K < 0 oversteer, K > 0 understeer (SPEC §3).
    pub fn stability_factor_s2_per_m2(&self) -> f64 {
        let [c0, c1, c2, _, _] = self.sums();
        -self.mass_kg * c1 / (c0 * c2 - c1 * c1)
    }

    /// Equivalent wheelbase L_eq \[m\] in r/δ_f = u / (L_eq (1 + K u²)) (SPEC §3).
    /// Infinite when the steering produces no steady yaw rate (C0 D1 = C1 D0).
    pub fn equivalent_wheelbase_m(&self) -> f64 {
        let [c0, c1, c2, d0, d1] = self.sums();
        (c0 * c2 - c1 * c1) / (c0 * d1 - c1 * d0)
    }

    /// Critical speed sqrt(−1/K) of an oversteering vehicle \[m/s\]; `None` if K ≥ 0.
    pub fn critical_speed_mps(&self) -> Option<f64> {
        let k = self.stability_factor_s2_per_m2();
        (k < 0.0).then(|| libm::sqrt(-1.0 / k))
    }

    /// Characteristic speed sqrt(1/K) of an understeering vehicle \[m/s\]; `None` if K ≤ 0.
    pub fn characteristic_speed_mps(&self) -> Option<f64> {
        let k = self.stability_factor_s2_per_m2();
        (k > 0.0).then(|| libm::sqrt(1.0 / k))
    }

    /// The state-space matrices at forward speed `speed_mps` (SPEC §3). `None` when the speed is
    /// not finite and positive: the model divides by u.
    pub fn state_space(&self, speed_mps: f64) -> Option<StateSpace> {
        if !(speed_mps.is_finite() && speed_mps > 0.0) {
            return None;
        }
        let u = speed_mps;
        let m = self.mass_kg;
        let iz = self.yaw_inertia_kg_m2;
        let [c0, c1, c2, d0, d1] = self.sums();
        Some(StateSpace {
            speed_mps: u,
            a: [
                [-c0 / (m * u), -c1 / (m * u * u) - 1.0],
                [-c1 / iz, -c2 / (u * iz)],
            ],
            b: [d0 / (m * u), d1 / iz],
            h2: 1.0 / iz,
        })
    }

    /// The kinematic ("neutral steer") yaw-rate gain u / L_1k \[1/s\], eq. (11).
    pub fn neutral_yaw_gain(&self, speed_mps: f64) -> f64 {
        speed_mps / self.wheelbase_to_reference_m()
    }

    /// The ideal sideslip gain β_d/δ_f = l_k / L_1k \[–\], eq. (8).
    pub fn ideal_sideslip_gain(&self) -> f64 {
        self.reference_axle_behind_cg_m() / self.wheelbase_to_reference_m()
    }

    /// Feed-forward gain G_ff1 \[N·m/rad\] that makes the steady sideslip gain equal to
    /// l_k / L_1k, eq. (9). Non-finite where a12 = 0 (only an understeering vehicle has such a
    /// speed, u² = −Σk x / m); callers guard it (SPEC §4).
    pub fn g_ff1(&self, speed_mps: f64) -> Option<f64> {
        let ss = self.state_space(speed_mps)?;
        let [[a11, a12], [a21, a22]] = ss.a;
        let [b1, b2] = ss.b;
        let det = a11 * a22 - a12 * a21;
        let lk = self.reference_axle_behind_cg_m();
        let l1k = self.wheelbase_to_reference_m();
        Some(lk * det / (l1k * ss.h2 * a12) + (b1 * a22 - b2 * a12) / (ss.h2 * a12))
    }

    /// Feed-forward gain G_ff2 \[N·m/rad\] that makes the steady yaw gain equal to u / L_1k,
    /// eq. (12).
    pub fn g_ff2(&self, speed_mps: f64) -> Option<f64> {
        let ss = self.state_space(speed_mps)?;
        let [[a11, a12], [a21, a22]] = ss.a;
        let [b1, b2] = ss.b;
        let det = a11 * a22 - a12 * a21;
        let l1k = self.wheelbase_to_reference_m();
        Some((b1 * a21 - b2 * a11) / (ss.h2 * a11) - speed_mps * det / (l1k * ss.h2 * a11))
    }
}

impl StateSpace {
    /// det A = a11 a22 − a12 a21. Positive (with trace < 0) means the free motion is stable.
    pub fn determinant(&self) -> f64 {
        self.a[0][0] * self.a[1][1] - self.a[0][1] * self.a[1][0]
    }

    /// Whether both eigenvalues of A have negative real part (trace < 0 and det > 0).
    pub fn is_stable(&self) -> bool {
        self.a[0][0] + self.a[1][1] < 0.0 && self.determinant() > 0.0
    }

    /// X' = A X + B δ_f + H M_z for X = \[β (rad), r (rad/s)\], δ_f \[rad\], M_z \[N·m\].
    pub fn derivative(&self, x: [f64; 2], delta_f_rad: f64, yaw_moment_nm: f64) -> [f64; 2] {
        [
            self.a[0][0] * x[0] + self.a[0][1] * x[1] + self.b[0] * delta_f_rad,
            self.a[1][0] * x[0]
                + self.a[1][1] * x[1]
                + self.b[1] * delta_f_rad
                + self.h2 * yaw_moment_nm,
        ]
    }

    /// Steady sideslip gain β/δ_f \[–\] with M_z = G δ_f, eq. (7). `g` in N·m/rad; 0 for no
    /// yaw moment.
    pub fn sideslip_gain(&self, g_nm_per_rad: f64) -> f64 {
        let [[a11, a12], [a21, a22]] = self.a;
        let [b1, b2] = self.b;
        (-b1 * a22 + b2 * a12 + self.h2 * a12 * g_nm_per_rad) / (a11 * a22 - a12 * a21)
    }

    /// Steady yaw-rate gain r/δ_f \[1/s\] with M_z = G δ_f, eq. (10).
    pub fn yaw_gain(&self, g_nm_per_rad: f64) -> f64 {
        let [[a11, a12], [a21, a22]] = self.a;
        let [b1, b2] = self.b;
        (b1 * a21 - b2 * a11 - self.h2 * a11 * g_nm_per_rad) / (a11 * a22 - a12 * a21)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A textbook car: kf, kr per axle, a ahead, b behind.
    fn car() -> (LinearVehicle, f64, f64, f64, f64, f64) {
        let (m, iz, a, b, kf, kr) = (1500.0, 2500.0, 1.2, 1.5, 100_000.0, 120_000.0);
        let axles = [
            LinearAxle {
                x_m: a,
                cornering_stiffness_n_per_rad: kf,
                steer_ratio: 1.0,
            },
            LinearAxle {
                x_m: -b,
                cornering_stiffness_n_per_rad: kr,
                steer_ratio: 0.0,
            },
        ];
        (
            LinearVehicle::new(m, iz, &axles, 1).unwrap(),
            m,
            a,
            b,
            kf,
            kr,
        )
    }

    #[test]
    fn bicycle_model_textbook_results() {
        let (v, m, a, b, kf, kr) = car();
        let l = a + b;
        // Understeer gradient K_us = m (b kr' ... ) in the Gillespie form: K = m/l² (b/kf − a/kr).
        let k_textbook = m / (l * l) * (b / kf - a / kr);
        assert!((v.stability_factor_s2_per_m2() - k_textbook).abs() < 1e-12 * k_textbook.abs());
        assert!((v.equivalent_wheelbase_m() - l).abs() < 1e-12);
        let vch = (1.0 / k_textbook).sqrt();
        assert!((v.characteristic_speed_mps().unwrap() - vch).abs() < 1e-9);
        assert!(v.critical_speed_mps().is_none());
        for u in [5.0, 20.0, 40.0] {
            let ss = v.state_space(u).unwrap();
            let expected = u / (l * (1.0 + k_textbook * u * u));
            assert!((ss.yaw_gain(0.0) - expected).abs() < 1e-12 * expected);
            // Textbook steady sideslip: β/δ = (b − m a u² / (kr l)) / (l (1 + K u²)).
            let beta = (b - m * a * u * u / (kr * l)) / (l * (1.0 + k_textbook * u * u));
            assert!((ss.sideslip_gain(0.0) - beta).abs() < 1e-12);
        }
    }

    #[test]
    fn feed_forward_gains_hit_their_targets() {
        let (v, ..) = car();
        for u in [3.0, 10.0, 25.0, 40.0] {
            let ss = v.state_space(u).unwrap();
            let g1 = v.g_ff1(u).unwrap();
            let g2 = v.g_ff2(u).unwrap();
            assert!((ss.sideslip_gain(g1) - v.ideal_sideslip_gain()).abs() < 1e-9);
            assert!((ss.yaw_gain(g2) - v.neutral_yaw_gain(u)).abs() < 1e-9 * v.neutral_yaw_gain(u));
        }
    }

    /// The bits of `v` (at most 4 + 3 per axle) and their number.
    fn bits(v: &LinearVehicle) -> ([u64; 4 + 3 * MAX_AXLES], usize) {
        let (mut out, mut n) = ([0; 4 + 3 * MAX_AXLES], 0);
        v.for_each_bits(|b| {
            out[n] = b;
            n += 1;
        });
        (out, n)
    }

    #[test]
    fn a_change_of_any_single_field_changes_the_bits() {
        let axle = |x_m, k, steer_ratio| LinearAxle {
            x_m,
            cornering_stiffness_n_per_rad: k,
            steer_ratio,
        };
        let three = [
            axle(2.0, 1e5, 1.0),
            axle(0.5, 2e5, 0.5),
            axle(-1.5, 3e5, 0.0),
        ];
        let base = LinearVehicle::new(1500.0, 2500.0, &three, 2).unwrap();
        let same = LinearVehicle::new(1500.0, 2500.0, &three, 2).unwrap();
        assert_eq!(bits(&base), bits(&same));
        let (b, n) = bits(&base);
        // Each variant is a whole struct literal (no `..`), so a field added to the struct
        // fails to compile here until the test changes it too.
        let LinearVehicle {
            mass_kg,
            yaw_inertia_kg_m2,
            axles,
            axle_count,
            reference_axle,
        } = base;
        let next = |x: f64| f64::from_bits(x.to_bits() + 1);
        let differs = |v: LinearVehicle, what: &str| {
            let (c, m) = bits(&v);
            assert_ne!(&c[..m], &b[..n], "{what}");
        };
        let vehicle =
            |mass_kg, yaw_inertia_kg_m2, axles, axle_count, reference_axle| LinearVehicle {
                mass_kg,
                yaw_inertia_kg_m2,
                axles,
                axle_count,
                reference_axle,
            };
        differs(
            vehicle(
                next(mass_kg),
                yaw_inertia_kg_m2,
                axles,
                axle_count,
                reference_axle,
            ),
            "mass",
        );
        differs(
            vehicle(
                mass_kg,
                next(yaw_inertia_kg_m2),
                axles,
                axle_count,
                reference_axle,
            ),
            "inertia",
        );
        // Two of the three axles (the third stays in its slot): only the count differs.
        differs(
            vehicle(mass_kg, yaw_inertia_kg_m2, axles, 2, 1),
            "axle count and reference",
        );
        differs(
            vehicle(mass_kg, yaw_inertia_kg_m2, axles, axle_count, 1),
            "reference axle",
        );
        for i in 0..axle_count {
            let LinearAxle {
                x_m,
                cornering_stiffness_n_per_rad: k,
                steer_ratio,
            } = axles[i];
            // The rear axle's ratio is 0.0: −0.0 is one bit away (the sign).
            let flip = |x: f64| if x == 0.0 { -x } else { next(x) };
            for (changed, what) in [
                (axle(next(x_m), k, steer_ratio), "position"),
                (axle(x_m, next(k), steer_ratio), "stiffness"),
                (axle(x_m, k, flip(steer_ratio)), "steering ratio"),
            ] {
                let mut a = axles;
                a[i] = changed;
                differs(
                    vehicle(mass_kg, yaw_inertia_kg_m2, a, axle_count, reference_axle),
                    what,
                );
            }
        }
    }

    #[test]
    fn bad_data_is_rejected() {
        let ok = LinearAxle {
            x_m: 1.0,
            cornering_stiffness_n_per_rad: 1.0,
            steer_ratio: 1.0,
        };
        let rear = LinearAxle { x_m: -1.0, ..ok };
        assert_eq!(
            LinearVehicle::new(1.0, 1.0, &[ok], 0),
            Err(LinearError::AxleCount)
        );
        assert_eq!(
            LinearVehicle::new(0.0, 1.0, &[ok, rear], 1),
            Err(LinearError::MassOrInertia)
        );
        let nan = LinearAxle {
            x_m: f64::NAN,
            ..ok
        };
        assert_eq!(
            LinearVehicle::new(1.0, 1.0, &[ok, nan], 1),
            Err(LinearError::Axle(1))
        );
        assert_eq!(
            LinearVehicle::new(1.0, 1.0, &[ok, rear], 2),
            Err(LinearError::ReferenceAxle)
        );
        let v = LinearVehicle::new(1.0, 1.0, &[ok, rear], 1).unwrap();
        assert!(v.state_space(0.0).is_none());
        assert!(v.state_space(f64::NAN).is_none());
    }
}
