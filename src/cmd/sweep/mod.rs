//! `nhsim sweep` and `nhsim sweep-merge`: design studies run in parallel, one directory per
//! study, every finished case on disk as soon as it finishes. The parts: [`case`] (one case's
//! scene, run and record), [`progress`], [`results`] (table, recommendation, plot) and
//! [`merge`].
//!
//! Layout of a study directory:
//! - `sweep.json`: the [`Manifest`] (scene hash, axes, shard), checked by `--resume` and merge;
//! - `cases/<id>/case.json`: the [`CaseRecord`] (written last: its presence means "done");
//! - `cases/<id>/summary.json`: the full run summary of an `ok` case (as `nhsim run` writes);
//! - `sweep.csv`, `recommendation.json`, `sweep.png`: built from the case records on disk.

mod case;
mod merge;
mod progress;
mod results;

pub use merge::merge;

use crate::cli::{PlantArg, SweepArgs};
use crate::output::{write_durable, Interrupt};
use crate::Failure;
use anyhow::{anyhow, Context};
use case::{case_scene, run_case};
use nhsim_scenes::read_source;
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::sweep::record::fnv1a_hex;
use nhsim_scenes::sweep::{Axis, CaseRecord, Manifest, Plan, Shard, Status};
use progress::Progress;
use rayon::prelude::*;
use results::write_results;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

pub(super) fn input(e: impl std::fmt::Display) -> Failure {
    Failure::Input(anyhow!("{e}"))
}

pub(super) fn read_json<T: serde::de::DeserializeOwned>(p: &Path) -> anyhow::Result<T> {
    let s = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
    serde_json::from_str(&s).with_context(|| format!("{} is not a valid record", p.display()))
}

pub(super) fn write_json<T: serde::Serialize>(p: &Path, v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v).expect("records serialise");
    write_durable(p, s.as_bytes())
}

/// Refuses `dir` when its `sweep.json` describes another study than `m` (scene, axes or
/// criteria): its cases would be mixed with this one's.
pub(super) fn refuse_another_study(dir: &Path, m: &Manifest) -> Result<(), Failure> {
    let path = dir.join("sweep.json");
    if !path.exists() {
        return Ok(());
    }
    let old: Manifest = read_json(&path).map_err(Failure::Input)?;
    if old.same_study(m) {
        return Ok(());
    }
    let axes: Vec<&str> = old.plan.axes.iter().map(|a| a.path.as_str()).collect();
    Err(input(format!(
        "{} holds a different study ({} with {}); use another --out or remove it",
        dir.display(),
        old.scene,
        axes.join(", ")
    )))
}

/// Where case `index` of `plan` keeps its record under study directory `dir`.
pub(super) fn record_path(dir: &Path, plan: &Plan, index: usize) -> std::path::PathBuf {
    dir.join("cases")
        .join(plan.case_id(index))
        .join("case.json")
}

/// The finished record of case `index` in `dir`, if there is one for this plan.
pub(super) fn finished(dir: &Path, plan: &Plan, index: usize) -> Option<CaseRecord> {
    let r: CaseRecord = read_json(&record_path(dir, plan, index)).ok()?;
    (r.index == index && r.values == plan.values(index)).then_some(r)
}

/// Runs the study.
pub fn main(a: SweepArgs) -> Result<(), Failure> {
    let src = read_source(&a.scene).map_err(input)?;
    let axes = a
        .set
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(input)?;
    let plan = Plan::new(axes).map_err(input)?;
    // A path the scene cannot take (no [rig] table, list index out of range) fails the same
    // way for every case: find it before anything runs.
    plan.apply(&src.text, 0)
        .map_err(|e| input(format!("{}: {e}", src.file)))?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(input)?,
        None => Shard::ALL,
    };
    if !(a.max_slip_fraction.is_finite() && (0.0..=1.0).contains(&a.max_slip_fraction)) {
        return Err(input(format!(
            "--max-slip-fraction: {} is outside the allowed range [0, 1]",
            a.max_slip_fraction
        )));
    }
    if a.log_rate.is_some() && !a.rrd {
        return Err(input(
            "--log-rate sets the recordings' logging rate: give it with --rrd",
        ));
    }
    if !(a.log_rate_hz().is_finite() && a.log_rate_hz() > 0.0) {
        return Err(input(format!(
            "--log-rate: {} Hz is outside the allowed range (0, ∞): a finite rate above 0",
            a.log_rate_hz()
        )));
    }
    // Each job is a thread running one case at a time: more than 1024 is a typo (10 000 of
    // them stalled the start), and more than the cases only idle.
    let jobs = match a.jobs {
        Some(0) => return Err(input("--jobs: 0 is not allowed (allowed 1…1024)")),
        Some(n) if n > 1024 => {
            return Err(input(format!(
                "--jobs: {n} is not allowed (allowed 1…1024)"
            )))
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let plant_override = a.plant.map(|p| match p {
        PlantArg::Kinematic => PlantKind::Kinematic,
        PlantArg::Dynamic => PlantKind::Dynamic,
    });
    if a.exact && plant_override == Some(PlantKind::Kinematic) {
        return Err(input(
            "--exact integrates the dynamic plant, and --plant kinematic runs the kinematic one: give one of them",
        ));
    }
    // A flag that sets what an axis sweeps would run every case the same under the axis's
    // labels.
    for axis in &plan.axes {
        let flag = match axis.path.as_str() {
            "simulation.plant" if a.plant.is_some() => "--plant",
            "dynamic.integrator" if a.exact => "--exact",
            _ => continue,
        };
        return Err(input(format!(
            "{flag} sets {} for every case, and --set {}=… sweeps it: give one of them",
            axis.path, axis.path
        )));
    }
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = src.name.trim_end_matches(".toml").replace(['\\', ':'], "_");
        PathBuf::from("out")
            .join("sweep")
            .join(stem.trim_start_matches(['/', '.']))
    });

    // Cases are validated as they run (each compiles its model): the study starts at once,
    // however many cases it has, and an invalid case is recorded as such.
    let mine: Vec<usize> = (0..plan.len()).filter(|&i| shard.contains(i)).collect();
    let jobs = jobs.min(mine.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Failure::Sim(anyhow!("cannot start {jobs} worker threads: {e}")))?;
    let plant_name = format!(
        "{}{}",
        plant_override.map(|p| p.name()).unwrap_or("scene"),
        if a.exact { " (exact)" } else { "" }
    );
    let manifest = Manifest {
        scene: src.name.clone(),
        scene_hash: fnv1a_hex(src.text.as_bytes()),
        plant: plant_name,
        plan: plan.clone(),
        cases: plan.len(),
        shard,
        max_slip_fraction: a.max_slip_fraction,
    };
    let mpath = out.join("sweep.json");
    refuse_another_study(&out, &manifest)?;
    // Finished cases are reused only under the study's own manifest: without one, a case
    // record with the same index and values may belong to another scene.
    let resume = a.resume && mpath.exists();
    if a.resume && !resume {
        note!(
            "note: --resume, but {} holds no study yet; running every case",
            out.display()
        );
    }
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&i| !(resume && finished(&out, &plan, i).is_some()))
        .collect();
    let skipped = mine.len() - todo.len();
    note!(
        "sweep {}: {} cases{} ({} axes), {} to run{}, {} jobs → {}",
        src.name,
        plan.len(),
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", shard {}/{} holds {}", shard.k, shard.n, mine.len())
        },
        plan.axes.len(),
        todo.len(),
        if skipped > 0 {
            format!(" ({skipped} already done)")
        } else {
            String::new()
        },
        jobs,
        out.display()
    );

    // A study whose every case is invalid does not start: find one that is valid (the first,
    // as a rule) before writing anything.
    let valid = |i: usize| -> Result<(), String> {
        let scene = case_scene(&src, &plan, i)?;
        match plant_override {
            Some(p) => scene.runs_on(p).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    };
    if !mine.is_empty() && !mine.iter().any(|&i| valid(i).is_ok()) {
        let e = valid(mine[0]).err().unwrap_or_default();
        return Err(input(format!(
            "every case is invalid, so nothing would run; case {}: {e}",
            plan.case_id(mine[0])
        )));
    }
    std::fs::create_dir_all(out.join("cases"))
        .with_context(|| format!("cannot create output directory {}", out.display()))
        .map_err(Failure::Input)?;
    write_json(&mpath, &manifest).map_err(Failure::Sim)?;
    // A run that does not resume runs every case of its slice again: an earlier run's records
    // go first, so that what the directory holds after an interruption is this run's.
    if !resume {
        for &i in &mine {
            let p = record_path(&out, &plan, i);
            if p.exists() {
                std::fs::remove_file(&p)
                    .with_context(|| format!("cannot replace {}", p.display()))
                    .map_err(Failure::Input)?;
            }
        }
    }

    let interrupt = Interrupt::install();
    let rig = toml::from_str::<toml::Table>(&src.text).is_ok_and(|t| t.contains_key("rig"));
    let progress = Progress::new(todo.len(), rig);
    let write_errors = Mutex::new(Vec::<String>::new());
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|&i| {
            if interrupt.fired() {
                return;
            }
            let started = Instant::now();
            match run_case(&src, &plan, i, plant_override, &out, &a) {
                Ok(Some(rec)) => {
                    let dir = out.join("cases").join(&rec.id);
                    if let Err(e) = write_json(&dir.join("case.json"), &rec) {
                        write_errors.lock().expect("lock").push(format!("{e:#}"));
                    }
                    progress.done(&plan, &rec, started.elapsed().as_secs_f64());
                }
                Ok(None) => {} // interrupted: not recorded, --resume runs it again
                Err(e) => write_errors.lock().expect("lock").push(format!("{e:#}")),
            }
        })
    });
    progress.finish();
    let errs = write_errors.into_inner().expect("lock");
    if let Some(e) = errs.first() {
        return Err(Failure::Sim(anyhow!("could not write a case's files: {e}")));
    }
    if interrupt.fired() {
        let done = mine
            .iter()
            .filter(|&&i| finished(&out, &plan, i).is_some())
            .count();
        note!(
            "interrupted: {done} of {} cases are finished and kept in {}; rerun with --resume to run the rest",
            mine.len(),
            out.join("cases").display()
        );
        std::process::exit(130);
    }
    let records: Vec<CaseRecord> = mine
        .iter()
        .filter_map(|&i| finished(&out, &plan, i))
        .collect();
    write_results(
        &out,
        &plan,
        &records,
        a.max_slip_fraction,
        !a.no_plot,
        shard,
    )?;
    // Failed and invalid cases are results of a study; a study in which none ran to its end
    // has none to show.
    let ok = records.iter().filter(|r| r.status == Status::Ok).count();
    if ok == 0 && !records.is_empty() {
        return Err(Failure::Sim(anyhow!(
            "no case ran to its end ({} failed, {} invalid): see {}",
            records
                .iter()
                .filter(|r| r.status == Status::Failed)
                .count(),
            records
                .iter()
                .filter(|r| r.status == Status::Invalid)
                .count(),
            out.join("sweep.csv").display()
        )));
    }
    Ok(())
}
