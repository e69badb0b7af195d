//! Time dilation of a feedback law: the manipulator is driftless (ξ̇ = V₁(ξ)u₂ + Ω₁(ξ)u₁, (8)–(10)),
//! so running a law on its own clock τ with dτ/dt = λ(t) ∈ [0, 1] and scaling both of its
//! inputs by λ,
//!
//! u(t) = λ(t) · u_law(τ(t), ξ(t)),
//!
//! leaves the closed loop's path ξ(τ) unchanged and only slows it: dξ/dτ = dξ/dt / λ. λ is chosen
//! every update period so that what the motion asks of the mechanism stays within a margin of
//! every capacity: with the path variable s = τ, ṡ = λ and s̈ = λ̇, every requirement is affine
//! in (λ̇, λ²) ([`PathLimits::rows`]), the same rows the time-optimal scaling of an open-loop plan
//! uses. The path's derivatives dξ/dτ and d²ξ/dτ² come from the law's command along the
//! kinematic model (the second by a forward difference of δ = 1e-4 s of controller time).
//!
//! Over one update period λ goes linearly from its value at the period's start to the chosen
//! λ₁, under three more bounds that the rows, which treat the shafts as rigid, do not give:
//!
//! - |λ̇| ≤ β = 1/(2P), P the period of the arm's slowest lightly damped mode, and λ̇ rises toward
//!   the rows' admissible value over about one P: the links' acceleration ramps instead of
//!   stepping, so the shafts ring little;
//! - the closed loop's own rate on the dilated clock, λ‖∂(dξ/dτ)/∂ξ‖∞, stays at a tenth of the
//!   mode's 2π/P: a feedback law fast against the shafts feeds their ringing back into the
//!   motors (paper/sim4 on the dynamic plant: a 5 Hz limit cycle and gross slip), one slow
//!   against them does not;
//! - a law's discontinuities — the instants its held state changes (Sørdalen's sampling
//!   instants, the end of pseudolinearization's v₁ = a₀) — and the end of the run are approached
//!   at the deceleration β (λ²/(2β) + λP within reach), so the motors see no velocity step
//!   there beyond the creep factor [`CREEP`] that lets the clock arrive.

use crate::config::{Command, Configuration};
use crate::control::path::PathPoint;
use crate::control::topp::{LimitRow, PathLimits};
use crate::control::{ControlError, Controller};
use crate::model::kinematics::{velocity, GearConstants};
use serde::Serialize;
use std::sync::Arc;

/// Controller time of the forward difference for d²ξ/dτ² [s].
const DIFF_S: f64 = 1e-4;

/// The closed loop's rate on the dilated clock, as a fraction of the slowest mode's angular
/// frequency.
const LOOP_FRACTION: f64 = 0.1;

/// Perturbation of the loop-rate Jacobian [rad].
const LOOP_EPS: f64 = 1e-6;

/// The dilation factor kept approaching a stop, so the clock gets there.
const CREEP: f64 = 0.02;

/// Candidates of λ₁ tried from 1 downward before the bisection.
const SCAN: usize = 32;

/// How the dilation is set up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DilationSpec {
    /// Fraction of each capacity the motion may use, in (0, 1].
    pub margin: f64,
    /// How often λ is chosen [s of simulated time].
    pub update_s: f64,
    /// The end of the run on the law's clock [s] (`None`: the law's horizon).
    pub end_s: Option<f64>,
}

/// What a time-dilated run reports of its clock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct DilationReport {
    /// The law's clock at the end [s].
    pub clock_s: f64,
    /// Simulated time it took [s].
    pub simulated_s: f64,
    /// The mean dilation factor: clock over simulated time [1].
    pub mean_lambda: f64,
    /// The largest |λ̇| β = 1/(2P), P the slowest lightly damped mode's period [1/s].
    pub brake_per_s: f64,
    /// The margin.
    pub margin: f64,
}

/// A feedback law on a clock slowed to what the mechanism can execute.
pub struct Dilated<C> {
    inner: C,
    gears: GearConstants,
    limits: Arc<dyn PathLimits>,
    spec: DilationSpec,
    /// β [1/s]: the largest |λ̇|.
    brake: f64,
    /// The period of the arm's slowest lightly damped mode [s].
    mode_period: f64,
    /// λ̇ over the last period [1/s].
    accel: f64,
    /// Start of the current update period: simulated time, clock, λ.
    t0: f64,
    tau0: f64,
    lam0: f64,
    /// λ at the period's end.
    lam1: f64,
    next_update: Option<f64>,
    end: Option<f64>,
    /// The first and the last sampling instant [s].
    t_start: f64,
    t_sampled: f64,
    rows: Vec<LimitRow>,
}

impl<C: Controller> Dilated<C> {
    /// `inner` on a dilated clock, within `spec.margin` of the capacities `limits` gives for an
    /// arm with gear constants `gears`; starts at rest (λ = 0).
    pub fn new(
        inner: C,
        gears: GearConstants,
        limits: Arc<dyn PathLimits>,
        spec: DilationSpec,
    ) -> Self {
        Self {
            inner,
            gears,
            limits,
            spec,
            brake: 0.0,
            mode_period: 0.0,
            accel: 0.0,
            t0: 0.0,
            tau0: 0.0,
            lam0: 0.0,
            lam1: 0.0,
            next_update: None,
            end: spec.end_s,
            t_start: 0.0,
            t_sampled: 0.0,
            rows: Vec::new(),
        }
    }

    /// λ at simulated time `t` in the current period.
    fn lambda_at(&self, t: f64) -> f64 {
        let f = ((t - self.t0) / self.spec.update_s).clamp(0.0, 1.0);
        self.lam0 + (self.lam1 - self.lam0) * f
    }

    /// The clock at simulated time `t`: τ₀ + ∫λ, held at the end of the run.
    fn clock_at(&self, t: f64) -> f64 {
        let h = (t - self.t0).clamp(0.0, self.spec.update_s);
        let p = self.spec.update_s;
        let tau = self.tau0 + self.lam0 * h + (self.lam1 - self.lam0) * h * h / (2.0 * p);
        // Past the period (a step longer than the update period): λ₁ after it.
        let tau = tau + self.lam1 * (t - self.t0 - p).max(0.0);
        match self.end {
            Some(e) => tau.min(e),
            None => tau,
        }
    }

    /// dξ/dτ of the closed loop at clock τ and configuration `y`: (θ′, φ′).
    fn rates(&self, tau: f64, y: &Configuration, dtheta: &mut [f64]) -> Result<f64, ControlError> {
        let u = self.inner.command(tau, y)?;
        Ok(velocity(&self.gears, y, u, dtheta))
    }

    /// The path point of the closed loop at (τ, y): the configuration and its first and
    /// second derivatives in τ.
    fn path_point(&self, tau: f64, y: &Configuration) -> Result<PathPoint, ControlError> {
        let m = y.joints();
        let mut d1 = [0.0; crate::config::MAX_JOINTS];
        let mut d2 = [0.0; crate::config::MAX_JOINTS];
        let dphi = self.rates(tau, y, &mut d1[..m])?;
        let mut ahead = *y;
        for (q, d) in ahead.theta_mut().iter_mut().zip(&d1[..m]) {
            *q += DIFF_S * d;
        }
        ahead.phi += DIFF_S * dphi;
        let dphi_ahead = self.rates(tau + DIFF_S, &ahead, &mut d2[..m])?;
        let joints: Vec<(f64, f64, f64)> = (0..m)
            .map(|j| (y.theta()[j], d1[j], (d2[j] - d1[j]) / DIFF_S))
            .collect();
        Ok(PathPoint::new(
            tau,
            &joints,
            (y.phi, dphi, (dphi_ahead - dphi) / DIFF_S),
        ))
    }

    /// How fast the closed loop reacts on the law's clock: the ∞-norm of the Jacobian of
    /// dξ/dτ with respect to ξ [1/s], by forward differences.
    fn loop_rate(&self, tau: f64, y: &Configuration) -> Result<f64, ControlError> {
        let m = y.joints();
        let mut base = [0.0; crate::config::MAX_DIM];
        base[m] = self.rates(tau, y, &mut base[..m])?;
        // Row sums of |J|, accumulated column by column.
        let mut row_sums = [0.0; crate::config::MAX_DIM];
        for k in 0..=m {
            let mut yk = *y;
            if k < m {
                yk.theta_mut()[k] += LOOP_EPS;
            } else {
                yk.phi += LOOP_EPS;
            }
            let mut d = [0.0; crate::config::MAX_DIM];
            d[m] = self.rates(tau, &yk, &mut d[..m])?;
            for ((sum, di), bi) in row_sums.iter_mut().zip(&d).zip(&base).take(m + 1) {
                *sum += ((di - bi) / LOOP_EPS).abs();
            }
        }
        Ok(row_sums[..=m].iter().cloned().fold(0.0, f64::max))
    }

    /// The largest violation of the rows over the period if λ goes from λ₀ to `lam1`
    /// (≤ 0: admissible). The rows are affine in λ², so both ends cover the period.
    fn violation(&self, lam1: f64, x_max: f64) -> f64 {
        let u = (lam1 - self.lam0) / self.spec.update_s;
        let mut worst = lam1 * lam1 - x_max;
        for x in [self.lam0 * self.lam0, lam1 * lam1] {
            for r in &self.rows {
                worst = worst.max(r.a * u + r.b * x + r.c);
            }
        }
        worst
    }

    /// The largest λ₁ ≤ `cap` the rows admit (or the least violating, if none does).
    fn choose(&self, cap: f64, x_max: f64) -> f64 {
        if self.violation(cap, x_max) <= 0.0 {
            return cap;
        }
        let mut best = (f64::INFINITY, 0.0);
        let mut above = cap;
        for i in 1..=SCAN {
            let l = cap * (1.0 - i as f64 / SCAN as f64);
            let v = self.violation(l, x_max);
            if v <= 0.0 {
                // Bisect between the admissible `l` and the inadmissible `above`.
                let (mut lo, mut hi) = (l, above);
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    if self.violation(mid, x_max) <= 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return lo;
            }
            if v < best.0 {
                best = (v, l);
            }
            above = l;
        }
        best.1
    }

    /// The next instant on the law's clock at which λ must be back near 0: the law's next
    /// discontinuity or the end of the run, whichever comes first.
    fn next_stop(&self, tau: f64) -> Option<f64> {
        let event = self.inner.next_event().filter(|e| *e > tau + 1e-12);
        match (event, self.end) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Chooses λ₁ for the period starting at (t, y).
    fn update(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError> {
        let tau = self.clock_at(t);
        let lam = self.lambda_at(t);
        self.t0 = t;
        self.tau0 = tau;
        self.lam0 = lam;
        let p = self.spec.update_s;
        let (b, w) = (self.brake, self.mode_period);
        // The brake: stopping from λ₁ at rate β, after its rate has ramped over one mode
        // period w, takes λ₁²/(2β) + λ₁w of the law's clock; what is left after this period,
        // d − (λ₀ + λ₁)p/2, must cover it. Near the stop λ keeps a creep speed so that the
        // clock gets there.
        let mut cap: f64 = 1.0;
        if let Some(stop) = self.next_stop(tau) {
            let d = stop - tau - lam * p / 2.0;
            // λ₁²/(2β) + λ₁(w + p/2) − d ≤ 0.
            let (qa, qb) = (0.5 / b, w + p / 2.0);
            let root = if d > 0.0 {
                (-qb + (qb * qb + 4.0 * qa * d).sqrt()) / (2.0 * qa)
            } else {
                0.0
            };
            cap = cap.min(root.max(CREEP));
        }
        cap = cap.min(lam + b * p);
        // The loop's own rate λ‖J‖ stays a decade below the slowest mode's 2π/w, so the law
        // does not feed the shafts' ringing back into the motors.
        let rate = self.loop_rate(tau, y)?;
        let lam_loop = LOOP_FRACTION * std::f64::consts::TAU / w / rate.max(1e-12);
        cap = cap.min(lam_loop);
        self.rows.clear();
        let point = self.path_point(tau, y)?;
        let mut rows = std::mem::take(&mut self.rows);
        let x_max = self.limits.rows(&point, self.spec.margin, &mut rows);
        self.rows = rows;
        // The fastest the rows admit; λ̇ then rises toward it by at most its value × p/w a
        // period, so the acceleration the links see ramps over a mode period and the shafts,
        // which the rows treat as rigid, ring little. A fall the rows ask for is taken at once.
        let admissible = self.choose(cap.max(0.0), x_max).clamp(0.0, 1.0);
        let a_rows = (admissible - lam) / p;
        let a = if a_rows > self.accel {
            a_rows.min(self.accel + a_rows.abs().max(b * p) * p / w)
        } else {
            a_rows
        };
        self.lam1 = (lam + a * p).clamp(0.0, 1.0);
        self.accel = (self.lam1 - lam) / p;
        self.next_update = Some(t + p);
        Ok(())
    }

    /// What the dilation did.
    pub fn report(&self) -> DilationReport {
        DilationReport {
            clock_s: self.clock_at(self.t_sampled),
            simulated_s: self.t_sampled - self.t_start,
            mean_lambda: (self.clock_at(self.t_sampled) - self.t_start)
                / (self.t_sampled - self.t_start).max(1e-12),
            brake_per_s: self.brake,
            margin: self.spec.margin,
        }
    }
}

impl<C: Controller> Controller for Dilated<C> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn sample(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError> {
        self.t_sampled = t;
        if self.next_update.is_none() {
            self.t_start = t;
            self.t0 = t;
            self.tau0 = t;
            self.inner.sample(t, y)?;
            if self.end.is_none() {
                self.end = self.inner.horizon();
            }
            // Brake over about one period of the slowest lightly damped mode.
            let at = self.path_point(t, y)?;
            let period = self.limits.slowest_period(&at);
            self.mode_period = if period > 0.0 {
                period
            } else {
                self.spec.update_s
            };
            self.brake = 0.5 / self.mode_period;
            self.update(t, y)?;
            return Ok(());
        }
        let tau = self.clock_at(t);
        self.inner.sample(tau, y)?;
        if t >= self.next_update.unwrap_or(t) - 1e-12 {
            self.update(t, y)?;
        }
        Ok(())
    }

    fn command(&self, t: f64, y: &Configuration) -> Result<Command, ControlError> {
        let tau = self.clock_at(t);
        if self.end.is_some_and(|e| tau >= e) {
            return Ok(Command { u1: 0.0, u2: 0.0 });
        }
        let lam = self.lambda_at(t);
        let u = self.inner.command(tau, y)?;
        Ok(Command {
            u1: lam * u.u1,
            u2: lam * u.u2,
        })
    }

    fn clock(&self) -> Option<f64> {
        Some(self.clock_at(self.t_sampled))
    }

    fn clock_end(&self) -> Option<f64> {
        self.end
    }

    fn dilation_report(&self) -> Option<DilationReport> {
        Some(self.report())
    }
}
