//! `multiaxle fmu export`: FMI 2.0 co-simulation FMUs of the controller and of the vehicle
//! (see docs/fmu.md). The FMU's shared library is the `multiaxle-fmu` crate's cdylib, which
//! cargo builds with this executable: it is looked for in the `deps/` folder beside the
//! executable (where a plain `cargo build` of the CLI leaves it), then next to the executable
//! (where a copied installation has it), unless `--lib` or `MULTIAXLE_FMU_LIB` names it.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use multiaxle_fmu::export::library_file_name;
use multiaxle_fmu::{ExportRequest, FmuKind};

/// Environment variable naming the FMU shared library (instead of the search next to the
/// executable).
pub const LIB_ENV: &str = "MULTIAXLE_FMU_LIB";

/// `multiaxle fmu …`.
#[derive(Args)]
pub struct FmuArgs {
    #[command(subcommand)]
    command: FmuCommand,
}

#[derive(Subcommand)]
enum FmuCommand {
    /// Write an FMI 2.0 co-simulation FMU of the controller or of the vehicle (for this
    /// platform), with the vehicle (and scenario) in its resources/.
    Export {
        /// controller: measurements in, wheel torques out; vehicle: steering and wheel torques
        /// in, the time-series channels of `simulate` out.
        #[arg(long, value_parser = ["controller", "vehicle"])]
        what: String,
        /// Vehicle file, or the name of a built-in vehicle.
        #[arg(long, default_value = multiaxle_vehicle::DEFAULT_VEHICLE)]
        vehicle: String,
        /// Vehicle FMU only: the scenario whose driver, road and speed program it carries;
        /// default the 40 km/h step steer (scenarios/step-steer-40kmh-mu08.toml).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// The FMU file to write (NAME.fmu).
        #[arg(long)]
        out: PathBuf,
        /// The FMU shared library to pack (default: found next to this executable).
        #[arg(long)]
        lib: Option<PathBuf>,
    },
}

/// Runs `multiaxle fmu …`.
pub fn run(args: &FmuArgs) -> Result<(), crate::error::CliError> {
    match &args.command {
        FmuCommand::Export {
            what,
            vehicle,
            scenario,
            out,
            lib,
        } => {
            let kind = FmuKind::from_name(what).ok_or_else(|| format!("--what {what}"))?;
            let library = match lib {
                Some(p) => p.clone(),
                None => find_library()?,
            };
            let e = multiaxle_fmu::export(&ExportRequest {
                kind,
                vehicle,
                scenario: scenario.as_deref(),
                library: &library,
                out,
            })?;
            println!(
                "wrote {} ({} FMU, {} variables, {} bytes, GUID {})",
                e.path.display(),
                kind.name(),
                e.variables,
                e.bytes,
                e.guid
            );
            Ok(())
        }
    }
}

/// The FMU library: `MULTIAXLE_FMU_LIB`, else in `deps/` beside this executable or next to it.
fn find_library() -> Result<PathBuf, crate::error::CliError> {
    if let Some(p) = std::env::var_os(LIB_ENV) {
        return Ok(PathBuf::from(p));
    }
    let exe = std::env::current_exe()
        .map_err(|e| crate::error::context("cannot locate this executable", e))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let name = library_file_name();
    // deps/ first: cargo rebuilds the library there, and refreshes the copy beside the
    // executable only when the library is built as a package of its own.
    let candidates = [dir.join("deps").join(name), dir.join(name)];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            format!(
                "the FMU library {name} is not next to {} (looked in {} and {}); build it with \
             `cargo build --release -p multiaxle -p multiaxle-fmu` (the same profile as this \
             executable), or name it with --lib FILE or {LIB_ENV}",
                exe.display(),
                candidates[0].display(),
                candidates[1].display()
            )
        })
        .map_err(Into::into)
}
