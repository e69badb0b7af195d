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
//! circle's form still gives 6.8 s², and on a slender patch it falls by a factor of ten as the
//! centre of rotation crosses the patch's edge. There the weights carry the map itself per
//! axis ([`CoulombMap`]), from the patch's quadrature.

use crate::stress::PatchQuadrature;

/// The flow rule's spin weight for one patch shape, as multiples of s² (s the full-slip spin
/// coefficient), against share, the force's part of the budget ((|F|/μN)²/ρ²): on a circle
/// β = s²(e₀ + (e₁ − e₀) share²) between the two ends; on an ellipse Coulomb's exact map along
/// each axis ([`CoulombMap`]), combined over directions in [`FlowWeights::beta`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowWeights {
    /// e₀ = β₀/s² for sliding along x and along y: c⟨x²/r³⟩/s, c⟨y²/r³⟩/s (2 on a circle).
    pub spin_end: [f64; 2],
    /// e₁ = β₁/s² for sliding along x and along y: c²/⟨x²⟩ = 5a_y/aₓ, c²/⟨y²⟩ = 5aₓ/a_y
    /// (5 on a circle).
    pub slip_end: [f64; 2],
    /// Between the ends on an ellipse: Coulomb's full slip, per axis (`None`: the circle's
    /// form between the ends).
    pub map: Option<CoulombMap>,
}

/// The most points a [`CoulombMap`] holds per axis.
pub const MAP_CAPACITY: usize = 96;
const _: () = assert!(CoulombMap::START_POINTS + 2 <= MAP_CAPACITY);

/// Coulomb's rigid-plastic full slip of an elliptical Hertz patch between the two ends of
/// [`FlowWeights`], per axis d = x, y of sliding: at ratios κ = ωc/v of spin to sliding the
/// force along d, f = F/μN, and the moment m = M/M_s (integrated over the patch: each point
/// slips at v d + ω ẑ × r and carries μp against it), the force's part of the budget
/// share = f²/(f² + m²), and the flow weight that puts the law's full slip at that share for
/// that κ, b = β/s² = κ f/(s m) (from ω/v = β m/(s c f)); with the ends (share 0, e₀) and
/// (share 1, e₁), ascending in share, linear between the points.
///
/// The ratios start geometric over [`CoulombMap::KAPPA_RANGE`]; then the interval whose
/// middle (in log κ) the line between its points misses most is halved, until no line misses
/// by more than [`CoulombMap::TOLERANCE`] of the map or the map is full: the map bends
/// sharply where the centre of rotation crosses the patch's edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombMap {
    /// share at each point, ascending, per axis (the first `len` entries).
    pub share: [[f64; MAP_CAPACITY]; 2],
    /// b = β/s² at each point, per axis.
    pub b: [[f64; MAP_CAPACITY]; 2],
    /// The points per axis: at least the two ends, at most [`MAP_CAPACITY`].
    pub len: [usize; 2],
}

impl CoulombMap {
    /// The ratios κ = ωc/v the map starts from: geometric, over which share runs from within
    /// 1e-3 of 1 to within 1e-3 of 0 on patches from a/b = 0.1 to 10 (tested; on a fine
    /// grid, from 1 − 3e-4 to 2e-4).
    pub const KAPPA_RANGE: (f64, f64) = (1e-2, 1e2);
    /// The geometric ratios the map starts from.
    pub const START_POINTS: usize = 25;
    /// The relative miss at an interval's middle under which it is left whole.
    pub const TOLERANCE: f64 = 1e-3;

    /// The map of the Hertz ellipse on `q` (c = √(aₓa_y), s its spin coefficient), with its
    /// ends e₀, e₁ per axis.
    fn new(q: &PatchQuadrature, c: f64, s: f64, e0: [f64; 2], e1: [f64; 2]) -> Self {
        let mut map = Self {
            share: [[0.0; MAP_CAPACITY]; 2],
            b: [[0.0; MAP_CAPACITY]; 2],
            len: [0; 2],
        };
        let (k_lo, k_hi) = Self::KAPPA_RANGE;
        let load = q.integrate(|_, _| 1.0);
        for axis in 0..2 {
            let d = if axis == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
            // (ln κ, share, b).
            let at = |lk: f64| {
                let kappa = lk.exp();
                let (f, m) = full_slip(q, load, c, s, d, kappa);
                (lk, f * f / (f * f + m * m), kappa * f / (m * s))
            };
            // How far the line between two points misses the map at their middle (relative),
            // with the middle itself.
            let miss = |p: (f64, f64, f64), r: (f64, f64, f64)| {
                let mid = at(0.5 * (p.0 + r.0));
                let line = if r.1 != p.1 {
                    p.2 + (r.2 - p.2) * (mid.1 - p.1) / (r.1 - p.1)
                } else {
                    p.2
                };
                // A miss that is not a number (a ratio where the force or the moment
                // underflows) leaves the interval whole: its middle is dropped below.
                let miss = (line - mid.2).abs() / mid.2.abs();
                (if miss.is_finite() { miss } else { 0.0 }, mid)
            };
            let n0 = Self::START_POINTS;
            let (l_lo, l_hi) = (k_lo.ln(), k_hi.ln());
            // Ascending in κ; each interval with its miss and middle.
            let mut pts: Vec<(f64, f64, f64)> = (0..n0)
                .map(|i| at(l_lo + (l_hi - l_lo) * i as f64 / (n0 - 1) as f64))
                .collect();
            let mut gaps: Vec<(f64, (f64, f64, f64))> =
                pts.windows(2).map(|w| miss(w[0], w[1])).collect();
            // Split the interval the line misses most, until none misses by more than the
            // tolerance or the map is full (room kept for the two ends).
            while pts.len() + 2 < MAP_CAPACITY {
                let (i, &(worst, mid)) = gaps
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
                    .expect("intervals");
                if worst <= Self::TOLERANCE {
                    break;
                }
                pts.insert(i + 1, mid);
                let (left, right) = (miss(pts[i], mid), miss(mid, pts[i + 2]));
                gaps.splice(i..=i, [left, right]);
            }
            // Only points strictly between the ends: a patch so slender that the force or the
            // moment underflows at a ratio keeps the others.
            let mut row: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.1 > 0.0 && p.1 < 1.0 && p.2.is_finite() && p.2 > 0.0)
                .map(|p| (p.1, p.2))
                .collect();
            row.push((0.0, e0[axis]));
            row.push((1.0, e1[axis]));
            row.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (i, (sh, b)) in row.iter().enumerate() {
                map.share[axis][i] = *sh;
                map.b[axis][i] = *b;
            }
            map.len[axis] = row.len();
        }
        map
    }

    /// b = β/s² at `share` along `axis` (0: x, 1: y), linear between the points.
    fn at(&self, axis: usize, share: f64) -> f64 {
        let n = self.len[axis];
        let (xs, bs) = (&self.share[axis][..n], &self.b[axis][..n]);
        let sh = share.clamp(0.0, 1.0);
        let i = xs.partition_point(|&x| x < sh).clamp(1, n - 1);
        let (x0, x1) = (xs[i - 1], xs[i]);
        if x1 > x0 {
            bs[i - 1] + (bs[i] - bs[i - 1]) * (sh - x0) / (x1 - x0)
        } else {
            bs[i]
        }
    }
}

/// Coulomb's full slip of the patch `q` (unit friction coefficient; `load` its ∫∫ p/p₀ dA)
/// sliding at unit speed along `d` while spinning at κ/c: the force against the sliding over
/// N, and the moment against the spin over the full-slip spin moment s N c.
fn full_slip(
    q: &PatchQuadrature,
    load: f64,
    c: f64,
    s: f64,
    d: [f64; 2],
    kappa: f64,
) -> (f64, f64) {
    let w = kappa / c;
    let (f, m) = q.integrate_pair(|x, y| {
        // The slip direction; the patch is of order one and κ within the map's range, so the
        // squares neither overflow nor underflow.
        let (sx, sy) = (d[0] - w * y, d[1] + w * x);
        let n = (sx * sx + sy * sy).sqrt();
        if n > 0.0 {
            let (ux, uy) = (sx / n, sy / n);
            (ux * d[0] + uy * d[1], x * uy - y * ux)
        } else {
            (0.0, 0.0)
        }
    });
    (f / load, m / (load * s * c))
}

impl FlowWeights {
    /// The circle's: e₀ = 2, e₁ = 5 in every direction, the form share² between them.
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
    /// e₀ as ⟨(d·r)²/r³⟩, linearly in d²; e₁ as the inverse of the second moment, harmonically.
    /// Between them, on an ellipse, the axes' maps combine harmonically in d², as the sliding
    /// end does, and the spin end's linear mean is restored by a term that fades as
    /// (1 − share)²: b = 1/(Σ dᵢ²/bᵢ(share)) + (e₀(d) − 1/(Σ dᵢ²/e₀ᵢ))(1 − share)². That is
    /// exact along the axes and at both ends in every direction, positive wherever the maps
    /// are (the term is never negative), and a modelling choice in between: the map is
    /// Coulomb's along the axes only.
    #[inline]
    pub fn beta(&self, spin_coeff: f64, share: f64, dir: [f64; 2]) -> f64 {
        let isotropic = self.map.is_none()
            && self.spin_end[0] == self.spin_end[1]
            && self.slip_end[0] == self.slip_end[1];
        if isotropic {
            let (e0, e1) = (self.spin_end[0], self.slip_end[0]);
            return spin_coeff * spin_coeff * (e0 + (e1 - e0) * share * share);
        }
        self.beta_by_direction(spin_coeff, share, dir)
    }

    /// [`Self::beta`] of a patch whose weights depend on the direction of sliding.
    fn beta_by_direction(&self, spin_coeff: f64, share: f64, dir: [f64; 2]) -> f64 {
        let share = share.clamp(0.0, 1.0);
        let (x2, y2) = (dir[0] * dir[0], dir[1] * dir[1]);
        let d2 = if x2 + y2 > 0.0 && (x2 + y2).is_finite() {
            [x2 / (x2 + y2), y2 / (x2 + y2)]
        } else {
            [0.5, 0.5]
        };
        let e0 = self.spin_end[0] * d2[0] + self.spin_end[1] * d2[1];
        let harmonic = |bx: f64, by: f64| 1.0 / (d2[0] / bx + d2[1] / by);
        let b = match &self.map {
            Some(map) => {
                let rest = 1.0 - share;
                harmonic(map.at(0, share), map.at(1, share))
                    + (e0 - harmonic(self.spin_end[0], self.spin_end[1])) * rest * rest
            }
            None => {
                let e1 = harmonic(self.slip_end[0], self.slip_end[1]);
                e0 + (e1 - e0) * share * share
            }
        };
        spin_coeff * spin_coeff * b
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
    /// axes at a/b = 0.1 and 10, ascending, every b finite and positive.
    #[test]
    fn the_map_spans_both_ends_on_slender_patches() {
        for (ax, ay) in [(0.1, 1.0), (1.0, 0.1)] {
            let w = FlowWeights::for_patch(ax, ay);
            let map = w.map.expect("an ellipse has a map");
            for axis in 0..2 {
                let n = map.len[axis];
                let (sh, b) = (&map.share[axis][..n], &map.b[axis][..n]);
                assert!(sh[1] < 1e-3 && sh[n - 2] > 1.0 - 1e-3, "{sh:?}");
                assert!(sh.windows(2).all(|w| w[0] <= w[1]), "{sh:?}");
                assert!(b.iter().all(|x| x.is_finite() && *x > 0.0), "{b:?}");
            }
        }
    }

    /// In every direction of sliding the weight is finite and positive, and meets both ends:
    /// e₀(d) at share 0 and e₁(d) at share 1 (to 1e-12), on patches from a/b = 0.1 to 10 —
    /// among them a/b ≈ 0.40, where the long axis's two ends nearly coincide — and along each
    /// axis it is that axis's map.
    #[test]
    fn in_every_direction_the_weight_is_positive_and_meets_its_ends() {
        for ax in [0.1, 0.37, 0.4, 0.4002, 0.401, 0.4936, 2.5, 10.0] {
            let w = FlowWeights::for_patch(ax, 1.0);
            let map = w.map.expect("an ellipse has a map");
            for k in 0..=8 {
                let t = std::f64::consts::FRAC_PI_2 * k as f64 / 8.0;
                let d = [t.cos(), t.sin()];
                let (x2, y2) = (d[0] * d[0], d[1] * d[1]);
                let e0 = (w.spin_end[0] * x2 + w.spin_end[1] * y2) / (x2 + y2);
                let e1 = (x2 + y2) / (x2 / w.slip_end[0] + y2 / w.slip_end[1]);
                for j in 0..=20 {
                    let share = j as f64 / 20.0;
                    let b = w.beta(1.0, share, d);
                    assert!(b.is_finite() && b > 0.0, "{ax}, {d:?}, {share}: {b}");
                    if k == 0 || k == 8 {
                        let axis = k / 8;
                        let want = map.at(axis, share);
                        assert!(
                            (b / want - 1.0).abs() < 1e-12,
                            "{ax}, axis {axis}: {b} {want}"
                        );
                    }
                }
                assert!(
                    (w.beta(1.0, 0.0, d) / e0 - 1.0).abs() < 1e-12,
                    "{ax}, {d:?}"
                );
                assert!(
                    (w.beta(1.0, 1.0, d) / e1 - 1.0).abs() < 1e-12,
                    "{ax}, {d:?}"
                );
            }
        }
    }

    /// On the circle the law's form β = s²(2 + 3 share²) follows Coulomb's exact map within
    /// 7 % of the weight at every κ = ωc/v from 1e-3 to 1e3 (measured: 6.5 % at κ ≈ 1.26, where
    /// share ≈ 0.70): the circle takes the form.
    #[test]
    fn the_circles_form_follows_coulombs_map() {
        let q = PatchQuadrature::new(1.0, 1.0, 48, 96);
        let load = q.integrate(|_, _| 1.0);
        let s = q.integrate(|x, y| x.hypot(y)) / load;
        let mut worst: f64 = 0.0;
        for i in 0..=60 {
            let kappa = 10f64.powf(-3.0 + 0.1 * i as f64);
            let (f, m) = full_slip(&q, load, 1.0, s, [1.0, 0.0], kappa);
            let share = f * f / (f * f + m * m);
            let exact = kappa * f / (m * s);
            let form = FlowWeights::CIRCLE.beta(1.0, share, [1.0, 0.0]);
            worst = worst.max((form / exact - 1.0).abs());
        }
        assert!(worst < 0.07, "worst {worst}");
        assert!(worst > 0.05, "worst {worst}: the form is not the map");
    }

    /// On the flat rim's ellipse (aₓ/a_y = 0.4936) and a slender one (0.2) the weights' map is
    /// Coulomb's: at 81 ratios κ = 0.05 … 20 (none of them the map's own), β along each axis
    /// from the weights, at the share of an independent 500 × 500 midpoint grid, is within
    /// 0.5 % of that grid's β (measured: 0.27 %, on the slender patch). On the flat rim, along
    /// the short axis β falls from its sliding end far faster than the circle's form: at κ = 1
    /// (share 0.79) the map gives 2.98 s², the form between the same ends 6.82 s², more than
    /// twice; along the long axis the form is within 12 % (11 % low at κ = 1).
    #[test]
    fn on_an_ellipse_the_weights_follow_coulombs_map() {
        let mut worst: f64 = 0.0;
        for ax in [0.4936, 0.2] {
            let ay = 1.0;
            let c = f64::sqrt(ax * ay);
            let w = FlowWeights::for_patch(ax, ay);
            let q = PatchQuadrature::new(ax, ay, 48, 96);
            let s = q.integrate(|x, y| x.hypot(y)) / (q.integrate(|_, _| 1.0) * c);
            for d in [[1.0, 0.0], [0.0, 1.0]] {
                for i in 0..81 {
                    let kappa = 0.05 * 400f64.powf(i as f64 / 80.0);
                    let (f, m) = full_slip_on_a_grid(ax, ay, d, kappa, 500);
                    let share = f * f / (f * f + m * m);
                    let exact = kappa * f / (m * s);
                    let got = w.beta(1.0, share, d);
                    worst = worst.max((got / exact - 1.0).abs());
                }
            }
            if ax == 0.4936 {
                for (axis, d) in [(0, [1.0, 0.0]), (1, [0.0, 1.0])] {
                    let (f, m) = full_slip_on_a_grid(ax, ay, d, 1.0, 500);
                    let share = f * f / (f * f + m * m);
                    let exact = f / (m * s);
                    let (e0, e1) = (w.spin_end[axis], w.slip_end[axis]);
                    let form = e0 + (e1 - e0) * share * share;
                    if axis == 0 {
                        assert!(
                            (exact - 3.0).abs() < 0.1 && form > 2.0 * exact,
                            "{exact} {form}"
                        );
                    } else {
                        assert!((form / exact - 1.0).abs() < 0.12, "{exact} {form}");
                    }
                }
            }
        }
        assert!(worst < 0.005, "worst {worst}");
    }
}
