//! A study's results: the table, the recommendation and the plot, built from the case records on
//! disk, and what is printed of them.

use super::write_json;
use crate::output::write_durable;
use crate::Failure;
use anyhow::anyhow;
use nhsim_scenes::sweep::{
    recommend, table_csv, CaseRecord, Criteria, Plan, Recommendation, Shard, Status,
};
use std::path::Path;

/// Writes sweep.csv, recommendation.json and sweep.png from `records`, and prints the outcome.
/// A shard writes only its slice of the table: a recommendation made from a slice of the cases
/// would not be the study's, so it is left to `nhsim sweep-merge`.
pub(super) fn write_results(
    out: &Path,
    plan: &Plan,
    records: &[CaseRecord],
    max_slip_fraction: f64,
    plot: bool,
    shard: Shard,
) -> Result<(), Failure> {
    let csv = table_csv(plan, records);
    write_durable(&out.join("sweep.csv"), csv.as_bytes()).map_err(Failure::Sim)?;
    if shard != Shard::ALL {
        print_counts(records);
        say!(
            "shard     {}/{}: {} of {} cases; no recommendation from a slice of the study — merge the shards with `nhsim sweep-merge` for it",
            shard.k,
            shard.n,
            records.len(),
            plan.len()
        );
        say!("wrote     {}", out.join("sweep.csv").display());
        return Ok(());
    }
    let rec = recommend(plan, records, Criteria { max_slip_fraction });
    write_json(&out.join("recommendation.json"), &rec).map_err(Failure::Sim)?;
    let png = out.join("sweep.png");
    let drew = if plot {
        crate::plot::draw_sweep(&png, plan, records, &rec)
            .map_err(|e| Failure::Sim(anyhow!("{e:#}")))?
    } else {
        false
    };
    print_outcome(records, &rec);
    say!(
        "wrote     {}, {}{}",
        out.join("sweep.csv").display(),
        out.join("recommendation.json").display(),
        if drew {
            format!(", {}", png.display())
        } else {
            String::new()
        }
    );
    if plot && !drew {
        say!("no plot: no swept axis is numeric (sweep.png draws the figures against one)");
    }
    Ok(())
}

fn print_outcome(records: &[CaseRecord], rec: &Recommendation) {
    print_counts(records);
    for g in &rec.groups {
        say!("          {}", g.reason);
    }
    say!("{}", rec.summary);
}

fn print_counts(records: &[CaseRecord]) {
    let count = |s: Status| records.iter().filter(|r| r.status == s).count();
    say!(
        "cases     {} ok, {} invalid, {} failed",
        count(Status::Ok),
        count(Status::Invalid),
        count(Status::Failed)
    );
    for r in records.iter().filter(|r| r.status != Status::Ok) {
        say!(
            "  case {} {}: {}",
            r.id,
            r.status.word(),
            r.error.as_deref().unwrap_or("")
        );
    }
}
