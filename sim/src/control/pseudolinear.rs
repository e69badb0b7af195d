//! Feedback by pseudolinearization, Section V-C, (45)–(48).
//!
//! With v₁ = a₀ constant (45) the chained form of z̄ = (z̄₂…z̄ₙ) is the linear system (46)
//! ż̄ = A z̄ + e₁ v₂, A_{i,j} = a₀ for i − j = 1 (docs/paper-notes.md, note 8), stabilised by v₂ = −g·z̄ with g
//! given or designed by LQR from Q and R ([`crate::control::lqr`]). The coordinates are shifted to the
//! target by (47)–(48), and z̄₁ = z₁ − z₁ᵈ runs open loop to zero at rate a₀, which fixes the
//! finite time of convergence t_f = −z̄₁(0)/a₀ (sim 4: 6.544/0.3272 = 20 s). After t_f, v₁ = 0.

use crate::config::{Command, Configuration, MAX_DIM};
use crate::control::lqr::{lqr, LqrError};
use crate::control::shift::shift_to_target;
use crate::control::{ControlError, Controller};
use crate::model::chained::{ChainedCoords, ChainedForm};
use nalgebra::DMatrix;

/// The matrices A and B = e₁ of (46) for dimension n and rate a₀.
pub fn linear_system(n: usize, a0: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let m = n - 1;
    let mut a = DMatrix::zeros(m, m);
    for i in 1..m {
        a[(i, i - 1)] = a0;
    }
    let mut b = DMatrix::zeros(m, 1);
    b[(0, 0)] = 1.0;
    (a, b)
}

/// LQR gains g for (46) with weights Q (m×m, m = n − 1) and scalar R.
pub fn lqr_gains(n: usize, a0: f64, q: &DMatrix<f64>, r: f64) -> Result<Vec<f64>, LqrError> {
    let (a, b) = linear_system(n, a0);
    let k = lqr(&a, &b, q, &DMatrix::from_element(1, 1, r))?;
    Ok(k.iter().cloned().collect())
}

/// The pseudolinearizing controller.
#[derive(Clone, Debug)]
pub struct Pseudolinear {
    form: ChainedForm,
    target: ChainedCoords,
    a0: f64,
    gains: [f64; MAX_DIM],
    t_final: Option<f64>,
}

impl Pseudolinear {
    /// The law with rate a₀ [rad/s] and gains g₁…g_{n−1} for z̄₂…z̄ₙ.
    pub fn new(
        form: ChainedForm,
        target: &Configuration,
        a0: f64,
        gains: &[f64],
    ) -> Result<Self, ControlError> {
        if gains.len() != form.dim() - 1 {
            return Err(ControlError::Plan(format!(
                "pseudolinearization needs {} gains, got {}",
                form.dim() - 1,
                gains.len()
            )));
        }
        let mut g = [0.0; MAX_DIM];
        g[..gains.len()].copy_from_slice(gains);
        Ok(Self {
            form,
            target: form.to_chained(target)?,
            a0,
            gains: g,
            t_final: None,
        })
    }

    /// The gains g.
    pub fn gains(&self) -> &[f64] {
        &self.gains[..self.form.dim() - 1]
    }
}

impl Controller for Pseudolinear {
    fn name(&self) -> &'static str {
        "pseudolinear"
    }

    fn sample(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError> {
        if self.t_final.is_none() {
            let zb = shift_to_target(&self.form.to_chained(y)?, &self.target);
            let to_go = -zb.get(1) / self.a0;
            if !(to_go > 0.0 && to_go.is_finite()) {
                return Err(ControlError::Plan(format!(
                    "a0 = {} rad/s does not move φ from {:.4} toward φd = {:.4} rad: its sign must be that of φd − φ(0)",
                    self.a0,
                    y.phi,
                    self.target.get(1)
                )));
            }
            self.t_final = Some(t + to_go);
        }
        Ok(())
    }

    fn command(&self, t: f64, y: &Configuration) -> Result<Command, ControlError> {
        let pt = self.form.chart(y)?;
        let zb = shift_to_target(&pt.z, &self.target);
        let v1 = match self.t_final {
            Some(tf) if t <= tf => self.a0,
            _ => 0.0,
        };
        let v2 = -self
            .gains()
            .iter()
            .enumerate()
            .map(|(k, g)| g * zb.get(k + 2))
            .sum::<f64>();
        Ok(pt.manipulator_inputs(v1, v2))
    }

    fn horizon(&self) -> Option<f64> {
        self.t_final
    }

    /// v₁ steps from a₀ to 0 at t_f.
    fn next_event(&self) -> Option<f64> {
        self.t_final
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lqr_gains_match_the_papers_simulation_4() {
        // Section V-C: a₀ = −0.3272, Q = I, R = 0.1 → [3.7131, −5.7865, 3.1623] (docs/paper-notes.md, note 11).
        let g = lqr_gains(4, -0.3272, &DMatrix::identity(3, 3), 0.1).unwrap();
        let paper = [3.7131, -5.7865, 3.1623];
        for (a, b) in g.iter().zip(paper) {
            // 4 significant digits
            assert!(((a - b) / b).abs() < 5e-4, "gains {g:?} vs paper {paper:?}");
        }
    }
}
