//! The cantilever spring that presses a support wheel onto the ball (Fig. 5): a linear spring
//! whose preload is set by a spacer, with light viscous damping,
//!
//!   F(s, ṡ) = k (δ_spacer − s) − c ṡ  toward the ball,  U(s) = ½ k (δ_spacer − s)²,
//!
//! s the tip's travel toward the ball from where it would touch an undeformed, centred ball.
//! The preload is F(0, 0) = k δ_spacer.

/// One cantilever spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CantileverSpring {
    /// Stiffness k [N/m].
    pub stiffness_n_per_m: f64,
    /// Viscous damping c [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Spacer thickness δ_spacer [m]: the spring's compression at s = 0.
    pub spacer_m: f64,
}

impl CantileverSpring {
    /// Force toward the ball at travel s [m] and rate ṡ [m/s] [N].
    pub fn force(&self, s: f64, s_dot: f64) -> f64 {
        self.stiffness_n_per_m * (self.spacer_m - s) - self.damping_n_s_per_m * s_dot
    }

    /// The elastic part k (δ_spacer − s) [N].
    pub fn elastic_force(&self, s: f64) -> f64 {
        self.stiffness_n_per_m * (self.spacer_m - s)
    }

    /// Strain energy ½ k (δ_spacer − s)² [J].
    pub fn energy(&self, s: f64) -> f64 {
        let k = self.stiffness_n_per_m;
        0.5 * k * (self.spacer_m - s) * (self.spacer_m - s)
    }

    /// Stiffness −∂F/∂s = k [N/m] and damping −∂F/∂ṡ = c [N·s/m].
    pub fn stiffness(&self) -> (f64, f64) {
        (self.stiffness_n_per_m, self.damping_n_s_per_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPRING: CantileverSpring = CantileverSpring {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 5.0,
        spacer_m: 5e-4,
    };

    #[test]
    fn force_is_minus_the_derivative_of_the_energy() {
        for s in [-1e-4, 2e-6, 4e-4, 7e-4] {
            let h = 1e-9;
            let du = (SPRING.energy(s + h) - SPRING.energy(s - h)) / (2.0 * h);
            assert!((SPRING.force(s, 0.0) + du).abs() < 1e-6, "s {s}: {du}");
        }
    }

    #[test]
    fn stiffness_and_damping_match_finite_differences() {
        let (k, c) = SPRING.stiffness();
        let (s, v, h) = (3e-6, 0.02, 1e-7);
        let dfs = (SPRING.force(s + h, v) - SPRING.force(s - h, v)) / (2.0 * h);
        let dfv = (SPRING.force(s, v + h) - SPRING.force(s, v - h)) / (2.0 * h);
        assert!((dfs + k).abs() < 1e-4 * k, "{dfs} vs −{k}");
        assert!((dfv + c).abs() < 1e-6 * c, "{dfv} vs −{c}");
    }

    #[test]
    fn the_spacer_sets_the_preload() {
        // k δ = 1e5 N/m × 0.5 mm = 50 N at zero travel, and none once the tip has travelled δ.
        assert!((SPRING.force(0.0, 0.0) - 50.0).abs() < 1e-12);
        assert!(SPRING.force(SPRING.spacer_m, 0.0).abs() < 1e-12);
    }
}
