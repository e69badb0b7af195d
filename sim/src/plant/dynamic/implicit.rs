//! The implicit stepper: every gear, shaft, motor and link in reduced coordinates, advanced
//! together by backward Euler with Newton iterations on the contact law.
//!
//! ## Unknowns
//! The new velocities V′: the joint rates θ̇ (an arm; none on the rig), then per gear the ball's
//! velocity and angular velocity, the five wheels' spin rates relative to their axles and the
//! two spring tips' travel rates (13). Positions follow as x′ = x + dt V′.
//!
//! ## One step
//! Backward Euler, M (V′ − V) = dt Q(x + dt V′, V′), linearised about the latest iterate Vᵏ:
//!
//! (M − dt ∂Q/∂V − dt² ∂Q/∂x) V′ = M V + dt (Q(Vᵏ) − ∂Q/∂V Vᵏ …)
//!
//! 1. *gather*: V from the state;
//! 2. *fixed part*: inertia (the links' M(θ) and velocity terms from [`super::chain`]), gravity,
//!    the springs, shafts and the rig's load ([`super::laws`]: force and stiffness);
//! 3. *linearise*: each contact's geometry at the step's start and its Jacobian J, with
//!    w = J V its normal approach rate, rolling and lateral slip velocities and spin rate;
//! 4. *Newton*: each contact's forces f = (N, F_roll, F_lat, M_spin) on the ball at the iterate —
//!    N Hunt–Crossley at the step's end, δ′ = δ − dt w_n ([`nhsim_contact::HuntCrossley`]), the
//!    traction [`nhsim_contact::TractionLaw::step`] (or the brush's,
//!    [`nhsim_contact::brush::BrushLaw::step_from`], into a scratch state) from the step's start
//!    state — and their
//!    stiffnesses: dN/dw_n = −(dt ∂N/∂δ + ∂N/∂δ̇) and the law's own
//!    ([`nhsim_contact::Traction::secant`]: the stuck bristle's, or while sliding the secant on
//!    the friction budget; a contact that slid at the previous iterate too uses the slope the
//!    law showed between the two). The velocity servos enter with their torque limits as an
//!    active set. The system is symmetric positive definite and solved by block Cholesky
//!    on the gears with a Schur complement on the joint rates ([`super::chain_solve`]); the
//!    contacts are evaluated again at V′, and the step is accepted when every force is within
//!    `newton_tolerance` of its linear prediction, otherwise linearised there and solved again.
//!    When a solve misses, one chord iteration is tried on its factorisation: the momentum
//!    balance's residual is then the contacts' forces less their predictions,
//!    r = dt Σ Jᵀ (f − f_pred), so V″ = V′ + A⁻¹ r needs no assembly and no factorisation. It
//!    is kept if it meets the tolerance; otherwise the iterate before it is restored and the
//!    system assembled and factorised again, exactly as without it.
//!    A step that follows a converged step of the same length starts from the linear model
//!    that step was accepted with (each contact's traction f + K (w − w_last), the spin
//!    torque with the drift the last step showed; the normal force, cheap, is evaluated): the
//!    law is evaluated once per solve, not once more at the step's start, and the acceptance
//!    test is the same. Such a warm step, when its stiffnesses and servo rows are within 10 %
//!    of those the last factorisation (of the same step length) was made with, solves that
//!    first linear model on the old factorisation: corrections V ← V + F⁻¹ (b − A V) from V
//!    plus the last step's change, b − A V formed without assembling, until one moves no
//!    predicted force by a tenth of the tolerance (`ImplicitStepper::reuse`); a miss there
//!    assembles and factorises;
//! 5. *accept*: the law's states from that evaluation, positions x + dt V′.
//!
//! Backward Euler damps the stiff contact and bristle modes (10⁴–10⁵ rad/s) instead of
//! resolving them, so dt is set by the motion (rolling, the servos, the links: ≲ 10² rad/s),
//! not by the steel's stiffness. Its steady states are exact: rolling creep, which sets the
//! transmission ratio, is the law's own steady state u = sλ/V whatever dt.

// Index loops run over parallel arrays (Jacobian rows, forces, stiffnesses): clearer as indices.
#![allow(clippy::needless_range_loop)]

use super::chain::ChainPose;
use super::chain_solve::{ChainSolver, ChainSystem};
use super::contact::ContactPoint;
use super::laws::VelocityServo;
use super::model::{GearModel, ShaftOutput, IW, OW1};
use super::recorder::ContactOut;
use super::state::State;
use super::stepper::{Step, StepOutput, StepResult, Stepper};
use super::visuals::reduced_poses;
use crate::run::visual::BodyPose;
use crate::SimError;
use nalgebra::DVector;
use nhsim_contact::brush::BrushState;
use nhsim_contact::{BristleState, ContactKinematics, Traction};
use rapier3d_f64::math::{Rotation, Vector};

/// Velocity unknowns per gear: ball v (3), ball ω (3), wheel spins (5), tip travel rates (2).
pub const GEAR_DOFS: usize = 13;
const BALL_V: usize = 0;
const BALL_W: usize = 3;
const WHEEL: usize = 6;
const TIP: usize = 11;
/// Row of w and f that is the spin (rate, torque).
const SPIN: usize = 3;
/// Newton iterations before a step is accepted unconverged (and retaken in substeps).
const MAX_ITERATIONS: usize = 8;
/// Residual corrections on an earlier step's factorisation before a warm step gives it up.
const REUSE_ITERATIONS: usize = 3;
/// A correction that moves no contact's predicted force by more than this fraction of the
/// tolerance ends them.
const REUSE_SETTLED: f64 = 0.1;
/// The largest relative difference between a contact's stiffness in the current linear model
/// and in the factorisation that is reused.
const REUSE_STIFFNESS: f64 = 0.1;
/// Which servos were clamped (at most two: the input wheel's, joint 1's).
type ServoSet = [bool; 2];

/// One contact's linearisation: its Jacobian (sparse, by columns) and its law at an iterate.
#[derive(Debug, Clone, Default)]
struct ContactLin {
    cp: Option<ContactPoint>,
    delta0: f64,
    /// Ball centre to the contact point.
    r_b: Vector,
    /// The link carrying the wheel.
    link: usize,
    /// Columns of J: (unknown, ∂w/∂V for w = (approach, roll, lateral, spin)).
    cols: Vec<(usize, [f64; 4])>,
    /// The latest evaluation, and the last solve's prediction.
    eval: Evaluation,
    /// ∂f/∂w as the factorised system holds it (the last full solve's `k`).
    k_sys: [f64; 4],
    /// The law's state at the step's start.
    state: BristleState,
    /// The brush's, when the contacts' traction is Kalker's simplified theory.
    brush_start: BrushState,
    /// The brush after the evaluation numbered [`Self::brush_of`] (a scratch copy: the
    /// evaluation that is accepted may be an earlier one, restored).
    brush_trial: BrushState,
    brush_of: u64,
    /// Evaluations of the law so far (numbers them).
    evaluations: u64,
    /// The spin torque [N·m] and spin rate [rad/s] the step before the last was accepted with,
    /// when it was accepted converged and loaded and the last step started warm from it (for
    /// the torque's drift).
    spin_before: Option<(f64, f64)>,
    /// w = J V at the iterate V the last solve, chord iteration or reused factorisation left,
    /// which it computed for its prediction; the next evaluation there takes it instead of
    /// computing it again (the same sum, so the same bits). None wherever V was set otherwise.
    w_next: Option<[f64; 4]>,
}

/// What one evaluation of a contact's law at an iterate leaves (a copy restores the iterate).
#[derive(Debug, Clone, Copy, Default)]
struct Evaluation {
    /// w, f, ∂f/∂w (diagonal) at the evaluation.
    w: [f64; 4],
    f: [f64; 4],
    k: [f64; 4],
    /// w at the evaluation before (for the sliding secant).
    w_prev: [f64; 4],
    /// The last solve's prediction of f.
    pred: [f64; 4],
    /// The law's state after the evaluation, and its outcome.
    trial: BristleState,
    tr: Traction,
    /// The evaluation's number and kinematics (a brush's state is rebuilt from them when it
    /// is not the latest evaluation's).
    number: u64,
    kin: ContactKinematics,
    rolling: f64,
    /// Patch radius c [m] (scales the spin torque) and peak pressure p₀ [Pa].
    c_patch: f64,
    p0: f64,
}

impl ContactLin {
    /// The largest difference between the latest forces and the last solve's prediction of
    /// them, relative to the friction budget μN (the normal force: to N; the spin torque: to
    /// μNc).
    fn mismatch(&self, mu: f64) -> f64 {
        let scale = self.scale(mu);
        (0..4)
            .map(|r| (self.eval.f[r] - self.eval.pred[r]).abs() / scale[r])
            .fold(0.0, f64::max)
    }

    /// The linear model's forces at iterate `v` with stiffnesses `k`, f + K (J v − w), as the
    /// prediction the next evaluation is checked against; J v is kept for that evaluation and
    /// returned.
    fn predict_at(&mut self, v: &DVector<f64>, k: &[f64; 4]) -> [f64; 4] {
        let w1 = wvec(self, v);
        self.eval.pred = std::array::from_fn(|r| self.eval.f[r] + k[r] * (w1[r] - self.eval.w[r]));
        self.w_next = Some(w1);
        w1
    }

    /// What the mismatch is measured against, per row: N, μN, μN, μNc.
    fn scale(&self, mu: f64) -> [f64; 4] {
        let budget = (mu * self.eval.f[0]).max(1e-3);
        [
            self.eval.f[0].max(1e-3),
            budget,
            budget,
            budget * self.eval.c_patch.max(1e-9),
        ]
    }
}

/// A velocity servo in the Newton iteration: its unknown, target and law, and whether its
/// torque sits at the limit (decided at the latest iterate; once clamped it stays clamped for
/// the step, an active set that cannot cycle).
#[derive(Debug, Clone, Copy)]
struct ServoRow {
    col: usize,
    target: f64,
    law: VelocityServo,
    clamped: Option<f64>,
}

impl ServoRow {
    /// Its part of the step's system: the entry added to A's diagonal (none while clamped)
    /// and to b. Clamped, the limit torque τ enters b as dt τ; otherwise the servo's torque
    /// g (target − ω′) gives dt g on the diagonal and dt g target in b.
    fn row(&self, dt: f64) -> (Option<f64>, f64) {
        let gain = self.law.gain_n_m_s_per_rad;
        match self.clamped {
            Some(t) => (None, dt * t),
            None => (Some(dt * gain), dt * gain * self.target),
        }
    }

    /// The same row's part of b − A V at its unknown's value `v`: dt τ clamped, else
    /// dt g (target − v).
    fn residual(&self, dt: f64, v: f64) -> f64 {
        match self.clamped {
            Some(t) => dt * t,
            None => dt * self.law.gain_n_m_s_per_rad * (self.target - v),
        }
    }

    /// The limit torque, signed, when this servo is not clamped yet and its torque at iterate
    /// `v` asks for more than the limit.
    fn over_limit(&self, v: &DVector<f64>) -> Option<f64> {
        let want = self.law.demand(self.target, v[self.col]);
        let limit = self.law.torque_limit_n_m;
        (self.clamped.is_none() && want.abs() > limit * (1.0 + 1e-9)).then(|| limit * want.signum())
    }
}

/// The implicit stepper's workspace (kept between steps: no allocation per step).
#[derive(Debug, Clone)]
pub struct ImplicitStepper {
    nq: usize,
    /// The system without the contacts, and with them (stored by the chain's structure).
    a0: ChainSystem,
    b0: DVector<f64>,
    a: ChainSystem,
    b: DVector<f64>,
    v0: DVector<f64>,
    v: DVector<f64>,
    h: Vec<f64>,
    lins: Vec<ContactLin>,
    /// The contacts' evaluations and V′ before a chord iteration (restored if it fails).
    saved: Vec<Evaluation>,
    v_saved: DVector<f64>,
    pose: ChainPose,
    /// The structured factorisation of the step's system (linear in the gears).
    chain: ChainSolver,
    solves: u64,
    factorisations: u64,
    /// The step the contacts' latest linearisations were accepted at (none after a step that
    /// stopped short): the next step of the same length starts from them.
    warm_dt: Option<f64>,
    /// The step the factorisation in `chain` was made at (none before the first).
    factored_dt: Option<f64>,
    /// The servos clamped in that factorisation.
    factored_servos: ServoSet,
    /// V′ − V of the last accepted step (where a reused factorisation's refinement starts).
    dv_last: DVector<f64>,
    /// w = J V per contact during that refinement.
    w_cur: Vec<[f64; 4]>,
    /// Mismatch between a contact's forces and their linear prediction that accepts a step,
    /// relative to its friction budget μN (normal force: to N).
    tolerance: f64,
}

impl ImplicitStepper {
    /// A stepper for `model`.
    pub fn new(model: &GearModel) -> Self {
        let gears = model.gear_count();
        let nq = if model.is_rig() { 0 } else { gears };
        let n = nq + GEAR_DOFS * gears;
        Self {
            nq,
            a0: ChainSystem::new(nq, gears),
            b0: DVector::zeros(n),
            a: ChainSystem::new(nq, gears),
            b: DVector::zeros(n),
            v0: DVector::zeros(n),
            v: DVector::zeros(n),
            h: vec![0.0; nq],
            lins: vec![ContactLin::default(); 5 * gears],
            saved: Vec::with_capacity(5 * gears),
            v_saved: DVector::zeros(n),
            pose: ChainPose::default(),
            chain: ChainSolver::new(nq, gears),
            solves: 0,
            factorisations: 0,
            warm_dt: None,
            factored_dt: None,
            factored_servos: [false; 2],
            dv_last: DVector::zeros(n),
            w_cur: Vec::with_capacity(5 * gears),
            tolerance: model.params.newton_tolerance,
        }
    }

    /// The unknown of wheel `wheel`'s spin in gear `gear`.
    fn wheel_col(&self, gear: usize, wheel: usize) -> usize {
        self.nq + GEAR_DOFS * gear + WHEEL + wheel
    }

    /// V at the step's start.
    fn gather(&mut self, state: &State) {
        let nq = self.nq;
        let v0 = self.v0.as_mut_slice();
        v0[..nq].copy_from_slice(&state.qd[..nq]);
        for (g, gear) in state.gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for i in 0..3 {
                v0[o + BALL_V + i] = gear.ball.vel[i];
                v0[o + BALL_W + i] = gear.ball.angvel[i];
            }
            for (w, wheel) in gear.wheels.iter().enumerate() {
                v0[o + WHEEL + w] = wheel.rate;
            }
            for (s, tip) in gear.tips.iter().enumerate() {
                v0[o + TIP + s] = tip.s_dot;
            }
        }
    }

    /// The part of the system that does not depend on the contacts: inertia, the chain's
    /// velocity terms, gravity, springs, shafts and loads (a0 V′ = b0 without contacts).
    fn fixed_part(&mut self, dt: f64, model: &GearModel, state: &State, t: f64) {
        let nq = self.nq;
        let k = &model.masses;
        self.a0.clear();
        if nq > 0 {
            let mass = self.a0.joints_mut();
            model
                .chain
                .mass_and_bias(&self.pose, &state.qd, mass, &mut self.h);
            // The chain's momentum and velocity terms: M(θ) θ̇ − dt h.
            let (b0, v0) = (self.b0.as_mut_slice(), self.v0.as_slice());
            for j in 0..nq {
                b0[j] = (0..nq).map(|i| mass[(j, i)] * v0[i]).sum::<f64>() - dt * self.h[j];
            }
        }
        let m_tip = k.m_tip + k.m_wheel;
        let mut masses = [0.0; GEAR_DOFS];
        masses[BALL_V..BALL_V + 3].fill(k.m_ball);
        masses[BALL_W..BALL_W + 3].fill(k.i_ball);
        masses[WHEEL..WHEEL + 5].fill(k.i_wheel);
        masses[TIP..TIP + 2].fill(m_tip);
        for g in 0..state.gears.len() {
            let o = nq + GEAR_DOFS * g;
            let (b0, v0) = (self.b0.as_mut_slice(), self.v0.as_slice());
            for (i, m) in masses.iter().enumerate() {
                self.a0.add_diagonal(o + i, *m);
                b0[o + i] = m * v0[o + i];
            }
        }
        let gravity = model.gravity;
        let (ks, cs) = model.spring.stiffness();
        for (g, gear) in state.gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            let b0 = self.b0.as_mut_slice();
            for i in 0..3 {
                b0[o + BALL_V + i] += dt * k.m_ball * gravity[i];
            }
            for (s, tip) in gear.tips.iter().enumerate() {
                let c = o + TIP + s;
                let sp = &model.gears[g].springs[s];
                let dir = self.pose.frame(sp.link).rot() * sp.dir_local;
                // F = k(δ_spacer − s′) − c ṡ′ with s′ = s + dt ṡ′, and the wheel's weight.
                self.a0.add_diagonal(c, dt * dt * ks + dt * cs);
                self.b0[c] +=
                    dt * (model.spring.elastic_force(tip.s) + k.m_wheel * gravity.dot(dir));
            }
        }
        // Shafts: T = k(twist − backlash/2) + c(η ω_in − ω_out) on the output, −η T on the input.
        for (si, s) in model.shafts.iter().enumerate() {
            let twist = model.twist(state, si);
            if !model.shaft.engaged(twist) {
                continue;
            }
            let cin = self.wheel_col(s.input_gear, s.input_wheel);
            let cout = match s.output {
                ShaftOutput::Joint { index } => index,
                ShaftOutput::InputWheel { gear } => self.wheel_col(gear, IW),
            };
            let tau0 = model.shaft.elastic_torque(twist);
            let (k_sh, c_sh) = model.shaft.stiffness(twist);
            let kk = dt * dt * k_sh + dt * c_sh;
            for (ci, ji) in [(cin, s.eta), (cout, -1.0)] {
                self.b0[ci] -= dt * ji * tau0;
                self.a0.add_diagonal(ci, kk * ji * ji);
            }
            self.a0.add(cin, cout, -kk * s.eta);
        }
        if let Some(load) = model.load {
            let c = self.wheel_col(0, OW1);
            self.b0[c] += dt * load.torque(t);
        }
    }

    /// Each contact's geometry at the step's start and its Jacobian: the rows of
    /// w = (n, t_roll, t_lat)·(v_ball(p) − v_wheel(p)) and the spin (ω_ball − ω_wheel)·n.
    fn linearise(&mut self, model: &GearModel, state: &State) {
        let nq = self.nq;
        for (g, gear) in state.gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for w in 0..5 {
                let lin = &mut self.lins[5 * g + w];
                let (c_w, a, dir) = model.wheel_in_world(g, w, gear, &self.pose);
                let cp = model.contact.locate(gear.ball.pos, c_w, a);
                let geo = &model.gears[g].wheels[w];
                lin.cp = Some(cp);
                lin.delta0 = cp.delta;
                lin.r_b = cp.point - gear.ball.pos;
                lin.link = geo.link;
                lin.state = gear.wheels[w].bristle;
                if let Some(b) = state.brush.get(5 * g + w) {
                    lin.brush_start.clone_from(b);
                }
                lin.cols.clear();
                let dirs = [cp.normal, cp.t_roll, cp.t_lat];
                let row =
                    |v: Vector, spin: f64| [v.dot(dirs[0]), v.dot(dirs[1]), v.dot(dirs[2]), spin];
                // The ball: e·(v + ω × r) = e·v + ω·(r × e).
                for i in 0..3 {
                    let mut jw = [0.0; 4];
                    for (r, e) in dirs.iter().enumerate() {
                        jw[r] = lin.r_b.cross(*e)[i];
                    }
                    jw[3] = cp.normal[i];
                    lin.cols.push((o + BALL_V + i, row(Vector::AXES[i], 0.0)));
                    lin.cols.push((o + BALL_W + i, jw));
                }
                // The wheel's spin, its tip's travel, the joints that carry it.
                let r_w = cp.point - c_w;
                lin.cols
                    .push((o + WHEEL + w, row(-a.cross(r_w), -a.dot(cp.normal))));
                if let (Some(s), Some(d)) = (geo.spring, dir) {
                    lin.cols.push((o + TIP + s, row(-d, 0.0)));
                }
                if nq > 0 {
                    for j in 0..lin.link.min(nq) {
                        let col = self.pose.column(lin.link, j, cp.point);
                        lin.cols.push((j, row(-col, -cp.normal.z)));
                    }
                }
            }
        }
    }

    /// Newton iterations on V′ from V; returns whether the force tolerance was met.
    fn newton(
        &mut self,
        dt: f64,
        model: &GearModel,
        servos: &mut [ServoRow],
    ) -> Result<bool, &'static str> {
        self.v.copy_from(&self.v0);
        for lin in &mut self.lins {
            lin.w_next = None;
        }
        let warm = model.params.newton_warm_start && self.warm_dt == Some(dt);
        // Whether the chord iteration on the latest factorisation, this step's own, is still
        // to be tried (none before the step's first: a reused one is an earlier step's).
        let mut chord_ready = false;
        let mut reuse = warm && model.params.newton_reuse && self.factored_dt == Some(dt);
        let mut reused = false;
        for it in 0.. {
            let slope = it > 1 || (it == 1 && !warm);
            let worst = self.evaluate_all(it == 0, warm, slope, dt, model);
            let servo_changed = it > 0 && clamp_servos(servos, &self.v);
            if it > 0 && worst <= self.tolerance && !servo_changed {
                return Ok(true);
            }
            // A reused factorisation's iterate does not count against the limit: a step that
            // misses there still gets its MAX_ITERATIONS solves on its own system.
            if it >= MAX_ITERATIONS + reused as usize {
                return Ok(false);
            }
            // A warm step's first solve: on the last factorisation, refined against this
            // step's system. The chord's residual assumes the factorisation is this step's, so
            // it waits for this step's own first factorisation; a miss goes on by assembling
            // and factorising.
            if reuse {
                reuse = false;
                if self.reuse(dt, servos, model.contact.law.mu) {
                    reused = true;
                    continue;
                }
            }
            // After each of the step's own factorisations: one iteration on it. It is kept
            // only if it meets the tolerance (not tried on the law when the latest stiffnesses
            // already foresee a miss); otherwise the iterate before it is restored (the
            // contacts' evaluations and V′) and Newton factorises about that iterate as it
            // would have without it. (Keeping a chord iterate that only halved the mismatch,
            // to try another from it, left experiment A at a 1e-6 tolerance with 363 steps at
            // Newton's limit instead of 68, and E 0.187° instead of 0.138°.)
            if it > 0 && !servo_changed && chord_ready {
                self.saved.clear();
                self.saved.extend(self.lins.iter().map(|lin| lin.eval));
                self.v_saved.copy_from(&self.v);
                let foreseen = self.chord(dt, model.contact.law.mu);
                if foreseen <= self.tolerance {
                    let worst = self.evaluate_all(false, warm, true, dt, model);
                    let v = &self.v;
                    if worst <= self.tolerance
                        && !servos.iter().any(|sv| sv.over_limit(v).is_some())
                    {
                        return Ok(true);
                    }
                }
                for (lin, at) in self.lins.iter_mut().zip(&self.saved) {
                    lin.eval = *at;
                    lin.w_next = None;
                }
                self.v.copy_from(&self.v_saved);
            }
            self.solve(dt, servos)?;
            chord_ready = model.params.newton_chord;
        }
        unreachable!("the loop returns")
    }

    /// Every contact at the iterate `v`: predicted from the last step's model (the first
    /// iteration of a warm step) or evaluated; returns the largest mismatch against the last
    /// solve's prediction (zero on the first iteration).
    fn evaluate_all(
        &mut self,
        first: bool,
        warm: bool,
        slope: bool,
        dt: f64,
        model: &GearModel,
    ) -> f64 {
        let nq = self.nq;
        let qd = &self.v.as_slice()[..nq];
        let mut worst: f64 = 0.0;
        for lin in &mut self.lins {
            if first && warm {
                predict(lin, &self.v, dt, model);
                continue;
            }
            if first {
                lin.spin_before = None;
            }
            let v_c = if nq > 0 {
                lin.cp.map_or(Vector::ZERO, |cp| {
                    self.pose.point_velocity(lin.link, cp.point, qd)
                })
            } else {
                Vector::ZERO
            };
            evaluate(lin, slope, &self.v, v_c, dt, model);
            if !first {
                worst = worst.max(lin.mismatch(model.contact.law.mu));
            }
        }
        worst
    }

    /// One linear solve about the latest evaluation: V′ into `v`, and each contact's
    /// prediction of its forces there.
    fn solve(&mut self, dt: f64, servos: &[ServoRow]) -> Result<(), &'static str> {
        self.a.copy_from(&self.a0);
        self.b.copy_from(&self.b0);
        for (i, lin) in self.lins.iter().enumerate() {
            // A −= dt Jᵀ K J, b += dt Jᵀ (f − K w).
            let rest: [f64; 4] =
                std::array::from_fn(|r| lin.eval.f[r] - lin.eval.k[r] * lin.eval.w[r]);
            add_jt(lin, &rest, dt, self.b.as_mut_slice());
            self.a.add_contact(i / 5, &lin.cols, &lin.eval.k, -dt);
        }
        for sv in servos {
            let (diagonal, rhs) = sv.row(dt);
            if let Some(d) = diagonal {
                self.a.add_diagonal(sv.col, d);
            }
            self.b[sv.col] += rhs;
        }
        self.chain
            .solve(&self.a, &mut self.b)
            .map_err(|_| {
                self.factored_dt = None;
                "lost the positive definiteness of their implicit system (a stiffness or damping too large for the step)"
            })?;
        self.solves += 1;
        self.factorisations += 1;
        self.factored_dt = Some(dt);
        self.factored_servos = servo_set(servos);
        std::mem::swap(&mut self.v, &mut self.b);
        for lin in &mut self.lins {
            let k = lin.eval.k;
            lin.predict_at(&self.v, &k);
            lin.k_sys = k;
        }
        Ok(())
    }

    /// The linear model about the latest evaluation solved on the factorisation of an
    /// earlier step (`factored_dt` = dt): V ← V + F⁻¹ (b − A V), with A and b this step's
    /// system as [`Self::solve`] would assemble it (A V from the fixed part's product and
    /// each contact's Jᵀ K J V, without assembling), until the last correction moves no
    /// contact's predicted force by more than a tenth of the tolerance (at most
    /// `REUSE_ITERATIONS` corrections). The corrections contract by ‖I − F⁻¹A‖, small while
    /// the geometry, the stiffnesses and the servos' active set change little from step to
    /// step; what is left after the last is a tenth of the tolerance times that factor.
    /// Returns whether it settled; then V and each contact's prediction there are set as
    /// after a solve.
    fn reuse(&mut self, dt: f64, servos: &[ServoRow], mu: f64) -> bool {
        // Only on a factorisation whose contact stiffnesses and servo rows are this model's
        // within REUSE_STIFFNESS: a stiffer factorisation would understate each correction
        // (a contact that sticks there and slides here), and the corrections' size would no
        // longer bound what is left.
        let near = |k: f64, ks: f64| (k - ks).abs() <= REUSE_STIFFNESS * ks.abs().max(k.abs());
        if self.factored_servos != servo_set(servos)
            || !self
                .lins
                .iter()
                .all(|lin| (0..4).all(|k| near(lin.eval.k[k], lin.k_sys[k])))
        {
            return false;
        }
        // Start from the last step's change carried on (steady acceleration), not from V.
        self.v += &self.dv_last;
        self.w_cur.clear();
        self.w_cur
            .extend(self.lins.iter().map(|lin| wvec(lin, &self.v)));
        for _ in 0..REUSE_ITERATIONS {
            let r = &mut self.b;
            self.a0.mul(&self.v, r);
            let rs = r.as_mut_slice();
            for (ri, b0) in rs.iter_mut().zip(self.b0.as_slice()) {
                *ri = b0 - *ri;
            }
            for (lin, w) in self.lins.iter().zip(&self.w_cur) {
                // b − A V gains dt Jᵀ (f + K (J V − w)): the linear model's forces at V.
                let fl: [f64; 4] = std::array::from_fn(|k| {
                    dt * (lin.eval.f[k] + lin.eval.k[k] * (w[k] - lin.eval.w[k]))
                });
                add_jt(lin, &fl, 1.0, rs);
            }
            for sv in servos {
                rs[sv.col] += sv.residual(dt, self.v.as_slice()[sv.col]);
            }
            self.chain.resolve(r);
            self.solves += 1;
            self.v += &*r;
            let mut change: f64 = 0.0;
            for (lin, w) in self.lins.iter().zip(&mut self.w_cur) {
                let dw = wvec(lin, r);
                let scale = lin.scale(mu);
                for k in 0..4 {
                    w[k] += dw[k];
                    change = change.max((lin.eval.k[k] * dw[k]).abs() / scale[k]);
                }
            }
            if !change.is_finite() {
                return false;
            }
            if change <= REUSE_SETTLED * self.tolerance {
                for lin in &mut self.lins {
                    let k = lin.eval.k;
                    lin.predict_at(&self.v, &k);
                }
                return true;
            }
        }
        false
    }

    /// One chord iteration on the last full solve's factorisation: the momentum balance's
    /// residual at V′ is the contacts' forces less the ones the linear model gave there,
    /// r = dt Σ Jᵀ (f − f_pred), so V″ = V′ + A⁻¹ r with A as factorised (its servos and
    /// stiffnesses unchanged); each contact's prediction is then f + K_sys (w(V″) − w).
    /// Returns the mismatch the stiffnesses of the latest evaluation foresee there,
    /// |(K − K_sys)(w(V″) − w)| on the largest row (as [`ContactLin::mismatch`] scales it):
    /// more than the tolerance, and the law need not be evaluated to know the chord fails.
    fn chord(&mut self, dt: f64, mu: f64) -> f64 {
        self.b.fill(0.0);
        let b = self.b.as_mut_slice();
        for lin in &self.lins {
            let rest: [f64; 4] = std::array::from_fn(|r| lin.eval.f[r] - lin.eval.pred[r]);
            add_jt(lin, &rest, dt, b);
        }
        self.chain.resolve(&mut self.b);
        self.solves += 1;
        self.v += &self.b;
        let mut foreseen: f64 = 0.0;
        for lin in &mut self.lins {
            let k_sys = lin.k_sys;
            let w1 = lin.predict_at(&self.v, &k_sys);
            let scale = lin.scale(mu);
            for r in 0..4 {
                let off = (lin.eval.k[r] - lin.k_sys[r]) * (w1[r] - lin.eval.w[r]);
                foreseen = foreseen.max(off.abs() / scale[r]);
            }
        }
        foreseen
    }

    /// Accepts V′: the law's states and outcomes from its last evaluation, positions x + dt V′.
    fn accept(&self, dt: f64, model: &GearModel, state: &mut State, outs: &mut [[ContactOut; 5]]) {
        let nq = self.nq;
        for (g, gear) in state.gears.iter_mut().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for w in 0..5 {
                let lin = &self.lins[5 * g + w];
                let active = lin.eval.f[0] > 0.0;
                gear.wheels[w].bristle = if active {
                    lin.eval.trial
                } else {
                    BristleState::default()
                };
                if let (Some(brush), Some(b)) =
                    (&model.contact.brush, state.brush.get_mut(5 * g + w))
                {
                    if !active {
                        b.reset();
                    } else if lin.brush_of == lin.eval.number {
                        b.clone_from(&lin.brush_trial);
                    } else {
                        // A restored evaluation: its step again, from the step's start.
                        let patch = model.contact.hertz.patch(lin.eval.f[0]);
                        brush.step_from(&lin.brush_start, b, &lin.eval.kin, &patch, dt);
                    }
                }
                outs[g][w] = match lin.cp {
                    Some(cp) if active => ContactOut {
                        active,
                        normal: lin.eval.f[0],
                        point: cp.point,
                        n: cp.normal,
                        tangential: cp.t_roll * lin.eval.f[1] + cp.t_lat * lin.eval.f[2],
                        slip_speed: lin.eval.tr.slip_speed,
                        sliding: lin.eval.tr.sliding,
                        gross: model.contact.is_gross(
                            lin.eval.tr.sliding,
                            lin.eval.tr.slip_speed,
                            lin.eval.rolling,
                        ),
                        tau: model.contact.tau_max(lin.eval.p0),
                        roll_force: lin.eval.f[1],
                        utilisation: lin.eval.tr.utilisation,
                    },
                    _ => ContactOut::default(),
                };
            }
            let v = self.v.as_slice();
            let b = &mut gear.ball;
            b.vel = Vector::new(v[o], v[o + 1], v[o + 2]);
            b.angvel = Vector::new(v[o + 3], v[o + 4], v[o + 5]);
            b.pos += dt * b.vel;
            let wl = b.angvel.length();
            if wl > 0.0 {
                b.rot = (Rotation::from_axis_angle(b.angvel / wl, wl * dt) * b.rot).normalize();
            }
            for (w, wheel) in gear.wheels.iter_mut().enumerate() {
                wheel.rate = v[o + WHEEL + w];
                wheel.angle += dt * wheel.rate;
            }
            for (s, tip) in gear.tips.iter_mut().enumerate() {
                tip.s_dot = v[o + TIP + s];
                tip.s += dt * tip.s_dot;
            }
        }
        for j in 0..nq {
            state.qd[j] = self.v.as_slice()[j];
            state.q[j] += dt * state.qd[j];
        }
    }
}

impl Stepper for ImplicitStepper {
    fn step(&mut self, step: &Step, state: &mut State, out: &mut StepOutput) -> StepResult {
        let (model, dt) = (step.model, step.dt);
        model.chain.pose(&state.q, &mut self.pose);
        let iw = ServoRow {
            col: self.wheel_col(0, IW),
            target: step.targets.1,
            law: model.wheel_motor,
            clamped: None,
        };
        let joint = ServoRow {
            col: 0,
            target: step.targets.0,
            law: model.joint_motor,
            clamped: None,
        };
        let mut servos = [iw, joint];
        let n_servos = if self.nq > 0 { 2 } else { 1 };
        self.solves = 0;
        self.factorisations = 0;
        self.gather(state);
        self.fixed_part(dt, model, state, step.t);
        self.linearise(model, state);
        let converged = self
            .newton(dt, model, &mut servos[..n_servos])
            .map_err(|reason| SimError::Unstable {
                body: "the gears".into(),
                reason: reason.into(),
                t: step.t,
            })?;
        self.warm_dt = converged.then_some(dt);
        self.dv_last.copy_from(&self.v);
        self.dv_last -= &self.v0;
        self.accept(dt, model, state, &mut out.contacts);
        out.solves = self.solves;
        out.factorisations = self.factorisations;
        out.converged = converged;
        let joint_torque = if self.nq > 0 {
            model.joint_motor.torque(step.targets.0, state.qd[0])
        } else {
            0.0
        };
        let iw_torque = model
            .wheel_motor
            .torque(step.targets.1, state.gears[0].wheels[IW].rate);
        out.motor_torques = [joint_torque, iw_torque];
        Ok(())
    }

    fn poses(&self, model: &GearModel, state: &State, out: &mut Vec<BodyPose>) {
        let mut pose = ChainPose::default();
        model.chain.pose(&state.q, &mut pose);
        reduced_poses(model, state, &pose, out);
    }

    fn iterates(&self) -> bool {
        true
    }
}

/// Clamps each servo whose torque at iterate `v` asks for more than its limit; returns
/// whether one was newly clamped.
fn clamp_servos(servos: &mut [ServoRow], v: &DVector<f64>) -> bool {
    let mut changed = false;
    for sv in servos.iter_mut() {
        if let Some(t) = sv.over_limit(v) {
            sv.clamped = Some(t);
            changed = true;
        }
    }
    changed
}

/// Which of `servos` are clamped.
fn servo_set(servos: &[ServoRow]) -> ServoSet {
    let mut set = [false; 2];
    for (s, sv) in set.iter_mut().zip(servos) {
        *s = sv.clamped.is_some();
    }
    set
}

/// `out` += s Jᵀ x for one contact: x on its rows (approach, roll, lateral, spin) scattered to
/// the unknowns its Jacobian has columns for, each column's four products summed in row order
/// (s = 1 adds the sums themselves, bit for bit).
fn add_jt(lin: &ContactLin, x: &[f64; 4], s: f64, out: &mut [f64]) {
    for &(c, j) in &lin.cols {
        out[c] += s * (j[0] * x[0] + j[1] * x[1] + j[2] * x[2] + j[3] * x[3]);
    }
}

/// w = J V for one contact.
fn wvec(lin: &ContactLin, v: &DVector<f64>) -> [f64; 4] {
    // By the slice: a vector's own indexing checks its shape at every access.
    let v = v.as_slice();
    let mut w = [0.0; 4];
    for &(c, j) in &lin.cols {
        for r in 0..4 {
            w[r] += j[r] * v[c];
        }
    }
    w
}

/// Above this use of its friction budget a contact's stiffness is taken from the slope between
/// two iterates (the law's saturation has bent its force away from the linear secant).
const SECANT_FROM_USE: f64 = 0.2;

/// The normal force N at the step's end (approach δ₀ − dt wₙ, rate −wₙ) and its stiffness
/// dN/dwₙ = −(dt ∂N/∂δ + ∂N/∂δ̇) (zero out of contact).
fn normal_force(delta0: f64, w_n: f64, dt: f64, model: &GearModel) -> (f64, f64) {
    let normal_law = &model.contact.normal;
    let delta = delta0 - dt * w_n;
    let rate = -w_n;
    let normal = normal_law.force(delta, rate);
    let kn = if normal > 0.0 {
        let s = normal_law.stiffness(delta, rate);
        -(dt * s.d_delta + s.d_rate)
    } else {
        0.0
    };
    (normal, kn)
}

/// The first linearisation of a step that follows a converged one of the same length: the
/// normal force evaluated at `v`, the traction predicted by the linear model the last step was
/// accepted with, f = f_last + K (w − w_last). The law itself is evaluated at the solve's
/// result, and the step accepted only when it agrees, as after a fresh linearisation.
///
/// The spin torque adds the drift the last step showed: the part of its change from the step
/// before that its change of spin rate did not explain, (f_last − f_before) − K (w_last −
/// w_before). The torque follows the bristles' twist, which the rolling relaxes and the joints'
/// motion winds on from step to step, so the last model alone lags it by a step: on the arms
/// that lag is most of what a first solve misses (three quarters or more of the contacts left
/// outside the tolerance after it, mostly on the pole contacts IW and SW₁). The forces' drift
/// is not added: it is of the size of the Newton residuals left at acceptance, and adding it
/// took more solves, not fewer.
fn predict(lin: &mut ContactLin, v: &DVector<f64>, dt: f64, model: &GearModel) {
    if lin.cp.is_none() {
        return;
    }
    let w = wvec(lin, v);
    let (normal, kn) = normal_force(lin.delta0, w[0], dt, model);
    // Only between steps that all carry load: making or breaking contact, the torque jumps to
    // or from zero, which is no drift.
    let loaded = lin.eval.f[0] > 0.0;
    let drift = match lin.spin_before {
        Some((f, w)) if loaded && normal > 0.0 => {
            (lin.eval.f[SPIN] - f) - lin.eval.k[SPIN] * (lin.eval.w[SPIN] - w)
        }
        _ => 0.0,
    };
    lin.spin_before = loaded.then_some((lin.eval.f[SPIN], lin.eval.w[SPIN]));
    for r in 1..4 {
        lin.eval.f[r] += lin.eval.k[r] * (w[r] - lin.eval.w[r]);
    }
    lin.eval.f[SPIN] += drift;
    lin.eval.f[0] = normal;
    lin.eval.k[0] = kn;
    lin.eval.w = w;
}

/// The contact law at iterate `v` (the carrier link's velocity at the contact `v_c`): w, f,
/// the stiffnesses and the trial bristle state.
fn evaluate(
    lin: &mut ContactLin,
    slope: bool,
    v: &DVector<f64>,
    v_c: Vector,
    dt: f64,
    model: &GearModel,
) {
    let Some(cp) = lin.cp else { return };
    let contact = &model.contact;
    let w = lin.w_next.take().unwrap_or_else(|| wvec(lin, v));
    lin.eval.w = w;
    let (normal, kn) = normal_force(lin.delta0, w[0], dt, model);
    // Rolling speed: the mean of ball and wheel surface velocities relative to the carrier.
    // The ball's velocity at p is in v (ball block), the carrier's from the chain.
    let ball = lin.cols[0].0; // the ball's v_x column (see the Jacobian's column order)
    let vs = v.as_slice();
    let vb = Vector::new(vs[ball], vs[ball + 1], vs[ball + 2]);
    let wb = Vector::new(vs[ball + 3], vs[ball + 4], vs[ball + 5]);
    let v_bp = vb + wb.cross(lin.r_b);
    let v_rel = cp.normal * w[0] + cp.t_roll * w[1] + cp.t_lat * w[2];
    let mean = (v_bp - v_c) - 0.5 * v_rel;
    let rolling = (mean - cp.normal * mean.dot(cp.normal)).length();
    let patch = contact.hertz.patch(normal);
    let kin = ContactKinematics {
        slip_velocity: [w[1], w[2]],
        spin_rate: w[3],
        rolling_speed: rolling,
        surfaces_along_x: mean.dot(cp.t_roll) > 0.0,
    };
    let mut state = lin.state;
    lin.evaluations += 1;
    let tr = match &contact.brush {
        Some(brush) => {
            lin.brush_of = lin.evaluations;
            brush.step_from(&lin.brush_start, &mut lin.brush_trial, &kin, &patch, dt)
        }
        None => contact.law.step(&mut state, &kin, &patch, dt),
    };
    let f = [normal, tr.force[0], tr.force[1], tr.spin_torque];
    let mut k = [kn, tr.secant[0], tr.secant[1], tr.secant[2]];
    let saturating = |t: &nhsim_contact::Traction| t.sliding || t.utilisation > SECANT_FROM_USE;
    if saturating(&tr) && saturating(&lin.eval.tr) && slope && contact.brush.is_none() {
        // Sliding, or saturating, at two iterates: the slope the law showed between them (a
        // 1-D secant per component), bounded by the stuck stiffness and zero. The closed-form
        // law's own secant holds its saturation fixed, and over-predicts how much a force near
        // or on its budget can still change. The brush's is the step's derivative, its sliding
        // elements turning on their bound, and keeps it: on an arm the slope between iterates
        // left Newton short at 106 of 974 steps of paper/expA-dynamic's first 0.1 s, with
        // gross slip at every gear's OW₂; the brush's own secant converges at every step.
        for r in 1..4 {
            let dw = w[r] - lin.eval.w_prev[r];
            if dw.abs() > 1e-12 * (w[r].abs() + 1e-9) {
                let slope = (f[r] - lin.eval.f[r]) / dw;
                k[r] = slope.clamp(tr.secant[r - 1].min(0.0), 0.0);
            }
        }
    }
    lin.eval.w_prev = w;
    lin.eval.f = f;
    lin.eval.k = k;
    lin.eval.trial = state;
    lin.eval.tr = tr;
    lin.eval.number = lin.evaluations;
    lin.eval.kin = kin;
    lin.eval.rolling = rolling;
    lin.eval.c_patch = patch.c();
    lin.eval.p0 = patch.p0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamic::params::{DynamicParams, RigParams};
    use crate::Configuration;

    /// The rig rolling at 10 rad/s under its light load, after `steps` steps from rest.
    fn rolling_rig(steps: usize) -> (GearModel, State) {
        let r = RigParams {
            alpha_rad: 30f64.to_radians(),
            input_speed_radps: 10.0,
            load_torque_n_m: 0.0005,
            ramp_s: 0.0,
        };
        let p = DynamicParams::prototype_rig(r, 50.0);
        let model = GearModel::compile(&p, &Configuration::new(&[r.alpha_rad], 0.0)).unwrap();
        let mut state = model.initial.clone();
        let mut stepper = ImplicitStepper::new(&model);
        let mut out = StepOutput::new(1);
        for k in 0..steps {
            let step = Step {
                model: &model,
                dt: p.implicit_dt_s,
                t: k as f64 * p.implicit_dt_s,
                targets: (0.0, 10.0),
                fresh: true,
            };
            stepper.step(&step, &mut state, &mut out).unwrap();
        }
        (model, state)
    }

    /// The warm start's prediction of a loaded contact's spin torque carries the drift the last
    /// step showed, f_last + K (w − w_last) + (f_last − f_before) − K (w_last − w_before), and
    /// keeps (f_last, w_last) for the next; the forces carry none. Without load at the last step
    /// or at the prediction the drift is zero (the torque jumps to or from zero there), and an
    /// unloaded step keeps nothing.
    #[test]
    fn the_spin_drift_is_carried_between_loaded_steps_only() {
        let (model, _) = rolling_rig(0);
        let dt = model.params.implicit_dt_s;
        let v = DVector::zeros(GEAR_DOFS);
        // No Jacobian columns: w = 0 at the prediction.
        let lin = |normal: f64, delta0: f64| ContactLin {
            cp: Some(ContactPoint {
                normal: Vector::Z,
                delta: delta0,
                point: Vector::ZERO,
                t_roll: Vector::X,
                t_lat: Vector::Y,
            }),
            delta0,
            eval: Evaluation {
                f: [normal, 0.3, -0.2, 2e-4],
                w: [0.0, 1e-4, -2e-4, 5.0],
                k: [0.0, -1e3, -1e3, -2e-5],
                ..Default::default()
            },
            spin_before: Some((1.5e-4, 4.0)),
            ..Default::default()
        };
        let (f_last, w_last, k, (f_before, w_before)) = (2e-4, 5.0, -2e-5, (1.5e-4, 4.0));
        let linear = f_last + k * (0.0 - w_last);
        let drift = (f_last - f_before) - k * (w_last - w_before);
        let mut loaded = lin(50.0, 2e-6);
        predict(&mut loaded, &v, dt, &model);
        assert!(loaded.eval.f[0] > 0.0);
        assert!(
            (loaded.eval.f[SPIN] - (linear + drift)).abs() < 1e-18,
            "{}",
            loaded.eval.f[SPIN]
        );
        assert_eq!(loaded.eval.f[1], 0.3 + (-1e3) * (0.0 - 1e-4));
        assert_eq!(loaded.spin_before, Some((f_last, w_last)));
        let mut lifted = lin(0.0, 2e-6);
        predict(&mut lifted, &v, dt, &model);
        assert_eq!(lifted.eval.f[SPIN], linear);
        assert_eq!(lifted.spin_before, None);
        let mut separating = lin(50.0, -1e-6);
        predict(&mut separating, &v, dt, &model);
        assert_eq!(separating.eval.f[0], 0.0);
        assert_eq!(separating.eval.f[SPIN], linear);
    }

    /// Newton on the contacts converges to the law's own fixed point: from the same state, a
    /// step of 0.5 ms of the rolling rig (the IW motor's target raised by 5 %, a transient
    /// through every contact) meets a tolerance of 1e-10 of the friction budget within the
    /// iteration limit, and the default 1e-3 lands within 1e-3 μN of that solution on every
    /// contact force in at most three solves.
    #[test]
    fn newton_converges_to_the_contact_laws_fixed_point() {
        let (model, state) = rolling_rig(200);
        let dt = 5e-4;
        let step = Step {
            model: &model,
            dt,
            t: 0.1,
            targets: (0.0, 10.5),
            fresh: true,
        };
        let solve = |tolerance: f64| {
            let mut stepper = ImplicitStepper::new(&model);
            stepper.tolerance = tolerance;
            let mut s = state.clone();
            let mut out = StepOutput::new(1);
            stepper.step(&step, &mut s, &mut out).unwrap();
            (out, s)
        };
        let (tight, s_tight) = solve(1e-10);
        let (loose, _) = solve(1e-3);
        assert!(
            tight.converged,
            "no convergence to 1e-10 in {} solves",
            tight.solves
        );
        assert!(
            loose.converged && loose.solves <= 3,
            "{} solves",
            loose.solves
        );
        let mu = model.contact.law.mu;
        for (a, b) in tight.contacts[0].iter().zip(&loose.contacts[0]) {
            let budget = mu * a.normal;
            assert!((a.normal - b.normal).abs() < 1e-3 * a.normal);
            assert!((a.roll_force - b.roll_force).abs() < 1e-3 * budget);
            assert!((a.tangential - b.tangential).length() < 1e-3 * budget);
        }
        // The input wheel follows its raised target through the contact's traction.
        assert!(s_tight.gears[0].wheels[IW].rate > state.gears[0].wheels[IW].rate);
    }
}
