//! Tire force models behind one interface (SPEC §6).
//!
//! Every model maps a [`TireInput`] (vertical load, slips, camber, road friction) to the
//! [`TireForces`] the road applies on the tire, in the ISO 8855 wheel frame: F_x forward
//! (driving > 0), F_y to the left, M_z aligning moment about z up.
//!
//! Slip conventions used by all models (ISO 8855):
//! - longitudinal slip κ = −V_sx / |V_x| with V_sx = V_x − ω r_e (κ > 0 when driving);
//! - slip angle α with tan α = −V_cy / |V_cx| (α > 0 when the contact patch slides to the
//!   right, which gives a force to the left: F_y > 0 for α > 0).
//!
//! The models:
//! - [`LinearTire`]: no saturation, for checks against the 2-DOF model;
//! - [`FialaTire`]: the Fiala model in the form ADAMS uses ([`fiala`]);
//! - [`UaTire`]: the UA tire of ADAMS (Gim & Nikravesh brush theory, combined slip, [`ua`]);
//! - [`MagicFormula`]: Magic Formula 5.2 / PAC2002, combined slip, read from a `.tir`
//!   property file ([`mf52`], [`tir`]).
//!
//! **Reverse rolling.** κ and α are defined with |V_x|, so the force directions they give hold
//! in both directions of travel. What changes when the wheel rolls backwards is which end of
//! the contact patch leads: the brush and MF models are evaluated on the mirror image of the
//! state (x → −x: κ → −κ, α unchanged), then F_x and M_z are mirrored back. V_x = 0 counts as
//! forward, so nothing is discontinuous at standstill except the sign of M_z's small
//! asymmetric terms.
//!
//! **Robustness.** The models never divide by the speed: they receive κ and α from the plant
//! (which owns slip kinematics, low-speed regularisation and relaxation). For every finite
//! input they return finite forces; F_z ≤ 0 or μ ≤ 0 gives zero force; a non-finite input
//! gives zero force rather than NaN. Rolling resistance is *not* in [`TireModel::forces`]:
//! it is [`TireModel::rolling_resistance_force`], so that the plant can apply it as a moment
//! on the wheel and account for it separately in the energy budget.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use serde::Deserialize;
use std::path::{Path, PathBuf};

pub mod curves;
pub mod fiala;
pub mod mf52;
pub mod tir;
pub mod ua;

pub use curves::{sweep, sweep_grid, CurveGrid, CurvePoint, SweepKind, SweepRange};
pub use fiala::FialaTire;
pub use mf52::MagicFormula;
pub use ua::UaTire;

/// What a tire model needs at one instant \[SI\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TireInput {
    /// Vertical load on the tire, ≥ 0 \[N\] (0 when the wheel is off the ground).
    pub fz_n: f64,
    /// Longitudinal slip κ \[–\], ISO sign (driving > 0).
    pub kappa: f64,
    /// Slip angle α \[rad\], ISO sign (F_y > 0 for α > 0).
    pub alpha_rad: f64,
    /// Inclination (camber) angle γ \[rad\], ISO: > 0 when the wheel top leans toward −y
    /// (to the right). A leaning tire pushes toward the side it leans to, so γ > 0 at zero
    /// slip gives F_y < 0 (SPEC §1).
    pub gamma_rad: f64,
    /// Longitudinal speed of the wheel centre in the wheel frame \[m/s\]. The models use only
    /// its sign (which end of the contact patch leads); 0 counts as forward.
    pub vx_mps: f64,
    /// Road friction coefficient at the contact point \[–\]: the peak friction coefficient this
    /// tire has on that road, at its rated load. Each model scales its own friction by
    /// `mu / mu_nominal`, where `mu_nominal` is the model's own peak on its reference (dry)
    /// data: UA and Fiala, the peak of their pure-lateral curve at the rated load (below
    /// UMAX, because their friction falls with slip before the patch slides entirely);
    /// Magic Formula, μ_y at FNOMIN (PDY1·LMUY). So
    /// `mu = mu_nominal` reproduces the tire data unchanged, and `mu = 0.4` gives a peak
    /// lateral force of 0.4·F_z at the rated load for every model, the meaning the
    /// controller's μ·F_z has. For the Magic Formula this holds at every μ; for UA and
    /// Fiala it is exact at `mu = mu_nominal` and a few percent high at low μ (their
    /// friction falls with the slip itself, and a tire on a slippery road peaks at a
    /// smaller slip, where less of the friction has been lost: +4 % at μ = 0.4 and +6 % at
    /// μ = 0.2 for the heavy tire).
    pub mu: f64,
}

/// Forces and moment of the road on the tire, wheel frame, ISO 8855 \[N, N·m\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TireForces {
    /// Longitudinal force \[N\], forward > 0.
    pub fx_n: f64,
    /// Lateral force \[N\], to the left > 0.
    pub fy_n: f64,
    /// Aligning moment \[N·m\], about z up.
    pub mz_nm: f64,
}

/// Forces and the two slopes at the same load, from one evaluation
/// ([`TireModel::forces_and_stiffness`]) \[N, N·m, N/rad, N\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TireEvaluation {
    /// What [`TireModel::forces`] returns.
    pub forces: TireForces,
    /// What [`TireModel::cornering_stiffness`] returns at the input's load \[N/rad\].
    pub cornering_stiffness: f64,
    /// What [`TireModel::slip_stiffness`] returns at the input's load \[N\].
    pub slip_stiffness: f64,
}

/// Carcass and rolling data every tire has, whatever its force model \[SI\].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireProperties {
    /// Unloaded radius \[m\].
    pub unloaded_radius_m: f64,
    /// Vertical stiffness \[N/m\].
    pub vertical_stiffness_n_per_m: f64,
    /// Vertical damping \[N·s/m\].
    pub vertical_damping_ns_per_m: f64,
    /// Rated (nominal) vertical load \[N\].
    pub rated_load_n: f64,
    /// Longitudinal relaxation length \[m\].
    pub relaxation_length_x_m: f64,
    /// Lateral relaxation length \[m\].
    pub relaxation_length_y_m: f64,
    /// Rolling resistance coefficient \[–\] (rolling resistance force / F_z).
    pub rolling_resistance: f64,
}

impl TireProperties {
    /// Checks every field is finite and in its physical range.
    pub fn validate(&self) -> Result<(), TireError> {
        positive("unloaded_radius_m", self.unloaded_radius_m)?;
        positive(
            "vertical_stiffness_n_per_m",
            self.vertical_stiffness_n_per_m,
        )?;
        non_negative("vertical_damping_ns_per_m", self.vertical_damping_ns_per_m)?;
        positive("rated_load_n", self.rated_load_n)?;
        non_negative("relaxation_length_x_m", self.relaxation_length_x_m)?;
        non_negative("relaxation_length_y_m", self.relaxation_length_y_m)?;
        non_negative("rolling_resistance", self.rolling_resistance)?;
        Ok(())
    }
}

/// Speed below which the sign of the rolling resistance fades linearly to zero \[m/s\].
/// Small against any driving speed, large enough that a wheel at rest does not see a
/// force that flips with numerical noise.
pub const ROLLING_RESISTANCE_FADE_MPS: f64 = 0.1;

/// The interface every tire model offers.
pub trait TireModel {
    /// Forces at one instant (without rolling resistance).
    fn forces(&self, input: &TireInput) -> TireForces;
    /// Cornering stiffness ∂F_y/∂α at α = κ = 0 and load `fz_n` \[N/rad\] (> 0 for a real
    /// tire; 0 for `fz_n` ≤ 0).
    fn cornering_stiffness(&self, fz_n: f64) -> f64;
    /// Longitudinal slip stiffness ∂F_x/∂κ at α = κ = 0 and load `fz_n` \[N\] (0 for
    /// `fz_n` ≤ 0).
    fn slip_stiffness(&self, fz_n: f64) -> f64;
    /// Carcass and rolling data.
    fn properties(&self) -> &TireProperties;
    /// [`TireModel::forces`], [`TireModel::cornering_stiffness`] and
    /// [`TireModel::slip_stiffness`] at `input.fz_n` in one call, for a caller that has
    /// tan α already (a plant integrating tan α as its transient slip state): `tan_alpha`
    /// must be tan(`input.alpha_rad`). The models share their load-dependent terms between
    /// the three and use `tan_alpha` where they need tan α or cos α, instead of computing
    /// them from `input.alpha_rad`; the results agree with the separate calls to rounding.
    fn forces_and_stiffness(&self, input: &TireInput, tan_alpha: f64) -> TireEvaluation {
        let _ = tan_alpha;
        TireEvaluation {
            forces: self.forces(input),
            cornering_stiffness: self.cornering_stiffness(input.fz_n),
            slip_stiffness: self.slip_stiffness(input.fz_n),
        }
    }
    /// Rolling resistance force along the wheel's x axis \[N\]:
    /// −f_r · F_z · s(V_x), with f_r = [`TireProperties::rolling_resistance`] and s a sign
    /// that is smooth near standstill: s = V_x / max(|V_x|, v₀), v₀ =
    /// [`ROLLING_RESISTANCE_FADE_MPS`] (linear below v₀ so that a wheel at rest feels no
    /// chattering force). Zero for `fz_n` ≤ 0.
    fn rolling_resistance_force(&self, fz_n: f64, vx_mps: f64) -> f64 {
        if fz_n.is_nan() || fz_n <= 0.0 || !vx_mps.is_finite() {
            return 0.0;
        }
        let s = vx_mps / vx_mps.abs().max(ROLLING_RESISTANCE_FADE_MPS);
        -self.properties().rolling_resistance * fz_n * s
    }
}

/// A linear tire for checks against the 2-DOF model: F_y = C_α(F_z)·α, F_x = C_κ(F_z)·κ,
/// no saturation. The stiffnesses are given per unit load at the rated load and may fall with
/// load: C(F_z) = c · F_z · (1 − load_sensitivity · (F_z − F_z0) / F_z0).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearTire {
    /// Carcass and rolling data.
    #[serde(flatten)]
    pub properties: TireProperties,
    /// Cornering stiffness per unit load at the rated load \[1/rad\].
    pub cornering_stiffness_per_load: f64,
    /// Slip stiffness per unit load at the rated load \[–\].
    pub slip_stiffness_per_load: f64,
    /// Relative drop of stiffness-per-load per unit of relative load above rated \[–\].
    #[serde(default)]
    pub load_sensitivity: f64,
}

impl LinearTire {
    #[inline]
    fn load_factor(&self, fz_n: f64) -> f64 {
        let fz0 = self.properties.rated_load_n;
        fz_n * (1.0 - self.load_sensitivity * (fz_n - fz0) / fz0)
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), TireError> {
        self.properties.validate()?;
        positive(
            "cornering_stiffness_per_load",
            self.cornering_stiffness_per_load,
        )?;
        positive("slip_stiffness_per_load", self.slip_stiffness_per_load)?;
        non_negative("load_sensitivity", self.load_sensitivity)?;
        Ok(())
    }
}

impl TireModel for LinearTire {
    fn forces(&self, input: &TireInput) -> TireForces {
        if !input_ok(input) {
            return TireForces::default();
        }
        // α cannot leave ±π/2 by its definition; |κ| is limited to 1e3 so that the linear
        // force stays finite for any finite input.
        let alpha = input
            .alpha_rad
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        TireForces {
            fx_n: self.slip_stiffness(input.fz_n) * input.kappa.clamp(-1e3, 1e3),
            fy_n: self.cornering_stiffness(input.fz_n) * alpha,
            mz_nm: 0.0,
        }
    }
    #[inline]
    fn forces_and_stiffness(&self, input: &TireInput, _tan_alpha: f64) -> TireEvaluation {
        let lf = self.load_factor(input.fz_n.max(0.0));
        let cy = self.cornering_stiffness_per_load * lf;
        let cx = self.slip_stiffness_per_load * lf;
        let forces = if input_ok(input) {
            let alpha = input
                .alpha_rad
                .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
            TireForces {
                fx_n: cx * input.kappa.clamp(-1e3, 1e3),
                fy_n: cy * alpha,
                mz_nm: 0.0,
            }
        } else {
            TireForces::default()
        };
        TireEvaluation {
            forces,
            cornering_stiffness: cy,
            slip_stiffness: cx,
        }
    }
    fn cornering_stiffness(&self, fz_n: f64) -> f64 {
        self.cornering_stiffness_per_load * self.load_factor(fz_n.max(0.0))
    }
    fn slip_stiffness(&self, fz_n: f64) -> f64 {
        self.slip_stiffness_per_load * self.load_factor(fz_n.max(0.0))
    }
    fn properties(&self) -> &TireProperties {
        &self.properties
    }
}

/// The nominal friction of a model: the road μ at which it reproduces its data unchanged
/// (see [`TireInput::mu`]); `None` for the linear tire.
pub fn mu_nominal(tire: &Tire) -> Option<f64> {
    match tire {
        Tire::Linear(_) => None,
        Tire::Fiala(t) => Some(t.mu_nominal()),
        Tire::Ua(t) => Some(t.mu_nominal()),
        Tire::MagicFormula(t) => Some(t.mu_nominal()),
    }
}

/// The side of the vehicle a tire is mounted on (ISO 8855: left = +y). Only the Magic
/// Formula depends on it (its `.tir` TYRESIDE, [`mf52`]); the other models are
/// left–right symmetric.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TireSide {
    /// Left, y > 0 (the `.tir` default).
    #[default]
    Left,
    /// Right, y < 0.
    Right,
}

impl TireSide {
    /// The other side.
    pub fn opposite(self) -> Self {
        match self {
            TireSide::Left => TireSide::Right,
            TireSide::Right => TireSide::Left,
        }
    }

    /// The value a `.tir` file writes for it (`LEFT`, `RIGHT`).
    pub fn tir_name(self) -> &'static str {
        match self {
            TireSide::Left => "LEFT",
            TireSide::Right => "RIGHT",
        }
    }
}

/// Any tire model, dispatched by `match` (no virtual call in the hot loop).
#[derive(Clone, Debug, PartialEq)]
pub enum Tire {
    /// The linear check tire.
    Linear(LinearTire),
    /// Fiala, ADAMS form.
    Fiala(FialaTire),
    /// UA tire (Gim & Nikravesh), combined slip.
    Ua(UaTire),
    /// Magic Formula 5.2 / PAC2002 from a `.tir` file (boxed: it has ~120 coefficients).
    MagicFormula(Box<MagicFormula>),
}

impl TireModel for Tire {
    #[inline]
    fn forces(&self, input: &TireInput) -> TireForces {
        match self {
            Tire::Linear(t) => t.forces(input),
            Tire::Fiala(t) => t.forces(input),
            Tire::Ua(t) => t.forces(input),
            Tire::MagicFormula(t) => t.forces(input),
        }
    }
    fn cornering_stiffness(&self, fz_n: f64) -> f64 {
        match self {
            Tire::Linear(t) => t.cornering_stiffness(fz_n),
            Tire::Fiala(t) => t.cornering_stiffness(fz_n),
            Tire::Ua(t) => t.cornering_stiffness(fz_n),
            Tire::MagicFormula(t) => t.cornering_stiffness(fz_n),
        }
    }
    fn slip_stiffness(&self, fz_n: f64) -> f64 {
        match self {
            Tire::Linear(t) => t.slip_stiffness(fz_n),
            Tire::Fiala(t) => t.slip_stiffness(fz_n),
            Tire::Ua(t) => t.slip_stiffness(fz_n),
            Tire::MagicFormula(t) => t.slip_stiffness(fz_n),
        }
    }
    #[inline]
    fn forces_and_stiffness(&self, input: &TireInput, tan_alpha: f64) -> TireEvaluation {
        match self {
            Tire::Linear(t) => t.forces_and_stiffness(input, tan_alpha),
            Tire::Fiala(t) => t.forces_and_stiffness(input, tan_alpha),
            Tire::Ua(t) => t.forces_and_stiffness(input, tan_alpha),
            Tire::MagicFormula(t) => t.forces_and_stiffness(input, tan_alpha),
        }
    }
    fn properties(&self) -> &TireProperties {
        match self {
            Tire::Linear(t) => &t.properties,
            Tire::Fiala(t) => &t.properties,
            Tire::Ua(t) => &t.properties,
            Tire::MagicFormula(t) => t.properties(),
        }
    }
}

impl Tire {
    /// The radius of the tire's friction circle at load `fz_n` on a road of friction `mu`,
    /// divided by `fz_n` \[–\]. UA and Fiala: the scaled UMAX (a little above `mu`, see
    /// [`TireInput::mu`]), a bound on |F| for every slip. Magic Formula: the larger of its
    /// scaled μ_x, μ_y at that load and zero camber, the peak of each pure-slip force; a
    /// bound on the combined force only with [`MagicFormula::friction_circle_clamp`] on
    /// (standard MF 5.2 exceeds it at combined slip on slippery roads, [`mf52`]). `None` for
    /// the linear tire (it does not saturate).
    pub fn peak_mu(&self, fz_n: f64, mu: f64) -> Option<f64> {
        match self {
            Tire::Linear(_) => None,
            Tire::Fiala(t) => Some(t.peak_mu(mu)),
            Tire::Ua(t) => Some(t.peak_mu(mu)),
            Tire::MagicFormula(t) => Some(t.peak_mu(fz_n, mu)),
        }
    }

    /// This tire mounted on `side`: for the Magic Formula the file's tire or its mirror
    /// image ([`MagicFormula::mounted_on`]); the symmetric models are returned unchanged.
    /// A plant calls it once per wheel when it is built.
    pub fn mounted_on(&self, side: TireSide) -> Tire {
        match self {
            Tire::MagicFormula(t) => Tire::MagicFormula(Box::new(t.mounted_on(side))),
            other => other.clone(),
        }
    }

    /// The model's name as a vehicle file writes it (`"linear"`, `"fiala"`, `"ua"`,
    /// `"magic_formula"`).
    pub fn model_name(&self) -> &'static str {
        match self {
            Tire::Linear(_) => "linear",
            Tire::Fiala(_) => "fiala",
            Tire::Ua(_) => "ua",
            Tire::MagicFormula(_) => "magic_formula",
        }
    }
}

/// A tire set as a vehicle file writes it: `model = "linear" | "fiala" | "ua"` with that
/// model's parameters inline, or `model = "magic_formula"` with `file = "path.tir"` (and
/// optionally `friction_circle_clamp = true`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum TireSpec {
    /// Linear tire, parameters inline.
    Linear(LinearTire),
    /// Fiala tire (ADAMS form), parameters inline.
    Fiala(FialaTire),
    /// UA tire, parameters inline (ADAMS names, lower case).
    Ua(UaTire),
    /// Magic Formula 5.2 / PAC2002 from a `.tir` property file.
    MagicFormula {
        /// Path of the `.tir` file, absolute or relative to the vehicle file's folder.
        file: PathBuf,
        /// Scale the combined force back onto the friction circle when standard MF 5.2
        /// exceeds it ([`MagicFormula::friction_circle_clamp`]; not part of MF 5.2).
        /// Default false: standard MF 5.2.
        #[serde(default)]
        friction_circle_clamp: bool,
    },
}

/// Why a tire could not be built from its spec.
#[derive(Debug, thiserror::Error)]
pub enum TireError {
    /// A parameter is out of its physical range.
    #[error("{field}: {message}")]
    Invalid {
        /// Parameter name as the file writes it.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A `.tir` file is malformed, lacks a coefficient, or has a value out of range.
    #[error("{file}:{line}: {key}: {message}")]
    Tir {
        /// The file as given (path or built-in name).
        file: String,
        /// 1-based line number: of the offending line, or for a missing key the header of
        /// the section where it belongs (the last line if the section is missing too).
        line: usize,
        /// The key (or, for a line that is not an entry, the text that starts it).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The path.
        file: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A built-in TOML tire table did not parse (a bug in the shipped data).
    #[error("built-in tire {name}: {message}")]
    Builtin {
        /// Built-in name.
        name: String,
        /// Parser message.
        message: String,
    },
}

impl TireSpec {
    /// Builds the model. `base_dir` resolves relative `.tir` paths (the vehicle file's folder).
    pub fn build(&self, base_dir: &Path) -> Result<Tire, TireError> {
        match self {
            TireSpec::Linear(t) => {
                t.validate()?;
                Ok(Tire::Linear(*t))
            }
            TireSpec::Fiala(t) => {
                t.validate()?;
                Ok(Tire::Fiala(t.prepared()))
            }
            TireSpec::Ua(t) => {
                t.validate()?;
                Ok(Tire::Ua(t.prepared()))
            }
            TireSpec::MagicFormula {
                file,
                friction_circle_clamp,
            } => {
                let path = if file.is_absolute() {
                    file.clone()
                } else {
                    base_dir.join(file)
                };
                let name = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|source| TireError::Io {
                    file: name.clone(),
                    source,
                })?;
                let parsed = tir::TirFile::parse(&name, &text)?;
                Ok(Tire::MagicFormula(Box::new(
                    MagicFormula::from_tir(&parsed)?
                        .with_friction_circle_clamp(*friction_circle_clamp),
                )))
            }
        }
    }
}

/// Shipped tire data, each file documented number by number.
const BUILTINS: &[(&str, &str, &str)] = &[
    // (name, file name, text)
    (
        "heavy-ua",
        "heavy-ua.toml",
        include_str!("../../../tires/heavy-ua.toml"),
    ),
    (
        "heavy-mf52",
        "heavy-mf52.tir",
        include_str!("../../../tires/heavy-mf52.tir"),
    ),
    (
        "car-ua",
        "car-ua.toml",
        include_str!("../../../tires/car-ua.toml"),
    ),
];

/// Names of the built-in tires: `heavy-ua` (16.00R20-class off-road truck tire, UA form),
/// `heavy-mf52` (the same tire as an MF 5.2 `.tir`), `car-ua` (205/55R16-class car tire).
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.0).collect()
}

/// A built-in tire by name (see [`builtin_names`]), `None` for an unknown name.
pub fn builtin(name: &str) -> Option<Tire> {
    builtin_checked(name).ok()
}

/// A built-in tire by name, with the error if its data does not build (never expected: the
/// tests build every built-in). `Ok(None)`-like cases are reported as `TireError::Builtin`.
pub fn builtin_checked(name: &str) -> Result<Tire, TireError> {
    let (_, file, text) =
        BUILTINS
            .iter()
            .find(|b| b.0 == name)
            .ok_or_else(|| TireError::Builtin {
                name: name.into(),
                message: "no such built-in tire".into(),
            })?;
    if file.ends_with(".tir") {
        let parsed = tir::TirFile::parse(file, text)?;
        Ok(Tire::MagicFormula(Box::new(MagicFormula::from_tir(
            &parsed,
        )?)))
    } else {
        let spec: TireSpec = toml::from_str(text).map_err(|e| TireError::Builtin {
            name: name.into(),
            message: e.to_string(),
        })?;
        if matches!(spec, TireSpec::MagicFormula { .. }) {
            return Err(TireError::Builtin {
                name: name.into(),
                message: "a built-in may not refer to a file".into(),
            });
        }
        spec.build(Path::new("."))
    }
}

/// The text of a built-in tire file and its file name, for a CLI that wants to show or copy
/// it.
pub fn builtin_source(name: &str) -> Option<(&'static str, &'static str)> {
    BUILTINS.iter().find(|b| b.0 == name).map(|b| (b.1, b.2))
}

// ---------------------------------------------------------------------------------------
// Helpers shared by the models.

/// The forces of a model evaluated for forward rolling, turned back to the real direction:
/// the models mirror a reversing wheel (κ → −κ) and evaluate it rolling forwards, so F_x and
/// M_z flip back while F_y keeps its sign.
#[inline(always)]
pub(crate) fn in_rolling_direction(reverse: bool, fx_n: f64, fy_n: f64, mz_nm: f64) -> TireForces {
    if reverse {
        TireForces {
            fx_n: -fx_n,
            fy_n,
            mz_nm: -mz_nm,
        }
    } else {
        TireForces { fx_n, fy_n, mz_nm }
    }
}

/// The friction law shared by the UA and Fiala tires: μ falls linearly from UMAX at zero
/// comprehensive slip to UMIN at full slip, scaled by the road μ over the model's own
/// reference peak μ₀ (`mu_nominal`, 0 when not yet computed: then UMAX).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrictionLaw {
    pub umin: f64,
    pub umax: f64,
    pub mu_nominal: f64,
}

impl FrictionLaw {
    /// μ₀ \[–\].
    pub fn nominal(&self) -> f64 {
        if self.mu_nominal > 0.0 {
            self.mu_nominal
        } else {
            self.umax
        }
    }

    /// Radius of the friction circle on road `mu`: the scaled UMAX \[–\].
    pub fn peak(&self, mu: f64) -> f64 {
        mu.max(0.0) * self.umax / self.nominal()
    }

    /// μ at comprehensive slip `s` on road `mu` \[–\].
    #[inline]
    pub fn at(&self, s: f64, mu: f64) -> f64 {
        mu / self.nominal() * (self.umax - (self.umax - self.umin) * s.clamp(0.0, 1.0))
    }
}

pub(crate) fn positive(field: &str, v: f64) -> Result<(), TireError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(TireError::Invalid {
            field: field.into(),
            message: format!("must be finite and > 0, is {v}"),
        })
    }
}

pub(crate) fn non_negative(field: &str, v: f64) -> Result<(), TireError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(TireError::Invalid {
            field: field.into(),
            message: format!("must be finite and ≥ 0, is {v}"),
        })
    }
}

/// True when the input can produce a force: all finite, F_z > 0 and μ > 0.
#[inline]
pub(crate) fn input_ok(i: &TireInput) -> bool {
    // x·0 is ±0 for finite x and NaN for ±∞ or NaN: one comparison checks all six.
    let z = i.fz_n * 0.0
        + i.mu * 0.0
        + i.kappa * 0.0
        + i.alpha_rad * 0.0
        + i.gamma_rad * 0.0
        + i.vx_mps * 0.0;
    i.fz_n > 0.0 && i.mu > 0.0 && z == 0.0
}

/// tan α with α limited to ±π/2 (the slip-angle definition tan α = −V_cy/|V_cx| cannot
/// exceed it). tan(π/2) in floating point is 1.6e16, finite, which every model treats as
/// full sliding.
#[inline]
pub(crate) fn tan_alpha(alpha: f64) -> f64 {
    alpha
        .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
        .tan()
}

/// C(F_z) = C₀ · (F_z / F_z0)^e: a stiffness given at the rated load with a degressive
/// exponent (e = 0: constant, as ADAMS takes CSLIP and CALPHA; e = 1: proportional to load).
/// Evaluated as exp(e·ln(F_z/F_z0)), so that a model needing two exponents of the same load
/// takes one logarithm (within 1e−15 relative of `powf` for loads 1e−3…1e3 F_z0).
#[inline]
pub(crate) fn load_power(c0: f64, fz: f64, fz0: f64, e: f64) -> f64 {
    if fz > 0.0 {
        if e == 0.0 {
            c0
        } else {
            c0 * (e * (fz / fz0).ln()).exp()
        }
    } else {
        0.0
    }
}
