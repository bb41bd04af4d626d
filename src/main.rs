//! The swarmcheck command line: flags, running, exit codes. The only place
//! that prints or exits. Exit status: 0 certified, 1 refuted, 2 bad input or
//! usage, 3 inconclusive (certificate-format.md).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use sha2::{Digest, Sha256};

use swarmcheck::cert::model::{Overall, Verdict};
use swarmcheck::cert::output;
use swarmcheck::plan;
use swarmcheck::recheck::Check;
use swarmcheck::verify::{self, Options, FAMILIES};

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

#[derive(Subcommand)]
enum Command {
    /// Verify a plan and write its certificate, report, proofs and counterexamples.
    Verify {
        /// The plan file (JSON, plan-format version 1).
        plan: PathBuf,
        /// Output root: writes reports/<plan>/, proofs/<plan>/ and counterexamples/<plan>/ below it.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// What to print on standard output.
        #[arg(long, value_enum, default_value_t = Format::Summary)]
        format: Format,
        /// Run only these families (comma separated): geometry, temporal, sync, barrier, simulation.
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Seed for all randomness; the same plan and seed give the same bytes.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Configurations sampled per team by the statistical barrier checks.
        #[arg(long, default_value_t = 100_000)]
        samples: u64,
        /// Confidence of the statistical bounds, in (0, 1).
        #[arg(long, default_value_t = 0.99)]
        confidence: f64,
        /// Global states explored per temporal check before the verdict becomes inconclusive.
        #[arg(long, default_value_t = 5_000_000)]
        max_states: u64,
        /// Randomized closed-loop runs of the simulation family.
        #[arg(long, default_value_t = swarmcheck::simulation::DEFAULT_RUNS)]
        runs: usize,
        /// Do not write any file (print only).
        #[arg(long)]
        no_write: bool,
        /// Also write a JUnit XML file (one test case per obligation) for CI dashboards.
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
        /// Also write a SARIF 2.1.0 file locating refuted obligations in the plan file.
        #[arg(long, value_name = "FILE")]
        sarif: Option<PathBuf>,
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
        /// The team to export (default: the first); `--all` exports every team's groups together.
        #[arg(long)]
        team: Option<String>,
        /// Which formula to put in the `ltl` block: `swarm/K` (the K-th conjunct), `robot/K`, `spec/K`.
        #[arg(long, default_value = "swarm/1")]
        formula: String,
    },
}

/// Files and z3 for the re-checker: files below the output root, z3 as a process.
struct FsEnvironment {
    root: PathBuf,
}

impl swarmcheck::recheck::Environment for FsEnvironment {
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
fn read_plan(path: &PathBuf) -> Result<(plan::Plan, Vec<u8>, String), ExitCode> {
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

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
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
        Command::Verify { plan: path, out, format, only, seed, samples, confidence, max_states, runs, no_write, junit, sarif } => {
            let families = if only.is_empty() { FAMILIES.iter().map(|s| s.to_string()).collect() } else { only };
            for f in &families {
                if !FAMILIES.contains(&f.as_str()) {
                    return usage_error(&format!("unknown family {f:?} in --only; the families are {}", FAMILIES.join(", ")));
                }
            }
            if !(confidence > 0.0 && confidence < 1.0) {
                return usage_error(&format!("--confidence must be strictly between 0 and 1, found {confidence}"));
            }
            let shown = path.display().to_string();
            let (plan, bytes, text) = match read_plan(&path) {
                Ok(x) => x,
                Err(code) => return code,
            };
            let sha = format!("{:x}", Sha256::digest(&bytes));
            let opts = Options { families, seed, samples, confidence, max_states, simulation_runs: runs };
            let t0 = Instant::now();
            // A spinner on standard error, only on a terminal (never in CI logs or pipes).
            let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
                let b = indicatif::ProgressBar::new_spinner();
                b.enable_steady_tick(std::time::Duration::from_millis(120));
                b
            });
            let v = verify::verify_with_progress(&plan, &sha, &opts, &mut |fam| {
                if let Some(b) = &bar {
                    b.set_message(format!("verifying {}: {fam}", plan.name));
                }
            });
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            let total = t0.elapsed();
            if !no_write {
                if let Err(e) = output::write(&out, &v, &plan) {
                    eprintln!("error: cannot write outputs under {}: {e}", out.display());
                    return ExitCode::from(2);
                }
            }
            if let Some(j) = &junit {
                if let Err(e) = std::fs::write(j, swarmcheck::cert::junit::junit(&v.certificate)) {
                    return usage_error(&format!("cannot write {}: {e}", j.display()));
                }
            }
            if let Some(sf) = &sarif {
                if let Err(e) = std::fs::write(sf, swarmcheck::cert::sarif::sarif(&v.certificate, &shown, &text)) {
                    return usage_error(&format!("cannot write {}: {e}", sf.display()));
                }
            }
            match format {
                Format::Json => print!("{}", output::certificate_json(&v.certificate)),
                Format::Summary => {
                    println!("swarmcheck {}: plan {} ({})", env!("CARGO_PKG_VERSION"), plan.name, shown);
                    for o in &v.certificate.obligations {
                        let extra = o.reason.as_deref().map(|r| format!(" ({r})")).unwrap_or_default();
                        println!("  {:<12} {}{}", o.verdict.as_str(), o.id, extra);
                    }
                    if !v.not_run.is_empty() {
                        println!("  not run (not built yet in this version): {}", v.not_run.join(", "));
                    }
                    println!("timing:");
                    for (f, d) in &v.timings {
                        println!("  {:<12} {:>9.3} s", f, d.as_secs_f64());
                    }
                    println!("  {:<12} {:>9.3} s", "total", total.as_secs_f64());
                    let counts = |w: Verdict| v.certificate.obligations.iter().filter(|o| o.verdict == w).count();
                    println!(
                        "verdict: {:?} ({} holds, {} proved, {} statistical, {} refuted, {} inconclusive)",
                        v.certificate.verdict,
                        counts(Verdict::Holds),
                        counts(Verdict::Proved),
                        counts(Verdict::Statistical),
                        counts(Verdict::Refuted),
                        counts(Verdict::Inconclusive)
                    );
                    if !no_write {
                        println!("wrote {}/reports/{}/", out.display(), plan.name);
                    }
                }
            }
            ExitCode::from(match v.certificate.verdict {
                Overall::Certified => 0,
                Overall::Refuted => 1,
                Overall::Inconclusive => 3,
            })
        }
        Command::Recheck { certificate, plan: plan_path, root } => {
            let (plan, bytes, _) = match read_plan(&plan_path) {
                Ok(x) => x,
                Err(code) => return code,
            };
            let text = match std::fs::read_to_string(&certificate) {
                Ok(t) => t,
                Err(e) => return usage_error(&format!("cannot read {}: {e}", certificate.display())),
            };
            let cert: swarmcheck::cert::model::Certificate = match serde_json::from_str(&text) {
                Ok(c) => c,
                Err(e) => return usage_error(&format!("{} is not a swarmcheck certificate: {e}", certificate.display())),
            };
            let root = root.unwrap_or_else(|| {
                certificate
                    .parent()
                    .and_then(|p| p.parent())
                    .and_then(|p| p.parent())
                    .map(PathBuf::from)
                    .unwrap_or_else(|| PathBuf::from("."))
            });
            let env = FsEnvironment { root };
            let report = swarmcheck::recheck::recheck(&cert, &plan, &bytes, &env);
            let mut failed = 0;
            for (what, c) in &report.items {
                let (tag, msg) = match c {
                    Check::Confirmed(m) => ("confirmed", m),
                    Check::NotRechecked(m) => ("not re-checked", m),
                    Check::Failed(m) => {
                        failed += 1;
                        ("FAILED", m)
                    }
                };
                println!("  {tag:<15} {what}: {msg}");
            }
            if report.stands() {
                println!("the certificate stands");
                ExitCode::SUCCESS
            } else {
                println!("the certificate does not stand: {failed} check(s) failed");
                ExitCode::from(1)
            }
        }
        Command::Ltl { formula, hoa, negate } => {
            let f = match swarmcheck::ltl::parse(&formula) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("error: bad formula: {}", e.message);
                    for line in swarmcheck::ltl::render_caret(&formula, e.start, e.end).lines() {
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
                    if hoa {
                        print!("{}", swarmcheck::automata::to_hoa(&a, &f.to_string()));
                    } else {
                        println!("{f}");
                        println!("states: {}, edges: {}, acceptance sets: {}", a.num_states(), a.num_edges(), a.num_acc);
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => usage_error(&format!("cannot translate: {e}")),
            }
        }
        Command::Schema { which } => {
            print!(
                "{}",
                match which {
                    SchemaKind::Plan => swarmcheck::cert::schema::PLAN,
                    SchemaKind::Certificate => swarmcheck::cert::schema::CERTIFICATE,
                }
            );
            ExitCode::SUCCESS
        }
        Command::Export { what: ExportKind::Promela { plan: path, team, formula } } => {
            let (plan, _, _) = match read_plan(&path) {
                Ok(x) => x,
                Err(code) => return code,
            };
            match swarmcheck::check::promela::export_plan(&plan, team.as_deref(), &formula) {
                Ok(text) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(msg) => usage_error(&msg),
            }
        }
    }
}
