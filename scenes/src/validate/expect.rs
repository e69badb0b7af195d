//! The `[expect]` table: which summary metrics `nhsim check` judges, and how.

use super::Validator;
use crate::error::SceneError;
use crate::scene::{Check, Expectation};
use crate::schema::ExpectSpec;
use nhsim_sim::run::metrics::RunSummary;
use std::collections::BTreeMap;

/// The checks of an `[expect]` table.
/// What a rig's summary holds but does not measure: it holds α and has no target, so these
/// read 0 (or the held α) whatever the gear does, and a check on them could not fail.
const NOT_MEASURED_ON_A_RIG: &[&str] = &[
    "error_index_deg",
    "final_theta_deg",
    "target_theta_deg",
    "final_phi_rad",
    "max_abs_u1",
    "max_abs_theta_deg",
];

/// The checks of an `[expect]` table (`rig`: the scene is a test rig).
pub(crate) fn expectations(
    raw: &BTreeMap<String, ExpectSpec>,
    rig: bool,
    v: &Validator,
) -> Result<Vec<Expectation>, SceneError> {
    let mut expect = Vec::new();
    for (metric, e) in raw {
        let f = format!("expect.{metric}");
        // The metric is one key, dots and brackets included: locate it whole.
        let relocate = |mut e: SceneError| {
            let at = v.err_key("expect", metric, "");
            (e.line, e.column) = (at.line, at.column);
            e
        };
        let base = metric.split(['[', '.']).next().unwrap_or("");
        if !RunSummary::METRICS.contains(&base) {
            return Err(v.err_key(
                "expect",
                metric,
                format!(
                    "unknown metric `{metric}`; known: {}",
                    RunSummary::METRICS.join(", ")
                ),
            ));
        }
        crate::metric::check_path(metric).map_err(|why| v.err_key("expect", metric, why))?;
        if rig && NOT_MEASURED_ON_A_RIG.contains(&base) {
            return Err(v.err_key(
                "expect",
                metric,
                format!("a rig holds α and has no target: `{base}` is not measured on it (check `dynamic.rig.ratio_error`, the contacts or the motors)"),
            ));
        }
        let check = match (e.value, e.tol, e.max, e.min) {
            (Some(value), Some(tol), None, None) => {
                v.range(
                    &format!("{f}.value"),
                    value,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    true,
                )
                .map_err(relocate)?;
                v.range(&format!("{f}.tol"), tol, 0.0, f64::INFINITY, true)
                    .map_err(relocate)?;
                Check::Near { value, tol }
            }
            (None, None, Some(b), None) => {
                v.range(
                    &format!("{f}.max"),
                    b,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    true,
                )
                .map_err(relocate)?;
                Check::AtMost(b)
            }
            (None, None, None, Some(b)) => {
                v.range(
                    &format!("{f}.min"),
                    b,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    true,
                )
                .map_err(relocate)?;
                Check::AtLeast(b)
            }
            _ => {
                return Err(v.err_key(
                    "expect",
                    metric,
                    "must be `{ value = …, tol = … }`, `{ max = … }` or `{ min = … }`",
                ))
            }
        };
        expect.push(Expectation {
            metric: metric.clone(),
            check,
        });
    }
    Ok(expect)
}
