//! The scene file format (TOML), as serde types. Every table rejects unknown keys. Units are in
//! the key names: `_m`, `_s`, `_rad`, `_radps`, `_deg` (degrees only for user-facing angles).

use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// One line saying what the scene is.
    pub description: String,
    /// The manipulator and its initial state (not for a `[rig]` scene).
    pub manipulator: Option<ManipulatorSpec>,
    /// Where to steer it (not for a `[rig]` scene).
    pub target: Option<TargetSpec>,
    /// Time step, run length, plant.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// The control law: exactly one of the sub-tables (not for a `[rig]` scene).
    pub controller: Option<ControllerSpec>,
    /// The one-gear test rig instead of an arm (dynamic plant only).
    pub rig: Option<RigSpec>,
    /// Parameters of the dynamic plant (defaults: the paper's prototype).
    #[serde(default)]
    pub dynamic: DynamicSpec,
    /// Metrics to check with `nhsim check`.
    #[serde(default)]
    pub expect: BTreeMap<String, ExpectSpec>,
    /// Material of balls and wheels (default SUJ2 bearing steel).
    pub material: Option<nhsim_contact::Material>,
}

/// `[manipulator]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManipulatorSpec {
    /// Gear constants k₂…kₙ, one per joint (give this or `gear_train`).
    pub k: Option<Vec<f64>>,
    /// Wheel radii and transmission ratios, from which (11) computes k.
    pub gear_train: Option<GearTrainSpec>,
    /// Initial joint angles θ(0) [deg], one per joint.
    pub theta0_deg: Vec<f64>,
    /// Initial φ [rad].
    #[serde(default)]
    pub phi0_rad: f64,
}

/// `[manipulator.gear_train]`: the quantities of (11).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearTrainSpec {
    /// r_{I,j}, j = 1…n−1 [m].
    pub r_in_m: Vec<f64>,
    /// r_{O,j}, j = 1…n−1 [m].
    pub r_out_m: Vec<f64>,
    /// η_{1,j}, j = 2…n−1.
    pub eta1: Vec<f64>,
    /// η_{2,i}, i = 2…n−1.
    pub eta2: Vec<f64>,
}

/// `[target]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Desired joint angles θ_d [deg].
    pub theta_deg: Vec<f64>,
    /// Desired (polynomial: final) φ [rad].
    #[serde(default)]
    pub phi_rad: f64,
}

/// Which plant runs the scene.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The kinematic model (8)–(10).
    #[default]
    Kinematic,
    /// The rigid-body plant with Hertz contacts.
    Dynamic,
}

impl PlantKind {
    /// The name used in summaries and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Kinematic => "kinematic",
            PlantKind::Dynamic => "dynamic",
        }
    }
}

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Time step [s] (default 1e-3).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Run length [s]; absent: the controller's horizon (the planned, possibly time-scaled, T).
    pub duration_s: Option<f64>,
    /// Plant (default kinematic; a rig scene is always dynamic).
    pub plant: Option<PlantKind>,
}

fn default_dt() -> f64 {
    1e-3
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            dt_s: default_dt(),
            duration_s: None,
            plant: None,
        }
    }
}

/// `[controller.<law>]`: exactly one law.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Time-polynomial open loop (33)–(34).
    Polynomial(PolynomialSpec),
    /// Sørdalen's feedback (39)–(44).
    Sordalen(SordalenSpec),
    /// Pseudolinearization (45)–(48).
    Pseudolinear(PseudolinearSpec),
}

/// `[controller.polynomial]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialSpec {
    /// Steering time T before time scaling [s].
    pub duration_s: f64,
    /// Optional time scaling to a limit on |u₁|.
    pub time_scaling: Option<TimeScalingSpec>,
}

/// Reading of the time scaling (35)–(37).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ScalingMode {
    /// One constant factor for the whole run.
    Uniform,
    /// Slow down only where |u₁| would exceed the limit.
    Saturating,
    /// Re-time the path to the fastest rest-to-rest motion that keeps every contact's
    /// traction and every motor's torque and speed within `margin` of its capacity.
    Limits,
}

/// `time_scaling = { mode, u1_max_radps }` (uniform, saturating) or
/// `time_scaling = { mode = "limits", margin }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeScalingSpec {
    /// Which reading.
    pub mode: ScalingMode,
    /// Limit on |u₁| [rad/s] (uniform and saturating).
    pub u1_max_radps: Option<f64>,
    /// Fraction of each capacity the motion may use, in (0, 1] (limits; default
    /// [`DEFAULT_MARGIN`]).
    pub margin: Option<f64>,
    /// Length of the moving average that shapes the re-timed motion [s] (limits; default: the
    /// period of the arm's slowest passive-joint mode).
    pub shaping_s: Option<f64>,
}

/// The fraction of each capacity a limit-aware motion may use unless the scene says otherwise.
pub const DEFAULT_MARGIN: f64 = 0.8;

/// `time_dilation = { margin, update_s }` on a feedback law: run the law on a clock slowed so
/// that every contact's traction and every motor's torque and speed stay within `margin` of
/// its capacity.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeDilationSpec {
    /// Fraction of each capacity the motion may use, in (0, 1] (default [`DEFAULT_MARGIN`]).
    pub margin: Option<f64>,
    /// How often the dilation factor is chosen [s of simulated time], in [1e-3, 1] (default
    /// [`DEFAULT_DILATION_UPDATE_S`]).
    pub update_s: Option<f64>,
}

/// How often a time-dilated law's factor is chosen unless the scene says otherwise [s].
pub const DEFAULT_DILATION_UPDATE_S: f64 = 0.02;

/// `[controller.sordalen]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SordalenSpec {
    /// Period T [s].
    pub period_s: f64,
    /// λ₂…λₙ.
    pub lambda: Vec<f64>,
    /// κ of (42).
    pub kappa: f64,
    /// Saturation K of (41) [rad/s].
    pub gamma_max: f64,
    /// Optional: run the law on a clock dilated to the mechanism's limits.
    pub time_dilation: Option<TimeDilationSpec>,
}

/// `[controller.pseudolinear]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PseudolinearSpec {
    /// v₁ = a₀ [rad/s].
    pub a0_radps: f64,
    /// Feedback gains g₁…g_{n−1} (give this or `lqr`).
    pub gains: Option<Vec<f64>>,
    /// LQR design of the gains.
    pub lqr: Option<LqrSpec>,
    /// Optional: run the law on a clock dilated to the mechanism's limits.
    pub time_dilation: Option<TimeDilationSpec>,
}

/// `lqr = { q_diag, r }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqrSpec {
    /// Diagonal of Q (n − 1 values ≥ 0).
    pub q_diag: Vec<f64>,
    /// R > 0.
    pub r: f64,
}

/// One `[expect]` entry: `{ value, tol }`, `{ max }` or `{ min }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectSpec {
    /// Expected value (with `tol`).
    pub value: Option<f64>,
    /// Allowed |metric − value|.
    pub tol: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// Lower bound.
    pub min: Option<f64>,
}

/// `[rig]`: one gear on a fixed frame.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// Fixed angle α between IW and OW₁ [deg].
    pub alpha_deg: f64,
    /// Input-wheel speed ρ [rad/s]; its sign is the direction of rotation.
    pub input_speed_radps: f64,
    /// Load torque on OW₁ [N·m]: constant, against its forward rotation (an active load, like a
    /// weight: if the gear cannot carry it, it turns the wheel backwards).
    #[serde(default)]
    pub load_torque_n_m: f64,
    /// Ramp-up time of ρ [s].
    #[serde(default = "default_ramp")]
    pub ramp_s: f64,
    /// Run length [s].
    pub duration_s: f64,
}

fn default_ramp() -> f64 {
    0.02
}

/// `[dynamic] integrator`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Every body in rapier at one time step (the reference).
    Exact,
    /// Reduced coordinates throughout, backward Euler at `implicit_dt_s` (fastest).
    Implicit,
}

/// `[dynamic] traction_law`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TractionLawSpec {
    /// The closed-form bristle law (fast; within 0.10 μN of FASTSIM on crowned rims).
    ClosedForm,
    /// Kalker's simplified theory in time: FASTSIM's steady state at every contact (about 200
    /// times the closed form's cost per contact).
    Brush,
}

/// `[dynamic]`: the rigid-body plant. Every key is optional; defaults are the prototype's.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicSpec {
    /// Time step of the `exact` integrator [s] (default 1e-5: its explicit limit at physical
    /// SUJ2 stiffness is ≈ 1.5e-5 s).
    pub dt_s: Option<f64>,
    /// `implicit` (the default: reduced coordinates, backward Euler at `implicit_dt_s`) or
    /// `exact` (every body in rapier at `dt_s`: the reference, 20–100× slower).
    pub integrator: Option<IntegratorSpec>,
    /// Time step of the implicit integrator [s] (default 1e-3, the control period's default; at
    /// most the control period).
    pub implicit_dt_s: Option<f64>,
    /// Newton tolerance of the implicit integrator, as a fraction of each contact's friction
    /// budget (default 1e-3).
    pub newton_tolerance: Option<f64>,
    /// Start each step's Newton iterations from the linear model the last step was accepted
    /// with (default true; false: linearise afresh at the step's start, one law evaluation
    /// more per contact and step, for comparison).
    pub newton_warm_start: Option<bool>,
    /// When a Newton solve misses the tolerance, try one iteration on that solve's
    /// factorisation (a chord iteration), kept only if it meets the tolerance (default true;
    /// false: assemble and factorise the system at every iteration, for comparison).
    pub newton_chord: Option<bool>,
    /// Start a warm step's first solve on an earlier step's factorisation, refined against
    /// this step's system by residual iterations (default true; false: assemble and factorise
    /// at every step's first solve, for comparison).
    pub newton_reuse: Option<bool>,
    /// Substeps of an implicit step in which a contact slips grossly or Newton stops short
    /// (a whole number, default 5; 1: never).
    pub slip_substeps: Option<f64>,
    /// The largest change of a joint's rate an implicit step may take [rad/s] (default 0.01):
    /// a step that changes one by more is taken again in substeps that each change it by about
    /// this much (an abrupt start; smooth motion never asks for it).
    pub joint_rate_jump_radps: Option<f64>,
    /// Rapier PGS iterations per step of the exact integrator (a whole number, default 16:
    /// an arm's joints need about that many to converge; one moves expA's final angles by 0.1°).
    pub exact_pgs_iterations: Option<f64>,
    /// Controller period [s] (default 1e-3).
    pub control_period_s: Option<f64>,
    /// Interval between trace rows [s] (default 1e-3).
    pub trace_interval_s: Option<f64>,
    /// Gravity along −z [m/s²] (default 9.81).
    pub gravity_mps2: Option<f64>,
    /// Ball radius [m] (default 0.019).
    pub ball_radius_m: Option<f64>,
    /// Wheel radius [m] (default 0.010).
    pub wheel_radius_m: Option<f64>,
    /// Crown radius of the rims [m] (default: the wheel radius).
    pub crown_radius_m: Option<f64>,
    /// Flat (cylindrical) rims instead of crowned ones.
    #[serde(default)]
    pub flat_rim: bool,
    /// Wheel width [m] (default 0.006).
    pub wheel_width_m: Option<f64>,
    /// Cantilever spring stiffness [N/m] (default 1e5).
    pub spring_stiffness_n_per_m: Option<f64>,
    /// Spring preload F = k δ_spacer [N] (give this or `spacer_mm`; default 50).
    pub preload_n: Option<f64>,
    /// Spacer thickness δ [mm].
    pub spacer_mm: Option<f64>,
    /// Friction coefficient μ (default 0.1).
    pub mu: Option<f64>,
    /// Creepage (slip speed / rolling speed) above which a sliding contact counts as gross
    /// slip (default 0.01).
    pub gross_slip_creepage: Option<f64>,
    /// The contacts' tangential traction law: `closed_form` or `brush` (default: `brush` on a
    /// rig with flat rims, `closed_form` otherwise).
    pub traction_law: Option<TractionLawSpec>,
    /// The brush's strips across the patch (a whole number, 2 to 128; default 64).
    pub brush_strips: Option<f64>,
    /// The brush's elements along each strip (a whole number, 2 to 512; default 64).
    pub brush_elements: Option<f64>,
    /// Kalker's longitudinal creep coefficient C₁₁, in (0, 100) (default: Kalker's table for
    /// the contacts' patch and material).
    pub creep_c11: Option<f64>,
    /// Lateral C₂₂, in (0, 100) (default: the table).
    pub creep_c22: Option<f64>,
    /// Lateral–spin C₂₃, in (0, 100) (default: the table).
    pub creep_c23: Option<f64>,
    /// Spin C₃₃, in (0, 100) (default: the table's circle value carried to the patch).
    pub creep_c33: Option<f64>,
    /// Shaft torsional stiffness [N·m/rad] (default 20).
    pub shaft_stiffness_n_m_per_rad: Option<f64>,
    /// Shaft damping [N·m·s/rad] (default 2e-3).
    pub shaft_damping_n_m_s_per_rad: Option<f64>,
    /// Shaft backlash [deg] (default 0).
    pub backlash_deg: Option<f64>,
    /// Link length [m] (default 0.12).
    pub link_length_m: Option<f64>,
    /// Link mass [kg] (default 0.3).
    pub link_mass_kg: Option<f64>,
    /// Motor torque limit [N·m] (default 2).
    pub motor_torque_limit_n_m: Option<f64>,
    /// Motor speed limit [rad/s] (default 10).
    pub motor_speed_limit_radps: Option<f64>,
    /// Encoder resolution [rad/count] (default ideal).
    pub encoder_resolution_rad: Option<f64>,
    /// Encoder noise standard deviation [rad] (default 0).
    pub encoder_noise_rad: Option<f64>,
    /// Safety factor on the shear strength (default 1).
    pub safety_factor: Option<f64>,
    /// Allow a preload above the allowable normal force (default false: it is an error).
    #[serde(default)]
    pub allow_overload: bool,
}
