//! The starter plan `swarmcheck init` writes: a small warehouse (dock, aisle,
//! shelf) with two groups that meet at a barrier, every field explained in
//! its `notes`, and a spec it satisfies, so that a new user starts from a
//! plan that verifies (`certified` at the default settings: a test runs it).

/// The starter plan's text, named `name` (a valid plan name, else `starter`).
pub fn starter_plan(name: &str) -> String {
    let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    let name = if valid { name } else { "starter" };
    include_str!("starter.json").replacen("\"name\": \"starter\"", &format!("\"name\": \"{name}\""), 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_starter_plan_loads_without_warnings_under_its_name() {
        let plan = crate::plan::load("warehouse.json", &starter_plan("warehouse")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.name, "warehouse");
        assert!(plan.warnings.is_empty(), "{:?}", plan.warnings);
        assert_eq!(crate::plan::load("x.json", &starter_plan("my plan")).unwrap().name, "starter");
    }
}
