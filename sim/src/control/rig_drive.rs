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

/// The rig's drive as a path in time (s = t): α fixed, the input wheel at ρ(t), so its
/// requirements can be planned like an arm's ([`crate::control::path::Path`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigPath {
    /// The drive.
    pub drive: RigDrive,
    /// The rig's α [rad].
    pub alpha_rad: f64,
}

impl crate::control::path::Path for RigPath {
    fn length(&self) -> f64 {
        self.drive.duration_s
    }

    fn point(&self, s: f64) -> crate::control::path::PathPoint {
        let d = &self.drive;
        let (rho, rho_dot) = if d.ramp_s > 0.0 && s < d.ramp_s {
            (
                d.input_speed_radps * s / d.ramp_s,
                d.input_speed_radps / d.ramp_s,
            )
        } else {
            (d.input_speed_radps, 0.0)
        };
        let c = self.alpha_rad.cos();
        crate::control::path::PathPoint::new(
            s,
            &[(self.alpha_rad, 0.0, 0.0)],
            (0.0, rho * c, rho_dot * c),
        )
    }
}
