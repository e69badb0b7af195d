//! Reliability: the fuzz corpora replayed through the fuzz targets' code (the CI
//! smoke run), determinism of traces and summaries, and missing files.

use assert_cmd::Command;
use std::path::Path;

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let p = e.unwrap().path();
            (p.display().to_string(), std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// Every input the fuzzers kept (and the seeds) still passes the targets' contracts.
#[test]
fn fuzz_corpora_replay_without_panic_or_nan() {
    let scenes = corpus("scene");
    let contacts = corpus("contact");
    assert!(scenes.len() >= 15 && contacts.len() >= 5);
    for (name, bytes) in scenes {
        nhsim_scenes::fuzzing::exercise(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, bytes) in contacts {
        nhsim_contact::fuzzing::exercise(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

fn run(scene: &str, out: &Path) {
    Command::cargo_bin("nhsim")
        .unwrap()
        .args(["run", scene, "--out"])
        .arg(out)
        .assert()
        .success();
}

fn summary_without_wall(p: &Path) -> serde_json::Value {
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap();
    let o = j.as_object_mut().unwrap();
    assert!(o.remove("wall_s").is_some());
    assert!(o.remove("real_time_factor").is_some());
    j
}

/// The same scene twice: byte-identical trace, identical summary but for wall-clock time. On
/// both plants, and with seeded encoder noise on a feedback law on the dynamic plant (Sørdalen's,
/// 2 s), where the noise reaches every command: twice the same, and not the noise-free run.
#[test]
fn the_same_scene_gives_a_bit_identical_trace_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let feedback = include_str!("../scenes/builtin/paper/sim3-k4.toml")
        .replace("duration_s = 60.0", "duration_s = 2.0\nplant = \"dynamic\"");
    let quiet = dir.path().join("quiet.toml");
    std::fs::write(&quiet, &feedback).unwrap();
    let noisy = dir.path().join("noisy.toml");
    std::fs::write(
        &noisy,
        feedback + "\n[dynamic]\nencoder_noise_rad = 1e-4\nencoder_resolution_rad = 1e-5\n",
    )
    .unwrap();
    let mut traces = Vec::new();
    for scene in [
        "gear/rig",
        "paper/sim1",
        quiet.to_str().unwrap(),
        noisy.to_str().unwrap(),
    ] {
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        run(scene, &a);
        run(scene, &b);
        let ta = std::fs::read(a.join("trace.csv")).unwrap();
        assert!(ta.len() > 1000, "{scene}: short trace");
        assert!(
            ta == std::fs::read(b.join("trace.csv")).unwrap(),
            "{scene}: traces differ"
        );
        assert_eq!(
            summary_without_wall(&a),
            summary_without_wall(&b),
            "{scene}"
        );
        traces.push(ta);
    }
    assert!(
        traces[2] != traces[3],
        "the encoder noise never reached the controller"
    );
}

#[test]
fn missing_files_are_bad_input_naming_the_file() {
    let a = Command::cargo_bin("nhsim")
        .unwrap()
        .args(["run", "no/such/scene.toml"])
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("no/such/scene.toml") && !err.contains("panicked"),
        "{err}"
    );
    let a = Command::cargo_bin("nhsim")
        .unwrap()
        .args(["contact", "--material", "no/such/material.toml"])
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("no/such/material.toml") && !err.contains("panicked"),
        "{err}"
    );
}
