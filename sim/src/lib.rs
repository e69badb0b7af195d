//! # nhsim-sim: kinematics, chained form, controllers, plants and the run loop
//!
//! The nonholonomic manipulator of Nakamura, Chung & Sørdalen (IEEE T-RA 17(1), 2001).
//!
//! Conventions: SI units throughout (m, s, rad, N); angles in degrees appear only at the edges
//! and are named `_deg`. Indices follow the paper: joints θ₁…θ_{n−1}, gear constants k₂…kₙ,
//! chained coordinates z₁…zₙ (accessors take the paper's 1-based index). The configuration is
//! ξ = [θ₁, …, θ_{n−1}, φ]; in the chained-form chart x = [φ, θ₁, …, θ_{n−1}] (docs/paper-notes.md, note 4).
//!
//! Four wings, each named for what it holds:
//!
//! | wing | holds | paper |
//! |---|---|---|
//! | [`model`] | [`model::kinematics`], [`model::chained`], [`model::jet`] | (8)–(11), Theorem 1 (25)–(29), Corollary 1 |
//! | [`control`] | the [`Controller`] interface and the laws: [`control::polynomial`], [`control::time_scaling`], [`control::sordalen`], [`control::pseudolinear`] with [`control::lqr`] and [`control::shift`] | (33)–(48) |
//! | [`plant`] | the [`Plant`] interface, [`plant::kinematic`], [`plant::dynamic`] | (8)–(10); Sections II and IV as rigid bodies |
//! | [`run`] | the run loop, [`run::metrics`] (E of (38)), [`run::visual`], [`run::report`] | |

pub mod config;
pub mod control;
pub mod model;
pub mod plant;
pub mod run;

pub use config::{Command, Configuration, MAX_DIM, MAX_JOINTS, MIN_JOINTS};
pub use control::{ControlError, Controller};
pub use plant::Plant;

use thiserror::Error;

/// Why a simulation stopped early.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The controller failed at time t.
    #[error("at t = {t:.6} s: {source}")]
    Control {
        /// Simulated time [s].
        t: f64,
        /// What the controller said.
        source: ControlError,
    },
    /// A state became non-finite or left its physical range.
    #[error("simulation unstable at t = {t:.6} s: {body} {reason} (reduce the time step)")]
    Unstable {
        /// The body or state that diverged.
        body: String,
        /// What happened to it.
        reason: String,
        /// Simulated time [s].
        t: f64,
    },
    /// The run's specification is unusable.
    #[error("{0}")]
    Spec(String),
    /// An observer failed (e.g. the trace could not be written).
    #[error("observer: {0}")]
    Observer(String),
}
