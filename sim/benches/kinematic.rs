//! Speed of the kinematic core: one chained-form conversion (forward chart with input map, and
//! inverse) and whole runs of simulation 4 on the kinematic plant, reported as steps per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nhsim_sim::control::pseudolinear::{lqr_gains, Pseudolinear};
use nhsim_sim::model::chained::ChainedForm;
use nhsim_sim::model::kinematics::GearConstants;
use nhsim_sim::plant::kinematic::KinematicPlant;
use nhsim_sim::run::{run, RunSpec};
use nhsim_sim::Configuration;
use std::hint::black_box;

fn chained(c: &mut Criterion) {
    let mut g = c.benchmark_group("chained_form");
    for joints in [3usize, 7] {
        let k: Vec<f64> = vec![0.1; joints - 1].into_iter().chain([1.0]).collect();
        let form = ChainedForm::new(GearConstants::new(&k).unwrap());
        let x = Configuration::new(&vec![0.2; joints], 1.0);
        let z = form.to_chained(&x).unwrap();
        g.throughput(Throughput::Elements(1));
        g.bench_function(format!("chart_n{}", joints + 1), |b| {
            b.iter(|| form.chart(black_box(&x)).unwrap())
        });
        g.bench_function(format!("inverse_n{}", joints + 1), |b| {
            b.iter(|| form.from_chained(black_box(&z)))
        });
    }
    g.finish();
}

fn plant(c: &mut Criterion) {
    let k = GearConstants::new(&[0.1, 0.1, 1.0]).unwrap();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&[10f64.to_radians(); 3], 6.544);
    let target = Configuration::new(&[-10f64.to_radians(); 3], 0.0);
    let gains = lqr_gains(4, -0.3272, &nalgebra::DMatrix::identity(3, 3), 0.1).unwrap();
    let steps = 20_000u64;
    let mut g = c.benchmark_group("kinematic_plant");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(20);
    g.bench_function("sim4_20s_dt1e-3_steps", |b| {
        b.iter(|| {
            let mut ctrl = Pseudolinear::new(form, &target, -0.3272, &gains).unwrap();
            let mut p = KinematicPlant::new(k, x0);
            run(
                &mut p,
                &mut ctrl,
                RunSpec {
                    dt: 1e-3,
                    duration: Some(20.0),
                },
                &mut [],
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, chained, plant);
criterion_main!(benches);
