//! The fast path the dynamic plant calls per contact and step: a Hertz patch from the normal
//! force, then one step of the traction law — the closed-form law, and Kalker's simplified
//! theory as a brush ([`nhsim_contact::brush`]) beside it.

use criterion::{criterion_group, criterion_main, Criterion};
use nhsim_contact::brush::{BrushLaw, BrushState};
use nhsim_contact::kalker::KalkerCoefficients;
use nhsim_contact::{
    BallOnWheel, BristleState, ContactKinematics, ContactModuli, HertzContact, HertzMethod,
    Material, TractionLaw,
};
use std::hint::black_box;

fn fast_path(c: &mut Criterion) {
    let s = Material::suj2();
    let m = ContactModuli::new(&s, &s);
    let (kx, ky) = BallOnWheel::prototype().curvatures();
    let h = HertzContact::new(kx, ky, m.e_star, HertzMethod::Exact);
    let law = TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0);
    let mut st = BristleState::default();
    let kin = ContactKinematics {
        slip_velocity: [1e-6, 2e-7],
        spin_rate: 0.01,
        rolling_speed: 0.05,
        surfaces_along_x: false,
    };
    c.bench_function("hertz_patch", |b| b.iter(|| h.patch(black_box(83.0))));
    c.bench_function("hertz_force_from_approach", |b| {
        b.iter(|| (h.force(black_box(3.5e-6)), h.stiffness(black_box(3.5e-6))))
    });
    c.bench_function("hertz_plus_traction_step", |b| {
        b.iter(|| {
            let p = h.patch(black_box(83.0));
            law.step(&mut st, black_box(&kin), &p, 1e-5)
        })
    });
    let p = h.patch(83.0);
    let brush = BrushLaw::new(
        0.1,
        m.g_combined,
        KalkerCoefficients::for_patch(p.a_x, p.a_y, 0.3),
        nhsim_contact::spin_coefficient(p.a_x, p.a_y),
    );
    let mut bst = BrushState::default();
    c.bench_function("hertz_plus_brush_step", |b| {
        b.iter(|| {
            let p = h.patch(black_box(83.0));
            brush.step(&mut bst, black_box(&kin), &p, 1e-5)
        })
    });
}

criterion_group!(benches, fast_path);
criterion_main!(benches);
