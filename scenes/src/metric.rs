//! Metrics of a run summary by path, as `[expect]` entries name them: `error_index_deg`,
//! `final_theta_deg[1]`, `dynamic.rig.ratio_error`, `dynamic.gears[0].contacts[2].slip_fraction`.

use nhsim_sim::run::metrics::RunSummary;
use serde_json::Value;

/// Where a path leads in a summary's JSON form, or the deepest part it reached and the value
/// there. With `first`, every index reads as 0 (the template's lists hold one element).
fn walk<'v>(root: &'v Value, path: &str, first: bool) -> Result<&'v Value, (String, &'v Value)> {
    let mut v = root;
    let mut reached = String::new();
    for part in path.split('.') {
        let (key, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        v = v.get(key).ok_or_else(|| (reached.clone(), v))?;
        reached += if reached.is_empty() { "" } else { "." };
        reached += key;
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            let i = idx.trim_end_matches(']').parse::<usize>().ok();
            let i = if first { i.map(|_| 0) } else { i };
            v = i
                .and_then(|i| v.get(i))
                .ok_or_else(|| (reached.clone(), v))?;
            reached += &format!("[{idx}");
        }
    }
    Ok(v)
}

/// The number at `path` in `summary` (booleans read as 1 and 0); `None` where the summary has
/// no number there (an index past a list's end, an optional part this run did not report).
pub fn metric(summary: &RunSummary, path: &str) -> Option<f64> {
    let root = serde_json::to_value(summary).ok()?;
    match walk(&root, path, false).ok()? {
        Value::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
        other => other.as_f64(),
    }
}

/// Whether some run's summary can hold a number at `path`, and if not, why: checked against
/// [`RunSummary::template`], with any index standing for the lists' first element.
pub fn check_path(path: &str) -> Result<(), String> {
    let root = serde_json::to_value(RunSummary::template()).expect("the template serialises");
    let fields = |v: &Value| match v {
        Value::Object(m) => m.keys().cloned().collect::<Vec<_>>().join(", "),
        Value::Array(_) => "a list: give an index, `[0]`".to_string(),
        _ => "no fields: it is a number".to_string(),
    };
    match walk(&root, path, true) {
        Ok(Value::Number(_) | Value::Bool(_)) => Ok(()),
        Ok(v) => Err(format!("`{path}` is not a number; it holds {}", fields(v))),
        Err((reached, _)) if reached.is_empty() => Err(format!("`{path}`: unknown metric")),
        Err((reached, Value::Array(_))) => Err(format!(
            "`{path}`: `{reached}` is a list: its index is a whole number, `[0]`"
        )),
        Err((reached, at)) => Err(format!(
            "`{path}`: `{reached}` has no such field or index; it holds {}",
            fields(at)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_a_run_can_report_pass_and_typos_past_the_first_part_do_not() {
        for ok in [
            "error_index_deg",
            "final_theta_deg[2]",
            "dynamic.rig.ratio_error",
            "dynamic.gears[3].contacts[4].first_gross_slip_s",
            "dynamic.shear_exceeded",
            "planned.duration_s",
            "dilation.clock_s",
        ] {
            assert_eq!(check_path(ok), Ok(()), "{ok}");
        }
        let typo = check_path("dynamic.rig.ratio_eror").unwrap_err();
        assert!(
            typo.contains("`dynamic.rig` has no such field") && typo.contains("ratio_error"),
            "{typo}"
        );
        let deep = check_path("dynamic.gears[0].contacts[1].slip_fractoin").unwrap_err();
        assert!(
            deep.contains("`dynamic.gears[0].contacts[1]` has no such field"),
            "{deep}"
        );
        let table = check_path("dynamic.rig").unwrap_err();
        assert!(
            table.contains("not a number") && table.contains("alpha_deg"),
            "{table}"
        );
        let list = check_path("dynamic.gears").unwrap_err();
        assert!(list.contains("give an index"), "{list}");
        assert!(check_path("final_theta_deg[x]").is_err());
    }
}
