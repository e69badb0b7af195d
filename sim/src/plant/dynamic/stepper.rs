//! The interface between the one dynamic plant ([`super::GearPlant`]) and its integrators: a
//! stepper advances the [`State`] by a time step given the motors' targets, and says where its
//! bodies are. Everything else — time, sampling, guards, statistics, traces, visuals — is the
//! plant's, written once. ([`super::exact::ExactStepper`]: every body in rapier;
//! [`super::implicit::ImplicitStepper`]: reduced coordinates, backward Euler with Newton.)

use super::model::GearModel;
use super::recorder::ContactOut;
use super::state::State;
use crate::run::visual::BodyPose;
use crate::SimError;

/// One step to take: the model, its length, and what the motors are told.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// The compiled model.
    pub model: &'a GearModel,
    /// Length of the step [s].
    pub dt: f64,
    /// Time at the start of the (outer) step [s]: the loads' clock.
    pub t: f64,
    /// The motors' speed targets (u₁, u₂) [rad/s], held since the last control instant.
    pub targets: (f64, f64),
    /// The targets were sampled at this step's start.
    pub fresh: bool,
}

/// What a step did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepOutput {
    /// Every contact's outcome, per gear.
    pub contacts: Vec<[ContactOut; 5]>,
    /// The torques the motors applied (joint 1, input wheel) [N·m].
    pub motor_torques: [f64; 2],
    /// Linear solves the step took (0 for a stepper that does not iterate).
    pub solves: u64,
    /// Of those, the ones on a system assembled and factorised afresh.
    pub factorisations: u64,
    /// The step met its tolerance (always, for a stepper that does not iterate).
    pub converged: bool,
}

impl StepOutput {
    /// Empty outcomes for `gears` gears.
    pub fn new(gears: usize) -> Self {
        Self {
            contacts: vec![[ContactOut::default(); 5]; gears],
            converged: true,
            ..Default::default()
        }
    }

    /// Whether some contact slipped grossly.
    pub fn any_gross(&self) -> bool {
        self.contacts.iter().flatten().any(|o| o.gross)
    }
}

/// What a step gives back: nothing, or why the simulation cannot go on.
pub type StepResult = Result<(), SimError>;

/// An integrator of the dynamic plant.
pub trait Stepper: Send {
    /// Takes `step` from `state` (leaving `state.t` to the plant), writing its outcome into
    /// `out`.
    fn step(
        &mut self,
        step: &Step,
        state: &mut State,
        out: &mut StepOutput,
    ) -> Result<(), SimError>;

    /// World poses of `model.bodies`, in order, into `out`.
    fn poses(&self, model: &GearModel, state: &State, out: &mut Vec<BodyPose>);

    /// Whether it iterates (its Newton statistics are reported).
    fn iterates(&self) -> bool;
}
