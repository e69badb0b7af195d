//! End-to-end runs of the `nhsim` binary: outputs, exit codes and bad-input messages.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::Path;

const SIM1: &str = include_str!("../scenes/builtin/paper/sim1.toml");

fn nhsim() -> Command {
    Command::cargo_bin("nhsim").unwrap()
}

/// Writes `src` to a scene file and runs `nhsim run` on it.
fn run_scene(dir: &Path, src: &str) -> assert_cmd::assert::Assert {
    let f = dir.join("bad.toml");
    std::fs::write(&f, src).unwrap();
    nhsim()
        .args(["run", f.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .assert()
}

/// Asserts exit code 2 and a message naming the file, `line:column`, the field and `needle`.
fn rejects(src: &str, line: usize, field: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let a = run_scene(dir.path(), src).code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("bad.toml:"), "no file in: {err}");
    assert!(
        err.contains(&format!(":{line}:")),
        "no line {line} in: {err}"
    );
    assert!(err.contains(field), "no field {field} in: {err}");
    assert!(err.contains(needle), "no '{needle}' in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!dir.path().join("out/summary.json").exists());
}

fn line_of(src: &str, pat: &str) -> usize {
    src.lines().position(|l| l.contains(pat)).unwrap() + 1
}

#[test]
fn run_writes_trace_and_summary_with_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let plot = dir.path().join("p.png");
    let a = nhsim()
        .args(["run", "paper/sim4", "--json", "--out"])
        .arg(&out)
        .arg("--plot")
        .arg(&plot)
        .assert()
        .success();
    let stdout = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for k in [
        "scene",
        "plant",
        "duration_s",
        "steps",
        "final_theta_deg",
        "target_theta_deg",
        "error_index_deg",
        "max_abs_u1",
        "max_abs_u2",
        "wall_s",
    ] {
        assert!(v.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(v["scene"], "paper/sim4");
    assert_eq!(v["steps"], 20000);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(file, v);
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    assert_eq!(lines.next().unwrap(), "t,theta1,theta2,theta3,phi,u1,u2");
    assert_eq!(trace.lines().count(), 1 + 20001);
    // The last row is the final state of the summary.
    let last: Vec<f64> = trace
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let th1 = v["final_theta_deg"][0].as_f64().unwrap();
    assert!((last[1].to_degrees() - th1).abs() < 1e-9);
    assert!((last[0] - 20.0).abs() < 1e-9);
    let png = std::fs::read(&plot).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn check_passes_on_the_fast_shipped_scenes() {
    // .ci/run runs `nhsim check` on every shipped scene (the dynamic expA ones take minutes).
    nhsim()
        .args([
            "check",
            "paper/sim1",
            "paper/expA",
            "paper/sim4",
            "gear/rig",
            "gear/rig-overload",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("PASS").and(predicate::str::contains("FAIL").not()));
}

#[test]
fn check_fails_with_exit_1_when_an_expectation_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.toml");
    std::fs::write(
        &f,
        SIM1.replace(
            "duration_s = { value = 10.0, tol = 1e-9 }",
            "duration_s = { value = 11.0, tol = 1e-9 }",
        ),
    )
    .unwrap();
    nhsim()
        .args(["check", f.to_str().unwrap()])
        .assert()
        .code(1)
        .stdout(predicate::str::contains("FAIL"));
}

#[test]
fn scenes_lists_every_shipped_scene() {
    nhsim()
        .arg("scenes")
        .assert()
        .success()
        .stdout(predicate::str::contains("paper/sim1").and(predicate::str::contains("paper/sim4")));
}

#[test]
fn dynamic_run_writes_contact_columns_and_the_dynamic_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rig");
    let run = nhsim()
        .args(["run", "gear/rig", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("rig       α = 30.0°"));
    // A rig's φ is OW₁'s angle: the input wheel's, 10 rad/s after a 0.02 s ramp for 0.2 s
    // (1.9 rad), times cos α (r_I = r_O), within 0.5 % (the motor's lag and the gear's creep).
    let stdout = String::from_utf8(run.get_output().stdout.clone()).unwrap();
    let line = stdout.lines().find(|l| l.starts_with("final φ")).unwrap();
    assert!(line.contains("OW₁'s angle"), "{line}");
    let phi: f64 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
    let want = 1.9 * 30f64.to_radians().cos();
    assert!((phi / want - 1.0).abs() < 5e-3, "{line}: want {want}");
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    assert!(
        header.starts_with("t,theta1,phi,u1,u2,g1_IW_normal_n,g1_IW_slip_mps,"),
        "{header}"
    );
    assert!(
        header.ends_with(",motor1_torque_nm,motor2_torque_nm"),
        "{header}"
    );
    // 0.2 s at one row per millisecond, plus the final row.
    assert_eq!(trace.lines().count(), 1 + 201);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["plant"], "dynamic");
    assert_eq!(
        v["dynamic"]["gears"][0]["contacts"]
            .as_array()
            .unwrap()
            .len(),
        5
    );
    assert!(v["real_time_factor"].as_f64().unwrap() > 0.0);
}

/// A rig has no kinematic model: `run` and `sweep` refuse `--plant kinematic` before they make
/// an output directory.
#[test]
fn rig_scene_cannot_run_on_the_kinematic_plant() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    nhsim()
        .args(["run", "gear/rig", "--plant", "kinematic", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("dynamic plant only"));
    assert!(!out.exists());
    nhsim()
        .args(["sweep", "gear/rig", "--set", "dynamic.preload_n=50,60"])
        .args(["--plant", "kinematic", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("dynamic plant only"));
    assert!(!out.exists());
}

#[test]
fn missing_scene_file_is_bad_input() {
    nhsim()
        .args(["run", "no/such/scene.toml"])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("no/such/scene.toml")
                .and(predicate::str::contains("paper/sim1")),
        );
}

#[test]
fn unknown_key_is_rejected_with_its_location() {
    let src = SIM1.replace("phi0_rad = 0.0", "phi0_rad = 0.0\nspeed = 3");
    rejects(&src, line_of(&src, "speed = 3"), "speed", "unknown field");
}

#[test]
fn wrong_type_is_rejected_with_its_location() {
    let src = SIM1.replace("dt_s = 1e-3", "dt_s = \"fast\"");
    rejects(
        &src,
        line_of(&src, "dt_s"),
        "simulation.dt_s",
        "invalid type",
    );
}

#[test]
fn missing_field_is_rejected_naming_it() {
    let src = SIM1.replace("theta0_deg = [-20.0, -20.0, -20.0]\n", "");
    rejects(
        &src,
        line_of(&src, "[manipulator]"),
        "theta0_deg",
        "missing field",
    );
}

/// A scene without its top-level `description` is told so, not sent into its first table.
#[test]
fn missing_description_names_the_top_level_of_the_file() {
    let rig = include_str!("../scenes/builtin/gear/rig.toml");
    let body: String = rig
        .lines()
        .filter(|l| !l.starts_with("description") && !l.starts_with('#') && !l.is_empty())
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(body.starts_with("[rig]"));
    rejects(&body, 1, "description", "top level of the file");
}

/// A run whose trace would fill the disk is refused before it starts, naming the field that
/// sets its length and the estimate; nothing is written.
#[test]
fn a_run_too_long_for_its_output_is_refused_with_the_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let src = include_str!("../scenes/builtin/gear/rig.toml")
        .replace("duration_s = 0.2", "duration_s = 1e7");
    let a = run_scene(dir.path(), &src).code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("field `rig.duration_s`"), "{err}");
    assert!(
        err.contains("GiB") && err.contains("1.000e10 rows"),
        "{err}"
    );
    assert!(!dir.path().join("out/trace.csv").exists());
}

#[test]
fn negative_gear_constant_is_rejected_with_the_allowed_range() {
    let src = SIM1.replace("k = [0.1, 0.1, 1.0]", "k = [0.1, -0.1, 1.0]");
    rejects(
        &src,
        line_of(&src, "k = ["),
        "manipulator.k[1]",
        "[0.001, 1000]",
    );
}

#[test]
fn initial_angle_outside_the_chart_is_rejected() {
    let src = SIM1.replace(
        "theta0_deg = [-20.0, -20.0, -20.0]",
        "theta0_deg = [-20.0, 95.0, -20.0]",
    );
    rejects(
        &src,
        line_of(&src, "theta0_deg"),
        "manipulator.theta0_deg[1]",
        "(-90, 90)",
    );
}

#[test]
fn zero_duration_is_rejected() {
    let src = SIM1.replace(
        "[controller.polynomial]\nduration_s = 10.0",
        "[controller.polynomial]\nduration_s = 0.0",
    );
    rejects(
        &src,
        line_of(&src, "duration_s = 0.0"),
        "controller.polynomial.duration_s",
        "(0, 10000000)",
    );
}

#[test]
fn too_many_joints_is_rejected() {
    let src = SIM1.replace(
        "k = [0.1, 0.1, 1.0]",
        "k = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 1.0]",
    );
    rejects(
        &src,
        line_of(&src, "k = ["),
        "manipulator.k",
        "2..=7 joints (n = 3..8)",
    );
}

#[test]
fn too_few_joints_is_rejected() {
    let src = SIM1.replace("k = [0.1, 0.1, 1.0]", "k = [1.0]");
    rejects(
        &src,
        line_of(&src, "k = ["),
        "manipulator.k",
        "2..=7 joints (n = 3..8)",
    );
}

#[test]
fn nan_is_rejected() {
    let src = SIM1.replace("phi0_rad = 0.0", "phi0_rad = nan");
    rejects(
        &src,
        line_of(&src, "phi0_rad"),
        "manipulator.phi0_rad",
        "outside the allowed range",
    );
}

#[test]
fn unknown_expect_metric_is_rejected_listing_the_known_ones() {
    let src = SIM1.replace("[expect]", "[expect]\nspeed = { max = 1 }");
    rejects(
        &src,
        line_of(&src, "speed = {"),
        "expect.speed",
        "error_index_deg",
    );
}

#[test]
fn binary_garbage_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.toml");
    std::fs::write(&f, [0xff, 0xfe, 0x00, 0x12, 0x80]).unwrap();
    nhsim()
        .args(["run", f.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.toml").and(predicate::str::contains("not UTF-8")));
}

#[test]
fn material_with_impossible_poisson_ratio_is_rejected() {
    let src = format!(
        "{SIM1}\n[material]\nname = \"odd\"\nyoungs_modulus_pa = 2e11\npoisson_ratio = -0.2\ndensity_kg_m3 = 7800\nshear_strength_pa = 7e8\n"
    );
    rejects(
        &src,
        line_of(&src, "poisson_ratio"),
        "material.poisson_ratio",
        "[0, 0.5)",
    );
}

/// An open-loop plan over little φ travel (0.5 rad for 40° of every joint) takes joint 1 to
/// 89.88° and asks |u₁| of thousands of rad/s there: the kinematic plant stops at the first
/// step that turns a joint by more than half a radian, naming the joint and the time, instead
/// of finishing with θ₁ = 1e18°. It fails in its first step, so no trace is left behind (an
/// empty trace.csv before).
#[test]
fn a_command_that_outruns_the_step_stops_the_run() {
    let src = SIM1.replacen("phi_rad = 20.0", "phi_rad = 0.5", 1);
    let dir = tempfile::tempdir().unwrap();
    let a = run_scene(dir.path(), &src).code(3);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("joint 1") && err.contains("in one step") && err.contains("t = 0.001"),
        "{err}"
    );
    assert!(!err.to_lowercase().contains("nan"), "{err}");
    assert!(!dir.path().join("out/trace.csv").exists());
}

/// What only building the law can find is still located at its table: a Riccati equation
/// without a stabilising solution (Q = 0) and a limits plan whose margin leaves not even rest
/// feasible.
#[test]
fn a_law_that_cannot_be_built_is_refused_at_its_table() {
    let sim4 = include_str!("../scenes/builtin/paper/sim4.toml");
    let p4 = include_str!("../scenes/builtin/paper/proto4-limits.toml");
    for (src, from, to, field, needle) in [
        (
            sim4,
            "q_diag = [1.0, 1.0, 1.0]",
            "q_diag = [0.0, 0.0, 0.0]",
            "controller.pseudolinear.lqr",
            "Riccati",
        ),
        (
            p4,
            "margin = 0.8",
            "margin = 1e-300",
            "controller.polynomial.time_scaling",
            "even rest does not",
        ),
    ] {
        let src = src.replacen(from, to, 1);
        rejects(&src, line_of(&src, to), field, needle);
    }
}

/// A rig whose run ends before its ratio window opens (2·ramp_s) reports the ratio as not
/// measured — in the text and by leaving it out of the JSON, so that an `[expect]` on it fails —
/// instead of a perfect ratio of 0 % error.
#[test]
fn a_rig_ratio_that_was_not_measured_is_not_reported_as_perfect() {
    let src = include_str!("../scenes/builtin/gear/rig.toml")
        .replacen("ramp_s = 0.02", "ramp_s = 1000.0", 1)
        .replacen("duration_s = 0.2", "duration_s = 0.01", 1);
    let dir = tempfile::tempdir().unwrap();
    let a = run_scene(dir.path(), &src).success();
    let out = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(out.contains("ratio not measured"), "{out}");
    let json = std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap();
    assert!(
        json.contains("\"ideal_ratio\"") && !json.contains("ratio_error"),
        "{json}"
    );
    let f = dir.path().join("bad.toml");
    let a = nhsim()
        .args(["check", f.to_str().unwrap()])
        .assert()
        .code(1);
    let out = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(
        out.contains("dynamic.rig.ratio_error") && out.contains("missing"),
        "{out}"
    );
}

/// A plot path that cannot be written is refused before the run (exit 2), not after it, and
/// before the output directory is made.
#[test]
fn a_bad_plot_path_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    for (plot, needle) in [
        (dir.path().join("p.txt"), ".png"),
        (dir.path().join("missing/p.png"), "does not exist"),
        (dir.path().to_path_buf(), "is a directory"),
    ] {
        let out = dir.path().join("o");
        let a = nhsim()
            .args(["run", "paper/sim1", "--out"])
            .arg(&out)
            .arg("--plot")
            .arg(&plot)
            .assert()
            .code(2);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert!(err.contains("--plot") && err.contains(needle), "{err}");
        assert!(!out.exists(), "the output directory was made: {err}");
    }
    // `nhsim plan` and `nhsim contact` refuse the same paths (a directory too), before their
    // work rather than with the plotting library's error after it.
    for args in [&["plan", "paper/sim1-limits"][..], &["contact"][..]] {
        for plot in [dir.path().join("p.txt"), dir.path().to_path_buf()] {
            let a = nhsim().args(args).arg("--plot").arg(&plot).assert().code(2);
            let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
            assert!(err.contains("--plot") && err.contains(".png"), "{err}");
        }
    }
}

/// A run that fails leaves no summary from an earlier run in its directory beside its own
/// trace (the earlier summary claimed a result this run did not have).
#[test]
fn a_failed_run_leaves_no_earlier_summary_behind() {
    let dir = tempfile::tempdir().unwrap();
    run_scene(dir.path(), SIM1).success();
    assert!(dir.path().join("out/summary.json").exists());
    let src = SIM1.replacen("phi_rad = 20.0", "phi_rad = 0.5", 1);
    run_scene(dir.path(), &src).code(3);
    assert!(!dir.path().join("out/summary.json").exists());
    // Nor the earlier summary or trace, set aside as the run started (and this run's trace,
    // which holds no row, is removed).
    let names: Vec<_> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

/// The path of the `nhsim` binary, for a child whose standard streams the test wires itself.
fn nhsim_path() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("nhsim")
}

/// Nobody reading stdout (`nhsim scenes | head -1` once head has quit) ends the command
/// quietly with status 141, as SIGPIPE would, instead of a panic (status 101); nobody reading
/// stderr lets a study run to its end and write its table.
#[test]
fn a_closed_pipe_ends_quietly_and_a_closed_stderr_does_not_stop_a_study() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(nhsim_path())
        .arg("scenes")
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(nhsim_path())
        .args([
            "sweep",
            "gear/rig",
            "--set",
            "dynamic.mu=0.08,0.1",
            "--set",
            "rig.duration_s=0.05",
            "--out",
        ])
        .arg(&study)
        .stdout(std::process::Stdio::piped())
        .stderr(writer)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let table = std::fs::read_to_string(study.join("sweep.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("sweep.csv"));
}

/// Options that would do nothing are refused (exit 2) rather than ignored: `--exact` on the
/// kinematic plant, `--log-rate` without a recording or a viewer.
#[test]
fn run_refuses_options_that_would_do_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (&["paper/sim1", "--exact"][..], "--exact"),
        (
            &["gear/rig", "--plant", "kinematic", "--exact"][..],
            "--exact",
        ),
        (&["gear/rig", "--log-rate", "5"][..], "--log-rate"),
    ] {
        let a = nhsim()
            .arg("run")
            .args(args)
            .arg("--out")
            .arg(dir.path().join("o"))
            .assert()
            .code(2);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!dir.path().join("o/trace.csv").exists(), "{args:?} ran");
    }
}

/// `nhsim check` of scenes that hold no `[expect]` entries has nothing to judge: exit 2, not
/// "0 passed, 0 failed" and success.
#[test]
fn check_of_scenes_without_expectations_is_refused() {
    let a = nhsim().args(["check", "paper/sim3"]).assert().code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("nothing to check"), "{err}");
}

/// A device or a pipe is not a scene or material file: it is refused before it is opened
/// (`/dev/zero` never ends and a pipe with no writer blocks), with exit 2.
#[cfg(unix)]
#[test]
fn a_device_or_a_pipe_is_refused_as_an_input_file() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("scene.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    for scene in [Path::new("/dev/zero"), fifo.as_path()] {
        let a = nhsim()
            .args(["run"])
            .arg(scene)
            .arg("--out")
            .arg(dir.path().join("out"))
            .timeout(std::time::Duration::from_secs(60))
            .assert()
            .code(2);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert!(err.contains("not a regular file"), "{err}");
    }
    let a = nhsim()
        .args(["contact", "--material", "/dev/zero"])
        .timeout(std::time::Duration::from_secs(60))
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("--material") && err.contains("not a regular file"),
        "{err}"
    );
}
