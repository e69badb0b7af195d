//! The dynamic plant in reduced coordinates: the same bodies, contacts, springs, shafts and
//! motors as [`super::DynamicPlant`], integrated by [`super::implicit`].
//!
//! Per gear: the ball (free: position, velocity, orientation, angular velocity); each wheel's
//! spin angle and rate about its axle, which is rigid in its link (IW, OW₁, OW₂) or on a spring
//! tip (SW₁, SW₂); each spring tip's travel along its guide. The wheels' masses ride with their
//! links (added to the links' mass properties); the tip and its wheel slide together. The wheel
//! axles are horizontal and the links turn about z, so a wheel's spin and its link's rotation
//! do not couple through inertia. The links are a planar chain
//! ([`super::implicit::PlanarChain`]).

use super::stats::ContactStats;
use super::{axis_local, IW, OW1, OW2, SW2};
use nhsim_contact::BristleState;
use rapier3d_f64::math::{Rotation, Vector};

/// A link's planar frame at one instant: origin and heading about z.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LinkFrame {
    /// Origin (the joint) [m].
    pub o: Vector,
    /// Heading about z [rad].
    pub psi: f64,
}

impl LinkFrame {
    pub fn rot(&self) -> Rotation {
        Rotation::from_rotation_z(self.psi)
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

/// The moving state of one gear (what a step changes), to take back a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GearState {
    ball: (Vector, Vector, Rotation, Vector),
    wheels: [(f64, f64, BristleState); 5],
    springs: [(f64, f64); 2],
}

impl RGear {
    /// The gear's moving state.
    pub fn state(&self) -> GearState {
        let b = &self.ball;
        GearState {
            ball: (b.pos, b.vel, b.rot, b.angvel),
            wheels: self.wheels.each_ref().map(|w| (w.angle, w.rate, w.state)),
            springs: self.springs.each_ref().map(|s| (s.s, s.s_dot)),
        }
    }

    /// Puts the gear back in `st`.
    pub fn restore(&mut self, st: &GearState) {
        let b = &mut self.ball;
        (b.pos, b.vel, b.rot, b.angvel) = st.ball;
        for (w, &(angle, rate, state)) in self.wheels.iter_mut().zip(&st.wheels) {
            (w.angle, w.rate, w.state) = (angle, rate, state);
        }
        for (s, &(x, v)) in self.springs.iter_mut().zip(&st.springs) {
            (s.s, s.s_dot) = (x, v);
        }
    }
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
