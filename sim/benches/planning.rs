//! Planning a limit-aware motion of the 4-joint prototype (paper/proto4-limits): the plan's
//! inverse dynamics, every contact's capacity, the time-optimal parametrisation (TOPP-RA) and
//! its refinement against the shafts' ringing — everything the first control sample of
//! `time_scaling.mode = "limits"` does, on one core. Also the feasibility assessment of the
//! plan as timed (`nhsim plan`).

use criterion::{criterion_group, criterion_main, Criterion};
use nhsim_sim::control::polynomial::PolynomialSteering;
use nhsim_sim::model::chained::ChainedForm;
use nhsim_sim::model::kinematics::GearConstants;
use nhsim_sim::plant::dynamic::params::DynamicParams;
use nhsim_sim::plant::dynamic::GearModel;
use nhsim_sim::{Configuration, Controller};
use std::sync::Arc;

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

criterion_group!(benches, planning);
criterion_main!(benches);
