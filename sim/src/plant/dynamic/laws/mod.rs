//! The force laws of the dynamic plant besides the contacts, one file each, every one with its
//! force, its strain energy and its stiffness. The exact stepper applies the force, the implicit
//! stepper assembles force and stiffness into its linear system, the energy guard sums the
//! energies. The contacts' laws live in `nhsim_contact` ([`nhsim_contact::HuntCrossley`],
//! [`nhsim_contact::TractionLaw`]).
//!
//! To add a law: a file here with a type holding its parameters (compiled once into the
//! [`super::GearModel`]), `force`/`torque`, `energy` and `stiffness` methods, and tests that
//! the force is minus the derivative of the energy and the stiffness matches a finite
//! difference; then apply it in [`super::exact`], assemble it in [`super::implicit`] and add
//! its energy in [`super::guard`].

mod load;
mod servo;
mod shaft;
mod spring;

pub use load::RigLoad;
pub use servo::VelocityServo;
pub use shaft::TorsionalShaft;
pub use spring::CantileverSpring;
