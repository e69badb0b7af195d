//! The test rig's load: a torque on OW₁ opposing its nominal rotation (the sign of ρ cos α),
//! ramped in with the input speed over the ramp time, then constant, like a weight,
//!
//!   T(t) = −T_L sgn(ρ cos α) min(t/t_ramp, 1).
//!
//! Past the friction limit it back-drives the sliding wheel. It stores no energy; its power is
//! T ω_OW₁.

/// The rig's load torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigLoad {
    /// |T_L| [N·m].
    pub torque_n_m: f64,
    /// sgn(ρ cos α): the direction OW₁ turns.
    pub direction: f64,
    /// Ramp time [s] (0: a step).
    pub ramp_s: f64,
}

impl RigLoad {
    /// The load torque about OW₁'s axis at time t [s] [N·m].
    pub fn torque(&self, t: f64) -> f64 {
        let ramp = if self.ramp_s > 0.0 {
            (t / self.ramp_s).min(1.0)
        } else {
            1.0
        };
        -self.torque_n_m * self.direction * ramp
    }

    /// The power's magnitude at OW₁'s rate ω [rad/s], |T_L ω| [W] (the energy guard's bound on
    /// the work the load can do).
    pub fn power_bound(&self, rate: f64) -> f64 {
        (self.torque_n_m * rate).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposes_the_rotation_and_ramps_in() {
        let l = RigLoad {
            torque_n_m: 0.02,
            direction: 1.0,
            ramp_s: 0.1,
        };
        assert_eq!(l.torque(0.0), 0.0);
        assert!((l.torque(0.05) + 0.01).abs() < 1e-15);
        assert_eq!(l.torque(1.0), -0.02);
        let back = RigLoad {
            direction: -1.0,
            ..l
        };
        assert_eq!(back.torque(1.0), 0.02);
    }
}
