//! Real-time factor of the dynamic plant at physical SUJ2 stiffness (dt = 1e-5 s): the one-gear
//! rig (α = 30°, 50 N) and the three-gear arm of experiment A. Criterion reports the time per
//! 0.01 s of simulated time; real-time factor = 0.01 s / that time.

use criterion::{criterion_group, criterion_main, Criterion};
use nhsim_sim::chained::ChainedForm;
use nhsim_sim::dynamic::params::{DynamicParams, RigParams};
use nhsim_sim::dynamic::rig::RigDrive;
use nhsim_sim::dynamic::DynamicPlant;
use nhsim_sim::kinematics::GearConstants;
use nhsim_sim::plant::Plant;
use nhsim_sim::polynomial::PolynomialSteering;
use nhsim_sim::time_scaling::TimeScaling;
use nhsim_sim::{Configuration, Controller};

const SIM_S: f64 = 0.01;

fn steps(plant: &mut DynamicPlant, ctrl: &mut dyn Controller, dt: f64) {
    let n = (SIM_S / dt).round() as usize;
    for _ in 0..n {
        let t = plant.time();
        let y = plant.encoders();
        ctrl.sample(t, &y).unwrap();
        plant.step(dt, ctrl).unwrap();
    }
}

fn dynamic(c: &mut Criterion) {
    let mut g = c.benchmark_group("dynamic_plant_10ms_simulated");
    g.sample_size(10);
    let rig = RigParams {
        alpha_rad: 30f64.to_radians(),
        input_speed_radps: 10.0,
        load_torque_n_m: 0.0005,
        ramp_s: 0.0,
    };
    let p = DynamicParams::prototype_rig(rig, 50.0);
    let x = Configuration::new(&[rig.alpha_rad], 0.0);
    let mut plant = DynamicPlant::new(p, &x).unwrap();
    let mut drive = RigDrive {
        input_speed_radps: 10.0,
        ramp_s: 0.0,
        duration_s: 1e9,
    };
    g.bench_function("gear_rig", |b| {
        b.iter(|| steps(&mut plant, &mut drive, 1e-5))
    });

    let kk = [0.1, 0.1, 1.0];
    let form = ChainedForm::new(GearConstants::new(&kk).unwrap());
    let x0 = Configuration::new(&[-20f64.to_radians(); 3], 0.0);
    let goal = Configuration::new(&[20f64.to_radians(); 3], 20.0);
    let mut ctrl = PolynomialSteering::new(
        form,
        goal,
        10.0,
        Some(TimeScaling::Uniform { u1_max: 0.3141 }),
    )
    .unwrap();
    let mut arm = DynamicPlant::new(DynamicParams::prototype_arm(&kk, 50.0), &x0).unwrap();
    g.bench_function("paper_expA_three_gears", |b| {
        b.iter(|| steps(&mut arm, &mut ctrl, 1e-5))
    });
    g.finish();
    for (name, pl) in [("gear_rig", &plant), ("paper_expA_three_gears", &arm)] {
        let st = pl.stage_seconds();
        let total: f64 = st.iter().sum();
        println!(
            "{name}: time per stage — contacts {:.0} %, springs/shafts/loads {:.0} %, rapier step {:.0} %, sensors/guards {:.0} %",
            100.0 * st[0] / total,
            100.0 * st[1] / total,
            100.0 * st[2] / total,
            100.0 * st[3] / total
        );
    }
}

criterion_group!(benches, dynamic);
criterion_main!(benches);
