//! What limits a friction drive: the normal force at which the subsurface shear reaches the
//! material's strength, the torque friction can transmit, and the spin (pivoting) torque.

use crate::hertz::{HertzContact, Patch};
use crate::stress::{MaxShear, PatchQuadrature};

/// Allowable normal force [N]: the load at which τ_max = strength / safety_factor.
/// With τ_max = (τ/p₀)·p₀ and p₀ = c_p F^{1/3}: F = (strength / (S·(τ/p₀)·c_p))³.
pub fn allowable_normal_force(
    hertz: &HertzContact,
    shear: &MaxShear,
    strength_pa: f64,
    safety_factor: f64,
) -> f64 {
    let cp = hertz.patch(1.0).p0;
    (strength_pa / (safety_factor * shear.tau_over_p0 * cp)).powi(3)
}

/// How large a patch Hertz's theory describes: a semi-axis up to this fraction of the bodies'
/// smallest radius (Johnson 1985, §4.1: the patch small against the radii).
pub const SMALL_PATCH_FRACTION: f64 = 0.1;

/// The largest normal force whose patch stays within Hertz's small-patch range on bodies whose
/// smallest radius is `r_min` [m]: a ∝ F^{1/3}, so F = (0.1 r_min / a(1 N))³ [N].
pub fn small_patch_force_limit(hertz: &HertzContact, r_min: f64) -> f64 {
    let unit = hertz.patch(1.0);
    (SMALL_PATCH_FRACTION * r_min / unit.a_x.max(unit.a_y)).powi(3)
}

/// Torque friction can transmit through a wheel of radius r: T = μ N r [N·m].
pub fn transmissible_torque(mu: f64, normal_force_n: f64, radius_m: f64) -> f64 {
    mu * normal_force_n * radius_m
}

/// Spin-torque coefficient s with M_spin = s · μ N c at full sliding, c = √(aₓa_y):
/// s = ∫∫ p √(x² + y²) dA / (N c). For a circle s = 3π/16 (Johnson 1985, §5.8).
pub fn spin_coefficient(a_x: f64, a_y: f64) -> f64 {
    let q = PatchQuadrature::new(a_x, a_y, 48, 96);
    let load = q.integrate(|_, _| 1.0);
    q.integrate(|x, y| (x * x + y * y).sqrt()) / (load * (a_x * a_y).sqrt())
}

/// Spin (pivoting) torque of the patch at full sliding: μ ∫∫ p r dA [N·m].
pub fn spin_torque_full_slip(mu: f64, patch: &Patch, spin_coeff: f64) -> f64 {
    spin_coeff * mu * patch.force_n * patch.c()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hertz::HertzMethod;

    #[test]
    fn circular_spin_coefficient_is_three_pi_over_sixteen() {
        assert!((spin_coefficient(1.0, 1.0) - 3.0 * std::f64::consts::PI / 16.0).abs() < 1e-6);
    }

    #[test]
    fn allowable_force_puts_the_shear_exactly_at_the_limit() {
        let e_star = 208e9 / 1.82;
        let h = HertzContact::new(
            1.0 / 0.019 + 100.0,
            1.0 / 0.019 + 100.0,
            e_star,
            HertzMethod::Exact,
        );
        let s = MaxShear::search(1.0, 1.0, 0.3, 0.1);
        let f = allowable_normal_force(&h, &s, 700e6, 1.2);
        let tau = s.tau_over_p0 * h.patch(f).p0;
        assert!((tau * 1.2 / 700e6 - 1.0).abs() < 1e-12);
        // Frictionless, in closed form: p₀ = c_p F^{1/3} with c_p = (6E*²/(π³R*²))^{1/3}
        // (Johnson eq. 4.23) and τ_max/p₀ from the circular axis (eq. 3.45), so
        // F = (strength/((τ/p₀) c_p))³. The searched maximum matches it to 1e-3 in τ, 3e-3 in F.
        let r_star = 1.0 / (1.0 / 0.019 + 100.0);
        let c_p = (6.0 * e_star * e_star / (std::f64::consts::PI.powi(3) * r_star * r_star)).cbrt();
        let (t_dry, _) = crate::stress::circular_axis_max_shear(0.3);
        let closed = (700e6 / (t_dry * c_p)).powi(3);
        let dry = MaxShear::search(1.0, 1.0, 0.3, 0.0);
        let f_dry = allowable_normal_force(&h, &dry, 700e6, 1.0);
        assert!((f_dry / closed - 1.0).abs() < 3e-3, "{f_dry} vs {closed}");
        // Sliding friction μ = 0.1 raises τ_max/p₀ by about 1 % (Hamilton & Goodman), so the
        // allowable force falls by about 3 %: it is (τ_dry/τ_μ)³ of the dry one.
        let f1 = allowable_normal_force(&h, &s, 700e6, 1.0);
        let want = f_dry * (dry.tau_over_p0 / s.tau_over_p0).powi(3);
        assert!(
            (f1 / want - 1.0).abs() < 1e-12 && f1 < 0.985 * f_dry,
            "{f1} vs {f_dry}"
        );
        // The paper's prototype: "conservatively up to 120 N" — a safety factor of about 1.17 on
        // shear at 120 N.
        assert!(f1 > 120.0);
    }
}
