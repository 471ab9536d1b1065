//! A checked vehicle and the facts derived from it: whole-vehicle mass, CG and yaw inertia,
//! axle positions from the CG, steering ratios, static wheel loads and the linear 2-DOF model
//! (SPEC §1–§3).

use std::collections::BTreeMap;
use std::path::Path;

use multiaxle_core::{LinearAxle, LinearVehicle, MAX_AXLES};
use multiaxle_tire::{Tire, TireModel, TireSpec};

use crate::error::FileError;
use crate::load::{from_table, from_toml_str};
use crate::spec::{AxleSpec, MotorSpec, VehicleSpec};

/// One axle, checked, with its derived quantities.
#[derive(Clone, Debug, PartialEq)]
pub struct Axle {
    /// The axle as written in the file.
    pub spec: AxleSpec,
    /// Longitudinal position from the whole-vehicle CG, positive ahead \[m\] (SPEC §1 x_i).
    pub x_m: f64,
    /// Linear steering ratio ρ_i = L_ik / L_1k for a steered axle, 0 for a fixed one \[–\]
    /// (paper eq. (3)).
    pub steer_ratio: f64,
    /// Static vertical load on each of its two tires \[N\] (spring solution, SPEC §2).
    pub static_wheel_load_n: f64,
    /// Cornering stiffness of the whole axle (both tires) at the static load \[N/rad\].
    pub cornering_stiffness_n_per_rad: f64,
}

/// A checked vehicle: the file, its tires built, and everything derived from it.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The file as written.
    pub spec: VehicleSpec,
    /// The axles with derived quantities, front to rear.
    pub axles: Vec<Axle>,
    /// The tire sets, built, by name.
    pub tires: BTreeMap<String, Tire>,
    /// 0-based index k of the reference axle.
    pub reference_axle: usize,
    /// Whole-vehicle mass: sprung plus all unsprung masses \[kg\].
    pub total_mass_kg: f64,
    /// Whole-vehicle CG behind the first axle \[m\].
    pub cg_behind_first_axle_m: f64,
    /// Whole-vehicle CG height at static ride height \[m\] (unsprung masses at wheel-centre
    /// height).
    pub cg_height_m: f64,
    /// Whole-vehicle yaw inertia about the whole-vehicle CG \[kg·m²\]: the body's own, its
    /// offset from the CG, and Σ m_u (x_j² + y_j²) (SPEC §1).
    pub yaw_inertia_kg_m2: f64,
}

/// A named built-in vehicle file, compiled into the binary.
pub struct Builtin {
    /// Name used on the command line.
    pub name: &'static str,
    /// The file text.
    pub source: &'static str,
}

/// The built-in vehicles; the first is the default.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "paper-8x8",
        source: include_str!("../../../vehicles/paper-8x8.toml"),
    },
    Builtin {
        name: "car-2axle",
        source: include_str!("../../../vehicles/car-2axle.toml"),
    },
];

/// The names of the built-in vehicles, comma-separated (for messages).
pub fn builtin_names() -> String {
    BUILTINS
        .iter()
        .map(|b| b.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Name of the default vehicle (the paper's 8-axle, 16-motor vehicle).
pub const DEFAULT_VEHICLE: &str = "paper-8x8";

impl Vehicle {
    /// A built-in vehicle by name (see [`BUILTINS`]).
    pub fn builtin(name: &str) -> Result<Self, FileError> {
        let b = BUILTINS
            .iter()
            .find(|b| b.name == name)
            .ok_or_else(|| FileError {
                file: name.to_string(),
                field: String::new(),
                position: None,
                message: format!(
                    "no built-in vehicle of that name (built-ins: {})",
                    builtin_names()
                ),
            })?;
        Self::from_source(&format!("builtin:{}", b.name), b.source, Path::new("."))
    }

    /// Reads and checks a vehicle file.
    pub fn from_file(path: &Path) -> Result<Self, FileError> {
        let (file, source) = crate::load::read_source(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_source(&file, &source, base)
    }

    /// A built-in name or a path: a path if it names an existing file or ends in `.toml`.
    pub fn from_name_or_path(name_or_path: &str) -> Result<Self, FileError> {
        let path = Path::new(name_or_path);
        if path.exists() || name_or_path.ends_with(".toml") {
            Self::from_file(path)
        } else {
            Self::builtin(name_or_path)
        }
    }

    /// Parses and checks the text `source` of `file`; `base_dir` resolves relative paths.
    pub fn from_source(file: &str, source: &str, base_dir: &Path) -> Result<Self, FileError> {
        let spec: VehicleSpec = from_toml_str(file, source)?;
        let err = |field: &str, message: String| FileError::at(file, source, field, message);
        check_values(&spec, &err)?;

        let tires = build_tires(file, source, base_dir, &spec)?;
        check_links(&spec, &tires, &err)?;

        // Whole-vehicle mass and CG (SPEC §1): unsprung masses sit at their axle, at wheel-centre
        // height (the tire's unloaded radius less its static deflection is a refinement of
        // millimetres; the unloaded radius is used).
        let body = &spec.body;
        let unsprung: f64 = spec.axles.iter().map(|a| 2.0 * a.unsprung_mass_kg).sum();
        let total_mass_kg = body.mass_kg + unsprung;
        let cg_behind = (body.mass_kg * body.cg_behind_first_axle_m
            + spec
                .axles
                .iter()
                .map(|a| 2.0 * a.unsprung_mass_kg * a.position_m)
                .sum::<f64>())
            / total_mass_kg;
        let wheel_centre = |a: &AxleSpec| tires[&a.tire].properties().unloaded_radius_m;
        let cg_height_m = (body.mass_kg * body.cg_height_m
            + spec
                .axles
                .iter()
                .map(|a| 2.0 * a.unsprung_mass_kg * wheel_centre(a))
                .sum::<f64>())
            / total_mass_kg;
        let x_of = |a: &AxleSpec| cg_behind - a.position_m;
        let first = spec.axles.first().map(|a| a.position_m).unwrap_or(0.0);
        let last = spec.axles.last().map(|a| a.position_m).unwrap_or(0.0);
        if !(cg_behind > first && cg_behind < last) {
            return Err(err(
                "body.cg_behind_first_axle_m",
                format!("the whole-vehicle CG lies {cg_behind:.3} m behind the first axle, outside the axle span [{first}, {last}] m"),
            ));
        }
        let body_offset = cg_behind - body.cg_behind_first_axle_m;
        let yaw_inertia_kg_m2 = body.yaw_inertia_kg_m2
            + body.mass_kg * body_offset * body_offset
            + spec
                .axles
                .iter()
                .map(|a| 2.0 * a.unsprung_mass_kg * (x_of(a).powi(2) + (a.track_m / 2.0).powi(2)))
                .sum::<f64>();

        let reference_axle = spec.steering.reference_axle - 1;
        let x_k = x_of(&spec.axles[reference_axle]);
        let l1k = x_of(&spec.axles[0]) - x_k;
        let loads = static_wheel_loads(&spec, cg_behind, &tires);
        let mut axles = Vec::with_capacity(spec.axles.len());
        for (i, (a, load)) in spec.axles.iter().zip(loads).enumerate() {
            let x_m = x_of(a);
            if load <= 0.0 {
                return Err(err(&format!("axles[{i}]"), format!("the static load on this axle's wheels is {load:.0} N: the vehicle would tip; move the CG or change spring rates")));
            }
            let c = 2.0 * tires[&a.tire].cornering_stiffness(load);
            if !(c.is_finite() && c > 0.0) {
                return Err(err(&format!("axles[{i}].tire"), format!("tire set `{}` has cornering stiffness {c} N/rad at the axle's static load {load:.0} N; it must be > 0", a.tire)));
            }
            axles.push(Axle {
                spec: a.clone(),
                x_m,
                steer_ratio: if a.steered { (x_m - x_k) / l1k } else { 0.0 },
                static_wheel_load_n: load,
                cornering_stiffness_n_per_rad: c,
            });
        }
        if !(total_mass_kg.is_finite() && yaw_inertia_kg_m2.is_finite()) {
            return Err(err(
                "axles",
                format!("the whole-vehicle mass {total_mass_kg} kg or yaw inertia {yaw_inertia_kg_m2} kg·m² is not finite: a position, track or mass is far too large"),
            ));
        }
        let v = Self {
            spec,
            axles,
            tires,
            reference_axle,
            total_mass_kg,
            cg_behind_first_axle_m: cg_behind,
            cg_height_m,
            yaw_inertia_kg_m2,
        };
        v.linear_checked()
            .map_err(|e| err("axles", format!("no linear 2-DOF model can be made ({e:?}): a position, track, mass or inertia is out of range")))?;
        check_step_rate(&v, &err)?;
        Ok(v)
    }

    /// The fastest of the suspension, wheel-hop and body modes, estimated mode by mode as
    /// decoupled one-degree-of-freedom oscillators m ẍ + c ẋ + k x = 0 (largest |λ| of the two
    /// roots, \[rad/s\]):
    /// - wheel hop of axle i: m = unsprung mass, k = spring + tire vertical stiffness,
    ///   c = damper + tire vertical damping;
    /// - body heave: m = sprung mass, k and c = Σ over wheels of spring and tire in series
    ///   (the damper alone for c);
    /// - body pitch: I = pitch inertia, k = Σ k_e x², c = Σ c x² (x from the sprung CG);
    /// - body roll: I = roll inertia, k = Σ k_e (t/2)², c = Σ c (t/2)².
    ///
    /// An explicit step of size h stays stable and accurate while |λ|·h is well below 1; see
    /// [`MAX_RATE_TIMES_STEP`].
    pub fn fastest_mode(&self) -> Mode {
        let spec = &self.spec;
        let body = &spec.body;
        let xs = spec.body.cg_behind_first_axle_m;
        let mut modes = Vec::new();
        let (mut kh, mut ch, mut kp, mut cp, mut kr, mut cr) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, a) in spec.axles.iter().enumerate() {
            let tp = self.tires[&a.tire].properties();
            let kt = tp.vertical_stiffness_n_per_m;
            let ks = a.spring_n_per_m;
            // An anti-roll bar stiffens the anti-phase hop of the axle's two wheels by
            // 2 K_bar / B² (each wheel feels K_bar / B² times the travel difference 2 s).
            let hop_k = if a.anti_roll_stiffness_nm_per_rad > 0.0 {
                ks + kt + 2.0 * a.anti_roll_stiffness_nm_per_rad / (a.track_m * a.track_m)
            } else {
                ks + kt
            };
            modes.push(Mode {
                rate_per_s: oscillator_rate(
                    a.unsprung_mass_kg,
                    a.damper_ns_per_m + tp.vertical_damping_ns_per_m,
                    hop_k,
                ),
                mode: format!(
                    "wheel-hop mode of axle {} (unsprung mass on spring + tire)",
                    i + 1
                ),
                field: format!("axles[{i}].unsprung_mass_kg"),
            });
            let ke = ks * kt / (ks + kt);
            let x = a.position_m - xs;
            let y = a.track_m / 2.0;
            kh += 2.0 * ke;
            ch += 2.0 * a.damper_ns_per_m;
            kp += 2.0 * ke * x * x;
            cp += 2.0 * a.damper_ns_per_m * x * x;
            kr += if a.anti_roll_stiffness_nm_per_rad > 0.0 {
                self.axle_roll_stiffness_nm_per_rad(i)
            } else {
                2.0 * ke * y * y
            };
            cr += 2.0 * a.damper_ns_per_m * y * y;
        }
        modes.push(Mode {
            rate_per_s: oscillator_rate(body.mass_kg, ch, kh),
            mode: "body heave mode (sprung mass on springs and tires)".into(),
            field: "body.mass_kg".into(),
        });
        modes.push(Mode {
            rate_per_s: oscillator_rate(body.pitch_inertia_kg_m2, cp, kp),
            mode: "body pitch mode (pitch inertia on springs and tires)".into(),
            field: "body.pitch_inertia_kg_m2".into(),
        });
        modes.push(Mode {
            rate_per_s: oscillator_rate(body.roll_inertia_kg_m2, cr, kr),
            mode: "body roll mode (roll inertia on springs and tires across the track)".into(),
            field: "body.roll_inertia_kg_m2".into(),
        });
        modes
            .into_iter()
            .max_by(|a, b| {
                // A non-finite rate is the worst of all.
                let key = |m: &Mode| {
                    if m.rate_per_s.is_finite() {
                        m.rate_per_s
                    } else {
                        f64::INFINITY
                    }
                };
                key(a).total_cmp(&key(b))
            })
            .unwrap_or(Mode {
                rate_per_s: 0.0,
                mode: String::new(),
                field: String::new(),
            })
    }

    /// Roll stiffness of axle `i` (0-based) against the ground \[N·m/rad\]: its springs
    /// k_s B²/2 plus its anti-roll bar K_bar, in series with its tires k_t B²/2 (Gillespie,
    /// *Fundamentals of Vehicle Dynamics*, ch. 9; Milliken & Milliken, *Race Car Vehicle
    /// Dynamics*, ch. 18), for the body rolled by a small angle with the roll centre at the
    /// ground. The moment the axle takes in steady roll is this times the roll angle, so
    /// the axles share the elastic (roll-angle) part of the lateral load transfer in
    /// proportion to it; roll centres above the ground add a geometric part.
    pub fn axle_roll_stiffness_nm_per_rad(&self, i: usize) -> f64 {
        let a = &self.axles[i].spec;
        let half_b2 = 0.5 * a.track_m * a.track_m;
        let kt = self.tires[&a.tire].properties().vertical_stiffness_n_per_m * half_b2;
        let ks = a.spring_n_per_m * half_b2 + a.anti_roll_stiffness_nm_per_rad;
        ks * kt / (ks + kt)
    }

    /// The file's name field.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// The tire of axle `i` (0-based).
    pub fn tire(&self, axle: usize) -> &Tire {
        &self.tires[&self.axles[axle].spec.tire]
    }

    /// The motor of axle `i` (0-based), if driven.
    pub fn motor(&self, axle: usize) -> Option<&MotorSpec> {
        self.axles[axle]
            .spec
            .motor
            .as_ref()
            .map(|m| &self.spec.motors[m])
    }

    /// L_1k = x_1 − x_k \[m\].
    pub fn wheelbase_to_reference_m(&self) -> f64 {
        self.axles[0].x_m - self.axles[self.reference_axle].x_m
    }

    /// Rolling radius of the tires of axle `i` at their static load \[m\]: the unloaded radius
    /// less the static tire deflection F_z / k_t.
    pub fn rolling_radius_m(&self, axle: usize) -> f64 {
        let p = self.tire(axle).properties();
        p.unloaded_radius_m - self.axles[axle].static_wheel_load_n / p.vertical_stiffness_n_per_m
    }

    /// The linear 2-DOF model data, or why none can be made.
    fn linear_checked(&self) -> Result<LinearVehicle, multiaxle_core::LinearError> {
        let axles: Vec<LinearAxle> = self
            .axles
            .iter()
            .map(|a| LinearAxle {
                x_m: a.x_m,
                cornering_stiffness_n_per_rad: a.cornering_stiffness_n_per_rad,
                steer_ratio: a.steer_ratio,
            })
            .collect();
        LinearVehicle::new(
            self.total_mass_kg,
            self.yaw_inertia_kg_m2,
            &axles,
            self.reference_axle,
        )
    }

    /// The linear 2-DOF model data (SPEC §3), axle cornering stiffness at static load.
    pub fn linear(&self) -> LinearVehicle {
        // `from_source` builds this model once and refuses the file if it cannot be made.
        self.linear_checked()
            .expect("a checked vehicle always makes a valid linear model")
    }
}

/// Plant integration step that `vehicle check` judges a vehicle's fastest mode against \[s\]:
/// the plant's default step (`multiaxle_plant::IntegrationParams::default().step_s`).
pub const DEFAULT_PLANT_STEP_S: f64 = 2e-3;

/// Largest |λ|·h accepted for the fastest mode λ of a vehicle at plant step h \[–\]. The
/// plant's IMEX AB2 scheme takes the suspension and body accelerations explicitly: AB2 is
/// stable on the negative real axis only for |λ|·h < 1 and loses accuracy well before; 0.5
/// keeps a factor 2 from that edge. The shipped vehicles are at 0.2 or below (wheel hop).
pub const MAX_RATE_TIMES_STEP: f64 = 0.5;

/// One vibration mode of a vehicle, as estimated by [`Vehicle::fastest_mode`].
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Largest |λ| of the mode's characteristic roots \[rad/s\] (the natural frequency of
    /// an under-damped mode, the fast root of an over-damped one).
    pub rate_per_s: f64,
    /// Which mode, in words.
    pub mode: String,
    /// The vehicle-file field that the mode's mass or inertia comes from.
    pub field: String,
}

/// Largest |λ| of m λ² + c λ + k = 0 \[rad/s\]: √(k/m) when under-damped, else the fast root.
fn oscillator_rate(m: f64, c: f64, k: f64) -> f64 {
    let half = c / (2.0 * m);
    let w2 = k / m;
    if half * half <= w2 {
        w2.sqrt()
    } else {
        half + (half * half - w2).sqrt()
    }
}

fn join_keys<V>(map: &BTreeMap<String, V>) -> String {
    if map.is_empty() {
        return "none".into();
    }
    map.keys()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every axle names a tire set of `[tires]` and, if it has one, a motor of `[motors]`.
fn check_links(
    spec: &VehicleSpec,
    tires: &BTreeMap<String, Tire>,
    err: ErrFn,
) -> Result<(), FileError> {
    for (i, a) in spec.axles.iter().enumerate() {
        if !tires.contains_key(&a.tire) {
            return Err(err(
                &format!("axles[{i}].tire"),
                format!(
                    "no tire set named `{}` in [tires] (defined: {})",
                    a.tire,
                    join_keys(tires)
                ),
            ));
        }
        if let Some(m) = &a.motor {
            if !spec.motors.contains_key(m) {
                return Err(err(
                    &format!("axles[{i}].motor"),
                    format!(
                        "no motor named `{m}` in [motors] (defined: {})",
                        join_keys(&spec.motors)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The fastest natural mode must be integrable at the plant's default step
/// (|λ|·h ≤ `MAX_RATE_TIMES_STEP`), so that a file the check accepts also runs.
fn check_step_rate(v: &Vehicle, err: ErrFn) -> Result<(), FileError> {
    let fastest = v.fastest_mode();
    if !(fastest.rate_per_s.is_finite()
        && fastest.rate_per_s * DEFAULT_PLANT_STEP_S <= MAX_RATE_TIMES_STEP)
    {
        return Err(err(
            &fastest.field,
            format!(
                "the {} has a natural rate of {:.4e} rad/s (|λ|·h = {:.3} at the plant step h = {} s); \
                 the plant's step scheme needs |λ|·h ≤ {MAX_RATE_TIMES_STEP}, i.e. at most {:.0} rad/s: \
                 check the stiffness, damping, mass and inertia of this mode",
                fastest.mode,
                fastest.rate_per_s,
                fastest.rate_per_s * DEFAULT_PLANT_STEP_S,
                DEFAULT_PLANT_STEP_S,
                MAX_RATE_TIMES_STEP / DEFAULT_PLANT_STEP_S
            ),
        ));
    }
    Ok(())
}

/// The error callback of the range checks: field path and message to a [`FileError`].
type ErrFn<'a> = &'a dyn Fn(&str, String) -> FileError;

/// `v` must be finite and > 0.
fn positive(err: ErrFn, field: &str, v: f64) -> Result<(), FileError> {
    if !v.is_finite() {
        Err(err(field, format!("must be a finite number, got {v}")))
    } else if v <= 0.0 {
        Err(err(field, format!("must be > 0, got {v}")))
    } else {
        Ok(())
    }
}

/// `v` must be finite and ≥ 0.
fn non_negative(err: ErrFn, field: &str, v: f64) -> Result<(), FileError> {
    if !v.is_finite() || v < 0.0 {
        Err(err(field, format!("must be a finite number ≥ 0, got {v}")))
    } else {
        Ok(())
    }
}

/// Range checks on the raw file, each naming its field. The order of the checks is the order
/// in which a file with several faults reports them (the first one wins).
fn check_values(spec: &VehicleSpec, err: ErrFn) -> Result<(), FileError> {
    check_body(spec, err)?;
    check_axles(spec, err)?;
    check_reference_axle(spec, err)?;
    check_controller(&spec.controller, err)?;
    for (name, m) in &spec.motors {
        check_motor(name, m, err)?;
    }
    Ok(())
}

/// Gravity, body, aerodynamics and steering-actuator fields.
fn check_body(spec: &VehicleSpec, err: ErrFn) -> Result<(), FileError> {
    positive(err, "gravity_mps2", spec.gravity_mps2)?;
    let b = &spec.body;
    positive(err, "body.mass_kg", b.mass_kg)?;
    non_negative(err, "body.cg_behind_first_axle_m", b.cg_behind_first_axle_m)?;
    positive(err, "body.cg_height_m", b.cg_height_m)?;
    positive(err, "body.roll_inertia_kg_m2", b.roll_inertia_kg_m2)?;
    positive(err, "body.pitch_inertia_kg_m2", b.pitch_inertia_kg_m2)?;
    positive(err, "body.yaw_inertia_kg_m2", b.yaw_inertia_kg_m2)?;
    non_negative(err, "aero.drag_area_m2", spec.aero.drag_area_m2)?;
    non_negative(err, "aero.air_density_kg_m3", spec.aero.air_density_kg_m3)?;
    non_negative(err, "aero.centre_height_m", spec.aero.centre_height_m)?;
    positive(err, "steering.max_angle_deg", spec.steering.max_angle_deg)?;
    if spec.steering.max_angle_deg >= 90.0 {
        return Err(err(
            "steering.max_angle_deg",
            format!("must be < 90, got {}", spec.steering.max_angle_deg),
        ));
    }
    non_negative(
        err,
        "steering.actuator_time_constant_s",
        spec.steering.actuator_time_constant_s,
    )
}

/// The axle count, then each axle in file order.
fn check_axles(spec: &VehicleSpec, err: ErrFn) -> Result<(), FileError> {
    let n = spec.axles.len();
    if n < 2 {
        return Err(err(
            "axles",
            format!("a vehicle needs at least 2 axles, this file has {n}"),
        ));
    }
    if n > MAX_AXLES {
        return Err(err(
            "axles",
            format!("at most {MAX_AXLES} axles are supported, this file has {n}"),
        ));
    }
    for (i, a) in spec.axles.iter().enumerate() {
        let previous = i.checked_sub(1).map(|p| spec.axles[p].position_m);
        check_axle(i, a, previous, err)?;
    }
    Ok(())
}

/// Axle `i`; `previous` is the position of the axle before it \[m\] (`None` for the first).
fn check_axle(i: usize, a: &AxleSpec, previous: Option<f64>, err: ErrFn) -> Result<(), FileError> {
    let f = |name: &str| format!("axles[{i}].{name}");
    non_negative(err, &f("position_m"), a.position_m)?;
    positive(err, &f("track_m"), a.track_m)?;
    positive(err, &f("unsprung_mass_kg"), a.unsprung_mass_kg)?;
    positive(err, &f("spring_n_per_m"), a.spring_n_per_m)?;
    non_negative(err, &f("damper_ns_per_m"), a.damper_ns_per_m)?;
    non_negative(err, &f("roll_centre_height_m"), a.roll_centre_height_m)?;
    positive(err, &f("wheel_inertia_kg_m2"), a.wheel_inertia_kg_m2)?;
    match (a.bump_stop_clearance_m, a.bump_stop_rate_n_per_m) {
        (Some(c), Some(k)) => {
            non_negative(err, &f("bump_stop_clearance_m"), c)?;
            positive(err, &f("bump_stop_rate_n_per_m"), k)?;
        }
        (None, None) => {}
        (Some(_), None) => {
            return Err(err(
                &f("bump_stop_clearance_m"),
                "a bump stop needs `bump_stop_rate_n_per_m` too".into(),
            ))
        }
        (None, Some(_)) => {
            return Err(err(
                &f("bump_stop_rate_n_per_m"),
                "a bump stop needs `bump_stop_clearance_m` too".into(),
            ))
        }
    }
    check_roll_and_camber(i, a, err)?;
    if i == 0 && a.position_m != 0.0 {
        return Err(err(
            &f("position_m"),
            format!(
                "the first axle is the origin: its position must be 0, got {}",
                a.position_m
            ),
        ));
    }
    if let Some(before) = previous.filter(|&p| a.position_m <= p) {
        return Err(err(
            &f("position_m"),
            format!("axles must be listed front to rear with increasing position: {} m is not behind axle {} at {} m", a.position_m, i, before),
        ));
    }
    Ok(())
}

/// The steering linkage's reference axle (a fixed axle other than the first) and the steered
/// first axle.
fn check_reference_axle(spec: &VehicleSpec, err: ErrFn) -> Result<(), FileError> {
    let n = spec.axles.len();
    let k = spec.steering.reference_axle;
    if k < 1 || k > n {
        return Err(err(
            "steering.reference_axle",
            format!("must name an axle from 1 to {n}, got {k}"),
        ));
    }
    if spec.axles[k - 1].steered {
        return Err(err(
            "steering.reference_axle",
            format!("axle {k} steers; the reference axle of the linkage must be a fixed axle"),
        ));
    }
    if k == 1 {
        return Err(err(
            "steering.reference_axle",
            "the reference axle cannot be the first axle (L_1k would be 0)".into(),
        ));
    }
    if !spec.axles[0].steered {
        return Err(err(
            "axles[0].steered",
            "the first axle carries the steering input δ_1 and must steer".into(),
        ));
    }
    Ok(())
}

/// The `[controller]` table.
fn check_controller(c: &crate::spec::ControllerSpec, err: ErrFn) -> Result<(), FileError> {
    positive(err, "controller.sample_time_s", c.sample_time_s)?;
    if c.sample_time_s > 0.1 {
        return Err(err(
            "controller.sample_time_s",
            format!(
                "must be at most 0.1 s for a stability controller, got {}",
                c.sample_time_s
            ),
        ));
    }
    positive(
        err,
        "controller.lqr_sideslip_max_deg",
        c.lqr_sideslip_max_deg,
    )?;
    positive(
        err,
        "controller.lqr_yaw_rate_max_rad_s",
        c.lqr_yaw_rate_max_rad_s,
    )?;
    if let Some(m) = c.lqr_yaw_moment_max_nm {
        positive(err, "controller.lqr_yaw_moment_max_nm", m)?;
    }
    Ok(())
}

/// Motor `name` of `[motors]`: positive ratings, an efficiency in (0, 1] and a maximum speed
/// not below the base speed P_peak / T_peak.
fn check_motor(name: &str, m: &MotorSpec, err: ErrFn) -> Result<(), FileError> {
    let f = |field: &str| format!("motors.{name}.{field}");
    positive(err, &f("peak_torque_nm"), m.peak_torque_nm)?;
    positive(err, &f("peak_power_kw"), m.peak_power_kw)?;
    positive(err, &f("max_speed_rpm"), m.max_speed_rpm)?;
    positive(err, &f("reducer_ratio"), m.reducer_ratio)?;
    positive(err, &f("reducer_efficiency"), m.reducer_efficiency)?;
    if m.reducer_efficiency > 1.0 {
        return Err(err(
            &f("reducer_efficiency"),
            format!("must be in (0, 1], got {}", m.reducer_efficiency),
        ));
    }
    non_negative(err, &f("time_constant_s"), m.time_constant_s)?;
    non_negative(err, &f("rotor_inertia_kg_m2"), m.rotor_inertia_kg_m2)?;
    let base_rpm =
        m.peak_power_kw * 1000.0 / m.peak_torque_nm * 60.0 / (2.0 * std::f64::consts::PI);
    if base_rpm > m.max_speed_rpm {
        return Err(err(
            &f("max_speed_rpm"),
            format!(
                "is below the base speed {base_rpm:.0} rpm that peak power / peak torque gives"
            ),
        ));
    }
    Ok(())
}

/// Largest |static camber| a vehicle file may give \[deg\].
pub const MAX_STATIC_CAMBER_DEG: f64 = 10.0;
/// Largest |camber gain| a vehicle file may give \[deg/m\] (1° per cm of travel).
pub const MAX_CAMBER_GAIN_DEG_PER_M: f64 = 100.0;

/// The anti-roll bar and camber fields of axle `i`.
fn check_roll_and_camber(
    i: usize,
    a: &AxleSpec,
    err: &dyn Fn(&str, String) -> FileError,
) -> Result<(), FileError> {
    let f = |name: &str| format!("axles[{i}].{name}");
    let k = a.anti_roll_stiffness_nm_per_rad;
    if !(k.is_finite() && k >= 0.0) {
        return Err(err(
            &f("anti_roll_stiffness_nm_per_rad"),
            format!("must be a finite number ≥ 0 N·m/rad (a bar's magnitude), got {k}"),
        ));
    }
    for (name, v, limit, unit) in [
        (
            "static_camber_deg",
            a.static_camber_deg,
            MAX_STATIC_CAMBER_DEG,
            "deg",
        ),
        (
            "camber_gain_deg_per_m",
            a.camber_gain_deg_per_m,
            MAX_CAMBER_GAIN_DEG_PER_M,
            "deg/m",
        ),
    ] {
        if !(v.is_finite() && v.abs() <= limit) {
            return Err(err(
                &f(name),
                format!("must be a finite number within ±{limit} {unit}, got {v}"),
            ));
        }
    }
    Ok(())
}

/// Builds every tire set: `builtin = NAME` (optionally with fields that override the
/// built-in's; for a built-in `.tir` tire only `friction_circle_clamp`), `file = PATH` (a
/// TOML tire table), or inline (a Magic Formula set: `model = "magic_formula"`,
/// `file = "x.tir"`, optionally `friction_circle_clamp = true`).
fn build_tires(
    file: &str,
    source: &str,
    base_dir: &Path,
    spec: &VehicleSpec,
) -> Result<BTreeMap<String, Tire>, FileError> {
    let mut tires = BTreeMap::new();
    for (name, table) in &spec.tires {
        let field = format!("tires.{name}");
        let here = |message: String| FileError::at(file, source, &field, message);
        // The Magic Formula option is checked here, where its own key can be named (serde
        // loses the field path inside the `model`-tagged tire enum).
        let clamp = match table.get("friction_circle_clamp") {
            None => None,
            Some(v) => Some(v.as_bool().ok_or_else(|| {
                FileError::at(
                    file,
                    source,
                    &format!("{field}.friction_circle_clamp"),
                    format!("wrong type: got {}, expected a boolean", v.type_str()),
                )
            })?),
        };
        let tire = if let Some(b) = table.get("builtin") {
            let b = b
                .as_str()
                .ok_or_else(|| here("`builtin` must be a string".into()))?;
            let unknown = || {
                here(format!(
                    "no built-in tire `{b}` (built-ins: {})",
                    multiaxle_tire::builtin_names().join(", ")
                ))
            };
            if table.len() == 1 {
                multiaxle_tire::builtin(b).ok_or_else(unknown)?
            } else if let (Some(Tire::MagicFormula(mf)), Some(on), 2) =
                (multiaxle_tire::builtin(b), clamp, table.len())
            {
                // A built-in .tir tire: its one option, the friction-circle clamp (not part
                // of MF 5.2, off by default), may be set here; its coefficients may not.
                Tire::MagicFormula(Box::new(mf.with_friction_circle_clamp(on)))
            } else {
                // A built-in TOML tire with some of its fields overridden by this table.
                let (tire_file, text) = multiaxle_tire::builtin_source(b).ok_or_else(unknown)?;
                if !tire_file.ends_with(".toml") {
                    return Err(here(format!("built-in tire `{b}` is a {tire_file} file: its fields cannot be overridden here")));
                }
                let mut merged: toml::Table =
                    toml::from_str(text).map_err(|e| here(format!("built-in tire `{b}`: {e}")))?;
                for (k, v) in table.iter().filter(|(k, _)| k.as_str() != "builtin") {
                    merged.insert(k.clone(), v.clone());
                }
                let tire_spec: TireSpec = from_table(file, source, &field, merged)?;
                tire_spec.build(base_dir).map_err(|e| here(e.to_string()))?
            }
        } else if let (Some(path), false) = (table.get("file"), table.contains_key("model")) {
            let path = path
                .as_str()
                .ok_or_else(|| here("`file` must be a string".into()))?;
            let full = base_dir.join(path);
            let tire_source = std::fs::read_to_string(&full)
                .map_err(|e| here(format!("cannot read tire file {}: {e}", full.display())))?;
            let tire_file = full.display().to_string();
            let tire_spec: TireSpec = from_toml_str(&tire_file, &tire_source)?;
            tire_spec
                .build(full.parent().unwrap_or(Path::new(".")))
                .map_err(|e| FileError::at(&tire_file, &tire_source, "", e.to_string()))?
        } else {
            let tire_spec: TireSpec = from_table(file, source, &field, table.clone())?;
            tire_spec.build(base_dir).map_err(|e| here(e.to_string()))?
        };
        tires.insert(name.clone(), tire);
    }
    Ok(tires)
}

/// Static tire loads per wheel for each axle \[N\] (SPEC §2): the rigid sprung body sits on
/// springs in series with the tires; each wheel's unsprung weight goes straight to its tire.
/// With body heave d and pitch θ, a wheel at x_j has its spring-tire chain compressed by
/// d − x_j θ, so the sprung share is F_s,j = k_e,j (d − x_j θ − m_u g / k_t,j) with
/// k_e = k_s k_t / (k_s + k_t); d and θ solve Σ F_s = m_s g and Σ F_s x = m_s g x_s.
/// Exact for equal spring free lengths and a level body; the tire load is F_s + m_u g.
fn static_wheel_loads(
    spec: &VehicleSpec,
    cg_behind_first_axle_m: f64,
    tires: &BTreeMap<String, Tire>,
) -> Vec<f64> {
    let g = spec.gravity_mps2;
    let ms = spec.body.mass_kg;
    let x_of = |a: &AxleSpec| cg_behind_first_axle_m - a.position_m;
    let xs = cg_behind_first_axle_m - spec.body.cg_behind_first_axle_m;
    // Per wheel: k_e and the offset c = k_e m_u g / k_t; both wheels of an axle are equal.
    let rows: Vec<(f64, f64, f64)> = spec
        .axles
        .iter()
        .map(|a| {
            let kt = tires[&a.tire].properties().vertical_stiffness_n_per_m;
            let ke = a.spring_n_per_m * kt / (a.spring_n_per_m + kt);
            (x_of(a), ke, ke * a.unsprung_mass_kg * g / kt)
        })
        .collect();
    // Σ_j 2 [k_e (d − x θ) − c] = m_s g ;  Σ_j 2 x [k_e (d − x θ) − c] = m_s g x_s
    let (mut s0, mut s1, mut s2, mut c0, mut c1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, ke, c) in &rows {
        s0 += 2.0 * ke;
        s1 += 2.0 * ke * x;
        s2 += 2.0 * ke * x * x;
        c0 += 2.0 * c;
        c1 += 2.0 * c * x;
    }
    let r0 = ms * g + c0;
    let r1 = ms * g * xs + c1;
    // [s0, −s1; s1, −s2] [d; θ] = [r0; r1]
    let det = -s0 * s2 + s1 * s1;
    let d = (-r0 * s2 + s1 * r1) / det;
    let theta = (s0 * r1 - s1 * r0) / det;
    rows.iter()
        .zip(&spec.axles)
        .map(|(&(x, ke, c), a)| ke * (d - x * theta) - c + a.unsprung_mass_kg * g)
        .collect()
}
