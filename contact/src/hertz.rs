//! Hertz normal contact of two elastic bodies (Johnson 1985, §3.4 circular, §3.5/§4.2
//! elliptical).
//!
//! With relative curvatures κₓ, κᵧ, let A = min(κ)/2, B = max(κ)/2 (A + B = (κₓ + κᵧ)/2). The
//! exact elliptical solution has semi-axes a ≥ b (a along the direction of curvature A) with
//! eccentricity e² = 1 − (b/a)² solving
//!
//!   B/A = [E(e)/(1 − e²) − K(e)] / [K(e) − E(e)],
//!
//! and then a³ = (3F/(2πE*))·(K − E)/(A e²), b = a√(1 − e²), p₀ = 3F/(2πab),
//! δ = (p₀ b/E*) K(e). For A = B (circular): a = (3FR*/(4E*))^{1/3}, p₀ = 3F/(2πa²),
//! δ = a²/R* = (9F²/(16E*²R*))^{1/3}, F(δ) = (4/3)E*√R* δ^{3/2}, dF/dδ = 2E*a.
//!
//! For a fixed geometry e does not depend on the load, so the solution is a set of power laws:
//! a, b, p₀ ∝ F^{1/3}, δ ∝ F^{2/3}. [`HertzContact`] solves for e once (exactly, or by the
//! Hamrock–Brewe closed forms) and then evaluates any load with two cube roots — this is the
//! fast path the dynamic plant calls every step.

use crate::elliptic::{complete_k_e, k_minus_e_over_m};
use std::f64::consts::PI;

/// How the ellipse is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HertzMethod {
    /// Exact: eccentricity from the complete elliptic integrals (bisection to machine precision).
    Exact,
    /// Hamrock & Brewe (1983) closed forms: k = a/b ≈ 1.0339(B/A)^0.636,
    /// Ē ≈ 1.0003 + 0.5968 A/B, K ≈ 1.5277 + 0.6023 ln(B/A) — no iteration, a few % error.
    HamrockBrewe,
}

/// The contact patch and normal response at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    /// Normal force F [N].
    pub force_n: f64,
    /// Semi-axis in the rolling direction x [m].
    pub a_x: f64,
    /// Semi-axis in the axial direction y [m].
    pub a_y: f64,
    /// Peak pressure p₀ [Pa].
    pub p0: f64,
    /// Approach (mutual compression) δ [m].
    pub delta: f64,
    /// Normal stiffness dF/dδ = 3F/(2δ) [N/m].
    pub stiffness: f64,
}

impl Patch {
    /// Equivalent radius c = √(a_x a_y) [m].
    pub fn c(&self) -> f64 {
        (self.a_x * self.a_y).sqrt()
    }
}

/// A Hertz contact of fixed geometry: the load-independent coefficients of its power laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzContact {
    /// E* [Pa].
    pub e_star: f64,
    /// e² of the ellipse (0 for circular).
    pub eccentricity_sq: f64,
    /// a_x = cx F^{1/3} [m N^-1/3].
    cx: f64,
    /// a_y = cy F^{1/3}.
    cy: f64,
    /// p₀ = cp F^{1/3}.
    cp: f64,
    /// δ = cd F^{2/3}.
    cd: f64,
}

/// e² from B/A ≥ 1 by bisection on b/a ∈ (0, 1].
fn eccentricity_sq(ratio_ba: f64) -> f64 {
    if ratio_ba <= 1.0 + 1e-15 {
        return 0.0;
    }
    let beta = |m: f64| {
        let (k, e) = complete_k_e(m);
        (e / (1.0 - m) - k) / (k - e)
    };
    // β grows monotonically with m; bisect in k' = b/a = √(1 − m).
    // k' ≥ 1e-6 keeps m = 1 − k'² below 1 in f64 (B/A up to ≈ 1e11, far past any rim).
    let (mut lo, mut hi) = (1e-6_f64, 1.0_f64); // k' range
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let m = 1.0 - mid * mid;
        if m <= 0.0 || beta(m) < ratio_ba {
            hi = mid; // need more eccentric: smaller k'
        } else {
            lo = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    let kp = 0.5 * (lo + hi);
    1.0 - kp * kp
}

impl HertzContact {
    /// Solves the contact of relative curvatures (κₓ, κᵧ) [1/m] with effective modulus E* [Pa].
    pub fn new(kappa_x: f64, kappa_y: f64, e_star: f64, method: HertzMethod) -> Self {
        let (a_curv, b_curv) = (0.5 * kappa_x.min(kappa_y), 0.5 * kappa_x.max(kappa_y));
        let ratio = b_curv / a_curv;
        // Coefficients for the major (ca) and minor (cb) semi-axes.
        let (ca, cb, cp, cd, m) = match method {
            HertzMethod::Exact => {
                let m = eccentricity_sq(ratio);
                let (k, _) = complete_k_e(m);
                let ca = (3.0 / (2.0 * PI * e_star) * k_minus_e_over_m(m) / a_curv).cbrt();
                let cb = ca * (1.0 - m).sqrt();
                let cp = 3.0 / (2.0 * PI * ca * cb);
                let cd = cp * cb * k / e_star;
                (ca, cb, cp, cd, m)
            }
            HertzMethod::HamrockBrewe => {
                let kk = 1.0339 * ratio.powf(0.6360);
                let e_bar = 1.0003 + 0.5968 / ratio;
                let f_bar = 1.5277 + 0.6023 * ratio.ln();
                let r_prime = 1.0 / (2.0 * (a_curv + b_curv));
                let e_prime = 2.0 * e_star;
                let ca = (6.0 * kk * kk * e_bar * r_prime / (PI * e_prime)).cbrt();
                let cb = (6.0 * e_bar * r_prime / (PI * kk * e_prime)).cbrt();
                let cp = 3.0 / (2.0 * PI * ca * cb);
                let cd =
                    f_bar * (4.5 / (e_bar * r_prime) * (1.0 / (PI * kk * e_prime)).powi(2)).cbrt();
                (ca, cb, cp, cd, 1.0 - (cb / ca).powi(2))
            }
        };
        // The major axis lies along the direction of smaller curvature.
        let (cx, cy) = if kappa_x <= kappa_y {
            (ca, cb)
        } else {
            (cb, ca)
        };
        Self {
            e_star,
            eccentricity_sq: m,
            cx,
            cy,
            cp,
            cd,
        }
    }

    /// The circular special case: sphere-like contact of effective radius R* [m].
    pub fn circular(r_star: f64, e_star: f64) -> Self {
        let ca = (3.0 * r_star / (4.0 * e_star)).cbrt();
        let cp = 3.0 / (2.0 * PI * ca * ca);
        Self {
            e_star,
            eccentricity_sq: 0.0,
            cx: ca,
            cy: ca,
            cp,
            cd: ca * ca / r_star,
        }
    }

    /// The patch at normal force F ≥ 0 [N] (F = 0 gives a zero patch).
    #[inline]
    pub fn patch(&self, force_n: f64) -> Patch {
        let f = force_n.max(0.0);
        let c1 = f.cbrt();
        let delta = self.cd * c1 * c1;
        Patch {
            force_n: f,
            a_x: self.cx * c1,
            a_y: self.cy * c1,
            p0: self.cp * c1,
            delta,
            stiffness: if f > 0.0 { 1.5 * f / delta } else { 0.0 },
        }
    }

    /// F(δ) = (δ/c_δ)^{3/2} [N], 0 for δ ≤ 0 (no tension).
    #[inline]
    pub fn force(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            0.0
        } else {
            (delta / self.cd).powf(1.5)
        }
    }

    /// dF/dδ at approach δ [N/m].
    #[inline]
    pub fn stiffness(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            0.0
        } else {
            1.5 * delta.sqrt() / self.cd.powf(1.5)
        }
    }

    /// Coefficient K of F = K δ^{3/2} [N/m^1.5] (for Hunt–Crossley damping).
    pub fn k_hertz(&self) -> f64 {
        self.cd.powf(-1.5)
    }

    /// b/a ≤ 1 of the ellipse.
    pub fn aspect(&self) -> f64 {
        self.cx.min(self.cy) / self.cx.max(self.cy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const E_STAR: f64 = 208e9 / (2.0 * 0.91);

    #[test]
    fn circular_contact_matches_the_closed_form_at_the_prototype_load() {
        // Ball 19 mm on crowned wheel 10 mm: R* = 1/(1/0.019 + 1/0.010).
        let r_star = 1.0 / (1.0 / 0.019 + 1.0 / 0.010);
        let f = 120.0;
        let a = (3.0 * f * r_star / (4.0 * E_STAR)).cbrt();
        let p0 = 3.0 * f / (2.0 * PI * a * a);
        let delta = (9.0 * f * f / (16.0 * E_STAR * E_STAR * r_star)).cbrt();
        for c in [
            HertzContact::circular(r_star, E_STAR),
            HertzContact::new(1.0 / r_star, 1.0 / r_star, E_STAR, HertzMethod::Exact),
        ] {
            let p = c.patch(f);
            assert!((p.a_x / a - 1.0).abs() < 1e-12 && (p.a_y / a - 1.0).abs() < 1e-12);
            assert!((p.p0 / p0 - 1.0).abs() < 1e-12);
            assert!((p.delta / delta - 1.0).abs() < 1e-12);
            assert!((p.stiffness / (2.0 * E_STAR * a) - 1.0).abs() < 1e-12);
            assert!((c.force(p.delta) / f - 1.0).abs() < 1e-12);
        }
        // Magnitudes at 120 N: a ≈ 0.17 mm, p₀ ≈ 1.9 GPa.
        let p = HertzContact::circular(r_star, E_STAR).patch(f);
        assert!((0.17e-3..0.18e-3).contains(&p.a_x), "a = {}", p.a_x);
        assert!((1.9e9..1.95e9).contains(&p.p0), "p0 = {}", p.p0);
    }

    #[test]
    fn exact_ellipse_matches_a_textbook_example() {
        // Johnson §4.2 check through the defining relation: for e² found, B/A is reproduced and
        // F = (2/3)π a b p₀ closes the load balance.
        let c = HertzContact::new(
            1.0 / 0.019,
            1.0 / 0.019 + 1.0 / 0.010,
            E_STAR,
            HertzMethod::Exact,
        );
        let p = c.patch(50.0);
        assert!(((2.0 / 3.0) * PI * p.a_x * p.a_y * p.p0 / 50.0 - 1.0).abs() < 1e-12);
        let m = c.eccentricity_sq;
        let (k, e) = complete_k_e(m);
        let ratio = (1.0 / 0.019 + 1.0 / 0.010) / (1.0 / 0.019);
        assert!(((e / (1.0 - m) - k) / (k - e) / ratio - 1.0).abs() < 1e-10);
        // The long axis is across the rim (smaller curvature): a_x > a_y here? κx > κy → a_y long.
        let flat = HertzContact::new(
            1.0 / 0.019 + 1.0 / 0.010,
            1.0 / 0.019,
            E_STAR,
            HertzMethod::Exact,
        );
        let pf = flat.patch(50.0);
        assert!(pf.a_y > pf.a_x);
    }

    #[test]
    fn ellipse_tends_to_the_circle_as_the_curvatures_meet() {
        let k = 150.0;
        let circ = HertzContact::circular(1.0 / k, E_STAR).patch(80.0);
        let near = HertzContact::new(k, k * (1.0 + 1e-9), E_STAR, HertzMethod::Exact).patch(80.0);
        assert!((near.a_x / circ.a_x - 1.0).abs() < 1e-6);
        assert!((near.p0 / circ.p0 - 1.0).abs() < 1e-6);
        assert!((near.delta / circ.delta - 1.0).abs() < 1e-6);
    }

    #[test]
    fn hamrock_brewe_stays_within_its_stated_error_of_the_exact_solution() {
        // Over B/A = 1…100 the closed forms stay within these bounds (measured here: axes 4.2 %,
        // p₀ 2.2 %, δ 5.4 %, worst at the elongated end; Hamrock & Brewe report a few percent).
        let (mut worst_ab, mut worst_p, mut worst_d): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..60 {
            let ratio = 10f64.powf(2.0 * i as f64 / 59.0);
            let ex =
                HertzContact::new(100.0, 100.0 * ratio, E_STAR, HertzMethod::Exact).patch(60.0);
            let hb = HertzContact::new(100.0, 100.0 * ratio, E_STAR, HertzMethod::HamrockBrewe)
                .patch(60.0);
            worst_ab = worst_ab
                .max((hb.a_x / ex.a_x - 1.0).abs())
                .max((hb.a_y / ex.a_y - 1.0).abs());
            worst_p = worst_p.max((hb.p0 / ex.p0 - 1.0).abs());
            worst_d = worst_d.max((hb.delta / ex.delta - 1.0).abs());
        }
        eprintln!(
            "Hamrock–Brewe worst errors: axes {worst_ab:.4}, p0 {worst_p:.4}, δ {worst_d:.4}"
        );
        assert!(worst_ab < 0.045, "axes {worst_ab}");
        assert!(worst_p < 0.025, "p0 {worst_p}");
        assert!(worst_d < 0.06, "δ {worst_d}");
    }

    proptest! {
        #[test]
        fn scaling_laws_hold_for_any_load_and_geometry(f in 0.1f64..1000.0, s in 1.1f64..8.0,
                                                        kx in 50.0f64..500.0, ky in 50.0f64..500.0) {
            let c = HertzContact::new(kx, ky, E_STAR, HertzMethod::Exact);
            let p1 = c.patch(f);
            let p2 = c.patch(f * s);
            prop_assert!((p2.delta / p1.delta - s.powf(2.0 / 3.0)).abs() < 1e-10);
            prop_assert!((p2.p0 / p1.p0 - s.cbrt()).abs() < 1e-10);
            prop_assert!((p2.a_x / p1.a_x - s.cbrt()).abs() < 1e-10);
            // F(δ(F)) = F and dF/dδ = 3F/(2δ)
            prop_assert!((c.force(p1.delta) / f - 1.0).abs() < 1e-10);
            prop_assert!((c.stiffness(p1.delta) / p1.stiffness - 1.0).abs() < 1e-10);
        }

        #[test]
        fn sharper_curvature_raises_pressure_and_approach_and_shrinks_the_patch(f in 1.0f64..500.0,
                                                                   k in 50.0f64..400.0, dk in 1.0f64..200.0) {
            let blunt = HertzContact::new(k, k, E_STAR, HertzMethod::Exact).patch(f);
            let sharp = HertzContact::new(k, k + dk, E_STAR, HertzMethod::Exact).patch(f);
            prop_assert!(sharp.p0 > blunt.p0);
            prop_assert!(sharp.a_x * sharp.a_y < blunt.a_x * blunt.a_y);
            // δ ∝ (F²/R*)^{1/3}: a smaller effective radius sinks in further.
            prop_assert!(sharp.delta > blunt.delta);
        }
    }
}
