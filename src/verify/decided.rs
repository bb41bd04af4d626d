//! A claim of the barrier family decided (by z3 or in closed form) but
//! not yet an obligation, so that `symbolic::settle` can still complete it
//! from the sampled evidence and the verdict is computed once, when the
//! obligation is built. `symbolic` and `deployed` both make them.

use crate::cert::evidence::Evidence;
use crate::cert::model::{Method, Obligation, ObligationId, Status};

/// A decided symbolic claim before it becomes an obligation: what
/// `symbolic::settle` may still complete from the sampled obligations, so that the
/// verdict is computed once, when the obligation is built.
pub struct Decided {
    pub(super) id: ObligationId,
    pub(super) claim: String,
    pub(super) status: Status,
    pub(super) method: Method,
    pub(super) evidence: Evidence,
    pub(super) files: Vec<String>,
    pub(super) plan_path: Option<String>,
}

impl Decided {
    pub(super) fn new(
        id: ObligationId,
        claim: String,
        status: Status,
        method: Method,
        evidence: Evidence,
        plan_path: Option<String>,
    ) -> Decided {
        Decided { id, claim, status, method, evidence, files: Vec::new(), plan_path }
    }

    /// The obligation, its verdict computed now from the status.
    pub(super) fn into_obligation(self) -> Obligation {
        let ob = Obligation::new(self.id, self.claim, self.status, self.method, self.evidence).with_files(self.files);
        match self.plan_path {
            Some(p) => ob.with_plan_path(p),
            None => ob,
        }
    }
}
