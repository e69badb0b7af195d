//! Time scaling of an open-loop plan, Section V-A, (35)–(37).
//!
//! The model is driftless, ξ̇ = g(ξ)u, so any monotone re-timing s(t′) of a plan u(s) with
//! inputs u′(t′) = u(s(t′)) · ds/dt′ traces exactly the same path in joint space (36). Two
//! readings of the paper's "time scaling to saturate u₁" (37):
//!
//! - [`TimeScaling::Uniform`]: one constant factor S_f = max(1, max|u₁|/u₁,max) for the whole
//!   run (35): t′ = S_f s, duration S_f T.
//! - [`TimeScaling::Saturating`]: slow down only where |u₁| would exceed the limit:
//!   ds/dt′ = σ(s) = min(1, u₁,max/|u₁(s)|), so u₁′ = sat(u₁, u₁,max) (37), duration
//!   ∫₀ᵀ ds/σ(s). s(t′) is a C¹ cubic Hermite interpolant on a fine grid, and the input uses that
//!   interpolant's own derivative, so the path stays exact; |u₁′| matches the limit to the
//!   interpolation error.
//!
//! max|u₁| is taken over a grid of [`GRID`] + 1 points of the plan.
//!
//! A third re-timing, [`TimeScaled::profiled`], plays a speed profile from time-optimal scaling
//! against the mechanism's limits ([`crate::control::topp`]): rest to rest, s̈ constant on each
//! grid interval.

use crate::config::Command;
use crate::control::polynomial::OpenLoopPlan;
use crate::control::topp::{Profile, Timing};
use crate::control::ControlError;

/// Grid intervals used to find max|u₁| and to tabulate s(t′).
pub const GRID: usize = 20_000;

/// How a plan is slowed down to respect |u₁| ≤ u₁,max.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeScaling {
    /// One constant factor for the whole run.
    Uniform {
        /// Limit on |u₁| [rad/s].
        u1_max: f64,
    },
    /// Slow down only where the limit would be exceeded.
    Saturating {
        /// Limit on |u₁| [rad/s].
        u1_max: f64,
    },
}

/// A plan re-timed by a [`TimeScaling`].
#[derive(Clone, Debug)]
pub struct TimeScaled<P> {
    plan: P,
    retiming: Retiming,
}

#[derive(Clone, Debug)]
enum Retiming {
    Uniform {
        factor: f64,
    },
    Table {
        t: Vec<f64>,
        s: Vec<f64>,
        rate: Vec<f64>,
    },
    Profile(Profile),
}

impl<P: OpenLoopPlan> TimeScaled<P> {
    /// Re-times `plan` by `scaling`.
    pub fn new(plan: P, scaling: TimeScaling) -> Result<Self, ControlError> {
        let t_plan = plan.duration();
        let ds = t_plan / GRID as f64;
        let mut u1 = Vec::with_capacity(GRID + 1);
        for k in 0..=GRID {
            u1.push(plan.inputs(k as f64 * ds)?.u1.abs());
        }
        let retiming = match scaling {
            TimeScaling::Uniform { u1_max } => {
                let peak = u1.iter().cloned().fold(0.0, f64::max);
                Retiming::Uniform {
                    factor: (peak / u1_max).max(1.0),
                }
            }
            TimeScaling::Saturating { u1_max } => {
                let rate: Vec<f64> = u1
                    .iter()
                    .map(|&a| if a > u1_max { u1_max / a } else { 1.0 })
                    .collect();
                let mut t = Vec::with_capacity(GRID + 1);
                let mut s = Vec::with_capacity(GRID + 1);
                t.push(0.0);
                s.push(0.0);
                for k in 1..=GRID {
                    let dt = 0.5 * ds * (1.0 / rate[k - 1] + 1.0 / rate[k]);
                    t.push(t[k - 1] + dt);
                    s.push(k as f64 * ds);
                }
                Retiming::Table { t, s, rate }
            }
        };
        Ok(Self { plan, retiming })
    }

    /// Plays `plan` along the speed profile `profile` (of the plan's own time s).
    pub fn profiled(plan: P, profile: Profile) -> Self {
        Self {
            plan,
            retiming: Retiming::Profile(profile),
        }
    }

    /// The constant factor S_f of the uniform reading (None for the others).
    pub fn factor(&self) -> Option<f64> {
        match &self.retiming {
            Retiming::Uniform { factor } => Some(*factor),
            _ => None,
        }
    }

    /// Plan time s and ds/dt′ at scaled time t′.
    fn retime(&self, tp: f64) -> (f64, f64) {
        match &self.retiming {
            Retiming::Uniform { factor } => (tp / factor, 1.0 / factor),
            Retiming::Profile(p) => p.at(tp),
            Retiming::Table { t, s, rate } => {
                let last = t.len() - 1;
                if tp <= 0.0 {
                    return (0.0, rate[0]);
                }
                if tp >= t[last] {
                    return (s[last], rate[last]);
                }
                let k = t.partition_point(|&x| x <= tp) - 1;
                let h = t[k + 1] - t[k];
                let x = (tp - t[k]) / h;
                // cubic Hermite on (s_k, σ_k h) → (s_{k+1}, σ_{k+1} h)
                let (p0, p1, m0, m1) = (s[k], s[k + 1], rate[k] * h, rate[k + 1] * h);
                let x2 = x * x;
                let x3 = x2 * x;
                let val = (2.0 * x3 - 3.0 * x2 + 1.0) * p0
                    + (x3 - 2.0 * x2 + x) * m0
                    + (-2.0 * x3 + 3.0 * x2) * p1
                    + (x3 - x2) * m1;
                let der = ((6.0 * x2 - 6.0 * x) * p0
                    + (3.0 * x2 - 4.0 * x + 1.0) * m0
                    + (-6.0 * x2 + 6.0 * x) * p1
                    + (3.0 * x2 - 2.0 * x) * m1)
                    / h;
                (val, der)
            }
        }
    }
}

impl<P: OpenLoopPlan> OpenLoopPlan for TimeScaled<P> {
    fn duration(&self) -> f64 {
        match &self.retiming {
            Retiming::Uniform { factor } => self.plan.duration() * factor,
            Retiming::Table { t, .. } => t[t.len() - 1],
            Retiming::Profile(p) => p.duration(),
        }
    }

    fn timing(&self, t: f64) -> Timing {
        match &self.retiming {
            Retiming::Uniform { factor } => Timing {
                s: (t / factor).clamp(0.0, self.plan.duration()),
                sd: 1.0 / factor,
                sdd: 0.0,
            },
            Retiming::Profile(p) => p.timing(t),
            Retiming::Table { t: tt, rate, .. } => {
                let (s, sd) = self.retime(t);
                // s̈ = dσ/dt′ from the table of σ(s) by its slope in s: σ′(s) ṡ.
                let last = tt.len() - 1;
                let k = tt.partition_point(|&x| x <= t).clamp(1, last) - 1;
                let ds = self.plan.duration() / GRID as f64;
                let slope = (rate[k + 1] - rate[k]) / ds;
                Timing {
                    s,
                    sd,
                    sdd: slope * sd,
                }
            }
        }
    }

    fn inputs(&self, t: f64) -> Result<Command, ControlError> {
        let (s, rate) = self.retime(t);
        let u = self.plan.inputs(s)?;
        Ok(Command {
            u1: u.u1 * rate,
            u2: u.u2 * rate,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// u₁(s) = sin(s) on [0, π]: peak 1.
    struct Sine;
    impl OpenLoopPlan for Sine {
        fn duration(&self) -> f64 {
            std::f64::consts::PI
        }
        fn inputs(&self, t: f64) -> Result<Command, ControlError> {
            Ok(Command {
                u1: t.sin(),
                u2: 1.0,
            })
        }
    }

    #[test]
    fn uniform_scaling_stretches_by_peak_over_limit() {
        let ts = TimeScaled::new(Sine, TimeScaling::Uniform { u1_max: 0.25 }).unwrap();
        assert!((ts.factor().unwrap() - 4.0).abs() < 1e-6);
        assert!((ts.duration() - 4.0 * std::f64::consts::PI).abs() < 1e-5);
        assert!((ts.inputs(2.0 * std::f64::consts::PI).unwrap().u1 - 0.25).abs() < 1e-6);
    }

    #[test]
    fn saturating_scaling_only_slows_where_the_limit_binds() {
        // |sin s| > 0.5 on (π/6, 5π/6): there ds/dt′ = 0.5/sin s, so the extra time is
        // ∫ (2 sin s − 1) ds = 2·2cos(π/6) − 2π/3.
        let ts = TimeScaled::new(Sine, TimeScaling::Saturating { u1_max: 0.5 }).unwrap();
        let extra = 4.0 * (std::f64::consts::PI / 6.0).cos() - 2.0 * std::f64::consts::PI / 3.0;
        assert!((ts.duration() - (std::f64::consts::PI + extra)).abs() < 1e-6);
        let mut peak: f64 = 0.0;
        let n = 5000;
        for k in 0..=n {
            let t = ts.duration() * k as f64 / n as f64;
            peak = peak.max(ts.inputs(t).unwrap().u1.abs());
        }
        assert!((peak - 0.5).abs() < 1e-4, "peak |u1| = {peak}");
    }
}
