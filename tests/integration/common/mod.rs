//! The integration tests' helper layer: load a spec or a plan built in the
//! test, run `verify` on it (into a temporary folder when files are needed),
//! find an obligation, and read its evidence by kind. Paths are relative to
//! the crate root (cargo runs integration tests there); nothing is written
//! into the work tree.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use sha2::{Digest, Sha256};
use swarmcheck::cert::evidence::Evidence;
use swarmcheck::cert::model::{Family, Obligation, Verdict};
use swarmcheck::plan::Plan;
use swarmcheck::verify::{verify, Options, Verification};

/// The path of a shipped spec, `specs/<name>.json`.
pub fn spec_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("specs").join(format!("{name}.json"))
}

/// The path of a test fixture, `tests/data/<rel>`.
/// The error the plan `text` (read as `name`) gets with the first `from`
/// replaced by `to`, as the user reads it.
pub fn load_error_with(name: &str, text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    match swarmcheck::plan::load(name, &text.replacen(from, to, 1)) {
        Ok(_) => panic!("{to} was accepted"),
        Err(e) => e.to_string(),
    }
}

pub fn data_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(rel)
}

/// Every spec plan's path, sorted.
pub fn spec_paths() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    v
}

/// A plan file's bytes and its validated plan.
pub fn load_file(path: &Path) -> (Vec<u8>, Plan) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let text = std::str::from_utf8(&bytes).expect("UTF-8");
    let plan = swarmcheck::plan::load(&path.display().to_string(), text).unwrap_or_else(|e| panic!("{e}"));
    (bytes, plan)
}

/// A plan written in the test (JSON text), validated.
pub fn plan_from(text: &str) -> Plan {
    swarmcheck::plan::load("test.json", text).unwrap_or_else(|e| panic!("{e}"))
}

/// The SHA-256 of a plan file's bytes, as the certificate states it.
pub fn sha256(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

/// Options running only `families`, otherwise the defaults.
pub fn only(families: &[Family]) -> Options {
    Options { families: families.to_vec(), ..Options::default() }
}

/// Verifies a plan with no file behind it (the hash is zeros).
pub fn verify_plan(plan: &Plan, opts: &Options) -> Verification {
    verify(plan, &"0".repeat(64), opts)
}

/// Verifies a plan file and writes every output into a fresh temporary
/// folder (each call its own, so a test may forge files in it).
///
/// The verification itself is shared by the tests of this binary: it is a
/// function of the file's path and bytes and of the options (determinism is
/// an invariant, `shipped_outputs` checks it on every spec), so the first
/// call computes it and the others reuse it. A run with a deadline is
/// never shared: what it reaches depends on the machine.
pub fn verify_into_temp(path: &Path, opts: &Options) -> (tempfile::TempDir, Plan, Vec<u8>, Verification) {
    type Key = (PathBuf, String, String);
    type Done = Arc<(Plan, Vec<u8>, Verification)>;
    static DONE: OnceLock<Mutex<BTreeMap<Key, Arc<OnceLock<Done>>>>> = OnceLock::new();
    let (bytes, plan) = load_file(path);
    let compute = || Arc::new((plan.clone(), bytes.clone(), verify(&plan, &sha256(&bytes), opts)));
    let done: Done = if opts.timeout.is_none() {
        let key = (path.to_path_buf(), sha256(&bytes), format!("{opts:?}"));
        // One slot per key, filled once: a second test asking for the same
        // run waits for the first instead of computing it again.
        let slot = DONE.get_or_init(Default::default).lock().unwrap().entry(key).or_default().clone();
        slot.get_or_init(compute).clone()
    } else {
        compute()
    };
    let (plan, bytes, v) = (done.0.clone(), done.1.clone(), done.2.clone());
    let dir = tempfile::tempdir().unwrap();
    swarmcheck::cert::output::write(dir.path(), &v.certificate, &v.files, &plan).unwrap();
    (dir, plan, bytes, v)
}

/// The obligation with this id (panics with the ids there are).
pub fn obligation<'a>(obs: &'a [Obligation], id: &str) -> &'a Obligation {
    obs.iter()
        .find(|o| o.id.to_string() == id)
        .unwrap_or_else(|| panic!("no obligation {id}: {:?}", obs.iter().map(|o| &o.id).collect::<Vec<_>>()))
}

pub fn verdict(obs: &[Obligation], id: &str) -> Verdict {
    obligation(obs, id).verdict
}

/// Reads an obligation's evidence as one kind: `evidence!(o, Lasso)`.
#[macro_export]
macro_rules! evidence {
    ($o:expr, $kind:ident) => {
        match &$o.evidence {
            swarmcheck::cert::evidence::Evidence::$kind(e) => e,
            other => panic!("{}: expected {} evidence, found {:?}", $o.id, stringify!($kind), other),
        }
    };
}

/// The evidence's kind word, as serialized.
pub fn kind(e: &Evidence) -> String {
    serde_json::to_value(e).unwrap()["kind"].as_str().unwrap().to_string()
}

/// Files under an output root and the z3 command-line tool, for `recheck`.
pub struct Env(pub PathBuf);

impl swarmcheck::recheck::RecheckIo for Env {
    fn read(&self, rel: &str) -> Option<String> {
        std::fs::read_to_string(self.0.join(rel)).ok()
    }
    fn z3(&self, script: &str) -> Result<String, String> {
        let f = self.0.join("recheck-query.smt2");
        std::fs::write(&f, script).map_err(|e| e.to_string())?;
        let out = std::process::Command::new("z3").arg("-smt2").arg(&f).output().map_err(|e| e.to_string())?;
        Ok(String::from_utf8_lossy(&out.stdout).lines().next().unwrap_or_default().to_string())
    }
}
