//! The dynamic plant against the physics it must show: the transmission ratio, slip past the
//! friction limit, the shear limit, convergence in dt, and both integrators agreeing. Long runs:
//! the suite is built optimised ([profile.test]).

use assert_cmd::Command;
use nhsim::cmd::simulate;
use nhsim_scenes::builtin::{builtin_path, BUILTIN};
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::run::metrics::RunSummary;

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

/// Shipped scene `name` on the dynamic plant with `keys` added to its `[dynamic]` table.
fn run_with(name: &str, keys: &str) -> RunSummary {
    let text = src(name).replace("[dynamic]", &format!("[dynamic]\n{keys}"));
    run_src(name, &text, PlantKind::Dynamic)
}

/// The scene run with a `[dynamic]` switch on and off.
fn with_and_without(name: &str, key: &str) -> (RunSummary, RunSummary) {
    with_and_without_beside(name, key, "")
}

/// [`with_and_without`] with further `[dynamic]` keys set in both runs.
fn with_and_without_beside(name: &str, key: &str, keys: &str) -> (RunSummary, RunSummary) {
    (
        run_with(name, &format!("{keys}\n{key} = true")),
        run_with(name, &format!("{keys}\n{key} = false")),
    )
}

/// A Newton shortcut switched on against off: the same final angles and error index within
/// 1e-4°, on fewer factorised systems (were the switch ignored, the counts would be equal).
fn assert_lands_on_fewer_factorisations(on: &RunSummary, off: &RunSummary, what: &str) {
    assert_same_landing(on, off, 1e-4);
    assert!((on.error_index_deg - off.error_index_deg).abs() < 1e-4);
    assert!(
        newton(on).factorisations < newton(off).factorisations,
        "{what} did not act"
    );
}

/// The implicit integrator's Newton report.
fn newton(s: &RunSummary) -> &nhsim_sim::run::report::NewtonReport {
    s.dynamic.as_ref().unwrap().newton.as_ref().unwrap()
}

/// Final joint angles within `tol` [deg] of each other.
fn assert_same_landing(a: &RunSummary, b: &RunSummary, tol: f64) {
    eprintln!(
        "{}: final θ {:?} / {:?}; E {} / {}; solves {} / {}, factorised {} / {}",
        a.scene,
        a.final_theta_deg,
        b.final_theta_deg,
        a.error_index_deg,
        b.error_index_deg,
        newton(a).solves,
        newton(b).solves,
        newton(a).factorisations,
        newton(b).factorisations
    );
    for (x, y) in a.final_theta_deg.iter().zip(&b.final_theta_deg) {
        assert!((x - y).abs() < tol, "{x} vs {y}");
    }
}

fn rig_ratio_error(s: &RunSummary) -> f64 {
    s.rig_ratio_error().expect("the ratio is measured")
}

/// A rig run with a switch on and off: the two ratio errors within `tol` of each other.
fn assert_same_rig_ratio((on, off): (RunSummary, RunSummary), tol: f64) {
    let (a, b) = (rig_ratio_error(&on), rig_ratio_error(&off));
    eprintln!("{}: ratio error on {a:e}, off {b:e}", on.scene);
    assert!((a - b).abs() < tol, "{a:e} vs {b:e}");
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
    let (limit, e) = (
        rig.friction_limit_torque_n_m.unwrap(),
        rig.ratio_error.unwrap(),
    );
    assert!(rig.load_torque_n_m > limit);
    assert!(e < -0.5, "ratio did not collapse: {e}");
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

/// The rolling margin of the loaded rig's OW₁ is its friction limit over the load it carries:
/// μ N r_O / T_load with the window's mean normal force (1.87 at 20 mN·m and 50 N), to 3 %
/// (the minimum over the run against the window's mean; measured 0.18 %). Spin and the load
/// use more than 90 % of OW₁'s friction budget (measured 99.3 %), which the margin does not
/// count, without reaching the budget's cap.
#[test]
fn rolling_margin_is_the_friction_limit_over_the_transmitted_torque() {
    let s = run("gear/rig-loaded", PlantKind::Dynamic);
    let d = s.dynamic.unwrap();
    let rig = d.rig.unwrap();
    let ow1 = &d.gears[0].contacts[2];
    let want = rig.friction_limit_torque_n_m.unwrap() / rig.load_torque_n_m;
    eprintln!(
        "OW1 rolling margin {:.4} vs μNr/T {want:.4}; budget use {:.3}",
        ow1.min_rolling_margin, ow1.max_traction_ratio
    );
    assert!(
        (ow1.min_rolling_margin / want - 1.0).abs() < 0.03,
        "{} vs {want}",
        ow1.min_rolling_margin
    );
    assert!(ow1.max_traction_ratio > 0.9 && ow1.gross_slip_fraction == 0.0);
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

/// The reference integrator converges in dt: halving it moves the rig's ratio by less than
/// 5e-6, 4 % of its error of 1.27e-4 (measured: 4.6e-7).
#[test]
fn halving_dt_changes_the_exact_rig_ratio_by_less_than_4_percent_of_its_error() {
    let base = src("gear/rig").replace(
        "preload_n = 50.0",
        "preload_n = 50.0\nintegrator = \"exact\"",
    );
    let fine = base.replace(
        "integrator = \"exact\"",
        "integrator = \"exact\"\ndt_s = 5e-6",
    );
    let a = run_src("gear/rig", &base, PlantKind::Dynamic);
    let b = run_src("gear/rig", &fine, PlantKind::Dynamic);
    let (ra, rb) = (
        a.dynamic.unwrap().rig.unwrap().ratio.unwrap(),
        b.dynamic.unwrap().rig.unwrap().ratio.unwrap(),
    );
    eprintln!("exact ratio dt 1e-5: {ra}, dt 5e-6: {rb}");
    assert!((ra - rb).abs() < 5e-6, "{ra} vs {rb}");
}

/// The implicit integrator's steady states do not depend on dt: at α = 60° (spin at OW₁
/// saturates the equator wheels' budget) the ratio at dt = 1e-3 (the default), 5e-4 and 1e-4
/// agrees to 2e-6 (its error is −2.7e-4), and it stays within 2 % of the error of the exact
/// integrator at dt = 1e-5 (tested below).
#[test]
fn implicit_rig_ratio_does_not_depend_on_dt() {
    let ratios: Vec<f64> = ["1e-3", "5e-4", "1e-4"]
        .iter()
        .map(|dt| {
            let r = run_with("gear/rig-alpha60", &format!("implicit_dt_s = {dt}"));
            r.dynamic.unwrap().rig.unwrap().ratio.unwrap()
        })
        .collect();
    eprintln!("implicit ratio at dt 1e-3 / 5e-4 / 1e-4: {ratios:?}");
    for r in &ratios[1..] {
        assert!((r - ratios[0]).abs() < 2e-6, "{ratios:?}");
    }
}

/// Experiment A on the implicit integrator: the final angles at the default dt = 1e-3 s are
/// within 0.05° of the run at dt = 1e-4 s (measured 0.0028°, on θ₃).
#[test]
fn implicit_experiment_a_final_angles_converge_in_dt() {
    let run_at =
        |dt: &str| run_with("paper/expA-dynamic", &format!("implicit_dt_s = {dt}")).final_theta_deg;
    let (coarse, fine) = (run_at("1e-3"), run_at("1e-4"));
    eprintln!("expA final θ at dt 1e-3: {coarse:?}, at 1e-4: {fine:?}");
    for (a, b) in coarse.iter().zip(&fine) {
        assert!((a - b).abs() < 0.05, "{coarse:?} vs {fine:?}");
    }
}

/// Experiment A starts from rest against a velocity command of u₁ = 0.314 rad/s: joint 1's
/// motor sits at its torque limit for about a millisecond while the joint's rate jumps, and
/// backward Euler's position error over a step, (dt/2)|Δq̇| against the trapezoidal rule, makes
/// that one step's error first order in dt — the open-loop plan then carries θ₁'s offset into
/// θ₂ and θ₃. A step that changes a joint's rate by more than `joint_rate_jump_radps` (0.01)
/// is taken again in substeps, so θ₁ at dt = 1e-3 s lands within 1e-4° of θ₁ at 2.5e-4 s
/// (measured 5e-5°) and E within 0.005° (measured 0.0026°); with the key at 100 rad/s (never)
/// they are 0.0050° and 0.026° apart.
#[test]
fn a_jump_in_a_joints_rate_is_taken_in_substeps() {
    let run_at = |dt: &str, jump: &str| {
        run_with(
            "paper/expA-dynamic",
            &format!("implicit_dt_s = {dt}\njoint_rate_jump_radps = {jump}"),
        )
    };
    let gaps = |jump: &str| {
        let (coarse, fine) = (run_at("1e-3", jump), run_at("2.5e-4", jump));
        let theta1 = (coarse.final_theta_deg[0] - fine.final_theta_deg[0]).abs();
        let e = (coarse.error_index_deg - fine.error_index_deg).abs();
        eprintln!(
            "jump {jump} rad/s: θ₁ {} / {}, E {} / {}, substepped {} / {}",
            coarse.final_theta_deg[0],
            fine.final_theta_deg[0],
            coarse.error_index_deg,
            fine.error_index_deg,
            newton(&coarse).substepped_steps,
            newton(&fine).substepped_steps
        );
        (theta1, e)
    };
    let (theta1, e) = gaps("0.01");
    assert!(theta1 < 1e-4 && e < 5e-3, "θ₁ {theta1}°, E {e}° apart");
    let (theta1, e) = gaps("100.0");
    assert!(
        theta1 > 4e-3 && e > 0.02,
        "θ₁ {theta1}°, E {e}° apart without substeps"
    );
}

/// Starting a step's Newton iterations from the linear model the last step was accepted with
/// changes nothing the acceptance test does not allow: experiment A's final angles agree with
/// the fresh linearisation's within 1e-4° (measured 2.4e-6° at the default 1e-3 s step;
/// tightening the Newton tolerance to 1e-6 moves them by about 1e-2°), the rig's ratio error
/// within 1e-8 (measured 2.1e-9; the ratio converges in dt to 2e-6). On experiment A the warm
/// start takes fewer solves (48 116 against 73 661, with the chord iterations), each at most
/// one law evaluation, where a fresh
/// step evaluates once more than it solves: were the key ignored, the two runs would be the
/// same and this would fail.
#[test]
fn newton_warm_start_lands_where_a_fresh_linearisation_does() {
    let both = |name: &str| with_and_without(name, "newton_warm_start");
    let (warm, fresh) = both("paper/expA-dynamic");
    assert_same_landing(&warm, &fresh, 1e-4);
    assert!(
        newton(&warm).solves < newton(&fresh).solves,
        "the warm start did not act"
    );
    assert_same_rig_ratio(both("gear/rig-alpha60"), 1e-8);
}

/// Chord iterations on a solve's factorisation end a step only when one meets the same
/// tolerance, so they change nothing the acceptance test does not allow: paper/sim1-limits
/// (three gears near their capacity, many contacts sliding on their budget) ends within 1e-4°
/// of full Newton's final angles and error index (measured 9.1e-6° and 1.6e-5°), the rig's ratio
/// error within 1e-8 (measured 2.1e-11), and fewer systems are factorised (19 060 against
/// 31 279; were the key ignored, the counts would be equal and this would fail). At a Newton
/// tolerance of 1e-5 experiment A, too, lands within 1e-4° of full Newton's final angles and
/// error index (measured 3.8e-5° and 4.9e-5°): keeping chord iterates that only halved the
/// mismatch, which passes at the default tolerance, put θ₂ 0.155° off there.
#[test]
fn a_chord_iteration_lands_where_full_newton_does() {
    let both = |name: &str| with_and_without(name, "newton_chord");
    let (chord, full) = both("paper/sim1-limits");
    assert_lands_on_fewer_factorisations(&chord, &full, "the chord iteration");
    assert_same_rig_ratio(both("gear/rig-alpha60"), 1e-8);
    let (chord, full) = with_and_without_beside(
        "paper/expA-dynamic",
        "newton_chord",
        "newton_tolerance = 1e-5",
    );
    assert_lands_on_fewer_factorisations(&chord, &full, "the chord iteration at 1e-5");
}

/// A warm step that solves its linear model on an earlier step's factorisation, refined against
/// its own system, is held to the same acceptance test, so it changes nothing that test does
/// not allow. paper/expA-dynamic (three gears, 42 s open loop) ends within 1e-4° of the step's
/// own factorisation in its final angles and error index (measured 2.0e-5° and 4.3e-5°; the two
/// differ from a 1e-6 Newton tolerance's E by 7e-5° and 1.1e-4°). gear/rig-loaded starts
/// against a 20 mN·m load, its contacts slipping grossly while the ramp spins the input wheel
/// up: the factorisation is reused only where its stiffnesses are this step's within 10 %, so
/// the same steps are retaken in substeps and every contact's peak wheel torque is the same
/// within 1e-6 N·m (measured 2.3e-7 on OW₁, whose peak moves by 1.3e-5 N·m as the Newton
/// tolerance goes from 1e-3 to 1e-5; the others within 1e-10; reused regardless of the
/// stiffnesses, the free wheels' peaks came out 4× too small, 2e-4 N·m off, and no step was
/// retaken). Fewer systems are factorised (were the key ignored, the counts would be equal and
/// this would fail).
#[test]
fn a_reused_factorisation_lands_where_the_steps_own_does() {
    let both = |name: &str| with_and_without(name, "newton_reuse");
    let (reused, own) = both("paper/expA-dynamic");
    assert_lands_on_fewer_factorisations(&reused, &own, "the reuse");
    let (reused, own) = both("gear/rig-loaded");
    assert_eq!(
        newton(&reused).substepped_steps,
        newton(&own).substepped_steps
    );
    let peaks = |s: &RunSummary| -> Vec<f64> {
        let d = s.dynamic.as_ref().unwrap();
        d.gears[0]
            .contacts
            .iter()
            .map(|c| c.max_torque_n_m)
            .collect()
    };
    for (a, b) in peaks(&reused).iter().zip(peaks(&own)) {
        eprintln!("peak wheel torque {a:e} / {b:e} N·m");
        assert!((a - b).abs() < 1e-6, "{a:e} vs {b:e}");
    }
    assert!(newton(&reused).factorisations < newton(&own).factorisations);
}

#[test]
fn unstable_run_stops_with_an_error_naming_the_body_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("unstable.toml");
    // dt = 2e-4 s is far past the explicit limit (≈1.5e-5 s) of the reference integrator.
    std::fs::write(
        &f,
        src("gear/rig").replace(
            "preload_n = 50.0",
            "preload_n = 50.0\nintegrator = \"exact\"\ndt_s = 2e-4",
        ),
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
        // Measured: 0.016°, 0.020°, 0.082° (the rolling creep of the gears over 42 s).
        assert!(
            (a - b).abs() < 0.1,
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

/// dt = 5e-5 s is past the reference integrator's explicit limit: energy grows without work
/// before any ball leaves its wheels, and the energy balance stops the run naming the body,
/// the contact and the time; the trace up to then is kept and no summary is written. (Backward
/// Euler only dissipates; the implicit plant's guard is tested by injecting energy, in
/// `sim/src/dynamic/implicit_plant.rs`.)
#[test]
fn energy_growth_without_work_stops_the_run_naming_body_contact_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("coarse.toml");
    std::fs::write(
        &f,
        src("gear/rig").replace("preload_n = 50.0", "preload_n = 50.0\ndt_s = 5e-5"),
    )
    .unwrap();
    let out = dir.path().join("o");
    let a = Command::cargo_bin("nhsim")
        .unwrap()
        .args(["run", f.to_str().unwrap(), "--exact", "--out"])
        .arg(&out)
        .assert()
        .code(3);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("energy balance"), "{err}");
    assert!(err.contains("most loaded contact: gear 1 "), "{err}");
    assert!(
        err.contains("of gear 1") && err.contains("unstable at t = "),
        "{err}"
    );
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.lines().count() > 1, "empty trace");
    assert!(!out.join("summary.json").exists());
}

/// Both integrators report a motor's torque as the torque it applies to what it drives, so
/// torque × speed is the power it delivers: positive while the input-wheel motor drives the rig
/// against its load, and the same on both integrators to 2e-3 (measured through the trace:
/// 1.2e-3 at this α, 30°; the exact stepper is not converged to 1e-3 in power, see
/// `sim/tests/gear.rs`).
#[test]
fn input_wheel_motor_power_is_positive_and_the_same_on_both_integrators() {
    let dir = tempfile::tempdir().unwrap();
    let power = |exact: bool| -> f64 {
        let out = dir.path().join(format!("p{exact}"));
        let mut cmd = Command::cargo_bin("nhsim").unwrap();
        cmd.args(["run", "gear/rig", "--out"]).arg(&out);
        if exact {
            cmd.arg("--exact");
        }
        cmd.assert().success();
        let text = std::fs::read_to_string(out.join("trace.csv")).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
        let (t, u2, tau) = (col("t"), col("u2"), col("motor2_torque_nm"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .filter(|r: &Vec<f64>| r[t] > 0.05)
            .collect();
        rows.iter().map(|r| r[u2] * r[tau]).sum::<f64>() / rows.len() as f64
    };
    let (imp, exa) = (power(false), power(true));
    eprintln!("mean input-wheel motor power: implicit {imp:.4e} W, exact {exa:.4e} W");
    assert!(imp > 0.0 && exa > 0.0, "{imp} {exa}");
    assert!((imp / exa - 1.0).abs() < 2e-3, "{imp} vs {exa}");
}

/// Gross slip on the implicit integrator: proto4's gear-1 OW₂ slips grossly for 0.5 % of the
/// run, and the outcome depends on those slip events. Steps with gross slip are retaken in
/// `slip_substeps` (5) substeps, which puts the final angles at the default dt = 1e-3 s within
/// 0.1° of dt = 1e-4 s; without the substeps (nor those a joint's rate jump asks for, which
/// a slip event is too) θ₂ is more than 0.3° off.
#[test]
fn implicit_substeps_resolve_gross_slip() {
    let final_theta = |keys: &str| run_with("paper/proto4", keys).final_theta_deg;
    let fine = final_theta("implicit_dt_s = 1e-4");
    let default = final_theta("");
    let plain = final_theta("slip_substeps = 1\njoint_rate_jump_radps = 100.0");
    eprintln!("proto4 final θ: dt 1e-4 {fine:?}, default {default:?}, no substeps {plain:?}");
    for (a, b) in default.iter().zip(&fine) {
        assert!((a - b).abs() < 0.1, "{default:?} vs {fine:?}");
    }
    assert!((plain[1] - fine[1]).abs() > 0.3, "{plain:?} vs {fine:?}");
}

/// The creep coefficients from the scene replace the table's. At α = 0 the output wheel does
/// not spin, so its creep is Kalker's linear creep: doubling C₁₁ halves the ratio error's load
/// part (the rig under 20 mN·m against the light rig) within 5 %.
#[test]
fn a_scene_creep_coefficient_sets_the_longitudinal_creep() {
    let name = "gear/rig-alpha0";
    let loaded_src = src(name).replace("load_torque_n_m = 0.0005", "load_torque_n_m = 0.02");
    let c11 = nhsim_contact::kalker::table(1.0, 0.3).0;
    let with_c11 = |text: &str| {
        let t = text.replace(
            "[dynamic]",
            &format!("[dynamic]\ncreep_c11 = {}", 2.0 * c11),
        );
        rig_ratio_error(&run_src(name, &t, PlantKind::Dynamic))
    };
    let light = rig_ratio_error(&run(name, PlantKind::Dynamic));
    let loaded = rig_ratio_error(&run_src(name, &loaded_src, PlantKind::Dynamic));
    let creep = loaded - light;
    let creep_stiff = with_c11(&loaded_src) - with_c11(src(name));
    assert!(
        (creep_stiff / creep - 0.5).abs() < 0.025,
        "load part {creep} → {creep_stiff} with C₁₁ doubled"
    );
}

/// The brush on an arm: paper/expA-dynamic's first 0.1 s on a 16 × 16 brush lands where the
/// closed form does (final angles within 0.01°; measured 0.002°), with no contact slipping
/// grossly but for a moment in the start's velocity step (under 0.1 % of the run, as on the
/// closed form) and every implicit step converged — the implicit integrator linearises the
/// brush with its own secant, the step's derivative.
#[test]
fn the_brush_on_an_arm_lands_where_the_closed_form_does() {
    let short = |keys: &str| {
        let text = src("paper/expA-dynamic")
            .replace("[simulation]", "[simulation]\nduration_s = 0.1")
            .replace("[dynamic]", &format!("[dynamic]\n{keys}"));
        run_src("paper/expA-dynamic", &text, PlantKind::Dynamic)
    };
    let brush = short("traction_law = \"brush\"\nbrush_strips = 16\nbrush_elements = 16");
    let closed = short("");
    assert_same_landing(&brush, &closed, 0.01);
    let gross = |s: &RunSummary| s.dynamic.as_ref().unwrap().max_gross_slip_fraction;
    eprintln!(
        "gross slip: brush {}, closed form {}",
        gross(&brush),
        gross(&closed)
    );
    // The start's velocity step slides the input wheel for a moment on either law.
    assert!(gross(&brush) < 1e-3 && gross(&closed) < 1e-3);
    assert_eq!(newton(&brush).unconverged_steps, 0);
}
