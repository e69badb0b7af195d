//! Linear-quadratic regulator: the continuous algebraic Riccati equation (CARE)
//!
//!   AᵀP + PA − PBR⁻¹BᵀP + Q = 0,  K = R⁻¹BᵀP,  u = −Kx,
//!
//! solved by the matrix sign function of the Hamiltonian H = [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]]
//! (Roberts 1980; Gardiner & Laub 1986, with determinant scaling), whose stable invariant
//! subspace [I; P] gives P from (W + I)[I; P] = 0, W = sign(H). P is then polished by
//! Newton–Kleinman steps (Kleinman 1968), each a Lyapunov solve by the Kronecker form.

use nalgebra::DMatrix;
use thiserror::Error;

/// Why the Riccati equation has no stabilising solution.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LqrError {
    /// Matrix shapes do not agree.
    #[error("LQR: {0}")]
    Shape(String),
    /// R is not positive definite.
    #[error("LQR: R must be symmetric positive definite")]
    RNotPositive,
    /// The iteration failed (the pair is not stabilisable / detectable).
    #[error("LQR: no stabilising Riccati solution ({0})")]
    NoSolution(String),
}

/// The stabilising solution P of the CARE.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LqrError> {
    let n = a.nrows();
    if a.ncols() != n
        || b.nrows() != n
        || q.shape() != (n, n)
        || r.shape() != (b.ncols(), b.ncols())
    {
        return Err(LqrError::Shape(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    let r_inv = r
        .clone()
        .cholesky()
        .ok_or(LqrError::RNotPositive)?
        .inverse();
    let s = b * &r_inv * b.transpose();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&s));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));

    let mut z = h;
    let mut converged = false;
    for _ in 0..200 {
        let det = z.determinant().abs();
        let zi = z.clone().try_inverse().ok_or_else(|| {
            LqrError::NoSolution("Hamiltonian has imaginary-axis eigenvalues".into())
        })?;
        let c = if det > 0.0 && det.is_finite() {
            det.powf(1.0 / (2 * n) as f64)
        } else {
            1.0
        };
        let next = (&z / c + &zi * c) * 0.5;
        let diff = (&next - &z).norm();
        z = next;
        if diff <= 1e-13 * z.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(LqrError::NoSolution(
            "sign iteration did not converge".into(),
        ));
    }
    let w11 = z.view((0, 0), (n, n)).into_owned();
    let w12 = z.view((0, n), (n, n)).into_owned();
    let w21 = z.view((n, 0), (n, n)).into_owned();
    let w22 = z.view((n, n), (n, n)).into_owned();
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w12);
    lhs.view_mut((n, 0), (n, n)).copy_from(&(&w22 + &eye));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(&w11 + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w21));
    let mut p = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| LqrError::NoSolution(e.to_string()))?;
    p = (&p + p.transpose()) * 0.5;

    // Newton–Kleinman polish: (A − BK)ᵀP + P(A − BK) = −(Q + KᵀRK).
    for _ in 0..3 {
        let k = &r_inv * b.transpose() * &p;
        let ac = a - b * &k;
        let c = q + k.transpose() * r * &k;
        p = lyapunov(&ac, &c)?;
        p = (&p + p.transpose()) * 0.5;
    }
    if p.clone().cholesky().is_none() {
        return Err(LqrError::NoSolution("P is not positive definite".into()));
    }
    Ok(p)
}

/// Solves AᵀX + XA = −C by the Kronecker form (I⊗Aᵀ + Aᵀ⊗I) vec X = −vec C (small n only).
fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>, LqrError> {
    let n = a.nrows();
    let at = a.transpose();
    let eye = DMatrix::<f64>::identity(n, n);
    let big = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = -DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let x = big
        .lu()
        .solve(&rhs)
        .ok_or_else(|| LqrError::NoSolution("closed loop is not stable".into()))?;
    Ok(DMatrix::from_column_slice(n, n, x.as_slice()))
}

/// LQR gain K = R⁻¹BᵀP for u = −Kx.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LqrError> {
    let p = care(a, b, q, r)?;
    let r_inv = r.clone().try_inverse().ok_or(LqrError::RNotPositive)?;
    Ok(r_inv * b.transpose() * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_integrator_gain_matches_the_closed_form() {
        // ẍ = u, Q = I, R = 1: K = [1, √3].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let k = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!((k[(0, 0)] - 1.0).abs() < 1e-12);
        assert!((k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn riccati_residual_vanishes_for_a_chain_of_integrators() {
        let n = 5;
        let mut a = DMatrix::zeros(n, n);
        for i in 1..n {
            a[(i, i - 1)] = -0.4;
        }
        let mut b = DMatrix::zeros(n, 1);
        b[(0, 0)] = 1.0;
        let q = DMatrix::identity(n, n);
        let r = DMatrix::from_element(1, 1, 0.1);
        let p = care(&a, &b, &q, &r).unwrap();
        let res = a.transpose() * &p + &p * &a - &p * &b * (1.0 / 0.1) * b.transpose() * &p + &q;
        assert!(res.norm() < 1e-9 * p.norm(), "residual {}", res.norm());
    }
}
