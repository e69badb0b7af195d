//! Subsurface stress under a Hertz contact and its maximum shear (Tresca) stress.
//!
//! The stress at a point is the superposition of the point-load solutions of [`crate::kernels`]
//! over the Hertz pressure p = p₀√(1 − (x/aₓ)² − (y/a_y)²) and, when sliding with coefficient
//! μ, the traction q = μp in +x (Hamilton & Goodman 1966). The patch is mapped by
//! x = aₓ sin t cos φ, y = a_y sin t sin φ, which turns the square-root edge into a smooth
//! integrand: Gauss–Legendre in t, trapezoid (spectral for periodic functions) in φ.
//!
//! Because the problem is self-similar in the load, τ_max/p₀ and depth/aₓ depend only on the
//! aspect a_y/aₓ, ν and μ: [`MaxShear::search`] finds them once per contact geometry, and a load
//! then costs one multiplication. Frictionless, the maximum lies on the z-axis (1-D search);
//! with friction it moves off-axis toward the surface (2-D search in the plane y = 0: a coarse
//! grid, then Newton's method on a finite-difference stencil, and Brent line searches in z and
//! x in turn, until a round no longer raises τ, where Newton's method cannot finish: at the
//! surface limit, where τ is not concave or not smooth around the grid's best point, or where
//! its step falls).
//! Validated against the closed-form axis stresses of the circular contact
//! (Johnson 1985, eq. 3.45; τ_max ≈ 0.31 p₀ at z ≈ 0.48a for ν = 0.3).
//!
//! The search keeps z ≥ 0.05·min(aₓ, a_y) (deeper on a patch slenderer than about 1 : 6, where
//! the finest quadrature's spacing sets it): for μ ≳ 0.25 the true maximum reaches the surface
//! and [`MaxShear::at_surface_limit`] is set (the value is then a lower bound). The quadrature
//! is refined with the depth it is evaluated at, so that its node spacing stays under the depth
//! (a point load's stress varies over that length).

use crate::kernels::{boussinesq, cerruti, Stress};
use std::f64::consts::PI;

/// Gauss–Legendre nodes and weights on [a, b] (Newton on Pₙ; Numerical Recipes `gauleg`).
pub fn gauss_legendre(n: usize, a: f64, b: f64) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); n];
    let (xm, xl) = (0.5 * (b + a), 0.5 * (b - a));
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut pp = 0.0;
        for _ in 0..100 {
            let (mut p1, mut p2) = (1.0, 0.0);
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = ((2 * j + 1) as f64 * z * p2 - j as f64 * p3) / (j + 1) as f64;
            }
            pp = n as f64 * (z * p1 - p2) / (z * z - 1.0);
            let z1 = z;
            z = z1 - p1 / pp;
            if (z - z1).abs() < 1e-15 {
                break;
            }
        }
        let w = 2.0 * xl / ((1.0 - z * z) * pp * pp);
        out[i] = (xm - xl * z, w);
        out[n - 1 - i] = (xm + xl * z, w);
    }
    out
}

/// Quadrature of the Hertz ellipse of unit peak pressure: points (x, y) and weights w with
/// Σ w f(x, y) ≈ ∫∫ p(x, y)/p₀ f(x, y) dA.
#[derive(Debug, Clone)]
pub struct PatchQuadrature {
    nodes: Vec<(f64, f64, f64)>,
}

impl PatchQuadrature {
    /// Quadrature of the ellipse with semi-axes aₓ, a_y, using `nt` × `nphi` points.
    pub fn new(a_x: f64, a_y: f64, nt: usize, nphi: usize) -> Self {
        Self::on_angles(a_x, a_y, nt, nphi, (0..nphi).map(|j| (j, 1.0)))
    }

    /// The nodes at the angles 2πj/`nphi` of `angles`, each (j, weight factor).
    fn on_angles(
        a_x: f64,
        a_y: f64,
        nt: usize,
        nphi: usize,
        angles: impl Iterator<Item = (usize, f64)>,
    ) -> Self {
        // (weight factor, cos φ, sin φ) of each angle, once for all radii.
        let angles: Vec<(f64, f64, f64)> = angles
            .map(|(j, factor)| {
                let phi = 2.0 * PI * j as f64 / nphi as f64;
                (factor, phi.cos(), phi.sin())
            })
            .collect();
        let mut nodes = Vec::with_capacity(nt * angles.len());
        for (t, wt) in gauss_legendre(nt, 0.0, PI / 2.0) {
            // p/p₀ = cos t, dA = aₓ a_y ρ dρ dφ with ρ = sin t, dρ = cos t dt
            let radial = wt * t.cos() * t.sin() * t.cos() * a_x * a_y;
            let sin_t = t.sin();
            for &(factor, cos_phi, sin_phi) in &angles {
                let w = factor * radial * 2.0 * PI / nphi as f64;
                nodes.push((a_x * sin_t * cos_phi, a_y * sin_t * sin_phi, w));
            }
        }
        Self { nodes }
    }

    /// ∫∫ p/p₀ f dA.
    pub fn integrate(&self, mut f: impl FnMut(f64, f64) -> f64) -> f64 {
        self.nodes.iter().map(|&(x, y, w)| w * f(x, y)).sum()
    }

    /// ∫∫ p/p₀ f dA and ∫∫ p/p₀ g dA of the pair (f, g) in one pass over the nodes.
    pub fn integrate_pair(&self, mut fg: impl FnMut(f64, f64) -> (f64, f64)) -> (f64, f64) {
        self.nodes.iter().fold((0.0, 0.0), |(a, b), &(x, y, w)| {
            let (f, g) = fg(x, y);
            (a + w * f, b + w * g)
        })
    }

    /// Stress at (x, y, z) per unit p₀ under pressure p and traction μp in +x.
    pub fn stress(&self, x: f64, y: f64, z: f64, nu: f64, mu: f64) -> Stress {
        if mu != 0.0 {
            node_sum::<true>(&self.nodes, [x, y, z], nu, mu)
        } else {
            node_sum::<false>(&self.nodes, [x, y, z], nu, mu)
        }
    }
}

/// Nodes whose kernels [`node_sum`] evaluates together.
const BLOCK: usize = 4;

/// The kernels at `p` summed over the quadrature's `nodes` (x, y, weight), with the traction's
/// kernel (times μ) or without, in two sums, of the even and of the odd nodes, so that
/// consecutive nodes do not wait on one accumulator.
///
/// The kernels of [`BLOCK`] nodes are evaluated first, side by side (they are independent and
/// branch-free, so that they share vector lanes), then added to the sums in the nodes' order:
/// the bits are those of node by node. Compiled twice, for x86-64's baseline (two lanes) and
/// for AVX2 (four), and the CPU's best chosen at run time (`multiversion`): the lanes compute
/// each node's kernel with the same operations in the same order, so either gives the same
/// bits. On AVX2 the sum takes about two thirds of the baseline version's time; the circle's
/// search as a whole half of what it took node by node (4.0 → 2.0 ms).
#[multiversion::multiversion(targets("x86_64+avx+avx2"))]
fn node_sum<const TRACTION: bool>(
    nodes: &[(f64, f64, f64)],
    p: [f64; 3],
    nu: f64,
    mu: f64,
) -> Stress {
    let mut s = [Stress::default(); 2];
    let blocks = nodes.chunks_exact(BLOCK);
    let rest = blocks.remainder();
    for block in blocks {
        let mut kb = [Stress::default(); BLOCK];
        let mut kc = [Stress::default(); BLOCK];
        for l in 0..BLOCK {
            let (dx, dy) = (p[0] - block[l].0, p[1] - block[l].1);
            kb[l] = boussinesq(dx, dy, p[2], nu);
            if TRACTION {
                kc[l] = cerruti(dx, dy, p[2], nu);
            }
        }
        for l in 0..BLOCK {
            let acc = &mut s[l % 2];
            acc.add_scaled(&kb[l], block[l].2);
            if TRACTION {
                acc.add_scaled(&kc[l], mu * block[l].2);
            }
        }
    }
    // BLOCK is even: the rest starts on an even node.
    for (i, n) in rest.iter().enumerate() {
        let (dx, dy) = (p[0] - n.0, p[1] - n.1);
        let acc = &mut s[i % 2];
        acc.add_scaled(&boussinesq(dx, dy, p[2], nu), n.2);
        if TRACTION {
            acc.add_scaled(&cerruti(dx, dy, p[2], nu), mu * n.2);
        }
    }
    let [mut a, b] = s;
    a.add_scaled(&b, 1.0);
    a
}

/// [`PatchQuadrature`] folded about y = 0, for field points on that plane (where the shear
/// search looks): a node at y > 0 carries its mirror image's weight too, and the stress
/// components odd in y (τ_xy, τ_yz), which the pair cancels, are zero. Half the nodes, the
/// same stress to rounding.
#[derive(Debug, Clone)]
pub struct FoldedQuadrature(PatchQuadrature);

impl FoldedQuadrature {
    /// The folded quadrature of the ellipse with semi-axes aₓ, a_y on `nt` × `nphi` points
    /// (`nphi` even).
    pub fn new(a_x: f64, a_y: f64, nt: usize, nphi: usize) -> Self {
        assert!(
            nphi.is_multiple_of(2),
            "an even number of angles folds onto itself"
        );
        let half = nphi / 2;
        let angles = (0..=half).map(move |j| (j, if j == 0 || j == half { 1.0 } else { 2.0 }));
        Self(PatchQuadrature::on_angles(a_x, a_y, nt, nphi, angles))
    }

    /// Stress at (x, 0, z) per unit p₀ under pressure p and traction μp in +x.
    pub fn stress(&self, x: f64, z: f64, nu: f64, mu: f64) -> Stress {
        let mut s = self.0.stress(x, 0.0, z, nu, mu);
        s.xy = 0.0;
        s.yz = 0.0;
        s
    }
}

/// Closed-form stresses on the axis of a frictionless circular contact, per p₀, at depth
/// ζ = z/a (Johnson 1985, eq. 3.45): (σ_r, σ_z).
pub fn circular_axis_stress(zeta: f64, nu: f64) -> (f64, f64) {
    let sz = -1.0 / (1.0 + zeta * zeta);
    let sr = -(1.0 + nu) * (1.0 - zeta * (1.0 / zeta).atan()) + 0.5 / (1.0 + zeta * zeta);
    (sr, sz)
}

/// Spacing of [`newton_max`]'s stencil [aₓ]: its central differences are off by about
/// τ‴h²/6 ≈ 1e-9 in the gradient, so the maximum it finds is that close in position and
/// within 1e-17 p₀ in value; rounding (1e-16 p₀ in each sum) adds 1e-12 to the gradient and
/// 1e-8 to the curvatures, which only slows the last step.
const NEWTON_STEP: f64 = 1e-4;
/// The model's rise to its maximum [p₀] under which the maximum is reached: below the
/// rounding of τ's sums (about 1e-16 p₀), and a point about 1e-8 aₓ from the model's maximum.
const NEWTON_REACHED: f64 = 1e-16;
/// Newton iterations at most.
const NEWTON_ITERATIONS: usize = 12;

/// Newton's method for the maximum of τ(x, z) from the point `start` = (x, z, τ): at each
/// iterate a quadratic model from τ at the point, at ±h in x and in z and at (+h, +h) (h =
/// [`NEWTON_STEP`]: central differences for the gradient and the curvatures, a forward one for
/// the mixed term), and a step to the model's maximum, at most `trust` long, kept if τ does
/// not fall there; the maximum is reached when the model rises less than
/// [`NEWTON_REACHED`] to it. Each iteration takes five evaluations and one at the step, against the
/// dozens of a round of line searches, and converges quadratically where the line searches
/// follow a ridge that couples x and z linearly. Returns the best point and whether the
/// maximum was reached: not where the stencil would leave the depth range above `zmin` or
/// straddle a change of the quadrature's level (where τ is not smooth), where the model is not
/// concave, or where a step lowers τ — the line searches then go on from the point returned.
fn newton_max(
    q: &DepthQuadrature,
    tau: &impl Fn(f64, f64) -> f64,
    (mut x, mut z, mut t): (f64, f64, f64),
    zmin: f64,
    trust: f64,
) -> (f64, f64, f64, bool) {
    let h = NEWTON_STEP;
    for _ in 0..NEWTON_ITERATIONS {
        if z - h < zmin || q.level(z - h) != q.level(z + h) {
            break;
        }
        let (xp, xm) = (tau(x + h, z), tau(x - h, z));
        let (zp, zm) = (tau(x, z + h), tau(x, z - h));
        let pp = tau(x + h, z + h);
        let (gx, gz) = ((xp - xm) / (2.0 * h), (zp - zm) / (2.0 * h));
        let hxx = (xp - 2.0 * t + xm) / (h * h);
        let hzz = (zp - 2.0 * t + zm) / (h * h);
        let hxz = (pp - xp - zp + t) / (h * h);
        let det = hxx * hzz - hxz * hxz;
        if !(hxx < 0.0 && det > 0.0) {
            break;
        }
        let (mut sx, mut sz) = (-(hzz * gx - hxz * gz) / det, -(hxx * gz - hxz * gx) / det);
        if 0.5 * (gx * sx + gz * sz) <= NEWTON_REACHED {
            return (x, z, t, true);
        }
        let len = sx.hypot(sz);
        if len > trust {
            (sx, sz) = (sx * trust / len, sz * trust / len);
        }
        let (xn, zn) = (x + sx, (z + sz).max(zmin));
        let tn = tau(xn, zn);
        if tn < t {
            break;
        }
        (x, z, t) = (xn, zn, tn);
    }
    (x, z, t, false)
}

/// Golden-section maximisation of f on [lo, hi].
fn golden_max(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64, iters: usize) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iters {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        }
    }
    if f1 > f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Brent's maximisation on [lo, hi] from a point `x` inside it whose value `fx` is known
/// (Brent 1973, ch. 5; Numerical Recipes' `brent`): parabolic steps through the best three
/// points where they fall well inside the bracket, golden-section steps where not, until the
/// bracket is within `tol`·|x| + 1e-12 of the best point, or after 100 steps. Returns (x, f(x))
/// with f(x) ≥ `fx` (the best point moves only to a point at least as high).
fn brent_max(
    mut lo: f64,
    mut hi: f64,
    (x, fx): (f64, f64),
    f: impl Fn(f64) -> f64,
    tol: f64,
) -> (f64, f64) {
    const C: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    const MAX_ITERS: usize = 100;
    // Minimise g = −f.
    let (mut x, mut w, mut v) = (x, x, x);
    let (mut gx, mut gw, mut gv) = (-fx, -fx, -fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..MAX_ITERS {
        let xm = 0.5 * (lo + hi);
        let tol1 = tol * x.abs() + 1e-12;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (hi - lo) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // A parabola through x, w, v.
            let r = (x - w) * (gx - gv);
            let mut q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (lo - x) && p < q * (hi - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - lo < tol2 || hi - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { lo - x } else { hi - x };
            d = C * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let gu = -f(u);
        if gu <= gx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, gv) = (w, gw);
            (w, gw) = (x, gx);
            (x, gx) = (u, gu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if gu <= gw || w == x {
                (v, gv) = (w, gw);
                (w, gw) = (u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    (x, -gx)
}

/// The maximum Tresca shear stress of the closed-form circular axis: (τ_max/p₀, z/a).
pub fn circular_axis_max_shear(nu: f64) -> (f64, f64) {
    let (z, t) = golden_max(
        0.05,
        2.0,
        |z| {
            let (sr, sz) = circular_axis_stress(z, nu);
            0.5 * (sr - sz).abs()
        },
        80,
    );
    (t, z)
}

/// Relative tolerance of the refinement's line searches: each finds the maximum along its line
/// to about 1e-7 of its position, where τ, flat at its maximum, is within about 1e-14 p₀ of it.
/// (Where a ridge couples x and z, the alternating searches' point approaches the 2-D maximum
/// only linearly, round by round: see [`MAX_ROUNDS`].)
const BRENT_TOL: f64 = 1e-7;

/// Rounds of the refinement at most (each a line search in z, then in x). The shipped patches
/// stop after four to seven; on a slender patch at μ = 0.3 (a_y/aₓ = 10) the sixteenth still
/// raises τ by about 5e-10 p₀, which is how low the result is left there.
const MAX_ROUNDS: usize = 16;

/// Levels of refinement of [`DepthQuadrature`] past its first (each doubles the nodes both
/// ways).
const DEPTH_LEVELS: usize = 3;

/// The shear search's quadrature of an ellipse aₓ = 1, a_y, refined with the depth it is
/// asked at: a point load's stress varies over the depth z below it, so a sum over nodes
/// spaced h apart is only good for z ≳ h. The first level has 48 × 96 nodes; at depths under
/// its widest spacing h (the angular step at the end of the longer axis, or the radial one) a
/// level with 2, 4 or 8 times the nodes each way is built and used, so that the spacing stays
/// under the depth. (On one level alone, a slender patch — a_y/aₓ ≤ 0.5 or ≥ 3 — shows
/// spurious maxima near the surface that exceed the true one by 8 % to a factor 2.)
struct DepthQuadrature {
    ay: f64,
    /// The first level's widest node spacing [aₓ].
    h: f64,
    levels: [std::cell::OnceCell<FoldedQuadrature>; DEPTH_LEVELS + 1],
}

impl DepthQuadrature {
    const NT: usize = 48;
    const NPHI: usize = 96;

    fn new(ay: f64) -> Self {
        let radial = PI / (2.0 * Self::NT as f64);
        let angular = ay.max(1.0) * 2.0 * PI / Self::NPHI as f64;
        Self {
            ay,
            h: radial.max(angular),
            levels: Default::default(),
        }
    }

    /// The shallowest depth the finest level resolves [aₓ].
    fn resolved_depth(&self) -> f64 {
        self.h / (1 << DEPTH_LEVELS) as f64
    }

    /// The coarsest level whose spacing is within `z`.
    fn level(&self, z: f64) -> usize {
        (0..DEPTH_LEVELS)
            .find(|&l| self.h / (1 << l) as f64 <= z)
            .unwrap_or(DEPTH_LEVELS)
    }

    /// The quadrature of [`Self::level`] at depth `z`.
    fn at(&self, z: f64) -> &FoldedQuadrature {
        let level = self.level(z);
        self.levels[level].get_or_init(|| {
            FoldedQuadrature::new(1.0, self.ay, Self::NT << level, Self::NPHI << level)
        })
    }
}

/// Location and value of the maximum shear stress of a Hertz contact, per unit p₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxShear {
    /// τ_max / p₀.
    pub tau_over_p0: f64,
    /// Depth z / aₓ of the maximum.
    pub depth_over_ax: f64,
    /// Position x / aₓ of the maximum along the traction (0 frictionless).
    pub x_over_ax: f64,
    /// The maximum sits at the shallowest depth searched: the true one may be at the surface.
    pub at_surface_limit: bool,
}

impl MaxShear {
    /// Finds τ_max for an ellipse of semi-axes aₓ (traction direction) and a_y, Poisson ratio
    /// ν and sliding traction coefficient μ ≥ 0.
    pub fn search(a_x: f64, a_y: f64, nu: f64, mu: f64) -> Self {
        Self::search_with(a_x, a_y, nu, mu, true).0
    }

    /// [`Self::search`] with or without the Newton refinement, and the number of evaluations
    /// of τ on the refinement's quadrature it took.
    fn search_with(a_x: f64, a_y: f64, nu: f64, mu: f64, newton: bool) -> (Self, usize) {
        // Scale out the size: work with aₓ = 1.
        let ay = a_y / a_x;
        let q = DepthQuadrature::new(ay);
        let zmin = (0.05 * ay.min(1.0)).max(q.resolved_depth());
        let zmax = 2.0 * ay.max(1.0);
        let evaluations = std::cell::Cell::new(0);
        let tau = |x: f64, z: f64| {
            evaluations.set(evaluations.get() + 1);
            q.at(z).stress(x, z, nu, mu).tresca()
        };
        // Coarse scan, deeper than twice the first level's spacing on a quadrature of half its
        // nodes each way, deeper than four times it on one of a quarter (it only picks where
        // the refinement starts; the spacing stays under the depth, as on the levels), nearer
        // the surface on the levels. (The quarter's rows pick the same start: over 780 patches
        // — a_y/aₓ 0.05 to 20, ν 0 to 0.5, μ 0 to 1 — the search's results are the same bits
        // as with half's alone, at four fifths of the cost on a circle.)
        let coarse =
            FoldedQuadrature::new(1.0, ay, DepthQuadrature::NT / 2, DepthQuadrature::NPHI / 2);
        let coarser =
            FoldedQuadrature::new(1.0, ay, DepthQuadrature::NT / 4, DepthQuadrature::NPHI / 4);
        let scan = |x: f64, z: f64| {
            if z >= 4.0 * q.h {
                coarser.stress(x, z, nu, mu).tresca()
            } else if z >= 2.0 * q.h {
                coarse.stress(x, z, nu, mu).tresca()
            } else {
                tau(x, z)
            }
        };
        let (nx, nz) = if mu == 0.0 { (1, 20) } else { (11, 20) };
        let mut best = (0.0, zmin, f64::NEG_INFINITY);
        for i in 0..nx {
            let x = if nx == 1 {
                0.0
            } else {
                -1.0 + 2.0 * i as f64 / (nx - 1) as f64
            };
            for k in 0..nz {
                let z = zmin + (zmax - zmin) * k as f64 / (nz - 1) as f64;
                let t = scan(x, z);
                if t > best.2 {
                    best = (x, z, t);
                }
            }
        }
        let (mut x, mut z, _) = best;
        let mut t = tau(x, z);
        let dz0 = (zmax - zmin) / (nz - 1) as f64;
        let found = |x: f64, z: f64, t: f64| Self {
            tau_over_p0: t,
            depth_over_ax: z,
            x_over_ax: x,
            at_surface_limit: z <= zmin + 1e-3 * dz0,
        };
        // Refine. With friction, first by Newton's method on the stencil's quadratic model
        // (`newton_max`); where that does not reach the maximum (at the surface, where the
        // model is not concave, across a change of quadrature level, where its step falls),
        // and frictionless, by line searches alternating in z and x from the best point so far.
        if mu != 0.0 && newton {
            let (xn, zn, tn, reached) = newton_max(&q, &tau, (x, z, t), zmin, dz0);
            (x, z, t) = (xn, zn, tn);
            if reached {
                return (found(x, z, t), evaluations.get());
            }
        }
        let mut dx = 2.0 / (nx.max(2) - 1) as f64;
        let mut dz = dz0;
        // Brackets halve over the first four rounds; further rounds (at the last size) follow a
        // ridge that couples x and z, until a round no longer raises τ. Each line search ends
        // at least as high as it starts.
        for round in 0..MAX_ROUNDS {
            let t_round = t;
            let (zn, tn) = brent_max(
                (z - dz).max(zmin),
                z + dz,
                (z, t),
                |zz| tau(x, zz),
                BRENT_TOL,
            );
            (z, t) = (zn, tn);
            if mu != 0.0 {
                (x, t) = brent_max(x - dx, x + dx, (x, t), |xx| tau(xx, z), BRENT_TOL);
                if round < 3 {
                    dx *= 0.5;
                }
            }
            if round < 3 {
                dz *= 0.5;
            } else if mu == 0.0 || t <= t_round * (1.0 + 1e-15) {
                break;
            }
        }
        (found(x, z, t), evaluations.get())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked sum, on whichever version the CPU runs (AVX2 on this kind of machine), is the
    /// same bits as the kernels added node by node in the two sums' order, with traction and
    /// without, on quadratures whose node counts leave 0, 1, 2 and 3 nodes past the last block.
    #[test]
    fn the_blocked_sum_is_the_sum_node_by_node() {
        fn by_node(q: &PatchQuadrature, p: [f64; 3], nu: f64, mu: f64) -> Stress {
            let mut s = [Stress::default(); 2];
            for (i, n) in q.nodes.iter().enumerate() {
                let (dx, dy) = (p[0] - n.0, p[1] - n.1);
                s[i % 2].add_scaled(&boussinesq(dx, dy, p[2], nu), n.2);
                if mu != 0.0 {
                    s[i % 2].add_scaled(&cerruti(dx, dy, p[2], nu), mu * n.2);
                }
            }
            let [mut a, b] = s;
            a.add_scaled(&b, 1.0);
            a
        }
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: the baseline version is the one checked");
        }
        for (nt, nphi) in [(12, 8), (7, 7), (5, 6), (3, 5), (48, 96)] {
            let q = PatchQuadrature::new(1.0, 0.7, nt, nphi);
            assert_eq!(q.nodes.len(), nt * nphi);
            for p in [[0.3, -0.2, 0.5], [-1.1, 0.4, 0.05], [0.0, 0.0, 0.48]] {
                for mu in [0.0, 0.3] {
                    let (a, b) = (q.stress(p[0], p[1], p[2], 0.3, mu), by_node(&q, p, 0.3, mu));
                    let bits = |s: &Stress| [s.xx, s.yy, s.zz, s.xy, s.xz, s.yz].map(f64::to_bits);
                    assert_eq!(bits(&a), bits(&b), "{nt}×{nphi} at {p:?}, μ = {mu}");
                }
            }
        }
    }

    /// Slender patches, as small crown radii or flat rims on small wheels give them, at
    /// a_y/aₓ = 1/2, 1/3, 1/5, 1/10 and their inverses: the maximum stays below the surface at
    /// μ = 0.1 with τ_max in [0.31, 0.33) p₀; frictionless it is the same for a_y/aₓ and aₓ/a_y
    /// within 1e-9 and at the same depth over the shorter semi-axis b within 1e-4 (the problem
    /// is symmetric under swapping the axes); and as the patch narrows it deepens and, past
    /// b/a = 0.2, falls toward the line contact's τ_max = 0.300 p₀ at z = 0.786 b (Johnson
    /// 1985, §4.2): at b/a = 0.1, τ in [0.300, 0.316) p₀ (measured 0.314) and z within 2.5 % of
    /// 0.786 b (measured 0.771 b). (On the first level alone, a_y/aₓ = 0.5 put 0.352 p₀ at the
    /// surface, 3 put 0.551 p₀; doubling the first level moves τ by at most 1.3e-6, measured.)
    #[test]
    fn slender_patches_have_their_maximum_below_the_surface() {
        let b = |ay: f64| ay.min(1.0);
        let mut last = (0.0, 0.0);
        let mut tau_at_fifth = 0.0;
        for ay in [0.5, 1.0 / 3.0, 0.2, 0.1] {
            let m = MaxShear::search(1.0, ay, 0.3, 0.1);
            assert!(!m.at_surface_limit, "a_y/aₓ = {ay}: {m:?}");
            assert!((0.31..0.33).contains(&m.tau_over_p0), "{ay}: {m:?}");
            let dry = MaxShear::search(1.0, ay, 0.3, 0.0);
            let swapped = MaxShear::search(1.0, 1.0 / ay, 0.3, 0.0);
            assert!(
                (dry.tau_over_p0 / swapped.tau_over_p0 - 1.0).abs() < 1e-9,
                "{ay}: {dry:?} vs {swapped:?}"
            );
            let depth = dry.depth_over_ax / b(ay);
            let depth_swapped = swapped.depth_over_ax / b(1.0 / ay);
            assert!(
                (depth - depth_swapped).abs() < 1e-4,
                "{depth} vs {depth_swapped}"
            );
            // Narrower: deeper, toward the line contact's 0.786 b.
            assert!(depth > last.1 && depth < 0.786, "{ay}: depth {depth} b");
            if ay == 0.2 {
                tau_at_fifth = dry.tau_over_p0;
            }
            last = (dry.tau_over_p0, depth);
            let flat_long = MaxShear::search(1.0, 1.0 / ay, 0.3, 0.1);
            assert!(
                !flat_long.at_surface_limit,
                "a_y/aₓ = {}: {flat_long:?}",
                1.0 / ay
            );
        }
        let (tau, depth) = last;
        assert!(
            tau < tau_at_fifth,
            "τ {tau} p₀ at b/a = 0.1, {tau_at_fifth} at 0.2"
        );
        assert!((0.300..0.316).contains(&tau), "b/a = 0.1: τ {tau} p₀");
        assert!(
            (depth / 0.786 - 1.0).abs() < 0.025,
            "b/a = 0.1: depth {depth} b"
        );
    }

    /// The search lands on a maximum of the field it searches: no point of a 5 × 5 grid of
    /// spacing 1e-3 aₓ around it is higher (to 1e-13 p₀) — on the crowned rim's circle, the
    /// flat rim's ellipse, a long patch, and a slender one at μ = 0.3 whose maximum sits on a
    /// ridge that couples x and z (four rounds of line searches end 2.2e-4 p₀ below it).
    #[test]
    fn the_search_ends_on_a_maximum_of_the_field() {
        for (ay, mu) in [(1.0, 0.1), (0.49, 0.1), (2.0, 0.3), (10.0, 0.3)] {
            let m = MaxShear::search(1.0, ay, 0.3, mu);
            let q = DepthQuadrature::new(ay);
            let tau = |x: f64, z: f64| q.at(z).stress(x, z, 0.3, mu).tresca();
            let (x, z) = (m.x_over_ax, m.depth_over_ax);
            assert!(
                (tau(x, z) - m.tau_over_p0).abs() < 1e-15,
                "{ay}, {mu}: {m:?}"
            );
            for i in -2..=2 {
                for k in -2..=2 {
                    let (xi, zk) = (x + 1e-3 * i as f64, z + 1e-3 * k as f64);
                    assert!(
                        tau(xi, zk) <= m.tau_over_p0 + 1e-13,
                        "{ay}, {mu}: τ({xi}, {zk}) = {} above {m:?}",
                        tau(xi, zk)
                    );
                }
            }
        }
    }

    /// With friction, Newton's method on the stencil lands where the line searches alone do —
    /// τ within 1e-14 p₀, the point within 1e-6 aₓ — on the crowned rim's circle, the flat rim's
    /// ellipse, a slender and a long patch, at μ = 0.1 to 0.3, in under half the evaluations
    /// of the refinement's quadrature (measured: 35 against 97 on the circle at μ = 0.1). At
    /// the surface limit (μ = 0.4), where the model's maximum lies above the depths searched,
    /// it hands over to the line searches and the result is theirs.
    #[test]
    fn newton_refinement_lands_where_the_line_searches_do() {
        for (ay, mu) in [(1.0, 0.1), (0.49, 0.1), (0.2, 0.2), (3.0, 0.3), (1.0, 0.4)] {
            let (n, n_evals) = MaxShear::search_with(1.0, ay, 0.3, mu, true);
            let (l, l_evals) = MaxShear::search_with(1.0, ay, 0.3, mu, false);
            assert!(
                (n.tau_over_p0 - l.tau_over_p0).abs() < 1e-14,
                "{ay}, {mu}: {n:?} vs {l:?}"
            );
            assert!(
                (n.x_over_ax - l.x_over_ax).abs() < 1e-6
                    && (n.depth_over_ax - l.depth_over_ax).abs() < 1e-6,
                "{ay}, {mu}: {n:?} vs {l:?}"
            );
            assert_eq!(n.at_surface_limit, l.at_surface_limit, "{ay}, {mu}");
            if n.at_surface_limit {
                assert_eq!(n, l, "{ay}, {mu}: at the surface the line searches decide");
            } else {
                assert!(
                    2 * n_evals < l_evals,
                    "{ay}, {mu}: {n_evals} evaluations against {l_evals}"
                );
            }
        }
    }

    #[test]
    fn quadrature_integrates_the_hertz_load() {
        // ∫∫ p dA = (2/3)π a b p₀
        let q = PatchQuadrature::new(1.3, 0.6, 24, 48);
        let f = q.integrate(|_, _| 1.0);
        assert!((f / (2.0 / 3.0 * PI * 1.3 * 0.6) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn closed_form_axis_maximum_is_the_textbook_value() {
        // Johnson: τ₁ ≈ 0.31 p₀ at z ≈ 0.48 a for ν = 0.3.
        let (t, z) = circular_axis_max_shear(0.3);
        assert!((t - 0.31).abs() < 0.005, "τ/p0 = {t}");
        assert!((z - 0.48).abs() < 0.01, "z/a = {z}");
    }

    #[test]
    fn integrated_kernels_reproduce_the_circular_axis_stresses() {
        let q = PatchQuadrature::new(1.0, 1.0, 48, 96);
        for zeta in [0.2, 0.48, 0.8, 1.5] {
            let s = q.stress(0.0, 0.0, zeta, 0.3, 0.0);
            let (sr, sz) = circular_axis_stress(zeta, 0.3);
            assert!((s.zz - sz).abs() < 2e-4, "σz at {zeta}: {} vs {sz}", s.zz);
            assert!((s.xx - sr).abs() < 2e-4, "σr at {zeta}: {} vs {sr}", s.xx);
            assert!((s.yy - sr).abs() < 2e-4);
        }
    }

    /// On the plane y = 0 the folded quadrature gives the full one's stress to rounding, with
    /// and without traction, on a circle and on the flat rim's ellipse.
    #[test]
    fn folded_quadrature_is_the_full_one_on_its_plane() {
        for (ay, mu) in [(1.0, 0.0), (0.49, 0.1), (2.0, 0.3)] {
            let full = PatchQuadrature::new(1.0, ay, 48, 96);
            let folded = FoldedQuadrature::new(1.0, ay, 48, 96);
            for (x, z) in [(0.0, 0.48), (-0.6, 0.05), (0.9, 1.3)] {
                let (a, b) = (
                    full.stress(x, 0.0, z, 0.3, mu),
                    folded.stress(x, z, 0.3, mu),
                );
                for (p, q) in [(a.xx, b.xx), (a.yy, b.yy), (a.zz, b.zz), (a.xz, b.xz)] {
                    assert!((p - q).abs() < 1e-12, "{ay} {mu} ({x}, {z}): {p} vs {q}");
                }
                assert!(a.xy.abs() < 1e-12 && a.yz.abs() < 1e-12, "{a:?}");
                // τ_xy and τ_yz are zero to rounding: on the plane, the same Tresca stress.
                let plane = Stress {
                    xy: 0.0,
                    yz: 0.0,
                    ..a
                };
                assert!((plane.tresca() - b.tresca()).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn frictionless_circular_search_finds_the_closed_form_maximum() {
        let (t, z) = circular_axis_max_shear(0.3);
        let m = MaxShear::search(1.0, 1.0, 0.3, 0.0);
        assert!((m.tau_over_p0 / t - 1.0).abs() < 1e-3, "{m:?} vs {t}");
        assert!((m.depth_over_ax - z).abs() < 5e-3, "{m:?} vs {z}");
        assert!(!m.at_surface_limit);
    }

    #[test]
    fn ellipse_raises_the_coefficient_slightly() {
        // a/b ≈ 2: ≈ 0.32 p₀ (Johnson 1985, §4.2), above the circular 0.31.
        let circ = MaxShear::search(1.0, 1.0, 0.3, 0.0).tau_over_p0;
        let ell = MaxShear::search(2.0, 1.0, 0.3, 0.0).tau_over_p0;
        assert!(ell > circ && ell < 0.33, "ellipse {ell}, circle {circ}");
    }

    #[test]
    fn sliding_friction_raises_the_maximum_and_moves_it_up_and_off_axis() {
        let dry = MaxShear::search(1.0, 1.0, 0.3, 0.0);
        let slid = MaxShear::search(1.0, 1.0, 0.3, 0.1);
        // Hamilton & Goodman: ≈ +1 % at μ = 0.1, still below the surface.
        let rise = slid.tau_over_p0 / dry.tau_over_p0 - 1.0;
        assert!(rise > 0.0 && rise < 0.05, "rise {rise}");
        assert!(slid.depth_over_ax < dry.depth_over_ax);
        assert!(slid.x_over_ax.abs() > 0.01);
        assert!(!slid.at_surface_limit);
        // At μ = 0.4 the maximum reaches the surface.
        assert!(MaxShear::search(1.0, 1.0, 0.3, 0.4).at_surface_limit);
    }
}
