//! The contact model every ball–wheel contact of a gear shares: the Hertz solution of the
//! ball-on-rim geometry, the maximum-shear coefficients, the traction law and the allowable
//! normal force. Built once per plant (the shear search costs ≈ 10 ms), and by scene validation
//! for the preload check.

use super::params::DynamicParams;
use nhsim_contact::{
    allowable_normal_force, spin_coefficient, BallOnWheel, ContactModuli, HertzContact,
    HertzMethod, MaxShear, TractionLaw,
};

/// The shared contact model of a gear.
#[derive(Debug, Clone, Copy)]
pub struct GearContact {
    /// Hertz solution of ball on rim (exact ellipse).
    pub hertz: HertzContact,
    /// τ_max/p₀ and its depth, with sliding traction μ.
    pub shear: MaxShear,
    /// The traction law.
    pub law: TractionLaw,
    /// Normal force at which τ_max = strength / safety factor [N].
    pub allowable_n: f64,
}

impl GearContact {
    /// The model for the plant parameters `p`.
    pub fn new(p: &DynamicParams) -> Self {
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
        let shear = MaxShear::search(unit.a_x, unit.a_y, moduli.poisson_ratio, p.contact.mu);
        let mut law = TractionLaw::new(p.contact.mu, moduli, spin_coefficient(unit.a_x, unit.a_y));
        law.damping_time_s = p.contact.bristle_damping_s;
        let allowable_n =
            allowable_normal_force(&hertz, &shear, mat.shear_strength_pa, p.safety_factor);
        Self {
            hertz,
            shear,
            law,
            allowable_n,
        }
    }
}
