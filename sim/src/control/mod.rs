//! The controller interface: what a real controller of the manipulator sees and does.
//!
//! A controller reads the time and the encoders (θᵢ and φ, as a [`Configuration`]) and writes
//! the two motor velocities (u₁, u₂). It never sees the plant. The discrete part of a law
//! (planning, sample-and-hold) happens in [`Controller::sample`], called by the run loop at
//! each sampling instant; the continuous part is [`Controller::command`], which a plant may
//! call at any time inside a step (a kinematic plant calls it at every integrator stage, a
//! sampled plant once per control period).

pub mod dilation;
pub mod lqr;
pub mod path;
pub mod polynomial;
pub mod pseudolinear;
pub mod rig_drive;
pub mod shift;
pub mod sordalen;
pub mod time_scaling;
pub mod topp;

use crate::config::{Command, Configuration};
use crate::model::chained::DomainError;
use thiserror::Error;

/// Why a controller cannot produce a command.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    /// The measured configuration left the chained-form chart.
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// The law cannot be planned from this start (e.g. φ(T) = φ(0) makes M singular).
    #[error("cannot plan: {0}")]
    Plan(String),
}

/// A feedback or open-loop law for the manipulator.
pub trait Controller {
    /// Short name of the law, for summaries.
    fn name(&self) -> &'static str;

    /// The discrete part of the law at a sampling instant t [s] with encoder reading `y`.
    fn sample(&mut self, t: f64, y: &Configuration) -> Result<(), ControlError>;

    /// The command at time t [s] for reading `y`, with the discrete state held.
    fn command(&self, t: f64, y: &Configuration) -> Result<Command, ControlError>;

    /// End time of the law's plan [s], if it has one (known after the first sample).
    fn horizon(&self) -> Option<f64> {
        None
    }

    /// The constant time-scale factor S_f of (35), for a uniformly time-scaled plan.
    fn time_scale_factor(&self) -> Option<f64> {
        None
    }

    /// What a limit-aware plan predicted of itself (after the first sample).
    fn plan_report(&self) -> Option<topp::PlanReport> {
        None
    }

    /// The next instant, on the law's own clock, at which its held state changes and its
    /// command may jump (a sampling instant, the end of a phase) [s].
    fn next_event(&self) -> Option<f64> {
        None
    }

    /// The law's own clock at the last sample [s], for a law that runs slower than simulated
    /// time ([`dilation::Dilated`]); `None`: the law's time is simulated time.
    fn clock(&self) -> Option<f64> {
        None
    }

    /// Where the law's own clock ends the run [s] (a dilated law).
    fn clock_end(&self) -> Option<f64> {
        None
    }

    /// What a time-dilated law did with its clock.
    fn dilation_report(&self) -> Option<dilation::DilationReport> {
        None
    }
}
