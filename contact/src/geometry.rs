//! Contact geometry of a ball on a wheel rim: the principal relative curvatures.
//!
//! x is the rolling direction (in the wheel's plane), y the wheel's axial direction. The ball
//! (radius R) has curvature 1/R in both; the wheel rim has 1/r in the rolling plane and 1/ρ
//! (crown radius) across it, or 0 for a flat (cylindrical) rim. The relative curvatures are
//! κₓ = 1/R + 1/r and κᵧ = 1/R + 1/ρ (Johnson 1985, §4.1, with aligned principal axes).

use thiserror::Error;

/// The radii a ball, wheel or crown may have [m]: 1 µm to 10 m (beyond them the Hertz
/// solution's eccentricity leaves what f64 resolves).
pub const RADIUS_RANGE_M: std::ops::RangeInclusive<f64> = 1e-6..=10.0;

/// A geometry that is not physical.
#[derive(Debug, Error, Clone, PartialEq)]
#[error(
    "{field} = {value} m is outside the allowed range {} m",
    crate::text::closed(&RADIUS_RANGE_M)
)]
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

    /// Checks every radius is in [`RADIUS_RANGE_M`].
    pub fn validate(&self) -> Result<(), GeometryError> {
        let chk = |field, value: f64| {
            if value.is_finite() && RADIUS_RANGE_M.contains(&value) {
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

    /// The smallest radius of the pair (ball, wheel, crown; a flat rim has none across) [m]:
    /// what Hertz's small-patch assumption measures the patch against.
    pub fn smallest_radius_m(&self) -> f64 {
        let crown = match self.rim {
            RimProfile::Crowned { crown_radius_m } => crown_radius_m,
            RimProfile::Flat => f64::INFINITY,
        };
        crown.min(self.ball_radius_m).min(self.wheel_radius_m)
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

/// Where and how deep a ball touches a wheel rim, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimContact {
    /// Unit normal from wheel to ball.
    pub normal: [f64; 3],
    /// Approach δ [m] (> 0 in contact).
    pub delta: f64,
    /// The contact point, midway between the two surfaces [m].
    pub point: [f64; 3],
    /// Rolling direction a × n (unit).
    pub t_roll: [f64; 3],
    /// Lateral direction n × t_roll (unit).
    pub t_lat: [f64; 3],
}

/// Contact of a ball (centre `c`, radius `r_ball`) with a wheel (centre `w`, unit axis `a`,
/// radius `r_wheel`, rim `rim`), computed analytically.
///
/// A crowned rim of crown radius ρ is a torus whose tube (radius ρ) follows the circle of
/// radius r − ρ about the axis (ρ = r degenerates to a sphere). The nearest tube-circle point q
/// to the ball centre gives the normal n = (c − q)/|c − q| and the approach δ = R + ρ − |c − q|.
/// A flat rim is a cylinder: n is the radial direction and δ = R + r − (distance of c from the
/// axis).
pub fn ball_on_rim(
    c: [f64; 3],
    r_ball: f64,
    w: [f64; 3],
    a: [f64; 3],
    r_wheel: f64,
    rim: RimProfile,
) -> RimContact {
    use crate::vec3::{add, cross, dot, length, normalize, orthonormal, scale, sub};
    let d = sub(c, w);
    let radial = sub(d, scale(a, dot(d, a)));
    let rl = length(radial);
    let u = if rl > 1e-300 {
        radial.map(|x| x / rl)
    } else {
        orthonormal(a)
    };
    let (normal, delta) = match rim {
        RimProfile::Crowned { crown_radius_m } => {
            let q = add(w, scale(u, (r_wheel - crown_radius_m).max(0.0)));
            let wq = sub(c, q);
            let dist = length(wq);
            (wq.map(|x| x / dist), r_ball + crown_radius_m - dist)
        }
        RimProfile::Flat => (u, r_ball + r_wheel - rl),
    };
    let point = sub(c, scale(normal, r_ball - 0.5 * delta));
    let t_roll = normalize(cross(a, normal));
    RimContact {
        normal,
        delta,
        point,
        t_roll,
        t_lat: cross(normal, t_roll),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowned_and_flat_rims_give_the_same_depth_in_the_wheel_plane() {
        let a = [1.0, 0.0, 0.0];
        let w = [0.0, 0.0, 0.029 - 2e-6];
        for rim in [
            RimProfile::Crowned {
                crown_radius_m: 0.01,
            },
            RimProfile::Flat,
        ] {
            let cp = ball_on_rim([0.0; 3], 0.019, w, a, 0.010, rim);
            assert!((cp.delta - 2e-6).abs() < 1e-15);
            assert!((cp.normal[2] + 1.0).abs() < 1e-12 && cp.normal[0].abs() < 1e-12);
            assert!((cp.point[2] - (0.019 - 1e-6)).abs() < 1e-15);
            // A wheel spinning about +x moves its bottom point along +y: t_roll = a × n.
            assert!((cp.t_roll[1] - 1.0).abs() < 1e-12);
            // t_lat = n × t_roll completes a right-handed frame with the axle.
            assert!((cp.t_lat[0] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn torus_rim_sees_a_ball_off_its_plane() {
        // Crown 5 mm on a 10 mm wheel: tube circle radius 5 mm. A ball displaced along the axis
        // rolls over the crown: the normal tilts toward the axis direction, and the approach
        // falls by the crown's sag.
        let cp = ball_on_rim(
            [0.002, 0.0, 0.0],
            0.019,
            [0.0, 0.0, 0.029],
            [1.0, 0.0, 0.0],
            0.010,
            RimProfile::Crowned {
                crown_radius_m: 0.005,
            },
        );
        assert!(cp.normal[0] > 0.0 && cp.delta < 0.0);
        // |c − q| with q = (0, 0, 0.024): √(0.002² + 0.024²); δ = R + ρ − that.
        let want = 0.019 + 0.005 - (0.002f64.powi(2) + 0.024f64.powi(2)).sqrt();
        assert!((cp.delta - want).abs() < 1e-15, "{} vs {want}", cp.delta);
    }

    #[test]
    fn a_ball_on_the_axle_gets_a_normal_all_the_same() {
        let cp = ball_on_rim(
            [0.0; 3],
            0.019,
            [0.0; 3],
            [0.0, 0.0, 1.0],
            0.010,
            RimProfile::Flat,
        );
        assert!(cp.normal.iter().all(|x| x.is_finite()));
        assert!((crate::vec3::length(cp.normal) - 1.0).abs() < 1e-12);
        assert!(crate::vec3::dot(cp.normal, [0.0, 0.0, 1.0]).abs() < 1e-12);
    }
}
