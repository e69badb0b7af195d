//! The contact model every ball–wheel contact of a gear shares, compiled once per model: the
//! Hertz solution of the ball-on-rim geometry, the maximum-shear coefficients (a 2-D stress
//! search, 10–30 ms, which depends only on the patch's shape, ν and μ), the normal law, the
//! traction law and the allowable normal force; and where a ball touches a wheel.

use super::params::{DynamicParams, TractionModel};
use nhsim_contact::brush::BrushLaw;
use nhsim_contact::{
    allowable_normal_force, ball_on_rim, BallOnWheel, ContactKinematics, ContactModuli,
    CreepCoefficients, HertzContact, HertzMethod, HuntCrossley, MaxShear, Patch, RimProfile,
    Traction, TractionLaw,
};
use rapier3d_f64::math::Vector;

/// Slowest slip that counts as gross slip [m/s]: below it a contact creeps, even when its
/// rolling speed is near zero (start-up, reversal).
pub const GROSS_SLIP_MIN_SPEED_MPS: f64 = 1e-3;

/// The shared contact model of a gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// Hertz solution of ball on rim (exact ellipse).
    pub hertz: HertzContact,
    /// Hunt–Crossley normal force on that Hertz constant.
    pub normal: HuntCrossley,
    /// τ_max/p₀ and its depth, with sliding traction μ.
    pub shear: MaxShear,
    /// The closed-form traction law (its μ and coefficients are the contacts' in any case).
    pub law: TractionLaw,
    /// Kalker's simplified theory in time, when it gives the tangential traction instead of
    /// [`Self::law`].
    pub brush: Option<BrushLaw>,
    /// Normal force at which τ_max = strength / safety factor [N].
    pub allowable_n: f64,
    /// Shear strength of the material [Pa].
    pub strength_pa: f64,
    /// Creepage above which a sliding contact is in gross slip.
    pub gross_slip_creepage: f64,
    /// Ball radius R [m].
    pub ball_radius_m: f64,
    /// Wheel radius r [m].
    pub wheel_radius_m: f64,
    /// The wheels' rim profile.
    pub rim: RimProfile,
}

/// Where a ball touches a wheel, in the plant's vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Unit normal from wheel to ball.
    pub normal: Vector,
    /// Approach δ [m] (> 0 in contact).
    pub delta: f64,
    /// The contact point, midway between the two surfaces [m].
    pub point: Vector,
    /// Rolling direction a × n (unit).
    pub t_roll: Vector,
    /// Lateral direction n × t_roll (unit).
    pub t_lat: Vector,
}

impl ContactModel {
    /// The model for the plant parameters `p` (runs the shear search).
    pub fn compile(p: &DynamicParams) -> Self {
        let mat = &p.contact.material;
        let moduli = ContactModuli::new(mat, mat);
        let (kx, ky) = BallOnWheel {
            ball_radius_m: p.gear.ball_radius_m,
            wheel_radius_m: p.gear.wheel_radius_m,
            rim: p.gear.rim,
        }
        .curvatures();
        let hertz = HertzContact::new(kx, ky, moduli.e_star, HertzMethod::Exact);
        let unit = hertz.patch(1.0);
        let shear = MaxShear::search(1.0, unit.a_y / unit.a_x, moduli.poisson_ratio, p.contact.mu);
        let mut law = TractionLaw::new(p.contact.mu, moduli, 0.0);
        // Kalker's coefficients, the spin coefficient and the flow's weights for this patch's
        // shape (a along the rolling direction) and the material's Poisson ratio; a scene may
        // override the coefficients.
        law.shape_to_patch(unit.a_x, unit.a_y, moduli.poisson_ratio);
        let k = law.creep;
        let [c11, c22, c23, c33] = p.contact.creep_override;
        law.creep = CreepCoefficients {
            c11: c11.unwrap_or(k.c11),
            c22: c22.unwrap_or(k.c22),
            c23: c23.unwrap_or(k.c23),
            c33: c33.unwrap_or(k.c33),
        };
        law.damping_time_s = p.contact.bristle_damping_s;
        let brush = match p.contact.traction {
            TractionModel::ClosedForm => None,
            TractionModel::Brush { strips, elements } => Some((strips, elements)),
        }
        .map(|(strips, elements)| {
            let mut b = BrushLaw::new(law.mu, moduli.g_combined, law.creep.into(), law.spin_coeff);
            (b.strips, b.elements) = (strips, elements);
            b
        });
        let allowable_n =
            allowable_normal_force(&hertz, &shear, mat.shear_strength_pa, p.safety_factor);
        Self {
            hertz,
            normal: HuntCrossley {
                k_hertz: hertz.k_hertz(),
                damping_s_per_m: p.contact.hunt_crossley_s_per_m,
            },
            shear,
            law,
            brush,
            allowable_n,
            strength_pa: mat.shear_strength_pa,
            gross_slip_creepage: p.contact.gross_slip_creepage,
            ball_radius_m: p.gear.ball_radius_m,
            wheel_radius_m: p.gear.wheel_radius_m,
            rim: p.gear.rim,
        }
    }

    /// Where the ball (centre `c`) touches the wheel (centre `w`, unit axle `a`).
    pub fn locate(&self, c: Vector, w: Vector, a: Vector) -> ContactPoint {
        let r = ball_on_rim(
            c.to_array(),
            self.ball_radius_m,
            w.to_array(),
            a.to_array(),
            self.wheel_radius_m,
            self.rim,
        );
        ContactPoint {
            normal: Vector::from_array(r.normal),
            delta: r.delta,
            point: Vector::from_array(r.point),
            t_roll: Vector::from_array(r.t_roll),
            t_lat: Vector::from_array(r.t_lat),
        }
    }

    /// The steady traction under constant kinematics, of the law that gives the contacts'
    /// traction (the brush's when there is one).
    pub fn steady(&self, kin: &ContactKinematics, patch: &Patch) -> Traction {
        match &self.brush {
            Some(b) => b.steady(kin, patch),
            None => self.law.steady(kin, patch),
        }
    }

    /// τ_max at peak pressure p₀ [Pa].
    pub fn tau_max(&self, p0: f64) -> f64 {
        self.shear.tau_over_p0 * p0
    }

    /// Whether a sliding contact's slip is gross: faster than the gross-slip creepage times the
    /// rolling speed, and than [`GROSS_SLIP_MIN_SPEED_MPS`].
    pub fn is_gross(&self, sliding: bool, slip_speed: f64, rolling_speed: f64) -> bool {
        sliding
            && slip_speed > (self.gross_slip_creepage * rolling_speed).max(GROSS_SLIP_MIN_SPEED_MPS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamic::params::RigParams;
    use nhsim_contact::kalker;

    fn rig(rim: RimProfile) -> DynamicParams {
        let mut p = DynamicParams::prototype_rig(
            RigParams {
                alpha_rad: 0.5,
                input_speed_radps: 10.0,
                load_torque_n_m: 0.0,
                ramp_s: 0.0,
            },
            50.0,
        );
        p.gear.rim = rim;
        p
    }

    /// The law takes Kalker's coefficients for the patch the contact has, at SUJ2's ν = 0.3:
    /// the default crowned rim (crown = wheel radius 10 mm, ball 19 mm) has a circular patch
    /// (C₁₁ ≈ 4.30, not the 4.12 of ν = 0.25); a flat rim's patch is long across the rolling
    /// direction (a/b ≈ 0.5) and gets that row of the table.
    #[test]
    fn the_law_uses_kalkers_coefficients_for_its_patch() {
        let crowned = ContactModel::compile(&rig(RimProfile::Crowned {
            crown_radius_m: 0.010,
        }));
        let u = crowned.hertz.patch(1.0);
        assert!((u.a_x / u.a_y - 1.0).abs() < 1e-6);
        assert!(
            (crowned.law.creep.c11 - 4.30).abs() < 0.01,
            "{:?}",
            crowned.law.creep
        );
        let flat = ContactModel::compile(&rig(RimProfile::Flat));
        let u = flat.hertz.patch(1.0);
        let aob = u.a_x / u.a_y;
        assert!(aob < 0.6 && aob > 0.4, "a/b = {aob}");
        let (c11, c22, c23) = kalker::table(aob, 0.3);
        assert_eq!(flat.law.creep.c11, c11);
        assert_eq!(flat.law.creep.c22, c22);
        assert_eq!(flat.law.creep.c23, c23);
        assert!(flat.law.creep.c11 < crowned.law.creep.c11);
    }
}
