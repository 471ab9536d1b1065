//! `multiaxle paper`: reproduce the paper on the default vehicle — every experiment E1–E6,
//! `report.html`, `claims.json` and the data behind every figure.

use std::path::PathBuf;
use std::time::Instant;

use multiaxle_paper::{build, PaperOptions};

/// Arguments of `multiaxle paper`.
#[derive(clap::Args)]
pub struct PaperArgs {
    /// Output folder.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
}

/// Runs every experiment and writes the report.
pub fn run(args: &PaperArgs) -> Result<(), String> {
    let start = Instant::now();
    // One line per experiment as it starts; stderr so that stdout stays the list of results.
    let progress = |what: &str| eprintln!("paper: {what}");
    let options = PaperOptions::new(&args.out);
    // The vehicle is checked as `vehicle check` checks it before any experiment runs, so
    // that a bad vehicle fails naming its file and field, not halfway through the report.
    let vehicle = multiaxle_vehicle::Vehicle::from_name_or_path(&options.vehicle)
        .map_err(|e| e.to_string())?;
    multiaxle_sim::assemble::check_buildable(&options.vehicle, &vehicle)
        .map_err(|e| e.to_string())?;
    let out = build(&options, &progress).map_err(|e| e.to_string())?;
    for c in &out.claims {
        println!(
            "{}: {} — {}",
            c.id,
            if c.reproduced {
                "reproduced"
            } else {
                "NOT reproduced"
            },
            c.figure
        );
    }
    println!(
        "wrote {} files; open {} ({:.1} s)",
        out.written.len(),
        args.out.join("report.html").display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
