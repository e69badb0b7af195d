//! Contact geometry of a ball on a wheel rim: the principal relative curvatures.
//!
//! x is the rolling direction (in the wheel's plane), y the wheel's axial direction. The ball
//! (radius R) has curvature 1/R in both; the wheel rim has 1/r in the rolling plane and 1/ρ
//! (crown radius) across it, or 0 for a flat (cylindrical) rim. The relative curvatures are
//! κₓ = 1/R + 1/r and κᵧ = 1/R + 1/ρ (Johnson 1985, §4.1, with aligned principal axes).

use thiserror::Error;

/// A geometry that is not physical.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{field} = {value} m is outside the allowed range [1e-6, 10] m")]
pub struct GeometryError {
    /// The offending argument.
    pub field: &'static str,
    /// Its value [m].
    pub value: f64,
}

/// The wheel's rim profile across its width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RimProfile {
    /// Crowned rim with this crown radius ρ [m] (ρ = r gives a circular contact).
    Crowned {
        /// Crown radius [m].
        crown_radius_m: f64,
    },
    /// Flat (cylindrical) rim: elliptical contact, long axis across the rim.
    Flat,
}

/// Ball on wheel: the two principal relative curvatures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallOnWheel {
    /// Ball radius R [m].
    pub ball_radius_m: f64,
    /// Wheel radius r [m].
    pub wheel_radius_m: f64,
    /// Rim profile.
    pub rim: RimProfile,
}

impl BallOnWheel {
    /// The paper's prototype: ball 19 mm, wheel 10 mm, crowned rim with crown radius = wheel
    /// radius (circular contact; docs/paper-notes.md, note 14).
    pub fn prototype() -> Self {
        Self {
            ball_radius_m: 0.019,
            wheel_radius_m: 0.010,
            rim: RimProfile::Crowned {
                crown_radius_m: 0.010,
            },
        }
    }

    /// Checks every radius is in [1 µm, 10 m] (beyond it the Hertz solution's eccentricity
    /// leaves what f64 resolves).
    pub fn validate(&self) -> Result<(), GeometryError> {
        let chk = |field, value: f64| {
            if value.is_finite() && (1e-6..=10.0).contains(&value) {
                Ok(())
            } else {
                Err(GeometryError { field, value })
            }
        };
        chk("ball_radius_m", self.ball_radius_m)?;
        chk("wheel_radius_m", self.wheel_radius_m)?;
        if let RimProfile::Crowned { crown_radius_m } = self.rim {
            chk("crown_radius_m", crown_radius_m)?;
        }
        Ok(())
    }

    /// (κₓ, κᵧ): relative curvature in the rolling and the axial direction [1/m].
    pub fn curvatures(&self) -> (f64, f64) {
        let kb = 1.0 / self.ball_radius_m;
        let ky = match self.rim {
            RimProfile::Crowned { crown_radius_m } => kb + 1.0 / crown_radius_m,
            RimProfile::Flat => kb,
        };
        (kb + 1.0 / self.wheel_radius_m, ky)
    }
}
