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
//!
//! Between the ends the exact map runs from one to the other as the ratio κ = ωc/v does. On a
//! circle β = s²(2 + 3 share²) follows it within 7 % (share = (|F|/μN)²/ρ², the force's part of
//! the budget). On an ellipse it does not: sliding along the short axis, β falls from its
//! sliding end (10.1 s² on the flat rim's patch) to 3.0 s² by share = 0.79, where the
//! circle's form still gives 6.8 s². There the weights carry the map itself per axis
//! ([`CoulombMap`]), from the patch's quadrature.

use crate::stress::PatchQuadrature;

/// The flow rule's spin weight for one patch shape, per sliding direction, as multiples of s²
/// (s the full-slip spin coefficient): β = s²(e₀ + (e₁ − e₀) h(share)) between the two ends,
/// share the force's part of the budget ((|F|/μN)²/ρ²), h = share² on a circle and Coulomb's
/// exact map on an ellipse ([`CoulombMap`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowWeights {
    /// e₀ = β₀/s² for sliding along x and along y: c⟨x²/r³⟩/s, c⟨y²/r³⟩/s (2 on a circle).
    pub spin_end: [f64; 2],
    /// e₁ = β₁/s² for sliding along x and along y: c²/⟨x²⟩ = 5a_y/aₓ, c²/⟨y²⟩ = 5aₓ/a_y
    /// (5 on a circle).
    pub slip_end: [f64; 2],
    /// Between the ends on an ellipse: Coulomb's full slip, per axis (`None`: h = share²).
    pub map: Option<CoulombMap>,
}

/// The points of a [`CoulombMap`] per axis: the two ends and the ratios κ = ωc/v of
/// [`CoulombMap::KAPPA_RANGE`] between them.
pub const MAP_POINTS: usize = 27;

/// Coulomb's rigid-plastic full slip of an elliptical Hertz patch between the two ends of
/// [`FlowWeights`], per axis d = x, y of sliding: at each ratio κ = ωc/v of spin to sliding the
/// force along d, f = F/μN, and the moment m = M/M_s (integrated over the patch: each point slips
/// at v d + ω ẑ × r and carries μp against it), the force's part of the budget
/// share = f²/(f² + m²) and the flow weight that puts the law's full slip at that share for
/// that κ, β = κ s f/m (from ω/v = β m/(s c f)), stored as the fraction of the way from e₀ to
/// e₁, h = (β/s² − e₀)/(e₁ − e₀), against share (h = 0 at share 0, 1 at share 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombMap {
    /// share at each point, ascending, per axis.
    pub share: [[f64; MAP_POINTS]; 2],
    /// h at each point, per axis.
    pub h: [[f64; MAP_POINTS]; 2],
}

impl CoulombMap {
    /// The ratios κ = ωc/v tabulated between the ends: geometric, over which share runs from
    /// within 1e-3 of 1 to within 1e-3 of 0 on patches from a/b = 0.1 to 10 (tested; on a
    /// fine grid, from 1 − 3e-4 to 2e-4).
    pub const KAPPA_RANGE: (f64, f64) = (1e-2, 1e2);

    /// The map of the Hertz ellipse aₓ, a_y, with its ends e₀, e₁ per axis, on `q`.
    fn new(q: &PatchQuadrature, c: f64, s: f64, e0: [f64; 2], e1: [f64; 2]) -> Self {
        let mut share = [[0.0; MAP_POINTS]; 2];
        let mut h = [[0.0; MAP_POINTS]; 2];
        let (k_lo, k_hi) = Self::KAPPA_RANGE;
        for axis in 0..2 {
            let d = if axis == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
            let mut points = vec![(0.0, 0.0), (1.0, 1.0)];
            for i in 0..MAP_POINTS - 2 {
                let kappa = k_lo * (k_hi / k_lo).powf(i as f64 / (MAP_POINTS - 3) as f64);
                let (f, m) = full_slip(q, c, s, d, kappa);
                let sh = f * f / (f * f + m * m);
                let beta = kappa * f / (m * s);
                let hh = (beta - e0[axis]) / (e1[axis] - e0[axis]);
                // Only points strictly between the ends: a patch so slender that the force or
                // the moment underflows at a ratio, or whose ends coincide, keeps the others
                // (the table is padded with the sliding end).
                if sh > 0.0 && sh < 1.0 && hh.is_finite() {
                    points.push((sh, hh));
                }
            }
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            points.resize(MAP_POINTS, (1.0, 1.0));
            for (i, (sh, hh)) in points.into_iter().enumerate() {
                share[axis][i] = sh;
                h[axis][i] = hh;
            }
        }
        Self { share, h }
    }

    /// h at `share` along `axis` (0: x, 1: y), linear between the points.
    fn at(&self, axis: usize, share: f64) -> f64 {
        let (xs, hs) = (&self.share[axis], &self.h[axis]);
        let sh = share.clamp(0.0, 1.0);
        let i = xs.partition_point(|&x| x < sh).clamp(1, MAP_POINTS - 1);
        let (x0, x1) = (xs[i - 1], xs[i]);
        if x1 > x0 {
            hs[i - 1] + (hs[i] - hs[i - 1]) * (sh - x0) / (x1 - x0)
        } else {
            hs[i]
        }
    }
}

/// Coulomb's full slip of the patch `q` (unit friction coefficient) sliding at unit speed along
/// `d` while spinning at κ/c: the force against the sliding over N, and the moment against the
/// spin over the full-slip spin moment s N c.
fn full_slip(q: &PatchQuadrature, c: f64, s: f64, d: [f64; 2], kappa: f64) -> (f64, f64) {
    let w = kappa / c;
    let slip = |x: f64, y: f64| {
        let (sx, sy) = (d[0] - w * y, d[1] + w * x);
        let n = sx.hypot(sy);
        if n > 0.0 {
            (sx / n, sy / n)
        } else {
            (0.0, 0.0)
        }
    };
    let load = q.integrate(|_, _| 1.0);
    let f = q.integrate(|x, y| {
        let (ux, uy) = slip(x, y);
        ux * d[0] + uy * d[1]
    }) / load;
    let m = q.integrate(|x, y| {
        let (ux, uy) = slip(x, y);
        x * uy - y * ux
    }) / (load * s * c);
    (f, m)
}

impl FlowWeights {
    /// The circle's: e₀ = 2, e₁ = 5 in every direction, h = share².
    pub const CIRCLE: Self = Self {
        spin_end: [2.0, 2.0],
        slip_end: [5.0, 5.0],
        map: None,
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
        let spin_end = [c * kx / s, c * ky / s];
        let slip_end = [5.0 * a_y / a_x, 5.0 * a_x / a_y];
        Self {
            spin_end,
            slip_end,
            map: Some(CoulombMap::new(&q, c, s, spin_end, slip_end)),
        }
    }

    /// β for the spin coefficient s, the force's `share` of the budget and the direction of
    /// sliding `dir` (any length; the circle's weights do not look at it, and a zero direction
    /// takes the mean of x and y). The two ends combine over directions as their physics does:
    /// e₀ as ⟨(d·r)²/r³⟩, linearly in d²; e₁ as the inverse of the second moment, harmonically;
    /// the way between them, h, linearly in d² from the two axes' maps.
    pub fn beta(&self, spin_coeff: f64, share: f64, dir: [f64; 2]) -> f64 {
        let isotropic = self.map.is_none()
            && self.spin_end[0] == self.spin_end[1]
            && self.slip_end[0] == self.slip_end[1];
        if isotropic {
            let (e0, e1) = (self.spin_end[0], self.slip_end[0]);
            return spin_coeff * spin_coeff * (e0 + (e1 - e0) * share * share);
        }
        let (x2, y2) = (dir[0] * dir[0], dir[1] * dir[1]);
        let d2 = if x2 + y2 > 0.0 && (x2 + y2).is_finite() {
            [x2 / (x2 + y2), y2 / (x2 + y2)]
        } else {
            [0.5, 0.5]
        };
        let e0 = self.spin_end[0] * d2[0] + self.spin_end[1] * d2[1];
        let e1 = 1.0 / (d2[0] / self.slip_end[0] + d2[1] / self.slip_end[1]);
        let h = match &self.map {
            Some(map) => map.at(0, share) * d2[0] + map.at(1, share) * d2[1],
            None => share * share,
        };
        spin_coeff * spin_coeff * (e0 + (e1 - e0) * h)
    }
}

#[cfg(test)]
/// Coulomb's full slip of the Hertz ellipse aₓ, a_y sliding at unit speed along `d` while
/// spinning at κ/c, by a midpoint grid of `n` × `n` cells over its bounding box, independent
/// of the patch's polar quadrature (for the tests): (f, m) as [`full_slip`] gives them.
pub(crate) fn full_slip_on_a_grid(
    ax: f64,
    ay: f64,
    d: [f64; 2],
    kappa: f64,
    n: usize,
) -> (f64, f64) {
    let c = (ax * ay).sqrt();
    let w = kappa / c;
    let (mut load, mut f, mut m, mut spin) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let x = ax * (2.0 * (i as f64 + 0.5) / n as f64 - 1.0);
            let y = ay * (2.0 * (j as f64 + 0.5) / n as f64 - 1.0);
            let r2 = (x / ax).powi(2) + (y / ay).powi(2);
            if r2 >= 1.0 {
                continue;
            }
            let p = (1.0 - r2).sqrt();
            let (sx, sy) = (d[0] - w * y, d[1] + w * x);
            let s = sx.hypot(sy);
            load += p;
            spin += p * x.hypot(y);
            if s > 0.0 {
                f += p * (sx * d[0] + sy * d[1]) / s;
                m += p * (x * sy - y * sx) / s;
            }
        }
    }
    (f / load, m / spin)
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

    /// The map's ratios reach from next to the sliding end to next to the spin end, both ways
    /// on slender patches: its interior points span share within 1e-3 of 0 and of 1 along both
    /// axes at a/b = 0.1 and 10, and h is finite and rises from 0 to above 0.9 over them.
    #[test]
    fn the_map_spans_both_ends_on_slender_patches() {
        for (ax, ay) in [(0.1, 1.0), (1.0, 0.1)] {
            let map = FlowWeights::for_patch(ax, ay)
                .map
                .expect("an ellipse has a map");
            for axis in 0..2 {
                let (sh, h) = (&map.share[axis], &map.h[axis]);
                assert!(sh[1] < 1e-3 && sh[MAP_POINTS - 2] > 1.0 - 1e-3, "{sh:?}");
                assert!(sh.windows(2).all(|w| w[0] <= w[1]), "{sh:?}");
                assert!(h.iter().all(|x| x.is_finite()), "{h:?}");
                assert!(h[1] < 0.1 && h[MAP_POINTS - 2] > 0.9, "{h:?}");
            }
        }
    }

    /// On the circle the law's form β = s²(2 + 3 share²) follows Coulomb's exact map within
    /// 7 % of the weight at every κ = ωc/v from 1e-3 to 1e3 (measured: 6.5 % at κ ≈ 1.3, where
    /// share ≈ 0.6), so the circle keeps its form.
    #[test]
    fn the_circles_form_follows_coulombs_map() {
        let q = PatchQuadrature::new(1.0, 1.0, 48, 96);
        let s = q.integrate(|x, y| x.hypot(y)) / q.integrate(|_, _| 1.0);
        let mut worst: f64 = 0.0;
        for i in 0..=60 {
            let kappa = 10f64.powf(-3.0 + 0.1 * i as f64);
            let (f, m) = full_slip(&q, 1.0, s, [1.0, 0.0], kappa);
            let share = f * f / (f * f + m * m);
            let exact = kappa * f / (m * s);
            let form = FlowWeights::CIRCLE.beta(1.0, share, [1.0, 0.0]);
            worst = worst.max((form / exact - 1.0).abs());
        }
        assert!(worst < 0.07, "worst {worst}");
        assert!(worst > 0.05, "worst {worst}: the form is not the map");
    }

    /// On the flat rim's ellipse (aₓ/a_y = 0.4936) the weights' map is Coulomb's: at κ = 0.3,
    /// 1 and 3, β along each axis from the weights, at the share of an independent 600 × 600
    /// midpoint grid, is within 0.5 % of that grid's β (measured: 0.16 %). Along the short
    /// axis β falls from its sliding end far faster than the circle's form: at κ = 1 (share
    /// 0.79) the map gives 2.98 s², the form between the same ends 6.82 s², more than twice;
    /// along the long axis the form is within 12 % (11 % low at κ = 1).
    #[test]
    fn on_an_ellipse_the_weights_follow_coulombs_map() {
        let (ax, ay): (f64, f64) = (0.4936, 1.0);
        let c = (ax * ay).sqrt();
        let w = FlowWeights::for_patch(ax, ay);
        let q = PatchQuadrature::new(ax, ay, 48, 96);
        let s = q.integrate(|x, y| x.hypot(y)) / (q.integrate(|_, _| 1.0) * c);
        for (axis, d) in [(0, [1.0, 0.0]), (1, [0.0, 1.0])] {
            for kappa in [0.3, 1.0, 3.0] {
                let (f, m) = full_slip_on_a_grid(ax, ay, d, kappa, 600);
                let share = f * f / (f * f + m * m);
                let exact = kappa * f / (m * s);
                let got = w.beta(1.0, share, d);
                assert!(
                    (got / exact - 1.0).abs() < 0.005,
                    "axis {axis}, κ {kappa}: share {share}, β {got} against {exact}"
                );
                let (e0, e1) = (w.spin_end[axis], w.slip_end[axis]);
                let form = e0 + (e1 - e0) * share * share;
                if axis == 0 && kappa == 1.0 {
                    assert!(
                        (exact - 3.0).abs() < 0.1 && form > 2.0 * exact,
                        "{exact} {form}"
                    );
                }
                if axis == 1 {
                    assert!((form / exact - 1.0).abs() < 0.12, "{exact} {form}");
                }
            }
        }
    }
}
