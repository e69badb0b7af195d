//! What a timed motion asks of the mechanism, instant by instant, against what it can pass: the
//! feasibility report of a plan, computed without running the dynamics.
//!
//! Along a path timed by s(t) ([`Timing`]), each instant's requirements come from
//! [`GearModel::demand`] and its margins from [`GearModel::margins`]: the mechanism as rigid
//! bodies rolling without slip. Two things a rigid inverse dynamics misses are added, because
//! the dynamic plant shows both:
//!
//! - **Velocity steps.** A plan that starts or ends at ṡ ≠ 0 asks for an infinite
//!   acceleration. The velocity servos saturate, and the path accelerates at the s̈ that the
//!   first motor to reach its torque limit allows (at rest: s̈ = (±T_max − c)/u for a motor
//!   torque u s̈ + x ṡ² + c), for |Δṡ|/|s̈| seconds.
//! - **The shafts' ringing.** Each passive joint is driven through a shaft of stiffness k and
//!   light damping c. With joint 1 on its servo and the output wheels rolling with their gears,
//!   the shafts' torques τ_sh follow the rigid path's τ(t) through
//!   (M_pp/k) τ̈_sh + (c/k) τ̇_sh + τ_sh = τ(t), where M_pp is the passive joints' block of the
//!   chain's mass matrix. The contacts pass what the ringing shafts take: the
//!   [`GearModel::demand_with`] of τ_sh − τ. It is integrated by Newmark's average
//!   acceleration, which neither damps nor amplifies.
//!
//! The report: each contact's required/available traction (> 1: gross slip) and each motor's
//! torque and speed against its limits, every sample, with the worst of each and when it
//! happens.

use super::demand::Demand;
use super::limits::Margins;
use super::model::{GearModel, CONTACT_NAMES};
use crate::control::path::{Path, PathPoint};
use crate::control::topp::Timing;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The longest sample interval of an assessment [s].
pub const MAX_SAMPLE_S: f64 = 2e-3;

/// Samples per period of the fastest passive-joint mode (Newmark's average acceleration keeps
/// the amplitude at any step; at 10 per period the period is 3 % long).
pub const SAMPLES_PER_PERIOD: f64 = 10.0;

/// The most samples an assessment takes (longer motions are sampled more coarsely).
pub const MAX_SAMPLES: usize = 100_000;

/// Which motor.
pub const MOTOR_NAMES: [&str; 2] = ["joint1", "input_wheel"];

/// What [`GearModel::assess_with`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Assess {
    /// The rigid mechanism's margins beside the ringing shafts' (else left empty).
    pub rigid: bool,
    /// The motion stops at its end (a plan's inputs drop to zero: a velocity step if it ends
    /// moving); false for a drive that runs on (the rig).
    pub stops: bool,
}

impl Default for Assess {
    fn default() -> Self {
        Self {
            rigid: true,
            stops: true,
        }
    }
}

/// One instant of a timed motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Where along the path and how fast.
    pub timing: Timing,
    /// The rigid mechanism's margins.
    pub rigid: Margins,
    /// With the shafts' ringing (what the plant sees).
    pub dynamic: Margins,
}

/// A jump of the path speed that the plan asks for and the motors cannot give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityStep {
    /// When [s].
    pub t: f64,
    /// ṡ before and after [1].
    pub from: f64,
    /// ṡ after [1].
    pub to: f64,
    /// The motor-limited s̈ the path gets instead [1/s].
    pub accel: f64,
    /// How long the motors take [s].
    pub lasts_s: f64,
    /// The motor that limits it (index into [`MOTOR_NAMES`]).
    pub motor: usize,
}

/// The worst of one requirement over a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Worst {
    /// Required over available (> 1: beyond the limit).
    pub ratio: f64,
    /// When [s].
    pub t: f64,
    /// Where along the path [s of the plan].
    pub s: f64,
    /// The first time the ratio exceeds 1, if it does [s].
    pub onset: Option<f64>,
}

impl Worst {
    fn update(&mut self, ratio: f64, t: f64, s: f64) {
        if ratio > self.ratio {
            *self = Self {
                ratio,
                t,
                s,
                onset: self.onset,
            };
        }
        if ratio > 1.0 && self.onset.is_none() {
            self.onset = Some(t);
        }
    }
}

/// A timed motion's requirements against the mechanism's limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// Every sample.
    pub samples: Vec<Sample>,
    /// The velocity steps at its start and end.
    pub steps: Vec<VelocityStep>,
    /// Its length, the motors' ramps at velocity steps included [s].
    pub duration_s: f64,
    /// The slowest passive-joint mode's period along it [s] (0: none).
    pub period_s: f64,
}

impl Assessment {
    /// Per gear and contact, the worst of required/available traction (shafts ringing).
    pub fn contacts(&self) -> Vec<[Worst; 5]> {
        let g = self.samples.first().map_or(0, |s| s.dynamic.contacts.len());
        let mut w = vec![[Worst::default(); 5]; g];
        for smp in &self.samples {
            for (gi, gear) in smp.dynamic.contacts.iter().enumerate() {
                for (c, &r) in gear.iter().enumerate() {
                    w[gi][c].update(r, smp.t, smp.timing.s);
                }
            }
        }
        w
    }

    /// Per motor, the worst torque and speed over their limits.
    pub fn motors(&self) -> [(Worst, Worst); 2] {
        let mut w = [(Worst::default(), Worst::default()); 2];
        for smp in &self.samples {
            for (m, wm) in w.iter_mut().enumerate() {
                wm.0.update(smp.dynamic.torque[m], smp.t, smp.timing.s);
                wm.1.update(smp.dynamic.speed[m], smp.t, smp.timing.s);
            }
        }
        w
    }

    /// The largest required/available of any contact, and of the rigid mechanism's.
    pub fn peak_contact_ratio(&self) -> (f64, f64) {
        let peak = |m: &Margins| {
            m.contacts
                .iter()
                .flat_map(|g| g.iter())
                .cloned()
                .fold(0.0, f64::max)
        };
        self.samples.iter().fold((0.0, 0.0), |(d, r), s| {
            (d.max(peak(&s.dynamic)), r.max(peak(&s.rigid)))
        })
    }
}

/// The passive joints' ringing: (M_pp/k) ÿ + (c/k) ẏ + y = f(t), Newmark average acceleration.
struct ShaftRinging {
    y: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
    started: bool,
}

impl ShaftRinging {
    fn new(n: usize) -> Self {
        Self {
            y: DVector::zeros(n),
            v: DVector::zeros(n),
            a: DVector::zeros(n),
            started: false,
        }
    }

    /// Advances by `h` to the forcing `f` with inertia `m_over_k` and damping `c_over_k`.
    fn step(&mut self, h: f64, f: &DVector<f64>, m_over_k: &DMatrix<f64>, c_over_k: f64) {
        let n = f.len();
        if !self.started || h <= 0.0 {
            self.y.copy_from(f);
            self.started = true;
            return;
        }
        let (beta, gamma) = (0.25, 0.5);
        let k_eff = DMatrix::identity(n, n)
            + m_over_k / (beta * h * h)
            + DMatrix::identity(n, n) * (c_over_k * gamma / (beta * h));
        let rhs = f
            + m_over_k
                * (&self.y / (beta * h * h) + &self.v / (beta * h) + &self.a * (0.5 / beta - 1.0))
            + (&self.y * (gamma / (beta * h))
                + &self.v * (gamma / beta - 1.0)
                + &self.a * (h * (gamma / (2.0 * beta) - 1.0)))
                * c_over_k;
        let y1 = k_eff.lu().solve(&rhs).unwrap_or_else(|| f.clone());
        let a1 =
            (&y1 - &self.y) / (beta * h * h) - &self.v / (beta * h) - &self.a * (0.5 / beta - 1.0);
        self.v += (&self.a * (1.0 - gamma) + &a1 * gamma) * h;
        self.a = a1;
        self.y = y1;
    }
}

impl GearModel {
    /// The passive joints' block of the chain's mass matrix at `p`, over the shaft stiffness.
    fn passive_inertia_over_k(&self, p: &PathPoint) -> DMatrix<f64> {
        let m = self.gear_count();
        let mut pose = super::chain::ChainPose::default();
        self.chain_with_balls.pose(&p.q[..m], &mut pose);
        let mut mm = DMatrix::zeros(m, m);
        let mut h = vec![0.0; m];
        self.chain_with_balls
            .mass_and_bias(&pose, &vec![0.0; m], &mut mm, &mut h);
        mm.view((1, 1), (m - 1, m - 1)).into_owned() / self.shaft.stiffness_n_m_per_rad
    }

    /// The motor-limited s̈ for a jump of ṡ from `from` to `to` at demand `d`, and the motor
    /// that sets it (None if no motor's torque depends on s̈).
    fn step_accel(&self, d: &Demand, from: f64, to: f64) -> Option<(f64, usize)> {
        let up = to > from;
        let x = from * from;
        let mut best: Option<(f64, usize)> = None;
        for (i, (md, servo)) in d
            .motors
            .iter()
            .zip([&self.joint_motor, &self.wheel_motor])
            .enumerate()
        {
            let t = md.torque;
            if t.u.abs() < 1e-15 {
                continue;
            }
            let lim = servo.torque_limit_n_m;
            // The sign of the limit that pushes s̈ the way the jump goes.
            let sign = if up { t.u.signum() } else { -t.u.signum() };
            let a = (sign * lim - t.c - t.x * x) / t.u;
            if (a > 0.0) != up {
                continue;
            }
            if best.is_none_or(|(b, _)| a.abs() < b.abs()) {
                best = Some((a, i));
            }
        }
        best
    }

    /// Assesses `path` timed by `timing` over [0, `duration_s`]: every requirement against
    /// its capacity, with the motors' ramps at velocity steps and the shafts' ringing.
    pub fn assess(
        &self,
        path: &dyn Path,
        timing: &dyn Fn(f64) -> Timing,
        duration_s: f64,
    ) -> Assessment {
        self.assess_with(path, timing, duration_s, Assess::default())
    }

    /// [`Self::assess`] with options.
    pub fn assess_with(
        &self,
        path: &dyn Path,
        timing: &dyn Fn(f64) -> Timing,
        duration_s: f64,
        opts: Assess,
    ) -> Assessment {
        let want_rigid = opts.rigid;
        let m = self.gear_count();
        let passive = if self.is_rig() {
            0
        } else {
            m.saturating_sub(1)
        };
        let k = self.shaft.stiffness_n_m_per_rad;
        let rings = passive > 0 && k.is_finite() && k > 0.0;
        // Velocity steps at the ends.
        let eps = 1e-9;
        let (first, last) = (timing(0.0), timing(duration_s));
        let mut steps = Vec::new();
        let mut ramp = |tm: Timing, t: f64, from: f64, to: f64| -> Option<VelocityStep> {
            let d = self.demand(&path.point(tm.s));
            self.step_accel(&d, from, to).map(|(a, motor)| {
                let st = VelocityStep {
                    t,
                    from,
                    to,
                    accel: a,
                    lasts_s: ((to - from) / a).abs(),
                    motor,
                };
                steps.push(st);
                st
            })
        };
        let start = (first.sd > eps)
            .then(|| ramp(first, 0.0, 0.0, first.sd))
            .flatten();
        let t0 = start.map_or(0.0, |s| s.lasts_s);
        let end = (opts.stops && last.sd > eps)
            .then(|| ramp(last, t0 + duration_s, last.sd, 0.0))
            .flatten();
        let total = t0 + duration_s + end.map_or(0.0, |s| s.lasts_s);
        // The timeline: the start ramp, the plan, the end ramp.
        let at = |t: f64| -> Timing {
            if let Some(st) = start {
                if t < t0 {
                    return Timing {
                        s: first.s,
                        sd: st.accel * t,
                        sdd: st.accel,
                    };
                }
            }
            if t <= t0 + duration_s {
                return timing(t - t0);
            }
            match end {
                Some(st) => {
                    let tau = t - t0 - duration_s;
                    Timing {
                        s: last.s,
                        sd: (last.sd + st.accel * tau).max(0.0),
                        sdd: if tau < st.lasts_s { st.accel } else { 0.0 },
                    }
                }
                None => timing(duration_s),
            }
        };
        // Sample spacing: a twentieth of the fastest mode, at most 2 ms.
        let mut period_s: f64 = 0.0;
        let mut h = MAX_SAMPLE_S;
        if rings {
            for i in 0..=8 {
                let p = path.point(path.length() * i as f64 / 8.0);
                let eig = self
                    .passive_inertia_over_k(&p)
                    .symmetric_eigen()
                    .eigenvalues;
                let lo = eig.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0);
                let hi = eig.iter().cloned().fold(0.0, f64::max);
                let two_pi = 2.0 * std::f64::consts::PI;
                period_s = period_s.max(two_pi * hi.sqrt());
                h = h.min(two_pi * lo.sqrt() / SAMPLES_PER_PERIOD);
            }
        }
        let h = h.max(total / MAX_SAMPLES as f64).max(1e-5);
        let n = (total / h).ceil().max(1.0) as usize;
        let h = total / n as f64;
        let mut ring = ShaftRinging::new(passive);
        let c_over_k = if rings {
            self.shaft.damping_n_m_s_per_rad / k
        } else {
            0.0
        };
        let mut samples = Vec::with_capacity(n + 1);
        let mut extra = vec![0.0; m];
        for i in 0..=n {
            let t = i as f64 * h;
            let tm = at(t);
            let p = path.point(tm.s);
            let d = self.demand(&p);
            let x = tm.sd * tm.sd;
            let rigid = if want_rigid || !rings {
                self.margins(&d, tm.sdd, tm.sd)
            } else {
                Margins::default()
            };
            let dynamic = if rings {
                let f = DVector::from_iterator(
                    passive,
                    d.joint_torques[1..].iter().map(|a| a.at(tm.sdd, x)),
                );
                if i == 0 {
                    // At rest before the motion: the shafts hold what standing still needs.
                    let rest = DVector::from_iterator(
                        passive,
                        d.joint_torques[1..].iter().map(|a| a.at(0.0, 0.0)),
                    );
                    ring.step(0.0, &rest, &self.passive_inertia_over_k(&p), c_over_k);
                } else {
                    ring.step(h, &f, &self.passive_inertia_over_k(&p), c_over_k);
                }
                for j in 0..passive {
                    extra[j + 1] = ring.y[j] - f[j];
                }
                self.margins(&self.demand_with(&p, &extra), tm.sdd, tm.sd)
            } else {
                rigid.clone()
            };
            samples.push(Sample {
                t,
                timing: tm,
                rigid,
                dynamic,
            });
        }
        Assessment {
            samples,
            steps,
            duration_s: total,
            period_s,
        }
    }
}

/// What a plan's assessment concludes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every requirement stays within its capacity.
    Executes,
    /// A contact needs more traction than it can pass: it slips grossly.
    Slips,
    /// A motor reaches its torque limit (a velocity step does).
    Saturates,
    /// A motor is asked for more than its speed limit.
    Overspeeds,
}

impl Verdict {
    /// One word for it.
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Executes => "executes",
            Verdict::Slips => "slips",
            Verdict::Saturates => "saturates",
            Verdict::Overspeeds => "overspeeds",
        }
    }
}

/// One contact's worst over a motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactReport {
    /// IW, SW1, OW1, OW2, SW2.
    pub name: &'static str,
    /// The largest required/available traction, the shafts ringing [1].
    pub worst_ratio: f64,
    /// When [s].
    pub at_t_s: f64,
    /// Where along the path [s of the plan].
    pub at_s: f64,
    /// The first time it exceeds 1 (predicted onset of gross slip) [s].
    pub onset_s: Option<f64>,
    /// The largest of the rigid mechanism's [1].
    pub rigid_worst_ratio: f64,
}

/// One motor's worst over a motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorReport {
    /// `joint1` or `input_wheel`.
    pub name: &'static str,
    /// The largest |torque|/limit [1].
    pub torque_ratio: f64,
    /// When [s].
    pub torque_at_t_s: f64,
    /// The largest |speed|/limit [1].
    pub speed_ratio: f64,
    /// When [s].
    pub speed_at_t_s: f64,
}

/// A velocity step, for the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepReport {
    /// When [s].
    pub t_s: f64,
    /// ṡ before [1].
    pub from: f64,
    /// ṡ after [1].
    pub to: f64,
    /// The motor-limited s̈ [1/s].
    pub accel: f64,
    /// How long the motor takes [s].
    pub lasts_s: f64,
    /// The motor at its torque limit.
    pub motor: &'static str,
}

/// The feasibility report of a timed motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeasibilityReport {
    /// The motion's length, the motors' ramps at velocity steps included [s].
    pub duration_s: f64,
    /// The slowest passive-joint mode's period [s] (0: none).
    pub period_s: f64,
    /// What it concludes.
    pub verdict: Verdict,
    /// Why, one line each.
    pub findings: Vec<String>,
    /// The velocity steps.
    pub velocity_steps: Vec<StepReport>,
    /// Per gear, per contact.
    pub gears: Vec<Vec<ContactReport>>,
    /// Per motor.
    pub motors: Vec<MotorReport>,
    /// The largest required/available traction of any contact, the shafts ringing [1].
    pub peak_ratio: f64,
    /// The same for the rigid mechanism [1].
    pub rigid_peak_ratio: f64,
}

/// A torque ratio at or above this is at the limit.
const AT_LIMIT: f64 = 0.999;

impl Assessment {
    /// The report: worst of each requirement, the velocity steps and a verdict.
    pub fn report(&self) -> FeasibilityReport {
        let worst = self.contacts();
        let mut rigid = vec![[0.0f64; 5]; worst.len()];
        for smp in &self.samples {
            for (g, gear) in smp.rigid.contacts.iter().enumerate() {
                for (c, &r) in gear.iter().enumerate() {
                    rigid[g][c] = rigid[g][c].max(r);
                }
            }
        }
        let mut findings = Vec::new();
        let mut verdict = Verdict::Executes;
        for st in &self.steps {
            findings.push(format!(
                "velocity step at t = {:.3} s: ṡ {:.3} → {:.3}; the {} motor saturates for {:.1} ms (s̈ = {:.2} 1/s)",
                st.t,
                st.from,
                st.to,
                MOTOR_NAMES[st.motor],
                1e3 * st.lasts_s,
                st.accel
            ));
            verdict = Verdict::Saturates;
        }
        let gears: Vec<Vec<ContactReport>> = worst
            .iter()
            .enumerate()
            .map(|(g, gw)| {
                gw.iter()
                    .enumerate()
                    .map(|(c, w)| {
                        if let Some(on) = w.onset {
                            // An infinite ratio: the motion asks the contact to pull, so it
                            // lifts off and passes nothing.
                            let need = if w.ratio.is_finite() {
                                format!("needs {:.2}× the traction it can pass", w.ratio)
                            } else {
                                "lifts off (the motion asks its normal force to pull)".into()
                            };
                            findings.push(format!(
                                "gear {} {}: {need} at t = {:.3} s; from t = {:.3} s",
                                g + 1,
                                CONTACT_NAMES[c],
                                w.t,
                                on
                            ));
                            verdict = Verdict::Slips;
                        }
                        ContactReport {
                            name: CONTACT_NAMES[c],
                            worst_ratio: w.ratio,
                            at_t_s: w.t,
                            at_s: w.s,
                            onset_s: w.onset,
                            rigid_worst_ratio: rigid[g][c],
                        }
                    })
                    .collect()
            })
            .collect();
        let motors: Vec<MotorReport> = self
            .motors()
            .iter()
            .enumerate()
            .map(|(i, (t, s))| {
                if t.ratio >= AT_LIMIT {
                    findings.push(format!(
                        "{} motor: at its torque limit at t = {:.3} s",
                        MOTOR_NAMES[i], t.t
                    ));
                    if verdict == Verdict::Executes {
                        verdict = Verdict::Saturates;
                    }
                }
                if s.ratio > 1.0 {
                    findings.push(format!(
                        "{} motor: {:.2}× its speed limit at t = {:.3} s",
                        MOTOR_NAMES[i], s.ratio, s.t
                    ));
                    if verdict == Verdict::Executes {
                        verdict = Verdict::Overspeeds;
                    }
                }
                MotorReport {
                    name: MOTOR_NAMES[i],
                    torque_ratio: t.ratio,
                    torque_at_t_s: t.t,
                    speed_ratio: s.ratio,
                    speed_at_t_s: s.t,
                }
            })
            .collect();
        let (peak_ratio, rigid_peak_ratio) = self.peak_contact_ratio();
        FeasibilityReport {
            duration_s: self.duration_s,
            period_s: self.period_s,
            verdict,
            findings,
            velocity_steps: self
                .steps
                .iter()
                .map(|st| StepReport {
                    t_s: st.t,
                    from: st.from,
                    to: st.to,
                    accel: st.accel,
                    lasts_s: st.lasts_s,
                    motor: MOTOR_NAMES[st.motor],
                })
                .collect(),
            gears,
            motors,
            peak_ratio,
            rigid_peak_ratio,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shaft of period P forced by a rectangular torque pulse of length Δt rings at
    /// 2 sin(πΔt/P) times the pulse (the undamped oscillator's pulse response).
    #[test]
    fn a_pulse_leaves_a_shaft_ringing_at_the_oscillators_amplitude() {
        let period = 0.2;
        let w = 2.0 * std::f64::consts::PI / period;
        let m_over_k = DMatrix::from_element(1, 1, 1.0 / (w * w));
        for pulse in [0.01, 0.05, 0.1] {
            let mut r = ShaftRinging::new(1);
            let h = period / 400.0;
            let mut peak: f64 = 0.0;
            for i in 0..4000 {
                let t = i as f64 * h;
                let f = DVector::from_element(1, if t > 0.0 && t <= pulse { 1.0 } else { 0.0 });
                r.step(if i == 0 { 0.0 } else { h }, &f, &m_over_k, 0.0);
                if t > pulse {
                    peak = peak.max(r.y[0].abs());
                }
            }
            let want = 2.0 * (std::f64::consts::PI * pulse / period).sin();
            assert!(
                (peak - want).abs() < 0.02 * want,
                "{pulse}: {peak} vs {want}"
            );
        }
    }
}
