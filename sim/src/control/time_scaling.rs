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
//! The uniform reading's max|u₁| is the plan's own peak, not a grid's: a scan of [`PEAK_SCAN`]
//! intervals, then a golden-section search on the two intervals around each of its highest
//! local maxima ([`peak_u1`]). The saturating reading tabulates |u₁| on [`GRID`] + 1 points.
//!
//! A third re-timing, [`TimeScaled::profiled`], plays a speed profile from time-optimal scaling
//! against the mechanism's limits ([`crate::control::topp`]): rest to rest, s̈ constant on each
//! grid interval.

use crate::config::Command;
use crate::control::polynomial::OpenLoopPlan;
use crate::control::topp::{Profile, Timing};
use crate::control::ControlError;

/// Grid intervals of the saturating reading's table of s(t′).
pub const GRID: usize = 20_000;

/// Intervals of the scan that brackets the uniform reading's peak of |u₁|.
pub const PEAK_SCAN: usize = 1000;

/// Local maxima of the scan refined, the highest first (a plateau's points all count as
/// maxima, and refining them all would cost more than the scan).
const PEAK_CANDIDATES: usize = 4;

/// Only the scan's local maxima within this fraction of its highest value are refined.
const PEAK_CANDIDATE_BAND: f64 = 1e-2;

/// The golden-section search stops when its bracket is this fraction of the plan's length:
/// there the peak's value, flat to second order, is within about 1e-15 of itself.
const PEAK_TOLERANCE: f64 = 1e-10;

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
        let retiming = match scaling {
            TimeScaling::Uniform { u1_max } => Retiming::Uniform {
                factor: (peak_u1(&plan)? / u1_max).max(1.0),
            },
            TimeScaling::Saturating { u1_max } => {
                let t_plan = plan.duration();
                let ds = t_plan / GRID as f64;
                let mut u1 = Vec::with_capacity(GRID + 1);
                for k in 0..=GRID {
                    u1.push(plan.inputs(k as f64 * ds)?.u1.abs());
                }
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

/// The peak of |u₁| over the plan [rad/s]: the highest of a scan of [`PEAK_SCAN`] intervals,
/// raised by a golden-section search over the two intervals around each of the scan's
/// [`PEAK_CANDIDATES`] highest local maxima (those within [`PEAK_CANDIDATE_BAND`] of the
/// highest) to a bracket of [`PEAK_TOLERANCE`] of the plan's length. A peak narrower than a
/// scan interval (T/1000) that no scan point sees is missed; the plans' |u₁| are smooth except
/// at the chart's edge, which the plan does not reach.
pub fn peak_u1<P: OpenLoopPlan>(plan: &P) -> Result<f64, ControlError> {
    let t_plan = plan.duration();
    let ds = t_plan / PEAK_SCAN as f64;
    let at = |s: f64| plan.inputs(s).map(|u| u.u1.abs());
    let u1 = (0..=PEAK_SCAN)
        .map(|k| at(k as f64 * ds))
        .collect::<Result<Vec<f64>, _>>()?;
    let best = u1.iter().cloned().fold(0.0, f64::max);
    let mut candidates: Vec<usize> = (0..=PEAK_SCAN)
        .filter(|&k| {
            let left = if k > 0 { u1[k - 1] } else { f64::NEG_INFINITY };
            let right = if k < PEAK_SCAN {
                u1[k + 1]
            } else {
                f64::NEG_INFINITY
            };
            u1[k] >= left && u1[k] >= right && u1[k] >= (1.0 - PEAK_CANDIDATE_BAND) * best
        })
        .collect();
    candidates.sort_by(|&a, &b| u1[b].total_cmp(&u1[a]));
    let mut peak = best;
    for &k in candidates.iter().take(PEAK_CANDIDATES) {
        let lo = (k.max(1) - 1) as f64 * ds;
        let hi = ((k + 1).min(PEAK_SCAN) as f64 * ds).min(t_plan);
        peak = peak.max(golden_max(lo, hi, PEAK_TOLERANCE * t_plan, at)?);
    }
    Ok(peak)
}

/// The highest value golden-section search finds for f on [lo, hi], to a bracket of `tol`.
fn golden_max(
    mut lo: f64,
    mut hi: f64,
    tol: f64,
    f: impl Fn(f64) -> Result<f64, ControlError>,
) -> Result<f64, ControlError> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1)?, f(x2)?);
    let mut best = f1.max(f2);
    while hi - lo > tol {
        if f1 < f2 {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2)?;
            best = best.max(f2);
        } else {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1)?;
            best = best.max(f1);
        }
    }
    Ok(best)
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

    /// u₁(s) = sin(s + δ) on [0, π], its peak 1 at s = π/2 − δ, placed halfway between two
    /// points of a 20 000-interval grid (where a grid's highest point is (π/40 000)²/2 = 3.1e-9
    /// low) and off the scan's points.
    struct ShiftedSine;
    impl OpenLoopPlan for ShiftedSine {
        fn duration(&self) -> f64 {
            std::f64::consts::PI
        }
        fn inputs(&self, t: f64) -> Result<Command, ControlError> {
            let peak_at = 8000.5 * std::f64::consts::PI / 20_000.0;
            Ok(Command {
                u1: (t + std::f64::consts::FRAC_PI_2 - peak_at).sin(),
                u2: 1.0,
            })
        }
    }

    #[test]
    fn the_uniform_factor_is_the_plans_own_peak() {
        let ts = TimeScaled::new(ShiftedSine, TimeScaling::Uniform { u1_max: 0.5 }).unwrap();
        let peak = ts.factor().unwrap() * 0.5;
        assert!((peak - 1.0).abs() < 1e-13, "peak {peak}");
        // Two peaks of nearly the same height: the higher one, wherever the scan puts it.
        struct TwoPeaks;
        impl OpenLoopPlan for TwoPeaks {
            fn duration(&self) -> f64 {
                10.0
            }
            fn inputs(&self, t: f64) -> Result<Command, ControlError> {
                let bump = |c: f64, h: f64| h * (-4.0 * (t - c) * (t - c)).exp();
                Ok(Command {
                    u1: bump(2.00037, 1.0) + bump(7.00071, 1.0 + 1e-9),
                    u2: 1.0,
                })
            }
        }
        let peak = peak_u1(&TwoPeaks).unwrap();
        assert!((peak - (1.0 + 1e-9)).abs() < 1e-13, "peak {peak}");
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
