//! Refits the traction law's spin saturation ([`SpinSaturation`]: the split λₓ, λ_M and the
//! lateral coupling's a) to FASTSIM on the agreement grid of the crowned rim's circle (ball
//! 19 mm, wheel and crown 10 mm, SUJ2, μ = 0.1, 20–120 N), minimising the worst gap over the
//! grid's three components plus half their rms, and prints the result beside the shipped
//! default. FASTSIM is solved once per grid point ([`agreement_points`]); each trial runs the
//! law's steady state at all 3510 points. Nelder–Mead over three parameters, written out
//! (about 40 lines): no optimiser is among the project's dependencies, and a derivative-free
//! simplex suits a worst-case objective.
//!
//! `cargo run --release -p nhsim-contact --example fit_spin_saturation` (a few seconds);
//! `-- --flat` fits on the same wheel's flat rim instead (its ellipse, a/b ≈ 0.49), to show how
//! far the three parameters alone can bring that patch.
use nhsim_contact::fastsim::{agreement_points, worst_gaps, AgreementPoint};
use nhsim_contact::{ContactModuli, HertzContact, Material, SpinSaturation, TractionLaw};

/// Worst gap per component and the rms over all components, with the spin saturation `fit`.
fn gaps(points: &[AgreementPoint], fit: SpinSaturation) -> ([f64; 3], f64) {
    let with_fit = |p: &AgreementPoint| TractionLaw {
        spin_saturation: fit,
        ..p.law
    };
    let worst = worst_gaps(points, with_fit).map(|g| g.gap);
    let sum: f64 = points
        .iter()
        .map(|p| {
            let got = p.steady(&with_fit(p));
            (0..3).map(|i| (got[i] - p.fastsim[i]).powi(2)).sum::<f64>()
        })
        .sum();
    (worst, (sum / (3 * points.len()) as f64).sqrt())
}

fn main() {
    let s = Material::suj2();
    let m = ContactModuli::new(&s, &s);
    let h = if std::env::args().any(|a| a == "--flat") {
        HertzContact::new(
            1.0 / 0.019 + 1.0 / 0.010,
            1.0 / 0.019,
            m.e_star,
            nhsim_contact::hertz::HertzMethod::Exact,
        )
    } else {
        HertzContact::circular(1.0 / (1.0 / 0.019 + 1.0 / 0.010), m.e_star)
    };
    let law = TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0);
    let points = agreement_points(&law, |n| h.patch(n), 0.3);
    let fit_of = |x: &[f64; 3]| SpinSaturation {
        split_force: x[0],
        split_moment: x[1],
        coupling: x[2],
    };
    let objective = |x: &[f64; 3]| {
        if x[0] < 0.0 || !(0.0..0.9).contains(&x[1]) || x[2] < 0.0 {
            return f64::INFINITY;
        }
        let (w, rms) = gaps(&points, fit_of(x));
        w[0].max(w[1]).max(w[2]) + 0.5 * rms
    };
    let d = SpinSaturation::default();
    let start = [d.split_force, d.split_moment, d.coupling];
    let best = nelder_mead(objective, start, 0.1, 150);
    for (name, fit) in [("default", d), ("refit", fit_of(&best))] {
        let (w, rms) = gaps(&points, fit);
        println!(
            "{name:8} λx = {:.3}, λM = {:.3}, a = {:.3}: worst Fx {:.3} μN, Fy {:.3} μN, Mz {:.3} μNc; rms {:.3}",
            fit.split_force, fit.split_moment, fit.coupling, w[0], w[1], w[2], rms
        );
    }
}

/// Nelder–Mead (reflection 1, expansion 2, contraction ½, shrink ½) from `x0` with initial
/// steps of `step` in each coordinate, for `iters` iterations; returns the best vertex.
fn nelder_mead(f: impl Fn(&[f64; 3]) -> f64, x0: [f64; 3], step: f64, iters: usize) -> [f64; 3] {
    let mut simplex: Vec<([f64; 3], f64)> = (0..4)
        .map(|i| {
            let mut x = x0;
            if i > 0 {
                x[i - 1] += step;
            }
            (x, f(&x))
        })
        .collect();
    let along = |c: &[f64; 3], w: &[f64; 3], t: f64| -> [f64; 3] {
        std::array::from_fn(|j| c[j] + t * (w[j] - c[j]))
    };
    for _ in 0..iters {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let c: [f64; 3] =
            std::array::from_fn(|j| simplex[..3].iter().map(|v| v.0[j]).sum::<f64>() / 3.0);
        let worst = simplex[3].0;
        let r = along(&c, &worst, -1.0);
        let fr = f(&r);
        if fr < simplex[0].1 {
            let e = along(&c, &worst, -2.0);
            let fe = f(&e);
            simplex[3] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < simplex[2].1 {
            simplex[3] = (r, fr);
        } else {
            let k = along(&c, &worst, 0.5);
            let fk = f(&k);
            if fk < simplex[3].1 {
                simplex[3] = (k, fk);
            } else {
                let b = simplex[0].0;
                for v in simplex.iter_mut().skip(1) {
                    v.0 = along(&b, &v.0, 0.5);
                    v.1 = f(&v.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0
}
