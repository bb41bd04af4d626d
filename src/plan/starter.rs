//! The starter plan `swarmcheck init` writes: a small warehouse (dock, aisle,
//! shelf) with two groups that meet at a barrier, every field explained in
//! its `notes`, and a spec it satisfies, so that a new user starts from a
//! plan that verifies (`certified` at the default settings: a test runs it).

/// The starter plan's text, named `name` (a valid plan name, else
/// `starter`), whose notes tell the user to verify `file` (the path it is
/// written to, as the user gave it).
pub fn starter_plan(name: &str, file: &str) -> String {
    let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    let name = if valid { name } else { "starter" };
    // The path inside a JSON string: escaped as JSON writes it.
    let quoted = serde_json::to_string(file).unwrap_or_else(|_| "\"starter.json\"".into());
    include_str!("starter.json").replacen("\"name\": \"starter\"", &format!("\"name\": \"{name}\""), 1).replacen(
        "swarmcheck verify starter.json",
        &format!("swarmcheck verify {}", &quoted[1..quoted.len() - 1]),
        1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_starter_plan_loads_without_warnings_under_its_name() {
        let text = starter_plan("warehouse", "plans/warehouse.json");
        let plan = crate::plan::load("warehouse.json", &text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.name, "warehouse");
        assert!(plan.warnings.is_empty(), "{:?}", plan.warnings);
        assert!(
            text.contains("swarmcheck verify plans/warehouse.json") && !text.contains("starter.json"),
            "the notes name the file written"
        );
        // A path that needs escaping inside JSON still gives a plan.
        assert_eq!(crate::plan::load("x.json", &starter_plan("my plan", "my \"plan\".json")).unwrap().name, "starter");
    }
}
