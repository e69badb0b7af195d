//! `nhsim sweep` and `nhsim sweep-merge`: design studies run in parallel, one directory per
//! study, every finished case on disk as soon as it finishes.
//!
//! Layout of a study directory:
//! - `sweep.json`: the [`Manifest`] (scene hash, axes, shard), checked by `--resume` and merge;
//! - `cases/<id>/case.json`: the [`CaseRecord`] (written last: its presence means "done");
//! - `cases/<id>/summary.json`: the full run summary of an `ok` case (as `nhsim run` writes);
//! - `sweep.csv`, `recommendation.json`, `sweep.png`: built from the case records on disk.

use super::simulate;
use crate::cli::{PlantArg, SweepArgs, SweepMergeArgs};
use crate::output::{write_atomic, Interrupt, TraceWriter};
use crate::Failure;
use anyhow::{anyhow, Context};
use indicatif::{ProgressBar, ProgressStyle};
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::sweep::record::fnv1a_hex;
use nhsim_scenes::sweep::{
    recommend, table_csv, Axis, CaseMetrics, CaseRecord, Criteria, Manifest, Plan, Recommendation,
    Shard, Status,
};
use nhsim_scenes::{read_source, Scene, SceneSource};
use nhsim_sim::run::Observer;
use nhsim_viewer::{RerunLogger, Sink};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

fn input(e: impl std::fmt::Display) -> Failure {
    Failure::Input(anyhow!("{e}"))
}

/// One case's scene, validated.
fn case_scene(src: &SceneSource, plan: &Plan, index: usize) -> Result<Scene, String> {
    let text = plan.apply(&src.text, index).map_err(|e| e.to_string())?;
    let id = plan.case_id(index);
    Scene::parse(
        &format!("{} [case {id}]", src.name),
        &format!("{} (case {id}: {})", src.file, plan.describe(index)),
        &text,
    )
    .map_err(|e| e.to_string())
}

fn read_json<T: serde::de::DeserializeOwned>(p: &Path) -> anyhow::Result<T> {
    let s = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
    serde_json::from_str(&s).with_context(|| format!("{} is not a valid record", p.display()))
}

fn write_json<T: serde::Serialize>(p: &Path, v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v).expect("records serialise");
    write_atomic(p, s.as_bytes())
}

/// The finished record of case `index` in `dir`, if there is one for this plan.
fn finished(dir: &Path, plan: &Plan, index: usize) -> Option<CaseRecord> {
    let p = dir
        .join("cases")
        .join(plan.case_id(index))
        .join("case.json");
    let r: CaseRecord = read_json(&p).ok()?;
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
    if !(a.log_rate.is_finite() && a.log_rate > 0.0) {
        return Err(input(format!(
            "--log-rate: {} must be > 0 (allowed (0, ∞)) [Hz]",
            a.log_rate
        )));
    }
    let jobs = match a.jobs {
        Some(0) => return Err(input("--jobs: 0 is not allowed (allowed 1…)")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let plant_override = a.plant.map(|p| match p {
        PlantArg::Kinematic => PlantKind::Kinematic,
        PlantArg::Dynamic => PlantKind::Dynamic,
    });
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = src.name.trim_end_matches(".toml").replace(['\\', ':'], "_");
        PathBuf::from("out")
            .join("sweep")
            .join(stem.trim_start_matches(['/', '.']))
    });

    // Validate every case of this shard now: a study whose cases are all invalid does not run.
    let mine: Vec<usize> = (0..plan.len()).filter(|&i| shard.contains(i)).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Failure::Sim(anyhow!("cannot start {jobs} worker threads: {e}")))?;
    let invalid: Vec<(usize, String)> = pool.install(|| {
        mine.par_iter()
            .filter_map(|&i| case_scene(&src, &plan, i).err().map(|e| (i, e)))
            .collect()
    });
    if !mine.is_empty() && invalid.len() == mine.len() {
        return Err(input(format!(
            "every case is invalid, so nothing would run; case {}: {}",
            plan.case_id(invalid[0].0),
            invalid[0].1
        )));
    }
    if !invalid.is_empty() {
        eprintln!(
            "warning: {} of {} cases are invalid and are recorded as such; first, case {}: {}",
            invalid.len(),
            mine.len(),
            plan.case_id(invalid[0].0),
            invalid[0].1
        );
    }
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
    std::fs::create_dir_all(out.join("cases"))
        .with_context(|| format!("cannot create output directory {}", out.display()))
        .map_err(Failure::Input)?;
    let mpath = out.join("sweep.json");
    if mpath.exists() {
        let old: Manifest = read_json(&mpath).map_err(Failure::Input)?;
        if !old.same_study(&manifest) {
            return Err(input(format!(
                "{} holds a different study ({} with {}); use another --out or remove it",
                out.display(),
                old.scene,
                old.plan
                    .axes
                    .iter()
                    .map(|a| a.path.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    } else if a.resume {
        eprintln!(
            "note: --resume, but {} holds no study yet; running every case",
            out.display()
        );
    }
    write_json(&mpath, &manifest).map_err(Failure::Sim)?;

    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&i| !(a.resume && finished(&out, &plan, i).is_some()))
        .collect();
    let skipped = mine.len() - todo.len();
    eprintln!(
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

    let interrupt = Interrupt::install();
    let progress = Progress::new(todo.len());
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
        eprintln!(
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
    write_results(&out, &plan, &records, a.max_slip_fraction, !a.no_plot)?;
    Ok(())
}

/// Runs one case and writes its summary (and trace, recording). `Ok(None)`: interrupted.
fn run_case(
    src: &SceneSource,
    plan: &Plan,
    index: usize,
    plant_override: Option<PlantKind>,
    out: &Path,
    a: &SweepArgs,
) -> anyhow::Result<Option<CaseRecord>> {
    let id = plan.case_id(index);
    let dir = out.join("cases").join(&id);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut rec = CaseRecord {
        index,
        id: id.clone(),
        values: plan.values(index),
        status: Status::Ok,
        error: None,
        metrics: None,
    };
    let mut scene = match case_scene(src, plan, index) {
        Ok(s) => s,
        Err(e) => {
            rec.status = Status::Invalid;
            rec.error = Some(e);
            return Ok(Some(rec));
        }
    };
    if a.exact {
        super::make_exact(&mut scene);
    }
    let plant = plant_override.unwrap_or(scene.plant);
    let mut interrupt = Interrupt::install();
    let mut trace = if a.traces {
        let interval = match plant {
            PlantKind::Kinematic => 0.0,
            PlantKind::Dynamic => scene.trace_interval_s,
        };
        Some(TraceWriter::create(&dir.join("trace.csv"), interval)?)
    } else {
        None
    };
    let mut viewer = if a.rrd {
        let target = scene
            .arm
            .as_ref()
            .map(|x| x.target.theta().to_vec())
            .unwrap_or_default();
        Some(
            RerunLogger::new(
                &Sink::File(dir.join("recording.rrd")),
                a.log_rate,
                &scene.name,
                &target,
            )
            .map_err(|e| anyhow!("{e}"))?
            .0,
        )
    } else {
        None
    };
    let result = {
        let mut obs: Vec<&mut dyn Observer> = vec![&mut interrupt];
        if let Some(t) = trace.as_mut() {
            obs.push(t);
        }
        if let Some(v) = viewer.as_mut() {
            obs.push(v);
        }
        simulate(&scene, plant, &mut obs)
    };
    if let Some(t) = trace {
        t.finish()?;
    }
    if let Some(v) = &viewer {
        v.flush();
    }
    if interrupt.fired() {
        return Ok(None);
    }
    match result {
        Ok(summary) => {
            write_json(&dir.join("summary.json"), &summary)?;
            rec.metrics = Some(CaseMetrics::from_summary(&summary));
        }
        Err(Failure::Input(e)) => {
            rec.status = Status::Invalid;
            rec.error = Some(format!("{e:#}"));
        }
        Err(f) => {
            rec.status = Status::Failed;
            rec.error = Some(f.to_string());
        }
    }
    Ok(Some(rec))
}

/// A progress bar on a terminal, plain lines otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    done: AtomicUsize,
    start: Instant,
}

impl Progress {
    fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} cases, ETA {eta} {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self {
            bar,
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
        }
    }

    fn done(&self, plan: &Plan, r: &CaseRecord, wall_s: f64) {
        let n = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        let what = match (&r.status, &r.metrics) {
            (Status::Ok, Some(m)) => match &m.dynamic {
                Some(d) => format!(
                    "ok, E {:.3}°, gross slip {:.3}, shear margin {:.2}",
                    m.error_index_deg, d.max_gross_slip_fraction, d.min_shear_margin
                ),
                None => format!("ok, E {:.3}°", m.error_index_deg),
            },
            (s, _) => format!(
                "{}: {}",
                s.word(),
                r.error
                    .as_deref()
                    .unwrap_or("")
                    .lines()
                    .next()
                    .unwrap_or("")
            ),
        };
        let line = format!(
            "case {} {}: {what} ({wall_s:.1} s)",
            r.id,
            plan.describe(r.index)
        );
        match &self.bar {
            Some(b) => {
                b.inc(1);
                b.println(line);
            }
            None => {
                let el = self.start.elapsed().as_secs_f64();
                let eta = el / n as f64 * (self.total - n) as f64;
                eprintln!("[{n}/{}] {line}; ETA {}", self.total, hms(eta));
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn hms(s: f64) -> String {
    let s = s.round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// Writes sweep.csv, recommendation.json and sweep.png from `records`, and prints the outcome.
fn write_results(
    out: &Path,
    plan: &Plan,
    records: &[CaseRecord],
    max_slip_fraction: f64,
    plot: bool,
) -> Result<(), Failure> {
    let csv = table_csv(plan, records);
    write_atomic(&out.join("sweep.csv"), csv.as_bytes()).map_err(Failure::Sim)?;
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
    println!(
        "wrote     {}, {}{}",
        out.join("sweep.csv").display(),
        out.join("recommendation.json").display(),
        if drew {
            format!(", {}", png.display())
        } else {
            String::new()
        }
    );
    Ok(())
}

fn print_outcome(records: &[CaseRecord], rec: &Recommendation) {
    let count = |s: Status| records.iter().filter(|r| r.status == s).count();
    println!(
        "cases     {} ok, {} invalid, {} failed",
        count(Status::Ok),
        count(Status::Invalid),
        count(Status::Failed)
    );
    for r in records.iter().filter(|r| r.status != Status::Ok) {
        println!(
            "  case {} {}: {}",
            r.id,
            r.status.word(),
            r.error.as_deref().unwrap_or("")
        );
    }
    for g in &rec.groups {
        println!("          {}", g.reason);
    }
    println!("{}", rec.summary);
}

/// Merges shard directories into one study directory.
pub fn merge(a: SweepMergeArgs) -> Result<(), Failure> {
    let mut manifest: Option<Manifest> = None;
    let mut records: Vec<Option<CaseRecord>> = Vec::new();
    let mut sources: Vec<Option<PathBuf>> = Vec::new();
    for d in &a.dirs {
        let m: Manifest = read_json(&d.join("sweep.json"))
            .with_context(|| format!("{} is not a sweep output directory", d.display()))
            .map_err(Failure::Input)?;
        match &manifest {
            None => {
                records = vec![None; m.cases];
                sources = vec![None; m.cases];
                manifest = Some(m.clone());
            }
            Some(first) if !first.same_study(&m) => {
                return Err(input(format!(
                    "{} holds a different study from {} (scene, axes or criteria differ)",
                    d.display(),
                    a.dirs[0].display()
                )))
            }
            Some(_) => {}
        }
        let plan = &m.plan;
        for i in 0..m.cases {
            if let Some(r) = finished(d, plan, i) {
                if let Some(old) = &records[i] {
                    if *old != r {
                        return Err(input(format!(
                            "case {} differs between {} and {}",
                            r.id,
                            sources[i].as_ref().expect("set with the record").display(),
                            d.display()
                        )));
                    }
                    continue;
                }
                records[i] = Some(r);
                sources[i] = Some(d.clone());
            }
        }
    }
    let m = manifest.expect("at least one directory");
    let missing: Vec<String> = (0..m.cases)
        .filter(|&i| records[i].is_none())
        .map(|i| m.plan.case_id(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).map(|s| s.as_str()).collect();
        return Err(input(format!(
            "{} of {} cases are in none of the directories (missing shards, or unfinished: rerun them with --resume): {}{}",
            missing.len(),
            m.cases,
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )));
    }
    let out = &a.out;
    std::fs::create_dir_all(out.join("cases"))
        .with_context(|| format!("cannot create {}", out.display()))
        .map_err(Failure::Input)?;
    // The merged directory is a whole study: cases copied in, the manifest for all of it.
    for (i, r) in records.iter().enumerate() {
        let r = r.as_ref().expect("none missing");
        let from = sources[i].as_ref().expect("set").join("cases").join(&r.id);
        let to = out.join("cases").join(&r.id);
        if from == to {
            continue;
        }
        std::fs::create_dir_all(&to)
            .with_context(|| format!("cannot create {}", to.display()))
            .map_err(Failure::Sim)?;
        for e in std::fs::read_dir(&from)
            .with_context(|| format!("cannot read {}", from.display()))
            .map_err(Failure::Sim)?
        {
            let e = e.map_err(|e| Failure::Sim(e.into()))?;
            if e.file_name() == "case.json" {
                continue; // written last, below
            }
            std::fs::copy(e.path(), to.join(e.file_name()))
                .with_context(|| format!("cannot copy {}", e.path().display()))
                .map_err(Failure::Sim)?;
        }
        write_json(&to.join("case.json"), r).map_err(Failure::Sim)?;
    }
    let whole = Manifest {
        shard: Shard::ALL,
        ..m.clone()
    };
    write_json(&out.join("sweep.json"), &whole).map_err(Failure::Sim)?;
    let records: Vec<CaseRecord> = records.into_iter().flatten().collect();
    println!(
        "merged    {} cases of {} from {} directories",
        records.len(),
        m.scene,
        a.dirs.len()
    );
    write_results(out, &m.plan, &records, m.max_slip_fraction, !a.no_plot)
}
