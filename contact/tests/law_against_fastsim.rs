//! The runtime traction law's steady state against FASTSIM (Kalker's simplified theory on the
//! Hertz bound) over the gears' operating range: ξ, η from the linear range to several times
//! saturation (η of both signs), φ up to 700 rad/m (spin-saturated output wheels at α = 85°),
//! 20–120 N.

use nhsim_contact::fastsim::{law_agreement, Gap, CROWNED_RIM_AGREEMENT, FLAT_RIM_AGREEMENT};
use nhsim_contact::hertz::{HertzContact, HertzMethod};
use nhsim_contact::material::{ContactModuli, Material};
use nhsim_contact::traction::TractionLaw;

fn law() -> (TractionLaw, ContactModuli) {
    let s = Material::suj2();
    let m = ContactModuli::new(&s, &s);
    (
        TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0),
        m,
    )
}

/// The crowned rims' circular patch (ball 19 mm, wheel and crown 10 mm). Measured worst gaps:
/// 0.064 μN in Fₓ (50 N, ξ = 3e-3, η = 6e-4, φ = 50 rad/m), 0.093 μN in F_y (50 N, pure η =
/// 6e-4 with φ = 30 rad/m), 0.091 μNc in M_z (20 N, ξ = 2e-3, η = −1e-3, φ = 20 rad/m): inside
/// the target of 0.10 on every component.
#[test]
fn the_runtime_law_stays_near_fastsim() {
    let (law, m) = law();
    let h = HertzContact::circular(1.0 / (1.0 / 0.019 + 1.0 / 0.010), m.e_star);
    let [fx, fy, mz] = law_agreement(&law, |n| h.patch(n), 0.3);
    assert!(fx.gap < 0.07, "Fx: {fx:?}");
    assert!(fy.gap < 0.10, "Fy: {fy:?}");
    assert!(mz.gap < 0.10, "Mz: {mz:?}");
    assert_quoted(CROWNED_RIM_AGREEMENT, [fx, fy, mz]);
}

/// The figure the command line quotes is the worst gap rounded up to two places.
fn assert_quoted(quoted: f64, gaps: [Gap; 3]) {
    let worst = gaps.iter().map(|g| g.gap).fold(0.0, f64::max);
    assert!(
        worst <= quoted && worst > quoted - 0.01,
        "worst gap {worst} against the quoted {quoted}"
    );
}

/// Flat rims' elliptical patch (a/b = 0.49, short along the rolling direction). The law's
/// partial-slip fits are the circle's; here spin saturates differently and the target is not
/// met: measured worst gaps 0.101 μN in Fₓ (120 N, ξ = 3e-3, η = −6e-4, φ = 15 rad/m),
/// 0.208 μN in F_y and 0.239 μNc in M_z, all where FASTSIM's patch partly sticks under spin
/// between 10 and 30 rad/m (docs/contact.md). The bounds hold those, a little above.
#[test]
fn on_flat_rims_the_gap_is_larger_and_bounded() {
    let (law, m) = law();
    let h = HertzContact::new(
        1.0 / 0.019 + 1.0 / 0.010,
        1.0 / 0.019,
        m.e_star,
        HertzMethod::Exact,
    );
    let [fx, fy, mz] = law_agreement(&law, |n| h.patch(n), 0.3);
    assert!(fx.gap < 0.11, "Fx: {fx:?}");
    assert!(fy.gap < 0.22, "Fy: {fy:?}");
    assert!(mz.gap < 0.25, "Mz: {mz:?}");
    assert_quoted(FLAT_RIM_AGREEMENT, [fx, fy, mz]);
}
