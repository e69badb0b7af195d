//! The drive of the one-gear test rig: the input wheel follows a constant speed ρ, reached by a
//! linear ramp, and joint 1 does not move. It is an ordinary [`Controller`] (time only), so the
//! rig runs through the same loop as the arm.

use crate::config::{Command, Configuration};
use crate::control::{ControlError, Controller};

/// Constant input-wheel speed after a ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigDrive {
    /// ρ [rad/s] (sign: direction of rotation).
    pub input_speed_radps: f64,
    /// Ramp time [s].
    pub ramp_s: f64,
    /// Run length [s].
    pub duration_s: f64,
}

impl Controller for RigDrive {
    fn name(&self) -> &'static str {
        "rig_drive"
    }

    fn sample(&mut self, _t: f64, _y: &Configuration) -> Result<(), ControlError> {
        Ok(())
    }

    fn command(&self, t: f64, _y: &Configuration) -> Result<Command, ControlError> {
        let ramp = if self.ramp_s > 0.0 {
            (t / self.ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        Ok(Command {
            u1: 0.0,
            u2: self.input_speed_radps * ramp,
        })
    }

    fn horizon(&self) -> Option<f64> {
        Some(self.duration_s)
    }
}
