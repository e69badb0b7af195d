//! Parameters of the dynamic plant (the model: constant during a run). Defaults are the paper's
//! prototype (Section IV): ball 19 mm, wheels 10 mm with crowned rims, SUJ2, μ = 0.1.

use nhsim_contact::{Material, RimProfile};

/// One nonholonomic gear: ball, five wheels, two cantilever springs.
#[derive(Debug, Clone, PartialEq)]
pub struct GearParams {
    /// Ball radius R [m].
    pub ball_radius_m: f64,
    /// Radius of every wheel (IW, OW₁, OW₂, SW₁, SW₂) [m].
    pub wheel_radius_m: f64,
    /// Rim profile of every wheel.
    pub rim: RimProfile,
    /// Wheel width [m] (mass and inertia only).
    pub wheel_width_m: f64,
    /// Stiffness of each cantilever spring [N/m].
    pub spring_stiffness_n_per_m: f64,
    /// The springs' preload, as the user set it: by force or by spacer (Fig. 5).
    pub preload: Preload,
    /// Mass of the spring tip carrying a support wheel [kg].
    pub spring_tip_mass_kg: f64,
    /// Viscous damping of each spring [N·s/m].
    pub spring_damping_n_s_per_m: f64,
}

impl GearParams {
    /// The prototype gear with a spring preload of `preload_n` [N] (spring 1e5 N/m).
    pub fn prototype(preload_n: f64) -> Self {
        let k = 1e5;
        Self {
            ball_radius_m: 0.019,
            wheel_radius_m: 0.010,
            rim: RimProfile::Crowned {
                crown_radius_m: 0.010,
            },
            wheel_width_m: 0.006,
            spring_stiffness_n_per_m: k,
            preload: Preload::Force(preload_n),
            spring_tip_mass_kg: 0.004,
            spring_damping_n_s_per_m: 5.0,
        }
    }
}

/// How a cantilever spring is preloaded: a spacer of thickness δ compresses it by δ, so its
/// preload is F = k δ (Fig. 5). Either may be given; the model resolves the other once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Preload {
    /// The preload force F [N].
    Force(f64),
    /// The spacer thickness δ [m].
    Spacer(f64),
}

impl Preload {
    /// (δ [m], F [N]) for a spring of stiffness k [N/m].
    pub fn resolve(self, k: f64) -> (f64, f64) {
        match self {
            Preload::Force(f) => (f / k, f),
            Preload::Spacer(d) => (d, k * d),
        }
    }
}

/// Contact law parameters shared by every ball–wheel contact.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactParams {
    /// Material of balls and wheels.
    pub material: Material,
    /// Coulomb friction coefficient μ.
    pub mu: f64,
    /// Hunt–Crossley damping c [s/m].
    pub hunt_crossley_s_per_m: f64,
    /// Bristle damping time τ_d [s].
    pub bristle_damping_s: f64,
    /// Creepage above which a sliding contact counts as in gross slip: slip speed >
    /// max(this × rolling speed, 1 mm/s). Spin alone saturates the friction budget of the
    /// equator wheels while their translational creep stays ~1e-4, so "budget exhausted" is
    /// not by itself slip that costs transmission accuracy.
    pub gross_slip_creepage: f64,
    /// Kalker's C₁₁, C₂₂, C₂₃, C₃₃ given by the user in place of the table's for the patch
    /// (`None`: the table's).
    pub creep_override: [Option<f64>; 4],
    /// Which law gives the tangential traction.
    pub traction: TractionModel,
}

/// The tangential traction law of the plant's contacts (the normal law is the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TractionModel {
    /// The closed-form bristle law of [`nhsim_contact::traction`]: one elastic state per
    /// contact, about 0.2 µs a step.
    #[default]
    ClosedForm,
    /// Kalker's simplified theory in time ([`nhsim_contact::brush`]): FASTSIM's steady state,
    /// a traction per element of a grid of `strips` × `elements` over the patch (64 × 64 by
    /// default, [`nhsim_contact::brush::BrushLaw::DEFAULT_GRID`]: about 40 µs a step).
    Brush {
        /// Strips across the patch (1 to [`nhsim_contact::brush::MAX_STRIPS`]).
        strips: usize,
        /// Elements along each strip.
        elements: usize,
    },
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            material: Material::suj2(),
            mu: 0.1,
            hunt_crossley_s_per_m: 0.5,
            bristle_damping_s: 2e-6,
            gross_slip_creepage: 0.01,
            creep_override: [None; 4],
            traction: TractionModel::ClosedForm,
        }
    }
}

/// A transmission shaft between gears: torsional stiffness, damping and backlash.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftParams {
    /// Torsional stiffness [N·m/rad] (at the output).
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping [N·m·s/rad].
    pub damping_n_m_s_per_rad: f64,
    /// Total backlash [rad] (dead zone of the twist).
    pub backlash_rad: f64,
}

impl Default for ShaftParams {
    /// Stiff and without backlash.
    fn default() -> Self {
        Self {
            stiffness_n_m_per_rad: 20.0,
            damping_n_m_s_per_rad: 2e-3,
            backlash_rad: 0.0,
        }
    }
}

/// A base motor as a velocity servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorParams {
    /// Torque limit [N·m].
    pub torque_limit_n_m: f64,
    /// Speed limit [rad/s] (commands are clamped to it).
    pub speed_limit_radps: f64,
    /// Velocity-servo gain [N·m·s/rad] (rapier's implicit motor damping).
    pub gain_n_m_s_per_rad: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self {
            torque_limit_n_m: 2.0,
            speed_limit_radps: 10.0,
            gain_n_m_s_per_rad: 50.0,
        }
    }
}

/// Encoder model.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EncoderParams {
    /// Resolution [rad per count]; 0 for ideal.
    pub resolution_rad: f64,
    /// Standard deviation of additive Gaussian noise [rad]; 0 for none.
    pub noise_rad: f64,
    /// Seed of the noise generator (runs are deterministic).
    pub seed: u64,
}

/// A link of the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkParams {
    /// Distance from this link's joint to the next [m].
    pub length_m: f64,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Moment of inertia about the joint axis through its centre of mass [kg·m²].
    pub inertia_kg_m2: f64,
}

impl Default for LinkParams {
    fn default() -> Self {
        Self {
            length_m: 0.12,
            mass_kg: 0.3,
            inertia_kg_m2: 0.3 * 0.12 * 0.12 / 12.0,
        }
    }
}

/// The test rig of one gear on a fixed frame (`gear/rig`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigParams {
    /// Fixed angle α between IW and OW₁ axes [rad].
    pub alpha_rad: f64,
    /// Input-wheel speed ρ [rad/s] (sign: direction of rotation).
    pub input_speed_radps: f64,
    /// Load torque on OW₁ opposing its rotation [N·m].
    pub load_torque_n_m: f64,
    /// Time over which ρ and the load ramp up from 0 [s].
    pub ramp_s: f64,
}

/// How the dynamic plant is integrated (the physics is the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Reduced coordinates throughout (gears, shafts, motors and the planar link chain),
    /// backward Euler with Newton iterations at `implicit_dt_s` ([`super::ImplicitPlant`]).
    #[default]
    Implicit,
    /// Every body in rapier at one explicit time step `dt_s`: the reference
    /// ([`super::DynamicPlant`]).
    Exact,
}

/// The most substeps a step whose joint rates jump is taken again in
/// ([`DynamicParams::joint_rate_jump_radps`]).
pub const MAX_JUMP_SUBSTEPS: usize = 1000;

/// Everything the dynamic plant needs.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicParams {
    /// Time step of the reference integrator [`Integrator::Exact`] [s].
    pub dt_s: f64,
    /// Time step [s] of [`Integrator::Implicit`].
    pub implicit_dt_s: f64,
    /// [`Integrator::Implicit`]: a step is accepted when every contact force is within this
    /// fraction of its friction budget of its linear prediction.
    pub newton_tolerance: f64,
    /// [`Integrator::Implicit`]: a step that follows a converged step of the same length
    /// starts its Newton iterations from the linear model that step was accepted with
    /// (false: from the law evaluated afresh at the step's start).
    pub newton_warm_start: bool,
    /// [`Integrator::Implicit`]: when a solve misses the tolerance, try one iteration on that
    /// solve's factorisation (a chord iteration on the contacts' force residual) before
    /// assembling and factorising again; it is kept only if it meets the tolerance (false:
    /// assemble and factorise at every iteration).
    pub newton_chord: bool,
    /// [`Integrator::Implicit`]: a warm step (see `newton_warm_start`) first solves its linear
    /// model on the factorisation of an earlier step of the same length, refined by up to
    /// three residual iterations on the system as this step assembles it (matrix–vector
    /// products, no factorisation); the law is evaluated there with the usual acceptance test,
    /// and a miss (or a refinement that does not settle) falls back to assembling and
    /// factorising (false: assemble and factorise at every step's first solve).
    pub newton_reuse: bool,
    /// [`Integrator::Implicit`]: a step in which a contact slips grossly, or Newton stops
    /// short, is taken again in this many substeps (1: never).
    pub slip_substeps: usize,
    /// [`Integrator::Implicit`]: the largest change of a joint's rate a step may take
    /// [rad/s]. Backward Euler's position error over a step, against the trapezoidal rule, is
    /// (dt/2)|Δq̇|: first order in dt where the rate jumps within a step. A step that changes
    /// a joint's rate by more than this is taken again in ⌈|Δq̇|/Δ⌉ substeps (at most
    /// [`MAX_JUMP_SUBSTEPS`]), which leaves (Δ/2) of position error per second of the jump
    /// whatever the step. Smooth motion never asks for it; a start from rest against a
    /// velocity command, with a motor at its torque limit for a millisecond, does
    /// (docs/dynamic-plant.md).
    pub joint_rate_jump_radps: f64,
    /// [`Integrator::Exact`]: rapier's PGS iterations per step (`num_internal_pgs_iterations`).
    pub exact_pgs_iterations: usize,
    /// The integrator.
    pub integrator: Integrator,
    /// Controller period [s] (commands held in between).
    pub control_period_s: f64,
    /// Gravity along −z [m/s²] (the joint axes are vertical, as on the planar prototype).
    pub gravity_mps2: f64,
    /// The gear, the same at every joint.
    pub gear: GearParams,
    /// The contact law.
    pub contact: ContactParams,
    /// η₁,ⱼ, j = 2…n−1 (OW₁ of gear j−1 → IW of gear j).
    pub eta1: Vec<f64>,
    /// η₂,ᵢ, i = 2…n−1 (OW₂ of gear i−1 → joint i).
    pub eta2: Vec<f64>,
    /// Both kinds of shaft.
    pub shaft: ShaftParams,
    /// Links 1…n−1.
    pub links: Vec<LinkParams>,
    /// Joint-1 motor (u₁).
    pub joint_motor: MotorParams,
    /// Input-wheel motor (u₂).
    pub wheel_motor: MotorParams,
    /// Encoders.
    pub encoders: EncoderParams,
    /// Present for the one-gear test rig instead of an arm.
    pub rig: Option<RigParams>,
    /// Safety factor on the shear strength for `shear_exceeded`.
    pub safety_factor: f64,
}

impl DynamicParams {
    /// The transmission ratios for gear constants k₂…kₙ with equal wheel radii:
    /// η₁ = 1 except η₁,ₙ₋₁ = kₙ, η₂,ᵢ = kᵢ (so (11) gives back k; docs/paper-notes.md, note 10).
    pub fn ratios_for(k: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let m = k.len();
        let mut eta1 = vec![1.0; m - 1];
        eta1[m - 2] = k[m - 1];
        let eta2 = k[..m - 1].to_vec();
        (eta1, eta2)
    }

    /// The prototype arm for gear constants k (one entry per joint) at preload `preload_n`.
    pub fn prototype_arm(k: &[f64], preload_n: f64) -> Self {
        let (eta1, eta2) = Self::ratios_for(k);
        Self {
            dt_s: 1e-5,
            implicit_dt_s: 1e-3,
            newton_tolerance: 1e-3,
            newton_warm_start: true,
            newton_chord: true,
            newton_reuse: true,
            slip_substeps: 5,
            joint_rate_jump_radps: 0.01,
            exact_pgs_iterations: 16,
            integrator: Integrator::Implicit,
            control_period_s: 1e-3,
            gravity_mps2: 9.81,
            gear: GearParams::prototype(preload_n),
            contact: ContactParams::default(),
            eta1,
            eta2,
            shaft: ShaftParams::default(),
            links: vec![LinkParams::default(); k.len()],
            joint_motor: MotorParams::default(),
            wheel_motor: MotorParams::default(),
            encoders: EncoderParams::default(),
            rig: None,
            safety_factor: 1.0,
        }
    }

    /// The one-gear rig.
    pub fn prototype_rig(rig: RigParams, preload_n: f64) -> Self {
        let mut p = Self::prototype_arm(&[1.0, 1.0], preload_n);
        p.links.truncate(1);
        p.eta1.clear();
        p.eta2.clear();
        p.rig = Some(rig);
        p
    }

    /// The time step the integrator runs at [s].
    pub fn step_s(&self) -> f64 {
        match self.integrator {
            Integrator::Implicit => self.implicit_dt_s,
            _ => self.dt_s,
        }
    }

    /// Number of joints (gears).
    pub fn joints(&self) -> usize {
        self.links.len()
    }
}
