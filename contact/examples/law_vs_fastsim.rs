//! The runtime traction law's steady state against FASTSIM over the gears' operating range
//! (SUJ2, μ = 0.1): per component the worst gap, the rms gap and the points more than 0.10 of
//! the budget off, on the crowned rim's circular patch and on a flat rim's ellipse — there
//! also with the flow's weights taken two simpler ways, for comparison: the circle's form of β
//! between the patch's own ends (no Coulomb map), and the circle's weights throughout; and the
//! brush (Kalker's simplified theory in time, the flat rims' default law) on both patches.
//!
//! `cargo run --release -p nhsim-contact --example law_vs_fastsim`
use nhsim_contact::brush::BrushLaw;
use nhsim_contact::fastsim::{agreement_points, worst_gaps, AgreementPoint};
use nhsim_contact::hertz::{HertzContact, HertzMethod};
use nhsim_contact::kalker::KalkerCoefficients;
use nhsim_contact::material::{ContactModuli, Material};
use nhsim_contact::traction::TractionLaw;
use nhsim_contact::FlowWeights;

/// Prints the worst gaps, the rms gaps and the points over 0.10 with the law `law_at` gives.
fn report(name: &str, points: &[AgreementPoint], law_at: impl Fn(&AgreementPoint) -> TractionLaw) {
    println!("{name}:");
    let worst = worst_gaps(points, &law_at);
    let (mut sum2, mut over, mut any) = ([0.0; 3], [0usize; 3], 0usize);
    for p in points {
        let got = p.steady(&law_at(p));
        let mut off = false;
        for i in 0..3 {
            let gap = (got[i] - p.fastsim[i]).abs();
            sum2[i] += gap * gap;
            if gap > 0.10 {
                over[i] += 1;
                off = true;
            }
        }
        any += off as usize;
    }
    for (i, (label, w)) in ["Fx [μN]", "Fy [μN]", "Mz [μNc]"]
        .iter()
        .zip(worst)
        .enumerate()
    {
        let [n, xi, eta, phi] = w.at;
        println!(
            "  {label:9} worst gap {:.3} at N = {n} N, ξ = {xi:e}, η = {eta:e}, φ = {phi} rad/m: law {:+.3}, FASTSIM {:+.3}; rms {:.3}; {} points over 0.10",
            w.gap,
            w.law,
            w.fastsim,
            (sum2[i] / points.len() as f64).sqrt(),
            over[i]
        );
    }
    println!(
        "  {any} of {} points more than 0.10 off in some component",
        points.len()
    );
}

/// The worst gaps of the brush (Kalker's simplified theory in time, on its default grid) at
/// the same points: its steady state against FASTSIM on 100 × 100.
fn report_brush(name: &str, points: &[AgreementPoint]) {
    let mut worst = [0.0f64; 3];
    for p in points {
        let b = BrushLaw::new(
            p.law.mu,
            p.law.moduli.g_combined,
            KalkerCoefficients::for_patch(p.patch.a_x, p.patch.a_y, 0.3),
            p.law.spin_coeff,
        );
        let t = b.steady(&p.kin, &p.patch);
        let mu_n = p.law.mu * p.patch.force_n;
        let got = [
            t.force[0] / mu_n,
            t.force[1] / mu_n,
            t.spin_torque / (mu_n * p.patch.c()),
        ];
        for i in 0..3 {
            worst[i] = worst[i].max((got[i] - p.fastsim[i]).abs());
        }
    }
    let (ns, ne) = BrushLaw::DEFAULT_GRID;
    println!(
        "{name}, the brush ({ns} × {ne}): worst gaps Fx {:.4} μN, Fy {:.4} μN, Mz {:.4} μNc",
        worst[0], worst[1], worst[2]
    );
}

fn main() {
    let s = Material::suj2();
    let m = ContactModuli::new(&s, &s);
    // Ball 19 mm against the crowned rim's 10 mm: the plant's default contact; and the same
    // wheel with a flat rim (a/b ≈ 0.49).
    let crowned = HertzContact::circular(1.0 / (1.0 / 0.019 + 1.0 / 0.010), m.e_star);
    let flat = HertzContact::new(
        1.0 / 0.019 + 1.0 / 0.010,
        1.0 / 0.019,
        m.e_star,
        HertzMethod::Exact,
    );
    let law = TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0);
    let circle = agreement_points(&law, |n| crowned.patch(n), 0.3);
    report("crowned rim", &circle, |p| p.law);
    report_brush("crowned rim", &circle);
    let ellipse = agreement_points(&law, |n| flat.patch(n), 0.3);
    report("flat rim", &ellipse, |p| p.law);
    report_brush("flat rim", &ellipse);
    report(
        "flat rim, the circle's form of β between the patch's ends",
        &ellipse,
        |p| {
            let mut l = p.law;
            l.flow.map = None;
            l
        },
    );
    report("flat rim, the circle's flow weights", &ellipse, |p| {
        TractionLaw {
            flow: FlowWeights::CIRCLE,
            ..p.law
        }
    });
}
