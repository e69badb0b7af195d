//! Ball–wheel contact geometry, computed analytically (no colliders: see docs/dynamic-plant.md).
//!
//! A crowned rim of crown radius ρ on a wheel of radius r is a torus whose tube (radius ρ)
//! follows the circle of radius r − ρ about the axis; ρ = r degenerates to a sphere. The
//! nearest tube-circle point q to the ball centre c gives the normal n = (c − q)/|c − q| and
//! the approach δ = R + ρ − |c − q|. A flat rim is a cylinder: n is the radial direction and
//! δ = R + r − (distance of c from the axis).

use nhsim_contact::RimProfile;
use rapier3d_f64::math::Vector as DVec3;

/// Where and how deep a ball touches a wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Unit normal from wheel to ball.
    pub normal: DVec3,
    /// Approach δ [m] (> 0 in contact).
    pub delta: f64,
    /// The contact point, midway between the two surfaces [m].
    pub point: DVec3,
    /// Rolling direction a × n (unit).
    pub t_roll: DVec3,
    /// Lateral direction n × t_roll (unit).
    pub t_lat: DVec3,
}

/// Contact of a ball (centre `c`, radius `r_ball`) with a wheel (centre `w`, unit axis `a`,
/// radius `r_wheel`, rim `rim`).
pub fn ball_on_wheel(
    c: DVec3,
    r_ball: f64,
    w: DVec3,
    a: DVec3,
    r_wheel: f64,
    rim: RimProfile,
) -> ContactPoint {
    let d = c - w;
    let radial = d - a * d.dot(a);
    let rl = radial.length();
    let u = if rl > 1e-300 {
        radial / rl
    } else {
        a.any_orthonormal_vector()
    };
    let (normal, delta) = match rim {
        RimProfile::Crowned { crown_radius_m } => {
            let q = w + u * (r_wheel - crown_radius_m).max(0.0);
            let wq = c - q;
            let dist = wq.length();
            (wq / dist, r_ball + crown_radius_m - dist)
        }
        RimProfile::Flat => (u, r_ball + r_wheel - rl),
    };
    let point = c - normal * (r_ball - 0.5 * delta);
    let t_roll = a.cross(normal).normalize();
    ContactPoint {
        normal,
        delta,
        point,
        t_roll,
        t_lat: normal.cross(t_roll),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowned_and_flat_rims_give_the_same_depth_in_the_wheel_plane() {
        let a = DVec3::X;
        let w = DVec3::new(0.0, 0.0, 0.029 - 2e-6);
        for rim in [
            RimProfile::Crowned {
                crown_radius_m: 0.01,
            },
            RimProfile::Flat,
        ] {
            let cp = ball_on_wheel(DVec3::ZERO, 0.019, w, a, 0.010, rim);
            assert!((cp.delta - 2e-6).abs() < 1e-15);
            assert!((cp.normal - DVec3::NEG_Z).length() < 1e-12);
            assert!((cp.point.z - (0.019 - 1e-6)).abs() < 1e-15);
            // wheel spinning +x moves its bottom point along +y: t_roll = a × n
            assert!((cp.t_roll - DVec3::Y).length() < 1e-12);
        }
    }

    #[test]
    fn torus_rim_sees_a_ball_off_its_plane() {
        // Crown 5 mm on a 10 mm wheel: tube circle radius 5 mm. A ball displaced along the axis
        // rolls over the crown: the normal tilts toward the axis direction.
        let cp = ball_on_wheel(
            DVec3::new(0.002, 0.0, 0.0),
            0.019,
            DVec3::new(0.0, 0.0, 0.029),
            DVec3::X,
            0.010,
            RimProfile::Crowned {
                crown_radius_m: 0.005,
            },
        );
        assert!(cp.normal.x > 0.0 && cp.delta < 0.0);
    }
}
