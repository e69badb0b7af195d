//! The dynamic plant's integrated state, and nothing else: time, the joint angles and rates,
//! and per gear the free ball, each wheel's spin about its axle with its contact's elastic
//! (bristle) state, and each spring tip's travel; and each contact's brush, when the contacts
//! take Kalker's simplified theory in time. Constants live in the [`super::GearModel`],
//! statistics in the [`super::recorder::Recorder`], scratch in the steppers. A state is `Clone`:
//! taking a step again is restoring a copy.

use nhsim_contact::brush::BrushState;
use nhsim_contact::BristleState;
use rapier3d_f64::math::{Rotation, Vector};

/// The free ball of a gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallState {
    /// Centre [m].
    pub pos: Vector,
    /// Velocity [m/s].
    pub vel: Vector,
    /// Orientation.
    pub rot: Rotation,
    /// Angular velocity [rad/s].
    pub angvel: Vector,
}

/// A wheel's spin relative to its carrier link, and its contact's elastic state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelState {
    /// Spin angle [rad] (its encoder).
    pub angle: f64,
    /// Spin rate [rad/s].
    pub rate: f64,
    /// The contact's pre-sliding state (ball against this wheel).
    pub bristle: BristleState,
}

/// A cantilever spring tip sliding on its guide.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TipState {
    /// Travel toward the ball from where the tip would touch an undeformed centred ball [m].
    pub s: f64,
    /// Travel rate [m/s].
    pub s_dot: f64,
}

/// One gear: the ball, the wheels IW, SW₁, OW₁, OW₂, SW₂ and the tips of SW₁ and SW₂.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearState {
    /// The ball.
    pub ball: BallState,
    /// The five wheels, in [`super::CONTACT_NAMES`] order.
    pub wheels: [WheelState; 5],
    /// The two spring tips (SW₁, SW₂).
    pub tips: [TipState; 2],
}

/// The whole plant's state.
#[derive(Debug, Default, PartialEq)]
pub struct State {
    /// Simulated time [s].
    pub t: f64,
    /// Joint angles θ₁…θ_{n−1} [rad] (the rig: its fixed α).
    pub q: Vec<f64>,
    /// Joint rates [rad/s].
    pub qd: Vec<f64>,
    /// The gears, one per joint.
    pub gears: Vec<GearState>,
    /// Each contact's brush, gear by gear in [`super::CONTACT_NAMES`] order, when the
    /// contacts' traction is Kalker's simplified theory ([`super::TractionModel::Brush`]);
    /// empty otherwise (each wheel's [`WheelState::bristle`] is then the contact's state).
    pub brush: Vec<BrushState>,
}

impl Clone for State {
    fn clone(&self) -> Self {
        Self {
            t: self.t,
            q: self.q.clone(),
            qd: self.qd.clone(),
            gears: self.gears.clone(),
            brush: self.brush.clone(),
        }
    }

    /// Into the vectors `self` already holds: the plant backs its state up every step, and the
    /// derived `clone_from` would allocate four vectors each time.
    fn clone_from(&mut self, source: &Self) {
        self.t = source.t;
        self.q.clone_from(&source.q);
        self.qd.clone_from(&source.qd);
        self.gears.clone_from(&source.gears);
        self.brush.clone_from(&source.brush);
    }
}
