//! The implicit step's linear system solved in time linear in the number of gears.
//!
//! The unknowns are the joint rates (nq of them, an arm's chain) and then, per gear, its 13
//! dofs. Each gear's block couples only to itself, to the joint rates (its contacts ride on
//! the links) and to its neighbours (the shaft from one gear's OW₁ to the next gear's IW), so
//! the symmetric positive definite system is
//!
//! ```text
//! ⎡ A_QQ  A_QG ⎤ ⎡x_Q⎤   ⎡b_Q⎤
//! ⎣ A_GQ  A_GG ⎦ ⎣x_G⎦ = ⎣b_G⎦ ,  A_GG block-tridiagonal in 13 × 13 blocks.
//! ```
//!
//! A_GG is factorised by block Cholesky (D_g = A_gg − L_g L_gᵀ = C_g C_gᵀ, L_{g+1} = A_{g+1,g}
//! C_g⁻ᵀ), A_GG⁻¹ is applied to b_G and to the nq columns of A_GQ, and the joint rates come from
//! the Schur complement S = A_QQ − A_QG A_GG⁻¹ A_GQ (nq × nq, dense Cholesky). Cost: gears × 13³
//! plus gears × nq × 13², against (nq + 13·gears)³/3 for the dense factorisation.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Dofs per gear.
const M: usize = 13;

type Block = SMatrix<f64, M, M>;
type Col = SVector<f64, M>;

/// Workspace of the structured solve (kept between steps: no allocation per step).
#[derive(Debug, Clone)]
pub struct ChainSolver {
    nq: usize,
    gears: usize,
    /// Cholesky factors C_g of the eliminated diagonal blocks.
    c: Vec<Block>,
    /// L_{g} = A_{g,g−1} C_{g−1}⁻ᵀ (index g ≥ 1; 0 unused).
    l: Vec<Block>,
    /// Right-hand sides per gear: column 0 is b_G, columns 1…nq are A_GQ's.
    rhs: Vec<Vec<Col>>,
    /// The Schur complement on the joint rates and its right-hand side.
    schur: DMatrix<f64>,
    schur_rhs: DVector<f64>,
}

/// The system is not positive definite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite;

impl ChainSolver {
    /// A solver for `nq` joint rates and `gears` gear blocks.
    pub fn new(nq: usize, gears: usize) -> Self {
        Self {
            nq,
            gears,
            c: vec![Block::zeros(); gears],
            l: vec![Block::zeros(); gears],
            rhs: vec![vec![Col::zeros(); nq + 1]; gears],
            schur: DMatrix::zeros(nq, nq),
            schur_rhs: DVector::zeros(nq),
        }
    }

    fn block(a: &DMatrix<f64>, r0: usize, c0: usize) -> Block {
        Block::from_fn(|i, j| a[(r0 + i, c0 + j)])
    }

    /// Lower-triangular solve C x = r in place.
    fn forward(c: &Block, r: &mut Col) {
        for i in 0..M {
            let mut s = r[i];
            for k in 0..i {
                s -= c[(i, k)] * r[k];
            }
            r[i] = s / c[(i, i)];
        }
    }

    /// Upper-triangular solve Cᵀ x = r in place.
    fn backward(c: &Block, r: &mut Col) {
        for i in (0..M).rev() {
            let mut s = r[i];
            for k in i + 1..M {
                s -= c[(k, i)] * r[k];
            }
            r[i] = s / c[(i, i)];
        }
    }

    /// Solves `a` x = `b` in place (x into `b`). `a` is the full symmetric matrix; only its
    /// structured blocks are read.
    pub fn solve(
        &mut self,
        a: &DMatrix<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), NotPositiveDefinite> {
        let (nq, gears) = (self.nq, self.gears);
        let at = |g: usize| nq + M * g;
        // Block Cholesky of A_GG.
        for g in 0..gears {
            let mut d = Self::block(a, at(g), at(g));
            if g > 0 {
                d -= self.l[g] * self.l[g].transpose();
            }
            let chol = d.cholesky().ok_or(NotPositiveDefinite)?;
            self.c[g] = chol.unpack();
            if g + 1 < gears {
                // L_{g+1} = A_{g+1,g} C_g⁻ᵀ: row by row, C_g x = (row)ᵀ.
                let a_next = Self::block(a, at(g + 1), at(g));
                let mut l = Block::zeros();
                for i in 0..M {
                    let mut r: Col = a_next.row(i).transpose();
                    Self::forward(&self.c[g], &mut r);
                    l.set_row(i, &r.transpose());
                }
                self.l[g + 1] = l;
            }
        }
        // Right-hand sides: b_G and A_GQ's columns.
        for g in 0..gears {
            let o = at(g);
            self.rhs[g][0] = Col::from_fn(|i, _| b[o + i]);
            for q in 0..nq {
                self.rhs[g][q + 1] = Col::from_fn(|i, _| a[(o + i, q)]);
            }
        }
        // A_GG⁻¹ applied to every column: forward then backward through the blocks.
        for k in 0..=nq {
            for g in 0..gears {
                let mut r = self.rhs[g][k];
                if g > 0 {
                    r -= self.l[g] * self.rhs[g - 1][k];
                }
                Self::forward(&self.c[g], &mut r);
                self.rhs[g][k] = r;
            }
            for g in (0..gears).rev() {
                let mut r = self.rhs[g][k];
                if g + 1 < gears {
                    r -= self.l[g + 1].transpose() * self.rhs[g + 1][k];
                }
                Self::backward(&self.c[g], &mut r);
                self.rhs[g][k] = r;
            }
        }
        if nq > 0 {
            // Schur complement on the joint rates.
            let (s, r) = (&mut self.schur, &mut self.schur_rhs);
            for i in 0..nq {
                r[i] = b[i];
                for j in 0..nq {
                    s[(i, j)] = a[(i, j)];
                }
                for g in 0..gears {
                    let o = at(g);
                    let row = Col::from_fn(|k, _| a[(i, o + k)]);
                    r[i] -= row.dot(&self.rhs[g][0]);
                    for j in 0..nq {
                        s[(i, j)] -= row.dot(&self.rhs[g][j + 1]);
                    }
                }
            }
            // In place: the factor overwrites S, the solution r.
            if !cholesky_in_place(s) {
                return Err(NotPositiveDefinite);
            }
            solve_in_place(s, r);
            for i in 0..nq {
                b[i] = r[i];
            }
            for g in 0..gears {
                let mut x = self.rhs[g][0];
                for q in 0..nq {
                    x -= self.rhs[g][q + 1] * r[q];
                }
                b.rows_mut(at(g), M).copy_from(&x);
            }
        } else {
            for g in 0..gears {
                b.rows_mut(at(g), M).copy_from(&self.rhs[g][0]);
            }
        }
        Ok(())
    }
}

/// Cholesky factorisation S = L Lᵀ in place (L in the lower triangle); false if S is not
/// positive definite.
fn cholesky_in_place(s: &mut DMatrix<f64>) -> bool {
    let n = s.nrows();
    for j in 0..n {
        let mut d = s[(j, j)];
        for k in 0..j {
            d -= s[(j, k)] * s[(j, k)];
        }
        if d <= 0.0 || d.is_nan() {
            return false;
        }
        let d = d.sqrt();
        s[(j, j)] = d;
        for i in j + 1..n {
            let mut v = s[(i, j)];
            for k in 0..j {
                v -= s[(i, k)] * s[(j, k)];
            }
            s[(i, j)] = v / d;
        }
    }
    true
}

/// Solves L Lᵀ x = r in place, L from [`cholesky_in_place`].
fn solve_in_place(l: &DMatrix<f64>, r: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut v = r[i];
        for k in 0..i {
            v -= l[(i, k)] * r[k];
        }
        r[i] = v / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut v = r[i];
        for k in i + 1..n {
            v -= l[(k, i)] * r[k];
        }
        r[i] = v / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random SPD matrix with the chain's structure: dense joint block, each gear coupled to
    /// the joints, to itself and to its neighbours.
    fn structured(nq: usize, gears: usize, seed: u64) -> DMatrix<f64> {
        let n = nq + M * gears;
        let mut b = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let gi = i.checked_sub(nq).map(|x| x / M);
                let gj = j.checked_sub(nq).map(|x| x / M);
                let coupled = match (gi, gj) {
                    (Some(p), Some(q)) => p.abs_diff(q) <= 1,
                    _ => true,
                };
                if coupled {
                    b[(i, j)] = ((i * 31 + j * 17) as f64 * 0.618 + seed as f64).sin();
                }
            }
        }
        // Symmetric, diagonally dominant: SPD with the same pattern.
        let mut a = &b + b.transpose();
        for i in 0..n {
            a[(i, i)] += 4.0 * n as f64;
        }
        a
    }

    /// The structured solve equals the dense Cholesky's to rounding, rig and arms alike.
    #[test]
    fn equals_the_dense_solve() {
        for (nq, gears) in [(0, 1), (3, 3), (4, 4), (6, 6)] {
            let a = structured(nq, gears, 7 + gears as u64);
            let n = a.nrows();
            let b = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
            let want = a.clone().cholesky().unwrap().solve(&b);
            let mut x = b.clone();
            ChainSolver::new(nq, gears).solve(&a, &mut x).unwrap();
            let err = (&x - &want).amax() / want.amax();
            assert!(err < 1e-12, "nq {nq}, {gears} gears: {err}");
        }
    }

    /// Indefinite in a gear block or in the joint rates' Schur complement: refused, either way.
    #[test]
    fn an_indefinite_system_is_refused() {
        for at in [5, 1] {
            let mut a = structured(3, 3, 1);
            a[(at, at)] = -1e3;
            let mut b = DVector::zeros(a.nrows());
            assert_eq!(
                ChainSolver::new(3, 3).solve(&a, &mut b),
                Err(NotPositiveDefinite),
                "at {at}"
            );
        }
    }

    /// The workspace is reused between steps: a second solve is as exact as the first.
    #[test]
    fn a_reused_workspace_solves_again() {
        let mut solver = ChainSolver::new(4, 4);
        for seed in [3, 11] {
            let a = structured(4, 4, seed);
            let b = DVector::from_fn(a.nrows(), |i, _| (i as f64 * 0.11).cos());
            let want = a.clone().cholesky().unwrap().solve(&b);
            let mut x = b.clone();
            solver.solve(&a, &mut x).unwrap();
            assert!((&x - &want).amax() / want.amax() < 1e-12);
        }
    }
}
