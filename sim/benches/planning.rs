//! Planning a limit-aware motion of the 4-joint prototype (paper/proto4-limits): the plan's
//! inverse dynamics, every contact's capacity, the time-optimal parametrisation (TOPP-RA) and
//! its refinement against the shafts' ringing — everything the first control sample of
//! `time_scaling.mode = "limits"` does, on one core. Also the feasibility assessment of the
//! plan as timed (`nhsim plan`), and the share of the dynamic plant's run time that the
//! time-dilated feedback of paper/sim4-limits takes (its control samples against the whole
//! loop, over 20 s of simulated time, printed as a percentage).

use criterion::{criterion_group, criterion_main, Criterion};
use nhsim_sim::control::dilation::{Dilated, DilationSpec};
use nhsim_sim::control::polynomial::PolynomialSteering;
use nhsim_sim::control::pseudolinear::{lqr_gains, Pseudolinear};
use nhsim_sim::model::chained::ChainedForm;
use nhsim_sim::model::kinematics::GearConstants;
use nhsim_sim::plant::dynamic::params::DynamicParams;
use nhsim_sim::plant::dynamic::GearModel;
use nhsim_sim::plant::dynamic::GearPlant;
use nhsim_sim::plant::Plant;
use nhsim_sim::{Configuration, Controller};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn proto4() -> (ChainedForm, Configuration, Configuration, Arc<GearModel>) {
    let k = [0.1, 0.1, 0.1, 1.0];
    let form = ChainedForm::new(GearConstants::new(&k).unwrap());
    let x0 = Configuration::new(&[-10f64.to_radians(); 4], 0.0);
    let goal = Configuration::new(&[10f64.to_radians(); 4], 20.0);
    let p = DynamicParams::prototype_arm(&k, 50.0);
    let model = Arc::new(GearModel::compile(&p, &x0).unwrap());
    (form, x0, goal, model)
}

fn planning(c: &mut Criterion) {
    let (form, x0, goal, model) = proto4();
    let mut g = c.benchmark_group("planning_proto4");
    g.sample_size(10);
    g.bench_function("limits_time_scaling", |b| {
        b.iter(|| {
            let mut law =
                PolynomialSteering::within_limits(form, goal, 10.0, model.clone(), 0.8, None)
                    .unwrap();
            law.sample(0.0, &x0).unwrap();
            law.plan_report().unwrap().duration_s
        })
    });
    let mut law =
        PolynomialSteering::within_limits(form, goal, 10.0, model.clone(), 0.8, None).unwrap();
    law.sample(0.0, &x0).unwrap();
    let (path, timed) = law.planned().unwrap();
    g.bench_function("feasibility_report", |b| {
        b.iter(|| {
            model
                .assess(path, &|t| timed.timing(t), timed.duration())
                .report()
                .peak_ratio
        })
    });
    g.finish();
}

/// paper/sim4-limits on the implicit plant for `sim_s` of simulated time: (time in the
/// controller's samples, time in the whole loop).
fn dilated_sim4(sim_s: f64) -> (Duration, Duration) {
    let k = [0.1, 0.1, 1.0];
    let gears = GearConstants::new(&k).unwrap();
    let form = ChainedForm::new(gears);
    let x0 = Configuration::new(&[10f64.to_radians(); 3], 6.544);
    let goal = Configuration::new(&[-10f64.to_radians(); 3], 0.0);
    let q = nalgebra::DMatrix::identity(3, 3);
    let gains = lqr_gains(4, -0.3272, &q, 0.1).unwrap();
    let law = Pseudolinear::new(form, &goal, -0.3272, &gains).unwrap();
    let p = DynamicParams::prototype_arm(&k, 50.0);
    let model = GearModel::compile(&p, &x0).unwrap();
    let dt = p.step_s();
    let spec = DilationSpec {
        margin: 0.8,
        update_s: 0.02,
        end_s: Some(20.0),
    };
    let mut ctrl = Dilated::new(law, gears, Arc::new(model.clone()), spec);
    let mut plant = GearPlant::new(model);
    let (mut in_ctrl, start) = (Duration::ZERO, Instant::now());
    for _ in 0..(sim_s / dt).round() as usize {
        let t = plant.time();
        let y = plant.measure();
        let s0 = Instant::now();
        ctrl.sample(t, &y).unwrap();
        in_ctrl += s0.elapsed();
        plant.step(dt, &ctrl).unwrap();
    }
    (in_ctrl, start.elapsed())
}

fn dilation_share(_c: &mut Criterion) {
    let (ctrl, total) = dilated_sim4(20.0);
    println!(
        "time_dilation_share/paper_sim4_limits: the dilated law's samples take {:.1} % of the loop ({:.3} s of {:.3} s for 20 s simulated)",
        100.0 * ctrl.as_secs_f64() / total.as_secs_f64(),
        ctrl.as_secs_f64(),
        total.as_secs_f64()
    );
}

criterion_group!(benches, planning, dilation_share);
criterion_main!(benches);
