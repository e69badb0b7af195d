//! Shift of the chained form to a nonzero target, (47)–(48) (ref. [42]):
//!
//! zᵢʳ = zᵢᵈ + Σ_{j=2}^{i−1} zⱼᵈ (z₁ − z₁ᵈ)^{i−j}/(i−j)!,  z̄ᵢ = zᵢ − zᵢʳ, i = 1…n.
//!
//! z̄ obeys the same chained form (18)–(20) with the same inputs, and z̄ = 0 exactly at z = zᵈ,
//! so any law that stabilises the origin stabilises zᵈ.

use crate::model::chained::ChainedCoords;
use crate::model::jet::factorial;

/// z̄ = z − zʳ(z₁; zᵈ).
pub fn shift_to_target(z: &ChainedCoords, target: &ChainedCoords) -> ChainedCoords {
    let n = z.dim();
    let mut out = *z;
    let dz1 = z.get(1) - target.get(1);
    out.set(1, dz1);
    for i in 2..=n {
        let mut zr = target.get(i);
        for j in 2..i {
            zr += target.get(j) * dz1.powi((i - j) as i32) / factorial(i - j);
        }
        out.set(i, z.get(i) - zr);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifted_coordinates_obey_the_chained_form() {
        // d/dt z̄ᵢ = z̄_{i−1} v₁ for i ≥ 3 when żᵢ = z_{i−1} v₁: check with a finite step of the
        // exact linear flow v₁ = 1, v₂ = 0 (zᵢ polynomial in t), compared at two times.
        let target = ChainedCoords::new(&[0.4, -0.3, 0.2, 0.7]);
        let z_at = |t: f64| {
            let z0 = [1.0, 0.5, -0.25, 0.125];
            ChainedCoords::new(&[
                z0[0] + t,
                z0[1],
                z0[2] + z0[1] * t,
                z0[3] + z0[2] * t + z0[1] * t * t / 2.0,
            ])
        };
        // z̄ᵢ(t) must be the same kind of polynomial: z̄ᵢ(t) = z̄ᵢ(0) + z̄_{i−1}(0) t + …
        let a = shift_to_target(&z_at(0.0), &target);
        let b = shift_to_target(&z_at(0.8), &target);
        let t: f64 = 0.8;
        assert!((b.get(3) - (a.get(3) + a.get(2) * t)).abs() < 1e-14);
        assert!((b.get(4) - (a.get(4) + a.get(3) * t + a.get(2) * t * t / 2.0)).abs() < 1e-14);
        // and the target itself maps to zero
        let zero = shift_to_target(&target, &target);
        assert!(zero.as_slice().iter().all(|v| v.abs() < 1e-15));
    }
}
