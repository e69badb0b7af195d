//! The exact stepper, the reference: every body of the [`GearModel`] a rapier3d-f64 body, all
//! stepped together at one explicit time step (`dt_s`, 1e-5 s: the limit of the light wheels
//! against the steel contacts) with `exact_pgs_iterations` PGS iterations.
//!
//! The wheels sit on revolute impulse joints, the spring tips on prismatic ones, the links on
//! revolute joints about z (all fixed on the rig). No body has a collider: rapier's own contact
//! must not act on the gears' micrometre approaches, so every ball–wheel force is computed here
//! from the [`super::contact::ContactModel`] and applied as a user force. The base motors are
//! rapier velocity motors (`MotorModel::ForceBased`) with the servos' gain and torque limit; their
//! torque is read back from the motor impulse.
//!
//! ## One step (fixed order)
//! 1. motor targets (when freshly sampled);
//! 2. contacts: geometry, Hunt–Crossley normal force, traction law → forces on ball and wheel;
//! 3. springs ([`super::laws::CantileverSpring`]), shafts ([`super::laws::TorsionalShaft`]),
//!    the rig's load ([`super::laws::RigLoad`]);
//! 4. rapier's step;
//! 5. the state: encoders integrate the relative rotations (θᵢ, each wheel's angle), and the
//!    balls, wheel rates and tips are read back into the reduced [`State`] the plant guards,
//!    records and reports. The rapier world holds the full state, so an exact step is never
//!    retaken from a copy of [`State`].

use super::model::{axis_local, GearModel, ShaftOutput, IW, OW1};
use super::recorder::ContactOut;
use super::state::State;
use super::stepper::{Step, StepOutput, StepResult, Stepper};
use super::visuals::BodyId;
use crate::run::visual::BodyPose;
use nhsim_contact::{BristleState, ContactKinematics};
use rapier3d_f64::math::{Rotation, Vector};
use rapier3d_f64::prelude::*;

/// A wheel's body and the link whose frame measures its rotation and rolling (the tip's link
/// for a support wheel).
#[derive(Debug, Clone, Copy)]
struct WheelBody {
    body: RigidBodyHandle,
    link: RigidBodyHandle,
}

/// A spring tip's body, its link, and its guide in that link's frame (as rapier's joint has
/// it).
#[derive(Debug, Clone, Copy)]
struct TipBody {
    tip: RigidBodyHandle,
    link: RigidBodyHandle,
    /// Unit direction toward the ball.
    dir_local: Vector,
    /// Tip position touching an undeformed centred ball.
    rest_local: Vector,
}

#[derive(Debug, Clone)]
struct GearBodies {
    ball: RigidBodyHandle,
    wheels: [WheelBody; 5],
    tips: [TipBody; 2],
}

/// The rapier world of one model and its handles.
pub struct ExactStepper {
    world: PhysicsWorld,
    links: Vec<RigidBodyHandle>,
    gears: Vec<GearBodies>,
    joint_motor: Option<ImpulseJointHandle>,
    wheel_motor: ImpulseJointHandle,
    /// The handle of each of `model.bodies`, in order.
    handles: Vec<RigidBodyHandle>,
}

impl ExactStepper {
    /// Builds the rapier world of `model` at its initial placement.
    pub fn new(model: &GearModel) -> Self {
        let p = &model.params;
        let m = model.gear_count();
        let rig = p.rig.is_some();
        let mut world = PhysicsWorld {
            gravity: model.gravity,
            ..Default::default()
        };
        world.integration_parameters.dt = p.dt_s;
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.num_internal_pgs_iterations = p.exact_pgs_iterations;
        let pose = &model.pose0;

        // Links: 0 = base (fixed). Link i has its origin at joint i, rotated by Θᵢ = Σθ.
        let mut links = vec![world.bodies.insert(RigidBodyBuilder::fixed())];
        for i in 0..m {
            let b = if rig {
                RigidBodyBuilder::fixed()
            } else {
                // Wheels and tips are bodies of their own here: a link carries only itself.
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(model.links[i] + MassProperties::default())
            };
            links.push(
                world.bodies.insert(
                    b.translation(pose.origin(i + 1))
                        .rotation(Vector::new(0.0, 0.0, pose.heading(i + 1)))
                        .can_sleep(false),
                ),
            );
        }
        // Revolute joints between links (about z through each gear centre).
        let mut joint_motor = None;
        if !rig {
            for i in 0..m {
                let anchor1 = if i == 0 {
                    Vector::ZERO
                } else {
                    Vector::new(p.links[i - 1].length_m, 0.0, 0.0)
                };
                // No limits, so the joint needs no reference angle: θᵢ(0) is in the poses.
                let mut jb = RevoluteJointBuilder::new(Vector::Z)
                    .local_anchor1(anchor1)
                    .local_anchor2(Vector::ZERO);
                if i == 0 {
                    jb = jb
                        .motor_model(MotorModel::ForceBased)
                        .motor_velocity(0.0, model.joint_motor.gain_n_m_s_per_rad)
                        .motor_max_force(model.joint_motor.torque_limit_n_m);
                }
                let h = world
                    .impulse_joints
                    .insert(links[i], links[i + 1], jb, true);
                if i == 0 {
                    joint_motor = Some(h);
                }
            }
        }

        // Gears.
        let d = p.gear.ball_radius_m + p.gear.wheel_radius_m;
        let wm = model.masses.wheel;
        let n1 = Vector::Y;
        let n2 = Vector::X;
        let ns = -(n1 + n2) / 2f64.sqrt();
        let mut gears = Vec::with_capacity(m);
        let mut wheel_motor = None;
        for i in 0..m {
            let (prev, next) = (links[i], links[i + 1]);
            let rp = Rotation::from_rotation_z(pose.heading(i));
            let rn = Rotation::from_rotation_z(pose.heading(i + 1));
            let pl = &model.placement[i];
            let centre = pl.centre;
            let ball = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(pl.ball)
                    .additional_mass_properties(model.masses.ball)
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
                        .motor_velocity(0.0, model.wheel_motor.gain_n_m_s_per_rad)
                        .motor_max_force(model.wheel_motor.torque_limit_n_m);
                }
                let jh = world.impulse_joints.insert(carrier, body, jb, true);
                (WheelBody { body, link }, jh)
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
                        .additional_mass_properties(model.masses.tip)
                        .gravity_scale(0.0)
                        .can_sleep(false),
                );
                let dir_local = link_rot.inverse() * dir_world;
                let start_local = link_rot.inverse() * (start_world - link_origin);
                let jb = PrismaticJointBuilder::new(dir_local)
                    .local_anchor1(start_local)
                    .local_anchor2(Vector::ZERO);
                world.impulse_joints.insert(link, tip, jb, true);
                TipBody {
                    tip,
                    link,
                    dir_local,
                    rest_local: link_rot.inverse() * (rest_world - link_origin),
                }
            };
            let o_prev = pose.origin(i);
            let o_next = pose.origin(i + 1);
            // IW: north pole, axle x of link i−1.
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
            let sp1 = mk_spring(
                &mut world,
                prev,
                rp,
                o_prev,
                Vector::Z,
                sw1_rest,
                pl.sw1_start,
            );
            let (sw1, _) = mk_wheel(
                &mut world,
                sp1.tip,
                prev,
                rp,
                pl.sw1_start,
                pl.sw1_start,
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
            let sp2 = mk_spring(&mut world, next, rn, o_next, -ns_w, sw2_rest, pl.sw2_start);
            let axis_s = Vector::Z.cross(ns);
            let (sw2, _) = mk_wheel(
                &mut world,
                sp2.tip,
                next,
                rn,
                pl.sw2_start,
                pl.sw2_start,
                axis_s,
                false,
            );
            gears.push(GearBodies {
                ball,
                wheels: [iw, sw1, ow1, ow2, sw2],
                tips: [sp1, sp2],
            });
        }
        let handles = model
            .bodies
            .iter()
            .map(|(id, _)| match *id {
                BodyId::Link(l) => links[l],
                BodyId::Ball(g) => gears[g].ball,
                BodyId::Wheel(g, k) => gears[g].wheels[k].body,
                BodyId::Tip(g, k) => gears[g].tips[k].tip,
            })
            .collect();
        Self {
            world,
            links,
            gears,
            joint_motor,
            wheel_motor: wheel_motor.expect("gear 1 exists"),
            handles,
        }
    }

    /// The five contact forces of every gear, from the contacts' states in `state` (the
    /// bristles', or the brushes').
    fn contacts(
        &mut self,
        model: &GearModel,
        state: &mut State,
        dt: f64,
        outs: &mut [[ContactOut; 5]],
    ) {
        let contact = &model.contact;
        for (gi, gear) in self.gears.iter().enumerate() {
            // (F on ball, point, M on ball)
            let mut forces = [(Vector::ZERO, Vector::ZERO, Vector::ZERO); 5];
            {
                let bodies = &self.world.bodies;
                let ball = &bodies[gear.ball];
                let c = ball.translation();
                let w_b = ball.angvel();
                for (k, wh) in gear.wheels.iter().enumerate() {
                    let wb = &bodies[wh.body];
                    let axis = *wb.rotation() * axis_local(k);
                    let cp = contact.locate(c, wb.translation(), axis);
                    let bristle = &mut state.gears[gi].wheels[k].bristle;
                    let mut brush = state.brush.get_mut(5 * gi + k);
                    if cp.delta <= 0.0 {
                        *bristle = BristleState::default();
                        if let Some(b) = brush.as_deref_mut() {
                            b.reset();
                        }
                        outs[gi][k] = ContactOut::default();
                        continue;
                    }
                    let p = cp.point;
                    let v_b = ball.velocity_at_point(p);
                    let v_w = wb.velocity_at_point(p);
                    let v_c = bodies[wh.link].velocity_at_point(p);
                    let v_rel = v_b - v_w;
                    let n = cp.normal;
                    let rate = -v_rel.dot(n);
                    let normal = contact.normal.force(cp.delta, rate);
                    let patch = contact.hertz.patch(normal);
                    let slip = v_rel - n * v_rel.dot(n);
                    let mean = 0.5 * ((v_b - v_c) + (v_w - v_c));
                    let kin = ContactKinematics {
                        slip_velocity: [slip.dot(cp.t_roll), slip.dot(cp.t_lat)],
                        spin_rate: (w_b - wb.angvel()).dot(n),
                        rolling_speed: (mean - n * mean.dot(n)).length(),
                        surfaces_along_x: mean.dot(cp.t_roll) > 0.0,
                    };
                    let tr = match (&contact.brush, brush) {
                        (Some(law), Some(b)) => law.step(b, &kin, &patch, dt),
                        _ => contact.law.step(bristle, &kin, &patch, dt),
                    };
                    let tangential = cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1];
                    let f = n * normal + cp.t_roll * tr.force[0] + cp.t_lat * tr.force[1];
                    forces[k] = (f, p, n * tr.spin_torque);
                    outs[gi][k] = ContactOut {
                        active: true,
                        normal,
                        point: p,
                        n,
                        tangential,
                        slip_speed: tr.slip_speed,
                        sliding: tr.sliding,
                        gross: contact.is_gross(tr.sliding, tr.slip_speed, kin.rolling_speed),
                        tau: contact.tau_max(patch.p0),
                        roll_force: tr.force[0],
                        utilisation: tr.utilisation,
                    };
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

    /// The cantilever springs toward the ball, on tip and link.
    fn springs(&mut self, model: &GearModel) {
        let bodies = &mut self.world.bodies;
        for gear in &self.gears {
            for tb in &gear.tips {
                let (lrot, lpos, lvel_at) = {
                    let l = &bodies[tb.link];
                    let tip_pos = bodies[tb.tip].translation();
                    (*l.rotation(), l.translation(), l.velocity_at_point(tip_pos))
                };
                let dir = lrot * tb.dir_local;
                let rest = lpos + lrot * tb.rest_local;
                let tip = &bodies[tb.tip];
                let s = (tip.translation() - rest).dot(dir);
                let sdot = (tip.linvel() - lvel_at).dot(dir);
                let f = dir * model.spring.force(s, sdot);
                let p = tip.translation();
                bodies[tb.tip].add_force(f, false);
                bodies[tb.link].add_force_at_point(-f, p, false);
            }
        }
    }

    /// The transmission shafts, twisted by the encoders' angles in `state`.
    fn shafts(&mut self, model: &GearModel, state: &State) {
        let bodies = &mut self.world.bodies;
        let omega = |bodies: &RigidBodySet, b: RigidBodyHandle| bodies[b].angvel();
        for (si, sh) in model.shafts.iter().enumerate() {
            let win = &self.gears[sh.input_gear].wheels[sh.input_wheel];
            let a_in = *bodies[win.body].rotation() * axis_local(sh.input_wheel);
            let q_in_rate = (omega(bodies, win.body) - omega(bodies, win.link)).dot(a_in);
            let link_i = self.links[sh.input_gear + 1];
            let (q_out_rate, out_body, out_axis) = match sh.output {
                ShaftOutput::Joint { index } => {
                    let nb = self.links[index + 1];
                    let rate = (omega(bodies, nb) - omega(bodies, link_i)).dot(Vector::Z);
                    (rate, nb, Vector::Z)
                }
                ShaftOutput::InputWheel { gear } => {
                    let w = &self.gears[gear].wheels[IW];
                    let a = *bodies[w.body].rotation() * Vector::X;
                    let rate = (omega(bodies, w.body) - omega(bodies, w.link)).dot(a);
                    (rate, w.body, a)
                }
            };
            let twist = model.twist(state, si);
            let torque = model.shaft.torque(twist, sh.eta * q_in_rate - q_out_rate);
            bodies[out_body].add_torque(out_axis * torque, false);
            bodies[link_i].add_torque(-out_axis * torque, false);
            bodies[win.body].add_torque(-a_in * (sh.eta * torque), false);
            bodies[link_i].add_torque(a_in * (sh.eta * torque), false);
        }
    }

    /// After rapier's step: the encoders integrate the relative rotations, and the balls,
    /// wheel rates and tips are read into `state`.
    fn read_state(&self, model: &GearModel, state: &mut State, dt: f64) {
        let bodies = &self.world.bodies;
        if !model.is_rig() {
            for i in 0..state.q.len() {
                let rate = (bodies[self.links[i + 1]].angvel() - bodies[self.links[i]].angvel())
                    .dot(Vector::Z);
                state.q[i] += rate * dt;
                state.qd[i] = rate;
            }
        }
        for (gear, g) in self.gears.iter().zip(&mut state.gears) {
            let b = &bodies[gear.ball];
            g.ball.pos = b.translation();
            g.ball.vel = b.linvel();
            g.ball.rot = *b.rotation();
            g.ball.angvel = b.angvel();
            for (k, (wb, w)) in gear.wheels.iter().zip(&mut g.wheels).enumerate() {
                let a = *bodies[wb.body].rotation() * axis_local(k);
                let rate = (bodies[wb.body].angvel() - bodies[wb.link].angvel()).dot(a);
                w.angle += rate * dt;
                w.rate = rate;
            }
            for (tb, t) in gear.tips.iter().zip(&mut g.tips) {
                let l = &bodies[tb.link];
                let tip = &bodies[tb.tip];
                let dir = *l.rotation() * tb.dir_local;
                let rest = l.translation() + *l.rotation() * tb.rest_local;
                t.s = (tip.translation() - rest).dot(dir);
                t.s_dot = (tip.linvel() - l.velocity_at_point(tip.translation())).dot(dir);
            }
        }
    }
}

impl Stepper for ExactStepper {
    fn step(&mut self, step: &Step, state: &mut State, out: &mut StepOutput) -> StepResult {
        let (model, dt) = (step.model, step.dt);
        if step.fresh {
            let (u1, u2) = step.targets;
            if let Some(h) = self.joint_motor {
                if let Some(j) = self.world.impulse_joints.get_mut(h, false) {
                    j.data.set_motor_velocity(
                        JointAxis::AngX,
                        u1,
                        model.joint_motor.gain_n_m_s_per_rad,
                    );
                }
            }
            if let Some(j) = self.world.impulse_joints.get_mut(self.wheel_motor, false) {
                j.data.set_motor_velocity(
                    JointAxis::AngX,
                    u2,
                    model.wheel_motor.gain_n_m_s_per_rad,
                );
            }
        }
        for (_, b) in self.world.bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        self.contacts(model, state, dt, &mut out.contacts);
        self.springs(model);
        self.shafts(model, state);
        if let Some(load) = model.load {
            let w = &self.gears[0].wheels[OW1];
            let a = *self.world.bodies[w.body].rotation() * Vector::X;
            self.world.bodies[w.body].add_torque(a * load.torque(step.t), false);
        }
        self.world.integration_parameters.dt = dt;
        self.world.step();
        self.read_state(model, state, dt);
        for (k, h) in [self.joint_motor, Some(self.wheel_motor)]
            .into_iter()
            .enumerate()
        {
            out.motor_torques[k] = 0.0;
            if let Some(j) = h.and_then(|h| self.world.impulse_joints.get(h)) {
                // Rapier's motor impulse is the constraint's (on body 1, the stator); the
                // torque the motor applies to what it drives is its negative, so that torque ×
                // speed is the power the motor delivers.
                out.motor_torques[k] = -j.data.motors[JointAxis::AngX as usize].impulse / dt;
            }
        }
        out.solves = 0;
        out.factorisations = 0;
        out.converged = true;
        Ok(())
    }

    fn poses(&self, _model: &GearModel, _state: &State, out: &mut Vec<BodyPose>) {
        out.clear();
        for h in &self.handles {
            let b = &self.world.bodies[*h];
            let q = b.rotation();
            out.push(BodyPose {
                translation: b.translation().to_array(),
                rotation_xyzw: [q.x, q.y, q.z, q.w],
            });
        }
    }

    fn iterates(&self) -> bool {
        false
    }
}
