//! Sweep plans: the TOML format, its checks, and the expansion of a plan into numbered runs.
//!
//! A plan names a base vehicle and scenario and the parameters to vary. Every run of the plan
//! gets a run id, its index in the full plan, so that the same plan always numbers its runs
//! the same way whatever slice of it a process runs.
//!
//! ```toml
//! name = "mu-speed"
//! vehicle = "paper-8x8"                        # built-in name, or a file beside the plan
//! scenario = "../scenarios/dlc-80kmh-mu04.toml" # relative to the plan's folder
//!
//! [fixed]                                       # applied to every run
//! "scenario.duration_s" = 6.0
//!
//! [[grid]]                                      # first axis varies slowest
//! param = "controller"
//! values = ["edrive", "mdrive"]
//!
//! [[grid]]
//! param = "mu"
//! start = 0.3
//! stop = 0.9
//! step = 0.2
//!
//! [sample]                                      # crossed with every grid point
//! method = "latin_hypercube"                    # or "random"
//! n = 4
//! seed = 7
//!
//! [[sample.ranges]]
//! param = "vehicle.body.mass_kg"
//! min = 30000.0
//! max = 42000.0
//! ```
//!
//! Motor faults: a `faults` parameter names the wheels whose motors fail in a run, as a fault
//! set: `"none"` or wheel labels joined by `+` (`"3l"`, `"3l+5r"`; axle from the front, then
//! l or r). It replaces the base scenario's `[[faults]]`. Its values are listed, or written
//! as `combinations = [0, 1, 2]`: every set of 0 (`"none"`), 1 and 2 of the base vehicle's
//! wheels, in the order of [`fault_combinations`]. The `fault.*` settings give every event of
//! the set the scenario `[[faults]]` field of that name (`fault.at_s` is required; `fault.kind`
//! defaults to `"zero_torque"`; `fault.fraction` for `"derated"`; `fault.detected` defaults to
//! true).
//!
//! ```toml
//! [fixed]
//! "fault.at_s" = 4.87
//!
//! [[grid]]
//! param = "controller"                          # any controller name of `multiaxle simulate`
//! values = ["edrive", "edrive-wls"]
//!
//! [[grid]]
//! param = "faults"
//! combinations = [0, 1, 2]                      # 1 + 16 + 120 sets on the 8-axle vehicle
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use multiaxle_sim::assemble::{CONTROLLER_NAMES, REFERENCE_NAMES};
use multiaxle_vehicle::{load::from_toml_str, FileError, BUILTINS};
use serde::Deserialize;

use crate::sample::{latin_hypercube, uniform};

/// Most runs one plan may have: far more than any cluster job, and small enough that the
/// expansion stays in memory.
pub const MAX_RUNS: usize = 10_000_000;

/// The plan file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default = "default_vehicle")]
    vehicle: String,
    scenario: String,
    #[serde(default)]
    fixed: BTreeMap<String, toml::Value>,
    #[serde(default)]
    grid: Vec<GridAxisFile>,
    sample: Option<SampleFile>,
}

fn default_vehicle() -> String {
    multiaxle_vehicle::DEFAULT_VEHICLE.to_string()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridAxisFile {
    param: String,
    values: Option<Vec<toml::Value>>,
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
    /// `faults` only: every fault set of these sizes (see [`fault_combinations`]).
    combinations: Option<Vec<usize>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SampleFile {
    method: SampleMethod,
    n: usize,
    seed: u64,
    ranges: Vec<RangeFile>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFile {
    param: String,
    min: f64,
    max: f64,
    #[serde(default)]
    scale: Scale,
}

/// How the sampled parameters are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleMethod {
    /// Independent uniform draws.
    Random,
    /// Latin hypercube: each parameter's range cut into n equal strata, one sample in each,
    /// strata paired at random across parameters.
    LatinHypercube,
}

/// Spacing of a sampled range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Uniform in the value.
    #[default]
    Linear,
    /// Uniform in the logarithm (for weights spanning decades); needs min > 0.
    Log,
}

/// What a parameter name refers to.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// `controller`: a name of [`CONTROLLER_NAMES`] (`"edrive"`, `"edrive-wls"`, …).
    Controller,
    /// `reference`: the E-drive's reference model, a name of [`REFERENCE_NAMES`].
    Reference,
    /// `fuzzy`: `"on"` (the fuzzy weight a), or a number: a fixed weight a in \[0, 1\].
    Fuzzy,
    /// `speed_kmh`: the scenario's initial and target speed \[km/h\].
    SpeedKmh,
    /// `mu`: the scenario's uniform road friction `road.mu` \[–\].
    Mu,
    /// `faults`: the wheels whose motors fail, as a fault set ([`parse_fault_set`]); it
    /// replaces the scenario's `[[faults]]`.
    Faults,
    /// `fault.FIELD`: how the motors of the fault set fail.
    Fault(FaultSetting),
    /// `vehicle.PATH`: a field of the vehicle file, e.g. `body.mass_kg`.
    Vehicle(String),
    /// `scenario.PATH`: a field of the scenario file, e.g. `duration_s`.
    Scenario(String),
}

/// A field of every fault event of a run's fault set (the scenario's `[[faults]]` fields).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultSetting {
    /// `fault.at_s`: scenario time of the faults \[s\].
    AtS,
    /// `fault.kind`: `"zero_torque"` (default), `"stuck"` or `"derated"`.
    Kind,
    /// `fault.fraction`: a derated motor's share of its envelope left, in \[0, 1) \[–\].
    Fraction,
    /// `fault.detected`: whether the controller is told (default `true`).
    Detected,
}

impl FaultSetting {
    /// The field's name in a scenario's `[[faults]]` entry.
    pub fn key(self) -> &'static str {
        match self {
            FaultSetting::AtS => "at_s",
            FaultSetting::Kind => "kind",
            FaultSetting::Fraction => "fraction",
            FaultSetting::Detected => "detected",
        }
    }
}

impl Target {
    fn parse(name: &str) -> Option<Self> {
        let path_ok = |p: &str| {
            !p.is_empty()
                && p.split('.').all(|s| {
                    let key = s.split('[').next().unwrap_or("");
                    !key.is_empty()
                        && key
                            .chars()
                            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                })
        };
        match name {
            "controller" => Some(Self::Controller),
            "reference" => Some(Self::Reference),
            "fuzzy" => Some(Self::Fuzzy),
            "speed_kmh" => Some(Self::SpeedKmh),
            "mu" => Some(Self::Mu),
            "faults" => Some(Self::Faults),
            "fault.at_s" => Some(Self::Fault(FaultSetting::AtS)),
            "fault.kind" => Some(Self::Fault(FaultSetting::Kind)),
            "fault.fraction" => Some(Self::Fault(FaultSetting::Fraction)),
            "fault.detected" => Some(Self::Fault(FaultSetting::Detected)),
            _ => {
                if let Some(p) = name.strip_prefix("vehicle.") {
                    path_ok(p).then(|| Self::Vehicle(p.to_string()))
                } else if let Some(p) = name.strip_prefix("scenario.") {
                    path_ok(p).then(|| Self::Scenario(p.to_string()))
                } else {
                    None
                }
            }
        }
    }

    /// Whether its values can be numbers drawn from a range (`[sample]`).
    fn is_numeric(&self) -> bool {
        !matches!(
            self,
            Target::Controller
                | Target::Reference
                | Target::Faults
                | Target::Fault(FaultSetting::Kind | FaultSetting::Detected)
        )
    }
}

/// One varied (or fixed) parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The name as written in the plan (also its column name).
    pub name: String,
    /// What it sets.
    pub target: Target,
}

/// A grid axis: a parameter and its values, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct GridAxis {
    /// The parameter.
    pub param: Param,
    /// Its values.
    pub values: Vec<toml::Value>,
    /// Whether the values were listed (`values = [...]`) rather than given as a range.
    pub listed: bool,
}

/// A sampled parameter: its range and spacing.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledParam {
    /// The parameter.
    pub param: Param,
    /// Lower end \[parameter units\].
    pub min: f64,
    /// Upper end \[parameter units\].
    pub max: f64,
    /// Spacing.
    pub scale: Scale,
}

/// A base input file: where it came from and its text.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file as named in errors (`builtin:NAME` for a built-in vehicle).
    pub label: String,
    /// Its text.
    pub text: String,
    /// Folder that its relative paths are resolved against.
    pub base_dir: PathBuf,
}

/// A checked plan, expanded: its runs are numbered 0 … [`Plan::run_count`] − 1.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Plan name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The plan file as named.
    pub file: String,
    /// The plan text (copied into the output folder).
    pub text: String,
    /// The base vehicle file.
    pub vehicle: Source,
    /// The base scenario file.
    pub scenario: Source,
    /// Values applied to every run, before the varied ones, in name order.
    pub fixed: Vec<(Param, toml::Value)>,
    /// Grid axes, the first varying slowest.
    pub grid: Vec<GridAxis>,
    /// Sampled parameters.
    pub sampled: Vec<SampledParam>,
    /// `samples[i][j]`: value of sampled parameter j in sample i; one empty sample without a
    /// `[sample]` section.
    pub samples: Vec<Vec<f64>>,
}

/// A plan's errors, each naming the plan file, the field and what is wrong.
pub type PlanError = FileError;

impl Plan {
    /// Reads and checks a plan file.
    pub fn from_file(path: &Path) -> Result<Self, PlanError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FileError {
            file: file.clone(),
            field: String::new(),
            position: None,
            message: format!("cannot read the file: {e}"),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_source(&file, &text, base)
    }

    /// Parses and checks the text of plan `file`; `base_dir` resolves its relative paths.
    pub fn from_source(file: &str, text: &str, base_dir: &Path) -> Result<Self, PlanError> {
        let f: PlanFile = from_toml_str(file, text)?;
        let cx = Ctx { file, text };
        multiaxle_scenario::check_file_name(&f.name).map_err(|m| cx.err("name", m))?;

        let vehicle = vehicle_source(&f.vehicle, base_dir).map_err(|m| cx.err("vehicle", m))?;
        let scenario =
            read_source(&base_dir.join(&f.scenario)).map_err(|m| cx.err("scenario", m))?;

        let fixed = cx.fixed_settings(&f.fixed)?;
        let mut seen: Vec<String> = Vec::new();
        let grid = cx.grid_axes(&f.grid, &vehicle, &mut seen)?;
        let (sampled, samples) = match &f.sample {
            Some(s) => cx.sampled_params(s, &grid, &mut seen)?,
            None => (Vec::new(), vec![Vec::new()]),
        };

        let count = grid
            .iter()
            .try_fold(samples.len(), |n, g| n.checked_mul(g.values.len()));
        match count {
            Some(n) if n <= MAX_RUNS => {}
            _ => {
                return Err(cx.err(
                    "grid",
                    format!("the plan has more than {MAX_RUNS} runs; split it into several plans"),
                ))
            }
        }

        let plan = Self {
            name: f.name,
            description: f.description,
            file: file.to_string(),
            text: text.to_string(),
            vehicle,
            scenario,
            fixed,
            grid,
            sampled,
            samples,
        };
        plan.check_fault_settings(&cx)?;
        plan.check_inputs(&|field, m| cx.err(field, m))?;
        Ok(plan)
    }

    /// A `fault.*` setting is only meaningful with a `faults` parameter, and a fault set needs
    /// its time: refused here rather than silently unused or failing every row.
    fn check_fault_settings(&self, cx: &Ctx) -> Result<(), PlanError> {
        let params: Vec<(String, &Param)> = self
            .fixed
            .iter()
            .map(|(p, _)| (format!("fixed.{}", p.name), p))
            .chain(
                self.grid
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (format!("grid[{i}].param"), &g.param)),
            )
            .chain(
                self.sampled
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (format!("sample.ranges[{i}].param"), &s.param)),
            )
            .collect();
        let has = |t: &Target| params.iter().any(|(_, p)| &p.target == t);
        if !has(&Target::Faults) {
            if let Some((field, p)) = params
                .iter()
                .find(|(_, p)| matches!(p.target, Target::Fault(_)))
            {
                return Err(cx.err(
                    field,
                    format!(
                        "`{}` sets the plan's motor faults, but no `faults` parameter says which \
                         wheels fail; add one (e.g. `[[grid]] param = \"faults\"`)",
                        p.name
                    ),
                ));
            }
            return Ok(());
        }
        let any_fault = self
            .fixed
            .iter()
            .filter(|(p, _)| p.target == Target::Faults)
            .map(|(_, v)| v)
            .chain(
                self.grid
                    .iter()
                    .filter(|g| g.param.target == Target::Faults)
                    .flat_map(|g| &g.values),
            )
            .any(|v| v.as_str() != Some(NO_FAULTS));
        if any_fault && !has(&Target::Fault(FaultSetting::AtS)) {
            let (field, _) = params
                .iter()
                .find(|(_, p)| p.target == Target::Faults)
                .expect("a faults parameter was found above");
            return Err(cx.err(
                field,
                "a fault set needs the time of its faults: add `\"fault.at_s\" = T` (scenario \
                 time [s]) to [fixed]"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Builds the vehicle and scenario of run 0, and of each grid value and each sampled
    /// range end on its own (the rest as in run 0), so that a value that can never work (a
    /// field name with a typo, a negative mass) stops the plan before any run instead of
    /// failing every row. Combinations that fail are rows that say why.
    fn check_inputs(&self, err: &dyn Fn(&str, String) -> PlanError) -> Result<(), PlanError> {
        let base = self.assignment(0);
        let try_build = |a: &[(Param, toml::Value)]| -> Result<(), String> {
            crate::exec::build_inputs(self, a).map(|_| ())
        };
        // Settings added one at a time, so that an error names the plan field that caused it.
        for k in 0..=base.len() {
            try_build(&base[..k]).map_err(|m| {
                let Some(setting) = k.checked_sub(1) else {
                    return err(
                        "",
                        format!("the base vehicle or scenario cannot be used: {m}"),
                    );
                };
                let (field, what) = self.field_of(setting);
                err(
                    &field,
                    format!("{what} {} cannot be used: {m}", show(&base[setting].1)),
                )
            })?;
        }
        let offset = self.fixed.len();
        for (i, g) in self.grid.iter().enumerate() {
            for (j, v) in g.values.iter().enumerate().skip(1) {
                let mut a = base.clone();
                a[offset + i].1 = v.clone();
                try_build(&a).map_err(|m| {
                    let field = if g.listed {
                        format!("grid[{i}].values[{j}]")
                    } else if g.param.target == Target::Faults {
                        // A `faults` axis that is not listed was written as `combinations`.
                        format!("grid[{i}].combinations")
                    } else {
                        format!("grid[{i}]")
                    };
                    err(&field, format!("value {} cannot be used: {m}", show(v)))
                })?;
            }
        }
        let offset = offset + self.grid.len();
        for (i, s) in self.sampled.iter().enumerate() {
            for (end, v) in [("min", s.min), ("max", s.max)] {
                let mut a = base.clone();
                a[offset + i].1 = toml::Value::Float(v);
                try_build(&a).map_err(|m| {
                    err(
                        &format!("sample.ranges[{i}].{end}"),
                        format!("value {v} cannot be used: {m}"),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// The plan field of setting `k` of an [`Plan::assignment`], and what it is.
    fn field_of(&self, k: usize) -> (String, &'static str) {
        if let Some((p, _)) = self.fixed.get(k) {
            return (format!("fixed.{}", p.name), "value");
        }
        let k = k - self.fixed.len();
        if let Some(g) = self.grid.get(k) {
            // A `faults` axis that is not listed was written as `combinations`.
            let field = if g.listed {
                format!("grid[{k}].values[0]")
            } else if g.param.target == Target::Faults {
                format!("grid[{k}].combinations")
            } else {
                format!("grid[{k}].start")
            };
            return (field, "value");
        }
        let k = k - self.grid.len();
        (format!("sample.ranges[{k}]"), "sample 0's value")
    }

    /// Number of runs in the full plan.
    pub fn run_count(&self) -> usize {
        self.grid.iter().map(|g| g.values.len()).product::<usize>() * self.samples.len()
    }

    /// The varied parameters in column order: grid axes, then sampled ones.
    pub fn varied(&self) -> Vec<&Param> {
        self.grid
            .iter()
            .map(|g| &g.param)
            .chain(self.sampled.iter().map(|s| &s.param))
            .collect()
    }

    /// Every setting of run `id`: the fixed ones (name order), then one per grid axis, then
    /// one per sampled parameter. The grid is walked like nested loops, the first axis
    /// outermost, with the sample index innermost.
    pub fn assignment(&self, id: usize) -> Vec<(Param, toml::Value)> {
        let mut a: Vec<(Param, toml::Value)> = self.fixed.clone();
        let n_samples = self.samples.len().max(1);
        let sample = id % n_samples;
        let mut rest = id / n_samples;
        let mut digits = vec![0; self.grid.len()];
        for (d, g) in digits.iter_mut().zip(&self.grid).rev() {
            let n = g.values.len().max(1);
            *d = rest % n;
            rest /= n;
        }
        for (g, &d) in self.grid.iter().zip(&digits) {
            a.push((g.param.clone(), g.values[d].clone()));
        }
        if let Some(values) = self.samples.get(sample) {
            for (p, &v) in self.sampled.iter().zip(values) {
                a.push((p.param.clone(), toml::Value::Float(v)));
            }
        }
        a
    }

    /// Index of run `id`'s sample (0 without a `[sample]` section).
    pub fn sample_index(&self, id: usize) -> usize {
        id % self.samples.len().max(1)
    }
}

/// The plan file being read, for its errors.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    /// An error at plan field `field`, with its line and column.
    fn err(&self, field: &str, message: String) -> PlanError {
        FileError::at(self.file, self.text, field, message)
    }

    /// The parameter called `name`, written at plan field `field`.
    fn param(&self, field: &str, name: &str) -> Result<Param, PlanError> {
        Target::parse(name)
            .map(|target| Param {
                name: name.to_string(),
                target,
            })
            .ok_or_else(|| {
                self.err(
                    field,
                    format!(
                        "unknown parameter `{name}`: use `controller`, `reference`, `fuzzy`, \
                         `speed_kmh`, `mu`, `faults`, `fault.at_s`, `fault.kind`, \
                         `fault.fraction`, `fault.detected`, `vehicle.FIELD` (e.g. \
                         `vehicle.body.mass_kg`) or `scenario.FIELD` (e.g. `scenario.road.mu`)"
                    ),
                )
            })
    }

    /// The `[fixed]` settings, in name order.
    fn fixed_settings(
        &self,
        fixed: &BTreeMap<String, toml::Value>,
    ) -> Result<Vec<(Param, toml::Value)>, PlanError> {
        let mut out = Vec::new();
        for (name, value) in fixed {
            let field = format!("fixed.{name}");
            let p = self.param(&field, name)?;
            check_value(&p.target, value).map_err(|m| self.err(&field, m))?;
            out.push((p, value.clone()));
        }
        Ok(out)
    }

    /// The `[[grid]]` axes; `vehicle` gives the wheels of a `combinations` axis, `seen` the
    /// names already varied.
    fn grid_axes(
        &self,
        axes: &[GridAxisFile],
        vehicle: &Source,
        seen: &mut Vec<String>,
    ) -> Result<Vec<GridAxis>, PlanError> {
        let mut grid = Vec::new();
        for (i, g) in axes.iter().enumerate() {
            let p = self.param(&format!("grid[{i}].param"), &g.param)?;
            if seen.contains(&g.param) {
                return Err(self.err(
                    &format!("grid[{i}].param"),
                    format!("parameter `{}` is varied twice", g.param),
                ));
            }
            seen.push(g.param.clone());
            let values = match &g.combinations {
                Some(sizes) => {
                    let field = format!("grid[{i}].combinations");
                    if p.target != Target::Faults || g.values.is_some() || g.start.is_some() {
                        return Err(self.err(
                            &field,
                            "`combinations` is for `param = \"faults\"` alone, without \
                             `values` or a range"
                                .into(),
                        ));
                    }
                    let wheels = wheel_count(vehicle).map_err(|m| self.err(&field, m))?;
                    fault_combinations(wheels, sizes).map_err(|m| self.err(&field, m))?
                }
                None => grid_values(g)
                    .map_err(|(field, m)| self.err(&format!("grid[{i}]{field}"), m))?,
            };
            for (j, v) in values.iter().enumerate() {
                let field = if g.values.is_some() {
                    format!("grid[{i}].values[{j}]")
                } else {
                    format!("grid[{i}]")
                };
                check_value(&p.target, v).map_err(|m| self.err(&field, m))?;
            }
            grid.push(GridAxis {
                param: p,
                values,
                listed: g.values.is_some(),
            });
        }
        Ok(grid)
    }

    /// The `[sample]` section: its parameters and the drawn samples.
    #[allow(clippy::type_complexity)]
    fn sampled_params(
        &self,
        s: &SampleFile,
        grid: &[GridAxis],
        seen: &mut Vec<String>,
    ) -> Result<(Vec<SampledParam>, Vec<Vec<f64>>), PlanError> {
        if s.n == 0 {
            return Err(self.err("sample.n", "must be at least 1".into()));
        }
        // Checked before drawing: the samples are held in memory.
        let grid_runs = grid
            .iter()
            .try_fold(s.n, |n: usize, g: &GridAxis| n.checked_mul(g.values.len()));
        if grid_runs.is_none_or(|n| n > MAX_RUNS) {
            return Err(self.err(
                "sample.n",
                format!(
                    "{} samples (times the grid) make more than {MAX_RUNS} runs; split the plan",
                    s.n
                ),
            ));
        }
        if s.ranges.is_empty() {
            return Err(self.err(
                "sample.ranges",
                "give at least one range ([[sample.ranges]] with param, min, max)".into(),
            ));
        }
        let mut sampled = Vec::new();
        for (i, r) in s.ranges.iter().enumerate() {
            sampled.push(self.sampled_param(i, r, seen)?);
        }
        let unit = match s.method {
            SampleMethod::Random => uniform(s.n, sampled.len(), s.seed),
            SampleMethod::LatinHypercube => latin_hypercube(s.n, sampled.len(), s.seed),
        };
        let samples = unit
            .iter()
            .map(|u| {
                u.iter()
                    .zip(&sampled)
                    .map(|(&x, p)| match p.scale {
                        Scale::Linear => p.min + x * (p.max - p.min),
                        Scale::Log => (p.min.ln() + x * (p.max.ln() - p.min.ln())).exp(),
                    })
                    .collect()
            })
            .collect();
        Ok((sampled, samples))
    }

    /// Range `i` of `[sample]`.
    fn sampled_param(
        &self,
        i: usize,
        r: &RangeFile,
        seen: &mut Vec<String>,
    ) -> Result<SampledParam, PlanError> {
        let field = format!("sample.ranges[{i}]");
        let p = self.param(&format!("{field}.param"), &r.param)?;
        if seen.contains(&r.param) {
            return Err(self.err(
                &format!("{field}.param"),
                format!("parameter `{}` is varied twice", r.param),
            ));
        }
        seen.push(r.param.clone());
        if !p.target.is_numeric() {
            return Err(self.err(
                &format!("{field}.param"),
                format!(
                    "`{}` is not a number and cannot be sampled; put it in a [[grid]]",
                    r.param
                ),
            ));
        }
        if !(r.min.is_finite() && r.max.is_finite() && r.min < r.max) {
            return Err(self.err(
                &format!("{field}.max"),
                format!("need finite min < max, got [{}, {}]", r.min, r.max),
            ));
        }
        if r.scale == Scale::Log && r.min <= 0.0 {
            return Err(self.err(
                &format!("{field}.min"),
                format!("a log scale needs min > 0, got {}", r.min),
            ));
        }
        for (end, v) in [("min", r.min), ("max", r.max)] {
            check_value(&p.target, &toml::Value::Float(v))
                .map_err(|m| self.err(&format!("{field}.{end}"), m))?;
        }
        Ok(SampledParam {
            param: p,
            min: r.min,
            max: r.max,
            scale: r.scale,
        })
    }
}

/// The fault set without a failed motor.
pub const NO_FAULTS: &str = "none";

/// The wheel indices (0 = 1l, 1 = 1r, 2 = 2l, …) of a fault set as written in a plan:
/// [`NO_FAULTS`], or wheel labels joined by `+` (`"3l"`, `"3l+5r"`), each at most once.
pub fn parse_fault_set(set: &str) -> Result<Vec<usize>, String> {
    if set == NO_FAULTS {
        return Ok(Vec::new());
    }
    let mut wheels: Vec<usize> = Vec::new();
    for label in set.split('+') {
        let w = multiaxle_scenario::faults::parse_wheel_label(label)
            .map_err(|m| format!("fault set `{set}`: {m}"))?;
        if wheels.contains(&w) {
            return Err(format!(
                "fault set `{set}`: wheel `{}` is named twice",
                label.trim()
            ));
        }
        wheels.push(w);
    }
    Ok(wheels)
}

/// The name of a fault set of wheel indices: [`NO_FAULTS`] or the labels joined by `+`.
pub fn fault_set_name(wheels: &[usize]) -> String {
    if wheels.is_empty() {
        return NO_FAULTS.into();
    }
    wheels
        .iter()
        .map(|&w| multiaxle_sim::signals::wheel_label(w))
        .collect::<Vec<_>>()
        .join("+")
}

/// Every fault set of each size in `sizes` on a vehicle of `wheels` wheels, as plan values:
/// the sizes in the order given, and within a size the sets in lexicographic order of the
/// wheel indices (1l, 1r, 2l, …: `1l+1r`, `1l+2l`, …, `8l+8r`); size 0 is [`NO_FAULTS`].
pub fn fault_combinations(wheels: usize, sizes: &[usize]) -> Result<Vec<toml::Value>, String> {
    if sizes.is_empty() {
        return Err("give at least one size, e.g. [1, 2] for every single wheel and pair".into());
    }
    let mut total: usize = 0;
    for (i, &k) in sizes.iter().enumerate() {
        if sizes[..i].contains(&k) {
            return Err(format!("size {k} is given twice"));
        }
        if k > wheels {
            return Err(format!(
                "size {k}: the vehicle has {wheels} wheels, so at most {wheels} can fail"
            ));
        }
        total = binomial(wheels, k)
            .and_then(|n| total.checked_add(n))
            .filter(|&n| n <= MAX_RUNS)
            .ok_or_else(|| format!("the sizes {sizes:?} make more than {MAX_RUNS} fault sets"))?;
    }
    let mut out = Vec::with_capacity(total);
    for &k in sizes {
        // The k-subsets in lexicographic order: the last index that can still grow grows,
        // and the ones after it restart just above it.
        let mut set: Vec<usize> = (0..k).collect();
        loop {
            out.push(toml::Value::String(fault_set_name(&set)));
            let Some(i) = (0..k).rev().find(|&i| set[i] < wheels - k + i) else {
                break;
            };
            set[i] += 1;
            for j in i + 1..k {
                set[j] = set[j - 1] + 1;
            }
        }
    }
    Ok(out)
}

/// C(n, k), or `None` on overflow.
fn binomial(n: usize, k: usize) -> Option<usize> {
    let k = k.min(n - k);
    (0..k).try_fold(1usize, |c, i| c.checked_mul(n - i).map(|c| c / (i + 1)))
}

/// The number of wheels of the base vehicle.
fn wheel_count(vehicle: &Source) -> Result<usize, String> {
    multiaxle_vehicle::Vehicle::from_source(&vehicle.label, &vehicle.text, &vehicle.base_dir)
        .map(|v| 2 * v.axles.len())
        .map_err(|e| format!("the base vehicle cannot be read: {e}"))
}

/// A plan value as it appears in the results table.
pub fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::Integer(i) => format!("{i}"),
        toml::Value::Boolean(b) => format!("{b}"),
        other => other.to_string(),
    }
}

/// Rounds a computed grid value to 12 significant digits, so that 0.1 + 2 × 0.1 is 0.3 in
/// the table and in the vehicle file, not 0.30000000000000004.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn grid_values(g: &GridAxisFile) -> Result<Vec<toml::Value>, (String, String)> {
    match (&g.values, g.start, g.stop, g.step) {
        (Some(v), None, None, None) => {
            if v.is_empty() {
                Err((".values".into(), "give at least one value".into()))
            } else {
                Ok(v.clone())
            }
        }
        (None, Some(start), Some(stop), Some(step)) => {
            if !(start.is_finite() && stop.is_finite() && step.is_finite()) {
                return Err((".step".into(), "start, stop and step must be finite".into()));
            }
            if step <= 0.0 {
                return Err((".step".into(), format!("must be > 0, got {step}")));
            }
            if stop < start {
                return Err((
                    ".stop".into(),
                    format!("must be ≥ start ({start}), got {stop}"),
                ));
            }
            // A small tolerance so that stop is included when (stop − start)/step is an
            // integer up to rounding.
            let n = ((stop - start) / step + 1e-9).floor();
            if n >= MAX_RUNS as f64 {
                return Err((".step".into(), "too many values".into()));
            }
            Ok((0..=n as usize)
                .map(|i| toml::Value::Float(tidy(start + i as f64 * step)))
                .collect())
        }
        _ => Err((
            String::new(),
            "give either `values = [...]` or all of `start`, `stop`, `step`".into(),
        )),
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Checks the value of a parameter with a known meaning; file fields are checked by building
/// the vehicle or scenario.
fn check_value(target: &Target, v: &toml::Value) -> Result<(), String> {
    let one_of = |names: &[&str]| match v.as_str() {
        Some(s) if names.contains(&s) => Ok(()),
        _ => Err(format!("is one of {}, got {}", names.join(", "), show(v))),
    };
    match target {
        Target::Controller => {
            let names: Vec<&str> = CONTROLLER_NAMES.iter().map(|(n, _)| *n).collect();
            one_of(&names).map_err(|m| format!("`controller` {m}"))
        }
        Target::Reference => one_of(&REFERENCE_NAMES).map_err(|m| format!("`reference` {m}")),
        Target::Fuzzy => match (v.as_str(), number(v)) {
            (Some("on"), _) => Ok(()),
            (_, Some(a)) if (0.0..=1.0).contains(&a) => Ok(()),
            _ => Err(format!(
                "`fuzzy` is \"on\" or a fixed weight a in [0, 1], got {}",
                show(v)
            )),
        },
        Target::SpeedKmh | Target::Mu => match number(v) {
            Some(x) if x.is_finite() && x > 0.0 => Ok(()),
            _ => Err(format!("must be a number > 0, got {}", show(v))),
        },
        Target::Faults => match v.as_str() {
            Some(set) => parse_fault_set(set).map(|_| ()),
            None => Err(format!(
                "`faults` is \"{NO_FAULTS}\" or wheel labels joined by +, e.g. \"3l+5r\", got {}",
                show(v)
            )),
        },
        Target::Fault(FaultSetting::AtS) => match number(v) {
            Some(x) if x.is_finite() && x >= 0.0 => Ok(()),
            _ => Err(format!("must be a time >= 0 s, got {}", show(v))),
        },
        Target::Fault(FaultSetting::Kind) => {
            one_of(&["zero_torque", "stuck", "derated"]).map_err(|m| format!("`fault.kind` {m}"))
        }
        Target::Fault(FaultSetting::Fraction) => match number(v) {
            Some(x) if (0.0..1.0).contains(&x) => Ok(()),
            _ => Err(format!(
                "the share of the envelope left must lie in [0, 1), got {}",
                show(v)
            )),
        },
        Target::Fault(FaultSetting::Detected) => match v {
            toml::Value::Boolean(_) => Ok(()),
            _ => Err(format!("must be true or false, got {}", show(v))),
        },
        Target::Vehicle(_) | Target::Scenario(_) => Ok(()),
    }
}

fn read_source(path: &Path) -> Result<Source, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Ok(Source {
        label: path.display().to_string(),
        text,
        base_dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
    })
}

/// A built-in vehicle name, or a path (relative to the plan's folder) if it names an existing
/// file or ends in `.toml`.
fn vehicle_source(name: &str, base_dir: &Path) -> Result<Source, String> {
    let path = base_dir.join(name);
    if path.exists() || name.ends_with(".toml") {
        return read_source(&path);
    }
    BUILTINS
        .iter()
        .find(|b| b.name == name)
        .map(|b| Source {
            label: format!("builtin:{}", b.name),
            text: b.source.to_string(),
            base_dir: PathBuf::from("."),
        })
        .ok_or_else(|| {
            format!(
                "`{name}` is neither a file nor a built-in vehicle (built-ins: {})",
                multiaxle_vehicle::builtin_names()
            )
        })
}
