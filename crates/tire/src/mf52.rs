//! Magic Formula 5.2 / PAC2002, combined slip, from a `.tir` property file.
//!
//! Equations: H. B. Pacejka, *Tire and Vehicle Dynamics*, 2nd ed. (2006), §4.3.2 (eqs.
//! 4.E1–4.E78), in the PAC2002 form of the MF-Tool 5.2 property files: pure-slip F_x0, F_y0,
//! M_z0 with load (dfz), camber and scaling factors λ (`L…` keys), then the combined-slip
//! weighting functions G_xα, G_yκ, the κ-induced side force S_Vyκ and the combined aligning
//! moment with the equivalent slip angles α_t,eq, α_r,eq and the F_x lever s. The
//! overturning and rolling moments (QSX, QSY except QSY1) and the speed-dependent friction
//! (LMUV) are not modelled: the plant does not use them.
//!
//! **Signs.** `.tir` files are written in ISO axes with the ISO slip angle
//! α_ISO = atan(V_cy / |V_cx|), so their cornering stiffness is negative (PKY1 < 0). This
//! crate's α has the opposite sign (crate doc), so the formula is evaluated with
//! α_ISO = −α; F_x, F_y, M_z, κ and γ need no change. A file whose K_y at the nominal load
//! is positive is rejected (it was written for another convention). The slip angle enters as
//! α* = tan α (Pacejka 4.E3); rolling backwards is handled by mirroring (crate doc).
//!
//! **Road friction.** λ_μx = LMUX·μ/μ₀ and λ_μy = LMUY·μ/μ₀, with μ₀ = |PDY1·LMUY|, the
//! file's peak lateral friction at FNOMIN and zero camber: road μ is the tire's peak
//! lateral friction at its rated load on that road, as for the UA and Fiala models (see
//! [`crate::TireInput::mu`]).
//!
//! **Tire side (`TYRESIDE`).** The asymmetric coefficients of a `.tir` file (ply-steer and
//! conicity: PHY1, PHY2, PVY1, PVY2, QHZ1, QHZ2, SSZ1, …) describe a tire mounted on the
//! side its `[MODEL]` key TYRESIDE names ('LEFT' or 'RIGHT'; 'LEFT' when the key is absent,
//! the MF-Tyre default). A tire mounted on the other side is the mirror image of the file's
//! tire in the wheel's x–z plane (y → −y): it is evaluated at (−α, −γ) with F_y and M_z
//! negated, F_x unchanged (and M_x negated, M_y unchanged, had the model those moments):
//!
//!   F_y(α, γ, κ) = −F_y,file(−α, −γ, κ),  M_z(α, γ, κ) = −M_z,file(−α, −γ, κ).
//!
//! This is the rule of the MF-Tyre/MF-Swift property files ("TYRESIDE: mounted side of tyre
//! at vehicle/test bench") as published implementations apply it, e.g. Project Chrono's
//! `ChMFTire` (chrono_vehicle/wheeled_vehicle/tire/ChMFTire.cpp, after MFeval: "to flip the
//! side of the tire, we need to invert vy and gamma on the input; on the output side … mirror
//! Fy, Mz and Mx"). [`MagicFormula::mounted_on`] gives the tire for a side; the plant builds
//! one per wheel. Without it every wheel would get the file's ply-steer with the same sign,
//! and a symmetric vehicle driving straight would pull.
//!
//! **Friction circle.** Standard MF 5.2 (the default): the combined forces are G_xα·F_x0
//! and G_yκ·F_y0 + S_Vyκ, nothing else. Its weights G_xα, G_yκ do not depend on road μ, so
//! at low μ the combination can exceed the circle of radius max(|μ_x|, |μ_y|)·F_z near the
//! peak of F_x with some side slip. Clamping that excess would remove up to 6.8 % of the
//! combined force of a standard PAC2002 file (issue 11, measured against an independent
//! PAC2002 implementation) and, for `heavy-mf52` (F_z 0.5–2 FNOMIN, |κ| ≤ 0.3,
//! |α| ≤ 15°), up to 19 % at μ = 0.2, 7.8 % at μ = 0.4, 0.5 % at μ = 0.6 and nothing at
//! its nominal μ 0.83 (the tire crate's test `clamp_excess_by_road_mu` prints the
//! figures). The option
//! [`MagicFormula::friction_circle_clamp`] (vehicle file: `friction_circle_clamp = true` in
//! the tire set), which is not part of MF 5.2, scales the resultant (F_x, F_y) back onto
//! that circle when it exceeds it (the direction is kept; inside the circle nothing
//! changes), so that |F| ≤ μ F_z always holds.
//!
//! **Range.** The load is limited to 10·FNOMIN inside the formula (the dfz² terms would
//! otherwise overflow for absurd loads); λ_μy in the trail stiffness is kept ≥ 1e−6.

use crate::tir::{TirEntry, TirFile, TirSection, TirValue};
use crate::{
    input_ok, tan_alpha, TireError, TireEvaluation, TireForces, TireInput, TireModel,
    TireProperties, TireSide,
};
use std::f64::consts::FRAC_2_PI;

/// Largest load the formula is evaluated at, in units of FNOMIN.
const FZ_MAX_FACTOR: f64 = 10.0;
/// Bound on the slip arguments of the magic formula: far beyond any curve's saturation,
/// small enough that B·x − E·(B·x − atan B·x) cannot overflow.
const SLIP_MAX: f64 = 1e100;
/// Pacejka's ε in B = K / (C D + ε) \[N\].
const EPS_F: f64 = 1e-6;

macro_rules! coefficients {
    ($( $sec:literal : { $( $f:ident = $key:literal $(or $def:expr)? ),* $(,)? } )*) => {
        /// The MF 5.2 / PAC2002 coefficients, named after their `.tir` keys (lower case),
        /// in SI; the P/Q/R/S coefficients are dimensionless (see the `.tir` key docs of
        /// MF-Tool 5.2). Keys marked "default" may be absent from the file.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct MfCoefficients {
            $( $(
                #[doc = concat!("`", $key, "` in \\[", $sec, "\\]", $(" (default ", stringify!($def), ")",)? ".")]
                pub $f: f64,
            )* )*
        }

        impl MfCoefficients {
            /// Reads every coefficient; a missing required one is an error naming the file,
            /// the line of its section and the key.
            pub fn read(t: &TirFile) -> Result<Self, TireError> {
                Ok(Self { $( $( $f: coefficients!(@get t, $sec, $key $(, $def)?), )* )* })
            }

            /// (section, key, value) of every coefficient, in file order.
            pub fn entries(&self) -> Vec<(&'static str, &'static str, f64)> {
                vec![ $( $( ($sec, $key, self.$f), )* )* ]
            }
        }
    };
    (@get $t:expr, $sec:expr, $key:expr) => { $t.number($sec, $key)? };
    (@get $t:expr, $sec:expr, $key:expr, $def:expr) => { $t.number_or($sec, $key, $def)? };
}

coefficients! {
    "DIMENSION": { r0 = "UNLOADED_RADIUS" }
    "VERTICAL": { fnomin = "FNOMIN", kz = "VERTICAL_STIFFNESS", cz = "VERTICAL_DAMPING" }
    "SCALING_COEFFICIENTS": {
        lfzo = "LFZO" or 1.0, lcx = "LCX" or 1.0, lmux = "LMUX" or 1.0, lex = "LEX" or 1.0,
        lkx = "LKX" or 1.0, lhx = "LHX" or 1.0, lvx = "LVX" or 1.0, lgax = "LGAX" or 1.0,
        lcy = "LCY" or 1.0, lmuy = "LMUY" or 1.0, ley = "LEY" or 1.0, lky = "LKY" or 1.0,
        lhy = "LHY" or 1.0, lvy = "LVY" or 1.0, lgay = "LGAY" or 1.0, ltr = "LTR" or 1.0,
        lres = "LRES" or 1.0, lgaz = "LGAZ" or 1.0, lxal = "LXAL" or 1.0, lyka = "LYKA" or 1.0,
        lvyka = "LVYKA" or 1.0, ls = "LS" or 1.0, lsgkp = "LSGKP" or 1.0, lsgal = "LSGAL" or 1.0,
    }
    "LONGITUDINAL_COEFFICIENTS": {
        pcx1 = "PCX1", pdx1 = "PDX1", pdx2 = "PDX2", pdx3 = "PDX3",
        pex1 = "PEX1", pex2 = "PEX2", pex3 = "PEX3", pex4 = "PEX4",
        pkx1 = "PKX1", pkx2 = "PKX2", pkx3 = "PKX3",
        phx1 = "PHX1", phx2 = "PHX2", pvx1 = "PVX1", pvx2 = "PVX2",
        rbx1 = "RBX1", rbx2 = "RBX2", rcx1 = "RCX1", rex1 = "REX1", rex2 = "REX2", rhx1 = "RHX1",
        ptx1 = "PTX1" or 0.0, ptx2 = "PTX2" or 0.0, ptx3 = "PTX3" or 0.0,
    }
    "ROLLING_COEFFICIENTS": { qsy1 = "QSY1" or 0.0 }
    "LATERAL_COEFFICIENTS": {
        pcy1 = "PCY1", pdy1 = "PDY1", pdy2 = "PDY2", pdy3 = "PDY3",
        pey1 = "PEY1", pey2 = "PEY2", pey3 = "PEY3", pey4 = "PEY4",
        pky1 = "PKY1", pky2 = "PKY2", pky3 = "PKY3",
        phy1 = "PHY1", phy2 = "PHY2", phy3 = "PHY3",
        pvy1 = "PVY1", pvy2 = "PVY2", pvy3 = "PVY3", pvy4 = "PVY4",
        rby1 = "RBY1", rby2 = "RBY2", rby3 = "RBY3", rcy1 = "RCY1", rey1 = "REY1", rey2 = "REY2",
        rhy1 = "RHY1", rhy2 = "RHY2",
        rvy1 = "RVY1", rvy2 = "RVY2", rvy3 = "RVY3", rvy4 = "RVY4", rvy5 = "RVY5", rvy6 = "RVY6",
        pty1 = "PTY1" or 0.0, pty2 = "PTY2" or 1.0,
    }
    "ALIGNING_COEFFICIENTS": {
        qbz1 = "QBZ1", qbz2 = "QBZ2", qbz3 = "QBZ3", qbz4 = "QBZ4", qbz5 = "QBZ5",
        qbz9 = "QBZ9", qbz10 = "QBZ10", qcz1 = "QCZ1",
        qdz1 = "QDZ1", qdz2 = "QDZ2", qdz3 = "QDZ3", qdz4 = "QDZ4",
        qdz6 = "QDZ6", qdz7 = "QDZ7", qdz8 = "QDZ8", qdz9 = "QDZ9",
        qez1 = "QEZ1", qez2 = "QEZ2", qez3 = "QEZ3", qez4 = "QEZ4", qez5 = "QEZ5",
        qhz1 = "QHZ1", qhz2 = "QHZ2", qhz3 = "QHZ3", qhz4 = "QHZ4",
        ssz1 = "SSZ1", ssz2 = "SSZ2", ssz3 = "SSZ3", ssz4 = "SSZ4",
    }
}

/// A Magic Formula 5.2 / PAC2002 tire.
#[derive(Clone, Debug, PartialEq)]
pub struct MagicFormula {
    /// The coefficients as read (SI).
    pub c: MfCoefficients,
    /// The side the file's coefficients describe (`TYRESIDE`, default left; module doc).
    pub tyre_side: TireSide,
    /// The side this tire is mounted on (default: `tyre_side`). When it differs from
    /// `tyre_side` the tire is evaluated as the mirror image of the file's (module doc).
    pub mounted_side: TireSide,
    /// Scale (F_x, F_y) back onto the friction circle max(|μ_x|, |μ_y|)·F_z when the
    /// combination exceeds it; not part of MF 5.2, default off (module doc).
    pub friction_circle_clamp: bool,
    /// Carcass and rolling data derived from the file: UNLOADED_RADIUS, VERTICAL_STIFFNESS,
    /// VERTICAL_DAMPING, FNOMIN; relaxation lengths at FNOMIN from PTX1 and PTY1/PTY2
    /// (Pacejka 4.E72–4.E73); rolling resistance QSY1.
    properties: TireProperties,
    /// μ₀: the file's peak friction at FNOMIN, zero camber \[–\].
    mu_nominal: f64,
}

/// The argument u = B x − E (B x − atan(B x)) of the magic formula's outer atan (the inner
/// atan is skipped for E = 0, where it cancels exactly).
#[inline(always)]
fn mf_arg(b: f64, e: f64, x: f64) -> f64 {
    let bx = b * x.clamp(-SLIP_MAX, SLIP_MAX);
    if e == 0.0 {
        bx
    } else {
        bx - e * (bx - bx.atan())
    }
}

/// sin(C atan u), with the exact rational forms for C = 1 (u/√(1 + u²)) and C = 2
/// (2u/(1 + u²)) instead of the two transcendental calls.
#[inline(always)]
fn sin_c_atan(c: f64, u: f64) -> f64 {
    let u = u.clamp(-SLIP_MAX, SLIP_MAX);
    if c == 1.0 {
        u * cos_atan(u)
    } else if c == 2.0 {
        2.0 * u / (1.0 + u * u)
    } else {
        (c * u.atan()).sin()
    }
}

/// cos(C atan u), with the exact forms for C = 1 (1/√(1 + u²)) and C = 2
/// ((1 − u²)/(1 + u²)).
#[inline(always)]
fn cos_c_atan(c: f64, u: f64) -> f64 {
    let u = u.clamp(-SLIP_MAX, SLIP_MAX);
    if c == 1.0 {
        cos_atan(u)
    } else if c == 2.0 {
        let u2 = u * u;
        (1.0 - u2) / (1.0 + u2)
    } else {
        (c * u.atan()).cos()
    }
}

/// The magic formula y = D sin(C atan(B x − E (B x − atan(B x)))) without D.
#[inline(always)]
fn mf_sin(b: f64, c: f64, e: f64, x: f64) -> f64 {
    sin_c_atan(c, mf_arg(b, e, x))
}

/// cos(C atan(B x − E (B x − atan(B x)))): the combined-slip weighting shape.
#[inline(always)]
fn mf_cos(b: f64, c: f64, e: f64, x: f64) -> f64 {
    cos_c_atan(c, mf_arg(b, e, x))
}

/// cos(atan x) = 1/√(1 + x²), exact and cheaper than the two calls.
#[inline(always)]
fn cos_atan(x: f64) -> f64 {
    let x = x.clamp(-SLIP_MAX, SLIP_MAX);
    1.0 / (1.0 + x * x).sqrt()
}

/// The normalising denominator of a combined-slip weight: 1 exactly for a zero shift
/// (the usual case), so the two transcendental calls are skipped.
#[inline(always)]
fn weight_at_shift(b: f64, c: f64, e: f64, shift: f64) -> f64 {
    if shift == 0.0 {
        1.0
    } else {
        nonzero(mf_cos(b, c, e, shift), 1e-9)
    }
}

/// A denominator kept away from zero with its sign.
#[inline(always)]
fn nonzero(x: f64, eps: f64) -> f64 {
    if x.abs() < eps {
        eps.copysign(x)
    } else {
        x
    }
}

/// The `.tir` sections [`MagicFormula::from_tir`] accepts; their entries beyond the MF 5.2
/// coefficients are read but not used.
pub const KNOWN_TIR_SECTIONS: &[&str] = &[
    "MDI_HEADER",
    "UNITS",
    "MODEL",
    "DIMENSION",
    "OPERATING_CONDITIONS",
    "INERTIA",
    "VERTICAL",
    "STRUCTURAL",
    "CONTACT_PATCH",
    "INFLATION_PRESSURE_RANGE",
    "VERTICAL_FORCE_RANGE",
    "LONG_SLIP_RANGE",
    "SLIP_ANGLE_RANGE",
    "INCLINATION_ANGLE_RANGE",
    "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS",
    "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ROLLING_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
    "TURNSLIP_COEFFICIENTS",
    "LOADED_RADIUS_COEFFICIENTS",
    "SHAPE",
    "TIRE_CONDITIONS",
    "BOTTOMING_CURVE",
    "DEFLECTION_LOAD_CURVE",
];

impl MagicFormula {
    /// Builds the model from a parsed `.tir` file, checking the values the formula divides
    /// by; errors name the file, line and key.
    pub fn from_tir(t: &TirFile) -> Result<Self, TireError> {
        let c = MfCoefficients::read(t)?;
        check_sections(t)?;
        check_plausible_ranges(t, &c)?;
        check_shape_coefficients(t, &c)?;
        check_divisors(t, &c)?;
        let mu_nominal = (c.pdy1 * c.lmuy).abs();
        if mu_nominal.is_nan() || mu_nominal <= 0.0 {
            return Err(tir_error(
                t,
                "LATERAL_COEFFICIENTS",
                "PDY1",
                "PDY1·LMUY is 0: no lateral friction".into(),
            ));
        }
        let tyre_side = read_tyre_side(t)?;
        let mut mf = MagicFormula {
            c,
            tyre_side,
            mounted_side: tyre_side,
            friction_circle_clamp: false,
            properties: nominal_properties(&c),
            mu_nominal,
        };
        let ky0 = mf.cornering_stiffness(c.fnomin * c.lfzo);
        if ky0.is_nan() || ky0 <= 0.0 {
            return Err(tir_error(
                t,
                "LATERAL_COEFFICIENTS",
                "PKY1",
                "K_y at FNOMIN must be negative in a .tir file (ISO slip angle: F_y < 0 for α_ISO > 0), i.e. PKY1·PKY2 < 0".into(),
            ));
        }
        mf.properties.relaxation_length_x_m = mf.properties.relaxation_length_x_m.max(0.0);
        Ok(mf)
    }

    /// Parses `.tir` text (`file` names it in errors) and builds the model.
    pub fn from_tir_str(file: &str, text: &str) -> Result<Self, TireError> {
        Self::from_tir(&TirFile::parse(file, text)?)
    }

    /// Builds the model from coefficients (checked as [`MagicFormula::from_tir`] checks a
    /// file).
    pub fn from_coefficients(c: MfCoefficients) -> Result<Self, TireError> {
        Self::from_tir(&Self::coefficients_to_tir(&c))
    }

    /// A complete `.tir` file holding this model's coefficients and TYRESIDE (SI units).
    pub fn to_tir(&self) -> TirFile {
        let mut t = Self::coefficients_to_tir(&self.c);
        if let Some(model) = t.sections.iter_mut().find(|s| s.name == "MODEL") {
            model.entries.push(TirEntry {
                key: "TYRESIDE".into(),
                value: TirValue::Text(self.tyre_side.tir_name().into()),
                line: 0,
            });
        }
        t
    }

    /// This tire mounted on `side` (ISO: left = +y): the file's tire when `side` is its
    /// TYRESIDE, else its mirror image (module doc).
    pub fn mounted_on(&self, side: TireSide) -> Self {
        Self {
            mounted_side: side,
            ..self.clone()
        }
    }

    /// This tire with the friction-circle clamp on or off (module doc).
    pub fn with_friction_circle_clamp(self, on: bool) -> Self {
        Self {
            friction_circle_clamp: on,
            ..self
        }
    }

    fn coefficients_to_tir(c: &MfCoefficients) -> TirFile {
        let text = |key: &str, v: &str| TirEntry {
            key: key.into(),
            value: TirValue::Text(v.into()),
            line: 0,
        };
        let num = |key: &str, v: f64| TirEntry {
            key: key.into(),
            value: TirValue::Number(v),
            line: 0,
        };
        let section = |name: &str, entries: Vec<TirEntry>| TirSection {
            name: name.into(),
            line: 0,
            entries,
            table_header: None,
            table: Vec::new(),
        };
        let mut sections = vec![
            section(
                "MDI_HEADER",
                vec![
                    text("FILE_TYPE", "tir"),
                    num("FILE_VERSION", 3.0),
                    text("FILE_FORMAT", "ASCII"),
                ],
            ),
            section(
                "UNITS",
                ["LENGTH", "FORCE", "ANGLE", "MASS", "TIME"]
                    .iter()
                    .map(|q| text(q, si_name(q)))
                    .collect(),
            ),
            section("MODEL", vec![text("PROPERTY_FILE_FORMAT", "PAC2002")]),
        ];
        for (sec, key, v) in c.entries() {
            if sections.last().is_none_or(|s| s.name != sec) {
                sections.push(section(sec, Vec::new()));
            }
            if let Some(s) = sections.last_mut() {
                s.entries.push(num(key, v));
            }
        }
        TirFile {
            file: String::new(),
            lines: 0,
            sections,
        }
    }

    /// The peak lateral friction of the file at FNOMIN and zero camber \[–\] (μ₀ of the module
    /// doc).
    pub fn mu_nominal(&self) -> f64 {
        self.mu_nominal
    }

    /// Radius of the friction circle at load `fz_n` on road `mu`: the larger of the scaled
    /// |μ_x|, |μ_y| at that load and zero camber \[–\].
    pub fn peak_mu(&self, fz_n: f64, mu: f64) -> f64 {
        let c = &self.c;
        let fz0p = c.fnomin * c.lfzo;
        let fz = fz_n.clamp(0.0, FZ_MAX_FACTOR * c.fnomin);
        let dfz = (fz - fz0p) / fz0p;
        let s = mu.max(0.0) / self.mu_nominal;
        (((c.pdx1 + c.pdx2 * dfz) * c.lmux).abs()).max(((c.pdy1 + c.pdy2 * dfz) * c.lmuy).abs()) * s
    }

    /// K_y(F_z) in the file's ISO sign (negative), zero camber (Pacejka 4.E25) \[N/rad\].
    fn ky_iso(&self, fz: f64, gy: f64) -> f64 {
        self.ky_iso_base(fz) * (1.0 - self.c.pky3 * gy.abs()) * self.c.lky
    }

    /// PKY1·F_z0'·sin(2 atan(F_z / (PKY2 F_z0'))), the load law of K_y; the sine of the
    /// double angle is the exact rational form 2x/(1 + x²) (x is bounded: F_z ≤ 10 FNOMIN).
    #[inline]
    fn ky_iso_base(&self, fz: f64) -> f64 {
        let c = &self.c;
        let fz0p = c.fnomin * c.lfzo;
        let x = fz / (c.pky2 * fz0p);
        c.pky1 * fz0p * (2.0 * x / (1.0 + x * x))
    }

    /// K_x(F_z) (Pacejka 4.E15) \[N\].
    fn kx(&self, fz: f64, dfz: f64) -> f64 {
        let c = &self.c;
        fz * (c.pkx1 + c.pkx2 * dfz) * (c.pkx3 * dfz).exp() * c.lkx
    }
}

fn si_name(q: &str) -> &'static str {
    match q {
        "LENGTH" => "meter",
        "FORCE" => "newton",
        "ANGLE" => "radians",
        "MASS" => "kg",
        _ => "second",
    }
}

impl MagicFormula {
    /// Forces and stiffnesses at `input` with tan α = `ta` (crate sign), on the side the
    /// tire is mounted on: the file's tire, or its mirror image (module doc). The mirror
    /// is a sign m = ±1 on α, γ, F_y and M_z rather than a branch, so that there is one
    /// copy of the formula; m = 1 leaves every number unchanged (bit for bit).
    #[inline]
    fn eval(&self, input: &TireInput, ta: f64) -> TireEvaluation {
        let m = if self.mounted_side == self.tyre_side {
            1.0
        } else {
            -1.0
        };
        let file_input = TireInput {
            alpha_rad: m * input.alpha_rad,
            gamma_rad: m * input.gamma_rad,
            ..*input
        };
        let mut e = self.eval_file_side(&file_input, m * ta);
        e.forces.fy_n *= m;
        e.forces.mz_nm *= m;
        e
    }

    /// The optional friction-circle clamp (not in MF 5.2, off by default; module doc) on
    /// the combined forces `fx`, `fy` and S_Vyκ `svyk` \[N\]: with the clamp on, a
    /// resultant outside the circle of radius max(|μ_x|, |μ_y|) F_z is scaled back onto it.
    #[inline(always)]
    fn clamp_to_friction_circle(
        &self,
        op: &OperatingPoint,
        fx: f64,
        fy: f64,
        svyk: f64,
    ) -> (f64, f64, f64) {
        let c = &self.c;
        let (dfz, fz, lmux, lmuy) = (op.dfz, op.fz, op.lmux, op.lmuy);
        // The weighting functions do not scale with road μ, so at low μ the standard
        // combination can leave the friction circle (the clamp then removes up to 6.8 % of
        // the force of a standard PAC2002 file, 19 % of heavy-mf52's at μ = 0.2).
        if self.friction_circle_clamp {
            let radius = ((c.pdx1 + c.pdx2 * dfz) * lmux)
                .abs()
                .max(((c.pdy1 + c.pdy2 * dfz) * lmuy).abs())
                * fz;
            let mag2 = fx * fx + fy * fy;
            if mag2 > radius * radius && mag2 > 0.0 {
                let k = radius / mag2.sqrt();
                (fx * k, fy * k, svyk * k)
            } else {
                (fx, fy, svyk)
            }
        } else {
            (fx, fy, svyk)
        }
    }

    /// [`MagicFormula::eval`] for the tire the file describes (its TYRESIDE).
    #[inline]
    fn eval_file_side(&self, input: &TireInput, ta: f64) -> TireEvaluation {
        let c = &self.c;
        let fz0p = c.fnomin * c.lfzo;
        // The load-only terms, shared with the stiffnesses (exactly as
        // [`TireModel::cornering_stiffness`] and [`TireModel::slip_stiffness`] give them).
        let fz_ok = fz_positive(input.fz_n);
        let fz = if fz_ok {
            input.fz_n.min(FZ_MAX_FACTOR * c.fnomin)
        } else {
            0.0
        };
        let dfz = (fz - fz0p) / fz0p;
        let kxk = if fz_ok { self.kx(fz, dfz) } else { 0.0 };
        let ky_base = if fz_ok { self.ky_iso_base(fz) } else { 0.0 };
        let ky0 = -(ky_base * c.lky);
        if !input_ok(input) || ta.is_nan() {
            return TireEvaluation {
                forces: TireForces::default(),
                cornering_stiffness: ky0,
                slip_stiffness: kxk,
            };
        }
        let reverse = input.vx_mps < 0.0;
        // |κ| > 1e3 is 1000 times past full sliding: limit it so that products stay finite.
        let kappa = if reverse { -input.kappa } else { input.kappa }.clamp(-1e3, 1e3);
        let mu_scale = input.mu / self.mu_nominal;
        let lmux = c.lmux * mu_scale;
        let lmuy = c.lmuy * mu_scale;
        // α* = tan α_ISO = −tan α (module doc); cos α = 1/√(1 + tan²α) for |α| ≤ π/2.
        let a = -ta.clamp(-SLIP_MAX, SLIP_MAX);
        let cos_a = cos_atan(a);
        let g = input.gamma_rad;
        let op = OperatingPoint {
            fz,
            fz0p,
            dfz,
            kappa,
            a,
            cos_a,
            g,
            lmux,
            lmuy,
            kxk,
        };

        let fx0 = pure_longitudinal(c, &op);
        let lat = pure_lateral(c, &op, ky_base);
        let fx = combined_longitudinal(c, &op, fx0);
        let (fy, svyk) = combined_lateral(c, &op, lat.gy, lat.fy0);
        let (fx, fy, svyk) = self.clamp_to_friction_circle(&op, fx, fy, svyk);
        let mz = aligning_moment(c, &op, &lat, fx, fy, svyk);

        let forces = crate::in_rolling_direction(reverse, fx, fy, mz);
        TireEvaluation {
            forces,
            cornering_stiffness: ky0,
            slip_stiffness: kxk,
        }
    }
}

/// The error for `key` of section `sec` of `t`, at the key's line (or, when absent, where
/// the section is or would be).
fn tir_error(t: &TirFile, sec: &str, key: &str, message: String) -> TireError {
    TireError::Tir {
        file: t.file.clone(),
        line: t
            .entry(sec, key)
            .map_or_else(|| t.missing_line(sec), |e| e.line),
        key: key.into(),
        message,
    }
}

/// `v` (the value of `key` in section `sec`) is > 0.
fn need_positive(t: &TirFile, sec: &str, key: &str, v: f64) -> Result<(), TireError> {
    if v > 0.0 {
        Ok(())
    } else {
        Err(tir_error(t, sec, key, format!("must be > 0, is {v}")))
    }
}

/// Every section of `t` is one of [`KNOWN_TIR_SECTIONS`].
fn check_sections(t: &TirFile) -> Result<(), TireError> {
    // Sections this reader knows (MF 5.2 / 6.x .tir files); any other is a typo or a
    // format this model does not read, and would be ignored silently.
    for sec in &t.sections {
        if !KNOWN_TIR_SECTIONS.contains(&sec.name.as_str()) {
            return Err(TireError::Tir {
                file: t.file.clone(),
                line: sec.line,
                key: sec.name.clone(),
                message: format!(
                    "unknown section [{}] (known: {})",
                    sec.name,
                    KNOWN_TIR_SECTIONS.join(", ")
                ),
            });
        }
    }
    Ok(())
}

/// Dimensions and loads (SI, after `[UNITS]` conversion): unloaded radius R0 \[m\], nominal
/// load F_z0 \[N\] and vertical stiffness \[N/m\] lie in physical ranges.
fn check_plausible_ranges(t: &TirFile, c: &MfCoefficients) -> Result<(), TireError> {
    // Physical ranges (issue 17): wide enough for any road tire from a scooter to a
    // mining truck, narrow enough to catch a wrong [UNITS] (LENGTH = 'mm' on values in
    // metres makes a 0.5 mm radius) or a sign error.
    let in_range = |sec: &str, key: &str, v: f64, lo: f64, hi: f64, unit: &str| {
        if v >= lo && v <= hi {
            Ok(())
        } else {
            Err(tir_error(
                t,
                sec,
                key,
                format!("{v} {unit} (after [UNITS] conversion) is outside the plausible range [{lo}, {hi}] {unit}; check the value and the [UNITS] section"),
            ))
        }
    };
    in_range("DIMENSION", "UNLOADED_RADIUS", c.r0, 0.05, 5.0, "m")?;
    in_range("VERTICAL", "FNOMIN", c.fnomin, 50.0, 1e6, "N")?;
    in_range("VERTICAL", "VERTICAL_STIFFNESS", c.kz, 1e3, 1e9, "N/m")?;
    Ok(())
}

/// Peak, friction scaling, curvature and relaxation coefficients of the pure-slip curves:
/// μ_x, μ_y > 0 at F_z0 (PDX1, PDY1; 4.E13, 4.E23), λ_μx, λ_μy ≥ 0, E_x, E_y ≤ 1 at F_z0 (PEX1,
/// PEY1; 4.E14, 4.E24) and the relaxation coefficients PTX1, PTY1 > 0 or absent (4.E72,
/// 4.E73).
fn check_shape_coefficients(t: &TirFile, c: &MfCoefficients) -> Result<(), TireError> {
    need_positive(t, "LONGITUDINAL_COEFFICIENTS", "PDX1", c.pdx1)?;
    need_positive(t, "LATERAL_COEFFICIENTS", "PDY1", c.pdy1)?;
    for (key, v) in [("LMUX", c.lmux), ("LMUY", c.lmuy)] {
        if v < 0.0 {
            return Err(tir_error(
                t,
                "SCALING_COEFFICIENTS",
                key,
                format!("a friction scaling factor must be ≥ 0, is {v}"),
            ));
        }
    }
    for (key, v) in [("PEX1", c.pex1), ("PEY1", c.pey1)] {
        let sec = if key == "PEX1" {
            "LONGITUDINAL_COEFFICIENTS"
        } else {
            "LATERAL_COEFFICIENTS"
        };
        if v > 1.0 {
            return Err(tir_error(
                t,
                sec,
                key,
                format!("the curvature factor E must be ≤ 1 (Pacejka 4.E14, 4.E24), is {v}"),
            ));
        }
    }
    for (sec, key, v) in [
        ("LONGITUDINAL_COEFFICIENTS", "PTX1", c.ptx1),
        ("LATERAL_COEFFICIENTS", "PTY1", c.pty1),
    ] {
        // Written as 0 in a file it is a mistake; absent (or 0 from code) means none.
        let from_file = t.entry(sec, key).is_some_and(|e| e.line > 0);
        if v < 0.0 || (from_file && v == 0.0) {
            return Err(tir_error(
                t,
                sec,
                key,
                format!("a relaxation-length coefficient must be > 0 (omit it for none), is {v}"),
            ));
        }
    }
    Ok(())
}

/// The values the formula divides by: R0 \[m\], F_z0 \[N\], vertical stiffness \[N/m\],
/// λ_Fz0 (4.E1), C_x, C_y (PCX1, PCY1; 4.E11, 4.E21), K_xκ (PKX1; 4.E15), PKY2 (4.E25),
/// and a vertical damping \[N·s/m\] ≥ 0.
fn check_divisors(t: &TirFile, c: &MfCoefficients) -> Result<(), TireError> {
    need_positive(t, "DIMENSION", "UNLOADED_RADIUS", c.r0)?;
    need_positive(t, "VERTICAL", "FNOMIN", c.fnomin)?;
    need_positive(t, "VERTICAL", "VERTICAL_STIFFNESS", c.kz)?;
    need_positive(t, "SCALING_COEFFICIENTS", "LFZO", c.lfzo)?;
    need_positive(t, "LONGITUDINAL_COEFFICIENTS", "PCX1", c.pcx1)?;
    need_positive(t, "LATERAL_COEFFICIENTS", "PCY1", c.pcy1)?;
    need_positive(t, "LONGITUDINAL_COEFFICIENTS", "PKX1", c.pkx1)?;
    if c.cz < 0.0 {
        return Err(tir_error(
            t,
            "VERTICAL",
            "VERTICAL_DAMPING",
            format!("must be ≥ 0, is {}", c.cz),
        ));
    }
    if c.pky2 == 0.0 {
        return Err(tir_error(
            t,
            "LATERAL_COEFFICIENTS",
            "PKY2",
            "must not be 0".into(),
        ));
    }
    Ok(())
}

/// `[MODEL]` TYRESIDE: the side of the vehicle the file's tire is measured on (left when
/// absent).
fn read_tyre_side(t: &TirFile) -> Result<TireSide, TireError> {
    Ok(match t.entry("MODEL", "TYRESIDE") {
        None => TireSide::Left,
        Some(e) => match &e.value {
            TirValue::Text(v) if v.trim().eq_ignore_ascii_case("LEFT") => TireSide::Left,
            TirValue::Text(v) if v.trim().eq_ignore_ascii_case("RIGHT") => TireSide::Right,
            v => {
                let shown = match v {
                    TirValue::Text(t) => format!("'{t}'"),
                    TirValue::Number(n) => n.to_string(),
                };
                return Err(tir_error(
                    t,
                    "MODEL",
                    "TYRESIDE",
                    format!("must be 'LEFT' or 'RIGHT', is {shown}"),
                ));
            }
        },
    })
}

/// The properties the plant reads, at the nominal load F_z = F_z0 and zero camber: radius
/// \[m\], vertical stiffness \[N/m\] and damping \[N·s/m\], rated load \[N\], relaxation
/// lengths \[m\] and the rolling-resistance coefficient QSY1 \[-\].
fn nominal_properties(c: &MfCoefficients) -> TireProperties {
    TireProperties {
        unloaded_radius_m: c.r0,
        vertical_stiffness_n_per_m: c.kz,
        vertical_damping_ns_per_m: c.cz,
        rated_load_n: c.fnomin,
        // Pacejka 4.E72 at F_z = F_z0 (dfz = 0): σ_κ = F_z0 PTX1 R0 / F_z0 · λ.
        relaxation_length_x_m: (c.ptx1 * c.r0 * c.lsgkp).abs(),
        // 4.E73 at F_z = F_z0, zero camber.
        relaxation_length_y_m: (c.pty1
            * (2.0 * (1.0 / (c.pty2 * c.lfzo)).atan()).sin()
            * c.r0
            * c.lfzo
            * c.lsgal)
            .abs(),
        rolling_resistance: c.qsy1.abs(),
    }
}

/// The load, slips and friction scaling every stage of [`MagicFormula::eval_file_side`]
/// reads, in the file's ISO sign and the rolling direction.
struct OperatingPoint {
    /// F_z, limited to FZ_MAX_FACTOR · F_z0 (0 when not positive) \[N\].
    fz: f64,
    /// F'_z0 = F_z0 λ_Fz0 (4.E1) \[N\].
    fz0p: f64,
    /// df_z = (F_z − F'_z0) / F'_z0 (4.E2) \[-\].
    dfz: f64,
    /// κ, limited to ±1e3 \[-\].
    kappa: f64,
    /// α* = tan α_ISO (4.E3) \[-\].
    a: f64,
    /// cos α \[-\].
    cos_a: f64,
    /// γ \[rad\].
    g: f64,
    /// λ_μx scaled by road μ / nominal μ \[-\].
    lmux: f64,
    /// λ_μy scaled by road μ / nominal μ \[-\].
    lmuy: f64,
    /// K_xκ (4.E15) \[N\].
    kxk: f64,
}

/// The pure-lateral terms the later stages reuse.
struct PureLateral {
    /// γ_y = γ λ_γy \[rad\].
    gy: f64,
    /// K_yα with camber (4.E25) \[N/rad\].
    ky: f64,
    /// The horizontal shift S_Hy \[-\].
    shy: f64,
    /// The shape factor C_y \[-\].
    cy: f64,
    /// The stiffness factor B_y \[-\].
    by: f64,
    /// The vertical shift S_Vy \[N\].
    svy: f64,
    /// The pure-slip side force F_y0 \[N\].
    fy0: f64,
}

/// Pure longitudinal slip (Pacejka 4.E9–4.E18): F_x0 \[N\].
#[inline(always)]
fn pure_longitudinal(c: &MfCoefficients, op: &OperatingPoint) -> f64 {
    let (dfz, fz, kappa, lmux, kxk) = (op.dfz, op.fz, op.kappa, op.lmux, op.kxk);
    let gx = op.g * c.lgax;
    let shx = (c.phx1 + c.phx2 * dfz) * c.lhx;
    let kx_ = kappa + shx;
    let cx = c.pcx1 * c.lcx;
    let dx = (c.pdx1 + c.pdx2 * dfz) * (1.0 - c.pdx3 * gx * gx) * lmux * fz;
    let ex = ((c.pex1 + c.pex2 * dfz + c.pex3 * dfz * dfz) * (1.0 - c.pex4 * kx_.signum()) * c.lex)
        .min(1.0);
    let bx = kxk / nonzero(cx * dx, EPS_F);
    let svx = fz * (c.pvx1 + c.pvx2 * dfz) * c.lvx * lmux;
    dx * mf_sin(bx, cx, ex, kx_) + svx
}

/// Pure lateral slip (Pacejka 4.E19–4.E30): F_y0 \[N\] and the terms the combined-slip and
/// aligning stages reuse; `ky_base` is K_yα at zero camber before λ_Ky (4.E25) \[N/rad\].
#[inline(always)]
fn pure_lateral(c: &MfCoefficients, op: &OperatingPoint, ky_base: f64) -> PureLateral {
    let (dfz, fz, a, lmuy) = (op.dfz, op.fz, op.a, op.lmuy);
    let gy = op.g * c.lgay;
    let ky = ky_base * (1.0 - c.pky3 * gy.abs()) * c.lky;
    let shy = (c.phy1 + c.phy2 * dfz) * c.lhy + c.phy3 * gy;
    let ay = a + shy;
    let cy = c.pcy1 * c.lcy;
    let dy = (c.pdy1 + c.pdy2 * dfz) * (1.0 - c.pdy3 * gy * gy) * lmuy * fz;
    let ey =
        ((c.pey1 + c.pey2 * dfz) * (1.0 - (c.pey3 + c.pey4 * gy) * ay.signum()) * c.ley).min(1.0);
    let by = ky / nonzero(cy * dy, EPS_F);
    let svy = fz * ((c.pvy1 + c.pvy2 * dfz) * c.lvy + (c.pvy3 + c.pvy4 * dfz) * gy) * lmuy;
    let fy0 = dy * mf_sin(by, cy, ey, ay) + svy;
    PureLateral {
        gy,
        ky,
        shy,
        cy,
        by,
        svy,
        fy0,
    }
}

/// Combined slip, longitudinal (Pacejka 4.E50–4.E57): F_x = G_xα F_x0 \[N\].
#[inline(always)]
fn combined_longitudinal(c: &MfCoefficients, op: &OperatingPoint, fx0: f64) -> f64 {
    let (dfz, kappa, a) = (op.dfz, op.kappa, op.a);
    let shxa = c.rhx1;
    let bxa = c.rbx1 * cos_atan(c.rbx2 * kappa) * c.lxal;
    let exa = (c.rex1 + c.rex2 * dfz).min(1.0);
    let gxa = mf_cos(bxa, c.rcx1, exa, a + shxa) / weight_at_shift(bxa, c.rcx1, exa, shxa);
    gxa * fx0
}

/// Combined slip, lateral (Pacejka 4.E58–4.E67): F_y = G_yκ F_y0 + S_Vyκ and S_Vyκ \[N\];
/// `gy` is γ_y \[rad\].
#[inline(always)]
fn combined_lateral(c: &MfCoefficients, op: &OperatingPoint, gy: f64, fy0: f64) -> (f64, f64) {
    let (dfz, fz, kappa, a, lmuy) = (op.dfz, op.fz, op.kappa, op.a, op.lmuy);
    let dvyk = (c.pdy1 + c.pdy2 * dfz)
        * (1.0 - c.pdy3 * gy * gy)
        * lmuy
        * fz
        * (c.rvy1 + c.rvy2 * dfz + c.rvy3 * gy)
        * cos_atan(c.rvy4 * a);
    // Skip the transcendental calls when the file has no κ-induced side force.
    let svyk = if dvyk == 0.0 {
        0.0
    } else {
        dvyk * (c.rvy5 * (c.rvy6 * kappa).atan()).sin() * c.lvyka
    };
    let shyk = c.rhy1 + c.rhy2 * dfz;
    let byk = c.rby1 * cos_atan(c.rby2 * (a - c.rby3)) * c.lyka;
    let eyk = (c.rey1 + c.rey2 * dfz).min(1.0);
    let gyk = mf_cos(byk, c.rcy1, eyk, kappa + shyk) / weight_at_shift(byk, c.rcy1, eyk, shyk);
    (gyk * fy0 + svyk, svyk)
}

/// Aligning moment, pure (Pacejka 4.E31–4.E49) and combined (4.E69–4.E71): M_z \[N·m\]
/// from the combined forces `fx`, `fy` and S_Vyκ `svyk` \[N\].
#[inline(always)]
fn aligning_moment(
    c: &MfCoefficients,
    op: &OperatingPoint,
    lat: &PureLateral,
    fx: f64,
    fy: f64,
    svyk: f64,
) -> f64 {
    let (fz, fz0p, dfz, kappa, a, cos_a, lmuy, kxk) = (
        op.fz, op.fz0p, op.dfz, op.kappa, op.a, op.cos_a, op.lmuy, op.kxk,
    );
    let (ky, shy, svy, by, cy) = (lat.ky, lat.shy, lat.svy, lat.by, lat.cy);
    let gz = op.g * c.lgaz;
    let lmuy_t = lmuy.max(1e-6);
    let sht = c.qhz1 + c.qhz2 * dfz + (c.qhz3 + c.qhz4 * dfz) * gz;
    let at = a + sht;
    let bt = (c.qbz1 + c.qbz2 * dfz + c.qbz3 * dfz * dfz)
        * (1.0 + c.qbz4 * gz + c.qbz5 * gz.abs())
        * c.lky
        / lmuy_t;
    let ct = c.qcz1;
    let dt = fz
        * (c.qdz1 + c.qdz2 * dfz)
        * (1.0 + c.qdz3 * gz + c.qdz4 * gz * gz)
        * (c.r0 / fz0p)
        * c.ltr;
    let qez45 = c.qez4 + c.qez5 * gz;
    // The curvature's slip-dependent part, skipped (its atan) when the file has none.
    let et_slip = if qez45 == 0.0 {
        1.0
    } else {
        1.0 + qez45 * FRAC_2_PI * (bt * ct * at).atan()
    };
    let et = ((c.qez1 + c.qez2 * dfz + c.qez3 * dfz * dfz) * et_slip).min(1.0);
    let ky_nz = nonzero(ky, EPS_F);
    let shf = shy + svy / ky_nz;
    let ar = a + shf;
    let br = c.qbz9 * c.lky / lmuy_t + c.qbz10 * by * cy;
    let dr = fz * ((c.qdz6 + c.qdz7 * dfz) * c.lres + (c.qdz8 + c.qdz9 * dfz) * gz) * c.r0 * lmuy;
    let kk = kxk / ky_nz * kappa;
    let kk2 = kk * kk;
    let at_eq = (at * at + kk2).sqrt().copysign(at);
    let ar_eq = (ar * ar + kk2).sqrt().copysign(ar);
    let t = dt * mf_cos(bt, ct, et, at_eq) * cos_a;
    let mzr = dr * cos_atan(br * ar_eq) * cos_a;
    let s = c.r0 * (c.ssz1 + c.ssz2 * (fy / fz0p) + (c.ssz3 + c.ssz4 * dfz) * gz) * c.ls;
    -t * (fy - svyk) + mzr + s * fx
}

/// F_z > 0 and not NaN (the stiffness functions' guard).
#[inline(always)]
fn fz_positive(fz: f64) -> bool {
    fz > 0.0
}

impl TireModel for MagicFormula {
    fn forces(&self, input: &TireInput) -> TireForces {
        if !input_ok(input) {
            return TireForces::default();
        }
        let alpha = input
            .alpha_rad
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        self.eval(input, tan_alpha(alpha)).forces
    }

    fn forces_and_stiffness(&self, input: &TireInput, tan_alpha: f64) -> TireEvaluation {
        self.eval(input, tan_alpha)
    }

    /// −K_y(F_z) at zero camber: the slope ∂F_y/∂α at the origin in this crate's sign (exact
    /// when the file has no horizontal shift S_Hy) \[N/rad\].
    fn cornering_stiffness(&self, fz_n: f64) -> f64 {
        if fz_n.is_nan() || fz_n <= 0.0 {
            return 0.0;
        }
        -self.ky_iso(fz_n.min(FZ_MAX_FACTOR * self.c.fnomin), 0.0)
    }

    /// K_x(F_z) (exact when the file has no horizontal shift S_Hx) \[N\].
    fn slip_stiffness(&self, fz_n: f64) -> f64 {
        if fz_n.is_nan() || fz_n <= 0.0 {
            return 0.0;
        }
        let c = &self.c;
        let fz0p = c.fnomin * c.lfzo;
        let fz = fz_n.min(FZ_MAX_FACTOR * c.fnomin);
        self.kx(fz, (fz - fz0p) / fz0p)
    }

    fn properties(&self) -> &TireProperties {
        &self.properties
    }
}
