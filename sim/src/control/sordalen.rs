//! Sørdalen's exponentially convergent, piecewise-continuous feedback, Section V-B, (39)–(44)
//! (Sørdalen & Egeland 1995, refs. [38], [39]), general in n:
//!
//! v₁ = γ(z(tᵢ)) l(t), l(t) = (1 − cos ωt)/2, ω = 2π/T, tᵢ = iT;
//! γ = sat(−[z₁(tᵢ) + sgn(z₁(tᵢ)) G(‖q(tᵢ)‖)] β, K), G = κ‖q‖^{1/(2(n−2))} (docs/paper-notes.md, note 7),
//! β = 1/∫l = 2/T, q = (z₂…zₙ);
//! v₂ = −λ₂(z₂ − z₂ᵈ) + ż₂ᵈ, with the recursion
//! z_{n−1}ᵈ = −λₙ zₙ/γ, zᵢᵈ = (−λ_{i+1}(z_{i+1} − z_{i+1}ᵈ) + ż_{i+1}ᵈ)/γ, i = n−2…2,
//! which for n = 4 is exactly (40). The time derivatives żᵢᵈ are total derivatives along the
//! closed loop (żⱼ = z_{j−1} v₁); they are computed exactly by a Taylor series in t
//! ([`crate::model::jet`]). The law acts on the shifted coordinates z̄ of (47)–(48), so the target may
//! be any configuration.

use crate::config::{Command, Configuration, MAX_DIM};
use crate::control::shift::shift_to_target;
use crate::control::{ControlError, Controller};
use crate::model::chained::{ChainedCoords, ChainedForm};
use crate::model::jet::{mul_coeff, sin_cos, Jet};

/// Parameters of Sørdalen's law.
#[derive(Clone, Debug, PartialEq)]
pub struct SordalenGains {
    /// λ₂…λₙ (n − 1 positive values).
    pub lambda: Vec<f64>,
    /// κ > 0 of (42).
    pub kappa: f64,
    /// Saturation K of γ (41) [rad/s].
    pub gamma_max: f64,
    /// Period T = t_{i+1} − tᵢ [s].
    pub period_s: f64,
}

/// The controller.
#[derive(Clone, Debug)]
pub struct Sordalen {
    form: ChainedForm,
    target: ChainedCoords,
    gains: SordalenGains,
    gamma: f64,
    t_i: f64,
    next_sample: Option<f64>,
}

impl Sordalen {
    /// Sørdalen's law steering to `target` (its φ is z₁ᵈ).
    pub fn new(
        form: ChainedForm,
        target: &Configuration,
        gains: SordalenGains,
    ) -> Result<Self, ControlError> {
        if gains.lambda.len() != form.dim() - 1 {
            return Err(ControlError::Plan(format!(
                "Sørdalen needs {} gains λ₂…λ{}, got {}",
                form.dim() - 1,
                form.dim(),
                gains.lambda.len()
            )));
        }
        let target = form.to_chained(target)?;
        Ok(Self {
            form,
            target,
            gains,
            gamma: 0.0,
            t_i: 0.0,
            next_sample: None,
        })
    }

    /// γ of (41) for shifted coordinates z̄.
    fn gamma_of(&self, zb: &ChainedCoords) -> f64 {
        let n = zb.dim();
        let q = zb.as_slice()[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let g = self.gains.kappa * q.powf(1.0 / (2.0 * (n - 2) as f64));
        let z1 = zb.get(1);
        let sgn = if z1 >= 0.0 { 1.0 } else { -1.0 };
        let beta = 2.0 / self.gains.period_s;
        (-(z1 + sgn * g) * beta).clamp(-self.gains.gamma_max, self.gains.gamma_max)
    }

    /// The held γ of the current period.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// (v₁, v₂) at time τ = t − tᵢ into the period for shifted coordinates z̄.
    pub fn chained_inputs(&self, tau: f64, zb: &ChainedCoords) -> (f64, f64) {
        let n = zb.dim();
        let gamma = self.gamma;
        if gamma.abs() < 1e-300 {
            return (0.0, 0.0);
        }
        let order = n - 2;
        let omega = 2.0 * std::f64::consts::PI / self.gains.period_s;
        // l(τ) = (1 − cos ωτ)/2 as a Taylor series in τ: argument ωτ with slope ω.
        let mut arg = Jet::constant(omega * tau);
        arg.set_coeff(1, omega);
        let (_, cos_w) = sin_cos(&arg, order);
        let v1 = Jet::constant(0.5 * gamma).add_scaled(&cos_w, -0.5 * gamma, order);
        // Taylor series of z̄ⱼ(τ), j = 2…n, along żⱼ = z_{j−1} v₁ (z̄₂ known only at order 0,
        // which is all the recursion below reads of it).
        let zero = Jet::constant(0.0);
        let mut z = [zero; MAX_DIM + 1]; // z[j] = z̄ⱼ, 1-based
        for (j, zj) in z.iter_mut().enumerate().take(n + 1).skip(2) {
            *zj = Jet::constant(zb.get(j));
        }
        for k in 0..order {
            for j in (3..=n).rev() {
                let c = mul_coeff(&z[j - 1], &v1, k) / (k + 1) as f64;
                z[j].set_coeff(k + 1, c);
            }
        }
        let lam = |i: usize| self.gains.lambda[i - 2];
        let mut zd = z[n].scale(-lam(n) / gamma, order);
        for i in (2..=n - 2).rev() {
            let err = z[i + 1].add_scaled(&zd, -1.0, order);
            let dzd = zd.differentiate(order);
            zd = err.scale(-lam(i + 1), order).add_scaled(&dzd, 1.0, order);
            zd = zd.scale(1.0 / gamma, order);
        }
        let v2 = -lam(2) * (zb.get(2) - zd.coeff(0)) + zd.coeff(1);
        (v1.coeff(0), v2)
    }
}

impl Controller for Sordalen {
    fn name(&self) -> &'static str {
        "sordalen"
    }

    fn sample(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError> {
        let due = match self.next_sample {
            None => true,
            Some(ts) => t >= ts - 1e-9 * self.gains.period_s,
        };
        if due {
            let zb = shift_to_target(&self.form.to_chained(y)?, &self.target);
            self.gamma = self.gamma_of(&zb);
            self.t_i = self.next_sample.unwrap_or(t);
            self.next_sample = Some(self.t_i + self.gains.period_s);
        }
        Ok(())
    }

    fn command(&self, t: f64, y: &Configuration) -> Result<Command, ControlError> {
        let pt = self.form.chart(y)?;
        let zb = shift_to_target(&pt.z, &self.target);
        let (v1, v2) = self.chained_inputs(t - self.t_i, &zb);
        Ok(pt.manipulator_inputs(v1, v2))
    }

    /// γ is re-sampled, and v₂ jumps, at every tᵢ.
    fn next_event(&self) -> Option<f64> {
        self.next_sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For n = 4 the recursion must reproduce (40) written out by hand.
    #[test]
    fn recursion_reproduces_the_papers_four_dimensional_law() {
        use crate::model::kinematics::GearConstants;
        let form = ChainedForm::new(GearConstants::new(&[0.1, 0.1, 1.0]).unwrap());
        let gains = SordalenGains {
            lambda: vec![0.5, 0.7, 0.9],
            kappa: 1.5,
            gamma_max: 10.0,
            period_s: 2.0 * std::f64::consts::PI,
        };
        let mut c = Sordalen::new(form, &Configuration::new(&[0.0; 3], 0.0), gains).unwrap();
        c.gamma = -0.8;
        let zb = ChainedCoords::new(&[0.3, 0.2, -0.1, 0.05]);
        let tau = 1.1;
        let (v1, v2) = c.chained_inputs(tau, &zb);
        let (l2, l3, l4, g) = (0.5, 0.7, 0.9, -0.8);
        let w = 1.0; // ω = 2π/T
        let l = (1.0 - (w * tau).cos()) / 2.0;
        let ldot = w * (w * tau).sin() / 2.0;
        let (z2, z3, z4) = (0.2, -0.1, 0.05);
        let v1_hand = g * l;
        // z3d = −λ4 z4/γ; ż3d = −λ4 z3 v1/γ = −λ4 z3 l
        let z3d = -l4 * z4 / g;
        let z3d_dot = -l4 * z3 * l;
        // z2d = (−λ3 (z3 − z3d) + ż3d)/γ
        let z2d = (-l3 * (z3 - z3d) + z3d_dot) / g;
        // ż2d = (−λ3 (ż3 − ż3d) + z̈3d)/γ, ż3 = z2 v1, z̈3d = −λ4 (ż3 l + z3 l̇)
        let z3_dot = z2 * v1_hand;
        let z3d_ddot = -l4 * (z3_dot * l + z3 * ldot);
        let z2d_dot = (-l3 * (z3_dot - z3d_dot) + z3d_ddot) / g;
        let v2_hand = -l2 * (z2 - z2d) + z2d_dot;
        assert!((v1 - v1_hand).abs() < 1e-14);
        assert!((v2 - v2_hand).abs() < 1e-12, "{v2} vs {v2_hand}");
    }
}
