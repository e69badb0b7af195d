//! The dynamic plant against the physics it must show (issue 4, "Must show"). Long runs: the
//! suite is built with opt-level 3 ([profile.test]).

use assert_cmd::Command;
use nhsim::cmd::simulate;
use nhsim_scenes::builtin::{builtin_path, BUILTIN};
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::metrics::RunSummary;

fn src(name: &str) -> &'static str {
    BUILTIN.iter().find(|(n, _)| *n == name).unwrap().1
}

fn run_src(name: &str, text: &str, plant: PlantKind) -> RunSummary {
    let scene = Scene::parse(name, &builtin_path(name), text).unwrap_or_else(|e| panic!("{e}"));
    simulate(&scene, plant, &mut []).unwrap_or_else(|e| panic!("{e}"))
}

fn run(name: &str, plant: PlantKind) -> RunSummary {
    run_src(name, src(name), plant)
}

fn rig_ratio_error(s: &RunSummary) -> f64 {
    s.dynamic
        .as_ref()
        .unwrap()
        .rig
        .as_ref()
        .unwrap()
        .ratio_error
}

#[test]
fn ratio_follows_cos_alpha_without_slip() {
    // gear/rig at 50 N preload and a light load: ω_OW/ρ within 0.05 % of (r_I/r_O) cos α.
    for name in ["gear/rig-alpha0", "gear/rig", "gear/rig-alpha60"] {
        let s = run(name, PlantKind::Dynamic);
        let e = rig_ratio_error(&s);
        eprintln!("{name}: ratio error {:+.4} %", 100.0 * e);
        assert!(e.abs() < 5e-4, "{name}: ratio error {e:e}");
        assert!(!s.dynamic.unwrap().shear_exceeded);
    }
}

#[test]
fn overload_beyond_mu_n_r_slips_while_creep_below_it_stays_small() {
    let over = run("gear/rig-overload", PlantKind::Dynamic);
    let d = over.dynamic.as_ref().unwrap();
    let rig = d.rig.as_ref().unwrap();
    assert!(rig.load_torque_n_m > rig.friction_limit_torque_n_m);
    assert!(
        rig.ratio_error < -0.5,
        "ratio did not collapse: {}",
        rig.ratio_error
    );
    assert!(d.gears[0].contacts[2].slip_fraction > 0.5);
    // Below the limit (half of μNr at α = 0, no spin at OW₁): creep stays below 0.5 %.
    let half =
        src("gear/rig-alpha0").replace("load_torque_n_m = 0.0005", "load_torque_n_m = 0.0175");
    let under = run_src("gear/rig-alpha0", &half, PlantKind::Dynamic);
    let e = rig_ratio_error(&under);
    eprintln!("creep at half the friction limit: {:+.4} %", 100.0 * e);
    assert!(e < 0.0 && e > -5e-3, "creep {e}");
    assert!(under.dynamic.unwrap().gears[0].contacts[2].slip_fraction < 0.01);
}

#[test]
fn preload_whose_shear_exceeds_the_strength_sets_shear_exceeded() {
    let s = run("gear/rig-overpreload", PlantKind::Dynamic);
    let d = s.dynamic.unwrap();
    assert!(d.shear_exceeded && d.normal_force_exceeded);
    assert!(d.min_shear_margin < 1.0);
    // …and without allow_overload the same scene is rejected before it runs.
    let strict =
        src("gear/rig-overpreload").replace("allow_overload = true", "allow_overload = false");
    let e = Scene::parse("x", "x.toml", &strict).unwrap_err();
    assert!(
        e.field == "dynamic.preload_n" && e.message.contains("allowable normal force"),
        "{e}"
    );
}

#[test]
fn halving_dt_changes_the_rig_ratio_by_less_than_1e_4() {
    let base = src("gear/rig");
    let fine = base.replace("preload_n = 50.0", "preload_n = 50.0\ndt_s = 5e-6");
    let a = run_src("gear/rig", base, PlantKind::Dynamic);
    let b = run_src("gear/rig", &fine, PlantKind::Dynamic);
    let (ra, rb) = (
        a.dynamic.unwrap().rig.unwrap().ratio,
        b.dynamic.unwrap().rig.unwrap().ratio,
    );
    eprintln!("ratio dt 1e-5: {ra}, dt 5e-6: {rb}");
    assert!((ra - rb).abs() < 1e-4, "{ra} vs {rb}");
}

#[test]
fn unstable_run_stops_with_an_error_naming_the_body_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("unstable.toml");
    // dt = 2e-4 s is far past the explicit limit (≈1.5e-5 s) of the stiff steel contacts.
    std::fs::write(
        &f,
        src("gear/rig").replace("preload_n = 50.0", "preload_n = 50.0\ndt_s = 2e-4"),
    )
    .unwrap();
    let out = Command::cargo_bin("nhsim")
        .unwrap()
        .args(["run", f.to_str().unwrap(), "--out"])
        .arg(dir.path().join("o"))
        .assert()
        .code(3);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("unstable at t = "), "{err}");
    assert!(err.contains("gear 1"), "{err}");
    assert!(!err.contains("NaN"), "{err}");
    assert!(!dir.path().join("o/summary.json").exists());
}

#[test]
fn experiment_a_on_the_dynamic_plant_matches_the_kinematic_plant_and_compliance_raises_e() {
    let kin = run("paper/expA", PlantKind::Kinematic);
    let dyn_ = run("paper/expA-dynamic", PlantKind::Dynamic);
    for (i, (a, b)) in dyn_
        .final_theta_deg
        .iter()
        .zip(&kin.final_theta_deg)
        .enumerate()
    {
        assert!(
            (a - b).abs() < 0.5,
            "joint {}: dynamic {a}° vs kinematic {b}°",
            i + 1
        );
    }
    let soft = run("paper/expA-compliant", PlantKind::Dynamic);
    eprintln!(
        "expA: E kinematic {:.2e}°, dynamic {:.3}°, with backlash and soft shafts {:.3}°",
        kin.error_index_deg, dyn_.error_index_deg, soft.error_index_deg
    );
    assert!(soft.error_index_deg > 2.0 * dyn_.error_index_deg + 0.2);
}

#[test]
fn feedback_scene_on_the_dynamic_plant_shows_its_saturation() {
    // sim4 asks for |u₁| ≈ 123 rad/s at t = 0 (kinematic plant): the 10 rad/s motor cannot, and
    // the summary must say so rather than hide it.
    let s = run("paper/sim4", PlantKind::Dynamic);
    let d = s.dynamic.unwrap();
    eprintln!(
        "sim4 dynamic: E = {:.3}°, motors {:?}",
        s.error_index_deg, d.motors
    );
    assert!(d.torque_saturated);
    assert!(d.motors[0].speed_clamped_fraction > 0.0);
    assert!(s.error_index_deg.is_finite());
}

/// The multirate integrator (the rig's default) against the reference one: the same ratio
/// error to 10 % of itself plus 5e-6 (it is 4e-5 … 4e-4 here), with and without spin at OW₁.
#[test]
fn multirate_rig_ratio_matches_the_exact_integrator() {
    for alpha in ["0.0", "30.0", "60.0"] {
        let base = src("gear/rig").replace("alpha_deg = 30.0", &format!("alpha_deg = {alpha}"));
        let exact = base.replace(
            "preload_n = 50.0",
            "preload_n = 50.0\nintegrator = \"exact\"",
        );
        let a = rig_ratio_error(&run_src("gear/rig", &base, PlantKind::Dynamic));
        let b = rig_ratio_error(&run_src("gear/rig", &exact, PlantKind::Dynamic));
        eprintln!("α = {alpha}°: ratio error multirate {a:+.3e}, exact {b:+.3e}");
        assert!(
            (a - b).abs() < 0.1 * b.abs() + 5e-6,
            "α = {alpha}°: {a} vs {b}"
        );
    }
}

/// dt = 5e-5 s is past the explicit limit: energy grows without work before any ball leaves its
/// wheels, and the energy balance stops the run naming the body, the contact and the time, on
/// both integrators; the trace up to then is kept and no summary is written.
#[test]
fn energy_growth_without_work_stops_the_run_naming_body_contact_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("coarse.toml");
    std::fs::write(
        &f,
        src("gear/rig").replace("preload_n = 50.0", "preload_n = 50.0\ndt_s = 5e-5"),
    )
    .unwrap();
    for extra in [None, Some("--exact")] {
        let out = dir.path().join(format!("o{}", extra.is_some()));
        let a = Command::cargo_bin("nhsim")
            .unwrap()
            .args(["run", f.to_str().unwrap(), "--out"])
            .arg(&out)
            .args(extra)
            .assert()
            .code(3);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert!(err.contains("energy balance"), "{extra:?}: {err}");
        assert!(
            err.contains("most loaded contact: gear 1 "),
            "{extra:?}: {err}"
        );
        assert!(
            err.contains("of gear 1") && err.contains("unstable at t = "),
            "{extra:?}: {err}"
        );
        let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
        assert!(trace.lines().count() > 1, "{extra:?}: empty trace");
        assert!(!out.join("summary.json").exists());
    }
}
