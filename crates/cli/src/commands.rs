//! The subcommands' bodies. Each returns its error for the user with the error's causes
//! ([`CliError`](crate::error::CliError)); `main` prints the chain and exits non-zero.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use multiaxle_report::gains::{gains_table, parse_speed_range, write_gains};
use multiaxle_vehicle::{Vehicle, BUILTINS, DEFAULT_PLANT_STEP_S, MAX_RATE_TIMES_STEP};

/// `multiaxle gains`.
pub fn gains(
    vehicle: &str,
    speeds: &str,
    out: &Path,
) -> Result<Vec<PathBuf>, crate::error::CliError> {
    let v = Vehicle::from_name_or_path(vehicle)?;
    // What a run would refuse is refused here too, naming the file and field, before the
    // gains are computed.
    multiaxle_sim::assemble::check_buildable(vehicle, &v)?;
    let speeds = parse_speed_range(speeds)?;
    let params =
        multiaxle_sim::assemble::controller_params(&v).map_err(|e| format!("{}: {e}", v.name()))?;
    let controller = multiaxle_control::Controller::new(&params)
        .map_err(|e| format!("{}: controller: {e}", v.name()))?;
    let rows = gains_table(&v.linear(), Some(&controller), &speeds);
    let written = write_gains(out, &rows, Some(&controller), v.name())?;
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(written)
}

/// The controller options of `simulate`.
pub struct ControllerChoice<'a> {
    /// `both` or a name of `multiaxle_sim::assemble::CONTROLLER_NAMES`.
    pub name: &'a str,
    /// A name of `multiaxle_sim::assemble::REFERENCE_NAMES`.
    pub reference: &'a str,
    /// Wear weight of `edrive-wear` \[–\].
    pub wear_weight: Option<f64>,
}

/// `multiaxle simulate`.
pub fn simulate(
    scenario: &Path,
    vehicle: &str,
    choice: &ControllerChoice,
    out: Option<&Path>,
    plant_step_s: Option<f64>,
) -> Result<(), crate::error::CliError> {
    let Simulated {
        written, failures, ..
    } = simulate_files(scenario, vehicle, choice, out, plant_step_s, true)?;
    for p in &written {
        println!("wrote {}", p.display());
    }
    // A spin or leaving the course is a result of the experiment (reported, exit 0); a
    // numerical failure is an error (exit 2). Either way the files above are complete.
    for (_, f) in &failures {
        eprintln!("run ended early: {f}");
    }
    let numerical = failures
        .iter()
        .filter(|(k, _)| *k == multiaxle_sim::run::FailureKind::NonFinite)
        .count();
    if numerical == 0 {
        Ok(())
    } else {
        Err(format!("{numerical} run(s) stopped on a non-finite state; the summary says when and which state").into())
    }
}

/// What [`simulate_files`] did: the files, the early stops and the summary.
pub struct Simulated {
    /// The files of the output folder, in the order `simulate` lists them.
    pub written: Vec<PathBuf>,
    /// The runs that ended early, with the line `simulate` prints for each.
    pub failures: Vec<Failure>,
    /// The contents of `summary.json`.
    pub summary: serde_json::Value,
}

/// The work of `multiaxle simulate` without its messages: the run(s) and the output folder,
/// committed (complete and on the disk) when this returns. `progress` shows the progress bar
/// on a terminal.
pub fn simulate_files(
    scenario: &Path,
    vehicle: &str,
    choice: &ControllerChoice,
    out: Option<&Path>,
    plant_step_s: Option<f64>,
    progress: bool,
) -> Result<Simulated, crate::error::CliError> {
    use multiaxle_sim::assemble::{controller_params, DriveVariant};
    use multiaxle_sim::run::RunOptions;
    let controller = choice.name;
    let single = if controller == "both" {
        "edrive"
    } else {
        controller
    };
    let variant = DriveVariant::parse(single, choice.reference, choice.wear_weight)
        .map_err(|e| format!("--controller/--reference/--wear-weight: {e}"))?;
    if let Some(h) = plant_step_s {
        if !(h.is_finite() && h > 0.0) {
            return Err(
                format!("--plant-step: must be a positive number of seconds, got {h}").into(),
            );
        }
    }
    let options = RunOptions {
        plant_step_s,
        ..RunOptions::default()
    };
    let sc = multiaxle_scenario::Scenario::from_file(scenario)?;
    let v = Vehicle::from_name_or_path(vehicle)?;
    multiaxle_sim::assemble::check_buildable(vehicle, &v)?;
    let params = variant.apply(&controller_params(&v)?);
    let target = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    // The run's files are written into a fresh staging folder beside the target and moved
    // into place whole at the end (see `StagedDir`): a killed run never leaves a mix of new
    // and old files, and the next run into the same folder clears its leftovers (or puts
    // the previous output back, if the kill came between the commit's two renames).
    let staged = multiaxle_output::StagedDir::new(&target, "summary.json")?;
    let bar = if progress {
        progress_bar(&format!("{} on {}", sc.name, v.name()))
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut tick = |f: f64| bar.set_position((f * 1000.0) as u64);
    let job = SimJob {
        sc: &sc,
        v: &v,
        params: &params,
        options: &options,
        staged: &staged,
    };
    let mut written = Vec::new();
    let mut failures = Vec::new();
    let json = match controller {
        "both" => simulate_both(&job, &mut tick, &bar, &mut written, &mut failures)?,
        _ => simulate_one(
            &job,
            variant.kind,
            &mut tick,
            &bar,
            &mut written,
            &mut failures,
        )?,
    };
    // The scenario file as run, so that a replay draws this run's course even if a file of
    // the same name elsewhere differs.
    let source = std::fs::read(scenario)
        .map_err(|e| crate::error::context(format!("{}: cannot read", scenario.display()), e))?;
    written.push(staged.write("scenario.toml", &source)?);
    let text = serde_json::to_string_pretty(&json)?;
    written.push(staged.write("summary.json", text.as_bytes())?);
    // Returns once the folder and its files are on the disk (see `StagedDir::commit`).
    staged.commit()?;
    Ok(Simulated {
        written,
        failures,
        summary: json,
    })
}

/// What the runs of one `simulate` call share: scenario, vehicle, controller parameters, run
/// options and the staged output folder the files go to.
struct SimJob<'a> {
    sc: &'a multiaxle_scenario::Scenario,
    v: &'a Vehicle,
    params: &'a multiaxle_control::ControllerParams,
    options: &'a multiaxle_sim::run::RunOptions,
    staged: &'a multiaxle_output::StagedDir,
}

/// Writes `files` (name, text) into the staged folder; returns their final paths.
fn write_staged(
    staged: &multiaxle_output::StagedDir,
    files: impl IntoIterator<Item = (String, String)>,
) -> Result<Vec<PathBuf>, multiaxle_output::OutputError> {
    files
        .into_iter()
        .map(|(name, text)| staged.write(name, text.as_bytes()))
        .collect()
}

/// Work started beside the calling thread by [`beside`]: on a thread of the scope, or
/// already done.
enum Beside<'scope, T> {
    Thread(std::thread::ScopedJoinHandle<'scope, T>),
    Done(T),
}

/// Starts `work` on a thread of scope `s`, or does it here if no thread can be started (the
/// files are the same either way, only later).
fn beside<'scope, T: Send + 'scope>(
    s: &'scope std::thread::Scope<'scope, '_>,
    work: impl FnOnce() -> T + Send + 'scope,
) -> Beside<'scope, T> {
    // Shared with the thread, so that the work is still here if the thread cannot start.
    let slot = std::sync::Arc::new(std::sync::Mutex::new(Some(work)));
    let theirs = std::sync::Arc::clone(&slot);
    let take = |slot: &std::sync::Mutex<Option<_>>| {
        slot.lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
            .expect("the work is taken once")
    };
    let started = std::thread::Builder::new().spawn_scoped(s, move || take(&theirs)());
    match started {
        Ok(handle) => Beside::Thread(handle),
        Err(_) => Beside::Done(take(&slot)()),
    }
}

impl<T> Beside<'_, T> {
    /// The work's value, a panic of its thread passed on.
    fn join(self) -> T {
        match self {
            Beside::Thread(handle) => handle
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Beside::Done(value) => value,
        }
    }
}

/// A run's early stop: its kind and the line `simulate` prints for it.
pub type Failure = (multiaxle_sim::run::FailureKind, String);

/// `simulate --controller both`: the E-drive run and the M-drive run at its speed, their
/// files, plots and comparison line; returns the summary JSON.
fn simulate_both(
    job: &SimJob,
    tick: &mut dyn FnMut(f64),
    bar: &indicatif::ProgressBar,
    written: &mut Vec<PathBuf>,
    failures: &mut Vec<Failure>,
) -> Result<serde_json::Value, crate::error::CliError> {
    use multiaxle_sim::run::run_both_with_params;
    let (e, m, c) = run_both_with_params(job.sc, job.v, job.params, job.options, tick)?;
    bar.finish_and_clear();
    use multiaxle_report::run_outputs::{run_files, run_plots};
    // The two tables and the plots are formatted on three threads (the CSV text is most of
    // the work); each file's sync starts as it is written. The order of the list is fixed.
    let (e_files, m_files, plots) = std::thread::scope(|s| {
        let e_files = beside(s, || write_staged(job.staged, run_files(&e, "edrive")));
        let m_files = beside(s, || write_staged(job.staged, run_files(&m, "mdrive")));
        let runs = [("E-drive", &e), ("M-drive", &m)];
        let plots =
            run_plots(job.staged.target(), &runs, job.sc).and_then(|p| write_staged(job.staged, p));
        (e_files.join(), m_files.join(), plots)
    });
    written.extend(e_files?);
    written.extend(m_files?);
    written.extend(plots?);
    for r in [&e, &m] {
        if let multiaxle_sim::run::Outcome::Failed {
            kind,
            time_s,
            reason,
        } = &r.summary.outcome
        {
            let who = r.summary.controller.name();
            failures.push((
                *kind,
                format!("{who}: stopped at t = {time_s:.3} s: {reason}"),
            ));
        }
    }
    println!(
        "E-drive vs M-drive at the same speed: max yaw-rate error {:.4} vs {:.4} rad/s, max |β| {:.4} vs {:.4} rad, max lateral error {} → E-drive {}",
        e.summary.max_yaw_rate_error_radps,
        m.summary.max_yaw_rate_error_radps,
        e.summary.max_abs_sideslip_rad,
        m.summary.max_abs_sideslip_rad,
        match (e.summary.max_lateral_error_m, m.summary.max_lateral_error_m) {
            (Some(a), Some(b)) => format!("{a:.3} vs {b:.3} m"),
            _ => "n/a (no path to follow)".into(),
        },
        if c.edrive_better { "better on every count" } else { "NOT better on every count (see summary.json)" }
    );
    Ok(serde_json::json!({ "edrive": e.summary, "mdrive": m.summary, "comparison": c }))
}

/// `simulate` with one controller: the run, its files and plots; returns the summary JSON.
fn simulate_one(
    job: &SimJob,
    kind: multiaxle_sim::run::ControllerKind,
    tick: &mut dyn FnMut(f64),
    bar: &indicatif::ProgressBar,
    written: &mut Vec<PathBuf>,
    failures: &mut Vec<Failure>,
) -> Result<serde_json::Value, crate::error::CliError> {
    use multiaxle_report::run_outputs::{run_file_names, run_plots, wear_csv};
    use multiaxle_sim::run::{run_recorded, RunResult};
    let [series_name, wear_name] = run_file_names("");
    let recorder = CsvWhileRunning::new(job.staged.create(series_name)?);
    let r = run_recorded(job.sc, job.v, job.params, kind, job.options, recorder, tick)?;
    bar.finish_and_clear();
    let RunResult {
        summary,
        timeseries,
        wear,
        metric_samples,
    } = r;
    // The last rows go to the CSV thread, which writes them while this one draws the plots.
    let (timeseries, csv) = timeseries.finish();
    let r = RunResult {
        summary,
        timeseries,
        wear,
        metric_samples,
    };
    // A second thread waits for the CSV's last rows and starts its last sync, then writes
    // the wear table, while this one draws the plots; each file's sync starts as it is
    // written. The order of the list is fixed.
    let tables = || {
        let series = csv.join().and_then(|file| job.staged.finish(file));
        let wear = job.staged.write(&wear_name, wear_csv(&r.wear).as_bytes());
        (series, wear)
    };
    let ((series, wear), plots) = std::thread::scope(|s| {
        let tables = beside(s, tables);
        let plots = run_plots(job.staged.target(), &[(kind.name(), &r)], job.sc)
            .and_then(|p| write_staged(job.staged, p));
        (tables.join(), plots)
    });
    written.push(series?);
    written.push(wear?);
    written.extend(plots?);
    if let multiaxle_sim::run::Outcome::Failed {
        kind: failure,
        time_s,
        reason,
    } = &r.summary.outcome
    {
        failures.push((*failure, format!("stopped at t = {time_s:.3} s: {reason}")));
    }
    Ok(serde_json::to_value(&r.summary)?)
}

/// Rows a [`CsvWhileRunning`] hands its formatting thread at a time: few enough hand-overs
/// (a 14 s run at 10 ms is 22) that waking the thread costs nothing against the run.
const CSV_CHUNK_ROWS: usize = 64;

/// Bytes of CSV text the formatting thread of a [`CsvWhileRunning`] gathers before it
/// writes them to the file: few writes, and a buffer that stays in the cache.
const CSV_WRITE_BYTES: usize = 256 << 10;

/// The time series of a run, formatted as CSV and written to `timeseries.csv` on a thread of
/// its own while the run goes on (the file's syncs start as it grows, see
/// [`multiaxle_output::StagedFile`]): the text is
/// [`multiaxle_report::run_outputs::timeseries_csv`] of the whole series, byte for byte (the
/// same formatter over the same rows in the same order). In memory it keeps, for the plots,
/// only the columns they read ([`multiaxle_report::run_outputs::plotted`]): a quarter of the
/// car's columns, a sixth of the 8-axle vehicle's, whose 1.9 MB of rows of a lane change cost
/// the run about 10 % in fresh memory.
struct CsvWhileRunning {
    /// The plotted columns of the series.
    series: multiaxle_sim::run::TimeSeries,
    /// Where the plotted columns are in a whole row.
    plotted: Vec<usize>,
    /// Columns of a whole row.
    width: usize,
    /// The whole rows not yet handed over, one after another.
    chunk: Vec<f64>,
    rows: Option<std::sync::mpsc::Sender<Vec<f64>>>,
    /// Buffers the thread has formatted, to be filled again: two of them go back and forth,
    /// instead of fresh memory (and its page faults) at every hand-over.
    spare: Option<std::sync::mpsc::Receiver<Vec<f64>>>,
    /// The file until the thread takes it.
    file: Option<multiaxle_output::StagedFile>,
    writer: Option<std::thread::JoinHandle<CsvWritten>>,
    /// Why the thread could not be started, if it could not.
    not_started: Option<std::io::Error>,
    /// Where the file will be, for an error message.
    path: PathBuf,
}

/// What the formatting thread of a [`CsvWhileRunning`] hands back: the file, or the first
/// error writing it.
type CsvWritten = Result<multiaxle_output::StagedFile, multiaxle_output::OutputError>;

impl CsvWhileRunning {
    fn new(file: multiaxle_output::StagedFile) -> Self {
        Self {
            series: Default::default(),
            plotted: Vec::new(),
            width: 0,
            chunk: Vec::new(),
            rows: None,
            spare: None,
            path: file.final_path().to_path_buf(),
            file: Some(file),
            writer: None,
            not_started: None,
        }
    }

    /// The series, and the file's tail: the last rows are handed over, and the thread writes
    /// them while the caller goes on ([`CsvTail::join`] waits for it).
    fn finish(mut self) -> (multiaxle_sim::run::TimeSeries, CsvTail) {
        if let Some(tx) = self.rows.take() {
            let _ = tx.send(std::mem::take(&mut self.chunk));
        }
        let tail = CsvTail {
            writer: self.writer.take(),
            not_started: self.not_started.take(),
            path: std::mem::take(&mut self.path),
        };
        (std::mem::take(&mut self.series), tail)
    }
}

/// The formatting thread of a finished [`CsvWhileRunning`], writing its last rows.
struct CsvTail {
    writer: Option<std::thread::JoinHandle<CsvWritten>>,
    /// Why the thread could not be started, if it could not.
    not_started: Option<std::io::Error>,
    /// Where the file will be, for an error message.
    path: PathBuf,
}

impl CsvTail {
    /// The file with the whole text written (not yet finished), once the thread is done.
    fn join(mut self) -> CsvWritten {
        let error = |message: String| multiaxle_output::OutputError::Content {
            path: self.path.clone(),
            message,
        };
        match (self.writer.take(), self.not_started.take()) {
            (Some(writer), _) => writer
                .join()
                .unwrap_or_else(|_| Err(error("the time-series writer panicked".into()))),
            (None, Some(e)) => Err(error(format!("cannot start the time-series writer: {e}"))),
            // `begin` was never called: no run, no rows.
            (None, None) => Err(error("no run was recorded".into())),
        }
    }
}

/// A tail dropped before its `join` (an error on the way) stops its thread before the
/// staging folder goes, so that nothing still writes into it.
impl Drop for CsvTail {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            let _ = writer.join();
        }
    }
}

/// The formatting thread of a [`CsvWhileRunning`]: rows in, text out to the file.
fn write_csv_rows(
    mut file: multiaxle_output::StagedFile,
    columns: &[String],
    rows: std::sync::mpsc::Receiver<Vec<f64>>,
    spare: std::sync::mpsc::Sender<Vec<f64>>,
) -> CsvWritten {
    let mut csv = multiaxle_report::run_outputs::TimeSeriesCsv::new(columns, 0);
    for mut chunk in rows {
        for row in chunk.chunks_exact(columns.len().max(1)) {
            csv.push_row(row);
        }
        chunk.clear();
        // The recorder may have finished already: then the buffer is simply dropped.
        let _ = spare.send(chunk);
        if csv.text().len() >= CSV_WRITE_BYTES {
            file.write_all(csv.text().as_bytes())?;
            csv.clear();
        }
    }
    // The last piece without an early sync: `StagedDir::finish` starts the file's last one.
    file.append(csv.text().as_bytes())?;
    Ok(file)
}

/// A recorder dropped before its `finish` (a run that unwinds) stops its thread before the
/// staging folder goes, so that nothing still writes into it.
impl Drop for CsvWhileRunning {
    fn drop(&mut self) {
        self.rows = None;
        if let Some(writer) = self.writer.take() {
            let _ = writer.join();
        }
    }
}

impl multiaxle_sim::record::Recorder for CsvWhileRunning {
    fn begin(&mut self, wheels: usize, instants: usize) {
        use multiaxle_report::run_outputs::plotted;
        let columns = multiaxle_sim::signals::columns(wheels);
        self.width = columns.len();
        self.plotted = (0..columns.len())
            .filter(|&i| plotted(&columns[i]))
            .collect();
        self.series.columns = self.plotted.iter().map(|&i| columns[i].clone()).collect();
        self.series.rows.reserve(instants);
        self.chunk = Vec::with_capacity(CSV_CHUNK_ROWS * self.width);
        let Some(file) = self.file.take() else {
            return;
        };
        let (tx, rx) = std::sync::mpsc::channel::<Vec<f64>>();
        let (spare_tx, spare_rx) = std::sync::mpsc::channel::<Vec<f64>>();
        let worker = std::thread::Builder::new()
            .name("timeseries-csv".into())
            .spawn(move || write_csv_rows(file, &columns, rx, spare_tx));
        match worker {
            Ok(worker) => {
                self.rows = Some(tx);
                self.spare = Some(spare_rx);
                self.writer = Some(worker);
            }
            // The file goes with the closure: the commit refuses the folder anyway.
            Err(e) => self.not_started = Some(e),
        }
    }

    fn record(&mut self, signals: &multiaxle_sim::signals::Signals) {
        let start = self.chunk.len();
        signals.write_row(&mut self.chunk);
        let row = &self.chunk[start..];
        self.series
            .rows
            .push(self.plotted.iter().map(|&i| row[i]).collect());
        let Some(tx) = &self.rows else {
            // No thread to write the CSV (its join says why): the plots' columns only.
            self.chunk.clear();
            return;
        };
        if self.chunk.len() >= CSV_CHUNK_ROWS * self.width.max(1) {
            let capacity = self.chunk.capacity();
            let next = self
                .spare
                .as_ref()
                .and_then(|spare| spare.try_recv().ok())
                .unwrap_or_else(|| Vec::with_capacity(capacity));
            let chunk = std::mem::replace(&mut self.chunk, next);
            if tx.send(chunk).is_err() {
                // The thread has stopped (a write failed, or it panicked): the join at the
                // end says why.
                self.rows = None;
            }
        }
    }
}

/// A progress bar on a terminal; hidden when output is not a terminal.
fn progress_bar(message: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message.to_string());
    bar
}

/// Most vertical loads `tire curves --fz` takes: each load is a set of curves in every plot.
pub const MAX_CURVE_LOADS: usize = 16;
/// Most inclination angles `tire curves --camber-deg` takes: each multiplies the curve sets.
pub const MAX_CURVE_CAMBERS: usize = 8;
/// Most points `tire curves` evaluates over all loads and cambers (each is a CSV row and a
/// plotted point; 250,000 rows are about 25 MB of CSV).
pub const MAX_CURVE_POINTS: usize = 250_000;
/// Largest |κ| `tire curves --kappa` sweeps \[–\] (κ = −1 is a locked wheel; a spinning
/// wheel can exceed +1).
pub const MAX_CURVE_KAPPA: f64 = 10.0;
/// Largest |α| `tire curves --alpha-deg` sweeps \[deg\] (the models clamp α to ±90°).
pub const MAX_CURVE_ALPHA_DEG: f64 = 90.0;
/// Largest |γ| `tire curves --camber-deg` takes \[deg\].
pub const MAX_CURVE_CAMBER_DEG: f64 = 30.0;

/// Arguments of `multiaxle tire curves`.
#[derive(clap::Args)]
pub struct TireCurvesArgs {
    /// A built-in tire name, a TOML tire file or a .tir (Magic Formula) file.
    #[arg(long, default_value = "heavy-ua")]
    pub tire: String,
    /// Vertical loads in N, comma separated (at most 16).
    #[arg(long, default_value = "20000,40000,60000", value_delimiter = ',')]
    pub fz: Vec<f64>,
    /// Road friction coefficient μ, in (0, 1.5]. Without it the tire is shown as written:
    /// at its own nominal friction μ₀, where every model reproduces its parameters unchanged.
    /// A road μ scales each model's friction by μ/μ₀, as a simulation does with the road's
    /// μ: UA and Fiala scale UMAX and UMIN (μ₀ = the peak of their pure-lateral curve at the
    /// rated load); the Magic Formula scales LMUX and LMUY (μ₀ = PDY1·LMUY of the .tir, so
    /// its forces scale by μ/(PDY1·LMUY)); the linear tire has no friction limit and ignores
    /// μ. See docs/tires.md.
    #[arg(long)]
    pub mu: Option<f64>,
    /// Slip ratios κ of the pure longitudinal sweep as START:STOP:STEP (within ±10); the
    /// combined grid spans the same range.
    #[arg(long, default_value = "-1:1:0.01", allow_hyphen_values = true)]
    pub kappa: String,
    /// Slip angles α of the pure lateral sweep in degrees as START:STOP:STEP (within ±90);
    /// the combined grid spans the same range.
    #[arg(long, default_value = "-20:20:0.25", allow_hyphen_values = true)]
    pub alpha_deg: String,
    /// κ spacing of the combined-slip grid.
    #[arg(long, default_value_t = 0.02)]
    pub combined_kappa_step: f64,
    /// α spacing of the combined-slip grid in degrees.
    #[arg(long, default_value_t = 2.5)]
    pub combined_alpha_step_deg: f64,
    /// Inclination (camber) angles γ in degrees, comma separated (at most 8, within ±30), ISO
    /// sign: γ > 0 when the wheel top leans toward −y (to the right); every sweep is made at
    /// each.
    #[arg(
        long,
        default_value = "0",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub camber_deg: Vec<f64>,
    /// Output folder (written whole: a staging folder renamed into place).
    #[arg(long, default_value = "out/tire")]
    pub out: PathBuf,
}

/// A `START:STOP:STEP` range of option `option`, checked to lie within ±`limit`; `scale`
/// converts it to the unit the sweep uses (degrees to radians).
fn curve_range(
    option: &str,
    text: &str,
    limit: f64,
    scale: f64,
) -> Result<multiaxle_tire::SweepRange, String> {
    let bad = |why: String| format!("{option}: range `{text}`: {why}");
    let parts: Vec<&str> = text.split(':').collect();
    let [a, b, c] = parts.as_slice() else {
        return Err(bad("expected START:STOP:STEP, e.g. -1:1:0.01".into()));
    };
    let num = |s: &str, what: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{what} `{s}` is not a number")))
    };
    let r = multiaxle_tire::SweepRange {
        start: num(a, "START")?,
        stop: num(b, "STOP")?,
        step: num(c, "STEP")?,
    };
    r.check(-limit, limit).map_err(bad)?;
    Ok(multiaxle_tire::SweepRange {
        start: r.start * scale,
        stop: r.stop * scale,
        step: r.step * scale,
    })
}

/// The sweep grid of `tire curves`, every option checked before any work.
fn curve_grid(args: &TireCurvesArgs) -> Result<multiaxle_tire::CurveGrid, String> {
    let fz = &args.fz;
    if fz.len() > MAX_CURVE_LOADS {
        return Err(format!(
            "--fz: at most {MAX_CURVE_LOADS} loads, got {}",
            fz.len()
        ));
    }
    if fz.is_empty() || fz.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(format!(
            "--fz: every load must be a number > 0 N, got {fz:?}"
        ));
    }
    if let Some(mu) = args.mu {
        if !(mu.is_finite() && mu > 0.0 && mu <= 1.5) {
            return Err(format!("--mu: must be in (0, 1.5], got {mu}"));
        }
    }
    let cambers = &args.camber_deg;
    if cambers.is_empty() || cambers.len() > MAX_CURVE_CAMBERS {
        return Err(format!(
            "--camber-deg: 1 to at most {MAX_CURVE_CAMBERS} angles, got {}",
            cambers.len()
        ));
    }
    if let Some(g) = cambers
        .iter()
        .find(|g| !(g.is_finite() && g.abs() <= MAX_CURVE_CAMBER_DEG))
    {
        return Err(format!(
            "--camber-deg: every angle must lie within ±{MAX_CURVE_CAMBER_DEG}°, got {g}"
        ));
    }
    let step = |option: &str, v: f64| -> Result<(), String> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("{option}: must be a number > 0, got {v}"))
        }
    };
    step("--combined-kappa-step", args.combined_kappa_step)?;
    step("--combined-alpha-step-deg", args.combined_alpha_step_deg)?;
    let grid = multiaxle_tire::CurveGrid {
        kappa: curve_range("--kappa", &args.kappa, MAX_CURVE_KAPPA, 1.0)?,
        alpha_rad: curve_range(
            "--alpha-deg",
            &args.alpha_deg,
            MAX_CURVE_ALPHA_DEG,
            1f64.to_radians(),
        )?,
        combined_kappa_step: args.combined_kappa_step,
        combined_alpha_step_rad: args.combined_alpha_step_deg.to_radians(),
        gamma_rad: cambers.iter().map(|g| g.to_radians()).collect(),
        mu: args.mu,
    };
    let n = grid.point_count(fz.len());
    if n > MAX_CURVE_POINTS {
        return Err(format!(
            "--fz/--camber-deg/--kappa/--alpha-deg/--combined-*-step: {n} points asked for, at most {MAX_CURVE_POINTS}: use fewer loads or cambers, narrower ranges or larger steps"
        ));
    }
    Ok(grid)
}

/// `multiaxle tire curves`.
pub fn tire_curves(args: &TireCurvesArgs) -> Result<(), crate::error::CliError> {
    let grid = curve_grid(args)?;
    let (name, model) = load_tire(&args.tire)?;
    let friction = match (grid.mu, multiaxle_tire::mu_nominal(&model)) {
        (Some(m), _) => format!("road μ = {m}"),
        (None, Some(m0)) => format!("as written, μ₀ = {m0:.3}"),
        (None, None) => "as written, no friction limit".to_string(),
    };
    match (grid.mu, multiaxle_tire::mu_nominal(&model)) {
        (Some(m), Some(m0)) => println!(
            "{name}: road μ = {m}: friction scaled by μ/μ₀ = {:.4} (μ₀ = {m0:.4})",
            m / m0
        ),
        (None, Some(m0)) => println!(
            "{name}: as written (μ₀ = {m0:.4}); pass --mu to see it on a road of another friction"
        ),
        (_, None) => println!("{name}: linear tire, no friction limit (μ has no effect)"),
    }
    let points = multiaxle_tire::sweep_grid(&model, &args.fz, &grid);
    // Written whole into a staging folder and renamed into place, as `simulate` does.
    let staged = multiaxle_output::StagedDir::new(&args.out, "tire_curves.csv")?;
    let files =
        multiaxle_report::tire_curves::curves_files(staged.target(), &points, &name, &friction)?;
    let written = write_staged(&staged, files)?;
    staged.commit()?;
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// A tire by built-in name, TOML tire file or `.tir` file.
fn load_tire(tire: &str) -> Result<(String, multiaxle_tire::Tire), crate::error::CliError> {
    let path = Path::new(tire);
    if !path.exists() && !tire.ends_with(".toml") && !tire.ends_with(".tir") {
        let t = multiaxle_tire::builtin(tire).ok_or_else(|| {
            format!(
                "no built-in tire `{tire}` and no such file (built-ins: {})",
                multiaxle_tire::builtin_names().join(", ")
            )
        })?;
        return Ok((tire.to_string(), t));
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| tire.to_string());
    let base = path.parent().unwrap_or(Path::new("."));
    let spec = if tire.ends_with(".tir") {
        multiaxle_tire::TireSpec::MagicFormula {
            file: path.file_name().map(PathBuf::from).unwrap_or_default(),
            friction_circle_clamp: false,
        }
    } else {
        let text = std::fs::read_to_string(path)
            .map_err(|e| crate::error::context(format!("{tire}: cannot read the file"), e))?;
        multiaxle_vehicle::load::from_toml_str(tire, &text)?
    };
    let model = spec.build(base).map_err(|e| format!("{tire}: {e}"))?;
    Ok((name, model))
}

/// |K| below which `vehicle check` calls a vehicle neutral \[s²/m²\]: then K·u² < 0.05 % at
/// 250 km/h, the highest speed a scenario may ask for, so the yaw-rate gain
/// u / (L_eq (1 + K u²)) (SPEC §3) is within 0.05 % of the neutral one at every speed, and
/// the characteristic or critical speed 1/√|K| exceeds 11,000 km/h.
pub const NEUTRAL_STABILITY_FACTOR_S2_PER_M2: f64 = 1e-7;

/// Share of [`MAX_RATE_TIMES_STEP`] above which `vehicle check` warns that the fastest mode
/// is near the limit \[–\]: a little stiffer or lighter and the file would be refused.
pub const MODE_RATE_WARNING_SHARE: f64 = 0.7;

/// `multiaxle vehicle check`.
pub fn vehicle_check(file: &str) -> Result<(), crate::error::CliError> {
    let v = Vehicle::from_name_or_path(file)?;
    multiaxle_sim::assemble::check_buildable(file, &v)?;
    print!("{}", describe(&v));
    if let Some(w) = mode_warning(&v) {
        eprintln!("warning: {file}: {w}");
    }
    Ok(())
}

/// A warning when the vehicle's fastest mode has |λ|·h above [`MODE_RATE_WARNING_SHARE`] of
/// [`MAX_RATE_TIMES_STEP`] at the acceptance step [`DEFAULT_PLANT_STEP_S`] (2 ms), naming the
/// mode and its field.
pub fn mode_warning(v: &Vehicle) -> Option<String> {
    let mode = v.fastest_mode();
    let lh = mode.rate_per_s * DEFAULT_PLANT_STEP_S;
    (lh > MODE_RATE_WARNING_SHARE * MAX_RATE_TIMES_STEP).then(|| {
        format!(
            "field `{}`: the {} has |λ|·h = {lh:.3} at the acceptance step {DEFAULT_PLANT_STEP_S} s, {:.0} % of the limit {MAX_RATE_TIMES_STEP}; a little stiffer or lighter and the file is refused (a run's accuracy also suffers near the limit)",
            mode.field,
            mode.mode,
            100.0 * lh / MAX_RATE_TIMES_STEP
        )
    })
}

/// `multiaxle vehicle show`.
pub fn vehicle_show(name: Option<&str>) -> Result<(), crate::error::CliError> {
    match name {
        None => {
            println!("built-in vehicles (the first is the default):");
            for b in BUILTINS {
                let description = Vehicle::builtin(b.name)
                    .map(|v| v.spec.description.clone())
                    .unwrap_or_default();
                println!("  {:<12} {description}", b.name);
            }
            Ok(())
        }
        Some(name) => {
            let b = BUILTINS.iter().find(|b| b.name == name).ok_or_else(|| {
                format!(
                    "no built-in vehicle `{name}` (built-ins: {})",
                    multiaxle_vehicle::builtin_names()
                )
            })?;
            print!("{}", b.source);
            Ok(())
        }
    }
}

/// The derived facts of a vehicle, as `vehicle check` prints them.
pub fn describe(v: &Vehicle) -> String {
    let lin = v.linear();
    let g = v.spec.gravity_mps2;
    let mut s = String::new();
    let _ = writeln!(s, "{}: OK — {}", v.name(), v.spec.description);
    let _ = writeln!(s, "axles N                      {}", v.axles.len());
    let _ = writeln!(
        s,
        "total mass m                 {:.1} kg (sprung {:.1} kg)",
        v.total_mass_kg, v.spec.body.mass_kg
    );
    let _ = writeln!(
        s,
        "whole-vehicle CG             {:.4} m behind axle 1, {:.4} m high",
        v.cg_behind_first_axle_m, v.cg_height_m
    );
    let _ = writeln!(
        s,
        "yaw inertia I_z (whole)      {:.0} kg·m²",
        v.yaw_inertia_kg_m2
    );
    let _ = writeln!(s, "reference axle k             {}", v.reference_axle + 1);
    let _ = writeln!(
        s,
        "wheelbase to reference L_1k  {:.4} m",
        v.wheelbase_to_reference_m()
    );
    let _ = writeln!(
        s,
        "equivalent wheelbase L_eq    {:.4} m",
        lin.equivalent_wheelbase_m()
    );
    let k = lin.stability_factor_s2_per_m2();
    if k.abs() < NEUTRAL_STABILITY_FACTOR_S2_PER_M2 {
        // A characteristic or critical speed of thousands of km/h is rounding, not a
        // property of the vehicle.
        let _ = writeln!(
            s,
            "stability factor K           {k:.4e} s²/m² (neutral: |K| < {NEUTRAL_STABILITY_FACTOR_S2_PER_M2:e}, K·u² < 0.05 % at 250 km/h)"
        );
    } else {
        let kind = if k < 0.0 { "oversteer" } else { "understeer" };
        let _ = writeln!(s, "stability factor K           {k:.4e} s²/m² ({kind})");
        match (lin.critical_speed_mps(), lin.characteristic_speed_mps()) {
            (Some(u), _) => {
                let _ = writeln!(
                    s,
                    "critical speed               {:.2} m/s = {:.1} km/h",
                    u,
                    u * 3.6
                );
            }
            (_, Some(u)) => {
                let _ = writeln!(
                    s,
                    "characteristic speed         {:.2} m/s = {:.1} km/h",
                    u,
                    u * 3.6
                );
            }
            _ => {}
        }
    }
    // The vehicle runs at its own default step (5 ms where its modes and steering lag allow
    // it), while acceptance is judged at the fixed 2 ms step: both are shown.
    let mode = v.fastest_mode();
    let h = multiaxle_plant::default_step_s(v);
    let _ = writeln!(
        s,
        "fastest mode                 {}: {:.1} rad/s, |λ|·h = {:.3} at its default step h = {h} s; {:.3} at the acceptance step {DEFAULT_PLANT_STEP_S} s (limit {MAX_RATE_TIMES_STEP})",
        mode.mode,
        mode.rate_per_s,
        mode.rate_per_s * h,
        mode.rate_per_s * DEFAULT_PLANT_STEP_S,
    );
    let _ = writeln!(s, "\naxle  x from CG [m]  L_ik [m]  ratio ρ  static load/wheel [N]  (share of m·g)  C_axle [N/rad]");
    let weight = v.total_mass_kg * g;
    let xk = v.axles[v.reference_axle].x_m;
    for (i, a) in v.axles.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>4}  {:>14.4}  {:>8.4}  {:>7.4}  {:>21.1}  {:>13.4}  {:>14.0}",
            i + 1,
            a.x_m,
            a.x_m - xk,
            a.steer_ratio,
            a.static_wheel_load_n,
            2.0 * a.static_wheel_load_n / weight,
            a.cornering_stiffness_n_per_rad
        );
    }
    let roll: f64 = (0..v.axles.len())
        .map(|i| v.axle_roll_stiffness_nm_per_rad(i))
        .sum();
    let bars: f64 = v
        .axles
        .iter()
        .map(|a| a.spec.anti_roll_stiffness_nm_per_rad)
        .sum();
    let _ = writeln!(
        s,
        "roll stiffness Σ K_φ         {roll:.0} N·m/rad (springs and bars in series with the tires; bars {bars:.0} N·m/rad)"
    );
    // Road μ rescales every tire by μ/μ₀: say what μ₀ is, so that a `.tir` used on a road of
    // another friction is not rescaled silently (docs/tires.md).
    for (name, tire) in &v.tires {
        let label = format!("tire set `{name}`");
        let _ = match multiaxle_tire::mu_nominal(tire) {
            Some(mu0) => writeln!(
                s,
                "{label:<28} {}, μ₀ = {mu0:.4}: a road of friction μ scales its friction by μ/μ₀",
                tire.model_name()
            ),
            None => writeln!(
                s,
                "{label:<28} {}, no friction limit (road μ has no effect)",
                tire.model_name()
            ),
        };
    }
    let total: f64 = v.axles.iter().map(|a| 2.0 * a.static_wheel_load_n).sum();
    let _ = writeln!(
        s,
        "sum of static loads          {total:.1} N (m·g = {weight:.1} N)"
    );
    s
}

/// One run of a run folder: label, time-series file and its part of `summary.json`.
struct RunEntry {
    label: &'static str,
    csv: PathBuf,
    summary: serde_json::Value,
}

/// The runs of a run folder written by `simulate`, from its `summary.json`: one run, or the
/// E-drive and M-drive runs of `--controller both`.
fn run_entries(dir: &Path) -> Result<(serde_json::Value, Vec<RunEntry>), crate::error::CliError> {
    if !dir.is_dir() {
        return Err(format!(
            "{}: not a folder (expected a run folder written by `multiaxle simulate`)",
            dir.display()
        )
        .into());
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        let what = "expected a run folder written by `multiaxle simulate`";
        crate::error::context(format!("{}: cannot read ({what})", path.display()), e)
    })?;
    let json: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| crate::error::context(format!("{}: not valid JSON", path.display()), e))?;
    let runs = if json.get("edrive").is_some() && json.get("mdrive").is_some() {
        vec![
            RunEntry {
                label: "E-drive",
                csv: dir.join("timeseries_edrive.csv"),
                summary: json["edrive"].clone(),
            },
            RunEntry {
                label: "M-drive",
                csv: dir.join("timeseries_mdrive.csv"),
                summary: json["mdrive"].clone(),
            },
        ]
    } else {
        let label = match json["controller"].as_str() {
            Some("mdrive") => "M-drive",
            _ => "E-drive",
        };
        vec![RunEntry {
            label,
            csv: dir.join("timeseries.csv"),
            summary: json.clone(),
        }]
    };
    let first = runs[0].summary.clone();
    for key in ["vehicle", "scenario"] {
        if !first[key].is_string() {
            return Err(format!("{}: no `{key}` name", path.display()).into());
        }
    }
    Ok((first, runs))
}

/// The scenario of a replay, in this order: `--scenario`; the copy `simulate` wrote into the
/// run folder (`scenario.toml`); `scenarios/<name>.toml` from the current folder or the run
/// folder's parent folders; else none (the course is then not drawn). Prints which file it
/// used.
fn replay_scenario(
    explicit: Option<&Path>,
    name: &str,
    dir: &Path,
) -> Result<Option<multiaxle_scenario::Scenario>, crate::error::CliError> {
    if let Some(p) = explicit {
        let sc = multiaxle_scenario::Scenario::from_file(p)?;
        println!("scenario: {} (--scenario)", p.display());
        return Ok(Some(sc));
    }
    let copy = dir.join("scenario.toml");
    if copy.is_file() {
        match multiaxle_scenario::Scenario::from_file(&copy) {
            Ok(sc) => {
                println!("scenario: {} (the copy written by simulate)", copy.display());
                return Ok(Some(sc));
            }
            // A scenario may name a table relative to its own folder, which the copy's folder
            // does not have; only the course matters here, so look further.
            Err(e) => println!(
                "note: the run's scenario copy {} does not load here ({e}); looking for `{name}.toml` instead",
                copy.display()
            ),
        }
    }
    let file = format!("{name}.toml");
    let mut candidates = vec![PathBuf::from("scenarios").join(&file), dir.join(&file)];
    candidates.extend(
        dir.ancestors()
            .skip(1)
            .map(|a| a.join("scenarios").join(&file)),
    );
    match candidates.iter().find(|c| c.is_file()) {
        Some(p) => {
            let sc = multiaxle_scenario::Scenario::from_file(p)?;
            println!("scenario: {} (found by the name `{name}`)", p.display());
            Ok(Some(sc))
        }
        None => {
            eprintln!("note: no scenario copy in the run folder and no scenario file `{file}` found in scenarios/ or beside the run; the course (reference path, lane edges, cones) is not drawn — pass --scenario FILE");
            Ok(None)
        }
    }
}

/// `multiaxle replay`.
pub fn replay(
    dir: &Path,
    out: Option<&Path>,
    vehicle: Option<&str>,
    scenario: Option<&Path>,
) -> Result<(), crate::error::CliError> {
    use multiaxle_report::replay::{read_timeseries_csv, replay_html, write_replay, ReplayRun};
    let (first, entries) = run_entries(dir)?;
    let vehicle_name = vehicle.unwrap_or_else(|| first["vehicle"].as_str().unwrap_or_default());
    let v = Vehicle::from_name_or_path(vehicle_name).map_err(|e| {
        if vehicle.is_some() {
            e.to_string()
        } else {
            format!(
                "{e} (the vehicle named in {}; pass --vehicle FILE)",
                dir.join("summary.json").display()
            )
        }
    })?;
    let scenario_name = first["scenario"].as_str().unwrap_or_default();
    let sc = replay_scenario(scenario, scenario_name, dir)?;
    let series = entries
        .iter()
        .map(|e| read_timeseries_csv(&e.csv))
        .collect::<Result<Vec<_>, _>>()?;
    let reasons: Vec<Option<(f64, String)>> = entries
        .iter()
        .map(|e| {
            let o = &e.summary["outcome"];
            let t = o["time_s"].as_f64()?;
            Some((t, o["reason"].as_str().unwrap_or("stopped").to_string()))
        })
        .collect();
    let cones: Vec<Vec<usize>> = entries
        .iter()
        .map(|e| {
            e.summary["cones_hit"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(|c| c.as_u64())
                        .map(|c| c as usize)
                        .collect()
                })
                .unwrap_or_default()
        })
        .collect();
    let runs: Vec<ReplayRun> = entries
        .iter()
        .enumerate()
        .map(|(i, e)| ReplayRun {
            label: e.label,
            timeseries: &series[i],
            stopped: reasons[i].as_ref().map(|(t, r)| (*t, r.as_str())),
            cones_hit: &cones[i],
        })
        .collect();
    let title = format!("{scenario_name} on {}", v.name());
    let html = replay_html(&title, &runs, &v, sc.as_ref())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("replay.html"));
    write_replay(&path, &html)?;
    println!(
        "wrote {} ({} kB); open it in a web browser",
        path.display(),
        html.len() / 1000
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The file written while the run goes on holds the text formatted from the whole series
    /// of the same run recorded in memory, over enough rows that hand-overs, buffered writes
    /// and the file's own early syncs all happen more than once; the series kept for the
    /// plots is that series' plotted columns.
    #[test]
    fn the_csv_written_during_the_run_is_the_csv_of_the_series() {
        use multiaxle_sim::run::{run_recorded, ControllerKind, RunOptions};
        let sc = multiaxle_scenario::Scenario::from_source(
            "short.toml",
            "name = \"short\"\nduration_s = 12.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
             [maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\nstart_time_s = 0.3\n",
            Path::new("."),
        )
        .unwrap();
        let v = Vehicle::builtin(multiaxle_vehicle::DEFAULT_VEHICLE).unwrap();
        let p = multiaxle_sim::assemble::controller_params(&v).unwrap();
        let root = std::env::temp_dir().join(format!("multiaxle-csv-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let staged = multiaxle_output::StagedDir::new(&root.join("out"), "summary.json").unwrap();
        let r = run_recorded(
            &sc,
            &v,
            &p,
            ControllerKind::Edrive,
            &RunOptions::default(),
            CsvWhileRunning::new(staged.create("timeseries.csv").unwrap()),
            &mut |_| {},
        )
        .unwrap();
        assert!(
            r.timeseries.writer.is_some(),
            "the text was written on its thread"
        );
        let (series, tail) = r.timeseries.finish();
        let path = staged.finish(tail.join().unwrap()).unwrap();
        staged.commit().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_dir_all(&root);
        assert!(
            series.rows.len() > 4 * CSV_CHUNK_ROWS,
            "{}",
            series.rows.len()
        );
        assert!(
            text.len() > 2 * multiaxle_output::SYNC_EVERY_BYTES.max(CSV_WRITE_BYTES),
            "{} bytes",
            text.len()
        );
        let whole = run_recorded(
            &sc,
            &v,
            &p,
            ControllerKind::Edrive,
            &RunOptions::default(),
            multiaxle_sim::run::TimeSeries::default(),
            &mut |_| {},
        )
        .unwrap()
        .timeseries;
        assert_eq!(text, multiaxle_report::run_outputs::timeseries_csv(&whole));
        assert_eq!(text.lines().count(), 1 + series.rows.len());
        let plotted = |name: &str| whole.column(name);
        assert_eq!(
            series.columns.len(),
            whole
                .columns
                .iter()
                .filter(|c| multiaxle_report::run_outputs::plotted(c))
                .count()
        );
        assert!(4 * series.columns.len() < whole.columns.len());
        for name in &series.columns {
            assert_eq!(series.column(name), plotted(name), "{name}");
        }
    }
}
