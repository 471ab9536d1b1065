//! `multiaxle bench`: the speed of the standard runs on this machine.

mod cases;

use cases::{measure, standard_cases};

/// Arguments of `multiaxle bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Print a JSON list instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Times each run is repeated; the fastest counts.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
}

/// Runs `multiaxle bench`.
pub fn run(args: &BenchArgs) -> Result<(), String> {
    // The standard runs use the default vehicle: check it as a run would before timing.
    let name = multiaxle_vehicle::DEFAULT_VEHICLE;
    let vehicle = multiaxle_vehicle::Vehicle::builtin(name).map_err(|e| e.to_string())?;
    multiaxle_sim::assemble::check_buildable(name, &vehicle).map_err(|e| e.to_string())?;
    let mut results = Vec::new();
    for case in standard_cases() {
        if !args.json {
            eprintln!("timing {} ({}×)…", case.name, args.repeat.max(1));
        }
        results.push(measure(&case, args.repeat)?);
    }
    if args.json {
        let text = serde_json::to_string_pretty(&results).map_err(|e| e.to_string())?;
        println!("{text}");
        return Ok(());
    }
    println!(
        "{:<32} {:>8} {:>9} {:>11} {:>14}",
        "run", "sim [s]", "wall [s]", "real-time ×", "ns/tire-step"
    );
    for m in &results {
        println!(
            "{:<32} {:>8.2} {:>9.3} {:>11.1} {:>14.1}",
            m.name, m.sim_seconds, m.wall_seconds, m.real_time_factor, m.ns_per_tire_step
        );
    }
    println!(
        "(one core; fastest of {} repeats; tire-steps = plant steps × {} tires, one plant step = {} ms)",
        args.repeat.max(1),
        results.first().map_or(0, |m| m.tires),
        results.first().map_or(0.0, |m| m.step_seconds * 1e3)
    );
    Ok(())
}
