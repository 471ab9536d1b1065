//! Force curves of a tire for tables and plots (the CLI writes and draws them).
//!
//! A [`CurveGrid`] says what to sweep: κ for the pure longitudinal curves, α for the pure
//! lateral ones, a coarser κ × α grid for the combined-slip envelope, each at every
//! inclination (camber) angle of a list, and the road friction. Without a road friction the
//! tire is evaluated *as written*: at its own nominal friction μ₀ ([`crate::mu_nominal`]),
//! where every model reproduces its parameters unchanged ([`crate::TireInput::mu`]).

use crate::{Tire, TireInput, TireModel};

/// Which sweep a [`CurvePoint`] belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SweepKind {
    /// α = 0, κ over [`CurveGrid::kappa`].
    PureLongitudinal,
    /// κ = 0, α over [`CurveGrid::alpha_rad`].
    PureLateral,
    /// A κ × α grid over the same ranges at the combined steps.
    Combined,
}

impl SweepKind {
    /// Lower-case name for tables (`pure_longitudinal`, `pure_lateral`, `combined`).
    pub fn name(self) -> &'static str {
        match self {
            SweepKind::PureLongitudinal => "pure_longitudinal",
            SweepKind::PureLateral => "pure_lateral",
            SweepKind::Combined => "combined",
        }
    }
}

/// One evaluated point \[SI\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Vertical load \[N\].
    pub fz_n: f64,
    /// Longitudinal slip κ \[–\].
    pub kappa: f64,
    /// Slip angle α \[rad\].
    pub alpha_rad: f64,
    /// Inclination γ \[rad\], ISO sign (> 0: the wheel top leans toward −y).
    pub gamma_rad: f64,
    /// Road friction passed to the model \[–\] (μ₀ when the tire is shown as written).
    pub mu: f64,
    /// Longitudinal force \[N\].
    pub fx_n: f64,
    /// Lateral force \[N\].
    pub fy_n: f64,
    /// Aligning moment \[N·m\].
    pub mz_nm: f64,
    /// The sweep it belongs to.
    pub sweep: SweepKind,
}

/// Steps of the default pure longitudinal sweep: κ = −1, −0.99, …, 1.
pub const KAPPA_STEPS: usize = 200;
/// Steps of the default pure lateral sweep: α = −20°, −19.75°, …, 20°.
pub const ALPHA_STEPS: usize = 160;
/// Largest |α| of the default sweeps \[deg\].
pub const ALPHA_MAX_DEG: f64 = 20.0;
/// Default combined grid: κ steps over \[−1, 1\] (0.02 apart).
pub const COMBINED_KAPPA_STEPS: usize = 100;
/// Default combined grid: α steps over \[−20°, 20°\] (2.5° apart).
pub const COMBINED_ALPHA_STEPS: usize = 16;
/// Forward speed the sweeps are evaluated at \[m/s\] (only its sign matters to the models).
pub const SWEEP_SPEED_MPS: f64 = 20.0;

/// An evenly spaced range `start, start + step, …` up to `stop` (included when `step`
/// divides the span, within 1e−9 of a step) \[the unit of the swept quantity\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepRange {
    /// First value.
    pub start: f64,
    /// Last value (included when `step` divides `stop − start`).
    pub stop: f64,
    /// Spacing, > 0.
    pub step: f64,
}

impl SweepRange {
    /// The number of values (0 for a range that [`SweepRange::check`] refuses).
    pub fn len(&self) -> usize {
        let span = (self.stop - self.start) / self.step;
        if span.is_finite() && span >= 0.0 && self.step > 0.0 {
            // Saturates for a huge span; `check` refuses those by their count.
            (span + 1e-9).floor().min(usize::MAX as f64 / 2.0) as usize + 1
        } else {
            0
        }
    }

    /// Whether the range has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values. Each is computed from its index (no accumulated rounding); a last value
    /// within 1e−9 of a step of `stop` is `stop` itself.
    pub fn values(&self) -> Vec<f64> {
        let n = self.len();
        (0..n)
            .map(|i| {
                let v = self.start + i as f64 * self.step;
                if i + 1 == n && (v - self.stop).abs() <= 1e-9 * self.step {
                    self.stop
                } else {
                    v
                }
            })
            .collect()
    }

    /// Checks that all three numbers are finite, `start ≤ stop`, `step > 0` and that the
    /// range lies within \[`lo`, `hi`\]; the message says what is wrong.
    pub fn check(&self, lo: f64, hi: f64) -> Result<(), String> {
        let SweepRange { start, stop, step } = *self;
        if !(start.is_finite() && stop.is_finite() && step.is_finite()) {
            return Err(format!(
                "START, STOP and STEP must be finite numbers, got {start}:{stop}:{step}"
            ));
        }
        if step <= 0.0 {
            return Err(format!("STEP must be > 0, got {step}"));
        }
        if stop < start {
            return Err(format!("STOP ({stop}) must be ≥ START ({start})"));
        }
        if start < lo || stop > hi {
            return Err(format!(
                "the range {start}…{stop} must lie within [{lo}, {hi}]"
            ));
        }
        Ok(())
    }
}

/// What [`sweep_grid`] evaluates.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveGrid {
    /// κ of the pure longitudinal sweep (and the span of the combined grid) \[–\].
    pub kappa: SweepRange,
    /// α of the pure lateral sweep (and the span of the combined grid) \[rad\].
    pub alpha_rad: SweepRange,
    /// κ spacing of the combined grid \[–\].
    pub combined_kappa_step: f64,
    /// α spacing of the combined grid \[rad\].
    pub combined_alpha_step_rad: f64,
    /// Inclination angles, every sweep is made at each \[rad\], ISO sign.
    pub gamma_rad: Vec<f64>,
    /// Road friction \[–\]; `None`: the tire as written, at its own μ₀ (module doc).
    pub mu: Option<f64>,
}

impl Default for CurveGrid {
    /// κ −1…1 by 0.01, α −20°…20° by 0.25°, combined by 0.02 and 2.5°, γ = 0, as written.
    fn default() -> Self {
        let alpha_max = ALPHA_MAX_DEG.to_radians();
        Self {
            kappa: SweepRange {
                start: -1.0,
                stop: 1.0,
                step: 2.0 / KAPPA_STEPS as f64,
            },
            alpha_rad: SweepRange {
                start: -alpha_max,
                stop: alpha_max,
                step: 2.0 * alpha_max / ALPHA_STEPS as f64,
            },
            combined_kappa_step: 2.0 / COMBINED_KAPPA_STEPS as f64,
            combined_alpha_step_rad: 2.0 * alpha_max / COMBINED_ALPHA_STEPS as f64,
            gamma_rad: vec![0.0],
            mu: None,
        }
    }
}

impl CurveGrid {
    /// The combined grid's κ values: the κ range at the combined spacing.
    pub fn combined_kappa(&self) -> SweepRange {
        SweepRange {
            step: self.combined_kappa_step,
            ..self.kappa
        }
    }

    /// The combined grid's α values: the α range at the combined spacing \[rad\].
    pub fn combined_alpha(&self) -> SweepRange {
        SweepRange {
            step: self.combined_alpha_step_rad,
            ..self.alpha_rad
        }
    }

    /// Points per load and inclination: both pure sweeps and the combined grid (saturating).
    pub fn points_per_curve_set(&self) -> usize {
        let grid = self
            .combined_kappa()
            .len()
            .saturating_mul(self.combined_alpha().len());
        self.kappa
            .len()
            .saturating_add(self.alpha_rad.len())
            .saturating_add(grid)
    }

    /// Points [`sweep_grid`] makes for `loads` loads (saturating).
    pub fn point_count(&self, loads: usize) -> usize {
        self.points_per_curve_set()
            .saturating_mul(self.gamma_rad.len())
            .saturating_mul(loads)
    }

    /// The friction the model is evaluated at: [`CurveGrid::mu`], else the tire's own μ₀
    /// (1 for the linear tire, which has no friction limit) \[–\].
    pub fn mu_for(&self, tire: &Tire) -> f64 {
        self.mu
            .unwrap_or_else(|| crate::mu_nominal(tire).unwrap_or(1.0))
    }
}

/// Evaluates `tire` at each load in `fz_list` \[N\] on a road of friction `mu` \[–\], zero
/// camber, forward rolling, on the default grids ([`CurveGrid::default`]); see
/// [`sweep_grid`] for the order.
pub fn sweep(tire: &Tire, fz_list: &[f64], mu: f64) -> Vec<CurvePoint> {
    let grid = CurveGrid {
        mu: Some(mu),
        ..CurveGrid::default()
    };
    sweep_grid(tire, fz_list, &grid)
}

/// Evaluates `tire` on `grid` at each load in `fz_list` \[N\], forward rolling at
/// [`SWEEP_SPEED_MPS`]: per load, per inclination, the pure longitudinal sweep, then the pure
/// lateral sweep, then the combined grid (α outer, κ inner), in that order. The caller
/// bounds the size ([`CurveGrid::point_count`]).
pub fn sweep_grid(tire: &Tire, fz_list: &[f64], grid: &CurveGrid) -> Vec<CurvePoint> {
    let mu = grid.mu_for(tire);
    let kappas = grid.kappa.values();
    let alphas = grid.alpha_rad.values();
    let combined_kappas = grid.combined_kappa().values();
    let combined_alphas = grid.combined_alpha().values();
    let mut out = Vec::with_capacity(grid.point_count(fz_list.len()));
    for &fz in fz_list {
        for &gamma in &grid.gamma_rad {
            let mut eval = |kappa: f64, alpha: f64, sweep: SweepKind| {
                let input = TireInput {
                    fz_n: fz,
                    kappa,
                    alpha_rad: alpha,
                    gamma_rad: gamma,
                    vx_mps: SWEEP_SPEED_MPS,
                    mu,
                };
                let f = tire.forces(&input);
                out.push(CurvePoint {
                    fz_n: fz,
                    kappa,
                    alpha_rad: alpha,
                    gamma_rad: gamma,
                    mu,
                    fx_n: f.fx_n,
                    fy_n: f.fy_n,
                    mz_nm: f.mz_nm,
                    sweep,
                });
            };
            for &kappa in &kappas {
                eval(kappa, 0.0, SweepKind::PureLongitudinal);
            }
            for &alpha in &alphas {
                eval(0.0, alpha, SweepKind::PureLateral);
            }
            for &alpha in &combined_alphas {
                for &kappa in &combined_kappas {
                    eval(kappa, alpha, SweepKind::Combined);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_their_stop_and_count_their_values() {
        let r = SweepRange {
            start: -1.0,
            stop: 1.0,
            step: 0.1,
        };
        let v = r.values();
        assert_eq!(v.len(), 21);
        assert_eq!((v[0], v[20]), (-1.0, 1.0));
        assert!((v[13] - 0.3).abs() < 1e-15);
        // A step that does not divide the span stops short of STOP.
        let r = SweepRange {
            start: 0.0,
            stop: 1.0,
            step: 0.3,
        };
        assert_eq!(r.len(), 4);
        assert!((r.values()[3] - 0.9).abs() < 1e-15);
        let single = SweepRange {
            start: 2.0,
            stop: 2.0,
            step: 1.0,
        };
        assert_eq!(single.values(), vec![2.0]);
    }

    #[test]
    fn bad_ranges_are_refused() {
        let ok = SweepRange {
            start: -1.0,
            stop: 1.0,
            step: 0.5,
        };
        assert!(ok.check(-1.0, 1.0).is_ok());
        for bad in [
            SweepRange { step: 0.0, ..ok },
            SweepRange { step: -0.1, ..ok },
            SweepRange {
                start: 1.0,
                stop: -1.0,
                ..ok
            },
            SweepRange {
                stop: f64::NAN,
                ..ok
            },
            SweepRange { stop: 1.5, ..ok },
        ] {
            assert!(bad.check(-1.0, 1.0).is_err(), "{bad:?}");
        }
        assert_eq!(SweepRange { step: 0.0, ..ok }.len(), 0);
    }

    #[test]
    fn the_default_grid_and_its_point_count() {
        let g = CurveGrid::default();
        assert_eq!(g.kappa.len(), KAPPA_STEPS + 1);
        assert_eq!(g.alpha_rad.len(), ALPHA_STEPS + 1);
        assert_eq!(g.combined_kappa().len(), COMBINED_KAPPA_STEPS + 1);
        assert_eq!(g.combined_alpha().len(), COMBINED_ALPHA_STEPS + 1);
        let tire = crate::builtin("heavy-ua").unwrap();
        let pts = sweep_grid(&tire, &[2e4, 4e4], &g);
        assert_eq!(pts.len(), g.point_count(2));
        // As written: at the model's own μ₀.
        let mu0 = crate::mu_nominal(&tire).unwrap();
        assert!(pts.iter().all(|p| p.mu == mu0 && p.gamma_rad == 0.0));
    }
}
