//! The implicit integrator of the dynamic plant: every gear, shaft, motor and link in reduced
//! coordinates, advanced together by backward Euler with Newton iterations on the contact law.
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
//! Each contact contributes Jᵀ f, with w = J V its normal approach rate, rolling and lateral slip
//! velocities and spin rate, and f = (N, F_roll, F_lat, M_spin) on the ball. N is Hunt–Crossley
//! at the step's end, δ′ = δ − dt w_n; the traction is [`nhsim_contact::TractionLaw::step`] from
//! the step's start state. Their stiffnesses are dN/dw_n = −(dt ∂N/∂δ + ∂N/∂δ̇) and
//! the law's own stiffness ([`nhsim_contact::Traction::secant`]: the stuck bristle's, or while
//! sliding the secant on the friction budget; a contact that slid at the previous iterate too
//! uses the slope the law showed between the two). The springs, shafts (stiffness and damping) and the
//! velocity servos (with their torque limits) enter the same system. It is symmetric positive
//! definite and solved by Cholesky. The contacts are evaluated again at V′; when every force is
//! within `tolerance` of its linear prediction the step is accepted with the law's states from
//! that evaluation, otherwise it is linearised there and solved again.
//!
//! Backward Euler damps the stiff contact and bristle modes (10⁴–10⁵ rad/s) instead of
//! resolving them, so dt is set by the motion (rolling, the servos, the links: ≲ 10² rad/s),
//! not by the steel's stiffness. Its steady states are exact: rolling creep, which sets the
//! transmission ratio, is the law's own steady state u = sλ/V whatever dt.
//!
//! ## Links
//! The links form a planar serial chain on vertical revolute joints ([`PlanarChain`]): its mass
//! matrix and velocity (Coriolis, centripetal) terms are written out, not taken from rapier,
//! whose multibodies cannot be linearised against the contacts. The wheels' and tips' masses
//! ride with their links (see [`super::reduced`]).

// Index loops run over parallel arrays (Jacobian rows, forces, stiffnesses): clearer as indices.
#![allow(clippy::needless_range_loop)]

use super::geometry::{ball_on_wheel, ContactPoint};
use super::reduced::{ContactOut, LinkFrame, RConst, RGear};
use super::stats::NewtonStats;
use super::{ContactShared, Shaft, ShaftOutput, GROSS_SLIP_MIN_SPEED_MPS, IW};
use nalgebra::{DMatrix, DVector};
use nhsim_contact::traction::hunt_crossley;
use nhsim_contact::{BristleState, ContactKinematics, Traction};
use rapier3d_f64::math::{Rotation, Vector};

/// Velocity unknowns per gear: ball v (3), ball ω (3), wheel spins (5), tip travel rates (2).
pub(crate) const GEAR_DOFS: usize = 13;
const BALL_V: usize = 0;
const BALL_W: usize = 3;
const WHEEL: usize = 6;
const TIP: usize = 11;

/// A planar serial chain: link l (1…m) turns about z at joint l−1 (the origin of link l) on
/// link l−1; link 0 is the fixed base.
#[derive(Debug, Clone)]
pub(crate) struct PlanarChain {
    /// Per link 1…m: mass [kg], centre of mass in the link frame [m], inertia about z through
    /// it [kg·m²], length to the next joint [m].
    mass: Vec<f64>,
    com: Vec<Vector>,
    inertia: Vec<f64>,
    lengths: Vec<f64>,
    /// Joint angles θ (link l relative to link l−1) [rad] and rates [rad/s].
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// Joint j's position (the origin of link j+1) and link l's heading, for the current q.
    joints: Vec<Vector>,
    psi: Vec<f64>,
}

impl PlanarChain {
    pub fn new(mass: Vec<f64>, com: Vec<Vector>, inertia: Vec<f64>, lengths: Vec<f64>) -> Self {
        let m = mass.len();
        let mut c = Self {
            mass,
            com,
            inertia,
            lengths,
            q: vec![0.0; m],
            qd: vec![0.0; m],
            joints: vec![Vector::ZERO; m],
            psi: vec![0.0; m + 1],
        };
        c.update();
        c
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// Origin of link l (0: the base) [m].
    pub fn origin(&self, l: usize) -> Vector {
        if l == 0 {
            Vector::ZERO
        } else {
            self.joints[l - 1]
        }
    }

    /// Heading of link l about z [rad].
    pub fn heading(&self, l: usize) -> f64 {
        self.psi[l]
    }

    /// Copies q and θ̇ into `out` (to take back a step; no allocation once sized).
    pub fn save(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(&self.q);
        out.extend_from_slice(&self.qd);
    }

    /// Puts back what [`Self::save`] saved.
    pub fn restore(&mut self, saved: &[f64]) {
        let m = self.len();
        self.q.copy_from_slice(&saved[..m]);
        self.qd.copy_from_slice(&saved[m..2 * m]);
        self.update();
    }

    /// Joint positions and link headings from q.
    pub fn update(&mut self) {
        for l in 1..=self.len() {
            self.psi[l] = self.psi[l - 1] + self.q[l - 1];
            self.joints[l - 1] = if l == 1 {
                Vector::ZERO
            } else {
                self.joints[l - 2]
                    + Rotation::from_rotation_z(self.psi[l - 1])
                        * Vector::new(self.lengths[l - 2], 0.0, 0.0)
            };
        }
    }

    /// ∂v(x)/∂θ̇ⱼ = ẑ × (x − Jⱼ) for a point x on link l (zero for j ≥ l).
    pub fn column(&self, l: usize, j: usize, x: Vector) -> Vector {
        if j < l {
            Vector::Z.cross(x - self.joints[j])
        } else {
            Vector::ZERO
        }
    }

    /// Velocity of point x on link l at joint rates `qd`.
    pub fn point_velocity(&self, l: usize, x: Vector, qd: &[f64]) -> Vector {
        (0..l.min(self.len())).fold(Vector::ZERO, |v, j| v + self.column(l, j, x) * qd[j])
    }

    /// The links' frames (0: the base).
    pub fn frames(&self, out: &mut [LinkFrame]) {
        for (l, f) in out.iter_mut().enumerate() {
            *f = LinkFrame {
                o: self.origin(l),
                psi: self.psi[l],
            };
        }
    }

    /// Adds the mass matrix M(θ) to `a` and returns the velocity terms h(θ, θ̇) (Coriolis and
    /// centripetal, M θ̈ + h = τ) in `h`: M = Σₗ mₗ Jₗᵀ Jₗ + Iₗ 1ₗ 1ₗᵀ, h = Σₗ mₗ Jₗᵀ aₗ with aₗ the
    /// acceleration of link l's centre of mass at θ̈ = 0.
    pub fn mass_and_bias(&self, a: &mut DMatrix<f64>, h: &mut [f64]) -> f64 {
        h.fill(0.0);
        let mut kinetic = 0.0;
        for l in 1..=self.len() {
            let x = self.joints[l - 1] + Rotation::from_rotation_z(self.psi[l]) * self.com[l - 1];
            let v = self.point_velocity(l, x, &self.qd);
            let mut acc = Vector::ZERO;
            for i in 0..l {
                let v_joint = self.point_velocity(i, self.joints[i], &self.qd);
                acc += Vector::Z.cross(v - v_joint) * self.qd[i];
            }
            let (m, inertia) = (self.mass[l - 1], self.inertia[l - 1]);
            let w: f64 = self.qd[..l].iter().sum();
            kinetic += 0.5 * (m * v.length_squared() + inertia * w * w);
            for j in 0..l {
                let cj = self.column(l, j, x);
                h[j] += m * cj.dot(acc);
                for k in 0..l {
                    a[(j, k)] += m * cj.dot(self.column(l, k, x)) + inertia;
                }
            }
        }
        kinetic
    }
}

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
    /// At the latest evaluation: w, f, ∂f/∂w (diagonal), the prediction of the last solve.
    w: [f64; 4],
    f: [f64; 4],
    k: [f64; 4],
    /// w at the evaluation before (for the sliding secant).
    w_prev: [f64; 4],
    pred: [f64; 4],
    /// The law's state at the step's start, and after the latest evaluation.
    state: BristleState,
    trial: BristleState,
    tr: Traction,
    rolling: f64,
    /// Patch radius c [m] (scales the spin torque) and peak pressure p₀ [Pa] at the latest
    /// evaluation.
    c_patch: f64,
    p0: f64,
}

impl ContactLin {
    /// The largest difference between the latest forces and the last solve's prediction of
    /// them, relative to the friction budget μN (the normal force: to N; the spin torque: to
    /// μNc).
    fn mismatch(&self, mu: f64) -> f64 {
        let budget = (mu * self.f[0]).max(1e-3);
        let scale = [
            self.f[0].max(1e-3),
            budget,
            budget,
            budget * self.c_patch.max(1e-9),
        ];
        (0..4)
            .map(|r| (self.f[r] - self.pred[r]).abs() / scale[r])
            .fold(0.0, f64::max)
    }
}

/// A velocity servo's torque at rate ω′: gain (target − ω′) within ±limit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Servo {
    pub col: usize,
    pub target: f64,
    pub gain: f64,
    pub limit: f64,
    /// The torque sits at ±limit (decided at the latest iterate).
    clamped: Option<f64>,
}

impl Servo {
    pub fn new(col: usize, target: f64, gain: f64, limit: f64) -> Self {
        Self {
            col,
            target,
            gain,
            limit,
            clamped: None,
        }
    }
    pub fn torque(&self, rate: f64) -> f64 {
        (self.gain * (self.target - rate)).clamp(-self.limit, self.limit)
    }
}

/// What the step needs besides the gears: the chain, shafts, servos, loads.
pub(crate) struct StepInputs<'a> {
    pub shafts: &'a [Shaft],
    pub shaft_k: f64,
    pub shaft_c: f64,
    pub backlash: f64,
    /// θ at the start of the run (the shafts' zero twist).
    pub theta0: &'a [f64],
    pub servos: &'a mut [Servo],
    /// Constant torques on wheel spins: (gear, wheel, torque).
    pub loads: &'a [(usize, usize, f64)],
}

/// The coupled implicit step's workspace (kept between steps: no allocation per step).
#[derive(Debug, Clone)]
pub(crate) struct ImplicitSolver {
    nq: usize,
    a0: DMatrix<f64>,
    b0: DVector<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    v0: DVector<f64>,
    v: DVector<f64>,
    h: Vec<f64>,
    lins: Vec<ContactLin>,
    /// Mismatch between a contact's forces and their linear prediction that accepts a step,
    /// relative to its friction budget μN (normal force: to N).
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Steps, linear solves and steps that reached `max_iterations` without meeting the
    /// tolerance.
    pub newton: NewtonStats,
    /// Kinetic energy of the links at the last step's start [J].
    pub link_kinetic: f64,
}

impl ImplicitSolver {
    pub fn new(nq: usize, gears: usize, tolerance: f64) -> Self {
        let n = nq + GEAR_DOFS * gears;
        Self {
            nq,
            a0: DMatrix::zeros(n, n),
            b0: DVector::zeros(n),
            a: DMatrix::zeros(n, n),
            b: DVector::zeros(n),
            v0: DVector::zeros(n),
            v: DVector::zeros(n),
            h: vec![0.0; nq],
            lins: vec![ContactLin::default(); 5 * gears],
            tolerance,
            max_iterations: 8,
            newton: NewtonStats::default(),
            link_kinetic: 0.0,
        }
    }

    /// The unknown of wheel `wheel`'s spin in gear `gear` for `nq` joints.
    pub fn wheel_col(nq: usize, gear: usize, wheel: usize) -> usize {
        nq + GEAR_DOFS * gear + WHEEL + wheel
    }

    /// Advances the gears and the chain by `dt`. `frames` are the links' frames at the step's
    /// start (updated to its end). Writes each contact's outcome into `outs`; the servos keep
    /// their targets (their torques follow from the new rates).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        gears: &mut [RGear],
        chain: Option<&mut PlanarChain>,
        frames: &mut [LinkFrame],
        k: &RConst,
        sh: &ContactShared,
        inp: StepInputs,
        outs: &mut [[ContactOut; 5]],
    ) -> Result<(), &'static str> {
        self.gather(gears, chain.as_deref());
        self.fixed_part(dt, gears, chain.as_deref(), frames, k, &inp);
        self.linearise(gears, chain.as_deref(), frames, k, sh);
        let converged = self.newton(dt, chain.as_deref(), sh, inp.servos)?;
        self.newton.steps += 1;
        if !converged {
            self.newton.unconverged_steps += 1;
        }
        self.accept(dt, gears, chain, frames, sh, outs);
        for sv in inp.servos.iter_mut() {
            sv.clamped = None;
        }
        Ok(())
    }

    /// V at the step's start.
    fn gather(&mut self, gears: &[RGear], chain: Option<&PlanarChain>) {
        let nq = self.nq;
        if let Some(c) = chain {
            self.v0.as_mut_slice()[..nq].copy_from_slice(&c.qd[..nq]);
        }
        for (g, gear) in gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for i in 0..3 {
                self.v0[o + BALL_V + i] = gear.ball.vel[i];
                self.v0[o + BALL_W + i] = gear.ball.angvel[i];
            }
            for (w, wheel) in gear.wheels.iter().enumerate() {
                self.v0[o + WHEEL + w] = wheel.rate;
            }
            for (s, sp) in gear.springs.iter().enumerate() {
                self.v0[o + TIP + s] = sp.s_dot;
            }
        }
    }

    /// The part of the system that does not depend on the contacts: inertia, the chain's
    /// velocity terms, gravity, springs, shafts and loads (a0 V′ = b0 without contacts).
    fn fixed_part(
        &mut self,
        dt: f64,
        gears: &[RGear],
        chain: Option<&PlanarChain>,
        frames: &[LinkFrame],
        k: &RConst,
        inp: &StepInputs,
    ) {
        let nq = self.nq;
        self.a0.fill(0.0);
        self.b0.fill(0.0);
        if let Some(c) = chain {
            self.link_kinetic = c.mass_and_bias(&mut self.a0, &mut self.h);
        }
        let m_tip = k.m_tip + k.m_wheel;
        for g in 0..gears.len() {
            let o = nq + GEAR_DOFS * g;
            for i in 0..3 {
                self.a0[(o + BALL_V + i, o + BALL_V + i)] = k.m_ball;
                self.a0[(o + BALL_W + i, o + BALL_W + i)] = k.i_ball;
            }
            for w in 0..5 {
                self.a0[(o + WHEEL + w, o + WHEEL + w)] = k.i_wheel;
            }
            for s in 0..2 {
                self.a0[(o + TIP + s, o + TIP + s)] = m_tip;
            }
        }
        // M V, then the chain's velocity terms: M(θ) θ̇ − dt h.
        self.b0.gemv(1.0, &self.a0, &self.v0, 0.0);
        for j in 0..nq {
            self.b0[j] -= dt * self.h[j];
        }
        for (g, gear) in gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for i in 0..3 {
                self.b0[o + BALL_V + i] += dt * k.m_ball * k.gravity[i];
            }
            for (s, sp) in gear.springs.iter().enumerate() {
                let c = o + TIP + s;
                let dir = frames[sp.link].rot() * sp.dir_local;
                // F = k(δ_spacer − s′) − c ṡ′ with s′ = s + dt ṡ′, and the wheel's weight.
                self.a0[(c, c)] += dt * dt * k.k_spring + dt * k.c_spring;
                self.b0[c] +=
                    dt * (k.k_spring * (k.spacer - sp.s) + k.m_wheel * k.gravity.dot(dir));
            }
        }
        // Shafts: τ = k(twist − backlash) + c(η ω_in − ω_out) on the output, −η τ on the input.
        let half = 0.5 * inp.backlash;
        let q: &[f64] = chain.map_or(&[], |c| &c.q);
        for s in inp.shafts {
            let cin = Self::wheel_col(nq, s.input_gear, s.input_wheel);
            let a_in = gears[s.input_gear].wheels[s.input_wheel].angle;
            let (cout, a_out) = match s.output {
                ShaftOutput::Joint { index } => (
                    index,
                    q.get(index).copied().unwrap_or(0.0) - inp.theta0[index],
                ),
                ShaftOutput::InputWheel { gear } => {
                    (Self::wheel_col(nq, gear, IW), gears[gear].wheels[IW].angle)
                }
            };
            let twist = s.eta * a_in - a_out;
            if twist.abs() <= half {
                continue;
            }
            let tau0 = inp.shaft_k * (twist - half * twist.signum());
            let js = [(cin, s.eta), (cout, -1.0)];
            let kk = dt * dt * inp.shaft_k + dt * inp.shaft_c;
            for (ci, ji) in js {
                self.b0[ci] -= dt * ji * tau0;
                for (cj, jj) in js {
                    self.a0[(ci, cj)] += kk * ji * jj;
                }
            }
        }
        for &(g, w, tau) in inp.loads {
            self.b0[Self::wheel_col(nq, g, w)] += dt * tau;
        }
    }

    /// Each contact's geometry at the step's start and its Jacobian: the rows of
    /// w = (n, t_roll, t_lat)·(v_ball(p) − v_wheel(p)) and the spin (ω_ball − ω_wheel)·n.
    fn linearise(
        &mut self,
        gears: &[RGear],
        chain: Option<&PlanarChain>,
        frames: &[LinkFrame],
        k: &RConst,
        sh: &ContactShared,
    ) {
        let nq = self.nq;
        for (g, gear) in gears.iter().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for w in 0..5 {
                let lin = &mut self.lins[5 * g + w];
                let (c_w, a, dir) = gear_wheel(gear, w, frames);
                let cp = ball_on_wheel(gear.ball.pos, k.r_b, c_w, a, k.r_w, sh.rim);
                lin.cp = Some(cp);
                lin.delta0 = cp.delta;
                lin.r_b = cp.point - gear.ball.pos;
                lin.link = gear.wheels[w].link;
                lin.state = gear.wheels[w].state;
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
                if let (Some(s), Some(d)) = (gear.wheels[w].spring, dir) {
                    lin.cols.push((o + TIP + s, row(-d, 0.0)));
                }
                if let Some(c) = chain {
                    for j in 0..lin.link.min(nq) {
                        let col = c.column(lin.link, j, cp.point);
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
        chain: Option<&PlanarChain>,
        sh: &ContactShared,
        servos: &mut [Servo],
    ) -> Result<bool, &'static str> {
        let nq = self.nq;
        self.v.copy_from(&self.v0);
        for it in 0.. {
            let qd = &self.v.as_slice()[..nq];
            let mut worst: f64 = 0.0;
            for lin in &mut self.lins {
                evaluate(lin, it, &self.v, qd, chain, dt, sh);
                if it > 0 {
                    worst = worst.max(lin.mismatch(sh.law.mu));
                }
            }
            // Servos: clamp where the latest iterate asks for more than the limit. A servo
            // clamped once stays clamped for the step (an active set that cannot cycle).
            let mut servo_changed = false;
            for sv in servos.iter_mut() {
                let want = sv.gain * (sv.target - self.v[sv.col]);
                if it > 0 && sv.clamped.is_none() && want.abs() > sv.limit * (1.0 + 1e-9) {
                    sv.clamped = Some(sv.limit * want.signum());
                    servo_changed = true;
                }
            }
            if it > 0 && worst <= self.tolerance && !servo_changed {
                return Ok(true);
            }
            if it >= self.max_iterations {
                return Ok(false);
            }
            self.solve(dt, servos)?;
        }
        unreachable!("the loop returns")
    }

    /// One linear solve about the latest evaluation: V′ into `v`, and each contact's
    /// prediction of its forces there.
    fn solve(&mut self, dt: f64, servos: &[Servo]) -> Result<(), &'static str> {
        self.a.copy_from(&self.a0);
        self.b.copy_from(&self.b0);
        for lin in &self.lins {
            // A −= dt Jᵀ K J, b += dt Jᵀ (f − K w).
            let rest: [f64; 4] = std::array::from_fn(|r| lin.f[r] - lin.k[r] * lin.w[r]);
            for &(ca, ja) in &lin.cols {
                self.b[ca] += dt * (0..4).map(|r| ja[r] * rest[r]).sum::<f64>();
                for &(cb, jb) in &lin.cols {
                    let s: f64 = (0..4).map(|r| ja[r] * lin.k[r] * jb[r]).sum();
                    self.a[(ca, cb)] -= dt * s;
                }
            }
        }
        for sv in servos {
            match sv.clamped {
                Some(t) => self.b[sv.col] += dt * t,
                None => {
                    self.a[(sv.col, sv.col)] += dt * sv.gain;
                    self.b[sv.col] += dt * sv.gain * sv.target;
                }
            }
        }
        let a = std::mem::replace(&mut self.a, DMatrix::zeros(0, 0));
        let Some(chol) = a.cholesky() else {
            return Err("the implicit system lost positive definiteness");
        };
        chol.solve_mut(&mut self.b);
        self.a = chol.unpack_dirty();
        self.newton.solves += 1;
        std::mem::swap(&mut self.v, &mut self.b);
        for lin in &mut self.lins {
            let w1 = wvec(lin, &self.v);
            lin.pred = std::array::from_fn(|r| lin.f[r] + lin.k[r] * (w1[r] - lin.w[r]));
        }
        Ok(())
    }

    /// Accepts V′: the law's states and outcomes from its last evaluation, positions x + dt V′.
    fn accept(
        &self,
        dt: f64,
        gears: &mut [RGear],
        chain: Option<&mut PlanarChain>,
        frames: &mut [LinkFrame],
        sh: &ContactShared,
        outs: &mut [[ContactOut; 5]],
    ) {
        let nq = self.nq;
        for (g, gear) in gears.iter_mut().enumerate() {
            let o = nq + GEAR_DOFS * g;
            for w in 0..5 {
                let lin = &self.lins[5 * g + w];
                let active = lin.f[0] > 0.0;
                gear.wheels[w].state = if active {
                    lin.trial
                } else {
                    BristleState::default()
                };
                outs[g][w] = match lin.cp {
                    Some(cp) if active => ContactOut {
                        active,
                        normal: lin.f[0],
                        point: cp.point,
                        n: cp.normal,
                        tangential: cp.t_roll * lin.f[1] + cp.t_lat * lin.f[2],
                        slip_speed: lin.tr.slip_speed,
                        sliding: lin.tr.sliding,
                        gross: lin.tr.sliding
                            && lin.tr.slip_speed
                                > (sh.gross * lin.rolling).max(GROSS_SLIP_MIN_SPEED_MPS),
                        tau: sh.tau_over_p0 * lin.p0,
                        roll_force: lin.f[1],
                        utilisation: lin.tr.utilisation,
                    },
                    _ => ContactOut::default(),
                };
            }
            let b = &mut gear.ball;
            b.vel = Vector::new(self.v[o], self.v[o + 1], self.v[o + 2]);
            b.angvel = Vector::new(self.v[o + 3], self.v[o + 4], self.v[o + 5]);
            b.pos += dt * b.vel;
            let wl = b.angvel.length();
            if wl > 0.0 {
                b.rot = (Rotation::from_axis_angle(b.angvel / wl, wl * dt) * b.rot).normalize();
            }
            for (w, wheel) in gear.wheels.iter_mut().enumerate() {
                wheel.rate = self.v[o + WHEEL + w];
                wheel.angle += dt * wheel.rate;
            }
            for (s, sp) in gear.springs.iter_mut().enumerate() {
                sp.s_dot = self.v[o + TIP + s];
                sp.s += dt * sp.s_dot;
            }
        }
        if let Some(c) = chain {
            for j in 0..nq {
                c.qd[j] = self.v[j];
                c.q[j] += dt * c.qd[j];
            }
            c.update();
            c.frames(frames);
        }
    }
}

/// w = J V for one contact.
fn wvec(lin: &ContactLin, v: &DVector<f64>) -> [f64; 4] {
    let mut w = [0.0; 4];
    for &(c, j) in &lin.cols {
        for r in 0..4 {
            w[r] += j[r] * v[c];
        }
    }
    w
}

/// The contact law at iterate `v`: w, f, the stiffnesses and the trial bristle state.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    lin: &mut ContactLin,
    iterate: usize,
    v: &DVector<f64>,
    qd: &[f64],
    chain: Option<&PlanarChain>,
    dt: f64,
    sh: &ContactShared,
) {
    let Some(cp) = lin.cp else { return };
    let w = wvec(lin, v);
    lin.w = w;
    let delta = lin.delta0 - dt * w[0];
    let rate = -w[0];
    let normal = hunt_crossley(sh.k_hertz, delta, rate, sh.c_hc);
    let kn = if normal > 0.0 {
        let d_delta = 1.5 * sh.k_hertz * delta.sqrt() * (1.0 + 1.5 * sh.c_hc * rate);
        let d_rate = 1.5 * sh.c_hc * sh.k_hertz * delta.powf(1.5);
        -(dt * d_delta + d_rate)
    } else {
        0.0
    };
    // Rolling speed: the mean of ball and wheel surface velocities relative to the carrier.
    // The ball's velocity at p is in v (ball block), the carrier's from the chain.
    let v_c = chain.map_or(Vector::ZERO, |c| c.point_velocity(lin.link, cp.point, qd));
    let ball = lin.cols[0].0; // the ball's v_x column (see the Jacobian's column order)
    let vb = Vector::new(v[ball], v[ball + 1], v[ball + 2]);
    let wb = Vector::new(v[ball + 3], v[ball + 4], v[ball + 5]);
    let v_bp = vb + wb.cross(lin.r_b);
    let v_rel = cp.normal * w[0] + cp.t_roll * w[1] + cp.t_lat * w[2];
    let mean = (v_bp - v_c) - 0.5 * v_rel;
    let rolling = (mean - cp.normal * mean.dot(cp.normal)).length();
    let patch = sh.hertz.patch(normal);
    let kin = ContactKinematics {
        slip_velocity: [w[1], w[2]],
        spin_rate: w[3],
        rolling_speed: rolling,
    };
    let mut state = lin.state;
    let tr = sh.law.step(&mut state, &kin, &patch, dt);
    let f = [normal, tr.force[0], tr.force[1], tr.spin_torque];
    let mut k = [kn, tr.secant[0], tr.secant[1], tr.secant[2]];
    if tr.sliding && lin.tr.sliding && iterate > 0 {
        // Sliding at two iterates: the slope the law showed between them (a 1-D secant per
        // component), bounded by the stuck stiffness and zero. The law's own secant
        // over-predicts how much a force on its budget can still change.
        for r in 1..4 {
            let dw = w[r] - lin.w_prev[r];
            if dw.abs() > 1e-12 * (w[r].abs() + 1e-9) {
                let slope = (f[r] - lin.f[r]) / dw;
                k[r] = slope.clamp(tr.secant[r - 1].min(0.0), 0.0);
            }
        }
    }
    lin.w_prev = w;
    lin.f = f;
    lin.k = k;
    lin.trial = state;
    lin.tr = tr;
    lin.rolling = rolling;
    lin.c_patch = patch.c();
    lin.p0 = patch.p0;
}

/// World centre and axle of wheel `w` of `gear`, and its tip's guide direction (SWs).
fn gear_wheel(gear: &RGear, w: usize, frames: &[LinkFrame]) -> (Vector, Vector, Option<Vector>) {
    let wh = &gear.wheels[w];
    let f = &frames[wh.link];
    let r = f.rot();
    let (c_local, dir) = match wh.spring {
        Some(si) => {
            let sp = &gear.springs[si];
            (
                wh.centre_local + sp.dir_local * sp.s,
                Some(r * sp.dir_local),
            )
        }
        None => (wh.centre_local, None),
    };
    (f.o + r * c_local, r * wh.axis_local, dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-link planar arm of Spong, Hutchinson & Vidyasagar (Robot Modeling and Control,
    /// §7.4): M₁₁ = m₁c₁² + m₂(l₁² + c₂² + 2l₁c₂cos q₂) + I₁ + I₂, M₁₂ = m₂(c₂² + l₁c₂cos q₂) + I₂,
    /// M₂₂ = m₂c₂² + I₂; h = (−m₂l₁c₂ sin q₂ (2q̇₁q̇₂ + q̇₂²), m₂l₁c₂ sin q₂ q̇₁²).
    #[test]
    fn two_link_mass_matrix_and_velocity_terms_match_the_textbook() {
        let (m1, m2, l1, c1, c2, i1, i2) = (0.7, 0.4, 0.3, 0.12, 0.09, 2e-3, 1e-3);
        let mut ch = PlanarChain::new(
            vec![m1, m2],
            vec![Vector::new(c1, 0.0, 0.0), Vector::new(c2, 0.0, 0.0)],
            vec![i1, i2],
            vec![l1, 0.25],
        );
        ch.q = vec![0.4, -1.1];
        ch.qd = vec![0.8, -1.7];
        ch.update();
        let mut a = DMatrix::zeros(2, 2);
        let mut h = [0.0; 2];
        let kinetic = ch.mass_and_bias(&mut a, &mut h);
        let (q2, qd1, qd2) = (ch.q[1], ch.qd[0], ch.qd[1]);
        let m11 = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos()) + i1 + i2;
        let m12 = m2 * (c2 * c2 + l1 * c2 * q2.cos()) + i2;
        let m22 = m2 * c2 * c2 + i2;
        let s = m2 * l1 * c2 * q2.sin();
        let want_h = [-s * (2.0 * qd1 * qd2 + qd2 * qd2), s * qd1 * qd1];
        for (got, want) in [
            (a[(0, 0)], m11),
            (a[(0, 1)], m12),
            (a[(1, 0)], m12),
            (a[(1, 1)], m22),
            (h[0], want_h[0]),
            (h[1], want_h[1]),
        ] {
            assert!(
                (got - want).abs() < 1e-12 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
        let want_t = 0.5 * (m11 * qd1 * qd1 + 2.0 * m12 * qd1 * qd2 + m22 * qd2 * qd2);
        assert!((kinetic - want_t).abs() < 1e-12, "{kinetic} vs {want_t}");
    }
}
