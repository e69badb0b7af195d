//! The subcommands, and the one way every command runs a scene ([`simulate`]).

pub mod check;
pub mod contact;
pub mod run;
pub mod scenes;
pub mod sweep;

use crate::Failure;
use anyhow::anyhow;
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::plant::dynamic::GearPlant;
use nhsim_sim::plant::kinematic::KinematicPlant;
use nhsim_sim::plant::Plant;
use nhsim_sim::run::metrics::{error_index_deg, RunMetrics, RunSummary};
use nhsim_sim::run::{run, Observer, RunSpec};
use nhsim_sim::Configuration;
use nhsim_sim::SimError;

/// Runs `scene` on `plant`, reporting to `observers`, and summarises it.
pub fn simulate(
    scene: &Scene,
    plant: PlantKind,
    observers: &mut [&mut dyn Observer],
) -> Result<RunSummary, Failure> {
    let input = |e: String| Failure::Input(anyhow!("{}: {e}", scene.file));
    let mut ctrl = scene
        .build_controller()
        .map_err(|e| input(format!("controller: {e}")))?;
    let (initial, target) = match &scene.arm {
        Some(a) => (a.initial, a.target),
        None => {
            let alpha = scene.dynamic.rig.map_or(0.0, |r| r.alpha_rad);
            let x = Configuration::new(&[alpha], 0.0);
            (x, x)
        }
    };
    let mut model: Box<dyn Plant> = match plant {
        PlantKind::Kinematic => {
            let arm = scene
                .arm
                .as_ref()
                .ok_or_else(|| input("a [rig] scene runs on the dynamic plant only".into()))?;
            Box::new(KinematicPlant::new(arm.gears, initial))
        }
        PlantKind::Dynamic => Box::new(GearPlant::new(scene.model.clone())),
    };
    let mut metrics = RunMetrics::default();
    let spec = RunSpec {
        dt: match plant {
            PlantKind::Kinematic => scene.dt_s,
            PlantKind::Dynamic => scene.dynamic.step_s(),
        },
        duration: scene.duration_s,
    };
    let outcome = {
        let mut all: Vec<&mut dyn Observer> = Vec::with_capacity(observers.len() + 1);
        all.push(&mut metrics);
        for o in observers.iter_mut() {
            all.push(&mut **o);
        }
        run(model.as_mut(), ctrl.as_mut(), spec, &mut all)
    }
    .map_err(|e: SimError| Failure::Sim(anyhow!("{}: {e}", scene.name)))?;
    let last = metrics
        .last
        .ok_or_else(|| Failure::Sim(anyhow!("{}: the run reported no frame", scene.name)))?;
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    Ok(RunSummary {
        scene: scene.name.clone(),
        plant: plant.name().into(),
        controller: ctrl.name().into(),
        joints: last.joints(),
        duration_s: outcome.duration_s,
        steps: outcome.steps,
        dt_s: spec.dt,
        final_theta_deg: deg(last.theta()),
        target_theta_deg: deg(target.theta()),
        final_phi_rad: last.phi,
        target_phi_rad: target.phi,
        error_index_deg: error_index_deg(last.theta(), target.theta()),
        max_abs_u1: metrics.max_abs_u1,
        max_abs_u2: metrics.max_abs_u2,
        max_abs_theta_deg: deg(&metrics.max_abs_theta),
        time_scale_factor: ctrl.time_scale_factor(),
        wall_s: outcome.wall_s,
        real_time_factor: outcome.duration_s / outcome.wall_s.max(1e-12),
        dynamic: model.dynamic_report(),
    })
}

/// Switches the scene's dynamic plant to the reference integrator (`--exact`).
pub fn make_exact(scene: &mut Scene) {
    scene.dynamic.integrator = nhsim_sim::plant::dynamic::Integrator::Exact;
    scene
        .model
        .set_integrator(nhsim_sim::plant::dynamic::Integrator::Exact);
}

/// Loads a scene argument, classifying a failure as bad input.
pub fn load_scene(arg: &str) -> Result<Scene, Failure> {
    nhsim_scenes::load(arg).map_err(|e| Failure::Input(e.into()))
}
