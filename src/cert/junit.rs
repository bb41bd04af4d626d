//! JUnit XML: one test suite per family, one test case per obligation, so CI
//! dashboards show the audit. Refuted obligations are failures, inconclusive
//! ones are skipped with their reason.

use std::fmt::Write;

use super::model::{Certificate, Verdict};
use crate::verify::FAMILIES;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

pub fn junit(c: &Certificate) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let failures = c.obligations.iter().filter(|o| o.verdict == Verdict::Refuted).count();
    let _ = writeln!(s, "<testsuites name=\"swarmcheck {}\" tests=\"{}\" failures=\"{failures}\">", esc(&c.plan.name), c.obligations.len());
    for fam in FAMILIES {
        let obs: Vec<_> = c.obligations.iter().filter(|o| o.family == fam).collect();
        if obs.is_empty() {
            continue;
        }
        let f = obs.iter().filter(|o| o.verdict == Verdict::Refuted).count();
        let sk = obs.iter().filter(|o| o.verdict == Verdict::Inconclusive).count();
        let _ = writeln!(s, "  <testsuite name=\"{fam}\" tests=\"{}\" failures=\"{f}\" skipped=\"{sk}\">", obs.len());
        for o in obs {
            let _ = write!(s, "    <testcase classname=\"swarmcheck.{fam}\" name=\"{}\"", esc(&o.id));
            match o.verdict {
                Verdict::Refuted => {
                    let _ = writeln!(
                        s,
                        ">\n      <failure message=\"refuted: {}\">{}</failure>\n    </testcase>",
                        esc(&o.claim),
                        esc(&o.method.algorithm)
                    );
                }
                Verdict::Inconclusive => {
                    let _ = writeln!(
                        s,
                        ">\n      <skipped message=\"inconclusive: {}\"/>\n    </testcase>",
                        esc(o.reason.as_deref().unwrap_or(""))
                    );
                }
                _ => {
                    let _ = writeln!(s, "/>");
                }
            }
        }
        let _ = writeln!(s, "  </testsuite>");
    }
    s.push_str("</testsuites>\n");
    s
}
