//! Complete elliptic integrals of the first and second kind by the arithmetic–geometric mean
//! (Abramowitz & Stegun 17.6), accurate to machine precision. Parameter m = e² ∈ [0, 1).

use std::f64::consts::FRAC_PI_2;

/// (K(m), E(m)): K = π/(2·AGM(1, √(1−m))), E = K·(1 − Σₙ 2ⁿ⁻¹cₙ²), c₀² = m.
pub fn complete_k_e(m: f64) -> (f64, f64) {
    debug_assert!((0.0..1.0).contains(&m));
    let mut a = 1.0_f64;
    let mut g = (1.0 - m).sqrt();
    let mut sum = 0.5 * m;
    let mut pow = 0.5;
    for _ in 0..64 {
        let c = 0.5 * (a - g);
        // Stop at machine precision: once a and g agree to an ulp, c stalls near 1e-16 and
        // further 2ⁿc² terms would only add rounding noise.
        if c.abs() <= 1e-15 * a {
            break;
        }
        let an = 0.5 * (a + g);
        g = (a * g).sqrt();
        a = an;
        pow *= 2.0;
        sum += pow * c * c;
    }
    let k = FRAC_PI_2 / a;
    (k, k * (1.0 - sum))
}

/// (K(m) − E(m))/m, finite as m → 0 (limit π/4).
pub fn k_minus_e_over_m(m: f64) -> f64 {
    if m < 1e-6 {
        // K − E = (π/2)(m/2 + 3m²/16 + 15m³/128 + …)
        return FRAC_PI_2 * (0.5 + 3.0 * m / 16.0 + 15.0 * m * m / 128.0);
    }
    let (k, e) = complete_k_e(m);
    (k - e) / m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agm_matches_tabulated_values() {
        // A&S Table 17.1 at m = 0.5: K = 1.8540746773, E = 1.3506438810.
        let (k, e) = complete_k_e(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-13);
        let (k0, e0) = complete_k_e(0.0);
        assert!((k0 - FRAC_PI_2).abs() < 1e-15 && (e0 - FRAC_PI_2).abs() < 1e-15);
        // Legendre's relation E K' + E' K − K K' = π/2 at m = 0.3 (complement 0.7).
        let (k1, e1) = complete_k_e(0.3);
        let (k2, e2) = complete_k_e(0.7);
        assert!((e1 * k2 + e2 * k1 - k1 * k2 - FRAC_PI_2).abs() < 1e-13);
    }

    #[test]
    fn small_parameter_series_joins_the_agm() {
        let m = 2e-6;
        let (k, e) = complete_k_e(m);
        assert!(((k - e) / m - k_minus_e_over_m(0.9e-6)).abs() < 1e-6);
    }
}
