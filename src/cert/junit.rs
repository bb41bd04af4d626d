//! JUnit XML for CI dashboards: one `<testsuite>` per family (in the
//! certificate's order), one `<testcase classname="swarmcheck.<family>"
//! name="<id>">` per obligation. Refuted obligations carry a `<failure>`
//! (type `refuted`) with the claim and a short account of the evidence;
//! inconclusive ones, which do not certify the plan either, a `<failure>` of
//! type `inconclusive` with the reason, or, for teams that ask for it
//! ([`InconclusiveAs::Skipped`]), a `<skipped>` (which dashboards show as
//! passing). Follows the de-facto schema read by Jenkins,
//! GitLab and the common JUnit reporters (`testsuites`/`testsuite`/`testcase`).
//!
//! Edge: renders a certificate only; no I/O, no time stamps or durations.

use std::fmt::Write;

use super::markup::xml_escape;
use super::model::{Certificate, Family, Obligation, Verdict};

/// How JUnit and SARIF report an inconclusive obligation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum InconclusiveAs {
    /// A failure of its own type (JUnit `<failure type="inconclusive">`, SARIF level `error`): not certified is not passed.
    #[default]
    Failure,
    /// Skipped (JUnit `<skipped>`, SARIF level `warning`), as some teams want.
    Skipped,
}

pub fn junit(c: &Certificate, inconclusive: InconclusiveAs) -> String {
    let mut families: Vec<Family> = Vec::new();
    for o in &c.obligations {
        if !families.contains(&o.family) {
            families.push(o.family);
        }
    }
    let count = |f: &dyn Fn(Verdict) -> bool, fam: Option<Family>| {
        c.obligations.iter().filter(|o| fam.is_none_or(|x| o.family == x) && f(o.verdict)).count()
    };
    let as_failure = inconclusive == InconclusiveAs::Failure;
    let failed = |v: Verdict| v == Verdict::Refuted || (as_failure && v == Verdict::Inconclusive);
    let skipped = |v: Verdict| !as_failure && v == Verdict::Inconclusive;
    let any = |_: Verdict| true;
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuites name=\"swarmcheck {}\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"{}\">",
        xml_escape(&c.plan.name),
        count(&any, None),
        count(&failed, None),
        count(&skipped, None)
    );
    // The causes once, before the families: a suite without test cases whose properties state them.
    let causes = c.root_causes.iter().enumerate().map(|(k, cause)| {
        let value = format!("{} Remedy: {} (plan: {}; {})", cause.summary, cause.remedy, cause.plan_path, cause.docs);
        (format!("cause {} ({})", k + 1, cause.kind), value)
    });
    property_suite(&mut s, "root-causes", causes.collect());
    let tolerances = c.tolerance_lines().into_iter().enumerate().map(|(k, line)| (format!("tolerances {}", k + 1), line));
    property_suite(&mut s, "tolerances", tolerances.collect());
    for fam in families {
        let _ = writeln!(
            s,
            "  <testsuite name=\"swarmcheck.{}\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"{}\">",
            fam,
            count(&any, Some(fam)),
            count(&failed, Some(fam)),
            count(&skipped, Some(fam))
        );
        for o in c.obligations.iter().filter(|o| o.family == fam) {
            testcase(&mut s, c, o, as_failure);
        }
        s.push_str("  </testsuite>\n");
    }
    s.push_str("</testsuites>\n");
    s
}

/// A suite without test cases named `swarmcheck.<name>` whose properties
/// are `props` (name, value; the value escaped), nothing when there are none.
fn property_suite(s: &mut String, name: &str, props: Vec<(String, String)>) {
    if props.is_empty() {
        return;
    }
    let _ = writeln!(s, "  <testsuite name=\"swarmcheck.{name}\" tests=\"0\" failures=\"0\" errors=\"0\" skipped=\"0\">\n    <properties>");
    for (name, value) in &props {
        let _ = writeln!(s, "      <property name=\"{name}\" value=\"{}\"/>", xml_escape(value));
    }
    s.push_str("    </properties>\n  </testsuite>\n");
}

/// One obligation's `<testcase>`: a failure when refuted (or inconclusive
/// counted as failing, `as_failure`), skipped when inconclusive otherwise,
/// the verdict and claim as output when it passed.
fn testcase(s: &mut String, c: &Certificate, o: &Obligation, as_failure: bool) {
    let open = format!("    <testcase classname=\"swarmcheck.{}\" name=\"{}\"", o.family, xml_escape(&o.id.to_string()));
    let cause = c.cause_of(&o.id).map(|(k, cause)| format!("cause {k}: {} Remedy: {}\n", cause.summary, cause.remedy)).unwrap_or_default();
    match o.verdict {
        Verdict::Refuted => {
            let _ = writeln!(
                s,
                "{open}>\n      <failure message=\"{}\" type=\"refuted\">{}</failure>\n    </testcase>",
                xml_escape(&format!("refuted: {}", o.claim)),
                xml_escape(&format!("{cause}claim: {}\n{}", o.claim, super::report::evidence_summary(o)))
            );
        }
        Verdict::Inconclusive => {
            let reason = o.reason.as_ref().map_or_else(|| "inconclusive".to_string(), |r| r.message.clone());
            if as_failure {
                let _ = writeln!(
                    s,
                    "{open}>\n      <failure message=\"{}\" type=\"inconclusive\">{}</failure>\n    </testcase>",
                    xml_escape(&format!("inconclusive: {reason}")),
                    xml_escape(&format!("{cause}claim: {}\nnot established: {reason}", o.claim))
                );
            } else {
                let _ = writeln!(s, "{open}>\n      <skipped message=\"{}\"/>\n    </testcase>", xml_escape(&format!("{cause}{reason}")));
            }
        }
        v => {
            let _ = writeln!(
                s,
                "{open}>\n      <system-out>{}</system-out>\n    </testcase>",
                xml_escape(&format!("{}: {}", v.as_str(), o.claim))
            );
        }
    }
}

/// JUnit for a plan that could not be read or is not valid: one failing
/// test case naming the error, so a CI dashboard shows it.
pub fn bad_input(plan_file: &str, message: &str) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(s, "<testsuites name=\"swarmcheck {}\" tests=\"1\" failures=\"1\" errors=\"0\" skipped=\"0\">", xml_escape(plan_file));
    let _ = writeln!(s, "  <testsuite name=\"swarmcheck.input\" tests=\"1\" failures=\"1\" errors=\"0\" skipped=\"0\">");
    let _ = writeln!(
        s,
        "    <testcase classname=\"swarmcheck.input\" name=\"plan\">\n      <failure message=\"{}\" type=\"bad-input\">{}</failure>\n    </testcase>",
        xml_escape(message.lines().next().unwrap_or("bad input")),
        xml_escape(message)
    );
    s.push_str("  </testsuite>\n</testsuites>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cert::report::tests::{cert, full_cert, spec, SPECS};

    /// A small well-formedness check: tags nest and close, attribute values
    /// are quoted, every `&` starts a known entity, and no `<` or `>` appears
    /// unescaped in text or attribute values. Returns the element names in
    /// document order.
    fn well_formed(xml: &str) -> Result<Vec<String>, String> {
        let body = xml.strip_prefix("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n").ok_or("no XML declaration")?;
        let mut stack: Vec<String> = Vec::new();
        let mut seen = Vec::new();
        let mut rest = body;
        let check_text = |t: &str| -> Result<(), String> {
            if t.contains('>') {
                return Err(format!("raw > in {t:?}"));
            }
            let mut r = t;
            while let Some(i) = r.find('&') {
                r = &r[i + 1..];
                let end = r.find(';').ok_or("unterminated entity")?;
                let ent = &r[..end];
                let ok = matches!(ent, "amp" | "lt" | "gt" | "quot" | "apos")
                    || ent.strip_prefix('#').is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
                if !ok {
                    return Err(format!("bad entity &{ent};"));
                }
            }
            Ok(())
        };
        while let Some(lt) = rest.find('<') {
            check_text(&rest[..lt])?;
            let gt = rest[lt..].find('>').ok_or("unclosed tag")? + lt;
            let tag = &rest[lt + 1..gt];
            rest = &rest[gt + 1..];
            if let Some(name) = tag.strip_prefix('/') {
                match stack.pop() {
                    Some(open) if open == name => {}
                    other => return Err(format!("</{name}> closes {other:?}")),
                }
                continue;
            }
            let self_closing = tag.ends_with('/');
            let tag = tag.trim_end_matches('/');
            let name = tag.split_whitespace().next().ok_or("empty tag")?.to_string();
            // Attributes: name="value" pairs.
            let mut attrs = tag[name.len()..].trim();
            while !attrs.is_empty() {
                let eq = attrs.find("=\"").ok_or(format!("attribute without quoted value in <{name}>"))?;
                let close = attrs[eq + 2..].find('"').ok_or("unterminated attribute")? + eq + 2;
                let value = &attrs[eq + 2..close];
                if value.contains('<') {
                    return Err("raw < in attribute".into());
                }
                check_text(value)?;
                attrs = attrs[close + 1..].trim_start();
            }
            seen.push(name.clone());
            if !self_closing {
                stack.push(name);
            }
        }
        check_text(rest.trim())?;
        if stack.is_empty() {
            Ok(seen)
        } else {
            Err(format!("unclosed {stack:?}"))
        }
    }

    #[test]
    fn checker_rejects_broken_xml() {
        let d = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
        assert!(well_formed(&format!("{d}<a><b></a></b>")).is_err());
        assert!(well_formed(&format!("{d}<a x=\"1 & 2\"/>")).is_err());
        assert!(well_formed(&format!("{d}<a>")).is_err());
        assert!(well_formed(&format!("{d}<a x=\"&lt;\">&amp;</a>")).is_ok());
    }

    #[test]
    fn one_testcase_per_obligation_with_failures_and_skips() {
        for name in SPECS {
            let (_, plan) = spec(name);
            let c = full_cert(&plan);
            let x = junit(&c, InconclusiveAs::Skipped);
            let tags = well_formed(&x).unwrap_or_else(|e| panic!("{name}: {e}\n{x}"));
            let n = |t: &str| tags.iter().filter(|s| *s == t).count();
            assert_eq!(n("testcase"), c.obligations.len());
            assert_eq!(n("failure"), c.obligations.iter().filter(|o| o.verdict == Verdict::Refuted).count());
            assert_eq!(n("skipped"), 2);
            // By default an inconclusive obligation fails its test case: not certified is not passed.
            let d = junit(&c, InconclusiveAs::Failure);
            let dt = well_formed(&d).unwrap_or_else(|e| panic!("{name}: {e}\n{d}"));
            assert_eq!(dt.iter().filter(|t| *t == "skipped").count(), 0);
            assert_eq!(dt.iter().filter(|t| *t == "failure").count(), n("failure") + 2);
            assert!(d.contains("<failure message=\"inconclusive: state limit 5000000 reached\" type=\"inconclusive\">"), "{d}");
            assert!(d.contains("tests=\"5\" failures=\"3\" errors=\"0\" skipped=\"0\""), "{d}");
            assert_eq!(n("testsuite"), 5, "temporal, barrier, geometry, sync, simulation: {tags:?}");
            assert_eq!(n("testsuites"), 1);
            assert!(x.contains("<testcase classname=\"swarmcheck.sync\" name=\"sync/swarm/deadlock\">"));
            assert!(x.contains("<skipped message=\"state limit 5000000 reached\"/>"));
            assert!(x.contains("tests=\"5\" failures=\"1\" errors=\"0\" skipped=\"2\""));
        }
    }

    #[test]
    fn families_group_in_order_and_text_is_escaped() {
        let mut c = cert("sample-temporal.json", "a&b");
        c.obligations[0].claim = "G !(A & <B>) \"q\" 'r'\u{1}".into();
        let x = junit(&c, InconclusiveAs::Failure);
        let tags = well_formed(&x).unwrap_or_else(|e| panic!("{e}\n{x}"));
        assert_eq!(tags.iter().filter(|t| *t == "testsuite").count(), 2);
        assert!(x.contains("name=\"swarmcheck a&amp;b\""));
        assert!(x.contains("message=\"refuted: G !(A &amp; &lt;B&gt;) &quot;q&quot; &apos;r&apos;\u{FFFD}\""));
        assert!(x.find("swarmcheck.temporal").unwrap_or(usize::MAX) < x.find("swarmcheck.barrier").unwrap_or(0));
        // The failure body names the step that breaks the claim and the repair.
        let real = junit(&cert("sample-temporal.json", "paper-example-1"), InconclusiveAs::Failure);
        assert!(real.contains("At step 1"));
        assert!(real.contains("Suggested repair: add a synchronization point: T11 waits in G (the 5th state of its loop)."));
    }

    #[test]
    fn bad_input_is_one_well_formed_failing_case() {
        let x = bad_input("p<1>.json", "error: p.json:3:5: bad & worse\n  hint: fix it");
        let names = well_formed(&x).expect("well formed");
        assert_eq!(names.iter().filter(|n| *n == "testcase").count(), 1);
        assert!(x.contains("failures=\"1\"") && x.contains("bad &amp; worse") && x.contains("p&lt;1&gt;.json"));
    }
}
