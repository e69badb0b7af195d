use nhsim_sim::dynamic::new_plant;
use nhsim_sim::dynamic::params::{DynamicParams, Integrator, RigParams};
use nhsim_sim::dynamic::rig::RigDrive;
use nhsim_sim::{Configuration, Controller};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let alpha: f64 = args[1].parse().unwrap();
    let preload: f64 = args[2].parse().unwrap();
    let integ = match args[3].as_str() {
        "exact" => Integrator::Exact,

        _ => Integrator::Implicit,
    };
    let dt: f64 = args[4].parse().unwrap();
    let dur: f64 = args.get(5).map_or(0.2, |s| s.parse().unwrap());
    let rig = RigParams {
        alpha_rad: alpha.to_radians(),
        input_speed_radps: 10.0,
        load_torque_n_m: 0.0005,
        ramp_s: 0.02,
    };
    let mut p = DynamicParams::prototype_rig(rig, preload);
    p.integrator = integ;
    p.dt_s = dt;

    p.implicit_dt_s = dt;
    let x = Configuration::new(&[rig.alpha_rad], 0.0);
    let mut plant = new_plant(p, &x).unwrap();
    let mut drive = RigDrive {
        input_speed_radps: 10.0,
        ramp_s: 0.02,
        duration_s: dur,
    };
    let n = (dur / dt).round() as usize;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        let t = plant.time();
        let y = plant.encoders();
        drive.sample(t, &y).unwrap();
        if let Err(e) = plant.step(dt, &drive) {
            println!("ERR {e}");
            return;
        }
    }
    let tv = plant.trace_values();
    println!(
        "{:?}",
        plant
            .trace_columns()
            .iter()
            .zip(tv)
            .map(|(c, v)| format!("{c}={v:.4e}"))
            .collect::<Vec<_>>()
    );
    let wall = t0.elapsed().as_secs_f64();
    let r = plant.dynamic_report().unwrap();
    let rg = r.rig.unwrap();
    println!(
        "{:?} dt={dt:e} ratio_err={:.4e} maxN={:.2} gross={:.4} slipfrac={:.3} rtf={:.1}",
        integ,
        rg.ratio_error,
        r.max_normal_force_n,
        r.max_gross_slip_fraction,
        r.max_slip_fraction,
        dur / wall
    );
}
