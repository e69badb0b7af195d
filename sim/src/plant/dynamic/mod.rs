//! The dynamic plant: the nonholonomic manipulator as rigid bodies whose every ball–wheel
//! contact force comes from [`nhsim_contact`]: Hertz normal force with Hunt–Crossley damping,
//! the bristle traction law with Kalker creep, spin and Coulomb's limit. Slip and the
//! normal-force and torque limits emerge from the dynamics; nothing is assumed.
//!
//! Two integrators of the same bodies ([`params::Integrator`], built by [`new_plant`]):
//! [`ImplicitPlant`] (the default: reduced coordinates, backward Euler at ≈ 5e-4 s, see
//! [`implicit`]) and [`DynamicPlant`] (the reference: every body in rapier3d-f64, explicit at
//! 1e-5 s), which the rest of this page describes.
//!
//! ## Bodies (per gear i, Fig. 2)
//! - the ball: a free body held only by its five contacts (no colliders: rapier's own contact
//!   must not act on these micrometre approaches, see docs/dynamic-plant.md);
//! - IW at the north pole, axis fixed to link i−1 (its x axis), on a revolute joint;
//! - SW₁ at the south pole, axis ∥ IW, on a cantilever-spring tip (prismatic along z) on link i−1;
//! - OW₁ (α = θᵢ) and OW₂ (α = θᵢ − 90°) on the equator, axes fixed to link i;
//! - SW₂ on the equator opposite both OWs, on a spring tip on link i (it loads each OW with its
//!   force/√2).
//!
//! The spring force is F = k(δ_spacer − s), s the tip's travel toward the ball from where it
//! would touch an undeformed, centred ball: the preload k·δ_spacer is set by the scene's spacer.
//!
//! ## Transmissions, motors, sensors
//! OW₂ᵢ → joint i+1 (ratio η₂) and OW₁ᵢ → IW_{i+1} (ratio η₁) are torsional shafts (stiffness,
//! damping, backlash) acting on the integrated relative angles. The base motors (joint 1: u₁;
//! IW₁: u₂) are rapier velocity motors with a torque limit, commands clamped to a speed limit;
//! their torque is read back from the motor impulse. Encoders integrate the relative angular
//! velocities (θᵢ of link i relative to link i−1 about z; φ of the last OW₁) and may quantise
//! and add seeded noise. The controller is sampled once per control period (zero-order hold).
//!
//! ## One step (fixed order)
//! contacts → springs → shafts → loads → motor targets → rapier step → encoders and statistics,
//! with a finiteness check naming the body on failure.

pub mod contact_model;
pub(crate) mod energy;
pub mod geometry;
pub(crate) mod implicit;
pub mod implicit_plant;
pub mod params;
mod reduced;
pub mod stats;

pub use implicit_plant::ImplicitPlant;

/// The dynamic plant with the integrator `p` names: [`ImplicitPlant`] or the reference
/// [`DynamicPlant`].
pub fn new_plant(
    p: params::DynamicParams,
    x0: &Configuration,
) -> Result<Box<dyn Plant + Send>, SimError> {
    Ok(match p.integrator {
        params::Integrator::Implicit => Box::new(ImplicitPlant::new(p, x0)?),
        params::Integrator::Exact => Box::new(DynamicPlant::new(p, x0)?),
    })
}

use crate::config::{Command, Configuration};
use crate::control::Controller;
use crate::plant::Plant;
use crate::run::visual::{BodyPose, BodyVisual, ContactVisual, ShaftVisual, Shape};
use crate::SimError;
use contact_model::GearContact;
use geometry::ball_on_wheel;
use nhsim_contact::traction::hunt_crossley;
use nhsim_contact::{BristleState, ContactKinematics, HertzContact, MaxShear, TractionLaw};
use params::DynamicParams;
use rapier3d_f64::math::{Rotation, Vector};
use rapier3d_f64::prelude::*;
use stats::{ContactStats, DynamicReport, GearStats, MotorStats, RigStats, CONTACT_NAMES};

/// Slowest slip that counts as gross slip [m/s]: below it a contact creeps, even when its
/// rolling speed is near zero (start-up, reversal).
pub const GROSS_SLIP_MIN_SPEED_MPS: f64 = 1e-3;

pub(crate) const IW: usize = 0;
pub(crate) const OW1: usize = 2;
pub(crate) const OW2: usize = 3;
pub(crate) const SW2: usize = 4;

#[derive(Debug, Clone)]
struct Wheel {
    body: RigidBodyHandle,
    /// Link whose frame measures the wheel's rotation and rolling (the tip's link for SWs).
    link: RigidBodyHandle,
    /// Integrated rotation relative to `link` about the axis [rad].
    angle: f64,
    state: BristleState,
}

#[derive(Debug, Clone)]
struct Spring {
    tip: RigidBodyHandle,
    link: RigidBodyHandle,
    /// Unit direction toward the ball, in the link's frame.
    dir_local: Vector,
    /// Tip position touching an undeformed centred ball, in the link's frame.
    rest_local: Vector,
}

#[derive(Debug, Clone)]
struct Gear {
    ball: RigidBodyHandle,
    /// The gear centre in the frame of link i−1 (the ball's nominal position).
    centre_local: Vector,
    /// The link carrying IW and SW₁.
    prev: RigidBodyHandle,
    wheels: [Wheel; 5],
    springs: [Spring; 2],
    stats: [ContactStats; 5],
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum ShaftOutput {
    /// Joint i+1: link `next` relative to link `prev` about z.
    Joint { index: usize },
    /// The next gear's input wheel.
    InputWheel { gear: usize },
}

#[derive(Debug, Clone)]
pub(crate) struct Shaft {
    pub input_gear: usize,
    pub input_wheel: usize,
    pub eta: f64,
    pub output: ShaftOutput,
    /// For viewers: `gear1_OW2_to_joint2`, `gear1_OW1_to_gear2_IW`.
    pub name: String,
}

impl Shaft {
    /// Makes `out` one named visual per shaft, once; afterwards only the end points change.
    pub(crate) fn name_visuals(shafts: &[Shaft], out: &mut Vec<ShaftVisual>) {
        if out.len() != shafts.len() {
            *out = shafts
                .iter()
                .map(|sh| ShaftVisual {
                    name: sh.name.clone(),
                    ..Default::default()
                })
                .collect();
        }
    }

    /// OW₂ᵢ → joint i+1 and OW₁ᵢ → IW_{i+1} for every gear but the last (none on the rig).
    pub(crate) fn all(p: &DynamicParams) -> Vec<Shaft> {
        let mut shafts = Vec::new();
        if p.rig.is_none() {
            for i in 0..p.joints() - 1 {
                shafts.push(Shaft {
                    input_gear: i,
                    input_wheel: OW2,
                    eta: p.eta2[i],
                    output: ShaftOutput::Joint { index: i + 1 },
                    name: format!("gear{}_OW2_to_joint{}", i + 1, i + 2),
                });
                shafts.push(Shaft {
                    input_gear: i,
                    input_wheel: OW1,
                    eta: p.eta1[i],
                    output: ShaftOutput::InputWheel { gear: i + 1 },
                    name: format!("gear{}_OW1_to_gear{}_IW", i + 1, i + 2),
                });
            }
        }
        shafts
    }
}

/// The contact model and constants every contact of a plant uses.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactShared {
    pub hertz: HertzContact,
    pub k_hertz: f64,
    pub tau_over_p0: f64,
    pub law: TractionLaw,
    pub c_hc: f64,
    pub gross: f64,
    pub rim: nhsim_contact::RimProfile,
    pub allowable_n: f64,
}

impl ContactShared {
    pub(crate) fn new(p: &DynamicParams) -> Self {
        let g = GearContact::new(p);
        Self {
            hertz: g.hertz,
            k_hertz: g.hertz.k_hertz(),
            tau_over_p0: g.shear.tau_over_p0,
            law: g.law,
            c_hc: p.contact.hunt_crossley_s_per_m,
            gross: p.contact.gross_slip_creepage,
            rim: p.gear.rim,
            allowable_n: g.allowable_n,
        }
    }
}

/// The controller sampled once per control period (zero-order hold), through the encoders'
/// resolution and seeded noise, with the commands clamped to the motors' speed limits.
#[derive(Debug, Clone)]
pub(crate) struct Sampler {
    next_control: f64,
    /// The last command, as the controller gave it.
    pub command: Command,
    rng: u64,
}

impl Sampler {
    pub(crate) fn new(seed: u64) -> Self {
        Self {
            next_control: 0.0,
            command: Command::default(),
            rng: seed ^ 0x9E37_79B9_7F4A_7C15,
        }
    }

    fn next_noise(&mut self) -> f64 {
        // xorshift64* → two uniforms → Box–Muller (deterministic for a seed).
        let mut u = || {
            self.rng ^= self.rng >> 12;
            self.rng ^= self.rng << 25;
            self.rng ^= self.rng >> 27;
            ((self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5)
                / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }

    fn read(&mut self, e: params::EncoderParams, v: f64) -> f64 {
        let mut y = v;
        if e.noise_rad > 0.0 {
            y += e.noise_rad * self.next_noise();
        }
        if e.resolution_rad > 0.0 {
            y = (y / e.resolution_rad).round() * e.resolution_rad;
        }
        y
    }

    /// At a control instant: the clamped speed targets (u₁, u₂) for the motors.
    pub(crate) fn sample(
        &mut self,
        t: f64,
        mut y: Configuration,
        ctrl: &dyn Controller,
        p: &DynamicParams,
        motors: &mut [MotorStats; 2],
    ) -> Result<Option<(f64, f64)>, SimError> {
        if t < self.next_control - 1e-12 {
            return Ok(None);
        }
        for i in 0..y.joints() {
            let v = self.read(p.encoders, y.theta()[i]);
            y.theta_mut()[i] = v;
        }
        y.phi = self.read(p.encoders, y.phi);
        self.command = ctrl
            .command(t, &y)
            .map_err(|source| SimError::Control { t, source })?;
        self.next_control += p.control_period_s;
        let clamp = |v: f64, lim: f64, st: &mut MotorStats| {
            st.commands += 1;
            if v.abs() > lim {
                st.clamped += 1;
            }
            v.clamp(-lim, lim)
        };
        let u1 = clamp(
            self.command.u1,
            p.joint_motor.speed_limit_radps,
            &mut motors[0],
        );
        let u2 = clamp(
            self.command.u2,
            p.wheel_motor.speed_limit_radps,
            &mut motors[1],
        );
        Ok(Some((u1, u2)))
    }
}

/// The bodies of one gear, by whatever handle a plant uses.
pub(crate) struct GearBodies<T> {
    pub ball: T,
    pub wheels: [T; 5],
    pub tips: [T; 2],
}

/// The plant's extra trace columns for `gears` gears (see [`Plant::trace_columns`]).
pub(crate) fn trace_columns(gears: usize) -> Vec<String> {
    let mut v = Vec::new();
    for g in 0..gears {
        for c in CONTACT_NAMES {
            v.push(format!("g{}_{c}_normal_n", g + 1));
            v.push(format!("g{}_{c}_slip_mps", g + 1));
        }
    }
    v.push("motor1_torque_nm".into());
    v.push("motor2_torque_nm".into());
    v
}

/// The summary report from per-contact and per-motor statistics.
pub(crate) fn finish_report(
    p: &DynamicParams,
    allowable_n: f64,
    stats: &[[ContactStats; 5]],
    motors: &[MotorStats; 2],
    rig: Option<RigStats>,
) -> DynamicReport {
    let mut gears = Vec::new();
    let mut r = DynamicReport {
        preload_n: p.gear.preload_n(),
        allowable_normal_force_n: allowable_n,
        safety_factor: p.safety_factor,
        min_shear_margin: f64::MAX,
        ..Default::default()
    };
    for (i, g) in stats.iter().enumerate() {
        let mut contacts = Vec::new();
        for (k, s) in g.iter().enumerate() {
            let mut s = s.clone();
            if k == OW1 || k == OW2 {
                r.max_transmitted_torque_n_m = r.max_transmitted_torque_n_m.max(s.max_torque_n_m);
            }
            s.finish();
            r.max_normal_force_n = r.max_normal_force_n.max(s.max_normal_force_n);
            r.max_tau_max_pa = r.max_tau_max_pa.max(s.max_tau_max_pa);
            r.min_shear_margin = r.min_shear_margin.min(s.min_shear_margin);
            r.max_slip_fraction = r.max_slip_fraction.max(s.slip_fraction);
            r.max_gross_slip_fraction = r.max_gross_slip_fraction.max(s.gross_slip_fraction);
            r.max_traction_ratio = r.max_traction_ratio.max(s.max_traction_ratio);
            contacts.push(s);
        }
        gears.push(GearStats {
            joint: i + 1,
            contacts,
        });
    }
    r.gears = gears;
    r.normal_force_exceeded = r.max_normal_force_n > allowable_n;
    r.shear_exceeded = r.min_shear_margin < p.safety_factor;
    r.motors = motors
        .iter()
        .map(|m| {
            let mut m = m.clone();
            m.torque_saturated_fraction = m.sat_steps as f64 / (m.steps.max(1)) as f64;
            m.speed_clamped_fraction = m.clamped as f64 / (m.commands.max(1)) as f64;
            m
        })
        .collect();
    r.torque_saturated = r.motors.iter().any(|m| m.sat_steps > 0 || m.clamped > 0);
    r.rig = rig.map(|mut rg| {
        if rg.iw_angle != 0.0 {
            rg.ratio = rg.ow_angle / rg.iw_angle;
            rg.ratio_error = rg.ratio / rg.ideal_ratio - 1.0;
        }
        if rg.samples > 0 {
            rg.friction_limit_torque_n_m =
                p.contact.mu * rg.normal_sum / rg.samples as f64 * p.gear.wheel_radius_m;
        }
        rg
    });
    r
}

/// The links: a fixed base and one body per link on revolute joints about z (joint 1 with the
/// u₁ velocity motor); all fixed on the rig. `carried(i)` adds mass to link i (0: the base).
/// Returns the world, the handles, each link's origin and heading, and the joint motor.
#[allow(clippy::type_complexity)]
pub(crate) fn build_links(
    p: &DynamicParams,
    theta0: &[f64],
    carried: &dyn Fn(usize) -> MassProperties,
) -> (
    PhysicsWorld,
    Vec<RigidBodyHandle>,
    Vec<Vector>,
    Vec<f64>,
    Option<ImpulseJointHandle>,
) {
    let m = p.joints();
    let rig = p.rig;
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -p.gravity_mps2),
        ..Default::default()
    };
    world.integration_parameters.dt = p.dt_s;
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.num_internal_pgs_iterations = p.exact_pgs_iterations;
    let bodies = &mut world.bodies;
    let mut links = vec![bodies.insert(RigidBodyBuilder::fixed())];
    let mut origins = vec![Vector::ZERO];
    let mut headings = vec![0.0];
    for i in 0..m {
        let heading = headings[i] + theta0[i];
        let origin = if i == 0 {
            Vector::ZERO
        } else {
            origins[i] + rot_z(headings[i]) * Vector::new(p.links[i - 1].length_m, 0.0, 0.0)
        };
        let lp = p.links[i];
        let b = if rig.is_some() {
            RigidBodyBuilder::fixed()
        } else {
            let own = MassProperties::new(
                Vector::new(0.5 * lp.length_m, 0.0, 0.0),
                lp.mass_kg,
                Vector::new(lp.inertia_kg_m2 * 0.1, lp.inertia_kg_m2, lp.inertia_kg_m2),
            );
            RigidBodyBuilder::dynamic().additional_mass_properties(own + carried(i + 1))
        };
        let h = bodies.insert(
            b.translation(origin)
                .rotation(Vector::new(0.0, 0.0, heading))
                .can_sleep(false),
        );
        links.push(h);
        origins.push(origin);
        headings.push(heading);
    }
    // Revolute joints between links (about z through each gear centre).
    let mut joint_motor = None;
    if rig.is_none() {
        for i in 0..m {
            let anchor1 = if i == 0 {
                Vector::ZERO
            } else {
                Vector::new(p.links[i - 1].length_m, 0.0, 0.0)
            };
            // No limits, so the joint needs no reference angle: θᵢ(0) is in the bodies' poses.
            let mut jb = RevoluteJointBuilder::new(Vector::Z)
                .local_anchor1(anchor1)
                .local_anchor2(Vector::ZERO);
            if i == 0 {
                jb = jb
                    .motor_model(MotorModel::ForceBased)
                    .motor_velocity(0.0, p.joint_motor.gain_n_m_s_per_rad)
                    .motor_max_force(p.joint_motor.torque_limit_n_m);
            }
            let h = world
                .impulse_joints
                .insert(links[i], links[i + 1], jb, true);
            if i == 0 {
                joint_motor = Some(h);
            }
        }
    }
    (world, links, origins, headings, joint_motor)
}

/// The manipulator (or the one-gear rig) as rigid bodies with Hertz contacts.
pub struct DynamicPlant {
    p: DynamicParams,
    world: PhysicsWorld,
    links: Vec<RigidBodyHandle>,
    gears: Vec<Gear>,
    shafts: Vec<Shaft>,
    joint_motor: Option<ImpulseJointHandle>,
    wheel_motor: ImpulseJointHandle,
    /// Integrated joint angles θ₁…θ_{n−1} [rad].
    theta: Vec<f64>,
    theta0: Vec<f64>,
    /// φ(0) [rad]: the φ encoder's offset.
    phi0: f64,
    t: f64,
    sampler: Sampler,
    hertz: HertzContact,
    k_hertz: f64,
    shear: MaxShear,
    law: TractionLaw,
    allowable_n: f64,
    motors: [MotorStats; 2],
    rig: Option<RigStats>,
    /// Values of the extra trace columns of the last step.
    extra: Vec<f64>,
    /// Wall time spent per stage: contacts, other forces, rapier's step, sensors and guards.
    stage_time: [std::time::Duration; 4],
    /// Energy balance.
    energy: energy::EnergyGuard,
    /// Strain energy of each shaft at the last step [J].
    shaft_energy: Vec<f64>,
    /// Bodies for viewers, in a fixed order.
    visuals: Vec<(RigidBodyHandle, BodyVisual)>,
    /// Contacts of the last step, for viewers.
    contact_vis: Vec<ContactVisual>,
}

fn rot_z(a: f64) -> Rotation {
    Rotation::from_rotation_z(a)
}

pub(crate) fn wheel_mass(p: &DynamicParams) -> MassProperties {
    let r = p.gear.wheel_radius_m;
    let w = p.gear.wheel_width_m;
    let m = p.contact.material.density_kg_m3 * std::f64::consts::PI * r * r * w;
    let ia = 0.5 * m * r * r;
    let it = m * (3.0 * r * r + w * w) / 12.0;
    MassProperties::new(Vector::ZERO, m, Vector::new(ia, it, it))
}

impl DynamicPlant {
    /// Builds the plant at configuration `x0` (ignored for the rig, whose α is fixed).
    pub fn new(p: DynamicParams, x0: &Configuration) -> Result<Self, SimError> {
        let m = p.joints();
        let rig = p.rig;
        if rig.is_none() && (x0.joints() != m || p.eta1.len() + 1 != m || p.eta2.len() + 1 != m) {
            return Err(SimError::Spec(format!(
                "dynamic plant: {} links, {} η₁ and {} η₂ for a {}-joint configuration",
                m,
                p.eta1.len(),
                p.eta2.len(),
                x0.joints()
            )));
        }
        let GearContact {
            hertz,
            shear,
            law,
            allowable_n,
        } = GearContact::new(&p);
        let mat = &p.contact.material;
        // Links: 0 = base (fixed). Link i has its origin at joint i, rotated by Θᵢ = Σθ.
        let theta0: Vec<f64> = match rig {
            Some(r) => vec![r.alpha_rad],
            None => x0.theta().to_vec(),
        };
        let (mut world, links, origins, headings, joint_motor) =
            build_links(&p, &theta0, &|_| MassProperties::default());

        // Gears.
        let r_b = p.gear.ball_radius_m;
        let r_w = p.gear.wheel_radius_m;
        let preload = p.gear.preload_n();
        let d_top = hertz.patch(preload).delta; // IW and SW₁ carry the SW₁ spring force
        let d_eq = hertz.patch(preload / 2f64.sqrt()).delta; // OW₁, OW₂ carry SW₂'s force/√2
        let d_sw2 = hertz.patch(preload).delta;
        let wm = wheel_mass(&p);
        let ball_mass = MassProperties::from_ball(mat.density_kg_m3, r_b);
        let tip_mass = MassProperties::new(
            Vector::ZERO,
            p.gear.spring_tip_mass_kg,
            Vector::splat(p.gear.spring_tip_mass_kg * 1e-5),
        );
        let mut gears = Vec::with_capacity(m);
        let mut wheel_motor = None;
        for i in 0..m {
            let (prev, next) = (links[i], links[i + 1]);
            let rp = rot_z(headings[i]);
            let rn = rot_z(headings[i + 1]);
            // Gear i+1 sits at joint i+1: the origin of link i+1.
            let centre = origins[i + 1];
            // Local directions (link frames).
            let n1 = Vector::Y; // OW₁ normal in link i's frame (axis x: α = θᵢ)
            let n2 = Vector::X; // OW₂ normal (axis −y: α = θᵢ − 90°)
            let ns = -(n1 + n2) / 2f64.sqrt();
            // Ball: shifted so every contact starts near its equilibrium approach (SW₁ pushes it
            // up into IW, SW₂ pushes it into both OWs).
            let ball_pos = centre + Vector::Z * d_top + rn * (n1 + n2) * d_eq;
            let ball = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(ball_pos)
                    .additional_mass_properties(ball_mass)
                    .can_sleep(false),
            );
            let mk_wheel = |world: &mut PhysicsWorld,
                            carrier: RigidBodyHandle,
                            link: RigidBodyHandle,
                            carrier_rot: Rotation,
                            carrier_origin: Vector,
                            centre_world: Vector,
                            axis_local: Vector,
                            motor: bool| {
                let body = world.bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .translation(centre_world)
                        .rotation(carrier_rot.to_scaled_axis())
                        .additional_mass_properties(wm)
                        .can_sleep(false),
                );
                let anchor = carrier_rot.inverse() * (centre_world - carrier_origin);
                let mut jb = RevoluteJointBuilder::new(axis_local)
                    .local_anchor1(anchor)
                    .local_anchor2(Vector::ZERO);
                if motor {
                    jb = jb
                        .motor_model(MotorModel::ForceBased)
                        .motor_velocity(0.0, p.wheel_motor.gain_n_m_s_per_rad)
                        .motor_max_force(p.wheel_motor.torque_limit_n_m);
                }
                let jh = world.impulse_joints.insert(carrier, body, jb, true);
                (
                    Wheel {
                        body,
                        link,
                        angle: 0.0,
                        state: BristleState::default(),
                    },
                    jh,
                )
            };
            let mk_spring = |world: &mut PhysicsWorld,
                             link: RigidBodyHandle,
                             link_rot: Rotation,
                             link_origin: Vector,
                             dir_world: Vector,
                             rest_world: Vector,
                             start_world: Vector| {
                let tip = world.bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .translation(start_world)
                        .rotation(link_rot.to_scaled_axis())
                        .additional_mass_properties(tip_mass)
                        .gravity_scale(0.0)
                        .can_sleep(false),
                );
                let dir_local = link_rot.inverse() * dir_world;
                let start_local = link_rot.inverse() * (start_world - link_origin);
                let jb = PrismaticJointBuilder::new(dir_local)
                    .local_anchor1(start_local)
                    .local_anchor2(Vector::ZERO);
                world.impulse_joints.insert(link, tip, jb, true);
                Spring {
                    tip,
                    link,
                    dir_local,
                    rest_local: link_rot.inverse() * (rest_world - link_origin),
                }
            };
            let o_prev = origins[i];
            let o_next = origins[i + 1];
            let d = r_b + r_w;
            // IW: north pole, axis x of link i−1.
            let (iw, iw_joint) = mk_wheel(
                &mut world,
                prev,
                prev,
                rp,
                o_prev,
                centre + Vector::Z * d,
                Vector::X,
                i == 0,
            );
            if i == 0 {
                wheel_motor = Some(iw_joint);
            }
            // SW₁: south pole on a spring pushing +z.
            let sw1_rest = centre - Vector::Z * d;
            let sw1_start = ball_pos - Vector::Z * (d - d_top);
            let sp1 = mk_spring(&mut world, prev, rp, o_prev, Vector::Z, sw1_rest, sw1_start);
            let (sw1, _) = mk_wheel(
                &mut world,
                sp1.tip,
                prev,
                rp,
                sw1_start,
                sw1_start,
                Vector::X,
                false,
            );
            // OW₁, OW₂ on link i.
            let (ow1, _) = mk_wheel(
                &mut world,
                next,
                next,
                rn,
                o_next,
                centre + rn * (n1 * d),
                Vector::X,
                false,
            );
            let (ow2, _) = mk_wheel(
                &mut world,
                next,
                next,
                rn,
                o_next,
                centre + rn * (n2 * d),
                -Vector::Y,
                false,
            );
            // SW₂ opposite both, on a spring pushing toward the ball (−ns).
            let ns_w = rn * ns;
            let sw2_rest = centre + ns_w * d;
            let sw2_start = ball_pos + ns_w * (d - d_sw2);
            let sp2 = mk_spring(&mut world, next, rn, o_next, -ns_w, sw2_rest, sw2_start);
            let axis_s = Vector::Z.cross(ns);
            let (sw2, _) = mk_wheel(
                &mut world, sp2.tip, next, rn, sw2_start, sw2_start, axis_s, false,
            );
            gears.push(Gear {
                ball,
                centre_local: rp.inverse() * (centre - o_prev),
                prev,
                wheels: [iw, sw1, ow1, ow2, sw2],
                springs: [sp1, sp2],
                stats: CONTACT_NAMES.map(ContactStats::new),
            });
        }
        let shafts = Shaft::all(&p);
        let shafts_len = shafts.len();
        let motors = MotorStats::pair(&p);
        let rig_stats = RigStats::for_rig(&p);
        let n_extra = m * 10 + 2;
        let gear_ids: Vec<GearBodies<RigidBodyHandle>> = gears
            .iter()
            .map(|g| GearBodies {
                ball: g.ball,
                wheels: g.wheels.each_ref().map(|w| w.body),
                tips: [g.springs[0].tip, g.springs[1].tip],
            })
            .collect();
        let visuals = build_visuals(&p, &links, &gear_ids);
        let contact_vis = ContactVisual::for_gears(m);
        Ok(Self {
            world,
            links,
            gears,
            shafts,
            joint_motor,
            wheel_motor: wheel_motor.expect("gear 1 exists"),
            theta: theta0.clone(),
            theta0,
            phi0: x0.phi,
            t: 0.0,
            sampler: Sampler::new(p.encoders.seed),
            k_hertz: hertz.k_hertz(),
            hertz,
            shear,
            law,
            allowable_n,
            motors,
            rig: rig_stats,
            extra: vec![0.0; n_extra],
            stage_time: Default::default(),
            energy: Default::default(),
            shaft_energy: vec![0.0; shafts_len],
            visuals,
            contact_vis,
            p,
        })
    }
}

/// Angular velocity of `b` [rad/s].
fn omega(bodies: &RigidBodySet, b: RigidBodyHandle) -> Vector {
    bodies[b].angvel()
}

/// The bodies a viewer draws, in a fixed order, with the handles `links` and `gears` give.
pub(crate) fn build_visuals<T: Copy>(
    p: &DynamicParams,
    links: &[T],
    gears: &[GearBodies<T>],
) -> Vec<(T, BodyVisual)> {
    {
        let mut v: Vec<(T, BodyVisual)> = Vec::new();
        let mut link_paths = vec!["base".to_string()];
        v.push((
            links[0],
            BodyVisual {
                path: "base".into(),
                parent: None,
                shape: Shape::Box {
                    center: [0.0, 0.0, -0.04],
                    half_size: [0.05, 0.05, 0.005],
                },
            },
        ));
        let mut link_index = vec![0usize];
        for i in 1..links.len() {
            let path = format!("{}/link{i}", link_paths[i - 1]);
            let l = p.links[i - 1].length_m;
            v.push((
                links[i],
                BodyVisual {
                    path: path.clone(),
                    parent: Some(link_index[i - 1]),
                    shape: Shape::Box {
                        center: [0.5 * l, 0.0, -0.035],
                        half_size: [0.5 * l, 0.01, 0.003],
                    },
                },
            ));
            link_index.push(v.len() - 1);
            link_paths.push(path);
        }
        let (r, w) = (p.gear.wheel_radius_m, p.gear.wheel_width_m);
        let wheel = |k: usize| Shape::Cylinder {
            radius: r,
            length: w,
            axis: axis_local(k).to_array(),
        };
        let tip = Shape::Box {
            center: [0.0; 3],
            half_size: [0.004, 0.004, 0.004],
        };
        for (gi, g) in gears.iter().enumerate() {
            let (pi, ni) = (link_index[gi], link_index[gi + 1]);
            let (pp, np) = (&link_paths[gi], &link_paths[gi + 1]);
            let j = gi + 1;
            let mut push = |h, path: String, parent, shape| {
                v.push((
                    h,
                    BodyVisual {
                        path,
                        parent: Some(parent),
                        shape,
                    },
                ));
                v.len() - 1
            };
            push(
                g.ball,
                format!("{pp}/gear{j}/ball"),
                pi,
                Shape::Sphere {
                    radius: p.gear.ball_radius_m,
                },
            );
            push(g.wheels[IW], format!("{pp}/gear{j}/IW"), pi, wheel(IW));
            let t1 = push(g.tips[0], format!("{pp}/gear{j}/SW1_spring"), pi, tip);
            push(
                g.wheels[1],
                format!("{pp}/gear{j}/SW1_spring/SW1"),
                t1,
                wheel(1),
            );
            push(g.wheels[OW1], format!("{np}/gear{j}/OW1"), ni, wheel(OW1));
            push(g.wheels[OW2], format!("{np}/gear{j}/OW2"), ni, wheel(OW2));
            let t2 = push(g.tips[1], format!("{np}/gear{j}/SW2_spring"), ni, tip);
            push(
                g.wheels[SW2],
                format!("{np}/gear{j}/SW2_spring/SW2"),
                t2,
                wheel(SW2),
            );
        }
        v
    }
}

impl DynamicPlant {
    /// Wall time spent so far in each stage of the step [s]: contacts (geometry, Hertz,
    /// traction), other forces (springs, shafts, loads), rapier's step, sensors and guards.
    pub fn stage_seconds(&self) -> [f64; 4] {
        self.stage_time.map(|d| d.as_secs_f64())
    }

    /// Stage 1: the five contact forces of every gear.
    ///
    /// A sliding step counts as gross slip when the slip speed exceeds both the gross-slip
    /// creepage times the rolling speed and [`GROSS_SLIP_MIN_SPEED_MPS`].
    fn contacts(&mut self, dt: f64) {
        let r_b = self.p.gear.ball_radius_m;
        let r_w = self.p.gear.wheel_radius_m;
        let rim = self.p.gear.rim;
        let c_hc = self.p.contact.hunt_crossley_s_per_m;
        let gross = self.p.contact.gross_slip_creepage;
        let strength = self.p.contact.material.shear_strength_pa;
        for (gi, gear) in self.gears.iter_mut().enumerate() {
            let mut forces = [(Vector::ZERO, Vector::ZERO, Vector::ZERO); 5]; // (F on ball, point, M on ball)
            {
                let bodies = &self.world.bodies;
                let ball = &bodies[gear.ball];
                let c = ball.translation();
                let w_b = ball.angvel();
                for (k, wh) in gear.wheels.iter_mut().enumerate() {
                    let wb = &bodies[wh.body];
                    let axis = *wb.rotation() * axis_local(k);
                    let cp = ball_on_wheel(c, r_b, wb.translation(), axis, r_w, rim);
                    let st = &mut gear.stats[k];
                    st.time_s += dt;
                    let e = gi * 10 + 2 * k;
                    let vis = &mut self.contact_vis[gi * 5 + k];
                    if cp.delta <= 0.0 {
                        wh.state = BristleState::default();
                        self.extra[e] = 0.0;
                        self.extra[e + 1] = 0.0;
                        vis.normal_force = [0.0; 3];
                        vis.tangential_force = [0.0; 3];
                        continue;
                    }
                    let p = cp.point;
                    let v_b = ball.velocity_at_point(p);
                    let v_w = wb.velocity_at_point(p);
                    let v_c = bodies[wh.link].velocity_at_point(p);
                    let v_rel = v_b - v_w;
                    let n = cp.normal;
                    let rate = -v_rel.dot(n);
                    let normal = hunt_crossley(self.k_hertz, cp.delta, rate, c_hc);
                    let patch = self.hertz.patch(normal);
                    let slip = v_rel - n * v_rel.dot(n);
                    let mean = 0.5 * ((v_b - v_c) + (v_w - v_c));
                    let kin = ContactKinematics {
                        slip_velocity: [slip.dot(cp.t_roll), slip.dot(cp.t_lat)],
                        spin_rate: (w_b - wb.angvel()).dot(n),
                        rolling_speed: (mean - n * mean.dot(n)).length(),
                    };
                    let tr = self.law.step(&mut wh.state, &kin, &patch, dt);
                    let f = n * normal + cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1];
                    forces[k] = (f, p, n * tr.spin_torque);
                    let tau = self.shear.tau_over_p0 * patch.p0;
                    st.max_normal_force_n = st.max_normal_force_n.max(normal);
                    st.max_tau_max_pa = st.max_tau_max_pa.max(tau);
                    if tau > 0.0 {
                        st.min_shear_margin = st.min_shear_margin.min(strength / tau);
                    }
                    st.max_slip_speed_mps = st.max_slip_speed_mps.max(tr.slip_speed);
                    if tr.sliding {
                        st.slip_time_s += dt;
                        if tr.slip_speed > (gross * kin.rolling_speed).max(GROSS_SLIP_MIN_SPEED_MPS)
                        {
                            st.gross_time_s += dt;
                        }
                    }
                    st.max_traction_ratio = st.max_traction_ratio.max(tr.utilisation);
                    st.max_traction_n = st.max_traction_n.max(tr.force[0].hypot(tr.force[1]));
                    st.max_torque_n_m = st.max_torque_n_m.max(tr.force[0].abs() * r_w);
                    self.extra[e] = normal;
                    self.extra[e + 1] = tr.slip_speed;
                    vis.point = p.to_array();
                    vis.normal_force = (n * normal).to_array();
                    vis.tangential_force =
                        (cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1]).to_array();
                    vis.sliding = tr.sliding;
                    vis.slip_speed_mps = tr.slip_speed;
                    vis.tau_max_pa = tau;
                }
            }
            let bodies = &mut self.world.bodies;
            for (k, (f, p, m)) in forces.iter().enumerate() {
                if *f == Vector::ZERO {
                    continue;
                }
                let ball = &mut bodies[gear.ball];
                ball.add_force_at_point(*f, *p, false);
                ball.add_torque(*m, false);
                let w = &mut bodies[gear.wheels[k].body];
                w.add_force_at_point(-*f, *p, false);
                w.add_torque(-*m, false);
            }
        }
    }

    /// Stage 2: the cantilever springs F = k(δ_spacer − s) − c ṡ toward the ball.
    fn springs(&mut self) {
        let k = self.p.gear.spring_stiffness_n_per_m;
        let c = self.p.gear.spring_damping_n_s_per_m;
        let spacer = self.p.gear.spacer_m;
        let bodies = &mut self.world.bodies;
        for gear in &self.gears {
            for sp in &gear.springs {
                let (lrot, lpos, lvel_at) = {
                    let l = &bodies[sp.link];
                    let tip_pos = bodies[sp.tip].translation();
                    (*l.rotation(), l.translation(), l.velocity_at_point(tip_pos))
                };
                let dir = lrot * sp.dir_local;
                let rest = lpos + lrot * sp.rest_local;
                let tip = &bodies[sp.tip];
                let s = (tip.translation() - rest).dot(dir);
                let sdot = (tip.linvel() - lvel_at).dot(dir);
                let f = dir * (k * (spacer - s) - c * sdot);
                let p = tip.translation();
                bodies[sp.tip].add_force(f, false);
                bodies[sp.link].add_force_at_point(-f, p, false);
            }
        }
    }

    /// Stage 3: the transmission shafts.
    fn shafts(&mut self) {
        let sp = self.p.shaft;
        let bodies = &mut self.world.bodies;
        for (si, sh) in self.shafts.iter().enumerate() {
            let g = &self.gears[sh.input_gear];
            let win = &g.wheels[sh.input_wheel];
            let a_in = *bodies[win.body].rotation() * axis_local(sh.input_wheel);
            let q_in_rate = (omega(bodies, win.body) - omega(bodies, win.link)).dot(a_in);
            let link_i = self.links[sh.input_gear + 1];
            let (q_out, q_out0, q_out_rate, out_body, out_axis) = match sh.output {
                ShaftOutput::Joint { index } => {
                    let nb = self.links[index + 1];
                    let rate = (omega(bodies, nb) - omega(bodies, link_i)).dot(Vector::Z);
                    (self.theta[index], self.theta0[index], rate, nb, Vector::Z)
                }
                ShaftOutput::InputWheel { gear } => {
                    let w = &self.gears[gear].wheels[IW];
                    let a = *bodies[w.body].rotation() * Vector::X;
                    let rate = (omega(bodies, w.body) - omega(bodies, w.link)).dot(a);
                    (w.angle, 0.0, rate, w.body, a)
                }
            };
            let twist = sh.eta * win.angle - (q_out - q_out0);
            let half = 0.5 * sp.backlash_rad;
            let torque = if twist.abs() <= half {
                0.0
            } else {
                sp.stiffness_n_m_per_rad * (twist - half * twist.signum())
                    + sp.damping_n_m_s_per_rad * (sh.eta * q_in_rate - q_out_rate)
            };
            let strain = (twist.abs() - half).max(0.0);
            self.shaft_energy[si] = 0.5 * sp.stiffness_n_m_per_rad * strain * strain;
            bodies[out_body].add_torque(out_axis * torque, false);
            bodies[link_i].add_torque(-out_axis * torque, false);
            bodies[win.body].add_torque(-a_in * (sh.eta * torque), false);
            bodies[link_i].add_torque(a_in * (sh.eta * torque), false);
        }
    }

    /// The summary report (call after the run).
    pub fn report(&self) -> DynamicReport {
        let stats: Vec<[ContactStats; 5]> = self.gears.iter().map(|g| g.stats.clone()).collect();
        finish_report(
            &self.p,
            self.allowable_n,
            &stats,
            &self.motors,
            self.rig.clone(),
        )
    }
}

/// Wheel k's axis in its own body frame (every wheel is built with its carrier link's rotation,
/// so this is also its axis in the link frame): IW, SW₁, OW₁ along x, OW₂ along −y, SW₂ along
/// z × n_s.
pub(crate) fn axis_local(k: usize) -> Vector {
    match k {
        OW2 => -Vector::Y,
        SW2 => Vector::Z.cross(-(Vector::X + Vector::Y) / 2f64.sqrt()),
        _ => Vector::X,
    }
}

impl Plant for DynamicPlant {
    fn name(&self) -> &'static str {
        "dynamic"
    }

    /// Per gear and contact: normal force [N] and slip speed [m/s]; then the two motor
    /// torques [N·m].
    fn trace_columns(&self) -> Vec<String> {
        trace_columns(self.gears.len())
    }

    fn trace_values(&self) -> &[f64] {
        &self.extra
    }

    fn dynamic_report(&self) -> Option<DynamicReport> {
        Some(self.report())
    }

    fn visual_bodies(&self) -> Vec<BodyVisual> {
        self.visuals.iter().map(|(_, v)| v.clone()).collect()
    }

    fn visual_poses(&self, out: &mut Vec<BodyPose>) {
        out.clear();
        for (h, _) in &self.visuals {
            let b = &self.world.bodies[*h];
            let q = b.rotation();
            out.push(BodyPose {
                translation: b.translation().to_array(),
                rotation_xyzw: [q.x, q.y, q.z, q.w],
            });
        }
    }

    fn visual_contacts(&self, out: &mut Vec<ContactVisual>) {
        out.clone_from(&self.contact_vis);
    }

    fn visual_shafts(&self, out: &mut Vec<ShaftVisual>) {
        Shaft::name_visuals(&self.shafts, out);
        let b = &self.world.bodies;
        for (sh, v) in self.shafts.iter().zip(out.iter_mut()) {
            let from = b[self.gears[sh.input_gear].wheels[sh.input_wheel].body].translation();
            let to = match sh.output {
                ShaftOutput::Joint { index } => b[self.links[index + 1]].translation(),
                ShaftOutput::InputWheel { gear } => {
                    b[self.gears[gear].wheels[IW].body].translation()
                }
            };
            v.from = from.to_array();
            v.to = to.to_array();
        }
    }

    fn shear_strength_pa(&self) -> Option<f64> {
        Some(self.p.contact.material.shear_strength_pa)
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn encoders(&self) -> Configuration {
        let phi = self.phi0 + self.gears.last().map_or(0.0, |g| g.wheels[OW1].angle);
        Configuration::new(&self.theta, phi)
    }

    fn step(&mut self, dt: f64, ctrl: &dyn Controller) -> Result<Command, SimError> {
        // Sample the controller once per control period (zero-order hold).
        let y = self.encoders();
        if let Some((u1, u2)) = self
            .sampler
            .sample(self.t, y, ctrl, &self.p, &mut self.motors)?
        {
            if let Some(h) = self.joint_motor {
                if let Some(j) = self.world.impulse_joints.get_mut(h, false) {
                    j.data.set_motor_velocity(
                        JointAxis::AngX,
                        u1,
                        self.p.joint_motor.gain_n_m_s_per_rad,
                    );
                }
            }
            if let Some(j) = self.world.impulse_joints.get_mut(self.wheel_motor, false) {
                j.data.set_motor_velocity(
                    JointAxis::AngX,
                    u2,
                    self.p.wheel_motor.gain_n_m_s_per_rad,
                );
            }
        }
        let clock = std::time::Instant::now();
        for (_, b) in self.world.bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        self.contacts(dt);
        let t_contacts = clock.elapsed();
        self.springs();
        self.shafts();
        if let Some(r) = self.p.rig {
            // Load torque opposing OW₁'s nominal rotation (sign of ρ cos α), ramped in with ρ
            // as a brake is applied on a real rig.
            let w = &self.gears[0].wheels[OW1];
            let a = *self.world.bodies[w.body].rotation() * Vector::X;
            let dir = (r.input_speed_radps * r.alpha_rad.cos()).signum();
            let ramp = if r.ramp_s > 0.0 {
                (self.t / r.ramp_s).min(1.0)
            } else {
                1.0
            };
            self.world.bodies[w.body].add_torque(-a * (r.load_torque_n_m * dir * ramp), false);
        }
        let t_forces = clock.elapsed();
        self.world.integration_parameters.dt = dt;
        self.world.step();
        let t_rapier = clock.elapsed();
        self.t += dt;

        // Encoders: integrate relative angular velocities after the step.
        let bodies = &self.world.bodies;
        for i in 0..self.theta.len() {
            if self.p.rig.is_none() {
                let rate = (bodies[self.links[i + 1]].angvel() - bodies[self.links[i]].angvel())
                    .dot(Vector::Z);
                self.theta[i] += rate * dt;
            }
        }
        for gear in &mut self.gears {
            for (k, w) in gear.wheels.iter_mut().enumerate() {
                let a = *bodies[w.body].rotation() * axis_local(k);
                w.angle += (bodies[w.body].angvel() - bodies[w.link].angvel()).dot(a) * dt;
            }
        }
        // Physical guard: a ball more than 0.5 mm from its gear centre has been thrown out of
        // its wheels (micrometre approaches are normal).
        for (gi, gear) in self.gears.iter().enumerate() {
            let prev = &bodies[gear.prev];
            let centre = prev.translation() + *prev.rotation() * gear.centre_local;
            let off = (bodies[gear.ball].translation() - centre).length();
            if off.is_nan() || off >= 5e-4 {
                return Err(SimError::Unstable {
                    body: format!("ball of gear {}", gi + 1),
                    reason: format!("left its wheels ({:.3} mm from the gear centre)", off * 1e3),
                    t: self.t,
                });
            }
        }
        for (h, b) in bodies.iter() {
            if !(b.translation().is_finite() && b.linvel().is_finite() && b.angvel().is_finite()) {
                return Err(SimError::Unstable {
                    body: self.body_name(h),
                    reason: "is no longer finite".into(),
                    t: self.t,
                });
            }
        }
        // Motor torques.
        let mut torques = [0.0; 2];
        for (k, h) in [self.joint_motor, Some(self.wheel_motor)]
            .into_iter()
            .enumerate()
        {
            if let Some(h) = h {
                if let Some(j) = self.world.impulse_joints.get(h) {
                    // Rapier's motor impulse is the constraint's (on body 1, the stator); the
                    // torque the motor applies to what it drives is its negative, so that
                    // torque × speed is the power the motor delivers.
                    torques[k] = -j.data.motors[JointAxis::AngX as usize].impulse / dt;
                }
            }
            let st = &mut self.motors[k];
            st.steps += 1;
            st.max_abs_torque_n_m = st.max_abs_torque_n_m.max(torques[k].abs());
            if torques[k].abs() >= 0.999 * st.torque_limit_n_m {
                st.sat_steps += 1;
            }
        }
        self.energy_check(&torques, dt)?;
        let t_end = clock.elapsed();
        self.stage_time[0] += t_contacts;
        self.stage_time[1] += t_forces - t_contacts;
        self.stage_time[2] += t_rapier - t_forces;
        self.stage_time[3] += t_end - t_rapier;
        let ne = self.extra.len();
        self.extra[ne - 2] = torques[0];
        self.extra[ne - 1] = torques[1];
        if let (Some(rg), Some(rp)) = (&mut self.rig, self.p.rig) {
            // Ratio window: after the ramp plus a settling time as long again.
            if self.t > 2.0 * rp.ramp_s.max(0.01) {
                let g = &self.gears[0];
                let b = &self.world.bodies;
                let a_o = *b[g.wheels[OW1].body].rotation() * Vector::X;
                let a_i = *b[g.wheels[IW].body].rotation() * Vector::X;
                rg.ow_angle += b[g.wheels[OW1].body].angvel().dot(a_o) * dt;
                rg.iw_angle += b[g.wheels[IW].body].angvel().dot(a_i) * dt;
                rg.normal_sum += self.extra[2 * OW1];
                rg.samples += 1;
            }
        }
        Ok(self.sampler.command)
    }
}

impl DynamicPlant {
    /// The energy balance ([`energy`]): stops the run, naming the body with the most kinetic
    /// energy and the most loaded contact, when energy grew beyond the motors' and loads' work.
    fn energy_check(&mut self, torques: &[f64; 2], dt: f64) -> Result<(), SimError> {
        let bodies = &self.world.bodies;
        let (mut kinetic, mut top) = (0.0, None);
        let mut top_ke = -1.0;
        for (h, b) in bodies.iter() {
            let ke = b.kinetic_energy();
            kinetic += ke;
            if ke > top_ke {
                top_ke = ke;
                top = Some(h);
            }
        }
        let k = self.p.gear.spring_stiffness_n_per_m;
        let spacer = self.p.gear.spacer_m;
        let mut strain: f64 = self.shaft_energy.iter().sum();
        for g in &self.gears {
            for sp in &g.springs {
                let l = &bodies[sp.link];
                let dir = *l.rotation() * sp.dir_local;
                let rest = l.translation() + *l.rotation() * sp.rest_local;
                let s = (bodies[sp.tip].translation() - rest).dot(dir);
                strain += 0.5 * k * (spacer - s) * (spacer - s);
            }
        }
        for gi in 0..self.gears.len() {
            for c in 0..5 {
                strain += energy::hertz_energy(self.extra[gi * 10 + 2 * c], self.k_hertz);
            }
        }
        let rate = |b: RigidBodyHandle, axis: Vector| bodies[b].angvel().dot(axis);
        let mut power = 0.0;
        if self.p.rig.is_none() {
            power += (torques[0] * (bodies[self.links[1]].angvel().z)).abs();
        }
        let iw = &self.gears[0].wheels[IW];
        let a_iw = *bodies[iw.body].rotation() * Vector::X;
        power += (torques[1] * rate(iw.body, a_iw)).abs();
        if let Some(r) = self.p.rig {
            let ow = &self.gears[0].wheels[OW1];
            let a = *bodies[ow.body].rotation() * Vector::X;
            power += (r.load_torque_n_m * rate(ow.body, a)).abs();
        }
        if let Some(excess) = self.energy.check(kinetic + strain, power, dt) {
            let (ci, _) = (0..self.gears.len() * 5)
                .map(|i| (i, self.extra[2 * i]))
                .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
            return Err(SimError::Unstable {
                body: top.map_or_else(|| "a body".into(), |h| self.body_name(h)),
                reason: format!(
                    "gained {excess:.3e} J beyond the work of the motors and loads (energy balance; most loaded contact: gear {} {})",
                    ci / 5 + 1,
                    CONTACT_NAMES[ci % 5]
                ),
                t: self.t,
            });
        }
        Ok(())
    }

    /// A human name of a body, for error messages.
    fn body_name(&self, h: RigidBodyHandle) -> String {
        if let Some(i) = self.links.iter().position(|&l| l == h) {
            return if i == 0 {
                "base".into()
            } else {
                format!("link {i}")
            };
        }
        for (gi, g) in self.gears.iter().enumerate() {
            if g.ball == h {
                return format!("ball of gear {}", gi + 1);
            }
            for (k, w) in g.wheels.iter().enumerate() {
                if w.body == h {
                    return format!("{} of gear {}", CONTACT_NAMES[k], gi + 1);
                }
            }
            for (k, s) in g.springs.iter().enumerate() {
                if s.tip == h {
                    return format!("spring tip SW{} of gear {}", k + 1, gi + 1);
                }
            }
        }
        "a body".into()
    }
}
