//! The rig's ratio error on the dynamic plant against its quasi-static steady state with
//! FASTSIM at every contact, and the error's split into its parts.
//!
//! `cargo run --release --example rig_reference [-- --exact] [--flat] [--brush | --closed-form]`
//! (`--flat`: flat rims, whose contacts take Kalker's simplified theory in time, the brush, by
//! default; `--brush`, `--closed-form`: that law, or the closed-form one, whatever the rim)
use nhsim::cmd::simulate;
use nhsim_scenes::builtin::{builtin_path, BUILTIN};
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::plant::dynamic::reference::SteadyLaw::{Fastsim, Runtime};
use nhsim_sim::plant::dynamic::Integrator;

fn main() {
    let exact = std::env::args().any(|a| a == "--exact");
    let flat = std::env::args().any(|a| a == "--flat");
    let brush = std::env::args().any(|a| a == "--brush");
    let closed_form = std::env::args().any(|a| a == "--closed-form");
    let src = BUILTIN.iter().find(|(n, _)| *n == "gear/rig").unwrap().1;
    let pct = |x: f64| format!("{:+.4} %", 100.0 * x).replace('-', "−");
    // The last column: the plant's gap to the reference over the allowance 15 % of the
    // reference's error plus 2e-6 (tests/reference.rs holds it under 1 on the crowned rims).
    println!("| α | N | load | plant | FASTSIM steady | law steady | contact angle | radii, axis | IW creep | OW₁ creep | rest | gap / allowance |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for alpha in [0.0f64, 30.0, 60.0, 80.0] {
        for n in [50.0, 120.0] {
            for load in [0.00005, 0.0005] {
                let text = src
                    .replace("alpha_deg = 30.0", &format!("alpha_deg = {alpha}"))
                    .replace("preload_n = 50.0", &format!("preload_n = {n}"))
                    .replace(
                        "load_torque_n_m = 0.0005",
                        &format!("load_torque_n_m = {load}"),
                    );
                let text = if flat {
                    text.replace("[dynamic]\n", "[dynamic]\nflat_rim = true\n")
                } else {
                    text
                };
                let law = match (brush, closed_form) {
                    (true, _) => "traction_law = \"brush\"\n",
                    (false, true) => "traction_law = \"closed_form\"\n",
                    _ => "",
                };
                let text = text.replace("[dynamic]\n", &format!("[dynamic]\n{law}"));
                let mut scene = Scene::parse("gear/rig", &builtin_path("gear/rig"), &text).unwrap();
                if exact {
                    scene.set_integrator(Integrator::Exact);
                }
                let s = simulate(&scene, PlantKind::Dynamic, &mut []).unwrap();
                let plant = s.rig_ratio_error().expect("measured");
                let m = &scene.model;
                let rt = m.rig_steady([Runtime; 5]).unwrap();
                let fs = m.rig_steady_from([Fastsim; 5], Some(&rt)).unwrap();
                let p = fs.split;
                println!(
                    "| {alpha}° | {n} N | {} mN·m | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
                    load * 1e3,
                    pct(plant),
                    pct(fs.ratio_error),
                    pct(rt.ratio_error),
                    pct(p.contact_angle),
                    pct(p.radii_and_axis),
                    pct(p.iw_creep),
                    pct(p.ow1_creep),
                    pct(p.rest),
                    (plant - fs.ratio_error).abs() / (0.15 * fs.ratio_error.abs() + 2e-6)
                );
            }
        }
    }
}
