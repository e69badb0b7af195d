//! A transmission shaft with backlash between a gear's output wheel and what it drives (the next
//! joint, ratio η₂, or the next gear's input wheel, ratio η₁): a torsional spring and damper that
//! act only outside a dead zone of total width b,
//!
//!   twist τ_w = η φ_in − (q_out − q_out(0)),  T = k (τ_w − (b/2) sgn τ_w) + c τ̇_w  for |τ_w| > b/2,
//!   T = 0 inside the dead zone,  U(τ_w) = ½ k (max(|τ_w| − b/2, 0))².
//!
//! T acts on the output; −η T on the input wheel.

/// The shaft law (every shaft of a plant shares it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionalShaft {
    /// Torsional stiffness k at the output [N·m/rad].
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping c [N·m·s/rad].
    pub damping_n_m_s_per_rad: f64,
    /// Total backlash b [rad].
    pub backlash_rad: f64,
}

impl TorsionalShaft {
    fn half(&self) -> f64 {
        0.5 * self.backlash_rad
    }

    /// Whether the shaft is out of its dead zone at `twist` [rad] (it transmits torque).
    pub fn engaged(&self, twist: f64) -> bool {
        twist.abs() > self.half()
    }

    /// Torque on the output at `twist` [rad] and twist rate [rad/s] [N·m].
    pub fn torque(&self, twist: f64, twist_rate: f64) -> f64 {
        if !self.engaged(twist) {
            return 0.0;
        }
        self.elastic_torque(twist) + self.damping_n_m_s_per_rad * twist_rate
    }

    /// The elastic part k (τ_w − (b/2) sgn τ_w) of an engaged shaft [N·m] (0 in the dead zone).
    pub fn elastic_torque(&self, twist: f64) -> f64 {
        if !self.engaged(twist) {
            return 0.0;
        }
        self.stiffness_n_m_per_rad * (twist - self.half() * twist.signum())
    }

    /// Strain energy ½ k (max(|τ_w| − b/2, 0))² [J].
    pub fn energy(&self, twist: f64) -> f64 {
        let strain = (twist.abs() - self.half()).max(0.0);
        0.5 * self.stiffness_n_m_per_rad * strain * strain
    }

    /// Stiffness ∂T/∂τ_w [N·m/rad] and damping ∂T/∂τ̇_w [N·m·s/rad]: (k, c) engaged, (0, 0) in
    /// the dead zone.
    pub fn stiffness(&self, twist: f64) -> (f64, f64) {
        if self.engaged(twist) {
            (self.stiffness_n_m_per_rad, self.damping_n_m_s_per_rad)
        } else {
            (0.0, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHAFT: TorsionalShaft = TorsionalShaft {
        stiffness_n_m_per_rad: 20.0,
        damping_n_m_s_per_rad: 2e-3,
        backlash_rad: 0.017453292519943295,
    };

    #[test]
    fn torque_is_the_derivative_of_the_energy_on_both_sides_of_the_dead_zone() {
        for twist in [-0.05, -0.0095, 0.003, 0.0091, 0.02] {
            let h = 1e-7;
            let du = (SHAFT.energy(twist + h) - SHAFT.energy(twist - h)) / (2.0 * h);
            assert!(
                (SHAFT.torque(twist, 0.0) - du).abs() < 1e-6,
                "twist {twist}: T {} vs dU {du}",
                SHAFT.torque(twist, 0.0)
            );
        }
    }

    #[test]
    fn inside_the_dead_zone_nothing_is_transmitted() {
        assert_eq!(SHAFT.torque(0.008, 5.0), 0.0);
        assert_eq!(SHAFT.energy(-0.008), 0.0);
        assert_eq!(SHAFT.stiffness(0.008), (0.0, 0.0));
    }

    #[test]
    fn stiffness_matches_finite_differences() {
        for twist in [-0.03, 0.012] {
            let (k, c) = SHAFT.stiffness(twist);
            let (h, rate) = (1e-7, 0.3);
            let dt = (SHAFT.torque(twist + h, rate) - SHAFT.torque(twist - h, rate)) / (2.0 * h);
            let dr = (SHAFT.torque(twist, rate + h) - SHAFT.torque(twist, rate - h)) / (2.0 * h);
            assert!((dt - k).abs() < 1e-6 * k, "{dt} vs {k}");
            assert!((dr - c).abs() < 1e-6, "{dr} vs {c}");
        }
    }
}
