//! A planned motion as a fixed path through the configuration space, parametrised by the plan's
//! own time s, with exact derivatives along it: θ(s), θ′(s) = dθ/ds, θ″(s), and φ likewise.
//! Re-timing the plan (s = s(t)) keeps the path: θ̇ = θ′ ṡ, θ̈ = θ″ ṡ² + θ′ s̈ — what inverse
//! dynamics and time-optimal scaling along the path need.
//!
//! The polynomial plan's chained state z(s) is a polynomial in s and the inverse chart is closed
//! form, so a second-order dual number in s carried through both gives θ, θ′ and θ″ exactly
//! (`num_dual::Dual2`), with no finite differences.

use crate::config::{Configuration, MAX_JOINTS};
use crate::control::polynomial::PolynomialPlan;
use num_dual::Dual2_64;

/// One point of a path: the configuration and its first two derivatives in the path's
/// parameter s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// The path parameter (the plan's own time) [s].
    pub s: f64,
    joints: usize,
    /// θᵢ [rad].
    pub q: [f64; MAX_JOINTS],
    /// dθᵢ/ds [rad/s].
    pub dq: [f64; MAX_JOINTS],
    /// d²θᵢ/ds² [rad/s²].
    pub ddq: [f64; MAX_JOINTS],
    /// φ [rad].
    pub phi: f64,
    /// dφ/ds [rad/s].
    pub dphi: f64,
    /// d²φ/ds² [rad/s²].
    pub ddphi: f64,
}

impl PathPoint {
    /// The point at `s` with joints (θ, θ′, θ″) and (φ, φ′, φ″).
    pub fn new(s: f64, joints: &[(f64, f64, f64)], phi: (f64, f64, f64)) -> Self {
        let mut p = PathPoint {
            s,
            joints: joints.len(),
            q: [0.0; MAX_JOINTS],
            dq: [0.0; MAX_JOINTS],
            ddq: [0.0; MAX_JOINTS],
            phi: phi.0,
            dphi: phi.1,
            ddphi: phi.2,
        };
        for (j, &(q, dq, ddq)) in joints.iter().enumerate() {
            p.q[j] = q;
            p.dq[j] = dq;
            p.ddq[j] = ddq;
        }
        p
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// The configuration at this point.
    pub fn configuration(&self) -> Configuration {
        Configuration::new(&self.q[..self.joints], self.phi)
    }
}

/// A fixed path through the configuration space, s ∈ [0, length].
pub trait Path {
    /// The range of s [s].
    fn length(&self) -> f64;
    /// The point at s (clamped to the range).
    fn point(&self, s: f64) -> PathPoint;
}

impl Path for PolynomialPlan {
    fn length(&self) -> f64 {
        crate::control::polynomial::OpenLoopPlan::duration(self)
    }

    fn point(&self, s: f64) -> PathPoint {
        let s = s.clamp(0.0, self.length());
        let n = self.form().dim();
        let m = n - 1;
        let z = self.chained_state_in(Dual2_64::from_re(s).derivative());
        let (theta, phi) = self.form().from_chained_in(&z[..n]);
        let mut p = PathPoint {
            s,
            joints: m,
            q: [0.0; MAX_JOINTS],
            dq: [0.0; MAX_JOINTS],
            ddq: [0.0; MAX_JOINTS],
            phi: phi.re,
            dphi: phi.v1,
            ddphi: phi.v2,
        };
        for (j, t) in theta.iter().take(m).enumerate() {
            p.q[j] = t.re;
            p.dq[j] = t.v1;
            p.ddq[j] = t.v2;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::polynomial::OpenLoopPlan;
    use crate::model::chained::ChainedForm;
    use crate::model::kinematics::{velocity, GearConstants};
    use crate::Configuration;

    /// Along simulation 1's plan, dθ/ds is the kinematic model's θ̇ under the plan's own inputs
    /// (u₁ = θ̇₁, u₂), and d²θ/ds² the derivative of dθ/ds (central difference, 1e-6 relative).
    #[test]
    fn derivatives_follow_the_plan_and_the_model() {
        let k = GearConstants::new(&[0.1, 0.1, 1.0]).unwrap();
        let form = ChainedForm::new(k);
        let start = Configuration::new(&[-0.349, -0.349, -0.349], 0.0);
        let goal = Configuration::new(&[0.349, 0.349, 0.349], 20.0);
        let plan = PolynomialPlan::new(form, &start, &goal, 10.0).unwrap();
        for s in [0.5, 3.0, 7.25] {
            let p = plan.point(s);
            let u = plan.inputs(s).unwrap();
            let mut th = [0.0; 3];
            let phi_dot = velocity(&k, &p.configuration(), u, &mut th);
            for (j, (dq, want)) in p.dq.iter().zip(&th).enumerate() {
                assert!(
                    (dq - want).abs() < 1e-9 * (1.0 + want.abs()),
                    "θ′{j} at {s}"
                );
            }
            assert!((p.dphi - phi_dot).abs() < 1e-9 * phi_dot.abs());
            let h = 1e-4;
            let (a, b) = (plan.point(s - h), plan.point(s + h));
            for j in 0..3 {
                let fd = (b.dq[j] - a.dq[j]) / (2.0 * h);
                assert!(
                    (p.ddq[j] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "θ″{j}: {} vs {fd}",
                    p.ddq[j]
                );
            }
        }
    }
}
