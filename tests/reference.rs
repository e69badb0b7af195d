//! The rig's ratio error on the dynamic plant against the gear's quasi-static steady state
//! with FASTSIM at every contact (`GearModel::rig_steady`), on both integrators: α = 0, 30,
//! 60, 80° × preload 50, 120 N × load 0.05, 0.5 mN·m.

use nhsim::cmd::simulate;
use nhsim_scenes::builtin::{builtin_path, BUILTIN};
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::plant::dynamic::reference::RigSteady;
use nhsim_sim::plant::dynamic::reference::SteadyLaw::{Fastsim, Runtime};
use nhsim_sim::plant::dynamic::Integrator;

/// gear/rig at α, preload and load, with `dynamic` (lines) added to its `[dynamic]` table.
fn rig_with(alpha_deg: f64, preload_n: f64, load_n_m: f64, dynamic: &str) -> Scene {
    let src = BUILTIN.iter().find(|(n, _)| *n == "gear/rig").unwrap().1;
    let text = src
        .replace("alpha_deg = 30.0", &format!("alpha_deg = {alpha_deg}"))
        .replace("preload_n = 50.0", &format!("preload_n = {preload_n}"))
        .replace(
            "load_torque_n_m = 0.0005",
            &format!("load_torque_n_m = {load_n_m}"),
        )
        .replace("[dynamic]\n", &format!("[dynamic]\n{dynamic}"));
    Scene::parse("gear/rig", &builtin_path("gear/rig"), &text).unwrap()
}

fn rig(alpha_deg: f64, preload_n: f64, load_n_m: f64) -> Scene {
    rig_with(alpha_deg, preload_n, load_n_m, "")
}

/// The plant's ratio error on `scene`, the steady state of its own law and the FASTSIM
/// reference's.
fn measure(scene: &Scene) -> (f64, RigSteady, RigSteady) {
    let s = simulate(scene, PlantKind::Dynamic, &mut []).unwrap();
    let plant = s.rig_ratio_error().expect("measured");
    let law = scene.model.rig_steady([Runtime; 5]).unwrap();
    let fs = scene
        .model
        .rig_steady_from([Fastsim; 5], Some(&law))
        .unwrap();
    (plant, law, fs)
}

/// The plant's ratio error is within 15 % of the FASTSIM reference's (plus 2e-6) in every
/// case, on both integrators (measured on the implicit: within 9 %, the largest gap at
/// 0.5 mN·m and α = 30°, where OW₁'s spin is just saturating and the runtime law is furthest
/// from FASTSIM);
/// the runtime law's own steady state, solved the same way, is the implicit plant's within 1 %
/// plus 1e-7 and the exact one's within 3 % plus 1e-6 (the plant is steady, and the solve is
/// the plant's physics); IW's and OW₁'s creep both lower the ratio; and the contact-angle part
/// is cos(α + Δα)/cos α − 1, −tan α Δα to first order (within 5 %), with Δα > 0: SW₂'s preload moves OW₁'s contact point round the ball, away from the
/// equator, and OW₁ turns slower.
#[test]
fn the_plant_agrees_with_the_quasi_static_fastsim_reference() {
    for integrator in [Integrator::Implicit, Integrator::Exact] {
        for alpha in [0.0f64, 30.0, 60.0, 80.0] {
            for n in [50.0, 120.0] {
                for load in [0.00005, 0.0005] {
                    let mut scene = rig(alpha, n, load);
                    scene.set_integrator(integrator);
                    let (plant, law, fs) = measure(&scene);
                    let case = format!("{integrator:?} α {alpha}° {n} N {load} N·m");
                    assert!(
                        (plant - fs.ratio_error).abs() <= 0.15 * fs.ratio_error.abs() + 2e-6,
                        "{case}: plant {plant:e}, FASTSIM reference {:e}",
                        fs.ratio_error
                    );
                    let (rel, abs) = match integrator {
                        Integrator::Implicit => (0.01, 1e-7),
                        Integrator::Exact => (0.03, 1e-6),
                    };
                    assert!(
                        (plant - law.ratio_error).abs() <= rel * law.ratio_error.abs() + abs,
                        "{case}: plant {plant:e}, the law's steady state {:e}",
                        law.ratio_error
                    );
                    let p = fs.split;
                    // Creep under load slows the output: the ball lags IW, OW₁ lags the ball.
                    assert!(p.iw_creep < 0.0 && p.ow1_creep < 0.0, "{case}: {p:?}");
                    let a = alpha.to_radians();
                    let da = fs.contact_angle_shift_rad(a);
                    if alpha > 0.0 {
                        assert!(da > 0.0 && p.contact_angle < 0.0, "{case}: Δα {da}");
                        assert!(
                            (p.contact_angle + a.tan() * da).abs() < 0.05 * p.contact_angle.abs(),
                            "{case}: {} vs −tan α Δα {}",
                            p.contact_angle,
                            -a.tan() * da
                        );
                    }
                }
            }
        }
    }
}

/// On flat rims (elliptical patches, a/b ≈ 0.49) on the closed-form law (the brush is their
/// default) at α = 80° under the heavier load, where OW₁ is in full spin slip and its creep
/// is most of the error, the plant's ratio error is within 15 % of the FASTSIM reference's
/// (plus 2e-6) on the implicit integrator: measured
/// within 0.49 and 0.50 of that allowance at 50 and 120 N. Full slip under spin takes the
/// patch's own Contensou ends (`FlowWeights`); with the circle's the plant is 1.5 and 1.4
/// allowances off (−0.051 % against −0.067 % at 50 N). Over the whole grid of the test above,
/// flat rims on the closed form meet the allowance at 15 of 16 points (docs/contact.md).
#[test]
fn on_flat_rims_spin_saturated_creep_agrees_with_the_fastsim_reference() {
    for n in [50.0, 120.0] {
        let scene = rig_with(
            80.0,
            n,
            0.0005,
            "flat_rim = true\ntraction_law = \"closed_form\"\n",
        );
        let (plant, _, fs) = measure(&scene);
        assert!(
            (plant - fs.ratio_error).abs() <= 0.15 * fs.ratio_error.abs() + 2e-6,
            "{n} N: plant {plant:e}, FASTSIM reference {:e}",
            fs.ratio_error
        );
    }
}

/// With Kalker's simplified theory in time as the contacts' law (`traction_law = "brush"`,
/// the default on flat rims), flat rims meet the FASTSIM reference at every point of the grid on the implicit
/// integrator, and at α = 80° under the heavier load on the exact one: within 15 % of the
/// reference's ratio error plus 2e-6 (measured within 0.08 of that allowance on the implicit),
/// and the plant is the brush's own quasi-static steady state within 2 % plus 1e-7 (1e-6 on the
/// exact integrator).
#[test]
fn on_flat_rims_the_brush_agrees_with_the_fastsim_reference() {
    let mut cases = Vec::new();
    for alpha in [0.0f64, 30.0, 60.0, 80.0] {
        for n in [50.0, 120.0] {
            for load in [0.00005, 0.0005] {
                cases.push((Integrator::Implicit, alpha, n, load));
            }
        }
    }
    for n in [50.0, 120.0] {
        cases.push((Integrator::Exact, 80.0, n, 0.0005));
    }
    let mut worst: f64 = 0.0;
    for (integrator, alpha, n, load) in cases {
        let mut scene = rig_with(alpha, n, load, "flat_rim = true\n");
        scene.set_integrator(integrator);
        let (plant, law, fs) = measure(&scene);
        let case = format!("{integrator:?} α {alpha}° {n} N {load} N·m");
        let allowance = 0.15 * fs.ratio_error.abs() + 2e-6;
        let gap = (plant - fs.ratio_error).abs() / allowance;
        println!(
            "{case}: plant {plant:e}, reference {:e}, {gap:.2} allowances",
            fs.ratio_error
        );
        assert!(
            gap <= 1.0,
            "{case}: plant {plant:e}, FASTSIM reference {:e}",
            fs.ratio_error
        );
        let abs = match integrator {
            Integrator::Implicit => 1e-7,
            Integrator::Exact => 1e-6,
        };
        assert!(
            (plant - law.ratio_error).abs() <= 0.02 * law.ratio_error.abs() + abs,
            "{case}: plant {plant:e}, the brush's steady state {:e}",
            law.ratio_error
        );
        if integrator == Integrator::Implicit {
            worst = worst.max(gap);
        }
    }
    println!("worst on the implicit integrator: {worst:.2} allowances");
}
