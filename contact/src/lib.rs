//! # nhsim-contact: contact mechanics of a ball between wheels
//!
//! Pure functions and small types, no rigid-body engine: materials ([`material`]), the Hertz
//! normal contact ([`hertz`], with [`elliptic`] integrals and [`geometry`], the ball-on-rim
//! geometry included; [`hunt_crossley`] its damping), subsurface stress
//! ([`stress`] from the [`kernels`] of Boussinesq and Cerruti), limits ([`limits`]) and the
//! stateful traction law ([`traction`], its full slip under spin from [`contensou`]) and
//! Kalker's simplified theory as a stateful brush ([`brush`]), with
//! Kalker's creep coefficients ([`kalker`]) and the reference steady-state law FASTSIM
//! ([`fastsim`]). SI units throughout: m, N, Pa, s, rad.

pub mod brush;
pub mod contensou;
pub mod elliptic;
pub mod fastsim;
pub mod fuzzing;
pub mod geometry;
pub mod hertz;
pub mod hunt_crossley;
pub mod kalker;
pub mod kernels;
pub mod limits;
pub mod linear_theory;
pub mod material;
pub mod stress;
pub mod text;
pub mod traction;
mod vec3;

pub use contensou::FlowWeights;
pub use geometry::{ball_on_rim, BallOnWheel, RimContact, RimProfile};
pub use hertz::{HertzContact, HertzMethod, Patch};
pub use hunt_crossley::{HuntCrossley, NormalStiffness};
pub use limits::{allowable_normal_force, spin_coefficient, transmissible_torque};
pub use material::{ContactModuli, Material};
pub use stress::MaxShear;
pub use traction::{
    BristleState, ContactKinematics, CreepCoefficients, SpinSaturation, Traction, TractionLaw,
};
