//! Coulomb's rigid-plastic full slip of a Hertz patch under combined sliding and spin (the
//! Contensou coupling), at its two ends, as the weights of the traction law's flow rule.
//!
//! Sliding at v along the unit direction d while spinning at ω about the patch's centre, each
//! point r of the patch slips at (v − ωy, ωx) and carries the traction μp against it. To first
//! order at either end (Johnson 1985, ch. 8 on spin; the pressure-weighted means ⟨·⟩ over the
//! Hertz ellipse, ⟨f⟩ = ∫∫ p f dA / N):
//!
//! - **spin saturated, small sliding** (v ≪ ωc): the force against the sliding is
//!   F = μN (v/ω) ⟨(d·r)²/r³⟩ — the points whose spin slip runs across d turn toward it;
//!   3π/(8a) on a circle of radius a;
//! - **sliding, small spin** (ωc ≪ v): the moment against the spin is M = μN (ω/v) ⟨(d·r)²⟩,
//!   the second moment of the pressure along d — spin turns the traction at a point d·r
//!   ahead of the centre by ωd·r/v across the sliding, on that arm; ⟨x²⟩ = aₓ²/5 for
//!   sliding along x.
//!
//! The traction law's flow makes the sliding velocity follow the force in the budget's metric,
//! ω/|v| = β m/(s c |f|) (f = F/μN, m = M/M_s, M_s = sμNc), so that it meets the first end at
//! β₀ = s c ⟨(d·r)²/r³⟩ and the second at β₁ = s² c²/⟨(d·r)²⟩.
//! On a circle these are 2s² and 5s² in every direction; on a flat rim's ellipse (short in
//! the rolling direction, aₓ/a_y ≈ 0.5) sliding along the rolling direction meets about half
//! the circle's moment, and across it about twice.

use crate::stress::PatchQuadrature;

/// The flow rule's spin weight for one patch shape, per sliding direction, as multiples of s²
/// (s the full-slip spin coefficient): β = s²(e₀ + (e₁ − e₀) share²) between the two ends,
/// share the force's part of the budget ((|F|/μN)²/ρ²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowWeights {
    /// e₀ = β₀/s² for sliding along x and along y: c⟨x²/r³⟩/s, c⟨y²/r³⟩/s (2 on a circle).
    pub spin_end: [f64; 2],
    /// e₁ = β₁/s² for sliding along x and along y: c²/⟨x²⟩ = 5a_y/aₓ, c²/⟨y²⟩ = 5aₓ/a_y
    /// (5 on a circle).
    pub slip_end: [f64; 2],
}

impl FlowWeights {
    /// The circle's: e₀ = 2, e₁ = 5 in every direction.
    pub const CIRCLE: Self = Self {
        spin_end: [2.0, 2.0],
        slip_end: [5.0, 5.0],
    };

    /// The weights of the Hertz ellipse with semi-axes aₓ (rolling direction) and a_y [m]: the
    /// circle's when aₓ = a_y, else from the patch's quadrature (48 × 96 points, as the spin
    /// coefficient's; the integrand's 1/r is smooth in its polar coordinates).
    pub fn for_patch(a_x: f64, a_y: f64) -> Self {
        if a_x == a_y {
            return Self::CIRCLE;
        }
        let q = PatchQuadrature::new(a_x, a_y, 48, 96);
        let load = q.integrate(|_, _| 1.0);
        let c = (a_x * a_y).sqrt();
        let s = q.integrate(|x, y| x.hypot(y)) / (load * c);
        let over_r3 = |x: f64, y: f64| 1.0 / (x * x + y * y).powf(1.5);
        let kx = q.integrate(|x, y| x * x * over_r3(x, y)) / load;
        let ky = q.integrate(|x, y| y * y * over_r3(x, y)) / load;
        Self {
            spin_end: [c * kx / s, c * ky / s],
            slip_end: [5.0 * a_y / a_x, 5.0 * a_x / a_y],
        }
    }

    /// β for the spin coefficient s, the force's `share` of the budget and the direction of
    /// sliding `dir` (any length; the circle's weights do not look at it, and a zero direction
    /// takes the mean of x and y). The two ends combine over directions as their physics does:
    /// e₀ as ⟨(d·r)²/r³⟩, linearly in d²; e₁ as the inverse of the second moment, harmonically.
    pub fn beta(&self, spin_coeff: f64, share: f64, dir: [f64; 2]) -> f64 {
        let isotropic =
            self.spin_end[0] == self.spin_end[1] && self.slip_end[0] == self.slip_end[1];
        let (e0, e1) = if isotropic {
            (self.spin_end[0], self.slip_end[0])
        } else {
            let (x2, y2) = (dir[0] * dir[0], dir[1] * dir[1]);
            let d2 = if x2 + y2 > 0.0 && (x2 + y2).is_finite() {
                [x2 / (x2 + y2), y2 / (x2 + y2)]
            } else {
                [0.5, 0.5]
            };
            (
                self.spin_end[0] * d2[0] + self.spin_end[1] * d2[1],
                1.0 / (d2[0] / self.slip_end[0] + d2[1] / self.slip_end[1]),
            )
        };
        spin_coeff * spin_coeff * (e0 + (e1 - e0) * share * share)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Near a circle the quadrature gives the circle's closed forms: ⟨x²/r³⟩ = ⟨1/r⟩/2 =
    /// 3π/(8a), so e₀ = (3π/8)/s = 2 with s = 3π/16, and ⟨x²⟩ = a²/5, so e₁ = 5; on the circle
    /// itself β is the circle's formula to the last bit.
    #[test]
    fn a_nearly_circular_patch_has_the_circles_weights() {
        let w = FlowWeights::for_patch(1.0, 1.0 + 1e-9);
        for i in 0..2 {
            assert!((w.spin_end[i] - 2.0).abs() < 1e-4, "{w:?}");
            assert!((w.slip_end[i] - 5.0).abs() < 1e-6, "{w:?}");
        }
        let s = 3.0 * PI / 16.0;
        assert_eq!(
            FlowWeights::CIRCLE.beta(s, 0.3, [0.2, 0.8]),
            s * s * (2.0 + 3.0 * 0.3 * 0.3)
        );
    }

    /// ⟨x²/r³⟩ against a direct polar integral of the Hertz pressure on an ellipse
    /// (aₓ = 0.5, a_y = 1): the quadrature's value within 1e-4.
    #[test]
    fn the_spin_end_is_the_pressure_weighted_mean_of_x2_over_r3() {
        let (ax, ay) = (0.5, 1.0);
        // ∫∫ p x²/r³ dA in polar (r, θ) about the centre: p ∝ √(1 − r²ρ(θ)²), ρ² = cos²/aₓ² +
        // sin²/a_y²; ∫₀^{1/ρ} √(1 − r²ρ²) dr = π/(4ρ), so ∫ cos²θ π/(4ρ(θ)) dθ.
        let n = 20_000;
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..n {
            let t = 2.0 * PI * (k as f64 + 0.5) / n as f64;
            let rho = ((t.cos() / ax).powi(2) + (t.sin() / ay).powi(2)).sqrt();
            num += t.cos().powi(2) * PI / (4.0 * rho);
            // and ∫₀^{1/ρ} √(1 − r²ρ²) r dr = 1/(3ρ²) for the load.
            den += 1.0 / (3.0 * rho * rho);
        }
        let kx = num / den;
        let w = FlowWeights::for_patch(ax, ay);
        let q = PatchQuadrature::new(ax, ay, 48, 96);
        let c = (ax * ay).sqrt();
        let s = q.integrate(|x, y| x.hypot(y)) / (q.integrate(|_, _| 1.0) * c);
        assert!(
            (w.spin_end[0] * s / c / kx - 1.0).abs() < 1e-4,
            "{} vs {kx}",
            w.spin_end[0] * s / c
        );
        // A patch short along x meets sliding along x with less of the spin's moment.
        assert!(w.slip_end[0] > 5.0 && w.slip_end[1] < 5.0, "{w:?}");
    }
}
