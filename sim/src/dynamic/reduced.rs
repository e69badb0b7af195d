//! The fast integrator of the dynamic plant: the same bodies, contacts, springs, shafts and
//! motors as [`super::DynamicPlant`], in reduced coordinates and multirate.
//!
//! ## Coordinates
//! Per gear: the ball (free: position, velocity, orientation, angular velocity); each wheel's
//! spin angle and rate about its axle, which is rigid in its link (IW, OW₁, OW₂) or on a spring
//! tip (SW₁, SW₂); each spring tip's travel along its guide. The wheels' masses ride with their
//! links (added to the links' mass properties); the tip and its wheel slide together. Links are
//! rapier bodies on revolute joints, as in the exact plant, stepped every `link_dt_s`; inside
//! a link step their poses advance at constant velocity.
//!
//! ## One step (dt)
//! springs → shafts, loads, motor → for every contact: Hertz normal force, then the bristle
//! traction with the wheel's spin advanced implicitly (below) → ball, tips, wheels advance
//! (symplectic Euler) → reactions accumulate on the links → every `link_dt_s`: the links'
//! rapier step with the mean reactions.
//!
//! ## Why it is faster and still the same physics
//! The explicit limit of the exact plant (≈ 1.5e-5 s) is set by the light wheels (I/r² ≈ 7 g)
//! against the bristle stiffness k_t = 8G*c. Here each wheel's spin is advanced implicitly
//! against its own contact: with the rolling-direction bristle force F = −k (u + (s₀ − g ω′) dt)/D
//! (g = (a × (p − c))·t_roll, D = 1 + V dt/λ, k including the bristle damping), the new spin
//! rate solves I(ω′ − ω) = dt (k g (u + (s₀ − g ω′) dt)/D + τ_other), a scalar equation; the
//! input-wheel motor's velocity servo is folded into it the same way. The traction law is then
//! evaluated at ω′ (so its Coulomb cap and spin budget are untouched). The ball, which is 15×
//! heavier, stays explicit. Contact force laws, geometry, statistics and guards are shared with
//! the exact plant.

use super::geometry::ball_on_wheel;
use super::stats::ContactStats;
use super::{axis_local, ContactShared, IW, OW1, OW2, SW2};
use nhsim_contact::traction::hunt_crossley;
use nhsim_contact::{BristleState, ContactKinematics};
use rapier3d_f64::math::{Rotation, Vector};

/// A link's planar frame at one instant: origin, heading about z and their rates.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LinkFrame {
    /// Origin (the joint) [m].
    pub o: Vector,
    /// Heading about z [rad].
    pub psi: f64,
    /// Velocity of the origin [m/s].
    pub v_o: Vector,
    /// Angular velocity about z [rad/s].
    pub w_z: f64,
}

impl LinkFrame {
    pub fn rot(&self) -> Rotation {
        Rotation::from_rotation_z(self.psi)
    }
    pub fn omega(&self) -> Vector {
        Vector::Z * self.w_z
    }
    pub fn vel_at(&self, x: Vector) -> Vector {
        self.v_o + self.omega().cross(x - self.o)
    }
    /// The frame `tau` seconds later at constant velocity.
    pub fn advanced(&self, tau: f64) -> Self {
        Self {
            o: self.o + self.v_o * tau,
            psi: self.psi + self.w_z * tau,
            ..*self
        }
    }
}

/// A wheel in reduced coordinates.
#[derive(Debug, Clone)]
pub(crate) struct RWheel {
    /// Link carrying the axle (for SWs: the spring's link).
    pub link: usize,
    /// Axle centre in the link frame (for SWs: at zero tip travel).
    pub centre_local: Vector,
    /// Axle direction in the link frame.
    pub axis_local: Vector,
    /// The spring whose tip carries it.
    pub spring: Option<usize>,
    /// Spin angle relative to the link [rad].
    pub angle: f64,
    /// Spin rate relative to the link [rad/s].
    pub rate: f64,
    pub state: BristleState,
}

/// A cantilever spring tip sliding on its guide.
#[derive(Debug, Clone)]
pub(crate) struct RSpring {
    pub link: usize,
    /// Direction toward the ball, in the link frame.
    pub dir_local: Vector,
    /// Tip position touching an undeformed centred ball, in the link frame.
    pub rest_local: Vector,
    /// Travel toward the ball from `rest_local` [m].
    pub s: f64,
    pub s_dot: f64,
}

/// The free ball.
#[derive(Debug, Clone)]
pub(crate) struct RBall {
    pub pos: Vector,
    pub vel: Vector,
    pub rot: Rotation,
    pub angvel: Vector,
}

/// One gear in reduced coordinates.
#[derive(Debug, Clone)]
pub(crate) struct RGear {
    pub ball: RBall,
    /// Gear centre in the frame of link `prev`.
    pub centre_local: Vector,
    pub prev: usize,
    pub wheels: [RWheel; 5],
    pub springs: [RSpring; 2],
    pub stats: [ContactStats; 5],
}

/// Constants of the reduced step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RConst {
    pub r_b: f64,
    pub r_w: f64,
    pub m_ball: f64,
    pub i_ball: f64,
    /// Wheel inertia about its axle.
    pub i_wheel: f64,
    pub m_wheel: f64,
    pub m_tip: f64,
    pub k_spring: f64,
    pub c_spring: f64,
    pub spacer: f64,
    pub gravity: Vector,
}

/// What one contact did in a step, for statistics, traces and viewers.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ContactOut {
    pub active: bool,
    pub normal: f64,
    pub point: Vector,
    pub n: Vector,
    pub tangential: Vector,
    pub slip_speed: f64,
    pub sliding: bool,
    pub gross: bool,
    pub tau: f64,
    /// Rolling-direction traction on the ball [N].
    pub roll_force: f64,
    /// Friction-budget use.
    pub utilisation: f64,
}

/// External spin torques on the wheels of one gear this step (shafts, load) and the motor.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SpinInputs {
    /// Torque about each wheel's axle [N·m].
    pub torque: [f64; 5],
    /// The input-wheel motor on IW: (target rate, gain, torque limit).
    pub motor: Option<(f64, f64, f64)>,
}

/// Reactions of one gear on the links this step (force and torque about the link origin).
pub(crate) type Reactions = Vec<(Vector, Vector)>;

impl RGear {
    /// World centre, axis and centre velocity of wheel `k`, and its carrier link frame.
    fn wheel_frame(&self, k: usize, frames: &[LinkFrame]) -> (Vector, Vector, Vector) {
        let w = &self.wheels[k];
        let f = &frames[w.link];
        let r = f.rot();
        let (c_local, v_rel) = match w.spring {
            Some(si) => {
                let sp = &self.springs[si];
                (
                    w.centre_local + sp.dir_local * sp.s,
                    r * sp.dir_local * sp.s_dot,
                )
            }
            None => (w.centre_local, Vector::ZERO),
        };
        let c = f.o + r * c_local;
        (c, r * w.axis_local, f.vel_at(c) + v_rel)
    }

    /// Advances the gear by `dt` with links at `frames`. Returns the motor torque on IW (if
    /// driven); writes each contact's outcome into `out` and the reactions into `react`.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        frames: &[LinkFrame],
        k: &RConst,
        sh: &ContactShared,
        spin: &SpinInputs,
        out: &mut [ContactOut; 5],
        react: &mut Reactions,
    ) -> f64 {
        let mut f_ball = Vector::ZERO;
        let mut m_ball = Vector::ZERO;
        let mut motor_torque = 0.0;
        // Springs: F = k(δ_spacer − s) − c ṡ toward the ball, on the tip (and its wheel).
        let mut tip_force = [0.0; 2];
        for (si, sp) in self.springs.iter().enumerate() {
            let fs = k.k_spring * (k.spacer - sp.s) - k.c_spring * sp.s_dot;
            tip_force[si] = fs;
            let f = &frames[sp.link];
            let dir = f.rot() * sp.dir_local;
            // The guide's reaction on its link.
            let tip = f.o + f.rot() * (sp.rest_local + sp.dir_local * sp.s);
            react[sp.link].0 -= dir * fs;
            react[sp.link].1 -= (tip - f.o).cross(dir * fs);
            // The wheel on the tip is weighed along the guide (rapier's tips have no gravity,
            // their wheels do).
            tip_force[si] += k.m_wheel * k.gravity.dot(dir);
        }
        let c_b = self.ball.pos;
        let w_b = self.ball.angvel;
        let v_b0 = self.ball.vel;
        #[allow(clippy::needless_range_loop)] // kk indexes wheels, out and the spin inputs alike
        for kk in 0..5 {
            let (c_w, a, v_cw) = self.wheel_frame(kk, frames);
            let link = self.wheels[kk].link;
            let lf = frames[link];
            let cp = ball_on_wheel(c_b, k.r_b, c_w, a, k.r_w, sh.rim);
            let o = &mut out[kk];
            if cp.delta <= 0.0 {
                self.wheels[kk].state = BristleState::default();
                *o = ContactOut::default();
                // Free spin under the external torques only.
                let w = &mut self.wheels[kk];
                w.rate += dt * spin.torque[kk] / k.i_wheel;
                continue;
            }
            let p = cp.point;
            let n = cp.normal;
            let r_pw = p - c_w;
            let v_bp = v_b0 + w_b.cross(p - c_b);
            let w_link = lf.omega();
            // Wheel surface velocity with spin rate ω: v_cw + (Ω_link + ω a) × r_pw.
            let v_w0 = v_cw + w_link.cross(r_pw);
            let g = a.cross(r_pw).dot(cp.t_roll);
            let v_c = lf.vel_at(p);
            // Rolling speed with the current spin (explicit).
            let wheel = &self.wheels[kk];
            let v_w_now = v_w0 + a.cross(r_pw) * wheel.rate;
            let mean = 0.5 * ((v_bp - v_c) + (v_w_now - v_c));
            let rolling = (mean - n * mean.dot(n)).length();
            // Normal force (explicit: the normal direction is carried by the heavy ball and the
            // tips).
            let rate_n = -(v_bp - v_w_now).dot(n);
            let normal = hunt_crossley(sh.k_hertz, cp.delta, rate_n, sh.c_hc);
            let patch = sh.hertz.patch(normal);
            // Implicit spin rate against the rolling-direction bristle (and the motor): the
            // law's force −k_t((1 + β) u′ − β u₀), β = τ_d/dt, with u′ = (u₀ + (s₀ − g ω′) dt)/D.
            let kt = sh.law.tangential_stiffness(&patch);
            let beta = sh.law.damping_time_s / dt;
            let lam = sh.law.relaxation_lengths(&patch)[0];
            let dd = 1.0 + rolling * dt / lam;
            let s0 = (v_bp - v_w0).dot(cp.t_roll);
            let u0 = wheel.state.u[0];
            let mut num = k.i_wheel * wheel.rate
                + dt * spin.torque[kk]
                + dt * kt * g * ((1.0 + beta) * (u0 + s0 * dt) / dd - beta * u0);
            let mut den = k.i_wheel + dt * dt * kt * (1.0 + beta) * g * g / dd;
            let motor = if kk == IW { spin.motor } else { None };
            let mut tau_motor = 0.0;
            if let Some((target, gain, limit)) = motor {
                let tm = gain * (target - (num + dt * gain * target) / (den + dt * gain));
                if tm.abs() > limit {
                    tau_motor = limit * tm.signum();
                } else {
                    num += dt * gain * target;
                    den += dt * gain;
                }
            }
            let mut rate_pred =
                (num + if tm_clamped(tau_motor, motor) {
                    dt * tau_motor
                } else {
                    0.0
                }) / den;
            if let Some((target, gain, limit)) = motor {
                if !tm_clamped(tau_motor, motor) {
                    tau_motor = (gain * (target - rate_pred)).clamp(-limit, limit);
                }
            }
            let saved = wheel.state;
            let eval = |rate: f64, state: &mut BristleState| {
                let w_w = w_link + a * rate;
                let v_wp = v_w0 + a.cross(r_pw) * rate;
                let v_rel = v_bp - v_wp;
                let slip = v_rel - n * v_rel.dot(n);
                let kin = ContactKinematics {
                    slip_velocity: [slip.dot(cp.t_roll), slip.dot(cp.t_lat)],
                    spin_rate: (w_b - w_w).dot(n),
                    rolling_speed: rolling,
                };
                sh.law.step(state, &kin, &patch, dt)
            };
            let wheel = &mut self.wheels[kk];
            let mut tr = eval(rate_pred, &mut wheel.state);
            if tr.sliding {
                // The force is capped: the wheel does not follow the stiff prediction. Take the
                // spin rate the capped force gives, and evaluate again from the saved state.
                let f_try = n * normal + cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1];
                let m_try = n * tr.spin_torque;
                let tau = a.dot(r_pw.cross(-f_try) - m_try);
                rate_pred = wheel.rate + dt * (tau + spin.torque[kk] + tau_motor) / k.i_wheel;
                wheel.state = saved;
                tr = eval(rate_pred, &mut wheel.state);
            }
            if motor.is_some() {
                motor_torque = tau_motor;
            }
            let ft = cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1];
            let f = n * normal + ft;
            let m = n * tr.spin_torque;
            f_ball += f;
            m_ball += (p - c_b).cross(f) + m;
            // The wheel: spin from the axial torque of −f, −m; its own and external torques.
            let tau_axis = a.dot(r_pw.cross(-f) - m);
            wheel.rate += dt * (tau_axis + spin.torque[kk] + tau_motor) / k.i_wheel;
            // What the axle does not take as spin goes to the carrier: for a tip, the guide's
            // direction to the tip, the rest to the link.
            let mut f_link = -f;
            if let Some(si) = wheel.spring {
                let dir = lf.rot() * self.springs[si].dir_local;
                let along = (-f).dot(dir);
                tip_force[si] += along;
                f_link -= dir * along;
            }
            react[link].0 += f_link;
            react[link].1 += (p - lf.o).cross(f_link) - m - a * tau_axis;
            // The motor's and shafts' reactions are on the housing (the link) too.
            react[link].1 -= a * (spin.torque[kk] + tau_motor);
            let tau = sh.tau_over_p0 * patch.p0;
            let gross = tr.sliding
                && tr.slip_speed > (sh.gross * rolling).max(super::GROSS_SLIP_MIN_SPEED_MPS);
            *o = ContactOut {
                active: true,
                normal,
                point: p,
                n,
                tangential: ft,
                slip_speed: tr.slip_speed,
                sliding: tr.sliding,
                gross,
                tau,
                roll_force: tr.force[0],
                utilisation: tr.utilisation,
            };
        }
        // Advance: ball, tips (with their wheels), wheel angles.
        let ball = &mut self.ball;
        ball.vel += dt * (f_ball / k.m_ball + k.gravity);
        ball.pos += dt * ball.vel;
        ball.angvel += dt * m_ball / k.i_ball;
        let w = ball.angvel;
        let wl = w.length();
        if wl > 0.0 {
            ball.rot = (Rotation::from_axis_angle(w / wl, wl * dt) * ball.rot).normalize();
        }
        for (si, sp) in self.springs.iter_mut().enumerate() {
            sp.s_dot += dt * tip_force[si] / (k.m_tip + k.m_wheel);
            sp.s += dt * sp.s_dot;
        }
        for wheel in &mut self.wheels {
            wheel.angle += dt * wheel.rate;
        }
        motor_torque
    }
}

/// Whether the motor torque sits at its limit.
fn tm_clamped(tau: f64, motor: Option<(f64, f64, f64)>) -> bool {
    motor.is_some_and(|(_, _, limit)| tau.abs() >= limit)
}

/// The axles of a gear's wheels in their link frames (see [`axis_local`]).
pub(crate) fn wheel_axes() -> [Vector; 5] {
    [
        axis_local(IW),
        axis_local(1),
        axis_local(OW1),
        axis_local(OW2),
        axis_local(SW2),
    ]
}

/// Statistics of one contact from its step outcome.
pub(crate) fn record(st: &mut ContactStats, o: &ContactOut, dt: f64, strength: f64, r_w: f64) {
    st.time_s += dt;
    if !o.active {
        return;
    }
    st.max_normal_force_n = st.max_normal_force_n.max(o.normal);
    st.max_tau_max_pa = st.max_tau_max_pa.max(o.tau);
    if o.tau > 0.0 {
        st.min_shear_margin = st.min_shear_margin.min(strength / o.tau);
    }
    st.max_slip_speed_mps = st.max_slip_speed_mps.max(o.slip_speed);
    if o.sliding {
        st.slip_time_s += dt;
        if o.gross {
            st.gross_time_s += dt;
        }
    }
    st.max_traction_ratio = st.max_traction_ratio.max(o.utilisation);
    st.max_traction_n = st.max_traction_n.max(o.tangential.length());
    st.max_torque_n_m = st.max_torque_n_m.max(o.roll_force.abs() * r_w);
}
