//! `multiaxle sweep`: parameter sweeps, and `multiaxle sweep merge` for shard outputs.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};
use multiaxle_sweep::{Chunking, Plan, Shard, SweepOptions};

/// Arguments of `multiaxle sweep`: either a plan to run, or `merge DIR...`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: join shard outputs.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep plan (TOML; see docs/sweeps.md).
    #[arg(required = true)]
    pub plan: Option<PathBuf>,
    /// Worker threads; default one per core.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only the K-th of N disjoint slices (runs whose id mod N is K−1; K is 1-based,
    /// as a Slurm array index 1..N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Output folder; default `out/sweep/<plan name>` (…-shard-K-of-N for a shard).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Stop after this many new runs (e.g. to fit a job's time limit); rerun to go on.
    #[arg(long)]
    pub max_runs: Option<usize>,
    /// Rows per chunk file at most (one file per chunk, not per run).
    #[arg(long, default_value_t = Chunking::default().rows)]
    pub chunk_rows: usize,
    /// Seconds at most between a chunk's first row and its write: bounds the work lost if
    /// the process is killed.
    #[arg(long, default_value_t = Chunking::default().seconds)]
    pub chunk_seconds: f64,
    /// Only check the plan, print how many runs it has and, if the output folder exists, how
    /// many of them are done (from its index); run nothing.
    #[arg(long)]
    pub check: bool,
}

/// Subcommands of `multiaxle sweep`.
#[derive(clap::Subcommand)]
pub enum SweepCommand {
    /// Join the output folders of the shards of one plan into the table an unsharded run
    /// writes.
    Merge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder of the merged table.
        #[arg(long, default_value = "out/sweep/merged")]
        out: PathBuf,
        /// Only check, from the folders' indexes, that every run is there; write nothing.
        #[arg(long)]
        check: bool,
    },
}

/// Runs `multiaxle sweep`.
pub fn run(args: &SweepArgs) -> Result<(), crate::error::CliError> {
    if let Some(SweepCommand::Merge { dirs, out, check }) = &args.command {
        return merge(dirs, out, *check);
    }
    let Some(plan_path) = &args.plan else {
        return Err("give a plan file, or `merge DIR...`".into());
    };
    let plan = Plan::from_file(plan_path)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::ALL,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&plan, shard));
    if args.check {
        return check(plan_path, &plan, shard, &out);
    }
    let runs = plan.run_count();
    let options = SweepOptions {
        out: out.clone(),
        jobs: args.jobs,
        shard,
        max_runs: args.max_runs,
        chunking: Chunking {
            rows: args.chunk_rows,
            seconds: args.chunk_seconds,
        },
    };
    // Drawn on stderr and only on a terminal (indicatif hides it otherwise), so logs of
    // cluster jobs stay clean.
    let bar = ProgressBar::new(shard.ids(runs).count() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let report = multiaxle_sweep::run_sweep(&plan, &options, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let report = report?;
    if report.chunks_dropped > 0 {
        eprintln!(
            "note: {} index lines of {} were dropped (chunk file missing or damaged, or torn by a \
             kill); their runs were run again",
            report.chunks_dropped,
            out.display()
        );
    }
    println!(
        "{}: {} of {} runs{}: {} done before, {} run now, {} not completed",
        plan.name,
        report.already_done + report.ran,
        report.slice_runs,
        slice_note(shard),
        report.already_done,
        report.ran,
        report.not_completed
    );
    match &report.table {
        Some(t) => println!("wrote {}", t.display()),
        None => println!(
            "{} runs left; run the same command again to go on (finished chunks: {})",
            report.slice_runs - report.already_done - report.ran,
            out.join(multiaxle_sweep::store::INDEX).display()
        ),
    }
    Ok(())
}

fn default_out(plan: &Plan, shard: Shard) -> PathBuf {
    let base = PathBuf::from("out/sweep");
    if shard == Shard::ALL {
        base.join(&plan.name)
    } else {
        base.join(format!(
            "{}-shard-{}-of-{}",
            plan.name, shard.index, shard.count
        ))
    }
}

fn slice_note(shard: Shard) -> String {
    if shard == Shard::ALL {
        String::new()
    } else {
        format!(
            " (shard {}/{}: run ids ≡ {} mod {})",
            shard.index,
            shard.count,
            shard.index - 1,
            shard.count
        )
    }
}

/// `sweep PLAN --check`: the plan's size and, from the index, what the folder holds.
fn check(
    plan_path: &std::path::Path,
    plan: &Plan,
    shard: Shard,
    out: &std::path::Path,
) -> Result<(), crate::error::CliError> {
    let runs = plan.run_count();
    let slice = shard.ids(runs).count();
    println!(
        "{}: {runs} runs; shard {}/{} has {slice}",
        plan_path.display(),
        shard.index,
        shard.count
    );
    match multiaxle_sweep::status(plan, out, shard)? {
        None => println!("{}: nothing run yet", out.display()),
        Some(s) => {
            println!(
                "{}: {} of {slice} runs done, in {} chunks; {} to go",
                out.display(),
                s.done,
                s.chunks,
                slice - s.done
            );
            if s.damaged > 0 || s.torn {
                println!(
                    "{}: {} chunks missing or damaged{}; the next run redoes their runs",
                    out.display(),
                    s.damaged,
                    if s.torn {
                        ", and a torn last index line"
                    } else {
                        ""
                    }
                );
            }
        }
    }
    Ok(())
}

/// `sweep merge DIR... [--check]`.
fn merge(
    dirs: &[PathBuf],
    out: &std::path::Path,
    check: bool,
) -> Result<(), crate::error::CliError> {
    if check {
        let c = multiaxle_sweep::merge_check(dirs)?;
        println!(
            "all {} runs of `{}` are in the {} folders ({} sources)",
            c.manifest.runs,
            c.manifest.plan,
            dirs.len(),
            c.sources.len()
        );
        return Ok(());
    }
    let (path, rows) = multiaxle_sweep::merge(dirs, out)?;
    println!("wrote {} ({rows} runs)", path.display());
    Ok(())
}
