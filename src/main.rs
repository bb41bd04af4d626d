//! The swarmcheck command line: flags, running, exit codes. The only place
//! that prints or exits. Exit status: 0 certified, 1 refuted, 2 bad input or
//! usage, 3 inconclusive (docs/certificate-format.md). One function per
//! subcommand; every default comes from the library's `Options::default()`.
//! Standard output is written with `writeln!` and errors ignored, so a closed
//! pipe (`swarmcheck ... | head`) ends the output quietly.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::LazyLock;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use sha2::{Digest, Sha256};

use swarmcheck::cert::junit::InconclusiveAs;
use swarmcheck::cert::model::{Certificate, Family, Overall, Policy, Verdict};
use swarmcheck::cert::output;
use swarmcheck::plan;
use swarmcheck::recheck::RecheckOutcome;
use swarmcheck::verify::{self, Options};

/// The library's defaults, shown by `--help` and used when a flag is absent.
static DEFAULTS: LazyLock<Options> = LazyLock::new(Options::default);

#[derive(Parser)]
#[command(
    name = "swarmcheck",
    version,
    about = "Certifies robot-swarm plans (temporal logic, synchronization, geometry, barrier constraints) before deployment"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum Format {
    /// A readable summary on standard output.
    Summary,
    /// The certificate JSON on standard output instead of the summary.
    Json,
}

/// The flags of `verify`.
#[derive(clap::Args)]
struct VerifyArgs {
    /// The plan file (JSON, plan-format version 1).
    plan: PathBuf,
    #[command(flatten)]
    output: OutputArgs,
    /// Draw only the K-th of N disjoint ranges of every sampled and simulated check's seeds and write a partial certificate for `swarmcheck merge` (K from 1 to N).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Run only these families (comma separated).
    #[arg(long, value_enum, value_delimiter = ',')]
    only: Vec<Family>,
    /// Run and keep only the obligations whose ids match (comma separated or repeated): a pattern with `*` is a glob over the whole id (`barrier/cleaning/*`, `*/progress`), one without is a substring (`step-safe`). A selection is never certified.
    #[arg(long, short = 'k', value_name = "PATTERN", value_delimiter = ',')]
    select: Vec<String>,
    /// Seed for all randomness; the same plan and seed give the same bytes.
    #[arg(long, default_value_t = DEFAULTS.seed)]
    seed: u64,
    /// Configurations sampled per team by the statistical barrier checks.
    #[arg(long, default_value_t = DEFAULTS.samples)]
    samples: u64,
    /// Confidence of the statistical bounds, in (0, 1).
    #[arg(long, default_value_t = DEFAULTS.confidence)]
    confidence: f64,
    /// Global states explored per temporal check before the verdict becomes inconclusive (at least 1).
    #[arg(long, default_value_t = DEFAULTS.max_states)]
    max_states: u64,
    /// Memory limit of each exploration's tables, in MiB (at least 1); when hit, that check is inconclusive.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULTS.max_memory_mb)]
    max_memory: u64,
    /// Wall-clock limit of the whole run, in seconds: checks still running or not yet started when it passes are inconclusive (exit 3), the rest is reported and the files are written.
    #[arg(long, value_name = "SECONDS")]
    timeout: Option<f64>,
    /// Time limit of one z3 query, in seconds (cut to what is left of --timeout).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULTS.solver_timeout_ms as f64 / 1000.0)]
    solver_timeout: f64,
    /// Randomized closed-loop runs of the simulation family.
    #[arg(long, default_value_t = DEFAULTS.simulation_runs)]
    runs: usize,
    /// Certification policy: the largest failure-probability bound a sampled barrier check may have and still count (else inconclusive).
    #[arg(long, value_name = "BOUND", default_value_t = DEFAULTS.policy.max_sampled_bound)]
    max_sampled_bound: f64,
    /// Certification policy: the same for `barrier/<team>/sampled/nominal-kept` (minimal interference, not safety).
    #[arg(long, value_name = "BOUND", default_value_t = DEFAULTS.policy.max_nominal_bound)]
    max_nominal_bound: f64,
    /// Certification policy: the largest failure-probability bound a simulation check may have and still count.
    #[arg(long, value_name = "BOUND", default_value_t = DEFAULTS.policy.max_simulation_bound)]
    max_simulation_bound: f64,
}

/// Where and how a run's results go (shared by `verify` and `merge`).
#[derive(clap::Args)]
struct OutputArgs {
    /// Output root: writes reports/<plan>/, proofs/<plan>/ and counterexamples/<plan>/ below it.
    #[arg(long, default_value = ".")]
    out: PathBuf,
    /// What to print on standard output.
    #[arg(long, value_enum, default_value_t = Format::Summary)]
    format: Format,
    /// Do not write any file (print only).
    #[arg(long)]
    no_write: bool,
    /// List every obligation in the summary (by default the refuted and inconclusive ones, and a count of the rest).
    #[arg(long)]
    verbose: bool,
    /// Also write a JUnit XML file (one test case per obligation) for CI dashboards.
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Also write a SARIF 2.1.0 file locating refuted and inconclusive obligations in the plan file.
    #[arg(long, value_name = "FILE")]
    sarif: Option<PathBuf>,
    /// How --junit and --sarif report an inconclusive obligation: `failure` (JUnit failure of type `inconclusive`, SARIF level `error`: not certified is not passed) or `skipped` (JUnit `<skipped>`, SARIF `warning`).
    #[arg(long, value_enum, value_name = "HOW", default_value_t = InconclusiveAs::Failure)]
    inconclusive_as: InconclusiveAs,
}

impl VerifyArgs {
    /// The library options these flags ask for, or a usage error.
    fn options(&self) -> Result<Options, String> {
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(format!("--confidence must be strictly between 0 and 1, found {}", self.confidence));
        }
        if self.max_states == 0 {
            return Err("--max-states must be at least 1".into());
        }
        if self.max_memory == 0 {
            return Err("--max-memory must be at least 1 (MiB)".into());
        }
        let seconds = |flag: &str, v: f64| -> Result<std::time::Duration, String> {
            if v.is_finite() && v > 0.0 && v <= 1e7 {
                Ok(std::time::Duration::from_secs_f64(v))
            } else {
                Err(format!("{flag} must be a number of seconds in (0, 10000000], found {v}"))
            }
        };
        let timeout = self.timeout.map(|t| seconds("--timeout", t)).transpose()?;
        let solver = seconds("--solver-timeout", self.solver_timeout)?;
        for (flag, b) in [
            ("--max-sampled-bound", self.max_sampled_bound),
            ("--max-nominal-bound", self.max_nominal_bound),
            ("--max-simulation-bound", self.max_simulation_bound),
        ] {
            if !(b > 0.0 && b <= 1.0) {
                return Err(format!("{flag} must be in (0, 1], found {b}"));
            }
        }
        Ok(Options {
            families: if self.only.is_empty() { Family::ALL.to_vec() } else { self.only.clone() },
            select: swarmcheck::ids::Selection::new(self.select.clone()),
            seed: self.seed,
            samples: self.samples,
            confidence: self.confidence,
            max_states: self.max_states,
            max_memory_mb: self.max_memory,
            solver_timeout_ms: (solver.as_millis().min(u64::MAX as u128) as u64).max(1),
            timeout,
            simulation_runs: self.runs,
            policy: Policy {
                max_sampled_bound: self.max_sampled_bound,
                max_nominal_bound: self.max_nominal_bound,
                max_simulation_bound: self.max_simulation_bound,
            },
            shard: self.shard.as_deref().map(verify::shard::Shard::parse).transpose()?,
            given: None,
        })
    }
}

#[derive(Subcommand)]
enum Command {
    /// Verify a plan and write its certificate, report, proofs and counterexamples.
    Verify(VerifyArgs),
    /// Simulate the plan's closed loop and write each run's trajectory: DIR/simulation/<plan>/run-K.csv and run-K.svg.
    Simulate {
        /// The plan file.
        plan: PathBuf,
        /// Runs to simulate (run K is the K-th run of `verify`'s simulation with the same seed).
        #[arg(long, default_value_t = 4)]
        runs: usize,
        /// Seeds the runs as `verify --seed` does.
        #[arg(long, default_value_t = DEFAULTS.seed)]
        seed: u64,
        /// Write every K-th control period to the CSV (and always the last); default: every 0.1 s of simulated time, K = ceil(0.1 / dt).
        #[arg(long, value_name = "K")]
        every: Option<usize>,
        /// Fault: ROBOT executes no command from FROM until UNTIL seconds (repeatable).
        #[arg(long, value_name = "ROBOT:FROM:UNTIL")]
        stop: Vec<String>,
        /// Fault: GROUP's robots move at FACTOR times their commands, in (0, 10] (repeatable).
        #[arg(long, value_name = "GROUP:FACTOR")]
        slow: Vec<String>,
        /// Fault: ROBOT reports its position off by METRES (repeatable).
        #[arg(long, value_name = "ROBOT:METRES")]
        position_error: Vec<String>,
        /// Output root.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Merge the partial certificates of `verify --shard K/N` (all N of them) into the certificate one run with the same seeds writes.
    Merge {
        /// The shards' certificates (reports/<plan>/certificate.json of each shard's output folder).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// The plan the shards verified (its bytes must be the ones they hashed).
        #[arg(long)]
        plan: PathBuf,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Re-establish a certificate's evidence independently; exit 0 when it stands, 1 when it does not.
    Recheck {
        /// The certificate (reports/<plan>/certificate.json).
        certificate: PathBuf,
        /// The plan it certifies.
        plan: PathBuf,
        /// The output root the certificate's files are relative to (default: three levels above the certificate).
        #[arg(long)]
        root: Option<PathBuf>,
    },
    /// Translate an LTL formula to a generalized Buchi automaton and print its size or HOA text.
    Ltl {
        /// The formula, in Spot/SPIN syntax.
        formula: String,
        /// Print the automaton in HOA v1 format (readable by Spot's autfilt and others).
        #[arg(long)]
        hoa: bool,
        /// Translate the negation of the formula (what the model checker uses).
        #[arg(long)]
        negate: bool,
    },
    /// Print the JSON Schema of the plan format or of the certificate.
    Schema {
        #[arg(value_enum)]
        which: SchemaKind,
    },
    /// Write a commented starter plan (a small warehouse that verifies) to start your own from.
    Init {
        /// The file to write; it must not exist yet. The plan is named after it.
        #[arg(default_value = "plan.json")]
        file: PathBuf,
    },
    /// Export a plan for other tools.
    Export {
        #[command(subcommand)]
        what: ExportKind,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum SchemaKind {
    Plan,
    Certificate,
}

#[derive(Subcommand)]
enum ExportKind {
    /// The asynchronous composition of one team (or all teams) and its formulas as Promela for SPIN.
    Promela {
        /// The plan file.
        plan: PathBuf,
        /// The team to export (default: the first); `*` exports every team's groups together.
        #[arg(long)]
        team: Option<String>,
        /// Which formula to put in the `ltl` block: `swarm/K` (the K-th conjunct of the team's swarm formula), `robot/K` (the K-th robot formula, as the conjunction over the team's groups of the formula read with each group's own regions) or `spec/K` (the top-level formula, every team); formulas with X are refused.
        #[arg(long, default_value = "swarm/1")]
        formula: String,
    },
}

/// Files and z3 for the re-checker: files below the output root, z3 as a process.
struct FsEnvironment {
    root: PathBuf,
}

impl swarmcheck::recheck::RecheckIo for FsEnvironment {
    fn read(&self, rel: &str) -> Option<String> {
        std::fs::read_to_string(self.root.join(rel)).ok()
    }

    fn z3(&self, script: &str) -> Result<String, String> {
        let dir = std::env::temp_dir().join(format!("swarmcheck-recheck-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let file = dir.join("obligation.smt2");
        std::fs::write(&file, script).map_err(|e| e.to_string())?;
        let out = std::process::Command::new("z3").arg("-smt2").arg(&file).output().map_err(|e| format!("cannot run z3: {e}"))?;
        let _ = std::fs::remove_dir_all(&dir);
        Ok(String::from_utf8_lossy(&out.stdout).lines().next().unwrap_or_default().to_string())
    }
}

/// Reads and validates a plan file; the error is already printed when `Err`.
fn read_plan(path: &Path) -> Result<(plan::Plan, Vec<u8>, String), ExitCode> {
    let bytes = std::fs::read(path).map_err(|e| usage_error(&format!("cannot read {}: {e}", path.display())))?;
    let text = String::from_utf8(bytes.clone()).map_err(|_| usage_error(&format!("{} is not UTF-8 text", path.display())))?;
    match plan::load(&path.display().to_string(), &text) {
        Ok(p) => Ok((p, bytes, text)),
        Err(e) => {
            eprint!("{e}");
            Err(ExitCode::from(2))
        }
    }
}

/// As [`read_plan`], also writing the `--junit`/`--sarif` files a CI job
/// asked for, with the error, when the plan cannot be read or is not valid.
fn read_plan_reporting(path: &Path, args: &OutputArgs) -> Result<(plan::Plan, Vec<u8>, String), ExitCode> {
    let shown = path.display().to_string();
    let report = |message: &str, err: Option<&plan::PlanError>| {
        if let Some(j) = &args.junit {
            let _ = std::fs::write(j, swarmcheck::cert::junit::bad_input(&shown, message));
        }
        if let (Some(sf), Some(e)) = (&args.sarif, err) {
            let _ = std::fs::write(sf, swarmcheck::cert::sarif::bad_input(&shown, e));
        }
    };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            let msg = format!("cannot read {shown}: {e}");
            report(&msg, None);
            return Err(usage_error(&msg));
        }
    };
    let Ok(text) = String::from_utf8(bytes.clone()) else {
        let msg = format!("{shown} is not UTF-8 text");
        report(&msg, None);
        return Err(usage_error(&msg));
    };
    match plan::load(&shown, &text) {
        Ok(p) => Ok((p, bytes, text)),
        Err(e) => {
            let msg = e.to_string();
            eprint!("{msg}");
            report(&msg, Some(&e));
            Err(ExitCode::from(2))
        }
    }
}

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

fn exit_for(verdict: Overall) -> ExitCode {
    ExitCode::from(match verdict {
        Overall::Certified => 0,
        Overall::Refuted => 1,
        Overall::Inconclusive => 3,
    })
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Verify(args) => verify_command(&args),
        Command::Merge { parts, plan, output } => merge_command(&plan, &parts, &output),
        Command::Simulate { plan, runs, seed, every, out, stop, slow, position_error } => {
            simulate_command(&plan, runs, seed, every, &out, &FaultFlags { stop, slow, position_error })
        }
        Command::Recheck { certificate, plan, root } => recheck_command(&certificate, &plan, root),
        Command::Ltl { formula, hoa, negate } => ltl_command(&formula, hoa, negate),
        Command::Schema { which } => schema_command(which),
        Command::Init { file } => init_command(&file),
        Command::Export { what: ExportKind::Promela { plan, team, formula } } => promela_command(&plan, team.as_deref(), &formula),
    }
}

fn verify_command(args: &VerifyArgs) -> ExitCode {
    let opts = match args.options() {
        Ok(o) => o,
        Err(e) => return usage_error(&e),
    };
    deliver(&args.plan, &args.output, move |_| Ok(opts))
}

/// The fault flags of `simulate`, as written.
struct FaultFlags {
    stop: Vec<String>,
    slow: Vec<String>,
    position_error: Vec<String>,
}

impl FaultFlags {
    /// The faults these flags name, or a usage error naming the bad one.
    fn faults(&self, world: &swarmcheck::simulation::World) -> Result<Vec<swarmcheck::simulation::closed_loop::Fault>, String> {
        use swarmcheck::simulation::closed_loop::Fault;
        let robot = |flag: &str, name: &str| {
            world.roster.robot_index(name).ok_or_else(|| {
                let names: Vec<&str> = world.roster.robots().iter().map(|r| r.name.as_str()).take(12).collect();
                format!(
                    "{flag}: no robot {name:?} in the plan (its robots: {}{})",
                    names.join(", "),
                    if world.num_robots() > 12 { ", ..." } else { "" }
                )
            })
        };
        let number = |flag: &str, text: &str, what: &str| -> Result<f64, String> {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .ok_or_else(|| format!("{flag}: {what} must be a non-negative number, found {text:?}"))
        };
        let mut out = Vec::new();
        for f in &self.stop {
            let parts: Vec<&str> = f.split(':').collect();
            let [name, from, until] = parts[..] else { return Err(format!("--stop takes ROBOT:FROM:UNTIL (seconds), found {f:?}")) };
            let (from, until) = (number("--stop", from, "FROM")?, number("--stop", until, "UNTIL")?);
            if until <= from {
                return Err(format!("--stop {f}: UNTIL must be after FROM"));
            }
            out.push(Fault::Stop { robot: robot("--stop", name)?, from, until });
        }
        for f in &self.slow {
            let Some((name, factor)) = f.split_once(':') else { return Err(format!("--slow takes GROUP:FACTOR, found {f:?}")) };
            let group = world.roster.group_index(name).ok_or_else(|| {
                let names: Vec<&str> = world.roster.groups().iter().map(|g| g.name.as_str()).collect();
                format!("--slow: no group {name:?} in the plan (its groups: {})", names.join(", "))
            })?;
            let factor = number("--slow", factor, "FACTOR")?;
            if !(factor > 0.0 && factor <= 10.0) {
                return Err(format!("--slow {f}: FACTOR must be in (0, 10]"));
            }
            out.push(Fault::Slow { group, factor });
        }
        for f in &self.position_error {
            let Some((name, size)) = f.split_once(':') else { return Err(format!("--position-error takes ROBOT:METRES, found {f:?}")) };
            out.push(Fault::PositionError { robot: robot("--position-error", name)?, size: number("--position-error", size, "METRES")? });
        }
        Ok(out)
    }
}

/// `simulate`: runs of the closed loop, each written as CSV and SVG as soon
/// as it ends, with a progress bar on a terminal; a line per run on standard output.
fn simulate_command(path: &Path, runs: usize, seed: u64, every: Option<usize>, out_root: &Path, flags: &FaultFlags) -> ExitCode {
    if runs == 0 || every == Some(0) {
        return usage_error("--runs and --every must be at least 1");
    }
    let quiet = OutputArgs {
        out: out_root.to_path_buf(),
        format: Format::Summary,
        no_write: false,
        verbose: false,
        junit: None,
        sarif: None,
        inconclusive_as: InconclusiveAs::Failure,
    };
    let (plan, _, _) = match read_plan_reporting(path, &quiet) {
        Ok(x) => x,
        Err(code) => return code,
    };
    // One row per robot and control period wrote megabytes per run of a
    // shipped plan; one every 0.1 s of simulated time is a few times less.
    let every = every.unwrap_or_else(|| ((0.1 / plan.controller.dt).ceil() as usize).max(1));
    let world = swarmcheck::simulation::World::new(&plan);
    let faults = match flags.faults(&world) {
        Ok(f) => f,
        Err(e) => return usage_error(&e),
    };
    let world = world.with_faults(faults);
    let dir = out_root.join("simulation").join(&plan.name);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return usage_error(&format!("cannot create {}: {e}", dir.display()));
    }
    let files = RunFiles::new(&dir, &plan, every, seed, runs);
    let report =
        swarmcheck::simulation::simulate_traced(world, seed, runs, &swarmcheck::limits::Budget::unlimited(), &|world, r, trace| {
            files.write(world, r, trace)
        });
    if let Some(e) = files.finish() {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let mut out = std::io::stdout().lock();
    for r in &report.runs {
        let failed = run_failures(&report.world, r);
        let min = r.teams.iter().map(|t| t.min_distance).fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            out,
            "run {}: {} steps ({:.1} s), closest approach {}, {}",
            r.run,
            r.steps,
            r.steps as f64 * report.world.compiled.dt,
            if min.is_finite() { format!("{min:.4} m") } else { "none".into() },
            if failed.is_empty() { "no failure".to_string() } else { failed.join("; ") }
        );
    }
    let _ = writeln!(out, "wrote {}/run-*.csv and run-*.svg", dir.display());
    ExitCode::SUCCESS
}

/// Writes each simulated run's CSV and SVG under `dir` as the run ends
/// (runs end in parallel), counting steps on a progress bar on a terminal
/// and keeping the last write error.
struct RunFiles<'a> {
    dir: &'a Path,
    plan: &'a plan::Plan,
    /// Write a CSV row every this many control periods.
    every: usize,
    seed: u64,
    steps: std::sync::atomic::AtomicU64,
    failed_write: std::sync::Mutex<Option<String>>,
    bar: Option<indicatif::ProgressBar>,
}

impl<'a> RunFiles<'a> {
    fn new(dir: &'a Path, plan: &'a plan::Plan, every: usize, seed: u64, runs: usize) -> RunFiles<'a> {
        let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
            let b = indicatif::ProgressBar::new(runs as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        let (steps, failed_write) = (std::sync::atomic::AtomicU64::new(0), std::sync::Mutex::new(None));
        RunFiles { dir, plan, every, seed, steps, failed_write, bar }
    }

    /// Writes run `r`'s files and advances the bar.
    fn write(
        &self,
        world: &swarmcheck::simulation::World,
        r: &swarmcheck::simulation::RunResult,
        trace: &swarmcheck::simulation::trace::Trace,
    ) {
        let (plan, seed) = (self.plan, self.seed);
        let name = |ext: &str| self.dir.join(format!("run-{}.{ext}", r.run));
        let csv = swarmcheck::simulation::trace::csv(world, plan, trace, self.every);
        let svg = swarmcheck::simulation::trace::svg(world, plan, trace, &format!("{}: run {} of seed {seed}", plan.name, r.run));
        for (file, text) in [(name("csv"), csv), (name("svg"), svg)] {
            if let Err(e) = std::fs::write(&file, text) {
                *self.failed_write.lock().unwrap_or_else(|p| p.into_inner()) = Some(format!("cannot write {}: {e}", file.display()));
            }
        }
        let total = self.steps.fetch_add(r.steps as u64, std::sync::atomic::Ordering::Relaxed) + r.steps as u64;
        if let Some(b) = &self.bar {
            b.inc(1);
            b.set_message(format!("{total} steps"));
        }
    }

    /// Clears the bar; the last write error, if any.
    fn finish(self) -> Option<String> {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
        self.failed_write.into_inner().unwrap_or_else(|p| p.into_inner())
    }
}

/// Run `r`'s failures, team by team and check by check, as `team/check at T s: detail`.
fn run_failures(world: &swarmcheck::simulation::World, r: &swarmcheck::simulation::RunResult) -> Vec<String> {
    let mut failed: Vec<String> = Vec::new();
    for (t, team) in r.teams.iter().enumerate() {
        for &check in swarmcheck::simulation::SimulationCheck::ALL {
            if let Some(f) = &team.failures[check.index()] {
                failed.push(format!(
                    "{}/{} at {:.2} s: {}",
                    world.roster.team(t).name,
                    check.name(),
                    f.step as f64 * world.compiled.dt,
                    f.detail
                ));
            }
        }
    }
    failed
}

/// `merge`: the shards' certificates, checked to be the parts of one run of
/// this plan, become that run's certificate and files.
fn merge_command(plan: &Path, parts: &[PathBuf], output: &OutputArgs) -> ExitCode {
    deliver(plan, output, |sha| {
        let mut read = Vec::new();
        for p in parts {
            let text = std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            let c: Certificate =
                serde_json::from_str(&text).map_err(|e| format!("{} is not a swarmcheck certificate: {e}", p.display()))?;
            read.push((p.display().to_string(), c));
        }
        let views: Vec<verify::shard::Part<'_>> = read.iter().map(|(name, c)| verify::shard::Part { name, certificate: c }).collect();
        verify::shard::merge(sha, &views)
    })
}

/// `--select`: every pattern is non-empty and some pattern matches an id the
/// plan gives (a misspelt pattern would otherwise run nothing and say little).
fn selection_reaches(plan: &swarmcheck::plan::Plan, opts: &Options) -> Result<(), String> {
    if opts.select.is_all() {
        return Ok(());
    }
    if opts.select.patterns().iter().any(|p| p.is_empty()) {
        return Err("--select takes non-empty patterns (a glob with `*` over the whole id, or a substring)".into());
    }
    let ids = swarmcheck::recheck::possible_ids(plan, &opts.families);
    if ids.iter().any(|id| opts.select.selects(id)) {
        return Ok(());
    }
    let some: Vec<String> = ids.iter().take(4).map(|id| id.to_string()).collect();
    Err(format!(
        "--select {} matches no obligation of this plan; its ids look like {} (`swarmcheck verify PLAN --verbose` lists them all)",
        opts.select.patterns().join(","),
        some.join(", ")
    ))
}

/// Reads the plan, asks `options_for` (given the plan's sha256) what to run,
/// runs it, writes the files and prints the summary; the exit status is the verdict's.
fn deliver(plan_path: &Path, args: &OutputArgs, options_for: impl FnOnce(&str) -> Result<Options, String>) -> ExitCode {
    let shown = plan_path.display().to_string();
    // The output folder must be usable before any work is done.
    if !args.no_write {
        if let Err(e) = std::fs::create_dir_all(&args.out) {
            return usage_error(&format!("cannot create the output folder {}: {e}", args.out.display()));
        }
        if std::fs::metadata(&args.out).is_ok_and(|m| m.permissions().readonly()) {
            return usage_error(&format!("the output folder {} is read-only", args.out.display()));
        }
    }
    let (plan, bytes, text) = match read_plan_reporting(plan_path, args) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let sha = format!("{:x}", Sha256::digest(&bytes));
    let opts = match options_for(&sha).and_then(|o| selection_reaches(&plan, &o).map(|()| o)) {
        Ok(o) => o,
        Err(e) => return usage_error(&e),
    };
    // The plan's plausibility warnings (likely unit mistakes) before any
    // work, so a user sees them while a long run goes (the summary repeats them).
    for w in &plan.warnings {
        eprintln!("warning: {w}");
    }
    let t0 = Instant::now();
    let v = verify_showing_progress(&plan, &sha, &opts);
    let total = t0.elapsed();
    if let Err(code) = write_outputs(args, &v, &plan, &shown, &text) {
        return code;
    }
    let mut out = std::io::stdout().lock();
    match args.format {
        Format::Json => {
            let _ = write!(out, "{}", output::certificate_json(&v.certificate));
        }
        Format::Summary => {
            let _ = writeln!(out, "swarmcheck {}: plan {} ({})", env!("CARGO_PKG_VERSION"), plan.name, shown);
            // Colour only on a terminal, and never with NO_COLOR set (no-color.org).
            let colour = std::io::IsTerminal::is_terminal(&std::io::stdout()) && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
            let written = (!args.no_write).then_some(args.out.as_path());
            print_summary(&mut out, &v.certificate, args.verbose, colour, written);
            let _ = writeln!(out, "timing:");
            for (f, d) in &v.timings {
                let _ = writeln!(out, "  {:<12} {:>9.3} s", f.name(), d.as_secs_f64());
            }
            if let Some(d) = v.remedy_time {
                let _ = writeln!(out, "  {:<12} {:>9.3} s", "remedies", d.as_secs_f64());
            }
            let _ = writeln!(out, "  {:<12} {:>9.3} s", "total", total.as_secs_f64());
            if !args.no_write {
                let _ = writeln!(out, "wrote {}/reports/{}/", args.out.display(), plan.name);
            }
        }
    }
    exit_for(v.certificate.verdict)
}

/// Runs the verification, on a terminal with a spinner on standard error
/// naming the families at work; elsewhere (a CI log, a pipe) one line per
/// family as it starts and as it ends, with counts.
fn verify_showing_progress(plan: &plan::Plan, sha: &str, opts: &Options) -> verify::Verification {
    let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.enable_steady_tick(std::time::Duration::from_millis(120));
        b
    });
    // The families at work (the barrier and simulation families run side by side).
    let mut running: Vec<String> = Vec::new();
    let v = verify::verify_with_progress(plan, sha, opts, &mut |event| match (&bar, event) {
        (Some(b), verify::Progress::Started(fam)) => {
            running.push(fam.to_string());
            b.set_message(format!("verifying {}: {}", plan.name, running.join(" and ")));
        }
        (Some(_), verify::Progress::Finished { family, .. }) => running.retain(|f| *f != family.to_string()),
        (Some(b), verify::Progress::RemediesStarted { .. }) => b.set_message(format!("verifying {}: simulating remedies", plan.name)),
        (Some(_), verify::Progress::RemediesFinished { .. }) => {}
        (None, event) => eprintln!("{}", progress_line(&plan.name, event)),
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    v
}

/// Writes the certificate, reports and files under the output root (unless
/// `--no-write`), then the JUnit and SARIF files asked for; the exit code of
/// the first that fails.
fn write_outputs(args: &OutputArgs, v: &verify::Verification, plan: &plan::Plan, shown: &str, text: &str) -> Result<(), ExitCode> {
    if !args.no_write {
        if let Err(e) = output::write(&args.out, &v.certificate, &v.files, plan) {
            eprintln!("error: cannot write outputs under {}: {e}", args.out.display());
            return Err(ExitCode::from(2));
        }
    }
    if let Some(j) = &args.junit {
        if let Err(e) = std::fs::write(j, swarmcheck::cert::junit::junit(&v.certificate, args.inconclusive_as)) {
            return Err(usage_error(&format!("cannot write {}: {e}", j.display())));
        }
    }
    if let Some(sf) = &args.sarif {
        if let Err(e) = std::fs::write(sf, swarmcheck::cert::sarif::sarif(&v.certificate, shown, text, args.inconclusive_as)) {
            return Err(usage_error(&format!("cannot write {}: {e}", sf.display())));
        }
    }
    Ok(())
}

/// One line of progress for a log: `swarmcheck: plan: barrier started` and
/// `swarmcheck: plan: barrier done in 12.3 s, 17 obligations (2 refuted, 1 inconclusive)`,
/// and the same for the remedy check after the families.
fn progress_line(plan: &str, event: verify::Progress) -> String {
    match event {
        verify::Progress::Started(fam) => format!("swarmcheck: {plan}: {fam} started"),
        verify::Progress::Finished { family, obligations, refuted, inconclusive, elapsed } => {
            let mut parts = Vec::new();
            if refuted > 0 {
                parts.push(format!("{refuted} refuted"));
            }
            if inconclusive > 0 {
                parts.push(format!("{inconclusive} inconclusive"));
            }
            let detail = if parts.is_empty() { String::new() } else { format!(" ({})", parts.join(", ")) };
            let noun = if obligations == 1 { "obligation" } else { "obligations" };
            format!("swarmcheck: {plan}: {family} done in {:.1} s, {obligations} {noun}{detail}", elapsed.as_secs_f64())
        }
        verify::Progress::RemediesStarted { causes } => {
            let noun = if causes == 1 { "cause" } else { "causes" };
            format!("swarmcheck: {plan}: remedies started for {causes} stall {noun} (plan changes simulated on the same seeds)")
        }
        verify::Progress::RemediesFinished { tried, working, elapsed } => {
            let noun = if tried == 1 { "change" } else { "changes" };
            format!("swarmcheck: {plan}: remedies done in {:.1} s, {tried} {noun} simulated, {working} that work", elapsed.as_secs_f64())
        }
    }
}

/// A verdict word, in colour when asked (green, red, yellow; plain otherwise).
fn painted(word: &str, colour: bool) -> String {
    let code = match word {
        "certified" | "holds" | "proved" | "statistical" => "32",
        "refuted" => "31",
        "inconclusive" => "33",
        _ => return word.to_string(),
    };
    if colour {
        format!("\x1b[{code}m{word}\x1b[0m")
    } else {
        word.to_string()
    }
}

/// The summary: the shard's scope, the root causes, the refuted and
/// inconclusive obligations with their reason (every one with `verbose`),
/// any internal contradiction, the tolerances, the verdict with the counts,
/// the findings and the warnings. `written` is the output root when files
/// were written (so a refuted obligation points at its file only when there is one).
fn print_summary(out: &mut impl Write, c: &Certificate, verbose: bool, colour: bool, written: Option<&Path>) {
    if let Some(line) = swarmcheck::cert::report::shard_line(c) {
        let _ = writeln!(out, "{line}");
    }
    print_root_causes(out, c);
    print_obligations(out, c, verbose, colour, written);
    for o in &c.obligations {
        if let (Verdict::Refuted, swarmcheck::cert::evidence::Evidence::Consistency(e)) = (o.verdict, &o.evidence) {
            let _ = writeln!(
                out,
                "INTERNAL ERROR: swarmcheck contradicts itself ({}): {}. The tool's proofs and its own closed loop disagree, so this certificate cannot be trusted; please report the plan.",
                o.id,
                e.contradictions.join("; ")
            );
        }
    }
    for line in c.tolerance_lines() {
        let _ = writeln!(out, "tolerances, {line}");
    }
    print_verdict(out, c, colour);
    for f in &c.findings {
        let word = f.verdict.as_str();
        let what = if matches!(
            f.evidence,
            swarmcheck::cert::evidence::Evidence::Coverage(_) | swarmcheck::cert::evidence::Evidence::DoorwayClear(_)
        ) {
            "finding"
        } else {
            "finding on the reference"
        };
        let _ = writeln!(out, "{what} (not part of the verdict): {word} {}", f.id);
    }
    for w in &c.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
}

/// The root causes, each with its remedy, where it is in the plan and the obligations it explains.
fn print_root_causes(out: &mut impl Write, c: &Certificate) {
    if c.root_causes.is_empty() {
        return;
    }
    let _ = writeln!(out, "root causes ({}; each explains the obligations listed under it):", c.root_causes.len());
    for (k, cause) in c.root_causes.iter().enumerate() {
        let _ = writeln!(out, "  {}. {}", k + 1, cause.summary);
        let _ = writeln!(out, "     remedy: {}", cause.remedy);
        let ids: Vec<String> = cause.explains.iter().map(|id| id.to_string()).collect();
        let _ = writeln!(out, "     at {} in the plan; explains {}; see {}", cause.plan_path, ids.join(", "), cause.docs);
    }
}

/// One line per refuted or inconclusive obligation (every one with
/// `verbose`) with its reason or file and its cause, then how many were left out.
fn print_obligations(out: &mut impl Write, c: &Certificate, verbose: bool, colour: bool, written: Option<&Path>) {
    let mut quiet = 0;
    for o in &c.obligations {
        if !verbose && !matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive) {
            quiet += 1;
            continue;
        }
        let extra = match (&o.reason, o.files.first()) {
            (Some(r), _) => format!(" ({})", r.message),
            (None, Some(f)) if o.verdict == Verdict::Refuted => match written {
                Some(root) if root == Path::new(".") => format!(" (see {f})"),
                Some(root) => format!(" (see {})", root.join(f).display()),
                None => " (--no-write: its files were not written)".to_string(),
            },
            _ => String::new(),
        };
        let word = o.verdict.as_str();
        let pad = " ".repeat(12usize.saturating_sub(word.len()));
        let cause = c.cause_of(&o.id).map(|(k, _)| format!(" [cause {k}]")).unwrap_or_default();
        let _ = writeln!(out, "  {}{pad} {}{extra}{cause}", painted(word, colour), o.id);
    }
    if quiet > 0 {
        let _ = writeln!(out, "  ... and {quiet} obligations that hold, are proved or are statistical (--verbose lists them)");
    }
}

/// The overall verdict with the count of each verdict.
fn print_verdict(out: &mut impl Write, c: &Certificate, colour: bool) {
    let counts = |w: Verdict| c.obligations.iter().filter(|o| o.verdict == w).count();
    let word = match c.verdict {
        Overall::Certified => "certified",
        Overall::Refuted => "refuted",
        Overall::Inconclusive => "inconclusive",
    };
    let _ = writeln!(
        out,
        "verdict: {} ({} holds, {} proved, {} statistical, {} refuted, {} inconclusive)",
        painted(word, colour),
        counts(Verdict::Holds),
        counts(Verdict::Proved),
        counts(Verdict::Statistical),
        counts(Verdict::Refuted),
        counts(Verdict::Inconclusive)
    );
}

fn recheck_command(certificate: &Path, plan_path: &Path, root: Option<PathBuf>) -> ExitCode {
    let (plan, bytes, _) = match read_plan(plan_path) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let text = match std::fs::read_to_string(certificate) {
        Ok(t) => t,
        Err(e) => return usage_error(&format!("cannot read {}: {e}", certificate.display())),
    };
    let cert: Certificate = match serde_json::from_str(&text) {
        Ok(c) => c,
        Err(e) => return usage_error(&format!("{} is not a swarmcheck certificate: {e}", certificate.display())),
    };
    let root = root.unwrap_or_else(|| {
        certificate.parent().and_then(|p| p.parent()).and_then(|p| p.parent()).map(PathBuf::from).unwrap_or_else(|| PathBuf::from("."))
    });
    let env = FsEnvironment { root };
    let report = swarmcheck::recheck::recheck(&cert, &plan, &bytes, &env);
    let mut out = std::io::stdout().lock();
    let mut failed = 0;
    for (what, c) in &report.items {
        let (tag, msg) = match c {
            RecheckOutcome::Confirmed(m) => ("confirmed", m),
            RecheckOutcome::NotRechecked(m) => ("not re-checked", m),
            RecheckOutcome::Failed(m) => {
                failed += 1;
                ("FAILED", m)
            }
        };
        let _ = writeln!(out, "  {tag:<15} {what}: {msg}");
    }
    if report.stands() {
        let _ = writeln!(out, "the certificate stands");
        ExitCode::SUCCESS
    } else {
        let _ = writeln!(out, "the certificate does not stand: {failed} check(s) failed");
        ExitCode::from(1)
    }
}

fn ltl_command(formula: &str, hoa: bool, negate: bool) -> ExitCode {
    let f = match swarmcheck::ltl::parse(formula) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: bad formula: {}", e.message);
            for line in swarmcheck::ltl::render_caret(formula, e.start, e.end).lines() {
                eprintln!("    {line}");
            }
            if let Some(h) = e.hint {
                eprintln!("  hint: {h}");
            }
            return ExitCode::from(2);
        }
    };
    let f = if negate { swarmcheck::ltl::negate(&f) } else { f };
    match swarmcheck::automata::ltl_to_tgba(&f) {
        Ok(a) => {
            let mut out = std::io::stdout().lock();
            if hoa {
                let _ = write!(out, "{}", swarmcheck::automata::to_hoa(&a, &f.to_string()));
            } else {
                let _ = writeln!(out, "{f}");
                let _ = writeln!(out, "states: {}, edges: {}, acceptance sets: {}", a.num_states(), a.num_edges(), a.num_acc);
            }
            ExitCode::SUCCESS
        }
        Err(e) => usage_error(&format!("cannot translate: {e}")),
    }
}

fn schema_command(which: SchemaKind) -> ExitCode {
    let text = match which {
        SchemaKind::Plan => swarmcheck::cert::schema::plan_schema(),
        SchemaKind::Certificate => swarmcheck::cert::schema::certificate_schema(),
    };
    let _ = write!(std::io::stdout().lock(), "{text}");
    ExitCode::SUCCESS
}

fn init_command(file: &Path) -> ExitCode {
    if file.exists() {
        return usage_error(&format!("{} already exists; give another file name or remove it", file.display()));
    }
    let name = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let text = swarmcheck::plan::starter::starter_plan(&name, &file.display().to_string());
    if let Err(e) = std::fs::write(file, &text) {
        return usage_error(&format!("cannot write {}: {e}", file.display()));
    }
    let _ = writeln!(
        std::io::stdout().lock(),
        "wrote {}: a starter plan (its `notes` explain each field); check it with `swarmcheck verify {}`",
        file.display(),
        file.display()
    );
    ExitCode::SUCCESS
}

fn promela_command(path: &Path, team: Option<&str>, formula: &str) -> ExitCode {
    let (plan, _, _) = match read_plan(path) {
        Ok(x) => x,
        Err(code) => return code,
    };
    match swarmcheck::check::promela::export_plan(&plan, team, formula) {
        Ok(text) => {
            let _ = write!(std::io::stdout().lock(), "{text}");
            ExitCode::SUCCESS
        }
        Err(msg) => usage_error(&msg),
    }
}
