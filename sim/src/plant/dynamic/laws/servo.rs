//! A base motor as a velocity servo (joint 1 for u₁, the first input wheel for u₂): commands
//! are clamped to a speed limit, and the motor's torque follows the speed error within a torque
//! limit,
//!
//!   u′ = clamp(u, ±ω_max),  T(ω) = clamp(g (u′ − ω), ±T_max).
//!
//! The servo stores no energy; the power it delivers is T ω.

/// One velocity servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityServo {
    /// Gain g [N·m·s/rad].
    pub gain_n_m_s_per_rad: f64,
    /// Torque limit T_max [N·m].
    pub torque_limit_n_m: f64,
    /// Speed limit ω_max [rad/s] on its commands.
    pub speed_limit_radps: f64,
}

impl VelocityServo {
    /// The command clamped to the speed limit, and whether it was clamped.
    pub fn command(&self, u: f64) -> (f64, bool) {
        let lim = self.speed_limit_radps;
        (u.clamp(-lim, lim), u.abs() > lim)
    }

    /// The torque the servo asks for before its limit, g (target − ω) [N·m].
    pub fn demand(&self, target: f64, rate: f64) -> f64 {
        self.gain_n_m_s_per_rad * (target - rate)
    }

    /// Torque at speed `rate` [rad/s] toward `target` [rad/s], within the limit [N·m].
    pub fn torque(&self, target: f64, rate: f64) -> f64 {
        let lim = self.torque_limit_n_m;
        self.demand(target, rate).clamp(-lim, lim)
    }

    /// Whether `torque` sits at the limit (within 0.1 %).
    pub fn saturated(&self, torque: f64) -> bool {
        torque.abs() >= 0.999 * self.torque_limit_n_m
    }

    /// −∂T/∂ω [N·m·s/rad]: g below the limit, 0 at it.
    pub fn stiffness(&self, target: f64, rate: f64) -> f64 {
        if self.demand(target, rate).abs() > self.torque_limit_n_m {
            0.0
        } else {
            self.gain_n_m_s_per_rad
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SERVO: VelocityServo = VelocityServo {
        gain_n_m_s_per_rad: 50.0,
        torque_limit_n_m: 2.0,
        speed_limit_radps: 10.0,
    };

    #[test]
    fn torque_follows_the_speed_error_up_to_the_limit() {
        assert!((SERVO.torque(1.0, 0.99) - 0.5).abs() < 1e-12);
        assert_eq!(SERVO.torque(1.0, 0.0), 2.0);
        assert_eq!(SERVO.torque(-1.0, 0.0), -2.0);
        assert!(SERVO.saturated(SERVO.torque(1.0, 0.0)));
        assert!(!SERVO.saturated(SERVO.torque(1.0, 0.99)));
    }

    #[test]
    fn stiffness_matches_a_finite_difference_below_and_at_the_limit() {
        for (target, rate) in [(1.0, 0.995), (1.0, 0.5)] {
            let h = 1e-7;
            let fd = -(SERVO.torque(target, rate + h) - SERVO.torque(target, rate - h)) / (2.0 * h);
            assert!((fd - SERVO.stiffness(target, rate)).abs() < 1e-6, "{fd}");
        }
    }

    #[test]
    fn commands_beyond_the_speed_limit_are_clamped() {
        assert_eq!(SERVO.command(12.0), (10.0, true));
        assert_eq!(SERVO.command(-3.0), (-3.0, false));
    }
}
