//! The compiled model of the mechanism ([`GearModel`]): everything that stays constant during a
//! run, built once from the user's specification ([`DynamicParams`]) and the initial
//! configuration — the contact model (with its shear search), masses and inertias, each wheel's
//! axle and carrier, the links' mass properties, the shafts and motors, the force laws' constants
//! and the initial placement of every body. Both steppers and the plant read it; nothing writes
//! it. (MuJoCo's split of `mjModel` from `mjData`; the data is [`super::State`].)
//!
//! ## Bodies (per gear i, Fig. 2)
//! - the ball: a free body held only by its five contacts;
//! - IW at the north pole, axle fixed to link i−1 (its x axis);
//! - SW₁ at the south pole, axle ∥ IW, on a cantilever-spring tip (travel along z) on link i−1;
//! - OW₁ (α = θᵢ) and OW₂ (α = θᵢ − 90°) on the equator, axles fixed to link i;
//! - SW₂ on the equator opposite both OWs, on a spring tip on link i (it loads each OW with its
//!   force/√2).
//!
//! The ball starts shifted so that every contact is near its equilibrium approach: SW₁ pushes it
//! up into IW by the Hertz approach at the preload, SW₂ into both OWs by the approach at
//! preload/√2.

use super::chain::{ChainPose, PlanarChain};
use super::contact::ContactModel;
use super::laws::{CantileverSpring, RigLoad, TorsionalShaft, VelocityServo};
use super::params::{DynamicParams, Integrator};
use super::state::{BallState, GearState, State, TipState, WheelState};
use super::visuals::{body_list, BodyId};
use crate::config::Configuration;
use crate::run::visual::BodyVisual;
use crate::SimError;
use nhsim_contact::brush::BrushState;
use rapier3d_f64::math::{Rotation, Vector};
use rapier3d_f64::prelude::MassProperties;

/// The five contacts (and wheels) of a gear, in the order of every per-contact array.
pub const CONTACT_NAMES: [&str; 5] = ["IW", "SW1", "OW1", "OW2", "SW2"];
/// Index of the input wheel.
pub const IW: usize = 0;
/// Index of the support wheel under the ball.
pub const SW1: usize = 1;
/// Index of the output wheel OW₁ (α = θ).
pub const OW1: usize = 2;
/// Index of the output wheel OW₂ (α = θ − 90°).
pub const OW2: usize = 3;
/// Index of the support wheel on the equator.
pub const SW2: usize = 4;

/// The largest wheel radius [m] whose rim clears its neighbours on a ball of radius `r_b` [m]:
/// a pole wheel (IW, SW₁) and an equator wheel touch the ball 90° apart, so their centres are
/// (r_b + r_w)√2 apart, and they lie in one plane where the joint passes 0° (IW and OW₁) or
/// 90° (IW and OW₂); two rims of radius r_w in one plane clear each other only while
/// (r_b + r_w)√2 ≥ 2 r_w, that is r_w ≤ (1 + √2) r_b.
pub fn largest_wheel_radius_m(r_b: f64) -> f64 {
    (1.0 + 2f64.sqrt()) * r_b
}

/// The smallest ball radius [m] whose wheels of radius `r_w` [m] clear each other: the inverse
/// of [`largest_wheel_radius_m`], r_b ≥ r_w / (1 + √2).
pub fn smallest_ball_radius_m(r_w: f64) -> f64 {
    r_w / (1.0 + 2f64.sqrt())
}

/// The width [m] at which wheels on a ball of radius `r_b` [m] meet: OW₁ and OW₂, 90° apart on
/// the equator in planes at right angles, overlap near the polar axis once half the width
/// reaches the ball's radius (a point of both, (w/2, w/2, z), needs r_b + r_w − w/2 ≤ r_w).
pub fn wheel_width_limit_m(r_b: f64) -> f64 {
    2.0 * r_b
}

/// Wheel k's axle in its carrier link's frame: IW, SW₁, OW₁ along x, OW₂ along −y, SW₂ along
/// z × n_s (every wheel is built with its carrier link's rotation).
pub fn axis_local(k: usize) -> Vector {
    match k {
        OW2 => -Vector::Y,
        SW2 => Vector::Z.cross(-(Vector::X + Vector::Y) / 2f64.sqrt()),
        _ => Vector::X,
    }
}

/// What a transmission shaft drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShaftOutput {
    /// Joint `index` + 1: link `index` + 1 relative to link `index` about z.
    Joint {
        /// 0-based joint index.
        index: usize,
    },
    /// The input wheel of gear `gear` (0-based).
    InputWheel {
        /// 0-based gear index.
        gear: usize,
    },
}

/// A transmission shaft: from an output wheel of one gear, through a ratio η, to what it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaft {
    /// The driving gear (0-based).
    pub input_gear: usize,
    /// The driving wheel ([`OW1`] or [`OW2`]).
    pub input_wheel: usize,
    /// Ratio η.
    pub eta: f64,
    /// What it drives.
    pub output: ShaftOutput,
    /// For viewers: `gear1_OW2_to_joint2`, `gear1_OW1_to_gear2_IW`.
    pub name: String,
}

/// A wheel's axle: its carrier link and where it sits in that link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelGeometry {
    /// Link carrying the axle (for SWs: the spring's link).
    pub link: usize,
    /// Axle centre in the link frame (for SWs: at zero tip travel) [m].
    pub centre_local: Vector,
    /// Axle direction in the link frame.
    pub axis_local: Vector,
    /// The spring whose tip carries it.
    pub spring: Option<usize>,
}

/// A cantilever spring's guide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringGeometry {
    /// Link carrying the spring.
    pub link: usize,
    /// Direction toward the ball, in the link frame.
    pub dir_local: Vector,
    /// Tip position touching an undeformed centred ball, in the link frame [m].
    pub rest_local: Vector,
}

/// One gear's fixed geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearGeometry {
    /// The link carrying IW and SW₁ (the gear sits at this link's far end).
    pub prev: usize,
    /// The gear centre (the ball's nominal position) in the frame of `prev` [m].
    pub centre_local: Vector,
    /// IW, SW₁, OW₁, OW₂, SW₂.
    pub wheels: [WheelGeometry; 5],
    /// SW₁'s and SW₂'s springs.
    pub springs: [SpringGeometry; 2],
}

/// A gear's bodies at t = 0, in the world frame [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearPlacement {
    /// The gear centre.
    pub centre: Vector,
    /// The ball's centre.
    pub ball: Vector,
    /// SW₁'s tip (and axle) at its equilibrium against the ball.
    pub sw1_start: Vector,
    /// SW₂'s tip (and axle).
    pub sw2_start: Vector,
}

/// Masses and inertias of the gear's bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Masses {
    /// The ball as a rigid body.
    pub ball: MassProperties,
    /// Ball mass [kg] and inertia about any axis [kg·m²] (the reduced model's).
    pub m_ball: f64,
    /// Ball inertia 0.4 m R² [kg·m²].
    pub i_ball: f64,
    /// A wheel as a rigid body (a disc of the wheel's radius and width).
    pub wheel: MassProperties,
    /// Wheel mass [kg].
    pub m_wheel: f64,
    /// Wheel inertia about its axle [kg·m²].
    pub i_wheel: f64,
    /// A spring tip as a rigid body.
    pub tip: MassProperties,
    /// Spring tip mass [kg].
    pub m_tip: f64,
}

/// The compiled model of the manipulator (or of the one-gear test rig).
#[derive(Debug, Clone)]
pub struct GearModel {
    /// The specification it was compiled from.
    pub params: DynamicParams,
    /// The contact model every contact shares.
    pub contact: ContactModel,
    /// Masses and inertias.
    pub masses: Masses,
    /// Every cantilever spring.
    pub spring: CantileverSpring,
    /// The springs' preload F = k δ_spacer [N].
    pub preload_n: f64,
    /// Every transmission shaft's law.
    pub shaft: TorsionalShaft,
    /// The shafts: OW₂ᵢ → joint i+1 and OW₁ᵢ → IW_{i+1} for every gear but the last.
    pub shafts: Vec<Shaft>,
    /// Joint 1's motor (u₁).
    pub joint_motor: VelocityServo,
    /// The first input wheel's motor (u₂).
    pub wheel_motor: VelocityServo,
    /// The rig's load on OW₁ (the rig only).
    pub load: Option<RigLoad>,
    /// Each link's own mass properties in its frame (links 1…m).
    pub links: Vec<MassProperties>,
    /// The links as a planar chain, each carrying its wheels and tips.
    pub chain: PlanarChain,
    /// The same chain with each gear's ball aboard too (at the joint it sits on, turning with
    /// the output link): what a planned motion must move ([`super::demand`]).
    pub chain_with_balls: PlanarChain,
    /// Each gear's geometry.
    pub gears: Vec<GearGeometry>,
    /// Each gear's bodies at t = 0.
    pub placement: Vec<GearPlacement>,
    /// The links' pose at t = 0.
    pub pose0: ChainPose,
    /// The state at t = 0.
    pub initial: State,
    /// θ(0) [rad]: the shafts' zero twist (the rig: α).
    pub theta0: Vec<f64>,
    /// φ(0) [rad]: the φ encoder's offset.
    pub phi0: f64,
    /// Gravity [m/s²].
    pub gravity: Vector,
    /// Steps of an implicit step retaken with gross slip or without Newton convergence (1 for
    /// the exact integrator, whose steps are never retaken).
    pub retake_substeps: usize,
    /// The bodies a viewer draws, in a fixed order.
    pub bodies: Vec<(BodyId, BodyVisual)>,
}

/// A wheel's mass properties: a disc of the wheel's radius and width in the material.
fn wheel_mass(p: &DynamicParams) -> MassProperties {
    let r = p.gear.wheel_radius_m;
    let w = p.gear.wheel_width_m;
    let m = p.contact.material.density_kg_m3 * std::f64::consts::PI * r * r * w;
    let ia = 0.5 * m * r * r;
    let it = m * (3.0 * r * r + w * w) / 12.0;
    MassProperties::new(Vector::ZERO, m, Vector::new(ia, it, it))
}

impl Shaft {
    /// OW₂ᵢ → joint i+1 and OW₁ᵢ → IW_{i+1} for every gear but the last (none on the rig).
    fn all(p: &DynamicParams) -> Vec<Shaft> {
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

impl GearModel {
    /// Compiles `p` for a start at configuration `x0` (ignored for the rig, whose α is fixed).
    pub fn compile(p: &DynamicParams, x0: &Configuration) -> Result<Self, SimError> {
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
        let theta0: Vec<f64> = match rig {
            Some(r) => vec![r.alpha_rad],
            None => x0.theta().to_vec(),
        };
        let contact = ContactModel::compile(p);
        let masses = Self::masses(p);
        let (spacer_m, preload) = p.gear.preload.resolve(p.gear.spring_stiffness_n_per_m);
        let spring = CantileverSpring {
            stiffness_n_per_m: p.gear.spring_stiffness_n_per_m,
            damping_n_s_per_m: p.gear.spring_damping_n_s_per_m,
            spacer_m,
        };
        let chain = Self::chain(p, &masses, false);
        let chain_with_balls = Self::chain(p, &masses, true);
        let mut pose0 = ChainPose::default();
        chain.pose(&theta0, &mut pose0);

        // Gears, each at the far end of its link: gear i+1 sits at joint i+1.
        let r_b = p.gear.ball_radius_m;
        let d = r_b + p.gear.wheel_radius_m;
        let d_top = contact.hertz.patch(preload).delta; // IW and SW₁ carry the SW₁ spring force
        let d_eq = contact.hertz.patch(preload / 2f64.sqrt()).delta; // OW₁, OW₂: SW₂'s force/√2
        let d_sw2 = contact.hertz.patch(preload).delta;
        // Directions in link i's frame: OW₁'s normal (axle x: α = θᵢ), OW₂'s (axle −y), SW₂'s.
        let n1 = Vector::Y;
        let n2 = Vector::X;
        let ns = -(n1 + n2) / 2f64.sqrt();
        let mut gears = Vec::with_capacity(m);
        let mut placement = Vec::with_capacity(m);
        let mut initial = Vec::with_capacity(m);
        for i in 0..m {
            let rp = Rotation::from_rotation_z(pose0.heading(i));
            let rn = Rotation::from_rotation_z(pose0.heading(i + 1));
            let centre = pose0.origin(i + 1);
            let cl_prev = rp.inverse() * (centre - pose0.origin(i));
            let ball = centre + Vector::Z * d_top + rn * (n1 + n2) * d_eq;
            let sw1_start = ball - Vector::Z * (d - d_top);
            let sw2_start = ball + rn * ns * (d - d_sw2);
            let sw1_rest = cl_prev - Vector::Z * d;
            let sw2_rest = ns * d;
            let s1 = (sw1_start - (centre - Vector::Z * d)).dot(Vector::Z);
            let s2 = (sw2_start - (centre + rn * sw2_rest)).dot(rn * -ns);
            let wheel = |link: usize, centre_local: Vector, k: usize, spring| WheelGeometry {
                link,
                centre_local,
                axis_local: axis_local(k),
                spring,
            };
            gears.push(GearGeometry {
                prev: i,
                centre_local: cl_prev,
                wheels: [
                    wheel(i, cl_prev + Vector::Z * d, IW, None),
                    wheel(i, sw1_rest, SW1, Some(0)),
                    wheel(i + 1, n1 * d, OW1, None),
                    wheel(i + 1, n2 * d, OW2, None),
                    wheel(i + 1, sw2_rest, SW2, Some(1)),
                ],
                springs: [
                    SpringGeometry {
                        link: i,
                        dir_local: Vector::Z,
                        rest_local: sw1_rest,
                    },
                    SpringGeometry {
                        link: i + 1,
                        dir_local: -ns,
                        rest_local: sw2_rest,
                    },
                ],
            });
            placement.push(GearPlacement {
                centre,
                ball,
                sw1_start,
                sw2_start,
            });
            initial.push(GearState {
                ball: BallState {
                    pos: ball,
                    vel: Vector::ZERO,
                    rot: Rotation::IDENTITY,
                    angvel: Vector::ZERO,
                },
                wheels: [WheelState::default(); 5],
                tips: [
                    TipState { s: s1, s_dot: 0.0 },
                    TipState { s: s2, s_dot: 0.0 },
                ],
            });
        }
        let links = p
            .links
            .iter()
            .map(|lp| {
                MassProperties::new(
                    Vector::new(0.5 * lp.length_m, 0.0, 0.0),
                    lp.mass_kg,
                    Vector::new(lp.inertia_kg_m2 * 0.1, lp.inertia_kg_m2, lp.inertia_kg_m2),
                )
            })
            .collect();
        let servo = |mp: super::params::MotorParams| VelocityServo {
            gain_n_m_s_per_rad: mp.gain_n_m_s_per_rad,
            torque_limit_n_m: mp.torque_limit_n_m,
            speed_limit_radps: mp.speed_limit_radps,
        };
        Ok(Self {
            contact,
            masses,
            spring,
            preload_n: preload,
            shaft: TorsionalShaft {
                stiffness_n_m_per_rad: p.shaft.stiffness_n_m_per_rad,
                damping_n_m_s_per_rad: p.shaft.damping_n_m_s_per_rad,
                backlash_rad: p.shaft.backlash_rad,
            },
            shafts: Shaft::all(p),
            joint_motor: servo(p.joint_motor),
            wheel_motor: servo(p.wheel_motor),
            load: rig.map(|r| RigLoad {
                torque_n_m: r.load_torque_n_m,
                direction: (r.input_speed_radps * r.alpha_rad.cos()).signum(),
                ramp_s: r.ramp_s,
            }),
            links,
            chain,
            chain_with_balls,
            bodies: body_list(p, m),
            gears,
            placement,
            pose0,
            initial: State {
                t: 0.0,
                q: theta0.clone(),
                qd: vec![0.0; m],
                brush: if contact.brush.is_some() {
                    vec![BrushState::default(); 5 * initial.len()]
                } else {
                    Vec::new()
                },
                gears: initial,
            },
            theta0,
            phi0: x0.phi,
            gravity: Vector::new(0.0, 0.0, -p.gravity_mps2),
            retake_substeps: Self::retakes(p),
            params: p.clone(),
        })
    }

    /// Switches the integrator (the physics is the same; the steps differ).
    pub fn set_integrator(&mut self, integrator: Integrator) {
        self.params.integrator = integrator;
        self.retake_substeps = Self::retakes(&self.params);
    }

    fn retakes(p: &DynamicParams) -> usize {
        match p.integrator {
            Integrator::Implicit => p.slip_substeps,
            Integrator::Exact => 1,
        }
    }

    fn masses(p: &DynamicParams) -> Masses {
        let wheel = wheel_mass(p);
        let r_b = p.gear.ball_radius_m;
        let density = p.contact.material.density_kg_m3;
        let m_ball = density * 4.0 / 3.0 * std::f64::consts::PI * r_b.powi(3);
        let m_tip = p.gear.spring_tip_mass_kg;
        Masses {
            ball: MassProperties::from_ball(density, r_b),
            m_ball,
            i_ball: 0.4 * m_ball * r_b * r_b,
            wheel,
            m_wheel: wheel.mass(),
            i_wheel: wheel.principal_inertia().x,
            tip: MassProperties::new(Vector::ZERO, m_tip, Vector::splat(m_tip * 1e-5)),
            m_tip,
        }
    }

    /// The links with what they carry: link i carries OW₁, OW₂, SW₂ of gear i and IW, SW₁ of
    /// gear i+1, each at its axle (a tip and its wheel slide together). The wheel axles are
    /// horizontal and the links turn about z, so a wheel's spin and its link's rotation do not
    /// couple through inertia.
    fn chain(p: &DynamicParams, k: &Masses, balls: bool) -> PlanarChain {
        let m = p.joints();
        let d = p.gear.ball_radius_m + p.gear.wheel_radius_m;
        let wi = k.wheel.principal_inertia();
        let n1 = Vector::Y;
        let n2 = Vector::X;
        let ns = -(n1 + n2) / 2f64.sqrt();
        let lengths: Vec<f64> = p.links.iter().map(|l| l.length_m).collect();
        let carried = |link: usize| -> MassProperties {
            let wheel_at = |c: Vector| MassProperties::new(c, k.m_wheel, wi);
            let mut mp = MassProperties::default();
            if link >= 1 && link <= m {
                // Gear `link` (1-based): its centre is this link's origin.
                for c in [n1 * d, n2 * d] {
                    mp += wheel_at(c);
                }
                mp += MassProperties::new(ns * d, k.m_wheel + k.m_tip, wi);
            }
            if balls && link >= 1 && link <= m {
                mp += MassProperties::new(Vector::ZERO, k.m_ball, Vector::splat(k.i_ball));
            }
            if link < m {
                // Gear link+1's centre is at this link's far end (or the base origin).
                let c = if link == 0 {
                    Vector::ZERO
                } else {
                    Vector::new(lengths[link - 1], 0.0, 0.0)
                };
                mp += wheel_at(c + Vector::Z * d);
                mp += MassProperties::new(c - Vector::Z * d, k.m_wheel + k.m_tip, wi);
            }
            mp
        };
        let mps: Vec<MassProperties> = (0..m)
            .map(|i| {
                let lp = p.links[i];
                MassProperties::new(
                    Vector::new(0.5 * lp.length_m, 0.0, 0.0),
                    lp.mass_kg,
                    Vector::new(lp.inertia_kg_m2 * 0.1, lp.inertia_kg_m2, lp.inertia_kg_m2),
                ) + carried(i + 1)
            })
            .collect();
        PlanarChain::new(
            mps.iter().map(|mp| mp.mass()).collect(),
            mps.iter().map(|mp| mp.local_com).collect(),
            mps.iter()
                .map(|mp| mp.reconstruct_inertia_matrix().z_axis.z)
                .collect(),
            lengths,
        )
    }

    /// Number of gears (= joints).
    pub fn gear_count(&self) -> usize {
        self.gears.len()
    }

    /// Whether this is the one-gear test rig (its links do not move).
    pub fn is_rig(&self) -> bool {
        self.params.rig.is_some()
    }

    /// The allowable normal force at the scene's safety factor [N].
    pub fn allowable_normal_force_n(&self) -> f64 {
        self.contact.allowable_n
    }

    /// The time step the integrator runs at [s].
    pub fn step_s(&self) -> f64 {
        self.params.step_s()
    }

    /// Shaft `s`'s twist η φ_in − (q_out − q_out(0)) in `state` [rad].
    pub fn twist(&self, state: &State, s: usize) -> f64 {
        let sh = &self.shafts[s];
        let a_in = state.gears[sh.input_gear].wheels[sh.input_wheel].angle;
        let a_out = match sh.output {
            ShaftOutput::Joint { index } => state.q[index] - self.theta0[index],
            ShaftOutput::InputWheel { gear } => state.gears[gear].wheels[IW].angle,
        };
        sh.eta * a_in - a_out
    }

    /// World centre, axle and (for a support wheel) tip guide of wheel `w` of gear `g`, with
    /// the links' `pose` and the tips' travel in `gear`.
    pub fn wheel_in_world(
        &self,
        g: usize,
        w: usize,
        gear: &GearState,
        pose: &ChainPose,
    ) -> (Vector, Vector, Option<Vector>) {
        let wh = &self.gears[g].wheels[w];
        let f = pose.frame(wh.link);
        let r = f.rot();
        let (c_local, dir) = match wh.spring {
            Some(si) => {
                let sp = &self.gears[g].springs[si];
                (
                    wh.centre_local + sp.dir_local * gear.tips[si].s,
                    Some(r * sp.dir_local),
                )
            }
            None => (wh.centre_local, None),
        };
        (f.o + r * c_local, r * wh.axis_local, dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamic::params::RigParams;

    /// The clearance rule's layout, read from the compiled model: at α = 0 the input wheel and
    /// OW₁ have parallel axles, their centres lie in one plane normal to them, √2 (r_b + r_w)
    /// apart, so at the largest radius the two rims (2 r_w apart) just meet.
    #[test]
    fn at_the_largest_radius_the_input_and_output_rims_meet_at_alpha_zero() {
        let rig = RigParams {
            alpha_rad: 0.0,
            input_speed_radps: 10.0,
            load_torque_n_m: 0.0005,
            ramp_s: 0.0,
        };
        let mut p = DynamicParams::prototype_rig(rig, 50.0);
        p.gear.wheel_radius_m = largest_wheel_radius_m(p.gear.ball_radius_m);
        let model = GearModel::compile(&p, &Configuration::new(&[0.0], 0.0)).unwrap();
        let mut pose = ChainPose::default();
        model.chain.pose(&model.initial.q, &mut pose);
        let gear = &model.initial.gears[0];
        let (c_iw, a_iw, _) = model.wheel_in_world(0, IW, gear, &pose);
        let (c_ow, a_ow, _) = model.wheel_in_world(0, OW1, gear, &pose);
        assert!(a_iw.cross(a_ow).length() < 1e-12, "{a_iw:?} vs {a_ow:?}");
        assert!((c_iw - c_ow).dot(a_iw).abs() < 1e-12);
        let r_w = p.gear.wheel_radius_m;
        let gap = (c_iw - c_ow).length();
        // The springs' approach moves the centres by micrometres: 1e-4 of the 92 mm.
        assert!(
            (gap / (2.0 * r_w) - 1.0).abs() < 1e-4,
            "{gap} vs {}",
            2.0 * r_w
        );
        let d = p.gear.ball_radius_m + r_w;
        assert!((gap / (2f64.sqrt() * d) - 1.0).abs() < 1e-4);
    }
}
