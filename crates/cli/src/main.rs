//! `multiaxle`: the command-line front end. Each subcommand is a thin layer over a library
//! crate: it parses arguments, calls one function, prints what it wrote.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod bench;
mod commands;
mod error;
mod fmu;
mod paper;
mod sweep;

/// Multi-axle vehicle dynamics and direct-yaw-moment control toolkit.
#[derive(Parser)]
#[command(name = "multiaxle", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper on the default vehicle: every experiment, the report and claims.
    Paper(paper::PaperArgs),
    /// Speed of the standard runs on this machine: real-time factor and ns per tire-step.
    Bench(bench::BenchArgs),
    /// Parameter sweeps in parallel, resumable and shardable (`sweep merge` joins shards).
    Sweep(sweep::SweepArgs),
    /// Steady-state and feed-forward gains against speed (paper Figs. 2 and 5).
    Gains {
        /// Vehicle file, or the name of a built-in vehicle.
        #[arg(long, default_value = multiaxle_vehicle::DEFAULT_VEHICLE)]
        vehicle: String,
        /// Speeds in km/h as START:STOP:STEP.
        #[arg(long, default_value = "5:120:1")]
        speeds: String,
        /// Output folder.
        #[arg(long, default_value = "out/gains")]
        out: PathBuf,
    },
    /// Run a scenario closed-loop (driver, controller, plant) and write its outputs.
    Simulate {
        /// Scenario file (see scenarios/).
        scenario: PathBuf,
        /// Vehicle file, or the name of a built-in vehicle.
        #[arg(long, default_value = multiaxle_vehicle::DEFAULT_VEHICLE)]
        vehicle: String,
        /// edrive (the paper's controller, rule-based allocation), edrive-wls (optimal
        /// allocation), edrive-wls-grip (optimal allocation bounded by the whole grip instead of
        /// the friction ellipse), edrive-wear (wear-aware optimal allocation), mdrive (the
        /// baseline), or
        /// both (the paper's comparison of edrive and mdrive: M-drive follows the E-drive speed).
        #[arg(long, default_value = "edrive", value_parser = ["edrive", "edrive-wls", "edrive-wls-grip", "edrive-wear", "mdrive", "both"])]
        controller: String,
        /// The E-drive's reference model, against which both drives are judged: paper (eq. (16))
        /// or friction-limited (yaw rate bounded by 0.85 μ g / u, as production ESC).
        #[arg(long, default_value = "paper", value_parser = ["paper", "friction-limited"])]
        reference: String,
        /// Wear weight of edrive-wear [–] (default 0.1): larger trades yaw-moment tracking for
        /// less tire friction power.
        #[arg(long)]
        wear_weight: Option<f64>,
        /// Output folder; default `out/<scenario name>`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plant integration step in seconds instead of the vehicle's default (0.005 for the
        /// default vehicle, 0.002 for the car), e.g. to check that a result has converged; it
        /// must divide the 10 ms driver and controller periods.
        #[arg(long)]
        plant_step: Option<f64>,
    },
    /// Animated top-view replay of a run folder written by `simulate`: one self-contained
    /// HTML file to open in a browser.
    Replay {
        /// Run folder: `summary.json` and `timeseries.csv` (or `timeseries_edrive.csv` and
        /// `timeseries_mdrive.csv`).
        run_dir: PathBuf,
        /// Output file; default `RUN_DIR/replay.html`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Vehicle file, or the name of a built-in vehicle; default the vehicle `summary.json`
        /// names.
        #[arg(long)]
        vehicle: Option<String>,
        /// Scenario file, for the reference path, lane edges and cones; default the copy
        /// `simulate` wrote into the run folder (`scenario.toml`), else
        /// `scenarios/<name>.toml` for the scenario `summary.json` names.
        #[arg(long)]
        scenario: Option<PathBuf>,
    },
    /// Tire models: characteristic curves.
    Tire {
        #[command(subcommand)]
        command: TireCommand,
    },
    /// FMI 2.0 co-simulation FMUs of the controller and of the vehicle (docs/fmu.md).
    Fmu(fmu::FmuArgs),
    /// Vehicle files: check one, or print a built-in one.
    Vehicle {
        #[command(subcommand)]
        command: VehicleCommand,
    },
}

#[derive(Subcommand)]
enum TireCommand {
    /// Force curves of a tire: pure longitudinal, pure lateral and combined slip.
    Curves(commands::TireCurvesArgs),
}

#[derive(Subcommand)]
enum VehicleCommand {
    /// Check a vehicle file and print the facts derived from it.
    Check {
        /// Vehicle file, or the name of a built-in vehicle.
        file: String,
    },
    /// Print a built-in vehicle as TOML, to copy and edit; lists them without a name.
    Show {
        /// Built-in vehicle name.
        name: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), error::CliError> = match cli.command {
        Command::Paper(args) => paper::run(&args).map_err(Into::into),
        Command::Bench(args) => bench::run(&args).map_err(Into::into),
        Command::Sweep(args) => sweep::run(&args),
        Command::Fmu(args) => fmu::run(&args),
        Command::Gains {
            vehicle,
            speeds,
            out,
        } => commands::gains(&vehicle, &speeds, &out).map(|_| ()),
        Command::Simulate {
            scenario,
            vehicle,
            controller,
            reference,
            wear_weight,
            out,
            plant_step,
        } => commands::simulate(
            &scenario,
            &vehicle,
            &commands::ControllerChoice {
                name: &controller,
                reference: &reference,
                wear_weight,
            },
            out.as_deref(),
            plant_step,
        ),
        Command::Replay {
            run_dir,
            out,
            vehicle,
            scenario,
        } => commands::replay(
            &run_dir,
            out.as_deref(),
            vehicle.as_deref(),
            scenario.as_deref(),
        ),
        Command::Tire {
            command: TireCommand::Curves(args),
        } => commands::tire_curves(&args),
        Command::Vehicle {
            command: VehicleCommand::Check { file },
        } => commands::vehicle_check(&file),
        Command::Vehicle {
            command: VehicleCommand::Show { name },
        } => commands::vehicle_show(name.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", error::report(&*e));
            ExitCode::from(2)
        }
    }
}
