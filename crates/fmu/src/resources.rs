//! The FMU's `resources/` folder: the vehicle file, for the vehicle FMU the scenario file,
//! every file they reference (tire files, `.tir` files, steering and speed tables), and a
//! manifest naming the FMU's kind. [`Resources::load`] reads the folder back into the checked
//! vehicle and scenario and the variable table: the instance does that at
//! `fmi2Instantiate`, and the export does it on the folder it is about to zip, so the
//! modelDescription it writes is the one the instance recomputes.

use std::path::{Path, PathBuf};

use multiaxle_control::{Controller, ControllerParams};
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::controller_params;
use multiaxle_vehicle::Vehicle;

use crate::description::{guid_of, model_description, Header};
use crate::variables::{controller_variables, uniform_mu, vehicle_variables, FmuKind, Variable};

/// Name of the manifest inside `resources/`.
pub const MANIFEST: &str = "multiaxle-fmu.toml";
/// Name of the vehicle file inside `resources/`.
pub const VEHICLE_FILE: &str = "vehicle.toml";
/// Name of the scenario file inside `resources/` (vehicle FMU only).
pub const SCENARIO_FILE: &str = "scenario.toml";
/// Stop time of the controller FMU's DefaultExperiment \[s\] (it has no scenario).
pub const CONTROLLER_STOP_TIME_S: f64 = 10.0;

/// The scenario a vehicle FMU carries when none is given: the paper's 40 km/h step steer.
pub const DEFAULT_SCENARIO: (&str, &str) = (
    "step-steer-40kmh-mu08.toml",
    include_str!("../../../scenarios/step-steer-40kmh-mu08.toml"),
);

/// The files of a resources folder: (name relative to `resources/`, contents).
type Files = Vec<(String, Vec<u8>)>;

/// Everything an FMU instance is built from, read from its resources folder.
#[derive(Clone, Debug)]
pub struct Resources {
    /// Which FMU.
    pub kind: FmuKind,
    /// The vehicle, checked.
    pub vehicle: Vehicle,
    /// The controller's parameters assembled from the vehicle file.
    pub params: ControllerParams,
    /// The scenario (vehicle FMU only).
    pub scenario: Option<Scenario>,
    /// The variables; a value reference is an index.
    pub variables: Vec<Variable>,
    /// The modelDescription.xml these resources give.
    pub model_description: String,
}

impl Resources {
    /// Reads and checks the resources folder `dir`.
    pub fn load(dir: &Path) -> Result<Self, String> {
        let manifest = read_text(&dir.join(MANIFEST))?;
        let kind = manifest_kind(&manifest)?;
        let vehicle = Vehicle::from_file(&dir.join(VEHICLE_FILE)).map_err(|e| e.to_string())?;
        let params = controller_params(&vehicle).map_err(|e| format!("{}: {e}", vehicle.name()))?;
        // The controller design (LQR at every scheduled speed) is checked here, so that a
        // vehicle the controller cannot be built for fails at instantiation, not later.
        Controller::new(&params).map_err(|e| format!("{}: controller: {e:?}", vehicle.name()))?;
        let scenario = match kind {
            FmuKind::Controller => None,
            FmuKind::Vehicle => {
                Some(Scenario::from_file(&dir.join(SCENARIO_FILE)).map_err(|e| e.to_string())?)
            }
        };
        let (header, variables) = describe(kind, &vehicle, &params, scenario.as_ref());
        let model_description = model_description(&header, &variables);
        Ok(Self {
            kind,
            vehicle,
            params,
            scenario,
            variables,
            model_description,
        })
    }

    /// The GUID of the modelDescription.
    pub fn guid(&self) -> &str {
        guid_of(&self.model_description).unwrap_or("")
    }
}

/// The modelDescription header and the variables of an FMU of `kind`.
fn describe(
    kind: FmuKind,
    vehicle: &Vehicle,
    params: &ControllerParams,
    scenario: Option<&Scenario>,
) -> (Header, Vec<Variable>) {
    let n = params.wheel_count;
    match (kind, scenario) {
        (FmuKind::Vehicle, Some(sc)) => (
            Header {
                kind,
                model_name: format!("multiaxle vehicle {} ({})", vehicle.name(), sc.name),
                description: format!(
                    "38-DOF multi-axle vehicle `{}` ({n} wheels) with the driver of scenario `{}`: \
                     road-wheel angle and wheel torques in, the time-series channels of \
                     `multiaxle simulate` out",
                    vehicle.name(),
                    sc.name
                ),
                stop_time_s: sc.duration_s,
                step_size_s: params.sample_time_s,
                feedthrough: false,
            },
            vehicle_variables(n, uniform_mu(&sc.road), sc.initial_speed_mps),
        ),
        _ => (
            Header {
                kind: FmuKind::Controller,
                model_name: format!("multiaxle controller {}", vehicle.name()),
                description: format!(
                    "Direct-yaw-moment controller (E-drive, paper's hierarchical DYC) of vehicle \
                     `{}`: measurements in, {n} wheel torques out",
                    vehicle.name()
                ),
                stop_time_s: CONTROLLER_STOP_TIME_S,
                step_size_s: params.sample_time_s,
                feedthrough: true,
            },
            controller_variables(params),
        ),
    }
}

fn manifest_kind(text: &str) -> Result<FmuKind, String> {
    let table: toml::Table =
        toml::from_str(text).map_err(|e| format!("resources/{MANIFEST}: {e}"))?;
    let name = table.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    FmuKind::from_name(name).ok_or_else(|| {
        format!("resources/{MANIFEST}: `kind` must be \"controller\" or \"vehicle\", got `{name}`")
    })
}

/// The manifest text for an FMU of `kind`.
pub fn manifest(kind: FmuKind) -> String {
    format!(
        "# Written by `multiaxle fmu export`: which FMU these resources belong to.\nkind = \"{}\"\n",
        kind.name()
    )
}

fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The vehicle named `name_or_path` (a built-in name or a file, as `--vehicle` takes it),
/// checked, and its resource files: the file as [`VEHICLE_FILE`] and every file it references.
fn bundle_vehicle(name_or_path: &str, files: &mut Files) -> Result<Vehicle, String> {
    let vehicle = Vehicle::from_name_or_path(name_or_path).map_err(|e| e.to_string())?;
    let path = Path::new(name_or_path);
    if path.exists() || name_or_path.ends_with(".toml") {
        let text = read_text(path)?;
        bundle_toml(&text, parent(path), VEHICLE_FILE, files)?;
    } else {
        let b = multiaxle_vehicle::BUILTINS
            .iter()
            .find(|b| b.name == name_or_path)
            .ok_or_else(|| format!("no built-in vehicle `{name_or_path}`"))?;
        bundle_toml(b.source, Path::new("."), VEHICLE_FILE, files)?;
    }
    Ok(vehicle)
}

/// The scenario file `path` (the default step steer if `None`), checked, and its resource
/// files: the file as [`SCENARIO_FILE`] and every table file it references.
fn bundle_scenario(path: Option<&Path>, files: &mut Files) -> Result<Scenario, String> {
    match path {
        Some(p) => {
            let scenario = Scenario::from_file(p).map_err(|e| e.to_string())?;
            bundle_toml(&read_text(p)?, parent(p), SCENARIO_FILE, files)?;
            Ok(scenario)
        }
        None => {
            let (name, text) = DEFAULT_SCENARIO;
            let scenario =
                Scenario::from_source(name, text, Path::new(".")).map_err(|e| e.to_string())?;
            bundle_toml(text, Path::new("."), SCENARIO_FILE, files)?;
            Ok(scenario)
        }
    }
}

/// Writes the resources folder of an FMU of `kind` into `dir` (created): the manifest, the
/// vehicle `vehicle` (a built-in name or a file) and, for the vehicle FMU, the scenario
/// `scenario` (default [`DEFAULT_SCENARIO`]), with every file they reference. Returns the
/// vehicle and scenario as checked from their original files.
pub fn write_resources(
    kind: FmuKind,
    vehicle: &str,
    scenario: Option<&Path>,
    dir: &Path,
) -> Result<(Vehicle, Option<Scenario>), String> {
    let mut files: Files = vec![(MANIFEST.to_string(), manifest(kind).into_bytes())];
    let v = bundle_vehicle(vehicle, &mut files)?;
    let sc =
        match (kind, scenario) {
            (FmuKind::Controller, Some(_)) => return Err(
                "--scenario: the controller FMU has no scenario (only the vehicle FMU carries one)"
                    .into(),
            ),
            (FmuKind::Controller, None) => None,
            (FmuKind::Vehicle, s) => Some(bundle_scenario(s, &mut files)?),
        };
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    for (name, data) in &files {
        let p = dir.join(name);
        std::fs::write(&p, data).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    Ok((v, sc))
}

fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Adds the TOML file `text` (whose relative paths resolve against `base`) as `name`, and
/// every file a `file = "…"` key in it names, recursively for referenced TOML files. The
/// references are rewritten to the copies' names, all in one folder; a file without
/// references is copied as written (comments kept).
fn bundle_toml(text: &str, base: &Path, name: &str, files: &mut Files) -> Result<(), String> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| format!("{name}: {e}"))?;
    // The entry is reserved before its references are added, so that each copy's running
    // number (the entry count) is unique.
    let slot = files.len();
    files.push((name.to_string(), Vec::new()));
    let mut rewrote = false;
    bundle_refs(&mut table, base, files, &mut rewrote)?;
    let data = if rewrote {
        toml::to_string(&table).map_err(|e| format!("{name}: {e}"))?
    } else {
        text.to_string()
    };
    files[slot].1 = data.into_bytes();
    Ok(())
}

fn bundle_refs(
    table: &mut toml::Table,
    base: &Path,
    files: &mut Files,
    rewrote: &mut bool,
) -> Result<(), String> {
    for (key, value) in table.iter_mut() {
        match value {
            toml::Value::String(s) if key == "file" => {
                let source: PathBuf = base.join(&*s);
                let copy = copy_name(&source, files.len());
                if source.extension().is_some_and(|e| e == "toml") {
                    let text = read_text(&source)?;
                    bundle_toml(&text, parent(&source), &copy, files)?;
                } else {
                    let data = std::fs::read(&source)
                        .map_err(|e| format!("cannot read {}: {e}", source.display()))?;
                    files.push((copy.clone(), data));
                }
                *s = copy;
                *rewrote = true;
            }
            toml::Value::Table(t) => bundle_refs(t, base, files, rewrote)?,
            toml::Value::Array(items) => {
                for item in items.iter_mut() {
                    if let toml::Value::Table(t) = item {
                        bundle_refs(t, base, files, rewrote)?;
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// A file name for the copy of `source`, unique by the running number `k`, with only
/// characters that are safe in a ZIP entry and on every file system.
fn copy_name(source: &Path, k: usize) -> String {
    let base = source
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let safe: String = base
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("ref{k}-{safe}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copy_names_are_safe_and_unique() {
        assert_eq!(copy_name(Path::new("../a b/t.tir"), 3), "ref3-t.tir");
        assert_eq!(copy_name(Path::new("x/ü.csv"), 0), "ref0-_.csv");
    }

    #[test]
    fn a_bad_manifest_names_the_field() {
        let e = manifest_kind("kind = \"plant\"\n").unwrap_err();
        assert!(e.contains("`kind`") && e.contains("plant"), "{e}");
        assert_eq!(
            manifest_kind(&manifest(FmuKind::Vehicle)),
            Ok(FmuKind::Vehicle)
        );
    }
}
