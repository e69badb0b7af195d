//! The dynamic plant: the nonholonomic manipulator as rigid bodies whose every ball–wheel
//! contact force comes from [`nhsim_contact`] — Hertz normal force with Hunt–Crossley damping,
//! the bristle traction law with Kalker creep, spin and Coulomb's limit. Slip and the
//! normal-force and torque limits emerge from the dynamics; nothing is assumed.
//!
//! One model, one state, one plant, two steppers (as MuJoCo's `mjModel`/`mjData` and its
//! integrators over the same stages):
//!
//! | file | holds |
//! |---|---|
//! | [`params`] | the user's specification ([`DynamicParams`]) |
//! | [`model`] | [`GearModel::compile`]: everything constant — geometry, masses, laws, placement |
//! | [`contact`] | the contact model every contact shares, compiled once |
//! | [`chain`] | the links as a planar chain: pose, mass matrix, velocity terms |
//! | [`demand`] | what a planned motion asks of the mechanism: inverse dynamics along a path |
//! | [`laws`] | springs, shafts, servos, the rig's load: force, energy, stiffness |
//! | [`state`] | [`State`]: the integrated state only (`Clone`) |
//! | [`stepper`] | the [`Stepper`] interface |
//! | [`implicit`] | [`ImplicitStepper`] (the default): reduced coordinates, backward Euler with Newton, dt ≈ 1e-3 s |
//! | [`exact`] | [`ExactStepper`] (the reference): every body in rapier3d-f64, explicit at 1e-5 s |
//! | [`plant`] | [`GearPlant`]: time, sampling, retakes, guards, statistics, trace, visuals |
//! | [`sampler`], [`recorder`], [`guard`], [`visuals`] | its parts |
//!
//! ## Transmissions, motors, sensors
//! OW₂ᵢ → joint i+1 (ratio η₂) and OW₁ᵢ → IW_{i+1} (ratio η₁) are torsional shafts (stiffness,
//! damping, backlash) acting on the integrated relative angles. The base motors (joint 1: u₁;
//! IW₁: u₂) are velocity servos with a torque limit, their commands clamped to a speed limit.
//! Encoders integrate the relative rotations (θᵢ of link i relative to link i−1 about z; φ of
//! the last OW₁) and may quantise and add seeded noise. The controller is sampled once per
//! control period (zero-order hold).

pub mod chain;
pub mod chain_solve;
pub mod contact;
pub mod demand;
pub mod exact;
pub mod feasibility;
pub mod guard;
pub mod implicit;
pub mod laws;
pub mod limits;
pub mod model;
pub mod params;
pub mod plant;
pub mod recorder;
pub mod reference;
pub mod sampler;
pub mod state;
pub mod stepper;
pub mod visuals;

pub use exact::ExactStepper;
pub use implicit::ImplicitStepper;
pub use model::{GearModel, CONTACT_NAMES};
pub use params::{DynamicParams, Integrator, TractionModel};
pub use plant::GearPlant;
pub use state::State;
pub use stepper::Stepper;
