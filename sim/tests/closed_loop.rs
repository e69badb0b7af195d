//! The paper's laws on the kinematic plant: the properties Section V claims for each.

use nhsim_sim::control::polynomial::PolynomialSteering;
use nhsim_sim::control::pseudolinear::{lqr_gains, Pseudolinear};
use nhsim_sim::control::shift::shift_to_target;
use nhsim_sim::control::sordalen::{Sordalen, SordalenGains};
use nhsim_sim::control::time_scaling::TimeScaling;
use nhsim_sim::model::chained::ChainedForm;
use nhsim_sim::model::kinematics::GearConstants;
use nhsim_sim::plant::kinematic::KinematicPlant;
use nhsim_sim::run::metrics::{error_index_deg, RunMetrics};
use nhsim_sim::run::{run, Frame, Observer, RunSpec};
use nhsim_sim::{Configuration, Controller};

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|d| d.to_radians()).collect()
}

fn prototype() -> GearConstants {
    GearConstants::new(&[0.1, 0.1, 1.0]).unwrap()
}

fn run_kinematic(
    k: GearConstants,
    x0: Configuration,
    ctrl: &mut dyn Controller,
    dt: f64,
    duration: Option<f64>,
    extra: &mut dyn Observer,
) -> (RunMetrics, f64) {
    let mut plant = KinematicPlant::new(k, x0);
    let mut m = RunMetrics::default();
    let out = run(
        &mut plant,
        ctrl,
        RunSpec { dt, duration },
        &mut [&mut m, extra],
    )
    .unwrap();
    (m, out.duration_s)
}

struct Nothing;
impl Observer for Nothing {
    fn observe(&mut self, _: &Frame) -> Result<(), String> {
        Ok(())
    }
}

fn steer(joints: usize, k_joint: f64, swing_deg: f64, phi_t: f64, dt: f64) -> f64 {
    let k: Vec<f64> = vec![k_joint; joints - 1].into_iter().chain([1.0]).collect();
    let k = GearConstants::new(&k).unwrap();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&deg(&vec![-swing_deg; joints]), 0.0);
    let goal = Configuration::new(&deg(&vec![swing_deg; joints]), phi_t);
    let mut c = PolynomialSteering::new(form, goal, 10.0, None).unwrap();
    let (m, dur) = run_kinematic(k, x0, &mut c, dt, None, &mut Nothing);
    assert!((dur - 10.0).abs() < 1e-12);
    error_index_deg(m.last.unwrap().theta(), goal.theta())
}

#[test]
fn polynomial_steering_lands_on_target() {
    // Simulation 1: k = (0.1, 0.1, 1), −20° → +20°, φ: 0 → 20 rad, T = 10 s, the scene's dt.
    let e = steer(3, 0.1, 20.0, 20.0, 1e-3);
    assert!(e < 1e-6, "sim 1: E = {e:e}°");
    // n = 3…6 with k = 1, −10° → +10° (±5° at n = 6), φ: 0 → 2 rad. RK4 is O(dt⁴): 2.5e-4 s.
    for joints in 2..=5 {
        let swing = if joints == 5 { 5.0 } else { 10.0 };
        let e = steer(joints, 1.0, swing, 2.0, 2.5e-4);
        assert!(e < 1e-6, "n = {}: E = {e:e}°", joints + 1);
    }
}

/// A run longer than its plan rests at the plan's end point: the step that starts a rounding
/// error of the summed steps before the plan ends, or straddles the end, is not averaged
/// across the command's jump to 0 (that left paper simulation 1 run for 11 s at
/// E = 9.9e-3°, φ 3.3e-4 rad past its target: a sixth of the last command for one step).
#[test]
fn a_run_longer_than_its_plan_rests_on_the_plans_end_point() {
    let k = prototype();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&deg(&[-20.0; 3]), 0.0);
    let goal = Configuration::new(&deg(&[20.0; 3]), 20.0);
    // 11 s on the 1 ms grid (the end at 10 s meets the summed steps within rounding), and
    // 11 s on a 0.7 ms grid (10 s falls inside a step).
    for dt in [1e-3, 7e-4] {
        let mut c = PolynomialSteering::new(form, goal, 10.0, None).unwrap();
        let (m, dur) = run_kinematic(k, x0, &mut c, dt, Some(11.0), &mut Nothing);
        assert!((dur - 11.0).abs() < 1e-9);
        let last = m.last.unwrap();
        let e = error_index_deg(last.theta(), goal.theta());
        assert!(e < 1e-6, "dt = {dt}: E = {e:e}°");
        assert!(
            (last.phi - 20.0).abs() < 1e-9,
            "dt = {dt}: φ = {}",
            last.phi
        );
    }
}

#[test]
fn polynomial_steering_error_at_seven_dimensions_is_pure_integration_error() {
    // At n = 7 even ±5° drives θ₁ to 88° and |u₁| to 270 rad/s (the ill-conditioning Section V
    // reports for many joints), so E at an affordable dt is RK4's error: it must fall as dt⁴.
    let e1 = steer(6, 1.0, 5.0, 2.0, 5e-4);
    let e2 = steer(6, 1.0, 5.0, 2.0, 2.5e-4);
    assert!(e2 < 1e-4, "E = {e2:e}°");
    let order = (e1 / e2).log2();
    assert!(
        (order - 4.0).abs() < 0.5,
        "observed order {order} (E {e1:e} → {e2:e})"
    );
}

#[test]
fn uniform_time_scaling_keeps_the_path_and_respects_the_u1_limit() {
    let k = prototype();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&deg(&[-20.0; 3]), 0.0);
    let goal = Configuration::new(&deg(&[20.0; 3]), 20.0);
    for scaling in [
        TimeScaling::Uniform { u1_max: 0.3141 },
        TimeScaling::Saturating { u1_max: 0.3141 },
    ] {
        let mut c = PolynomialSteering::new(form, goal, 10.0, Some(scaling)).unwrap();
        let (m, dur) = run_kinematic(k, x0, &mut c, 1e-3, None, &mut Nothing);
        let e = error_index_deg(m.last.unwrap().theta(), goal.theta());
        assert!(e < 1e-5, "{scaling:?}: E = {e:e}°");
        assert!(dur > 10.0, "{scaling:?} must slow the plan down");
        assert!(
            m.max_abs_u1 <= 0.3141 * (1.0 + 1e-3),
            "{scaling:?}: max |u1| = {}",
            m.max_abs_u1
        );
    }
}

/// Records ‖q̄‖ at the start of every Sørdalen period.
struct PeriodNorms {
    form: ChainedForm,
    target: nhsim_sim::model::chained::ChainedCoords,
    period: f64,
    next: f64,
    norms: Vec<f64>,
}

impl Observer for PeriodNorms {
    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        if f.t >= self.next - 1e-9 {
            let z = shift_to_target(&self.form.to_chained(f.y).unwrap(), &self.target);
            let q: f64 = z.as_slice()[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            self.norms.push(q);
            self.next += self.period;
        }
        Ok(())
    }
}

#[test]
fn sordalen_shrinks_the_state_by_a_steady_factor_per_period() {
    // Simulation 3: k = (0.1, 0.1, 1), θ(0) = 10°, target 0, T = 2π, λ = 0.5, κ = 1.5, K = 10.
    let k = prototype();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&deg(&[10.0; 3]), 0.0);
    let target = Configuration::new(&[0.0; 3], 0.0);
    let period = 2.0 * std::f64::consts::PI;
    let gains = SordalenGains {
        lambda: vec![0.5; 3],
        kappa: 1.5,
        gamma_max: 10.0,
        period_s: period,
    };
    let mut c = Sordalen::new(form, &target, gains).unwrap();
    let mut obs = PeriodNorms {
        form,
        target: form.to_chained(&target).unwrap(),
        period,
        next: 0.0,
        norms: vec![],
    };
    let (m, _) = run_kinematic(k, x0, &mut c, 1e-3, Some(60.0), &mut obs);
    let n = &obs.norms;
    eprintln!("‖q‖ per period: {n:?}");
    eprintln!(
        "final θ [deg]: {:?}",
        m.last
            .unwrap()
            .theta()
            .iter()
            .map(|t| t.to_degrees())
            .collect::<Vec<_>>()
    );
    // Exponential convergence: after the first two periods (transient), every period multiplies
    // ‖q‖ by the same factor ρ < 1, to within 5 % (measured here: ρ ≈ 0.85 for these gains).
    assert!(n.len() >= 9, "60 s is 9 full periods of 2π s");
    let tail = &n[2..];
    let ratios: Vec<f64> = tail.windows(2).map(|w| w[1] / w[0]).collect();
    let mean = (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len() as f64).exp();
    eprintln!("ratios {ratios:?}, geometric mean {mean}");
    assert!(mean < 0.95, "no contraction: mean factor {mean}");
    for r in &ratios {
        assert!(
            (r / mean - 1.0).abs() < 0.05,
            "ratio {r} vs mean {mean}: not exponential"
        );
    }
}

#[test]
fn pseudolinear_loop_approaches_its_target() {
    // Simulation 4: a₀ = −0.3272, θ(0) = 10°, θd = −10°, φ(0) = 6.544, φd = 0, LQR Q = I, R = 0.1.
    let k = prototype();
    let form = ChainedForm::new(k);
    let x0 = Configuration::new(&deg(&[10.0; 3]), 6.544);
    let target = Configuration::new(&deg(&[-10.0; 3]), 0.0);
    let gains = lqr_gains(4, -0.3272, &nalgebra::DMatrix::identity(3, 3), 0.1).unwrap();
    let mut c = Pseudolinear::new(form, &target, -0.3272, &gains).unwrap();
    let e0 = error_index_deg(x0.theta(), target.theta());
    let (m, dur) = run_kinematic(k, x0, &mut c, 1e-3, Some(20.0), &mut Nothing);
    let e = error_index_deg(m.last.unwrap().theta(), target.theta());
    eprintln!("sim4: E(0) = {e0}°, E(20 s) = {e}°, duration {dur}");
    // docs/paper-notes.md, note 12: an independent implementation ends with E of several degrees at 20 s, not the
    // paper's 1°. Required here: the loop approaches the target, E(20 s) well below E(0) = 60°.
    assert!(e < 0.25 * e0, "E = {e}°");
}
