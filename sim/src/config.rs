//! Configuration ξ = [θ₁, …, θ_{n−1}, φ] of an n-dimensional nonholonomic manipulator and the
//! two inputs u = (u₁, u₂). Fixed capacity, so no step allocates.

/// Fewest joints the model supports (n = 3).
pub const MIN_JOINTS: usize = 2;
/// Most joints the model supports (n = 8).
pub const MAX_JOINTS: usize = 7;
/// Largest dimension n of the kinematic model / chained form.
pub const MAX_DIM: usize = MAX_JOINTS + 1;

/// Joint angles θ₁…θ_{n−1} [rad] and the angle φ of the last gear's output wheel OW₁ [rad]:
/// what the encoders of the manipulator read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Configuration {
    theta: [f64; MAX_JOINTS],
    joints: usize,
    /// Angle φ of OW₁ at joint n−1 [rad] (Section II-C).
    pub phi: f64,
}

impl Configuration {
    /// A configuration from joint angles [rad] and φ [rad].
    ///
    /// (One joint is allowed for the one-gear test rig; the chained form needs
    /// [`MIN_JOINTS`], which [`crate::model::kinematics::GearConstants`] enforces.)
    ///
    /// # Panics
    /// If the number of joints is outside `1..=MAX_JOINTS`; callers validate first.
    pub fn new(theta: &[f64], phi: f64) -> Self {
        assert!(
            (1..=MAX_JOINTS).contains(&theta.len()),
            "joint count {} outside 1..={MAX_JOINTS}",
            theta.len()
        );
        let mut t = [0.0; MAX_JOINTS];
        t[..theta.len()].copy_from_slice(theta);
        Self {
            theta: t,
            joints: theta.len(),
            phi,
        }
    }

    /// Number of joints n − 1.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Dimension n of the kinematic model.
    pub fn dim(&self) -> usize {
        self.joints + 1
    }

    /// Joint angles θ₁…θ_{n−1} [rad].
    pub fn theta(&self) -> &[f64] {
        &self.theta[..self.joints]
    }

    /// Mutable joint angles [rad].
    pub fn theta_mut(&mut self) -> &mut [f64] {
        &mut self.theta[..self.joints]
    }

    /// True when every angle is finite.
    pub fn is_finite(&self) -> bool {
        self.phi.is_finite() && self.theta().iter().all(|t| t.is_finite())
    }
}

/// The manipulator's two inputs (5): u₁ = θ̇₁ [rad/s] (joint-1 motor) and u₂ = ρ₁ [rad/s]
/// (input-wheel motor).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Angular velocity of joint 1 [rad/s].
    pub u1: f64,
    /// Angular velocity ρ₁ of the first input wheel IW₁ [rad/s].
    pub u2: f64,
}
