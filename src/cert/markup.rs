//! Escaping for the markup the renderings write: HTML text and attributes
//! (report.html, its SVG) and XML 1.0 (JUnit), one table of entities.

/// The entity for a character both HTML and XML must escape, if any.
fn entity(ch: char, apos: &'static str) -> Option<&'static str> {
    match ch {
        '&' => Some("&amp;"),
        '<' => Some("&lt;"),
        '>' => Some("&gt;"),
        '"' => Some("&quot;"),
        '\'' => Some(apos),
        _ => None,
    }
}

/// Escapes text for HTML character data and quoted attribute values.
pub fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match entity(ch, "&#39;") {
            Some(e) => out.push_str(e),
            None => out.push(ch),
        }
    }
    out
}

/// Escapes text for XML 1.0 attributes and character data; line breaks and
/// tabs as character references (so attribute values keep them); characters
/// XML 1.0 cannot carry at all (most C0 controls) become U+FFFD.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match (entity(ch, "&apos;"), ch) {
            (Some(e), _) => out.push_str(e),
            (None, '\n') => out.push_str("&#10;"),
            (None, '\r') => out.push_str("&#13;"),
            (None, '\t') => out.push_str("&#9;"),
            (None, c) if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            (None, c) => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_escape_the_five_and_xml_also_the_controls() {
        assert_eq!(html_escape("a<b & 'c' \"d\">"), "a&lt;b &amp; &#39;c&#39; &quot;d&quot;&gt;");
        assert_eq!(xml_escape("a<b & 'c'\n\u{1}"), "a&lt;b &amp; &apos;c&apos;&#10;\u{FFFD}");
        assert_eq!(html_escape("line\nbreak"), "line\nbreak");
    }
}
