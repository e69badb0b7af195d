//! Time-polynomial open-loop steering of the chained form, Section V-A, (33)–(34)
//! (Tilbury, Murray & Sastry 1995, ref. [47]):
//!
//! v₁ = b₀, v₂ = c₀ + c₁t + … + c_{n−2}t^{n−2}, with b₀ = (z₁(T) − z₁(0))/T and
//! M c + N z̲(0) = z̲(T), M_{ij} = b₀^{i−1}(j−1)! T^{i+j−1}/(i+j−1)!,
//! N_{ij} = (b₀T)^{i−j}/(i−j)! for i ≥ j (0 above the diagonal).
//!
//! The chained-form trajectory is then a polynomial in t known in closed form,
//! zᵢ(t) = Σ_{j=2}^{i} zⱼ(0)(b₀t)^{i−j}/(i−j)! + b₀^{i−2} Σ_k c_k k! t^{k+i−1}/(k+i−1)!,
//! so the motor inputs u(t) = g⁻¹(x(t)) v(t) with x(t) = h⁻¹(z(t)) are available at any t
//! without reading the plant: the law is truly open loop, as in experiment A.

use crate::config::{Command, Configuration, MAX_DIM};
use crate::control::time_scaling::{TimeScaled, TimeScaling};
use crate::control::topp::{fastest, PathLimits, PlanReport, Timing};
use crate::control::{ControlError, Controller};
use crate::model::chained::{ChainedCoords, ChainedForm};
use crate::model::jet::{factorial, Scalar};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// An open-loop input trajectory u(t) on [0, duration].
pub trait OpenLoopPlan {
    /// Length of the plan [s].
    fn duration(&self) -> f64;
    /// The inputs at t ∈ [0, duration] [rad/s].
    fn inputs(&self, t: f64) -> Result<Command, ControlError>;
    /// Where along its underlying path (in that path's own time s) the plan is at t, and how
    /// fast: s = t, ṡ = 1 unless re-timed.
    fn timing(&self, t: f64) -> Timing {
        Timing {
            s: t.clamp(0.0, self.duration()),
            sd: 1.0,
            sdd: 0.0,
        }
    }
}

/// The polynomial steering plan from z(0) to z(T).
#[derive(Clone, Debug)]
pub struct PolynomialPlan {
    form: ChainedForm,
    z0: ChainedCoords,
    b0: f64,
    c: [f64; MAX_DIM],
    t_final: f64,
}

impl PolynomialPlan {
    /// Plans a steering from `start` to `goal` in time `t_final` [s]; `goal.phi` is z₁(T).
    pub fn new(
        form: ChainedForm,
        start: &Configuration,
        goal: &Configuration,
        t_final: f64,
    ) -> Result<Self, ControlError> {
        if !(t_final.is_finite() && t_final > 0.0) {
            return Err(ControlError::Plan(format!(
                "duration T = {t_final} s must be > 0"
            )));
        }
        let z0 = form.to_chained(start)?;
        let z_t = form.to_chained(goal)?;
        let n = form.dim();
        let b0 = (z_t.get(1) - z0.get(1)) / t_final;
        if b0 == 0.0 {
            return Err(ControlError::Plan(
                "φ(T) equals φ(0): b₀ = 0 makes M singular; choose a different target φ".into(),
            ));
        }
        let m = n - 1;
        // Equilibrated system: with rows scaled by (b₀T)^{i−1} and cᵢ₋₁ = ĉᵢ/Tⁱ, M becomes the
        // constant Hilbert-like matrix M̂ᵢⱼ = (j−1)!/(i+j−1)!, far better conditioned than M
        // (whose entries span T^{2n−3}).
        let big_m = DMatrix::from_fn(m, m, |r, col| {
            let (i, j) = (r + 1, col + 1);
            factorial(j - 1) / factorial(i + j - 1)
        });
        let rhs = DVector::from_fn(m, |r, _| {
            let i = r + 1;
            let mut nz = 0.0;
            for j in 1..=i {
                nz += (b0 * t_final).powi((i - j) as i32) / factorial(i - j) * z0.get(j + 1);
            }
            (z_t.get(i + 1) - nz) / ((b0 * t_final).powi(i as i32 - 1) * t_final)
        });
        let lu = big_m.clone().lu();
        let mut sol = lu.solve(&rhs).ok_or_else(|| {
            ControlError::Plan("the matrix M of (34) is singular for this T and b₀".into())
        })?;
        // one step of iterative refinement
        let resid = &rhs - &big_m * &sol;
        if let Some(d) = lu.solve(&resid) {
            sol += d;
        }
        for (k, v) in sol.iter_mut().enumerate() {
            *v /= t_final.powi(k as i32);
        }
        let mut c = [0.0; MAX_DIM];
        for (k, v) in sol.iter().enumerate() {
            c[k] = *v;
        }
        Ok(Self {
            form,
            z0,
            b0,
            c,
            t_final,
        })
    }

    /// Chained inputs (v₁, v₂) at t, (33)–(34).
    pub fn chained_inputs(&self, t: f64) -> (f64, f64) {
        let n = self.form.dim();
        let v2 = (0..n - 1).rev().fold(0.0, |acc, k| acc * t + self.c[k]);
        (self.b0, v2)
    }

    /// The planned chained state z(t).
    pub fn chained_state(&self, t: f64) -> ChainedCoords {
        let n = self.form.dim();
        ChainedCoords::new(&self.chained_state_in(t)[..n])
    }

    /// z(t) on any scalar (z₁…zₙ, padded): with a dual number for t, z comes with its exact
    /// time derivatives — the plan is a polynomial in t.
    pub fn chained_state_in<T: Scalar>(&self, t: T) -> [T; MAX_DIM] {
        let n = self.form.dim();
        let mut z = [T::zero(); MAX_DIM];
        for (i, zi) in z.iter_mut().enumerate().take(n) {
            *zi = T::from(self.z0.get(i + 1));
        }
        z[0] = t * self.b0 + self.z0.get(1);
        for i in 2..=n {
            let mut zi = T::zero();
            for j in 2..=i {
                zi += (t * self.b0).powi((i - j) as i32) * self.z0.get(j) / factorial(i - j);
            }
            let bp = self.b0.powi(i as i32 - 2);
            for k in 0..n - 1 {
                let p = k + i - 1;
                zi += t.powi(p as i32) * (bp * self.c[k] * factorial(k)) / factorial(p);
            }
            z[i - 1] = zi;
        }
        z
    }

    /// Where, of `samples` (≥ 2) evenly spaced instants in [0, T], the planned path comes
    /// closest to the chart's singularity |θᵢ| = 90° of Corollary 1: (t [s], 1-based joint,
    /// θ [rad]). θ_{n−1} = zₙ is a polynomial in t and the other joints come from atan, so the
    /// path stays inside the chart, but a plan over almost no travel of φ (zₙ's coefficients
    /// grow as 1/Δφⁿ⁻²) presses a joint against its edge, where the inputs grow as 1/cos θ
    /// without bound. A sampled search: an excursion between two samples is not seen.
    pub fn nearest_singularity(&self, samples: usize) -> (f64, usize, f64) {
        let samples = samples.max(2);
        let mut worst: (f64, usize, f64) = (0.0, 1, 0.0);
        for k in 0..samples {
            let t = self.t_final * k as f64 / (samples - 1) as f64;
            let x = self.form.from_chained(&self.chained_state(t));
            for (j, &th) in x.theta().iter().enumerate() {
                if th.is_nan() || th.abs() > worst.2.abs() {
                    worst = (t, j + 1, th);
                }
            }
        }
        worst
    }

    /// The chained form this plan steers.
    pub fn form(&self) -> &ChainedForm {
        &self.form
    }
}

impl OpenLoopPlan for PolynomialPlan {
    fn duration(&self) -> f64 {
        self.t_final
    }

    fn inputs(&self, t: f64) -> Result<Command, ControlError> {
        let t = t.clamp(0.0, self.t_final);
        let x = self.form.from_chained(&self.chained_state(t));
        let pt = self.form.chart(&x)?;
        let (v1, v2) = self.chained_inputs(t);
        Ok(pt.manipulator_inputs(v1, v2))
    }
}

/// A plan under way: when it started, its path, and the path as timed.
struct Started {
    t0: f64,
    path: PolynomialPlan,
    timed: Box<dyn OpenLoopPlan + Send>,
}

/// A limit-aware re-timing: the mechanism's limits, the fraction of each capacity the motion may
/// use, and the shaping window [s].
#[derive(Clone)]
struct Limits {
    model: Arc<dyn PathLimits>,
    margin: f64,
    window_s: Option<f64>,
}

/// The open-loop steering controller of experiment A: plans a [`PolynomialPlan`] from the
/// encoder reading at its first sample, optionally re-timed by a [`TimeScaling`], then plays
/// the inputs back by time alone. After the plan ends it commands zero.
pub struct PolynomialSteering {
    form: ChainedForm,
    goal: Configuration,
    t_final: f64,
    scaling: Option<TimeScaling>,
    limits: Option<Limits>,
    plan: Option<Started>,
    scale_factor: Option<f64>,
    report: Option<PlanReport>,
}

impl PolynomialSteering {
    /// Steering to `goal` (its φ is φ(T)) in `t_final` [s] before any time scaling.
    pub fn new(
        form: ChainedForm,
        goal: Configuration,
        t_final: f64,
        scaling: Option<TimeScaling>,
    ) -> Result<Self, ControlError> {
        ChainedForm::check_domain(goal.theta())?;
        Ok(Self {
            form,
            goal,
            t_final,
            scaling,
            limits: None,
            plan: None,
            scale_factor: None,
            report: None,
        })
    }

    /// Steering to `goal` along the polynomial plan of duration `t_final`, re-timed to the
    /// fastest rest-to-rest motion that keeps every requirement of `limits` within `margin`
    /// (∈ (0, 1]) of its capacity ([`crate::control::topp::fastest`]), played through a
    /// moving average of `window_s` [s] ([`crate::control::topp::Profile::shaped`]; `None`: the mechanism's slowest
    /// mode along the path, [`crate::control::topp::slowest_period`]).
    pub fn within_limits(
        form: ChainedForm,
        goal: Configuration,
        t_final: f64,
        limits: Arc<dyn PathLimits>,
        margin: f64,
        window_s: Option<f64>,
    ) -> Result<Self, ControlError> {
        let mut s = Self::new(form, goal, t_final, None)?;
        s.limits = Some(Limits {
            model: limits,
            margin,
            window_s,
        });
        Ok(s)
    }
}

impl PolynomialSteering {
    /// After the first sample: the planned path and the plan as timed (re-timed, if it is).
    pub fn planned(&self) -> Option<(&PolynomialPlan, &dyn OpenLoopPlan)> {
        self.plan
            .as_ref()
            .map(|p| (&p.path, p.timed.as_ref() as &dyn OpenLoopPlan))
    }
}

impl Controller for PolynomialSteering {
    fn name(&self) -> &'static str {
        "polynomial"
    }

    fn sample(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError> {
        if self.plan.is_none() {
            let plan = PolynomialPlan::new(self.form, y, &self.goal, self.t_final)?;
            let timed: Box<dyn OpenLoopPlan + Send> = match (&self.limits, self.scaling) {
                (Some(l), _) => {
                    let planned = fastest(&plan, l.model.as_ref(), l.margin, l.window_s)
                        .map_err(|e| ControlError::Plan(e.to_string()))?;
                    self.report = Some(planned.report(l.margin));
                    Box::new(TimeScaled::profiled(plan.clone(), planned.profile))
                }
                (None, None) => Box::new(plan.clone()),
                (None, Some(s)) => {
                    let scaled = TimeScaled::new(plan.clone(), s)?;
                    self.scale_factor = scaled.factor();
                    Box::new(scaled)
                }
            };
            self.plan = Some(Started {
                t0: t,
                path: plan,
                timed,
            });
        }
        Ok(())
    }

    fn command(&self, t: f64, _y: &Configuration) -> Result<Command, ControlError> {
        match &self.plan {
            Some(p) if t - p.t0 <= p.timed.duration() => p.timed.inputs(t - p.t0),
            _ => Ok(Command::default()),
        }
    }

    fn horizon(&self) -> Option<f64> {
        self.plan.as_ref().map(|p| p.t0 + p.timed.duration())
    }

    fn time_scale_factor(&self) -> Option<f64> {
        self.scale_factor
    }

    fn plan_report(&self) -> Option<PlanReport> {
        self.report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::GearConstants;

    #[test]
    fn planned_chained_state_hits_both_ends() {
        let form = ChainedForm::new(GearConstants::new(&[0.1, 0.1, 1.0]).unwrap());
        let start = Configuration::new(&[-0.349, -0.349, -0.349], 0.0);
        let goal = Configuration::new(&[0.349, 0.349, 0.349], 20.0);
        let plan = PolynomialPlan::new(form, &start, &goal, 10.0).unwrap();
        let z0 = form.to_chained(&start).unwrap();
        let zt = form.to_chained(&goal).unwrap();
        let a = plan.chained_state(0.0);
        let b = plan.chained_state(10.0);
        for i in 1..=4 {
            assert!((a.get(i) - z0.get(i)).abs() < 1e-12);
            assert!((b.get(i) - zt.get(i)).abs() < 1e-9 * (1.0 + zt.get(i).abs()));
        }
    }

    /// Paper simulation 1's path (−20° → 20° over Δφ = 20 rad) peaks at 52.7° on joint 1 (the
    /// same path sampled by the kinematic run's max |θ|); over Δφ = 1e-9 rad joint 2 is pressed
    /// to within 1e-8° of 90°, and the peak moves toward the edge as Δφ shrinks.
    #[test]
    fn a_path_over_little_phi_travel_presses_a_joint_to_the_charts_edge() {
        let form = ChainedForm::new(GearConstants::new(&[0.1, 0.1, 1.0]).unwrap());
        let start = Configuration::new(&[-20f64.to_radians(); 3], 0.0);
        let peak = |dphi: f64| {
            let goal = Configuration::new(&[20f64.to_radians(); 3], dphi);
            let plan = PolynomialPlan::new(form, &start, &goal, 10.0).unwrap();
            plan.nearest_singularity(4097)
        };
        let (_, joint, theta) = peak(20.0);
        assert_eq!(joint, 1);
        assert!(
            (theta.abs().to_degrees() - 52.68).abs() < 0.01,
            "{}",
            theta.to_degrees()
        );
        let (t, joint, theta) = peak(1e-9);
        assert_eq!(joint, 2);
        assert!(
            90.0 - theta.abs().to_degrees() < 1e-8,
            "{}",
            theta.to_degrees()
        );
        assert!((t - 5.0).abs() < 0.01, "{t}");
        let far = [2.0, 0.5, 0.1].map(|d| 90.0 - peak(d).2.abs().to_degrees());
        assert!(far[0] > far[1] && far[1] > far[2], "{far:?}");
    }

    #[test]
    fn equal_start_and_goal_phi_is_a_planning_error() {
        let form = ChainedForm::new(GearConstants::new(&[0.1, 1.0]).unwrap());
        let x = Configuration::new(&[0.1, 0.1], 0.0);
        assert!(matches!(
            PolynomialPlan::new(form, &x, &x, 5.0),
            Err(ControlError::Plan(_))
        ));
    }
}
