//! The contact model every ball–wheel contact of a gear shares: the Hertz solution of the
//! ball-on-rim geometry, the maximum-shear coefficients, the traction law and the allowable
//! normal force. Built once per plant and by scene validation for the preload check. The shear
//! search (≈ 0.13 s) depends only on the patch's shape, ν and μ, not on the load, so its
//! results are kept for the process: a sweep over preloads searches once.

use super::params::DynamicParams;
use nhsim_contact::{
    allowable_normal_force, spin_coefficient, BallOnWheel, ContactModuli, HertzContact,
    HertzMethod, MaxShear, TractionLaw,
};
use std::sync::{Mutex, OnceLock};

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
        let shear = max_shear(unit.a_y / unit.a_x, moduli.poisson_ratio, p.contact.mu);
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

/// [`MaxShear::search`] for aspect a_y/aₓ, remembered by its exact inputs.
fn max_shear(aspect: f64, nu: f64, mu: f64) -> MaxShear {
    type Cache = Mutex<Vec<([u64; 3], MaxShear)>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let key = [aspect.to_bits(), nu.to_bits(), mu.to_bits()];
    let cache = CACHE.get_or_init(Default::default);
    let found = cache
        .lock()
        .map(|c| c.iter().find(|(k, _)| *k == key).map(|(_, m)| *m))
        .unwrap_or(None);
    if let Some(m) = found {
        return m;
    }
    // Searched outside the lock: parallel sweep cases do not wait for each other.
    let m = MaxShear::search(1.0, aspect, nu, mu);
    if let Ok(mut c) = cache.lock() {
        if c.len() < 256 {
            c.push((key, m));
        }
    }
    m
}
