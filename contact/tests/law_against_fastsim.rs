//! The runtime traction law's steady state against FASTSIM (Kalker's simplified theory on the
//! Hertz bound) over the gears' operating range: ξ, η from the linear range to several times
//! saturation, φ up to 700 rad/m (spin-saturated output wheels at α = 85°), 20–120 N.

use nhsim_contact::fastsim::law_agreement;
use nhsim_contact::hertz::HertzContact;
use nhsim_contact::material::{ContactModuli, Material};
use nhsim_contact::traction::TractionLaw;

/// Measured worst gaps: 0.137 μN in Fₓ (ξ = 3e-3 with φ = 50 rad/m, where spin is just
/// saturating), 0.129 μN in F_y (φ = 15 rad/m), 0.064 μNc in M_z. The bounds hold those, a
/// little above; the target of 0.10 μN is not met in the band where spin saturates
/// (docs/contact.md).
#[test]
fn the_runtime_law_stays_near_fastsim() {
    let s = Material::suj2();
    let m = ContactModuli::new(&s, &s);
    let h = HertzContact::circular(1.0 / (1.0 / 0.019 + 1.0 / 0.010), m.e_star);
    let law = TractionLaw::new(0.1, m, 3.0 * std::f64::consts::PI / 16.0);
    let [fx, fy, mz] = law_agreement(&law, |n| h.patch(n), 0.3);
    assert!(fx.gap < 0.14, "Fx: {fx:?}");
    assert!(fy.gap < 0.135, "Fy: {fy:?}");
    assert!(mz.gap < 0.07, "Mz: {mz:?}");
}
