//! `multiaxle fmu export`: an FMU file from the shared library, the vehicle (and scenario)
//! and the modelDescription generated for them.
//!
//! Layout of the archive (FMI 2.0 §2.3):
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/multiaxle_controller.so     (or multiaxle_vehicle.so)
//! resources/multiaxle-fmu.toml                 which FMU this is
//! resources/vehicle.toml                       the vehicle file (+ the files it references)
//! resources/scenario.toml                      vehicle FMU: the scenario (+ its tables)
//! ```

use std::path::{Path, PathBuf};

use multiaxle_plant::PlantParams;
use multiaxle_sim::assemble::controller_params;
use multiaxle_sim::run::{ControllerKind, RunOptions};
use multiaxle_sim::Simulation;
use multiaxle_vehicle::Vehicle;

use crate::archive::zip;
use crate::resources::{write_resources, Resources};
use crate::variables::FmuKind;

/// What to export.
#[derive(Clone, Copy, Debug)]
pub struct ExportRequest<'a> {
    /// Which FMU.
    pub kind: FmuKind,
    /// Vehicle file, or the name of a built-in vehicle.
    pub vehicle: &'a str,
    /// Scenario file of the vehicle FMU (`None`: the 40 km/h step steer); must be `None`
    /// for the controller FMU.
    pub scenario: Option<&'a Path>,
    /// The shared library built from this crate (`libmultiaxle_fmu.so`).
    pub library: &'a Path,
    /// The `.fmu` file to write.
    pub out: &'a Path,
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Exported {
    /// The FMU file.
    pub path: PathBuf,
    /// Its GUID.
    pub guid: String,
    /// Number of variables.
    pub variables: usize,
    /// Size of the file \[bytes\].
    pub bytes: usize,
    /// The archive's entries.
    pub entries: Vec<String>,
}

/// The FMI platform folder and shared-library extension of the platform this is built for.
pub fn platform() -> Option<(&'static str, &'static str)> {
    let bits64 = cfg!(target_pointer_width = "64");
    if cfg!(target_os = "linux") && bits64 {
        Some(("linux64", "so"))
    } else if cfg!(target_os = "macos") && bits64 {
        Some(("darwin64", "dylib"))
    } else if cfg!(target_os = "windows") && bits64 {
        Some(("win64", "dll"))
    } else {
        None
    }
}

/// The file name of the shared library cargo builds from this crate on this platform.
pub fn library_file_name() -> &'static str {
    if cfg!(target_os = "windows") {
        "multiaxle_fmu.dll"
    } else if cfg!(target_os = "macos") {
        "libmultiaxle_fmu.dylib"
    } else {
        "libmultiaxle_fmu.so"
    }
}

/// Writes the FMU `req` asks for.
pub fn export(req: &ExportRequest) -> Result<Exported, String> {
    let out = req.out;
    if out.extension().is_none_or(|e| e != "fmu") {
        return Err(format!(
            "--out {}: an FMU file name ends in .fmu",
            out.display()
        ));
    }
    let platform =
        platform().ok_or("FMUs can be exported on 64-bit Linux, macOS and Windows only")?;
    let library = read_library(req.library)?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent)
        .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    let file_name = out
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Staged beside the output, so that the final rename stays on one file system.
    let staging = parent.join(format!(".{file_name}.staging-{}", std::process::id()));
    let result = stage_and_zip(req, &staging, platform, &library);
    let _ = std::fs::remove_dir_all(&staging);
    result
}

/// Writes the resources into `staging`, reads them back as the instance will, and zips the
/// FMU.
fn stage_and_zip(
    req: &ExportRequest,
    staging: &Path,
    (platform, ext): (&str, &str),
    library: &[u8],
) -> Result<Exported, String> {
    let dir = staging.join("resources");
    let (vehicle, scenario) = write_resources(req.kind, req.vehicle, req.scenario, &dir)?;
    if let Some(sc) = &scenario {
        // Built once here, so that a vehicle or scenario the closed loop refuses fails at
        // export rather than in the importer.
        Simulation::new(sc, &vehicle, ControllerKind::Edrive, &RunOptions::default())
            .map_err(|e| format!("{} on {}: {e}", sc.name, vehicle.name()))?;
    }
    let res = Resources::load(&dir)?;
    check_same_vehicle(&vehicle, &res.vehicle)?;
    let mut entries = vec![
        (
            "modelDescription.xml".to_string(),
            res.model_description.clone().into_bytes(),
        ),
        (
            format!("binaries/{platform}/{}.{ext}", req.kind.model_identifier()),
            library.to_vec(),
        ),
    ];
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    // Sorted, so that the same inputs give the same archive byte for byte.
    names.sort();
    for name in names {
        let data =
            std::fs::read(dir.join(&name)).map_err(|e| format!("cannot read {name}: {e}"))?;
        entries.push((format!("resources/{name}"), data));
    }
    let bytes = zip(&entries).map_err(|e| e.to_string())?;
    let tmp = staging.join("out.fmu");
    std::fs::write(&tmp, &bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, req.out)
        .map_err(|e| format!("cannot write {}: {e}", req.out.display()))?;
    Ok(Exported {
        path: req.out.to_path_buf(),
        guid: res.guid().to_string(),
        variables: res.variables.len(),
        bytes: bytes.len(),
        entries: entries.into_iter().map(|(n, _)| n).collect(),
    })
}

/// The vehicle read back from the resources must be the one asked for: the same
/// controller parameters and the same plant (every tire coefficient included).
fn check_same_vehicle(original: &Vehicle, bundled: &Vehicle) -> Result<(), String> {
    let same_controller = controller_params(original).ok() == controller_params(bundled).ok();
    let plant = |v: &Vehicle| format!("{:?}", PlantParams::from_vehicle(v));
    if same_controller && plant(original) == plant(bundled) {
        Ok(())
    } else {
        Err(format!(
            "internal error: vehicle `{}` read back from the FMU's resources differs from the \
             original (a file it references was not bundled as written)",
            original.name()
        ))
    }
}

/// The shared library's bytes, checked to be a library that exports the FMI functions.
fn read_library(path: &Path) -> Result<Vec<u8>, String> {
    let bytes = std::fs::read(path).map_err(|e| {
        format!(
            "cannot read the FMU library {}: {e}; build it with `cargo build --release -p multiaxle-fmu` \
             (or pass its path with --lib)",
            path.display()
        )
    })?;
    let exports_fmi = bytes.windows(10).any(|w| w == b"fmi2DoStep");
    if !exports_fmi {
        return Err(format!(
            "{} is not the multiaxle FMU library: it has no fmi2DoStep symbol",
            path.display()
        ));
    }
    Ok(bytes)
}
