//! The energy-balance guard: a plant's mechanical energy may not grow by more than the work its
//! motors and loads did on it, plus a tolerance. The contacts (Hunt–Crossley, bristle damping,
//! sliding), springs' and shafts' dampers only dissipate, so growth beyond the work is a
//! numerical instability, caught before anything becomes NaN.
//!
//! Energy counted: kinetic energy of every body, spring strain ½k(δ_spacer − s)², Hertz strain
//! (2/5) F δ = (2/5) F^{5/3}/K^{2/3} per contact, shaft strain ½k (twist − backlash/2)².
//! Not counted (≲ 1e-7 J here): bristle strain, gravity on the balls' micrometre motions.

/// Absolute tolerance [J]: ten times a gear's ball and spring energy at the prototype's preload.
pub const ENERGY_TOL_J: f64 = 0.05;
/// Relative tolerance on the motors' and loads' total |work|.
pub const ENERGY_TOL_REL: f64 = 0.5;

/// Hertz strain energy (2/5) F δ of a contact carrying `force_n` with K = `k_hertz` [J].
pub(crate) fn hertz_energy(force_n: f64, k_hertz: f64) -> f64 {
    if force_n <= 0.0 {
        return 0.0;
    }
    0.4 * force_n * (force_n / k_hertz).powf(2.0 / 3.0)
}

/// Running energy balance of one run.
#[derive(Debug, Clone, Default)]
pub(crate) struct EnergyGuard {
    e0: Option<f64>,
    work_j: f64,
    abs_work_j: f64,
}

impl EnergyGuard {
    /// Adds the external power over `dt` and compares `energy_j` with the balance. Returns the
    /// excess [J] when it is beyond the tolerance.
    pub(crate) fn check(&mut self, energy_j: f64, power_in_w: f64, dt: f64) -> Option<f64> {
        self.work_j += power_in_w * dt;
        self.abs_work_j += power_in_w.abs() * dt;
        let e0 = *self.e0.get_or_insert(energy_j);
        let excess = energy_j - e0 - self.work_j;
        let tol = ENERGY_TOL_J + ENERGY_TOL_REL * (self.abs_work_j + e0.abs());
        (!energy_j.is_finite() || excess > tol).then_some(excess)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_pays_for_growth_and_unpaid_growth_is_caught() {
        let mut g = EnergyGuard::default();
        assert!(g.check(1.0, 0.0, 1e-3).is_none());
        // 10 W for 1 s pays for 10 J.
        let mut e = 1.0;
        for _ in 0..1000 {
            e += 10.0 * 1e-3;
            assert!(g.check(e, 10.0, 1e-3).is_none());
        }
        // 10 J more without work: beyond 0.05 J + 0.5·(10 + 1) J.
        assert!(g.check(e + 10.0, 0.0, 1e-3).is_some());
        assert!(g.check(f64::NAN, 0.0, 1e-3).is_some());
    }

    #[test]
    fn hertz_energy_is_the_integral_of_the_force() {
        // ∫₀^δ K x^{3/2} dx = (2/5) K δ^{5/2} = (2/5) F δ.
        let k = 1e10;
        let delta: f64 = 5e-6;
        let f = k * delta.powf(1.5);
        let n = 10_000;
        let h = delta / n as f64;
        let integral: f64 = (0..n)
            .map(|i| k * ((i as f64 + 0.5) * h).powf(1.5) * h)
            .sum();
        assert!((hertz_energy(f, k) / integral - 1.0).abs() < 1e-6);
    }
}
