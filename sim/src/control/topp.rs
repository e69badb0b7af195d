//! Time-optimal re-timing of a fixed path under constraints affine in (s̈, ṡ²): TOPP-RA,
//! reachability analysis (H. Pham & Q.-C. Pham, "A New Approach to Time-Optimal Path
//! Parameterization Based on Reachability Analysis", IEEE T-RO 34(3), 2018).
//!
//! On a grid s₀ < … < s_N with Δᵢ = sᵢ₊₁ − sᵢ, the state is xᵢ = ṡ²(sᵢ) and the control uᵢ = s̈ on
//! [sᵢ, sᵢ₊₁], so xᵢ₊₁ = xᵢ + 2Δᵢuᵢ. Each grid point carries rows aᵢuᵢ + bᵢxᵢ + cᵢ ≤ 0 and
//! 0 ≤ xᵢ ≤ x_max,ᵢ. The backward pass computes the controllable sets Kᵢ — the xᵢ from which the
//! path can still be finished at rest — each an interval found by two linear programs in (u, x);
//! the forward pass starts at rest and takes the largest admissible uᵢ that keeps xᵢ₊₁ in Kᵢ₊₁.
//! The result starts and ends at rest (no velocity step) and is the fastest on the grid.
//!
//! The two-variable LPs are solved by `microlp` (a simplex solver in pure Rust); the forward
//! pass has one variable and needs none.

use crate::control::path::{Path, PathPoint};
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use serde::Serialize;
use thiserror::Error;

/// What a path must respect at each of its points: a model of the mechanism's limits, as
/// linear constraints on (s̈, ṡ²).
pub trait PathLimits: Send + Sync {
    /// Writes the constraints at `p` that keep every requirement within `margin` × its
    /// capacity into `out`, and returns the largest admissible ṡ² there.
    fn rows(&self, p: &PathPoint, margin: f64, out: &mut Vec<LimitRow>) -> f64;

    /// The period of the mechanism's slowest lightly damped mode at `p` [s] (0: none): the
    /// length of the shaping window ([`Profile::shaped`]) that leaves it no residual vibration.
    fn slowest_period(&self, _p: &PathPoint) -> f64 {
        0.0
    }

    /// Where the timed motion `profile` along `path` asks for more than `margin` of a
    /// capacity by a finer model than the rows (ringing, steps): (s, required/(margin ×
    /// available)) at each place it checks. The default checks nothing.
    fn excess(&self, _path: &dyn Path, _profile: &Profile, _margin: f64) -> Vec<(f64, f64)> {
        Vec::new()
    }
}

/// The longest [`PathLimits::slowest_period`] along `path`, sampled at [`PERIOD_SAMPLES`] + 1
/// points [s].
pub fn slowest_period(path: &dyn Path, limits: &dyn PathLimits) -> f64 {
    let len = path.length();
    (0..=PERIOD_SAMPLES)
        .map(|i| limits.slowest_period(&path.point(len * i as f64 / PERIOD_SAMPLES as f64)))
        .fold(0.0, f64::max)
}

/// Samples of [`slowest_period`] along a path.
pub const PERIOD_SAMPLES: usize = 50;

/// The largest ṡ² the pruning of rows assumes where nothing else bounds it.
const X_CAP: f64 = 1e6;

/// Grid intervals of [`fastest`] along a path.
pub const GRID: usize = 1000;

/// Rounds of [`fastest`]'s refinement against the mechanism's own check.
pub const REFINE_ROUNDS: usize = 8;

/// How far past the margin [`fastest`] accepts its check's peak (relative).
pub const REFINE_TOLERANCE: f64 = 0.01;

/// What a limit-aware planner reports of the motion it planned.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PlanReport {
    /// The planned motion's duration [s].
    pub duration_s: f64,
    /// The fraction of each capacity the motion was allowed.
    pub margin: f64,
    /// The largest required/available traction or torque along it, as the planner predicts it
    /// (the shafts' ringing included) [1].
    pub peak_use: f64,
    /// 1 − `peak_use`: the planner's minimum margin to gross slip or saturation [1].
    pub min_margin: f64,
    /// The shaping window [s].
    pub window_s: f64,
    /// Refinement rounds.
    pub rounds: usize,
}

/// A re-timed path: the profile, and how it fared against [`PathLimits::excess`].
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The shaped profile.
    pub profile: Profile,
    /// The largest required/(margin × available) along it, by the mechanism's check (≤ 1:
    /// within the margin).
    pub peak: f64,
    /// Rounds it took.
    pub rounds: usize,
}

/// The most a refinement round divides ṡ² by where the plan asks too much.
const MAX_CAP_PER_ROUND: f64 = 100.0;

/// The fastest rest-to-rest timing of `path` that keeps `limits` at `margin`, on [`GRID`]
/// intervals of equal length in s, shaped by a moving average of `window_s` (None: the
/// mechanism's slowest mode, [`slowest_period`]) and checked by [`PathLimits::excess`]: where
/// the shaped motion still asks for more than the margin (a ringing mode, the averaging), the
/// speed there is capped at its value over the excess and the path timed again, up to
/// [`REFINE_ROUNDS`] times.
pub fn fastest(
    path: &dyn Path,
    limits: &dyn PathLimits,
    margin: f64,
    window_s: Option<f64>,
) -> Result<Planned, ToppError> {
    let len = path.length();
    let pts: Vec<f64> = (0..=GRID).map(|i| len * i as f64 / GRID as f64).collect();
    let grid = Grid::new(&pts, |i, out| limits.rows(&path.point(pts[i]), margin, out))?;
    let window = window_s.unwrap_or_else(|| slowest_period(path, limits));
    let mut cap = vec![f64::INFINITY; pts.len()];
    let mut best: Option<Planned> = None;
    for round in 1..=REFINE_ROUNDS {
        let profile = grid.solve(Some(&cap))?.shaped(window);
        let excess = limits.excess(path, &profile, margin);
        let peak = excess.iter().map(|e| e.1).fold(0.0, f64::max);
        let done = peak <= 1.0 + REFINE_TOLERANCE;
        // A plan that unloads a contact has an infinite peak: any later one is no worse.
        let better = best
            .as_ref()
            .is_none_or(|b| peak < b.peak || done || !b.peak.is_finite());
        if better {
            best = Some(Planned {
                profile: profile.clone(),
                peak,
                rounds: round,
            });
        }
        if done {
            break;
        }
        // Cap the speed around each excess: over the distance one window covers there.
        for &(s, r) in excess.iter().filter(|e| e.1 > 1.0) {
            // An unloaded contact (r = ∞) slows its neighbourhood by at most this per round.
            let r = r.min(MAX_CAP_PER_ROUND);
            let i = ((s / len) * GRID as f64).round() as usize;
            let x_here = profile.x.get(i.min(GRID)).cloned().unwrap_or(0.0);
            let reach = (x_here.sqrt() * window).max(len / GRID as f64);
            let lo = (((s - reach) / len) * GRID as f64).floor().max(0.0) as usize;
            let hi = ((((s + reach) / len) * GRID as f64).ceil() as usize).min(GRID);
            for (j, c) in cap.iter_mut().enumerate().take(hi + 1).skip(lo) {
                let xj = profile.x[j];
                *c = c.min(xj / r);
            }
        }
    }
    let best = best.expect("at least one round");
    // A plan that still asks more than a capacity would slip: refuse it rather than pass it
    // on as "within the margin".
    let peak_use = best.peak * margin;
    if peak_use.is_nan() || peak_use > 1.0 + REFINE_TOLERANCE {
        return Err(ToppError::Slips {
            peak_use,
            rounds: REFINE_ROUNDS,
        });
    }
    Ok(best)
}

/// One linear constraint on u = s̈ and x = ṡ² at a grid point: `a` u + `b` x + `c` ≤ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitRow {
    /// Coefficient of s̈.
    pub a: f64,
    /// Coefficient of ṡ².
    pub b: f64,
    /// Constant part.
    pub c: f64,
}

/// Why a path cannot be timed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ToppError {
    /// No speed profile meets the constraints: at `s` not even standing still does.
    #[error(
        "no motion along the path meets the limits: at s = {s:.4} s of the plan even rest does not (standing still there already asks more of a capacity than the margin allows)"
    )]
    Infeasible {
        /// Where [s].
        s: f64,
    },
    /// After every refinement round the shaped motion still asks more than a capacity.
    #[error(
        "after {rounds} refinement rounds the timed motion still asks {:.0} % of a contact's or motor's capacity, so it would slip (a shaping window shorter than the slowest passive-joint mode lets the joints ring)",
        100.0 * peak_use
    )]
    Slips {
        /// The best round's peak use of a capacity (> 1).
        peak_use: f64,
        /// Rounds tried.
        rounds: usize,
    },
    /// The LP solver failed.
    #[error("the time-optimal scaling's linear program failed at s = {s:.4}: {reason}")]
    Solver {
        /// Where [s].
        s: f64,
        /// What the solver said.
        reason: String,
    },
}

/// The fastest speed profile along the grid, optionally shaped ([`Profile::shaped`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The grid sᵢ [s].
    pub s: Vec<f64>,
    /// ṡ² at each grid point [1].
    pub x: Vec<f64>,
    /// s̈ on each interval [1/s] (one fewer than the grid).
    pub u: Vec<f64>,
    /// Time at each grid point [s].
    pub t: Vec<f64>,
    /// ∫₀^tᵢ s dt at each grid point [s²] (for the shaping window).
    area: Vec<f64>,
    /// Length τ of the shaping window [s] (0: none).
    window_s: f64,
}

/// Where a timed path is at one instant: s, ṡ and s̈.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Path parameter [s].
    pub s: f64,
    /// ṡ [1].
    pub sd: f64,
    /// s̈ [1/s].
    pub sdd: f64,
}

impl Planned {
    /// The report of this plan at `margin`.
    pub fn report(&self, margin: f64) -> PlanReport {
        let peak_use = self.peak * margin;
        PlanReport {
            duration_s: self.profile.duration(),
            margin,
            peak_use,
            min_margin: 1.0 - peak_use,
            window_s: self.profile.window_s(),
            rounds: self.rounds,
        }
    }
}

impl Profile {
    fn new(s: Vec<f64>, x: Vec<f64>, u: Vec<f64>, t: Vec<f64>) -> Self {
        let mut area = vec![0.0; s.len()];
        for i in 0..s.len().saturating_sub(1) {
            let h = t[i + 1] - t[i];
            let v = x[i].max(0.0).sqrt();
            area[i + 1] = area[i] + s[i] * h + v * h * h / 2.0 + u[i] * h * h * h / 6.0;
        }
        Self {
            s,
            x,
            u,
            t,
            area,
            window_s: 0.0,
        }
    }

    /// The same motion played through a moving average of length `window_s` [s] in time:
    /// s_τ(t) = (1/τ)∫_{t−τ}^{t} s dt′, so ṡ_τ(t) = (s(t) − s(t−τ))/τ and
    /// s̈_τ(t) = (ṡ(t) − ṡ(t−τ))/τ. It still starts and ends at rest and covers the same path
    /// in τ more time; its acceleration is continuous (each change of s̈ is spread over τ),
    /// and a lightly damped mode of period P = τ/k is left with no residual vibration (the
    /// box filter's zeros: |sinc(πτ/P)|, an input shaper). Speeds and accelerations are
    /// window averages of the fastest profile's, so limits that vary slowly along the path are
    /// kept.
    pub fn shaped(mut self, window_s: f64) -> Self {
        self.window_s = window_s.max(0.0);
        self
    }

    /// The shaping window [s].
    pub fn window_s(&self) -> f64 {
        self.window_s
    }

    /// Total duration [s].
    pub fn duration(&self) -> f64 {
        *self.t.last().unwrap_or(&0.0) + self.window_s
    }

    /// The unshaped profile at t: (s, ṡ, s̈, ∫₀ᵗ s), constant s̈ within each interval.
    fn raw(&self, t: f64) -> (f64, f64, f64, f64) {
        let last = self.t.len() - 1;
        if t <= 0.0 {
            return (self.s[0], 0.0, 0.0, self.s[0] * t);
        }
        if t >= self.t[last] {
            let s = self.s[last];
            return (s, 0.0, 0.0, self.area[last] + s * (t - self.t[last]));
        }
        let i = (self.t.partition_point(|&ti| ti <= t) - 1).min(last - 1);
        let tau = t - self.t[i];
        let v0 = self.x[i].max(0.0).sqrt();
        let a = self.u[i];
        let s = (self.s[i] + v0 * tau + 0.5 * a * tau * tau).min(self.s[i + 1]);
        let area = self.area[i] + self.s[i] * tau + v0 * tau * tau / 2.0 + a * tau.powi(3) / 6.0;
        (s, (v0 + a * tau).max(0.0), a, area)
    }

    /// s, ṡ and s̈ at time `t` [s].
    pub fn timing(&self, t: f64) -> Timing {
        let w = self.window_s;
        if w <= 0.0 {
            let (s, sd, sdd, _) = self.raw(t);
            return Timing { s, sd, sdd };
        }
        let (_, sd1, _, a1) = self.raw(t);
        let (_, sd0, _, a0) = self.raw(t - w);
        let s = ((a1 - a0) / w).clamp(self.s[0], *self.s.last().unwrap_or(&0.0));
        let (s1, _, _, _) = self.raw(t);
        let (s0, _, _, _) = self.raw(t - w);
        Timing {
            s,
            sd: ((s1 - s0) / w).max(0.0),
            sdd: (sd1 - sd0) / w,
        }
    }

    /// Path parameter s and its rate ṡ at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let tm = self.timing(t);
        (tm.s, tm.sd)
    }
}

/// Scales every row so its largest coefficient is 1 (the LP's conditioning), dropping rows
/// that do not involve u or x; returns false when such a row cannot hold.
fn normalise(rows: &[LimitRow], out: &mut Vec<LimitRow>) -> bool {
    out.clear();
    for r in rows {
        let m = r.a.abs().max(r.b.abs());
        if m < 1e-300 {
            if r.c > 0.0 {
                return false;
            }
            continue;
        }
        out.push(LimitRow {
            a: r.a / m,
            b: r.b / m,
            c: r.c / m,
        });
    }
    true
}

/// The rows that can bind anywhere in the box 0 ≤ x ≤ x_max, u between the bounds the rows
/// without x give (most contacts are far from their limits at most points: their rows cannot
/// bind, and dropping them keeps each LP small). Exact: a dropped row holds on the whole box.
fn binding(rows: &[LimitRow], x_max: f64, out: &mut Vec<LimitRow>) {
    let (mut u_lo, mut u_hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut i_lo, mut i_hi) = (usize::MAX, usize::MAX);
    for (i, r) in rows.iter().enumerate() {
        // a u + b x + c ≤ 0 for some x in [0, x_max] needs at least the loosest end.
        let loosest = r.c + (r.b * x_max).min(0.0);
        if r.a > 0.0 && -loosest / r.a < u_hi {
            (u_hi, i_hi) = (-loosest / r.a, i);
        } else if r.a < 0.0 && -loosest / r.a > u_lo {
            (u_lo, i_lo) = (-loosest / r.a, i);
        }
    }
    out.clear();
    for (i, r) in rows.iter().enumerate() {
        let x_part = (r.b * x_max).max(0.0);
        let u_part = if r.a > 0.0 {
            r.a * u_hi
        } else if r.a < 0.0 {
            r.a * u_lo
        } else {
            0.0
        };
        // The rows that bound the box stay; any other is dropped when it holds on all of it.
        let worst = u_part + x_part + r.c;
        if i == i_lo || i == i_hi || worst > 0.0 || worst.is_nan() {
            out.push(*r);
        }
    }
}

/// The range of x over {(u, x): rows, 0 ≤ x ≤ x_max, lo ≤ x + 2Δu ≤ hi}, or None if empty.
fn x_range(
    rows: &[LimitRow],
    x_max: f64,
    delta: f64,
    next: (f64, f64),
    s: f64,
) -> Result<Option<(f64, f64)>, ToppError> {
    let mut ends = [0.0; 2];
    // Rest is the lower end whenever it is admissible (the usual case): no LP needed.
    let rest_ok = max_u(rows, 0.0, delta, next).is_some();
    for (k, dir) in [
        OptimizationDirection::Maximize,
        OptimizationDirection::Minimize,
    ]
    .into_iter()
    .enumerate()
    {
        if k == 1 && rest_ok {
            ends[1] = 0.0;
            continue;
        }
        let mut p = Problem::new(dir);
        let u = p.add_var(0.0, (f64::NEG_INFINITY, f64::INFINITY));
        let x = p.add_var(1.0, (0.0, x_max));
        for r in rows {
            p.add_constraint([(u, r.a), (x, r.b)], ComparisonOp::Le, -r.c);
        }
        p.add_constraint([(x, 1.0), (u, 2.0 * delta)], ComparisonOp::Ge, next.0);
        p.add_constraint([(x, 1.0), (u, 2.0 * delta)], ComparisonOp::Le, next.1);
        match p.solve() {
            Ok(outcome) => match outcome.into_solution() {
                Ok(sol) => ends[k] = sol.var_value(x),
                Err(e) => {
                    return Err(ToppError::Solver {
                        s,
                        reason: format!("{e:?}"),
                    })
                }
            },
            Err(microlp::Error::Infeasible) => return Ok(None),
            Err(e) => {
                return Err(ToppError::Solver {
                    s,
                    reason: format!("{e:?}"),
                })
            }
        }
    }
    Ok(Some((ends[1].max(0.0), ends[0].max(ends[1]).max(0.0))))
}

/// The largest u with every row and lo ≤ x + 2Δu ≤ hi at fixed x (None if none).
fn max_u(rows: &[LimitRow], x: f64, delta: f64, next: (f64, f64)) -> Option<f64> {
    let (mut lo, mut hi) = ((next.0 - x) / (2.0 * delta), (next.1 - x) / (2.0 * delta));
    for r in rows {
        let rest = -(r.c + r.b * x);
        if r.a > 0.0 {
            hi = hi.min(rest / r.a);
        } else if r.a < 0.0 {
            lo = lo.max(rest / r.a);
        } else if rest < -1e-9 {
            return None;
        }
    }
    (lo <= hi + 1e-9 * (1.0 + hi.abs())).then_some(hi.max(lo))
}

/// The fastest profile on grid `s` from rest to rest. `rows(i, out)` writes grid point i's
/// constraints into `out` and returns its largest admissible ṡ².
pub fn topp(
    s: &[f64],
    rows: impl FnMut(usize, &mut Vec<LimitRow>) -> f64,
) -> Result<Profile, ToppError> {
    Grid::new(s, rows)?.solve(None)
}

/// A path's grid with each point's constraints, normalised and pruned once, so that it can be
/// timed again under tighter speed caps.
#[derive(Debug, Clone)]
pub struct Grid {
    s: Vec<f64>,
    rows: Vec<Vec<LimitRow>>,
    x_max: Vec<f64>,
}

impl Grid {
    /// The grid `s` and its constraints (`rows` as for [`topp`]); infeasible if a point's
    /// constraints cannot hold at any speed.
    pub fn new(
        s: &[f64],
        mut rows: impl FnMut(usize, &mut Vec<LimitRow>) -> f64,
    ) -> Result<Self, ToppError> {
        let mut raw = Vec::new();
        let mut grid_rows: Vec<Vec<LimitRow>> = Vec::with_capacity(s.len());
        let mut x_max = Vec::with_capacity(s.len());
        for (i, &si) in s.iter().enumerate() {
            let xm = rows(i, &mut raw);
            let mut r = Vec::new();
            if !normalise(&raw, &mut r) {
                return Err(ToppError::Infeasible { s: si });
            }
            binding(&r, xm.clamp(0.0, X_CAP), &mut raw);
            std::mem::swap(&mut r, &mut raw);
            grid_rows.push(r);
            x_max.push(xm.max(0.0));
        }
        Ok(Self {
            s: s.to_vec(),
            rows: grid_rows,
            x_max,
        })
    }

    /// The grid points [s].
    pub fn points(&self) -> &[f64] {
        &self.s
    }

    /// The fastest profile, with ṡ² at point i also capped by `cap[i]` if given.
    pub fn solve(&self, cap: Option<&[f64]>) -> Result<Profile, ToppError> {
        let s = &self.s;
        let n = s.len() - 1;
        let x_max: Vec<f64> = match cap {
            Some(c) => self.x_max.iter().zip(c).map(|(a, b)| a.min(*b)).collect(),
            None => self.x_max.clone(),
        };
        // Backward: K_N = {0}; Kᵢ from Kᵢ₊₁.
        let mut k = vec![(0.0, 0.0); n + 1];
        for i in (0..n).rev() {
            let delta = s[i + 1] - s[i];
            match x_range(&self.rows[i], x_max[i], delta, k[i + 1], s[i])? {
                Some(r) => k[i] = r,
                None => return Err(ToppError::Infeasible { s: s[i] }),
            }
        }
        if k[0].0 > 1e-12 {
            return Err(ToppError::Infeasible { s: s[0] });
        }
        // Forward: from rest, the largest admissible acceleration.
        let mut x = vec![0.0; n + 1];
        let mut u = vec![0.0; n];
        for i in 0..n {
            let delta = s[i + 1] - s[i];
            let ui = max_u(&self.rows[i], x[i], delta, k[i + 1])
                .ok_or(ToppError::Infeasible { s: s[i] })?;
            x[i + 1] = (x[i] + 2.0 * delta * ui)
                .clamp(k[i + 1].0, k[i + 1].1)
                .max(0.0);
            u[i] = (x[i + 1] - x[i]) / (2.0 * delta);
        }
        let mut t = vec![0.0; n + 1];
        for i in 0..n {
            let v = x[i].sqrt() + x[i + 1].sqrt();
            t[i + 1] = t[i]
                + if v > 0.0 {
                    2.0 * (s[i + 1] - s[i]) / v
                } else {
                    0.0
                };
        }
        Ok(Profile::new(s.to_vec(), x, u, t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit path under |s̈| ≤ 1 and ṡ ≤ 0.5: the fastest motion is bang–coast–bang,
    /// accelerate to 0.5 over s = 0.125, coast, brake over the last 0.125: T = 0.5 + 1.5 + 0.5
    /// = 2.5 s; without the speed cap, bang–bang: T = 2 s.
    #[test]
    fn double_integrator_gives_bang_coast_bang() {
        let s: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
        let accel = |out: &mut Vec<LimitRow>| {
            out.clear();
            out.push(LimitRow {
                a: 1.0,
                b: 0.0,
                c: -1.0,
            });
            out.push(LimitRow {
                a: -1.0,
                b: 0.0,
                c: -1.0,
            });
        };
        let capped = topp(&s, |_, out| {
            accel(out);
            0.25
        })
        .unwrap();
        assert!(
            (capped.duration() - 2.5).abs() < 1e-3,
            "{}",
            capped.duration()
        );
        let free = topp(&s, |_, out| {
            accel(out);
            f64::INFINITY
        })
        .unwrap();
        assert!((free.duration() - 2.0).abs() < 2e-2, "{}", free.duration());
        assert_eq!(free.x[0], 0.0);
        assert!(free.x[400] < 1e-9);
        let (mid, v) = free.at(1.0);
        assert!(
            (mid - 0.5).abs() < 1e-2 && (v - 1.0).abs() < 1e-2,
            "{mid} {v}"
        );
    }

    /// A constraint that rest cannot meet (a standing load above the limit) is infeasible at
    /// any speed, and says where.
    #[test]
    fn a_load_above_the_limit_at_rest_is_infeasible() {
        let s = [0.0, 0.5, 1.0];
        let e = topp(&s, |i, out| {
            out.clear();
            out.push(LimitRow {
                a: 0.0,
                b: 0.0,
                c: if i == 1 { 1.0 } else { -1.0 },
            });
            1.0
        })
        .unwrap_err();
        assert_eq!(e, ToppError::Infeasible { s: 0.5 });
    }
}
