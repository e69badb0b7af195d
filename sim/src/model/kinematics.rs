//! Kinematic model of the nonholonomic manipulator, Section II-C, equations (8)–(11):
//!
//! θ̇₁ = u₁ (8),  θ̇ᵢ = kᵢ sin θ_{i−1} Π_{j=1}^{i−2} cos θⱼ u₂, i = 2…n−1 (9),
//! φ̇ = kₙ Π_{j=1}^{n−1} cos θⱼ u₂ (10),
//!
//! with the gear constants kᵢ of (11) from the wheel radii and transmission ratios.

use crate::config::{Command, Configuration, MAX_JOINTS, MIN_JOINTS};
use thiserror::Error;

/// Why a set of gear constants or a gear train is not a valid model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The number of joints is outside the supported range.
    #[error(
        "{joints} joints is outside the supported range {MIN_JOINTS}..={MAX_JOINTS} (n = 3..8)"
    )]
    JointCount { joints: usize },
    /// A list has the wrong length for the number of joints.
    #[error("`{field}` needs {expected} values for {joints} joints, got {got}")]
    Length {
        field: &'static str,
        expected: usize,
        got: usize,
        joints: usize,
    },
    /// A value is not finite and strictly positive.
    #[error("`{field}[{index}]` = {value} must be finite and > 0")]
    NotPositive {
        field: &'static str,
        index: usize,
        value: f64,
    },
}

/// The gear constants k₂…kₙ of (9)–(10) (dimensionless; kₙ multiplies φ̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearConstants {
    k: [f64; MAX_JOINTS],
    joints: usize,
}

impl GearConstants {
    /// Gear constants from `k = [k₂, …, kₙ]` (one per joint: n − 1 values, every one > 0).
    pub fn new(k: &[f64]) -> Result<Self, ModelError> {
        let joints = k.len();
        if !(MIN_JOINTS..=MAX_JOINTS).contains(&joints) {
            return Err(ModelError::JointCount { joints });
        }
        for (i, &v) in k.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::NotPositive {
                    field: "k",
                    index: i,
                    value: v,
                });
            }
        }
        let mut a = [0.0; MAX_JOINTS];
        a[..joints].copy_from_slice(k);
        Ok(Self { k: a, joints })
    }

    /// Number of joints n − 1.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.joints + 1
    }

    /// kᵢ for i = 2…n (the paper's index).
    pub fn k(&self, i: usize) -> f64 {
        self.k[i - 2]
    }

    /// All of k₂…kₙ.
    pub fn as_slice(&self) -> &[f64] {
        &self.k[..self.joints]
    }
}

/// The gear train of Section II-B: radii of each gear's input and output wheels and the
/// transmission ratios η between consecutive gears, from which (11) gives the kᵢ.
#[derive(Clone, Debug, PartialEq)]
pub struct GearTrain {
    /// Input-wheel radius r_{I,j} of gear j = 1…n−1 [m].
    pub r_in_m: Vec<f64>,
    /// Output-wheel radius r_{O,j} of gear j = 1…n−1 [m] (OW₁ and OW₂ equal, as in the paper).
    pub r_out_m: Vec<f64>,
    /// η_{1,j}, j = 2…n−1: OW₁ of gear j−1 → IW of gear j (η_{1,1} = 1 by definition).
    pub eta1: Vec<f64>,
    /// η_{2,i}, i = 2…n−1: OW₂ of gear i−1 → joint i.
    pub eta2: Vec<f64>,
}

impl GearTrain {
    /// Gear constants by (11): kᵢ = η_{2,i} Π_{j=1}^{i−1} η_{1,j} r_{I,j}/r_{O,j},
    /// kₙ = Π_{j=1}^{n−1} η_{1,j} r_{I,j}/r_{O,j}, with η_{1,1} = 1.
    pub fn gear_constants(&self) -> Result<GearConstants, ModelError> {
        let joints = self.r_in_m.len();
        if !(MIN_JOINTS..=MAX_JOINTS).contains(&joints) {
            return Err(ModelError::JointCount { joints });
        }
        let check = |field: &'static str, v: &[f64], expected: usize| {
            if v.len() != expected {
                return Err(ModelError::Length {
                    field,
                    expected,
                    got: v.len(),
                    joints,
                });
            }
            for (index, &value) in v.iter().enumerate() {
                if !(value.is_finite() && value > 0.0) {
                    return Err(ModelError::NotPositive {
                        field,
                        index,
                        value,
                    });
                }
            }
            Ok(())
        };
        check("r_in_m", &self.r_in_m, joints)?;
        check("r_out_m", &self.r_out_m, joints)?;
        check("eta1", &self.eta1, joints - 1)?;
        check("eta2", &self.eta2, joints - 1)?;
        // ratio(j) = η_{1,j} r_{I,j}/r_{O,j}, j = 1…n−1 (1-based).
        let ratio = |j: usize| {
            let eta = if j == 1 { 1.0 } else { self.eta1[j - 2] };
            eta * self.r_in_m[j - 1] / self.r_out_m[j - 1]
        };
        let mut k = Vec::with_capacity(joints);
        let mut prod = 1.0;
        for i in 2..=joints {
            prod *= ratio(i - 1);
            k.push(self.eta2[i - 2] * prod);
        }
        prod *= ratio(joints);
        k.push(prod);
        GearConstants::new(&k)
    }
}

/// ξ̇ = V₁(ξ) u₂ + Ω₁ u₁, equations (8)–(10) / (15)–(17). Writes θ̇ into `theta_dot` and
/// returns φ̇ [rad/s].
pub fn velocity(k: &GearConstants, x: &Configuration, u: Command, theta_dot: &mut [f64]) -> f64 {
    let th = x.theta();
    let m = th.len();
    theta_dot[0] = u.u1;
    let mut cos_prod = 1.0; // Π_{j=1}^{i−2} cos θⱼ
    for i in 2..=m {
        theta_dot[i - 1] = k.k(i) * th[i - 2].sin() * cos_prod * u.u2;
        cos_prod *= th[i - 2].cos();
    }
    cos_prod *= th[m - 1].cos();
    k.k(m + 1) * cos_prod * u.u2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_radii_and_tenfold_reduction_give_the_prototype_constants() {
        // docs/paper-notes.md, note 10: equal radii, η₁ = 1, η₂ = 1/10 give k = (0.1, 0.1, 1).
        let g = GearTrain {
            r_in_m: vec![0.01; 3],
            r_out_m: vec![0.01; 3],
            eta1: vec![1.0; 2],
            eta2: vec![0.1; 2],
        };
        let k = g.gear_constants().unwrap();
        assert_eq!(k.as_slice(), &[0.1, 0.1, 1.0]);
    }

    #[test]
    fn radii_ratios_multiply_down_the_chain() {
        // r_I/r_O = 2 at every gear, η₁ = 1.5, η₂ = 0.5 (two joints: k₂, k₃).
        let g = GearTrain {
            r_in_m: vec![0.02, 0.02],
            r_out_m: vec![0.01, 0.01],
            eta1: vec![1.5],
            eta2: vec![0.5],
        };
        let k = g.gear_constants().unwrap();
        assert!((k.k(2) - 0.5 * 2.0).abs() < 1e-15);
        assert!((k.k(3) - 2.0 * 1.5 * 2.0).abs() < 1e-15);
    }

    #[test]
    fn model_matches_the_written_out_three_joint_equations() {
        let k = GearConstants::new(&[0.3, 0.7, 1.3]).unwrap();
        let (t1, t2, t3) = (0.2_f64, -0.4_f64, 0.9_f64);
        let x = Configuration::new(&[t1, t2, t3], 0.0);
        let u = Command { u1: 0.5, u2: 2.0 };
        let mut td = [0.0; 3];
        let phid = velocity(&k, &x, u, &mut td);
        assert_eq!(td[0], 0.5);
        assert!((td[1] - 0.3 * t1.sin() * 2.0).abs() < 1e-15);
        assert!((td[2] - 0.7 * t2.sin() * t1.cos() * 2.0).abs() < 1e-15);
        assert!((phid - 1.3 * t1.cos() * t2.cos() * t3.cos() * 2.0).abs() < 1e-15);
    }

    #[test]
    fn bad_constants_are_rejected() {
        assert!(matches!(
            GearConstants::new(&[0.1]),
            Err(ModelError::JointCount { joints: 1 })
        ));
        assert!(matches!(
            GearConstants::new(&[0.1, -1.0]),
            Err(ModelError::NotPositive { index: 1, .. })
        ));
    }
}
