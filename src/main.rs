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
        /// Do not write any file (print only).
        #[arg(long)]
        no_write: bool,
    },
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
        Command::Verify { plan: path, out, format, only, seed, samples, confidence, max_states, no_write } => {
            let families = if only.is_empty() { FAMILIES.iter().map(|s| s.to_string()).collect() } else { only };
            for f in &families {
                if !FAMILIES.contains(&f.as_str()) {
                    return usage_error(&format!("unknown family {f:?} in --only; the families are {}", FAMILIES.join(", ")));
                }
            }
            if !(confidence > 0.0 && confidence < 1.0) {
                return usage_error(&format!("--confidence must be strictly between 0 and 1, found {confidence}"));
            }
            let bytes = match std::fs::read(&path) {
                Ok(b) => b,
                Err(e) => return usage_error(&format!("cannot read {}: {e}", path.display())),
            };
            let Ok(text) = String::from_utf8(bytes.clone()) else {
                return usage_error(&format!("{} is not UTF-8 text", path.display()));
            };
            let shown = path.display().to_string();
            let plan = match plan::load(&shown, &text) {
                Ok(p) => p,
                Err(e) => {
                    eprint!("{e}");
                    return ExitCode::from(2);
                }
            };
            let sha = format!("{:x}", Sha256::digest(&bytes));
            let opts = Options { families, seed, samples, confidence, max_states };
            let t0 = Instant::now();
            let v = verify::verify(&plan, &sha, &opts);
            let total = t0.elapsed();
            if !no_write {
                if let Err(e) = output::write(&out, &v, &plan) {
                    eprintln!("error: cannot write outputs under {}: {e}", out.display());
                    return ExitCode::from(2);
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
    }
}
