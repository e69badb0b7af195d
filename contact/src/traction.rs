//! Stateful tangential contact law for rolling, creeping and sliding steel contacts.
//!
//! ## Model
//! Each contact keeps an elastic pre-sliding ("bristle") state: a tangential displacement
//! u = (uₓ, u_y) [m] and a torsional rotation θ [rad] of the patch. Per step, with relative
//! surface velocity v (body 1 relative to body 2, in the contact frame), relative spin ω about
//! the normal and rolling speed V ≥ 0:
//!
//!   u̇ = v − (V/λ) u,  θ̇ = ω − (V/λ_s) θ,  F = −k_t u − c u̇,  M = −k_θ θ − c_θ θ̇,
//!
//! - k_t = 8G*c (Mindlin 1949, tangential stiffness of the patch; c = √(aₓa_y)),
//!   k_θ = (16/3)Ĝc³ (Lubkin 1951, torsional stiffness of a bonded circle; Ĝ = series modulus);
//! - the relaxation lengths λ = G c² C₁₁/k_t (C₂₂ for y) and λ_s = G c⁴ C₃₃/k_θ make the
//!   steady state obey Kalker's linear theory (Kalker 1967; Johnson 1985 §8.2):
//!   Fₓ = −G c² C₁₁ ξₓ, F_y = −G c² C₂₂ ξ_y, M_z = −G c⁴ C₃₃ φ with creepages ξ = v/V, φ = ω/V
//!   (the lateral–spin coupling C₂₃ is neglected). At V = 0 the state is a pure spring: stiction.
//!   This is the "transient" or relaxation-length form of rolling contact (Pacejka, *Tyre and
//!   Vehicle Dynamics*, ch. 7; Shen, Hedrick & Elkins 1983 saturate Kalker the same way).
//! - Coulomb's cap: the force and spin torque share one friction budget,
//!   (|F|/μN)² + (M/M_s)² ≤ 1 with M_s = s μ N c the full-slip spin torque
//!   ([`crate::limits::spin_coefficient`]). Beyond it the contact slides: both are scaled onto
//!   the limit and the elastic state is reset to the capped force. So spin creep eats part of
//!   the μN budget, as on the gear's equator wheels.
//! - Light viscous damping c = k_t τ_d on the bristle (τ_d in [`TractionLaw::damping_time_s`]).
//!
//! The relaxation term is integrated implicitly (u ← (u + v dt)/(1 + V dt/λ)) and the force is
//! taken from the updated state, so the discrete law is unconditionally stable and dissipative
//! over any closed cycle, and its steady creep equals Kalker's linear value exactly.
//!
//! The normal force beside it is Hunt & Crossley's ([`crate::hunt_crossley`]).

use crate::hertz::Patch;
use crate::material::ContactModuli;

/// Kalker's linear-theory creep coefficients (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepCoefficients {
    /// Longitudinal C₁₁.
    pub c11: f64,
    /// Lateral C₂₂.
    pub c22: f64,
    /// Lateral–spin C₂₃ (not used by the law; kept for reports).
    pub c23: f64,
    /// Spin C₃₃.
    pub c33: f64,
}

impl Default for CreepCoefficients {
    /// Circular patch (a/b = 1), ν = 0.25, from Kalker's table (Kalker 1967, reproduced in
    /// Johnson 1985 Table 8.1, and Kalker 1990): C₁₁ = 4.12, C₂₂ = 3.67, C₂₃ = 1.47, C₃₃ = 1.19.
    /// The dynamic plant replaces them by [`crate::kalker::KalkerCoefficients::for_patch`] for
    /// its contacts' patch and material.
    fn default() -> Self {
        Self {
            c11: 4.12,
            c22: 3.67,
            c23: 1.47,
            c33: 1.19,
        }
    }
}

/// Parameters of the traction law of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionLaw {
    /// Coulomb friction coefficient μ.
    pub mu: f64,
    /// Elastic moduli of the pair.
    pub moduli: ContactModuli,
    /// Kalker coefficients.
    pub creep: CreepCoefficients,
    /// Spin coefficient s of the full-slip spin torque M_s = s μ N c (3π/16 for a circle).
    pub spin_coeff: f64,
    /// Bristle damping time τ_d [s]: c = k_t τ_d (light: ≈ one step).
    pub damping_time_s: f64,
}

/// Relative motion at a contact, in its frame (x rolling direction, y lateral, z normal).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactKinematics {
    /// Sliding velocity of body 1's surface point relative to body 2's [m/s].
    pub slip_velocity: [f64; 2],
    /// Relative angular velocity about the normal [rad/s].
    pub spin_rate: f64,
    /// Rolling speed: mean speed of the surface points through the patch, ≥ 0 [m/s].
    pub rolling_speed: f64,
}

/// Elastic pre-sliding state of one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BristleState {
    /// Tangential displacement [m].
    pub u: [f64; 2],
    /// Torsional rotation [rad].
    pub theta: f64,
}

/// What the law returns for one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Traction {
    /// Tangential force on body 1 [N] (opposes its slip).
    pub force: [f64; 2],
    /// Spin torque on body 1 about the normal [N·m].
    pub spin_torque: f64,
    /// Speed of the part of the relative motion not taken up elastically [m/s] (creep or slide).
    pub slip_speed: f64,
    /// The friction budget is exhausted: gross sliding.
    pub sliding: bool,
    /// Use of the friction budget, √((|F|/μN)² + (M/M_s)²) ≤ 1.
    pub utilisation: f64,
    /// The step's stiffness against its inputs, ∂F/∂s (rolling, lateral) [N·s/m] and
    /// ∂M/∂ω_spin [N·m·s/rad], per component. While stuck it is exact: from
    /// F = −k((1 + τ_d/dt)u′ − (τ_d/dt)u₀), u′ = (u₀ + s dt)/(1 + V dt/λ), it is
    /// −k(dt + τ_d)/(1 + V dt/λ). While sliding it is the secant at the step's plastic flow γ
    /// (γ and the budget's scaling held fixed). An implicit integrator linearises the law
    /// with it.
    pub secant: [f64; 3],
}

impl TractionLaw {
    /// Steel-on-steel law with friction μ for a patch of aspect a_y/aₓ (spin coefficient).
    pub fn new(mu: f64, moduli: ContactModuli, spin_coeff: f64) -> Self {
        Self {
            mu,
            moduli,
            creep: CreepCoefficients::default(),
            spin_coeff,
            damping_time_s: 0.0,
        }
    }

    /// Tangential stiffness k_t = 8G*c of a patch [N/m].
    pub fn tangential_stiffness(&self, patch: &Patch) -> f64 {
        8.0 * self.moduli.g_star * patch.c()
    }

    /// Relaxation lengths λ = G c² C₁₁/k_t (rolling) and G c² C₂₂/k_t (lateral) [m].
    pub fn relaxation_lengths(&self, patch: &Patch) -> [f64; 2] {
        let c = patch.c();
        let g = self.moduli.g_combined;
        let kt = self.tangential_stiffness(patch);
        [
            g * c * c * self.creep.c11 / kt,
            g * c * c * self.creep.c22 / kt,
        ]
    }

    /// Torsional stiffness k_θ = (16/3)Ĝc³ [N·m/rad].
    pub fn torsional_stiffness(&self, patch: &Patch) -> f64 {
        16.0 / 3.0 * self.moduli.g_series * patch.c().powi(3)
    }

    /// The law's steady state under constant kinematics — rolling creep, or steady sliding: one
    /// step so long that the relaxation has run its course (V dt/λ = 1e9), from rest. The
    /// steady state does not depend on the step or the start (see [`Self::step`]).
    pub fn steady(&self, kin: &ContactKinematics, patch: &Patch) -> Traction {
        let lam = self.relaxation_lengths(patch);
        let v = kin.rolling_speed.max(1e-12);
        let dt = 1e9 * lam[0].max(lam[1]).max(1e-12) / v;
        self.step(&mut BristleState::default(), kin, patch, dt)
    }

    /// How much traction the contact passes before it slips grossly: the magnitude of the
    /// steady tangential force when it slips at `slip_speed` [m/s] in the unit direction `dir`
    /// (rolling, lateral) while rolling at `rolling_speed` [m/s] and spinning at `spin_rate`
    /// [rad/s] — spin takes its share of the friction budget [N].
    pub fn capacity(
        &self,
        patch: &Patch,
        rolling_speed: f64,
        slip_speed: f64,
        spin_rate: f64,
        dir: [f64; 2],
    ) -> f64 {
        let kin = ContactKinematics {
            slip_velocity: [slip_speed * dir[0], slip_speed * dir[1]],
            spin_rate,
            rolling_speed,
        };
        let f = self.steady(&kin, patch).force;
        f[0].hypot(f[1])
    }

    /// Advances `state` by `dt` under `kin` on `patch`, returning the traction.
    pub fn step(
        &self,
        state: &mut BristleState,
        kin: &ContactKinematics,
        patch: &Patch,
        dt: f64,
    ) -> Traction {
        let n = patch.force_n;
        if n <= 0.0 || dt <= 0.0 {
            *state = BristleState::default();
            return Traction::default();
        }
        let c = patch.c();
        let g = self.moduli.g_combined;
        let kt = self.tangential_stiffness(patch);
        let kth = self.torsional_stiffness(patch);
        // A frictionless contact, or one so light that its patch underflows (c³ = 0; found by
        // fuzzing at N ≈ 1e-300 N), or whose friction budget does (μ ≈ 1e-321, also found by
        // fuzzing), carries no traction.
        let budget_ok =
            (self.mu * n).is_normal() && (self.spin_coeff * self.mu * n * c).is_normal();
        if !(self.mu > 0.0 && kt > 0.0 && kth > 0.0 && c.powi(4) > 0.0 && budget_ok) {
            *state = BristleState::default();
            return Traction {
                slip_speed: kin.slip_velocity[0].hypot(kin.slip_velocity[1]),
                sliding: self.mu <= 0.0,
                ..Default::default()
            };
        }
        let lam = [
            g * c * c * self.creep.c11 / kt,
            g * c * c * self.creep.c22 / kt,
        ];
        let lam_s = g * c.powi(4) * self.creep.c33 / kth;
        let v_roll = kin.rolling_speed.max(0.0);
        let old = *state;
        // Relaxation factors D and the increments a = u₀ + s dt (rolling, lateral, spin).
        let d = [
            1.0 + v_roll * dt / lam[0],
            1.0 + v_roll * dt / lam[1],
            1.0 + v_roll * dt / lam_s,
        ];
        let inc = [
            old.u[0] + kin.slip_velocity[0] * dt,
            old.u[1] + kin.slip_velocity[1] * dt,
            old.theta + kin.spin_rate * dt,
        ];
        let f_max = self.mu * n;
        let m_max = self.spin_coeff * self.mu * n * c;
        let k = [kt, kt, kth];
        let cap = [f_max, f_max, m_max];
        let olds = [old.u[0], old.u[1], old.theta];
        let beta = self.damping_time_s / dt;
        // Forces at plastic rate x = γ dt: u = a/(D + x), F = −k((1 + β)u − βu₀).
        let at = |x: f64| {
            let mut u = [0.0; 3];
            let mut f = [0.0; 3];
            for i in 0..3 {
                u[i] = inc[i] / (d[i] + x);
                f[i] = -k[i] * ((1.0 + beta) * u[i] - beta * olds[i]);
            }
            (u, f)
        };
        let util_of =
            |f: &[f64; 3]| ((f[0].hypot(f[1]) / f_max).powi(2) + (f[2] / m_max).powi(2)).sqrt();
        let (mut u, mut f) = at(0.0);
        let util = util_of(&f);
        let sliding = util > 1.0;
        let h = dt * (1.0 + beta);
        let mut secant = [0, 1, 2].map(|i| -k[i] * h / d[i]);
        if sliding {
            // Backward Euler of the bristles with radial plastic flow in the budget's scaled
            // space, u̇ = s − (V/λ)u − γu: find x = γ dt ≥ 0 that puts the elastic force on
            // the budget, Σ (k a/(cap (D + x)))² = 1. Its steady state, u = s/(V/λ + γ), does
            // not depend on dt (a plain radial return of the trial does). h(x) is convex and
            // decreasing, so Newton from the lower bound √Σc² − max D converges from below.
            let cs = [0, 1, 2].map(|i| k[i] / cap[i] * inc[i]);
            // |c| without overflow (a budget near underflow makes c huge; found by fuzzing).
            let c_max = cs.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
            let norm = if c_max > 0.0 && c_max.is_finite() {
                c_max * cs.iter().map(|c| (c / c_max).powi(2)).sum::<f64>().sqrt()
            } else {
                c_max
            };
            let d_max = d[0].max(d[1]).max(d[2]);
            let mut x: f64 = (norm - d_max).max(0.0);
            if norm.is_finite() && norm > d[0].min(d[1]).min(d[2]) {
                for _ in 0..20 {
                    let mut h = -1.0;
                    let mut dh = 0.0;
                    for i in 0..3 {
                        let e = d[i] + x;
                        let r = cs[i] / e;
                        h += r * r;
                        dh -= 2.0 * r * r / e;
                    }
                    if h <= 1e-14 || dh >= 0.0 {
                        break;
                    }
                    x -= h / dh;
                }
            }
            if !x.is_finite() {
                // Past f64's range the flow is infinite: the bristles hold nothing elastic.
                x = f64::MAX;
            }
            (u, f) = at(x);
            // The damping term may still exceed the budget: scale onto it.
            let util2 = util_of(&f).max(1.0);
            for i in 0..3 {
                secant[i] = -k[i] * h / (d[i] + x) / util2;
            }
            for i in 0..3 {
                f[i] /= util2;
                u[i] = -f[i] / k[i];
            }
        }
        let force = [f[0], f[1]];
        let torque = f[2];
        let th = u[2];
        let u = [u[0], u[1]];
        let slip = [
            kin.slip_velocity[0] - (u[0] - old.u[0]) / dt,
            kin.slip_velocity[1] - (u[1] - old.u[1]) / dt,
        ];
        state.u = u;
        state.theta = th;
        Traction {
            force,
            spin_torque: torque,
            slip_speed: slip[0].hypot(slip[1]),
            sliding,
            utilisation: util.min(1.0),
            secant,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hertz::HertzContact;
    use crate::material::Material;
    use proptest::prelude::*;

    fn setup(n: f64) -> (TractionLaw, Patch) {
        let s = Material::suj2();
        let m = ContactModuli::new(&s, &s);
        let h = HertzContact::circular(1.0 / (1.0 / 0.019 + 1.0 / 0.010), m.e_star);
        let law = TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0);
        (law, h.patch(n))
    }

    #[test]
    fn secant_of_a_stuck_step_is_its_derivative() {
        let (mut law, patch) = setup(50.0);
        law.damping_time_s = 2e-6;
        let dt = 1e-4;
        let v_roll = 0.2;
        let st0 = BristleState {
            u: [1e-8, -2e-8],
            theta: 1e-7,
        };
        let step = |s: [f64; 2], w: f64| {
            let mut st = st0;
            let kin = ContactKinematics {
                slip_velocity: s,
                spin_rate: w,
                rolling_speed: v_roll,
            };
            law.step(&mut st, &kin, &patch, dt)
        };
        let h = 1e-7;
        let t0 = step([0.0, 0.0], 0.0);
        assert!(!t0.sliding);
        let k = t0.secant;
        let d_roll = (step([h, 0.0], 0.0).force[0] - t0.force[0]) / h;
        let d_lat = (step([0.0, h], 0.0).force[1] - t0.force[1]) / h;
        let d_spin = (step([0.0, 0.0], h).spin_torque - t0.spin_torque) / h;
        for (got, want) in [(d_roll, k[0]), (d_lat, k[1]), (d_spin, k[2])] {
            assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
        }
    }

    #[test]
    fn steady_creep_follows_kalkers_linear_theory() {
        let (law, patch) = setup(50.0);
        let v_roll = 0.2; // m/s
        let xi = 1e-5; // creepage well inside the linear range
        let kin = ContactKinematics {
            slip_velocity: [xi * v_roll, 0.0],
            spin_rate: 0.0,
            rolling_speed: v_roll,
        };
        let mut st = BristleState::default();
        let mut t = Traction::default();
        for _ in 0..20000 {
            t = law.step(&mut st, &kin, &patch, 1e-5);
        }
        let c = patch.c();
        let want = -law.moduli.g_combined * c * c * law.creep.c11 * xi;
        assert!(
            (t.force[0] / want - 1.0).abs() < 1e-6,
            "{} vs {want}",
            t.force[0]
        );
        assert!(!t.sliding);
        // Steady creep: all of the relative velocity is slip, none is elastic.
        assert!((t.slip_speed / (xi * v_roll) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn spin_creep_follows_the_linear_spin_coefficient() {
        let (law, patch) = setup(80.0);
        let (v_roll, phi) = (0.3, 0.05); // spin creepage φ = ω/V [1/m]
        let kin = ContactKinematics {
            slip_velocity: [0.0, 0.0],
            spin_rate: phi * v_roll,
            rolling_speed: v_roll,
        };
        let mut st = BristleState::default();
        let mut t = Traction::default();
        for _ in 0..20000 {
            t = law.step(&mut st, &kin, &patch, 1e-5);
        }
        let c = patch.c();
        let want = -law.moduli.g_combined * c.powi(4) * law.creep.c33 * phi;
        assert!((t.spin_torque / want - 1.0).abs() < 1e-6);
    }

    #[test]
    fn sticks_below_mu_n_and_slides_above() {
        let (law, patch) = setup(50.0);
        let kt = law.tangential_stiffness(&patch);
        let mu_n = law.mu * 50.0;
        let mut st = BristleState::default();
        let v = 1e-4; // m/s, no rolling: pure pre-sliding then gross slip
        let kin = ContactKinematics {
            slip_velocity: [v, 0.0],
            ..Default::default()
        };
        let dt = 1e-6;
        let mut x = 0.0;
        let mut saw_stick = false;
        let mut saw_slide = false;
        for _ in 0..(3.0 * mu_n / kt / (v * dt)) as usize {
            let t = law.step(&mut st, &kin, &patch, dt);
            x += v * dt;
            if kt * x < 0.99 * mu_n {
                assert!(
                    !t.sliding && (t.force[0] + kt * x).abs() < 1e-9 * mu_n,
                    "spring phase"
                );
                saw_stick = true;
            }
            if kt * x > 1.01 * mu_n {
                assert!(
                    t.sliding && (t.force[0] + mu_n).abs() < 1e-9 * mu_n,
                    "slide phase"
                );
                assert!((t.slip_speed - v).abs() < 1e-9);
                saw_slide = true;
            }
        }
        assert!(saw_stick && saw_slide);
    }

    #[test]
    fn spin_uses_up_part_of_the_friction_budget() {
        let (law, patch) = setup(50.0);
        let dt = 1e-6;
        let slide_with = |spin: f64| {
            let mut st = BristleState::default();
            let kin = ContactKinematics {
                slip_velocity: [1e-3, 0.0],
                spin_rate: spin,
                rolling_speed: 0.0,
            };
            let mut t = Traction::default();
            for _ in 0..20000 {
                t = law.step(&mut st, &kin, &patch, dt);
            }
            t
        };
        let plain = slide_with(0.0);
        let spun = slide_with(5.0);
        assert!(plain.sliding && spun.sliding);
        assert!((plain.force[0].abs() - law.mu * 50.0).abs() < 1e-9);
        assert!(spun.force[0].abs() < 0.99 * plain.force[0].abs());
    }

    /// Rolling with spin that exhausts the budget (OW₁ at large α): the sliding steady state —
    /// the rolling creep force that sets a gear's ratio — is the same at dt = 1e-6 and 1e-3 s
    /// (the continuous flow rule's u = s/(V/λ + γ)), within 1e-9 of the budget.
    #[test]
    fn sliding_steady_state_does_not_depend_on_dt() {
        let (mut law, patch) = setup(50.0);
        law.damping_time_s = 2e-6;
        let kin = ContactKinematics {
            slip_velocity: [2e-5, 1e-6],
            spin_rate: 15.0,
            rolling_speed: 0.15,
        };
        let steady = |dt: f64| {
            let mut st = BristleState::default();
            let mut t = Traction::default();
            for _ in 0..(0.05 / dt) as usize {
                t = law.step(&mut st, &kin, &patch, dt);
            }
            t
        };
        let (fine, coarse) = (steady(1e-6), steady(1e-3));
        assert!(fine.sliding && coarse.sliding);
        let f_max = law.mu * 50.0;
        for (a, b) in [
            (fine.force[0], coarse.force[0]),
            (fine.force[1], coarse.force[1]),
        ] {
            assert!((a - b).abs() < 1e-9 * f_max, "{a} vs {b}");
        }
        let m_max = law.spin_coeff * f_max * patch.c();
        assert!((fine.spin_torque - coarse.spin_torque).abs() < 1e-9 * m_max);
        // The creep force is well inside the budget: spin takes most of it.
        assert!(fine.force[0].abs() < 0.5 * f_max && fine.force[0] < 0.0);
    }

    /// Without spin the capacity at a creepage far past the linear range is Coulomb's μN; spin
    /// takes part of the budget and lowers it; the steady state is the long-run limit of steps.
    #[test]
    fn capacity_is_coulomb_without_spin_and_less_with_it() {
        let (law, patch) = setup(50.0);
        let mu_n = law.mu * 50.0;
        let plain = law.capacity(&patch, 1.0, 0.05, 0.0, [1.0, 0.0]);
        assert!((plain / mu_n - 1.0).abs() < 1e-9, "{plain} vs {mu_n}");
        let spun = law.capacity(&patch, 1.0, 0.01, 300.0, [1.0, 0.0]);
        assert!(spun < 0.9 * mu_n && spun > 0.0, "{spun}");
        let kin = ContactKinematics {
            slip_velocity: [2e-5, 0.0],
            spin_rate: 3.0,
            rolling_speed: 0.2,
        };
        let mut st = BristleState::default();
        let mut t = Traction::default();
        for _ in 0..200_000 {
            t = law.step(&mut st, &kin, &patch, 1e-5);
        }
        let s = law.steady(&kin, &patch);
        assert!(
            (s.force[0] - t.force[0]).abs() < 1e-6 * mu_n,
            "{} vs {}",
            s.force[0],
            t.force[0]
        );
        assert!((s.spin_torque - t.spin_torque).abs() < 1e-6 * mu_n * patch.c());
    }

    proptest! {
        #[test]
        fn a_closed_loading_cycle_dissipates_energy(amp in 1e-8f64..5e-6, freq in 1.0f64..200.0,
                                                   n in 5.0f64..150.0, v_roll in 0.0f64..0.5,
                                                   spin_amp in 0.0f64..2.0) {
            // Relative displacement x(t) = amp sin ωt (and a spin oscillation): the work the
            // contact force does on the relative motion over whole cycles must be ≤ 0.
            let (mut law, patch) = setup(n);
            law.damping_time_s = 1e-6;
            let w = 2.0 * std::f64::consts::PI * freq;
            let steps = 4000;
            let dt = 1.0 / freq / steps as f64;
            let mut st = BristleState::default();
            let mut work = 0.0;
            for cycle in 0..3 {
                for k in 0..steps {
                    let t = (cycle * steps + k) as f64 * dt;
                    let kin = ContactKinematics {
                        slip_velocity: [amp * w * (w * t).cos(), 0.3 * amp * w * (w * t).sin()],
                        spin_rate: spin_amp * (w * t).cos(),
                        rolling_speed: v_roll,
                    };
                    let tr = law.step(&mut st, &kin, &patch, dt);
                    work += (tr.force[0] * kin.slip_velocity[0] + tr.force[1] * kin.slip_velocity[1]
                        + tr.spin_torque * kin.spin_rate) * dt;
                }
            }
            // ending state energy is stored, not created: W + stored ≤ 0
            let stored = 0.5 * law.tangential_stiffness(&patch) * (st.u[0].powi(2) + st.u[1].powi(2))
                + 0.5 * law.torsional_stiffness(&patch) * st.theta.powi(2);
            prop_assert!(work + stored <= 1e-15, "work {work:e}, stored {stored:e}");
        }
    }
}
