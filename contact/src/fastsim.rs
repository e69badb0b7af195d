//! FASTSIM: Kalker's simplified theory of steady rolling contact (J. J. Kalker, "A fast algorithm
//! for the simplified theory of rolling contact", *Vehicle System Dynamics* 11 (1982) 1–13), the
//! reference steady-state traction law for combined longitudinal, lateral and spin creepage on an
//! elliptical patch.
//!
//! The surface displacement difference is u = L p (three flexibilities L₁, L₂, L₃ for the
//! longitudinal, lateral and spin parts). In steady rolling a particle enters at the leading
//! edge x = a(y) = a√(1 − y²/b²) unloaded and, while it sticks, ∂u/∂x = (ξ − φy, η + φx): per
//! element of length dx along its strip
//!
//! pₓ ← pₓ − (ξ/L₁ − φy/L₃) dx,  p_y ← p_y − (η/L₂ + φx/L₃) dx,
//!
//! and where |p| passes the traction bound μ p_n(x, y) it slides, p scaled onto the bound. The
//! flexibilities make the linear (no-slip) limit Kalker's exact Fₓ, F_y (Kalker 1982):
//! L₁ = 8a/(3 C₁₁ G), L₂ = 8a/(3 C₂₂ G), L₃ = π a √(a/b)/(4 C₂₃ G); past saturation they are
//! blended into one ([`Fastsim::flexibilities_at`]).
//!
//! The bound: Kalker's simplified theory uses a parabolic pressure; [`Bound::Hertz`] uses the
//! Hertzian one, p_n = (3N/2πab)√(1 − x²/a² − y²/b²), so that in full slip the forces and the spin
//! moment are Coulomb's over the Hertz patch — the full-slip spin moment of a circle is then
//! (3π/16)μNa exactly, as in the plant's law. In the linear limit the bound is not reached and
//! both agree.
//!
//! Convention: creepages of body 1 relative to body 2 over the rolling speed (φ in rad/m), forces
//! and moment on body 1, x along the rolling direction (the patch's semi-axis a), y across it (b).

use crate::kalker::KalkerCoefficients;
use std::f64::consts::PI;

/// The normal pressure whose μ-multiple caps the traction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Kalker's simplified theory: p_n = (2N/πab)(1 − x²/a² − y²/b²).
    Parabolic,
    /// Hertz: p_n = (3N/2πab)√(1 − x²/a² − y²/b²).
    Hertz,
}

/// The patch and the friction that FASTSIM solves on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fastsim {
    /// Semi-axis along the rolling direction [m].
    pub a: f64,
    /// Semi-axis across it [m].
    pub b: f64,
    /// Normal force [N].
    pub normal_n: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Combined shear modulus G [Pa].
    pub g: f64,
    /// Kalker's coefficients that set the flexibilities.
    pub creep: KalkerCoefficients,
    /// The traction bound.
    pub bound: Bound,
    /// Strips across the patch.
    pub strips: usize,
    /// Elements along each strip.
    pub elements: usize,
}

/// FASTSIM's forces and moment on body 1.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Creep {
    /// Longitudinal force Fₓ [N].
    pub fx: f64,
    /// Lateral force F_y [N].
    pub fy: f64,
    /// Spin moment M_z [N·m].
    pub mz: f64,
    /// Fraction of the patch's area that slides.
    pub slip_area: f64,
}

impl Fastsim {
    /// A patch with the given geometry and law, on a grid of 100 strips × 100 elements (converged
    /// to better than 0.5 % of μN on every output; see the tests).
    pub fn new(a: f64, b: f64, normal_n: f64, mu: f64, g: f64, creep: KalkerCoefficients) -> Self {
        Self {
            a,
            b,
            normal_n,
            mu,
            g,
            creep,
            bound: Bound::Hertz,
            strips: 100,
            elements: 100,
        }
    }

    /// The three flexibilities L₁, L₂, L₃ [m/Pa].
    pub fn flexibilities(&self) -> [f64; 3] {
        let (a, b, g) = (self.a, self.b, self.g);
        [
            8.0 * a / (3.0 * self.creep.c11 * g),
            8.0 * a / (3.0 * self.creep.c22 * g),
            PI * a * (a / b).sqrt() / (4.0 * self.creep.c23 * g),
        ]
    }

    /// The flexibilities used at creepages (ξ, η, φ): Kalker's three, blended toward one
    /// combined flexibility as the creepage grows past saturation, so that in full slip the
    /// traction follows the rigid slip's direction (Coulomb) whatever the ratio of the three
    /// elastic stiffnesses. The combined flexibility is the creepage-weighted harmonic mean
    /// L = (ξ² + η² + (φf)²)/(ξ²/L₁ + η²/L₂ + (φf)²/L₃), f = 3πa/32 (the spin's lever, πa²/4 over
    /// 8a/3); the weight rises linearly from 0 at rest to 1 where the creepage, measured in what
    /// saturates the linear theory (μN/(Gc²C₁₁), μN/(Gc²C₂₂), μN/(Gc³C₂₃) for ξ, η, φ, combined
    /// as a Euclidean norm), reaches 3. This follows the blending of Vollebregt's modified
    /// FASTSIM (the CONTACT code's simplified theory), with the creepage made dimensionless
    /// component by component; without it the full-slip longitudinal stiffness under saturated spin
    /// is L₃/L₁ = 3πC₁₁√(a/b)/(32C₂₃) of Coulomb's (0.84 on the circle).
    pub fn flexibilities_at(&self, xi: f64, eta: f64, phi: f64) -> [f64; 3] {
        let [l1, l2, l3] = self.flexibilities();
        let c = (self.a * self.b).sqrt();
        let mu_n = self.mu * self.normal_n;
        let g = self.g;
        let sat = [
            mu_n / (c * c * g * self.creep.c11),
            mu_n / (c * c * g * self.creep.c22),
            mu_n / (c.powi(3) * g * self.creep.c23),
        ];
        // The creepage in units of what saturates the linear theory.
        let crp = ((xi / sat[0]).powi(2) + (eta / sat[1]).powi(2) + (phi / sat[2]).powi(2)).sqrt();
        let w = (crp / 3.0).clamp(0.0, 1.0);
        if w == 0.0 {
            return [l1, l2, l3];
        }
        let f = 3.0 * PI * self.a / 32.0;
        let sp = (phi * f).powi(2);
        let num = xi * xi + eta * eta + sp;
        let den = xi * xi / l1 + eta * eta / l2 + sp / l3;
        let l = num / den;
        [
            (1.0 - w) * l1 + w * l,
            (1.0 - w) * l2 + w * l,
            (1.0 - w) * l3 + w * l,
        ]
    }

    /// The steady traction at longitudinal creepage ξ, lateral η and spin φ [rad/m].
    pub fn solve(&self, xi: f64, eta: f64, phi: f64) -> Creep {
        self.solve_with(self.flexibilities_at(xi, eta, phi), xi, eta, phi)
    }

    /// The steady traction at (ξ, η, φ) with the flexibilities [L₁, L₂, L₃] [m/Pa] given
    /// instead of blended from Kalker's ([`Fastsim::solve`] takes [`Fastsim::flexibilities_at`]).
    pub fn solve_with(&self, flexibilities: [f64; 3], xi: f64, eta: f64, phi: f64) -> Creep {
        let [l1, l2, l3] = flexibilities;
        let (a, b) = (self.a, self.b);
        let dy = 2.0 * b / self.strips as f64;
        let n = self.normal_n;
        let mut out = Creep::default();
        let mut slid_area = 0.0;
        for j in 0..self.strips {
            let y = -b + (j as f64 + 0.5) * dy;
            let ay = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
            let dx = 2.0 * ay / self.elements as f64;
            let (mut px, mut py) = (0.0, 0.0);
            for i in 0..self.elements {
                // Element centre, marching from the leading edge x = a(y) backward: half an
                // element to the first centre, then a whole one, with the rigid slip at the
                // centre (so that in full slip the traction takes the slip's direction there).
                let x = ay - (i as f64 + 0.5) * dx;
                let (h, xm) = if i == 0 {
                    (0.5 * dx, x + 0.25 * dx)
                } else {
                    (dx, x + 0.5 * dx)
                };
                let r2 = (x / a).powi(2) + (y / b).powi(2);
                let pn = match self.bound {
                    Bound::Parabolic => 2.0 * n / (PI * a * b) * (1.0 - r2).max(0.0),
                    Bound::Hertz => 1.5 * n / (PI * a * b) * (1.0 - r2).max(0.0).sqrt(),
                };
                let cap = self.mu * pn;
                // Sticking: the displacement grows by the rigid slip integrated from the last
                // centre (midpoint rule, exact for the linear slip field).
                let tx = px - (xi / l1 - phi * y / l3) * h;
                let ty = py - (eta / l2 + phi * xm / l3) * h;
                if tx.hypot(ty) <= cap {
                    (px, py) = (tx, ty);
                } else {
                    // Sliding: on the bound, along the trial traction with the slip taken at
                    // the centre itself.
                    let cx = px - (xi / l1 - phi * y / l3) * h;
                    let cy = py - (eta / l2 + phi * x / l3) * h;
                    let m = cx.hypot(cy);
                    let s = if m > 0.0 { cap / m } else { 0.0 };
                    (px, py) = (cx * s, cy * s);
                    slid_area += dx * dy;
                }
                let da = dx * dy;
                out.fx += px * da;
                out.fy += py * da;
                out.mz += (x * py - y * px) * da;
            }
        }
        out.slip_area = slid_area / (PI * a * b);
        out
    }
}

/// The largest gap between a traction law's steady state and FASTSIM on one component.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Gap {
    /// |law − FASTSIM| in μN (forces) or μNc (moment).
    pub gap: f64,
    /// Where: normal force [N], ξ, η, φ [rad/m].
    pub at: [f64; 4],
    /// The law's and FASTSIM's values there, in the same units.
    pub law: f64,
    pub fastsim: f64,
}

/// How far the runtime law's steady state is from FASTSIM over [`AGREEMENT_GRID`] on the
/// crowned rim's circular patch (ball 19 mm, wheel and crown 10 mm, SUJ2, μ = 0.1): the worst
/// gap of Fₓ, F_y (in μN) and M_z (in μNc), rounded up to two places — the figure the command
/// line quotes. `contact/tests/law_against_fastsim.rs` holds the measurement to it.
pub const CROWNED_RIM_AGREEMENT: f64 = 0.10;

/// [`CROWNED_RIM_AGREEMENT`] on a flat rim's ellipse (the same wheel without its crown).
pub const FLAT_RIM_AGREEMENT: f64 = 0.24;

/// The gears' operating range of creepages for [`law_agreement`]: ξ and |η| from the linear
/// range to several times saturation, φ up to tan 85°/R for a ball of 16 mm radius, at 20, 50,
/// 120 N. η takes both signs (lateral creep with or against the force spin drives); ξ and φ
/// need only one, since negating every creepage negates the tractions and mirroring the patch
/// across the rolling axis takes (ξ, η, φ) to (ξ, −η, −φ).
pub const AGREEMENT_GRID: ([f64; 3], [f64; 9], [f64; 10], [f64; 13]) = (
    [20.0, 50.0, 120.0],
    [0.0, 1e-5, 3e-5, 1e-4, 3e-4, 6e-4, 1e-3, 2e-3, 3e-3],
    [
        -1e-3, -6e-4, -3e-4, -1e-4, 0.0, 1e-5, 1e-4, 3e-4, 6e-4, 1e-3,
    ],
    [
        0.0, 1.0, 3.0, 6.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0, 200.0, 300.0, 700.0,
    ],
);

/// One point of [`AGREEMENT_GRID`] on a patch: the law as set up for the patch, the
/// kinematics, and FASTSIM's steady state in the budget's units (Fₓ/μN, F_y/μN, M_z/μNc).
#[derive(Debug, Clone, Copy)]
pub struct AgreementPoint {
    /// The law on Kalker's coefficients of the patch and its full-slip spin coefficient.
    pub law: crate::traction::TractionLaw,
    /// The Hertz patch at the point's normal force.
    pub patch: crate::hertz::Patch,
    /// The creepages as slip and spin at a rolling speed of 0.2 m/s.
    pub kin: crate::traction::ContactKinematics,
    /// Normal force [N], ξ, η, φ [rad/m].
    pub at: [f64; 4],
    /// FASTSIM's (Fₓ/μN, F_y/μN, M_z/μNc).
    pub fastsim: [f64; 3],
}

impl AgreementPoint {
    /// `law`'s steady state here, in the budget's units (Fₓ/μN, F_y/μN, M_z/μNc).
    pub fn steady(&self, law: &crate::traction::TractionLaw) -> [f64; 3] {
        let t = law.steady(&self.kin, &self.patch);
        let mu_n = law.mu * self.patch.force_n;
        let mu_nc = mu_n * self.patch.c();
        [t.force[0] / mu_n, t.force[1] / mu_n, t.spin_torque / mu_nc]
    }
}

/// The points of [`AGREEMENT_GRID`] on the patches `patch_at(N)` gives, each with FASTSIM
/// solved: both on Kalker's coefficients of the patch at Poisson's ratio `nu`, the law (from
/// `law`) on the patch's full-slip spin coefficient, as the plant sets it.
pub fn agreement_points(
    law: &crate::traction::TractionLaw,
    patch_at: impl Fn(f64) -> crate::hertz::Patch,
    nu: f64,
) -> Vec<AgreementPoint> {
    use crate::traction::ContactKinematics;
    let (loads, xis, etas, phis) = AGREEMENT_GRID;
    let mut points = Vec::with_capacity(loads.len() * xis.len() * etas.len() * phis.len());
    for n in loads {
        let patch = patch_at(n);
        let k = KalkerCoefficients::for_patch(patch.a_x, patch.a_y, nu);
        let mut law = *law;
        law.shape_to_patch(patch.a_x, patch.a_y, nu);
        let fs = Fastsim::new(patch.a_x, patch.a_y, n, law.mu, law.moduli.g_combined, k);
        let mu_n = law.mu * n;
        let mu_nc = mu_n * patch.c();
        let v = 0.2;
        for xi in xis {
            for eta in etas {
                for phi in phis {
                    let r = fs.solve(xi, eta, phi);
                    points.push(AgreementPoint {
                        law,
                        patch,
                        kin: ContactKinematics {
                            slip_velocity: [xi * v, eta * v],
                            spin_rate: phi * v,
                            rolling_speed: v,
                            surfaces_along_x: false,
                        },
                        at: [n, xi, eta, phi],
                        fastsim: [r.fx / mu_n, r.fy / mu_n, r.mz / mu_nc],
                    });
                }
            }
        }
    }
    points
}

/// The worst gap in Fₓ, F_y (in μN) and M_z (in μNc) between the law `law_at` gives at each
/// point and FASTSIM.
pub fn worst_gaps(
    points: &[AgreementPoint],
    law_at: impl Fn(&AgreementPoint) -> crate::traction::TractionLaw,
) -> [Gap; 3] {
    let mut worst = [Gap::default(); 3];
    for p in points {
        let got = p.steady(&law_at(p));
        for (i, w) in worst.iter_mut().enumerate() {
            let gap = (got[i] - p.fastsim[i]).abs();
            if gap > w.gap {
                *w = Gap {
                    gap,
                    at: p.at,
                    law: got[i],
                    fastsim: p.fastsim[i],
                };
            }
        }
    }
    worst
}

/// The runtime law's steady state against FASTSIM over [`AGREEMENT_GRID`]
/// ([`agreement_points`]): the worst gap in Fₓ, F_y (in μN) and M_z (in μNc).
pub fn law_agreement(
    law: &crate::traction::TractionLaw,
    patch_at: impl Fn(f64) -> crate::hertz::Patch,
    nu: f64,
) -> [Gap; 3] {
    worst_gaps(&agreement_points(law, patch_at, nu), |p| p.law)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A steel contact: 50 N on a circle of a = b = 0.3 mm, μ = 0.1, G = 80 GPa, ν = 0.3.
    fn circle() -> Fastsim {
        let creep = KalkerCoefficients::for_patch(1.0, 1.0, 0.3);
        Fastsim::new(0.3e-3, 0.3e-3, 50.0, 0.1, 80e9, creep)
    }

    /// In the linear limit Fₓ, F_y and the spin's lateral force are Kalker's linear theory's, the
    /// coefficients that set the flexibilities (within 1 % on this grid).
    #[test]
    fn the_linear_limit_is_kalkers() {
        for (a, b) in [(0.3e-3, 0.3e-3), (0.2e-3, 0.41e-3), (0.5e-3, 0.25e-3)] {
            let creep = KalkerCoefficients::for_patch(a, b, 0.3);
            let f = Fastsim::new(a, b, 50.0, 0.1, 80e9, creep);
            let c = (a * b).sqrt();
            let g = f.g;
            let xi = 1e-7;
            let r = f.solve(xi, 0.0, 0.0);
            let want = -g * c * c * creep.c11 * xi;
            assert!((r.fx / want - 1.0).abs() < 0.01, "Fx {} vs {want}", r.fx);
            assert_eq!(r.slip_area, 0.0);
            let r = f.solve(0.0, xi, 0.0);
            let want = -g * c * c * creep.c22 * xi;
            assert!((r.fy / want - 1.0).abs() < 0.01, "Fy {} vs {want}", r.fy);
            // Mz from η is the simplified theory's, πa³bη/(4L₂) = (3πC₂₂/32)G a²b η, not
            // Kalker's G c³ C₂₃ η (0.73 of it on the circle): a known limit of FASTSIM.
            let want = 3.0 * PI * creep.c22 / 32.0 * g * a * a * b * xi;
            assert!((r.mz / want - 1.0).abs() < 0.01, "Mz(η) {} vs {want}", r.mz);
            let phi = 1e-7 / c;
            let r = f.solve(0.0, 0.0, phi);
            let want = -g * c.powi(3) * creep.c23 * phi;
            assert!((r.fy / want - 1.0).abs() < 0.01, "Fy(φ) {} vs {want}", r.fy);
        }
    }

    /// Far past saturation the force is μN along the creepage, with either bound.
    #[test]
    fn large_creepage_saturates_at_mu_n() {
        for bound in [Bound::Hertz, Bound::Parabolic] {
            let mut f = circle();
            f.bound = bound;
            let r = f.solve(0.1, 0.0, 0.0);
            let mu_n = f.mu * f.normal_n;
            assert!((r.fx + mu_n).abs() < 0.005 * mu_n, "{bound:?}: {}", r.fx);
            let r = f.solve(0.06, 0.08, 0.0);
            assert!(r.fx < 0.0 && r.fy < 0.0, "{r:?}");
            assert!((r.fx.hypot(r.fy) - mu_n).abs() < 0.005 * mu_n, "{r:?}");
            assert!((r.fy / r.fx - 0.08 / 0.06).abs() < 1e-3, "{r:?}");
        }
    }

    /// Pure spin far past saturation: the moment is Coulomb's over the pressure, (3π/16)μNa for
    /// Hertz and 8μNa/15 for the parabola, and no net force.
    #[test]
    fn full_slip_spin_moment_of_a_circle() {
        let mut f = circle();
        let mu_n_a = f.mu * f.normal_n * f.a;
        let r = f.solve(0.0, 0.0, 1e5);
        assert!(
            (r.mz.abs() / mu_n_a - 3.0 * PI / 16.0).abs() < 0.01,
            "{}",
            r.mz / mu_n_a
        );
        assert!(r.mz < 0.0);
        let mu_n = f.mu * f.normal_n;
        assert!(
            r.fx.abs() < 0.01 * mu_n && r.fy.abs() < 0.01 * mu_n,
            "{r:?}"
        );
        f.bound = Bound::Parabolic;
        let r = f.solve(0.0, 0.0, 1e5);
        assert!(
            (r.mz.abs() / mu_n_a - 8.0 / 15.0).abs() < 0.01,
            "{}",
            r.mz / mu_n_a
        );
        assert!(r.mz < 0.0);
        assert!(
            r.fx.abs() < 0.01 * mu_n && r.fy.abs() < 0.01 * mu_n,
            "{r:?}"
        );
    }

    /// Grid convergence: 100 × 100 against 200 × 200 within 0.5 % of μN (forces) and of μNa
    /// (moment) across creepages from linear to saturated, with spin.
    #[test]
    fn the_grid_is_converged() {
        let coarse = circle();
        let mut fine = circle();
        fine.strips = 200;
        fine.elements = 200;
        let mu_n = coarse.mu * coarse.normal_n;
        for (xi, eta, phi) in [
            (1e-4, 0.0, 0.0),
            (5e-4, 2e-4, 0.0),
            (2e-4, 0.0, 300.0),
            (0.0, 1e-4, 50.0),
            (1e-3, 1e-3, 1000.0),
        ] {
            let (p, q) = (coarse.solve(xi, eta, phi), fine.solve(xi, eta, phi));
            assert!(
                (p.fx - q.fx).abs() < 0.005 * mu_n,
                "{xi} {eta} {phi}: {p:?} {q:?}"
            );
            assert!(
                (p.fy - q.fy).abs() < 0.005 * mu_n,
                "{xi} {eta} {phi}: {p:?} {q:?}"
            );
            assert!((p.mz - q.mz).abs() < 0.005 * mu_n * coarse.a, "{p:?} {q:?}");
        }
    }

    /// The published case with spin: the CONTACT user guide's FASTSIM example (E. A. H.
    /// Vollebregt, *User guide for CONTACT*, section "The use of the FASTSIM algorithm", input
    /// `examples/fastsim.inp`): a = 8 mm, b = 4 mm, N = 82 kN, μ = 0.3, ν = 0.28, G = 82 GPa,
    /// ξ = 0, η = −6.25e-4, φ = 0.625 rad/m — a spin that alone would ask 1.0 μN of the linear
    /// theory, so the patch is partly sliding. Published F_y/μN: −0.61 from Kalker's exact theory
    /// (CONTACT), −0.64 from FASTSIM with the parabolic bound and −0.60 with the elliptical
    /// (Hertz) one. Ours blends its flexibilities past saturation ([`Fastsim::flexibilities_at`];
    /// the classic FASTSIM keeps Kalker's three), which moves F_y by 0.01–0.02 μN here: within
    /// 0.025 μN of the published FASTSIM value for either bound, and within 0.03 μN of the exact
    /// theory's.
    #[test]
    fn the_published_spin_case_of_contact() {
        let creep = KalkerCoefficients::for_patch(8e-3, 4e-3, 0.28);
        let base = Fastsim::new(8e-3, 4e-3, 82e3, 0.3, 82e9, creep);
        let mu_n = 0.3 * 82e3;
        for (bound, published) in [(Bound::Parabolic, -0.64), (Bound::Hertz, -0.60)] {
            let mut f = base;
            f.bound = bound;
            let fy = f.solve(0.0, -6.25e-4, 0.625).fy / mu_n;
            assert!(
                (fy - published).abs() < 0.025,
                "{bound:?}: {fy} vs {published}"
            );
            assert!(
                (fy + 0.61).abs() < 0.03,
                "{bound:?}: {fy} vs the exact −0.61"
            );
        }
    }

    /// The same case against CONTACT's reference output (`examples/fastsim.ref_out` beside
    /// the input in Vollebregt & Kalker's CONTACT repository, revision 2356), which prints more
    /// digits, the spin moment, and the simplified theory's flexibilities as used. Those are
    /// Kalker's three blended by CONTACT's own rule (weight w = min(1, f/3), f the creepage's
    /// norm over the norm of the saturating creepages, in its units: mm, so φ in 1/mm): ours,
    /// from Kalker's table at a/b = 2 and ν = 0.28, blended so, give the printed
    /// FLX = 4.914e-5, 5.122e-5, 4.095e-5 mm³/N to the four digits printed — Kalker's
    /// coefficients for an ellipse at a Poisson ratio between the table's columns, checked
    /// against CONTACT itself. With those flexibilities our FASTSIM (100 × 100) against
    /// CONTACT's on its 220 × 220 grid (cases 4 and 5; measured: F_y −0.6394 vs −0.6338 and
    /// −0.5922 vs −0.5948, M_z −3.774e4 vs −3.801e4 and −4.467e4 vs −4.529e4 N·mm): F_y within
    /// 0.01 μN and M_z within 2 % with either bound. (CONTACT's exact theory prints F_y =
    /// −0.6074 μN, M_z = −4.821e4 N·mm; its own FASTSIM on 44 × 44 elements −0.6098 and
    /// −0.6008, −3.904e4 and −4.828e4: its grid moves M_z by 6 %.)
    #[test]
    fn contacts_reference_output_of_its_fastsim_example() {
        let (a, b, n, mu, g) = (8e-3, 4e-3, 82e3, 0.3, 82e9);
        let creep = KalkerCoefficients::for_patch(a, b, 0.28);
        let base = Fastsim::new(a, b, n, mu, g, creep);
        let (xi, eta, phi) = (0.0, -6.25e-4, 0.625);
        let (c, mu_n) = ((a * b).sqrt(), mu * n);
        let l = base.flexibilities();
        // CONTACT's blend, computed as its code does, in millimetres.
        let sat = [
            mu_n / (c * c * g * creep.c11),
            mu_n / (c * c * g * creep.c22),
            mu_n / (c.powi(3) * g * creep.c23) * 1e-3,
        ];
        let phi_mm = phi * 1e-3;
        let f = ((xi * xi + eta * eta + phi_mm * phi_mm) / sat.iter().map(|s| s * s).sum::<f64>())
            .sqrt();
        let w = (f / 3.0).min(1.0);
        let sp = (phi * 3.0 * PI * a / 32.0).powi(2);
        let combined = (xi * xi + eta * eta + sp) / (xi * xi / l[0] + eta * eta / l[1] + sp / l[2]);
        let blended = l.map(|li| (1.0 - w) * li + w * combined);
        for (got, printed) in blended.iter().zip([4.914e-5, 5.122e-5, 4.095e-5]) {
            let mm3_per_n = got * 1e9;
            assert!(
                (mm3_per_n / printed - 1.0).abs() < 2e-4,
                "{mm3_per_n:e} vs {printed:e} mm³/N"
            );
        }
        for (bound, fy_printed, mz_printed_n_mm) in [
            (Bound::Parabolic, -0.6338, -3.801e4),
            (Bound::Hertz, -0.5948, -4.529e4),
        ] {
            let mut f = base;
            f.bound = bound;
            let r = f.solve_with(blended, xi, eta, phi);
            let mz_n_mm = r.mz * 1e3;
            assert!(
                (r.fy / mu_n - fy_printed).abs() < 0.01,
                "{bound:?}: F_y {} vs {fy_printed}",
                r.fy / mu_n
            );
            assert!(
                (mz_n_mm / mz_printed_n_mm - 1.0).abs() < 0.02,
                "{bound:?}: M_z {mz_n_mm:e} vs {mz_printed_n_mm:e} N·mm"
            );
        }
    }

    /// A second published case with spin, FASTSIM's alone: CONTACT's test bank, case 12
    /// (Vollebregt & Kalker, CONTACT, `testbank/testbank.inp` and its reference output): a
    /// circle of a = b = 4 mm, N = 82 kN, μ = 0.3, ν = 0.28, G = 82 GPa, the parabolic bound on a
    /// 40 × 40 grid, φ = 1 rad/m with η = 0 and the longitudinal force prescribed at
    /// Fₓ = 0.6 μN, which CONTACT meets at ξ = −4.026e-3. Printed: flexibilities L₁, L₂, L₃ =
    /// 3.078e-5, 3.511e-5, 2.575e-5 mm³/N (1 mm³/N = 1e-9 m/Pa); Fₓ = 1.476e4 N (0.600 μN),
    /// F_y = −6816 N (−0.2771 μN), M_z = −1.143e4 N·mm (−0.1162 μNa). Ours at that ξ (measured):
    /// the flexibilities within 2e-4 (Kalker's coefficients interpolated at ν = 0.28), and on
    /// our default 100 × 100 grid Fₓ = 0.6003,
    /// F_y = −0.2605 μN and M_z = −0.1062 μNa — the lateral force and the moment a little lower
    /// because our flexibilities blend past saturation and the classic ones do not. Bounds:
    /// 0.2 % on the flexibilities, 0.01 μN on Fₓ, 0.03 μN on F_y, 0.02 μNa on M_z.
    #[test]
    fn the_published_combined_spin_case_of_contacts_test_bank() {
        let (a, n, mu) = (4e-3, 82e3, 0.3);
        let creep = KalkerCoefficients::for_patch(a, a, 0.28);
        let mut f = Fastsim::new(a, a, n, mu, 82e9, creep);
        f.bound = Bound::Parabolic;
        let printed_mm3_per_n = [3.078e-5, 3.511e-5, 2.575e-5];
        for (l, p) in f.flexibilities().iter().zip(printed_mm3_per_n) {
            let want = p * 1e-9;
            assert!((l / want - 1.0).abs() < 2e-3, "{l:e} vs {want:e} m/Pa");
        }
        let r = f.solve(-4.026e-3, 0.0, 1.0);
        let mu_n = mu * n;
        let (fx, fy, mz) = (r.fx / mu_n, r.fy / mu_n, r.mz / (mu_n * a));
        assert!((fx - 0.600).abs() < 0.01, "Fx {fx}");
        assert!((fy + 0.2771).abs() < 0.03, "Fy {fy}");
        assert!((mz + 0.1162).abs() < 0.02, "Mz {mz}");
    }

    /// With spin far past saturation, a small longitudinal creepage meets Coulomb's full-slip
    /// slope: dFₓ/dξ = (3π/8)μN/(aφ) (the Contensou coupling of spin and sliding, Hertz bound).
    #[test]
    fn longitudinal_stiffness_in_saturated_spin_is_coulombs() {
        let f = circle();
        let phi = 3e5; // ≫ the saturation spin
        let xi = 1e-3; // v/V: small against a φ = 90
        let r = f.solve(xi, 0.0, phi);
        let slope = -r.fx / xi;
        let want = 3.0 * PI / 8.0 * f.mu * f.normal_n / (f.a * phi);
        assert!((slope / want - 1.0).abs() < 0.03, "{slope} vs {want}");
    }
}
