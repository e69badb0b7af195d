use nhsim_sim::chained::ChainedForm;
use nhsim_sim::dynamic::params::DynamicParams;
use nhsim_sim::dynamic::DynamicPlant;
use nhsim_sim::kinematics::GearConstants;
use nhsim_sim::metrics::{error_index_deg, RunMetrics};
use nhsim_sim::polynomial::PolynomialSteering;
use nhsim_sim::run::{run, RunSpec};
use nhsim_sim::time_scaling::TimeScaling;
use nhsim_sim::Configuration;
#[test]
fn probe_arm() {
    let kk = [0.1, 0.1, 1.0];
    let k = GearConstants::new(&kk).unwrap();
    let form = ChainedForm::new(k);
    let d = |v: f64| v.to_radians();
    let x0 = Configuration::new(&[d(-20.0); 3], 0.0);
    let goal = Configuration::new(&[d(20.0); 3], 20.0);
    let mut c = PolynomialSteering::new(
        form,
        goal,
        10.0,
        Some(TimeScaling::Uniform { u1_max: 0.3141 }),
    )
    .unwrap();
    let p = DynamicParams::prototype_arm(&kk, 50.0);
    let mut plant = DynamicPlant::new(p, &x0).unwrap();
    let mut m = RunMetrics::default();
    let t0 = std::time::Instant::now();
    let out = run(
        &mut plant,
        &mut c,
        RunSpec {
            dt: 1e-5,
            duration: Some(2.0),
        },
        &mut [&mut m],
    );
    eprintln!("out {out:?} wall {:.2}", t0.elapsed().as_secs_f64());
    let last = m.last.unwrap();
    eprintln!(
        "theta {:?} phi {}",
        last.theta()
            .iter()
            .map(|t| t.to_degrees())
            .collect::<Vec<_>>(),
        last.phi
    );
    let mut kp = nhsim_sim::kinematic_plant::KinematicPlant::new(k, x0);
    let mut c2 = PolynomialSteering::new(
        form,
        goal,
        10.0,
        Some(TimeScaling::Uniform { u1_max: 0.3141 }),
    )
    .unwrap();
    let mut m2 = RunMetrics::default();
    run(
        &mut kp,
        &mut c2,
        RunSpec {
            dt: 1e-3,
            duration: Some(2.0),
        },
        &mut [&mut m2],
    )
    .unwrap();
    let l2 = m2.last.unwrap();
    eprintln!(
        "kin theta {:?} phi {}",
        l2.theta()
            .iter()
            .map(|t| t.to_degrees())
            .collect::<Vec<_>>(),
        l2.phi
    );
    eprintln!("E between {}", error_index_deg(last.theta(), l2.theta()));
    let r = plant.report();
    eprintln!("motors {:?}", r.motors);
    for g in &r.gears {
        for c in &g.contacts {
            eprintln!(
                "g{} {} N {:.1} slipfrac {:.3} util {:.2}",
                g.joint, c.name, c.max_normal_force_n, c.slip_fraction, c.max_traction_ratio
            );
        }
    }
}
