//! Truncated Taylor series ("jets"): forward-mode automatic differentiation of any order.
//!
//! A jet of order K holds the Taylor coefficients `c[k] = f⁽ᵏ⁾(s₀)/k!`, k = 0..=K, of a function
//! of one variable s. Sums, products, quotients and sin/cos of jets follow the standard
//! recurrences (Griewank & Walther, *Evaluating Derivatives*, 2nd ed., 2008, §13.2), so every
//! coefficient is exact up to floating-point rounding — no finite differences anywhere.
//!
//! The coefficients are generic over [`num_dual::DualNum`], so a jet of [`num_dual::Dual64`]
//! carries, on top of the derivatives in s, the first derivative of every coefficient with
//! respect to one seeded input (used for ∂z₂/∂θ₁ in [`crate::model::chained`]).
//!
//! Coefficients are computed one order at a time (`*_coeff` functions), which is what a
//! Taylor-series ODE solution needs: coefficient k of the right-hand side gives coefficient k+1
//! of the solution.

use num_dual::DualNum;

/// Largest number of Taylor coefficients a jet stores (orders 0..=7).
pub const MAX_COEFFS: usize = 8;

/// Scalar type of a jet's coefficients: `f64` or a dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Truncated Taylor series with at most [`MAX_COEFFS`] coefficients.
#[derive(Clone, Copy, Debug)]
pub struct Jet<T> {
    c: [T; MAX_COEFFS],
}

impl<T: Scalar> Jet<T> {
    /// The jet of the constant `v` (all higher coefficients zero).
    pub fn constant(v: T) -> Self {
        let mut c = [T::zero(); MAX_COEFFS];
        c[0] = v;
        Self { c }
    }

    /// The jet of the identity s ↦ s at s = v (c₀ = v, c₁ = 1).
    pub fn variable(v: T) -> Self {
        let mut j = Self::constant(v);
        j.c[1] = T::one();
        j
    }

    /// Coefficient k, i.e. f⁽ᵏ⁾/k!.
    #[inline]
    pub fn coeff(&self, k: usize) -> T {
        self.c[k]
    }

    /// Sets coefficient k.
    #[inline]
    pub fn set_coeff(&mut self, k: usize, v: T) {
        self.c[k] = v;
    }

    /// k-th derivative f⁽ᵏ⁾ = k! c[k].
    pub fn derivative(&self, k: usize) -> T {
        self.c[k] * factorial(k)
    }
}

/// k! as f64 (exact for k ≤ 20).
pub fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

/// Coefficient k of the product a·b (Cauchy product): Σᵢ aᵢ b_{k−i}.
#[inline]
pub fn mul_coeff<T: Scalar>(a: &Jet<T>, b: &Jet<T>, k: usize) -> T {
    let mut s = T::zero();
    for i in 0..=k {
        s += a.c[i] * b.c[k - i];
    }
    s
}

/// Coefficient k of q = a/b, given q's coefficients 0..k−1 already in `q`:
/// q_k = (a_k − Σ_{i=1..k} b_i q_{k−i}) / b₀.
#[inline]
pub fn div_coeff<T: Scalar>(a: &Jet<T>, b: &Jet<T>, q: &Jet<T>, k: usize) -> T {
    let mut s = a.c[k];
    for i in 1..=k {
        s -= b.c[i] * q.c[k - i];
    }
    s / b.c[0]
}

/// Coefficient k of (sin u, cos u), given their coefficients 0..k−1:
/// k s_k = Σ_{j=1..k} j u_j c_{k−j},  k c_k = −Σ_{j=1..k} j u_j s_{k−j}.
#[inline]
pub fn sin_cos_coeff<T: Scalar>(u: &Jet<T>, sin: &Jet<T>, cos: &Jet<T>, k: usize) -> (T, T) {
    if k == 0 {
        return u.c[0].sin_cos();
    }
    let mut s = T::zero();
    let mut c = T::zero();
    for j in 1..=k {
        let ju = u.c[j] * (j as f64);
        s += ju * cos.c[k - j];
        c -= ju * sin.c[k - j];
    }
    let inv_k = 1.0 / k as f64;
    (s * inv_k, c * inv_k)
}

/// Full product a·b up to coefficient `order`.
pub fn mul<T: Scalar>(a: &Jet<T>, b: &Jet<T>, order: usize) -> Jet<T> {
    let mut r = Jet::constant(T::zero());
    for k in 0..=order {
        r.c[k] = mul_coeff(a, b, k);
    }
    r
}

/// Full sin and cos of u up to coefficient `order`.
pub fn sin_cos<T: Scalar>(u: &Jet<T>, order: usize) -> (Jet<T>, Jet<T>) {
    let mut s = Jet::constant(T::zero());
    let mut c = Jet::constant(T::zero());
    for k in 0..=order {
        let (sk, ck) = sin_cos_coeff(u, &s, &c, k);
        s.c[k] = sk;
        c.c[k] = ck;
    }
    (s, c)
}

impl<T: Scalar> Jet<T> {
    /// a + b·w, coefficient-wise up to `order`.
    pub fn add_scaled(&self, b: &Jet<T>, w: T, order: usize) -> Jet<T> {
        let mut r = *self;
        for k in 0..=order {
            r.c[k] = self.c[k] + b.c[k] * w;
        }
        r
    }

    /// The jet scaled by w.
    pub fn scale(&self, w: T, order: usize) -> Jet<T> {
        let mut r = *self;
        for k in 0..=order {
            r.c[k] = self.c[k] * w;
        }
        r
    }

    /// The jet of df/ds: d_k = (k+1) c_{k+1}; valid to one order less.
    pub fn differentiate(&self, order: usize) -> Jet<T> {
        let mut r = Jet::constant(T::zero());
        for k in 0..order {
            r.c[k] = self.c[k + 1] * ((k + 1) as f64);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_of_linear_argument_matches_closed_form_derivatives() {
        // u(s) = 0.3 + 2 s: sin⁽ᵏ⁾ = 2ᵏ sin(0.3 + kπ/2).
        let mut u = Jet::variable(0.3_f64);
        u.set_coeff(1, 2.0);
        let (s, c) = sin_cos(&u, 7);
        for k in 0..=7 {
            let ph = 0.3 + k as f64 * std::f64::consts::FRAC_PI_2;
            let want_s = 2f64.powi(k as i32) * ph.sin();
            let want_c = 2f64.powi(k as i32) * ph.cos();
            assert!((s.derivative(k) - want_s).abs() < 1e-12 * want_s.abs().max(1.0));
            assert!((c.derivative(k) - want_c).abs() < 1e-12 * want_c.abs().max(1.0));
        }
    }

    #[test]
    fn quotient_recurrence_inverts_the_product() {
        let mut a = Jet::constant(1.5_f64);
        let mut b = Jet::constant(0.7_f64);
        for k in 1..MAX_COEFFS {
            a.set_coeff(k, 0.1 * k as f64 - 0.2);
            b.set_coeff(k, 0.05 * (k * k) as f64);
        }
        let mut q = Jet::constant(0.0);
        for k in 0..MAX_COEFFS {
            let qk = div_coeff(&a, &b, &q, k);
            q.set_coeff(k, qk);
        }
        let back = mul(&q, &b, MAX_COEFFS - 1);
        for k in 0..MAX_COEFFS {
            assert!((back.coeff(k) - a.coeff(k)).abs() < 1e-12);
        }
    }
}
