//! Writes a verification to an output root: `reports/<plan>/` (certificate
//! and report), `proofs/<plan>/` and `counterexamples/<plan>/`. The plan's
//! three folders are emptied first so no stale file survives a run. The only
//! module besides the binary that touches the file system for writing.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use super::evidence::BarrierCounterexample;
use super::model::{Certificate, OutputFile};
use super::report;
use crate::plan::Plan;

/// The certificate as written: pretty JSON, keys in schema order, a final newline.
pub fn certificate_json(c: &Certificate) -> String {
    let mut s = serde_json::to_string_pretty(c).expect("a certificate always serializes");
    s.push('\n');
    s
}

/// Every file of a verification (the certificate, its reports, and the
/// `files` beside it) with its path relative to the output root.
pub fn rendered_files(certificate: &Certificate, files: &[OutputFile], plan: &Plan) -> Vec<(String, String)> {
    let name = &plan.name;
    let mut out = vec![
        (format!("reports/{name}/certificate.json"), certificate_json(certificate)),
        (format!("reports/{name}/report.md"), report::markdown(certificate, plan)),
        (
            format!("reports/{name}/report.html"),
            report::html_with(certificate, plan, &barrier_counterexamples(files), &run_drawings(files)),
        ),
    ];
    out.extend(files.iter().map(|f| (f.path.clone(), f.contents.clone())));
    out.sort();
    out
}

/// The barrier counterexample files among `files`, parsed (for the report's drawings).
fn barrier_counterexamples(files: &[OutputFile]) -> Vec<(String, BarrierCounterexample)> {
    files
        .iter()
        .filter(|f| f.path.starts_with("counterexamples/") && f.path.contains("/barrier-"))
        .filter_map(|f| serde_json::from_str(&f.contents).ok().map(|d| (f.path.clone(), d)))
        .collect()
}

/// The drawings of simulated runs among `files` (inlined in report.html).
fn run_drawings(files: &[OutputFile]) -> Vec<(String, String)> {
    files
        .iter()
        .filter(|f| f.path.starts_with("counterexamples/") && f.path.ends_with(".svg"))
        .map(|f| (f.path.clone(), f.contents.clone()))
        .collect()
}

pub fn write(root: &Path, certificate: &Certificate, files: &[OutputFile], plan: &Plan) -> io::Result<Vec<PathBuf>> {
    for dir in ["reports", "proofs", "counterexamples"] {
        let d = root.join(dir).join(&plan.name);
        if d.exists() {
            fs::remove_dir_all(&d)?;
        }
    }
    let mut written = Vec::new();
    for (rel, contents) in rendered_files(certificate, files, plan) {
        let p = root.join(&rel);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent)?;
        }
        fs::write(&p, contents)?;
        written.push(p);
    }
    Ok(written)
}
