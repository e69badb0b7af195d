//! The plant interface: what any model of the manipulator (kinematic or dynamic) offers the run
//! loop. A plant owns its state; the run loop only reads encoders and asks for steps.

pub mod dynamic;
pub mod kinematic;

use crate::config::{Command, Configuration};
use crate::control::Controller;
use crate::run::columns::TraceColumn;
use crate::run::report::DynamicReport;
use crate::run::visual::{BodyPose, BodyVisual, ContactVisual, ShaftVisual};
use crate::SimError;

/// A model of the manipulator that can be stepped under a controller.
pub trait Plant {
    /// Short name ("kinematic", "dynamic").
    fn name(&self) -> &'static str;

    /// Current simulated time [s].
    fn time(&self) -> f64;

    /// The true configuration now: θᵢ and φ [rad] (what traces and metrics report).
    fn configuration(&self) -> Configuration;

    /// What the encoders read now: the one reading the controller gets, for its discrete part
    /// ([`Controller::sample`]) and its commands alike. Ideal encoders read the configuration;
    /// a sampled plant reads once per control period (with resolution and noise) and holds
    /// that reading until the next.
    fn measure(&mut self) -> Configuration {
        self.configuration()
    }

    /// Advances the plant by `dt` [s] under `controller`. The plant decides when to ask the
    /// controller for a command inside the step; it returns the command applied at the start.
    fn step(&mut self, dt: f64, controller: &dyn Controller) -> Result<Command, SimError>;

    /// Plant-specific trace columns (after `t, θ…, φ, u1, u2`).
    fn trace_columns(&self) -> Vec<TraceColumn> {
        Vec::new()
    }

    /// Values of [`Plant::trace_columns`] for the last step.
    fn trace_values(&self) -> &[f64] {
        &[]
    }

    /// Contact, motor and limit statistics, for plants that have them.
    fn dynamic_report(&self) -> Option<DynamicReport> {
        None
    }

    /// The bodies a viewer should draw (constant over a run).
    fn visual_bodies(&self) -> Vec<BodyVisual> {
        Vec::new()
    }

    /// World poses of [`Plant::visual_bodies`], in the same order, into `out`.
    fn visual_poses(&self, _out: &mut Vec<BodyPose>) {}

    /// The contacts of the last step, into `out`.
    fn visual_contacts(&self, _out: &mut Vec<ContactVisual>) {}

    /// The transmission shafts, into `out`.
    fn visual_shafts(&self, _out: &mut Vec<ShaftVisual>) {}

    /// Shear strength of the contact material [Pa], for plants with contacts.
    fn shear_strength_pa(&self) -> Option<f64> {
        None
    }
}
