//! Design studies through the CLI: the recommended preload against the friction limit,
//! determinism across --jobs and shards, failed and invalid cases, bad --set, interrupt and
//! --resume.

use assert_cmd::Command;
use serde_json::Value as Json;
use std::path::{Path, PathBuf};

fn nhsim() -> Command {
    Command::cargo_bin("nhsim").unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> Json {
    serde_json::from_str(&read(p)).unwrap()
}

/// Rows of sweep.csv as (header → cell) maps.
fn rows(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = read(&dir.join("sweep.csv"));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            // No quoted cells in these studies except the error column, which is last.
            let cells: Vec<&str> = l.splitn(head.len(), ',').collect();
            head.iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{k} = `{}` is not a number", row[k]))
}

/// gear/rig-loaded holds 0.02 N·m on OW₁. Coulomb: OW₁ can transmit μ N_OW₁ r_O, and its
/// normal force is ≈ 0.75 of the preload under this load (the gear's geometry and the wedge:
/// 37 N at 50 N), so below 0.02 / (0.1 · 0.01 · 0.75) ≈ 27 N it must slip grossly and the
/// ratio collapses; well above it the ratio holds to creep (< 0.5 %). The recommendation is the
/// first swept value that holds: 30 N is one step above gross slip (0.4 % creep), so 30 or
/// 40 N.
#[test]
fn preload_study_recommends_the_smallest_preload_that_holds_the_load() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let a = nhsim()
        .args([
            "sweep",
            "gear/rig-loaded",
            "--set",
            "gear.preload_n=10:70:10",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    // A rig has no target: each case's progress line gives its ratio error, not an error index.
    let stderr = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    let done: Vec<&str> = stderr.lines().filter(|l| l.contains(": ok, ")).collect();
    assert_eq!(done.len(), 7, "{stderr}");
    assert!(
        done.iter()
            .all(|l| l.contains("ok, ratio error ") && !l.contains(" E ")),
        "{stderr}"
    );
    let r = json(&out.join("recommendation.json"));
    let chosen = r["groups"][0]["recommended"]["value"].as_f64().unwrap();
    assert!(chosen == 30.0 || chosen == 40.0, "recommended {chosen} N");
    assert!(stdout.contains(&format!("recommended dynamic.preload_n = {chosen} N")));
    let limit_n = 0.02 / (0.1 * 0.01 * 0.75);
    for row in rows(&out) {
        assert_eq!(row["status"], "ok");
        let p = num(&row, "dynamic.preload_n");
        let slip = num(&row, "max_gross_slip_fraction");
        let ratio = num(&row, "rig_ratio_error");
        if p < limit_n {
            assert!(
                slip > 0.5 && ratio.abs() > 0.5,
                "{p} N: slip {slip}, ratio {ratio}"
            );
        }
        if p >= chosen {
            assert!(slip <= 0.001, "{p} N: slip {slip}");
            assert!(num(&row, "min_shear_margin") >= 1.0);
        }
        if p >= 40.0 {
            assert!(ratio.abs() < 5e-3, "{p} N: ratio error {ratio}");
        }
        assert!(
            (num(&row, "max_normal_force_n") / p - 1.0).abs() < 0.3,
            "{p} N"
        );
    }
    // Shear margin falls as the preload rises (τ_max ∝ p₀ ∝ N^{1/3}).
    let m: Vec<f64> = rows(&out)
        .iter()
        .map(|r| num(r, "min_shear_margin"))
        .collect();
    assert!(m.windows(2).all(|w| w[1] < w[0]), "{m:?}");
    let cases = std::fs::read_dir(out.join("cases")).unwrap().count();
    assert_eq!(cases, 7);
    assert!(out.join("cases/0003/summary.json").is_file());
    let png = std::fs::read(out.join("sweep.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn nothing_qualifies_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    nhsim()
        .args([
            "sweep",
            "gear/rig-loaded",
            "--set",
            "dynamic.preload_n=10,20",
            "--no-plot",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicates::str::contains(
            "no recommended dynamic.preload_n",
        ));
    let r = json(&out.join("recommendation.json"));
    assert!(r["groups"][0]["recommended"].is_null());
    let reason = r["groups"][0]["reason"].as_str().unwrap();
    assert!(reason.contains("10…20 N slips"), "{reason}");
}

fn study(out: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    nhsim()
        .args([
            "sweep",
            "gear/rig-loaded",
            "--set",
            "dynamic.preload_n=20,40",
            "--set",
            "rig.alpha_deg=0,45",
            "--no-plot",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .assert()
        .success()
}

fn strip_wall(mut j: Json) -> Json {
    let o = j.as_object_mut().unwrap();
    o.remove("wall_s");
    o.remove("real_time_factor");
    j
}

#[test]
fn results_are_identical_whatever_the_jobs_and_shards() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| -> PathBuf { dir.path().join(n) };
    study(&d("one"), &["--jobs", "1"]);
    study(&d("two"), &["--jobs", "2"]);
    let shard1 = nhsim()
        .args([
            "sweep",
            "gear/rig-loaded",
            "--set",
            "dynamic.preload_n=20,40",
            "--set",
            "rig.alpha_deg=0,45",
            "--no-plot",
            "--out",
        ])
        .arg(d("s1"))
        .args(["--shard", "1/3", "--jobs", "1"])
        .assert()
        .success();
    let said = String::from_utf8(shard1.get_output().stdout.clone()).unwrap();
    assert!(
        said.contains("no recommendation from a slice") && said.contains("sweep-merge"),
        "{said}"
    );
    study(&d("s2"), &["--shard", "2/3", "--jobs", "2"]);
    study(&d("s3"), &["--shard", "3/3"]);
    // A shard holds cases i with i mod 3 = k − 1.
    let ids = |p: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(p.join("cases"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(ids(&d("s1")), ["0000", "0003"]);
    assert_eq!(ids(&d("s2")), ["0001"]);
    // A shard's slice of the cases makes no recommendation: that is the merged study's.
    assert!(!d("s1").join("recommendation.json").exists());
    // Merging two of three shards is an error that names the missing case.
    nhsim()
        .arg("sweep-merge")
        .arg(d("s1"))
        .arg(d("s2"))
        .arg("--out")
        .arg(d("bad"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("0002"));
    nhsim()
        .arg("sweep-merge")
        .arg(d("s1"))
        .arg(d("s2"))
        .arg(d("s3"))
        .args(["--no-plot", "--out"])
        .arg(d("merged"))
        .assert()
        .success();
    let table = read(&d("one").join("sweep.csv"));
    assert_eq!(table.lines().count(), 5);
    for other in ["two", "merged"] {
        assert_eq!(table, read(&d(other).join("sweep.csv")), "{other}");
        assert_eq!(
            read(&d("one").join("recommendation.json")),
            read(&d(other).join("recommendation.json")),
            "{other}"
        );
    }
    for id in ["0000", "0001", "0002", "0003"] {
        let s = |n: &str| strip_wall(json(&d(n).join("cases").join(id).join("summary.json")));
        assert_eq!(s("one"), s("two"), "case {id}");
        assert_eq!(s("one"), s("merged"), "case {id}");
    }
    // A study directory refuses a different study.
    nhsim()
        .args([
            "sweep",
            "gear/rig-loaded",
            "--set",
            "dynamic.preload_n=30",
            "--out",
        ])
        .arg(d("one"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("holds a different study"));
    // A corrupt record is named as such, not counted as a missing shard.
    let case = std::fs::read_dir(d("one").join("cases"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path()
        .join("case.json");
    std::fs::write(&case, "{ not json").unwrap();
    let a = nhsim()
        .arg("sweep-merge")
        .arg(d("one"))
        .args(["--no-plot", "--out"])
        .arg(d("c"))
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("case.json") && err.contains("is not this study's record"),
        "{err}"
    );
}

#[test]
fn failed_and_invalid_cases_are_recorded_and_the_study_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    // dt = 2e-4 s is far past the reference integrator's explicit limit: the ball is ejected.
    nhsim()
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.integrator=exact",
            "--set",
            "dynamic.dt_s=1e-5,2e-4",
            "--no-plot",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let r = rows(&out);
    assert_eq!(r[0]["status"], "ok");
    assert_eq!(r[1]["status"], "failed");
    assert!(r[1]["error"].contains("ball"), "{}", r[1]["error"]);
    assert!(r[1]["error"].contains("t ="), "{}", r[1]["error"]);
    assert!(r[1]["error_index_deg"].is_empty());
    let case = json(&out.join("cases/0001/case.json"));
    assert_eq!(case["status"], "failed");
    assert!(!out.join("cases/0001/summary.json").exists());

    // A study in which no case runs to its end writes its table and exits 3.
    let out = dir.path().join("f");
    let a = nhsim()
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.integrator=exact",
            "--set",
            "dynamic.dt_s=2e-4",
            "--no-plot",
            "--out",
        ])
        .arg(&out)
        .assert()
        .code(3);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("no case ran to its end (1 failed"), "{err}");
    assert_eq!(rows(&out)[0]["status"], "failed");

    // 250 N is above the allowable 191 N: that case's scene is invalid, the other runs.
    let out = dir.path().join("v");
    let a = nhsim()
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.preload_n=50,250",
            "--no-plot",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let said = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(said.contains("1 ok, 1 invalid, 0 failed"), "{said}");
    let r = rows(&out);
    assert_eq!(r[0]["status"], "ok");
    assert_eq!(r[1]["status"], "invalid");
    assert!(
        r[1]["error"].contains("dynamic.preload_n"),
        "{}",
        r[1]["error"]
    );
    assert!(r[1]["error"].contains("rig.toml"), "{}", r[1]["error"]);
}

/// Runs `nhsim sweep ARGS` expecting exit 2 before any case: stderr must contain each needle.
fn refused(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let a = nhsim()
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(!out.join("cases").exists(), "cases ran for {args:?}");
}

#[test]
fn bad_set_is_refused_before_any_case_runs() {
    // 10 000 worker threads stalled the start with no output.
    refused(
        &[
            "gear/rig",
            "--set",
            "dynamic.preload_n=10,20",
            "--jobs",
            "10000",
        ],
        &["--jobs", "allowed 1…1024"],
    );
    // Options that would do nothing: a recording's rate without a recording, the exact
    // integrator on the kinematic plant.
    refused(
        &["gear/rig", "--set", "dynamic.mu=0.1", "--log-rate", "5"],
        &["--log-rate", "--rrd"],
    );
    refused(
        &[
            "paper/sim1",
            "--set",
            "target.phi_rad=1",
            "--plant",
            "kinematic",
            "--exact",
        ],
        &["--exact", "kinematic"],
    );
    // A flag that sets what an axis sweeps: every case would run the same under the axis's
    // labels.
    refused(
        &[
            "paper/sim1",
            "--plant",
            "kinematic",
            "--set",
            "simulation.plant=kinematic,dynamic",
        ],
        &["--plant", "simulation.plant", "give one of them"],
    );
    refused(
        &[
            "gear/rig",
            "--exact",
            "--set",
            "gear.integrator=implicit,exact",
        ],
        &["--exact", "dynamic.integrator", "give one of them"],
    );
    // A product past the case limit names its axes and their sizes (five axes of 100 000
    // values once overflowed the count).
    refused(
        &[
            "gear/rig",
            "--set",
            "dynamic.preload_n=1:1000:1",
            "--set",
            "dynamic.mu=1:1000:1",
        ],
        &[
            "dynamic.preload_n × dynamic.mu",
            "1000 × 1000 values",
            "at most 100000",
        ],
    );
    refused(
        &["gear/rig", "--set", "dynamic.preload=10:50:10"],
        &["dynamic.preload", "not a scene field", "dynamic.preload_n"],
    );
    refused(
        &["gear/rig", "--set", "dynamic.preload_n=ten"],
        &["dynamic.preload_n", "not a finite number"],
    );
    refused(
        &["gear/rig", "--set", "dynamic.preload_n=50:10:10"],
        &["TO ≥ FROM"],
    );
    refused(
        &["gear/rig", "--set", "dynamic.preload_n=10:50:0"],
        &["STEP > 0"],
    );
    // A step of 1e-300 gives 4e301 values: the count wrapped and was reported as "no values".
    refused(
        &["gear/rig", "--set", "dynamic.preload_n=10:50:1e-300"],
        &["e301 values", "at most 100000"],
    );
    refused(
        &["gear/rig", "--set", "dynamic.flat_rim=1"],
        &["not true or false"],
    );
    refused(
        &["gear/rig", "--set", "manipulator.k[0]=1"],
        &["no `manipulator` table"],
    );
    refused(
        &["paper/sim1", "--set", "manipulator.k[7]=1"],
        &["index 7 is out of range"],
    );
    refused(&["paper/sim1", "--set", "manipulator.k=1"], &["is a list"]);
    refused(
        &[
            "gear/rig",
            "--set",
            "dynamic.preload_n=50",
            "--shard",
            "3/2",
        ],
        &["`3/2`: expected K/N"],
    );
    refused(
        &["gear/rig", "--set", "dynamic.wheel_radius_m=-1,0"],
        &["every case is invalid", "dynamic.wheel_radius_m"],
    );
}

/// A study of 100 000 cases says how many it has, and starts, before any case is validated or
/// run: its first line of output is the count.
#[test]
fn a_large_study_starts_at_once() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("nhsim"))
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.preload_n=1:100000:1",
            "--jobs",
            "1",
            "--no-plot",
            "--out",
        ])
        .arg(dir.path().join("big"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(first.contains("100000 cases"), "first line: {first}");
    assert!(
        !dir.path().join("big/cases/0000/case.json").exists()
            || first.starts_with("sweep gear/rig: 100000 cases"),
        "{first}"
    );
}

/// Polls until `done` holds (at most 120 s).
fn wait_for(what: &str, done: impl Fn() -> bool) {
    let t0 = std::time::Instant::now();
    while !done() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(done(), "{what} did not happen in 120 s");
}

/// Ctrl-C while case 1 runs: the finished case is kept, the study exits 130, and `--resume`
/// runs only the rest, to the same table as a fresh run. Case 0 simulates 0.05 s, the others
/// 20 s each (100 s in all), and the interrupt is sent once case 0 is on disk and case 1 has
/// written trace rows, so it lands inside the study whatever the machine's speed.
#[test]
fn an_interrupted_study_resumes_where_it_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let args = [
        "sweep",
        "gear/rig-loaded",
        "--set",
        "rig.duration_s=0.05,20,20,20,20,20",
        "--jobs",
        "1",
        "--traces",
        "--no-plot",
    ];
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("nhsim"))
        .args(args)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let first = out.join("cases/0000/case.json");
    let running = out.join("cases/0001/trace.csv");
    wait_for("case 0 finishing and case 1 running", || {
        first.exists() && std::fs::read_to_string(&running).is_ok_and(|t| t.lines().count() > 2)
    });
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let done: Vec<_> = (0..6)
        .filter(|i| out.join(format!("cases/{i:04}/case.json")).exists())
        .collect();
    assert!(done.first() == Some(&0) && done.len() < 6, "done: {done:?}");
    assert!(!out.join("sweep.csv").exists());
    let a = nhsim()
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--resume")
        .assert()
        .success();
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains(&format!("{} already done", done.len())),
        "{err}"
    );
    let fresh = dir.path().join("fresh");
    nhsim()
        .args(args)
        .arg("--out")
        .arg(&fresh)
        .assert()
        .success();
    assert_eq!(read(&out.join("sweep.csv")), read(&fresh.join("sweep.csv")));

    // Run again without --resume: every case runs anew, so once its case 0 is done, the
    // earlier run's records are gone, and an interrupt then keeps this run's one record only.
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("nhsim"))
        .args(args)
        .arg("--out")
        .arg(&fresh)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let (first, last) = (
        fresh.join("cases/0000/case.json"),
        fresh.join("cases/0005/case.json"),
    );
    wait_for("the rerun's case 0 finishing", || {
        !last.exists() && first.exists()
    });
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("interrupted: 1 of 6 cases are finished"),
        "{err}"
    );
}

/// A record that did not survive whole (empty, or cut short: what a power loss can leave of a
/// file not yet written back) is not counted: `--resume` runs that case again, and the table
/// is the fresh study's.
#[test]
fn a_record_cut_short_is_run_again() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| -> PathBuf { dir.path().join(n) };
    study(&d("a"), &["--jobs", "2"]);
    let table = read(&d("a").join("sweep.csv"));
    std::fs::write(d("a").join("cases/0001/case.json"), "").unwrap();
    let whole = read(&d("a").join("cases/0002/case.json"));
    std::fs::write(
        d("a").join("cases/0002/case.json"),
        &whole[..whole.len() / 2],
    )
    .unwrap();
    let a = study(&d("a"), &["--resume"]);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("2 already done"), "{err}");
    assert_eq!(read(&d("a").join("sweep.csv")), table);
    assert_eq!(read(&d("a").join("cases/0002/case.json")), whole);
}

/// Case records are reused only under their study's manifest: with `sweep.json` gone,
/// `--resume` runs every case (the records may be another scene's), and `sweep-merge` does
/// not merge into a directory that holds another study or into one of its inputs.
#[test]
fn records_are_reused_only_under_their_own_study() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| -> PathBuf { dir.path().join(n) };
    study(&d("a"), &["--jobs", "2"]);
    std::fs::remove_file(d("a").join("sweep.json")).unwrap();
    let a = study(&d("a"), &["--resume"]);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("4 to run") && !err.contains("already done"),
        "{err}"
    );
    // Another study's manifest in the merge's --out.
    let mut other = json(&d("a").join("sweep.json"));
    other["scene_hash"] = Json::from("0000000000000000");
    std::fs::create_dir_all(d("b")).unwrap();
    std::fs::write(d("b").join("sweep.json"), other.to_string()).unwrap();
    nhsim()
        .arg("sweep-merge")
        .arg(d("a"))
        .args(["--no-plot", "--out"])
        .arg(d("b"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("holds a different study"));
    // Nor into one of its own inputs, whose table it would overwrite.
    nhsim()
        .arg("sweep-merge")
        .arg(d("a"))
        .args(["--no-plot", "--out"])
        .arg(d("a"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("one of the shard directories"));
}

/// A study over a switch alone has no numeric axis to draw against: it says so and writes no
/// plot.
#[test]
fn a_study_without_a_numeric_axis_says_it_draws_no_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let a = nhsim()
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.flat_rim=true,false",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let said = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(said.contains("no plot: no swept axis is numeric"), "{said}");
    assert!(!out.join("sweep.png").exists());
    assert_eq!(rows(&out).len(), 2);
}
