//! [`ImplicitPlant`]: the dynamic plant in reduced coordinates (see [`super::reduced`]),
//! every gear, shaft, motor and link advanced together by the implicit integrator
//! ([`super::implicit`]). Same parameters, reports, trace columns and viewer bodies as
//! [`super::DynamicPlant`], which stays the reference (`--exact`).

use super::implicit::{ImplicitSolver, PlanarChain, Servo, StepInputs};
use super::params::DynamicParams;
use super::reduced::{ContactOut, GearState, LinkFrame, RBall, RConst, RGear, RSpring, RWheel};
use super::stats::{ContactStats, DynamicReport, MotorStats, RigStats, CONTACT_NAMES};
use super::{
    build_visuals, finish_report, wheel_mass, ContactShared, GearBodies, Sampler, Shaft,
    ShaftOutput, IW, OW1, OW2, SW2,
};
use crate::config::{Command, Configuration};
use crate::control::Controller;
use crate::plant::Plant;
use crate::run::visual::{BodyPose, BodyVisual, ContactVisual, ShaftVisual};
use crate::SimError;
use nhsim_contact::BristleState;
use rapier3d_f64::math::{Rotation, Vector};
use rapier3d_f64::prelude::MassProperties;

/// A body of the reduced model, for viewers and messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RBody {
    Link(usize),
    Ball(usize),
    Wheel(usize, usize),
    Tip(usize, usize),
}

/// The dynamic plant in reduced coordinates, integrated implicitly.
pub struct ImplicitPlant {
    p: DynamicParams,
    /// The links (fixed on the rig: its joint angle α is not an unknown) and their frames.
    chain: PlanarChain,
    frames: Vec<LinkFrame>,
    solver: ImplicitSolver,
    gears: Vec<RGear>,
    shafts: Vec<Shaft>,
    theta0: Vec<f64>,
    phi0: f64,
    t: f64,
    sampler: Sampler,
    u: (f64, f64),
    shared: ContactShared,
    konst: RConst,
    allowable_n: f64,
    motors: [MotorStats; 2],
    joint_torque: f64,
    rig: Option<RigStats>,
    extra: Vec<f64>,
    outs: Vec<[ContactOut; 5]>,
    energy: super::energy::EnergyGuard,
    shaft_energy: Vec<f64>,
    visuals: Vec<(RBody, BodyVisual)>,
    contact_vis: Vec<ContactVisual>,
    /// The state before the current step, to take it again in substeps.
    backup: Backup,
}

/// Buffers for [`ImplicitPlant::implicit_step`]'s retake (sized once).
#[derive(Debug, Default)]
struct Backup {
    gears: Vec<GearState>,
    chain: Vec<f64>,
}

impl ImplicitPlant {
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
        let theta0: Vec<f64> = match rig {
            Some(r) => vec![r.alpha_rad],
            None => x0.theta().to_vec(),
        };
        let shared = ContactShared::new(&p);
        let allowable_n = shared.allowable_n;
        let wm = wheel_mass(&p);
        let r_b = p.gear.ball_radius_m;
        let r_w = p.gear.wheel_radius_m;
        let d = r_b + r_w;
        let mat = &p.contact.material;
        let m_ball = mat.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r_b.powi(3);
        let konst = RConst {
            r_b,
            r_w,
            m_ball,
            i_ball: 0.4 * m_ball * r_b * r_b,
            i_wheel: wm.principal_inertia().x,
            m_wheel: wm.mass(),
            m_tip: p.gear.spring_tip_mass_kg,
            k_spring: p.gear.spring_stiffness_n_per_m,
            c_spring: p.gear.spring_damping_n_s_per_m,
            spacer: p.gear.spacer_m,
            gravity: Vector::new(0.0, 0.0, -p.gravity_mps2),
        };
        // The wheels (and tips) ride with their links: link i carries OW₁, OW₂, SW₂ of gear i
        // and IW, SW₁ of gear i+1 (each at its axle).
        let n1 = Vector::Y;
        let n2 = Vector::X;
        let ns = -(n1 + n2) / 2f64.sqrt();
        let carried = |link: usize, lengths: &[f64]| -> MassProperties {
            let wheel_at =
                |c: Vector| MassProperties::new(c, konst.m_wheel, wm.principal_inertia());
            let mut mp = MassProperties::default();
            if link >= 1 && link <= m {
                // Gear `link` (1-based) centre is this link's origin.
                for c in [n1 * d, n2 * d] {
                    mp += wheel_at(c);
                }
                mp += MassProperties::new(
                    ns * d,
                    konst.m_wheel + konst.m_tip,
                    wm.principal_inertia(),
                );
            }
            if link < m {
                // Gear link+1's centre is at this link's far end (or the base origin).
                let c = if link == 0 {
                    Vector::ZERO
                } else {
                    Vector::new(lengths[link - 1], 0.0, 0.0)
                };
                mp += wheel_at(c + Vector::Z * d);
                mp += MassProperties::new(
                    c - Vector::Z * d,
                    konst.m_wheel + konst.m_tip,
                    wm.principal_inertia(),
                );
            }
            mp
        };
        let lengths: Vec<f64> = p.links.iter().map(|l| l.length_m).collect();
        // The links' mass properties: their own plus what they carry (as the exact plant's).
        let mps: Vec<MassProperties> = (0..m)
            .map(|i| {
                let lp = p.links[i];
                MassProperties::new(
                    Vector::new(0.5 * lp.length_m, 0.0, 0.0),
                    lp.mass_kg,
                    Vector::new(lp.inertia_kg_m2 * 0.1, lp.inertia_kg_m2, lp.inertia_kg_m2),
                ) + carried(i + 1, &lengths)
            })
            .collect();
        let mut chain = PlanarChain::new(
            mps.iter().map(|mp| mp.mass()).collect(),
            mps.iter().map(|mp| mp.local_com).collect(),
            mps.iter()
                .map(|mp| mp.reconstruct_inertia_matrix().z_axis.z)
                .collect(),
            lengths.clone(),
        );
        chain.q.copy_from_slice(&theta0);
        chain.update();
        let origins: Vec<Vector> = (0..=m).map(|l| chain.origin(l)).collect();
        let headings: Vec<f64> = (0..=m).map(|l| chain.heading(l)).collect();
        let mut frames = vec![LinkFrame::default(); m + 1];
        chain.frames(&mut frames);

        // Gears, placed as in the exact plant.
        let preload = p.gear.preload_n();
        let d_top = shared.hertz.patch(preload).delta;
        let d_eq = shared.hertz.patch(preload / 2f64.sqrt()).delta;
        let d_sw2 = shared.hertz.patch(preload).delta;
        let mut gears = Vec::with_capacity(m);
        let axes = super::reduced::wheel_axes();
        for i in 0..m {
            let rp = Rotation::from_rotation_z(headings[i]);
            let rn = Rotation::from_rotation_z(headings[i + 1]);
            let centre = origins[i + 1];
            let cl_prev = rp.inverse() * (centre - origins[i]);
            let ball_pos = centre + Vector::Z * d_top + rn * (n1 + n2) * d_eq;
            let wheel =
                |link: usize, centre_local: Vector, k: usize, spring: Option<usize>| RWheel {
                    link,
                    centre_local,
                    axis_local: axes[k],
                    spring,
                    angle: 0.0,
                    rate: 0.0,
                    state: BristleState::default(),
                };
            // SW₁: tip starts where the ball's equilibrium puts it; travel s from rest.
            let sw1_rest = cl_prev - Vector::Z * d;
            let sw1_start_world = ball_pos - Vector::Z * (d - d_top);
            let sw1_rest_world = centre - Vector::Z * d;
            let s1 = (sw1_start_world - sw1_rest_world).dot(Vector::Z);
            let sw2_dir_next = -ns;
            let sw2_rest = ns * d;
            let sw2_start_world = ball_pos + rn * ns * (d - d_sw2);
            let s2 = (sw2_start_world - (centre + rn * sw2_rest)).dot(rn * sw2_dir_next);
            gears.push(RGear {
                ball: RBall {
                    pos: ball_pos,
                    vel: Vector::ZERO,
                    rot: Rotation::IDENTITY,
                    angvel: Vector::ZERO,
                },
                centre_local: cl_prev,
                prev: i,
                wheels: [
                    wheel(i, cl_prev + Vector::Z * d, IW, None),
                    wheel(i, sw1_rest, 1, Some(0)),
                    wheel(i + 1, n1 * d, OW1, None),
                    wheel(i + 1, n2 * d, OW2, None),
                    wheel(i + 1, sw2_rest, SW2, Some(1)),
                ],
                springs: [
                    RSpring {
                        link: i,
                        dir_local: Vector::Z,
                        rest_local: sw1_rest,
                        s: s1,
                        s_dot: 0.0,
                    },
                    RSpring {
                        link: i + 1,
                        dir_local: sw2_dir_next,
                        rest_local: sw2_rest,
                        s: s2,
                        s_dot: 0.0,
                    },
                ],
                stats: CONTACT_NAMES.map(ContactStats::new),
            });
        }
        let shafts = Shaft::all(&p);
        let shafts_len = shafts.len();
        let motors = MotorStats::pair(&p);
        let rig_stats = RigStats::for_rig(&p);
        let ids: Vec<RBody> = (0..=m).map(RBody::Link).collect();
        let gear_ids: Vec<GearBodies<RBody>> = (0..m)
            .map(|g| GearBodies {
                ball: RBody::Ball(g),
                wheels: [0, 1, 2, 3, 4].map(|k| RBody::Wheel(g, k)),
                tips: [RBody::Tip(g, 0), RBody::Tip(g, 1)],
            })
            .collect();
        let visuals = build_visuals(&p, &ids, &gear_ids);
        let contact_vis = ContactVisual::for_gears(m);
        Ok(Self {
            frames,
            solver: ImplicitSolver::new(if rig.is_some() { 0 } else { m }, m, p.newton_tolerance),
            chain,
            gears,
            shafts,
            theta0,
            phi0: x0.phi,
            t: 0.0,
            sampler: Sampler::new(p.encoders.seed),
            u: (0.0, 0.0),
            shared,
            konst,
            allowable_n,
            motors,
            joint_torque: 0.0,
            rig: rig_stats,
            extra: vec![0.0; m * 10 + 2],
            outs: vec![[ContactOut::default(); 5]; m],
            energy: Default::default(),
            shaft_energy: vec![0.0; shafts_len],
            visuals,
            contact_vis,
            backup: Backup::default(),
            p,
        })
    }

    fn body_name(&self, b: RBody) -> String {
        match b {
            RBody::Link(0) => "base".into(),
            RBody::Link(i) => format!("link {i}"),
            RBody::Ball(g) => format!("ball of gear {}", g + 1),
            RBody::Wheel(g, k) => format!("{} of gear {}", CONTACT_NAMES[k], g + 1),
            RBody::Tip(g, k) => format!("spring tip SW{} of gear {}", k + 1, g + 1),
        }
    }

    /// A shaft's twist η φ_in − (q_out − q_out(0)) [rad] and its rate [rad/s].
    fn twist(&self, sh: &Shaft) -> (f64, f64) {
        let win = &self.gears[sh.input_gear].wheels[sh.input_wheel];
        let (q_out, q_out0, q_out_rate) = match sh.output {
            ShaftOutput::Joint { index } => (
                self.chain.q[index],
                self.theta0[index],
                self.chain.qd[index],
            ),
            ShaftOutput::InputWheel { gear } => {
                let w = &self.gears[gear].wheels[IW];
                (w.angle, 0.0, w.rate)
            }
        };
        (
            sh.eta * win.angle - (q_out - q_out0),
            sh.eta * win.rate - q_out_rate,
        )
    }

    /// Strain energy of a shaft at `twist` [J].
    fn shaft_strain(&self, twist: f64) -> f64 {
        let sp = self.p.shaft;
        let strain = (twist.abs() - 0.5 * sp.backlash_rad).max(0.0);
        0.5 * sp.stiffness_n_m_per_rad * strain * strain
    }

    /// The rig's load torque on OW₁ now (opposing ρ cos α, ramped in with ρ) [N·m].
    fn rig_load(&self) -> f64 {
        let Some(r) = self.p.rig else { return 0.0 };
        let dir = (r.input_speed_radps * r.alpha_rad.cos()).signum();
        let ramp = if r.ramp_s > 0.0 {
            (self.t / r.ramp_s).min(1.0)
        } else {
            1.0
        };
        -r.load_torque_n_m * dir * ramp
    }

    /// One step of the implicit integrator, recorded: taken again in `slip_substeps` substeps
    /// when a contact slips grossly or Newton stops short in it. Gross slip is where backward
    /// Euler's smoothing at a large step changes a run's outcome (README, the integrators).
    /// Returns the input-wheel motor's torque.
    fn implicit_step(&mut self, dt: f64) -> Result<f64, SimError> {
        let n = self.p.slip_substeps;
        if n > 1 {
            self.backup.gears.clear();
            self.backup
                .gears
                .extend(self.gears.iter().map(RGear::state));
            self.chain.save(&mut self.backup.chain);
        }
        let unconverged = self.solver.newton.unconverged_steps;
        let iw = self.solve_step(dt)?;
        let redo = self.outs.iter().flatten().any(|o| o.gross)
            || self.solver.newton.unconverged_steps > unconverged;
        if n <= 1 || !redo {
            self.record_outs(dt);
            return Ok(iw);
        }
        for (g, st) in self.gears.iter_mut().zip(&self.backup.gears) {
            g.restore(st);
        }
        self.chain.restore(&self.backup.chain);
        self.chain.frames(&mut self.frames);
        self.solver.newton.substepped_steps += 1;
        let h = dt / n as f64;
        let mut iw = iw;
        for _ in 0..n {
            iw = self.solve_step(h)?;
            self.record_outs(h);
        }
        Ok(iw)
    }

    /// One step of the implicit integrator: every gear, shaft, motor and link together (see
    /// [`super::implicit`]). Returns the input-wheel motor's torque.
    fn solve_step(&mut self, dt: f64) -> Result<f64, SimError> {
        let nq = if self.p.rig.is_some() {
            0
        } else {
            self.chain.len()
        };
        let (wm, jm) = (self.p.wheel_motor, self.p.joint_motor);
        let iw = Servo::new(
            ImplicitSolver::wheel_col(nq, 0, IW),
            self.u.1,
            wm.gain_n_m_s_per_rad,
            wm.torque_limit_n_m,
        );
        let joint = Servo::new(0, self.u.0, jm.gain_n_m_s_per_rad, jm.torque_limit_n_m);
        let mut servos = [iw, joint];
        let n_servos = if nq > 0 { 2 } else { 1 };
        let loads = [(0, OW1, self.rig_load())];
        let sp = self.p.shaft;
        let inputs = StepInputs {
            shafts: &self.shafts,
            shaft_k: sp.stiffness_n_m_per_rad,
            shaft_c: sp.damping_n_m_s_per_rad,
            backlash: sp.backlash_rad,
            theta0: &self.theta0,
            servos: &mut servos[..n_servos],
            loads: if self.p.rig.is_some() { &loads } else { &[] },
        };
        self.solver
            .step(
                dt,
                &mut self.gears,
                (nq > 0).then_some(&mut self.chain),
                &mut self.frames,
                &self.konst,
                &self.shared,
                inputs,
                &mut self.outs,
            )
            .map_err(|reason| SimError::Unstable {
                body: "the gears".into(),
                reason: reason.into(),
                t: self.t,
            })?;
        if nq > 0 {
            self.joint_torque = servos[1].torque(self.chain.qd[0]);
        }
        for si in 0..self.shafts.len() {
            let (twist, _) = self.twist(&self.shafts[si]);
            self.shaft_energy[si] = self.shaft_strain(twist);
        }
        Ok(servos[0].torque(self.gears[0].wheels[IW].rate))
    }

    /// The energy balance (see [`super::energy`]): names the body with the most kinetic energy
    /// and the most loaded contact when energy grew beyond the motors' and loads' work.
    fn energy_check(&mut self, iw_torque: f64, dt: f64) -> Result<(), SimError> {
        let k = &self.konst;
        let mut kinetic = 0.0;
        let mut top = (RBody::Link(0), -1.0);
        let mut strain: f64 = self.shaft_energy.iter().sum();
        for (gi, g) in self.gears.iter().enumerate() {
            let b = &g.ball;
            let ke = 0.5 * k.m_ball * b.vel.length_squared()
                + 0.5 * k.i_ball * b.angvel.length_squared();
            kinetic += ke;
            if ke > top.1 {
                top = (RBody::Ball(gi), ke);
            }
            for (wi, w) in g.wheels.iter().enumerate() {
                let ke = 0.5 * k.i_wheel * w.rate * w.rate;
                kinetic += ke;
                if ke > top.1 {
                    top = (RBody::Wheel(gi, wi), ke);
                }
            }
            for (si, sp) in g.springs.iter().enumerate() {
                let ke = 0.5 * (k.m_tip + k.m_wheel) * sp.s_dot * sp.s_dot;
                kinetic += ke;
                if ke > top.1 {
                    top = (RBody::Tip(gi, si), ke);
                }
                strain += 0.5 * k.k_spring * (k.spacer - sp.s) * (k.spacer - sp.s);
            }
            for o in &self.outs[gi] {
                strain += super::energy::hertz_energy(o.normal, self.shared.k_hertz);
            }
        }
        let links = self.solver.link_kinetic;
        kinetic += links;
        if links > top.1 {
            top = (RBody::Link(1), links);
        }
        let g0 = &self.gears[0];
        let mut power = (iw_torque * g0.wheels[IW].rate).abs();
        if self.p.rig.is_none() {
            power += (self.joint_torque * self.chain.qd[0]).abs();
        }
        if let Some(r) = self.p.rig {
            power += (r.load_torque_n_m * g0.wheels[OW1].rate).abs();
        }
        if let Some(excess) = self.energy.check(kinetic + strain, power, dt) {
            let (ci, _) =
                self.outs
                    .iter()
                    .flatten()
                    .enumerate()
                    .fold((0, f64::MIN), |a, (i, o)| {
                        if o.normal > a.1 {
                            (i, o.normal)
                        } else {
                            a
                        }
                    });
            return Err(SimError::Unstable {
                body: self.body_name(top.0),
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

    /// Stops the run when a ball has left its wheels or a state is not finite.
    fn guard(&self) -> Result<(), SimError> {
        for (j, (q, qd)) in self.chain.q.iter().zip(&self.chain.qd).enumerate() {
            if !(q.is_finite() && qd.is_finite()) {
                return Err(SimError::Unstable {
                    body: self.body_name(RBody::Link(j + 1)),
                    reason: "is no longer finite".into(),
                    t: self.t,
                });
            }
        }
        for (gi, g) in self.gears.iter().enumerate() {
            let f = &self.frames[g.prev];
            let centre = f.o + f.rot() * g.centre_local;
            let off = (g.ball.pos - centre).length();
            let finite = g.ball.vel.is_finite() && g.ball.angvel.is_finite();
            if !finite || off.is_nan() || off >= 5e-4 {
                return Err(SimError::Unstable {
                    body: self.body_name(RBody::Ball(gi)),
                    reason: if finite {
                        format!("left its wheels ({:.3} mm from the gear centre)", off * 1e3)
                    } else {
                        "is no longer finite".into()
                    },
                    t: self.t,
                });
            }
            for (k, w) in g.wheels.iter().enumerate() {
                if !(w.rate.is_finite() && w.angle.is_finite()) {
                    return Err(SimError::Unstable {
                        body: self.body_name(RBody::Wheel(gi, k)),
                        reason: "is no longer finite".into(),
                        t: self.t,
                    });
                }
            }
            for (k, s) in g.springs.iter().enumerate() {
                if !(s.s.is_finite() && s.s_dot.is_finite()) {
                    return Err(SimError::Unstable {
                        body: self.body_name(RBody::Tip(gi, k)),
                        reason: "is no longer finite".into(),
                        t: self.t,
                    });
                }
            }
        }
        Ok(())
    }

    /// After the bodies moved: guards, energy balance, motor statistics, trace values.
    fn finish_step(&mut self, iw_torque: f64, dt: f64) -> Result<Command, SimError> {
        self.guard()?;
        self.energy_check(iw_torque, dt)?;
        // Motors.
        for (k, tq) in [self.joint_torque, iw_torque].into_iter().enumerate() {
            let st = &mut self.motors[k];
            st.steps += 1;
            st.max_abs_torque_n_m = st.max_abs_torque_n_m.max(tq.abs());
            if tq.abs() >= 0.999 * st.torque_limit_n_m {
                st.sat_steps += 1;
            }
        }
        let ne = self.extra.len();
        self.extra[ne - 2] = self.joint_torque;
        self.extra[ne - 1] = iw_torque;
        if let (Some(rg), Some(rp)) = (&mut self.rig, self.p.rig) {
            if self.t > 2.0 * rp.ramp_s.max(0.01) {
                let g = &self.gears[0];
                rg.ow_angle += g.wheels[OW1].rate * dt;
                rg.iw_angle += g.wheels[IW].rate * dt;
                rg.normal_sum += self.extra[2 * OW1];
                rg.samples += 1;
            }
        }
        Ok(self.sampler.command)
    }

    /// Contact statistics, trace values and contact visuals from this step's outcomes.
    fn record_outs(&mut self, dt: f64) {
        let strength = self.p.contact.material.shear_strength_pa;
        for (gi, gear) in self.gears.iter_mut().enumerate() {
            for (k, o) in self.outs[gi].iter().enumerate() {
                super::reduced::record(&mut gear.stats[k], o, dt, strength, self.konst.r_w);
                let e = gi * 10 + 2 * k;
                self.extra[e] = o.normal;
                self.extra[e + 1] = o.slip_speed;
                let v = &mut self.contact_vis[gi * 5 + k];
                v.point = o.point.to_array();
                v.normal_force = (o.n * o.normal).to_array();
                v.tangential_force = o.tangential.to_array();
                v.sliding = o.sliding;
                v.slip_speed_mps = o.slip_speed;
                v.tau_max_pa = o.tau;
            }
        }
    }

    /// The summary report (call after the run).
    pub fn report(&self) -> DynamicReport {
        let stats: Vec<[ContactStats; 5]> = self.gears.iter().map(|g| g.stats.clone()).collect();
        let mut r = finish_report(
            &self.p,
            self.allowable_n,
            &stats,
            &self.motors,
            self.rig.clone(),
        );
        r.newton = Some(self.solver.newton.clone());
        r
    }
}

impl Plant for ImplicitPlant {
    fn name(&self) -> &'static str {
        "dynamic"
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn encoders(&self) -> Configuration {
        let phi = self.phi0 + self.gears.last().map_or(0.0, |g| g.wheels[OW1].angle);
        Configuration::new(&self.chain.q, phi)
    }

    fn step(&mut self, dt: f64, ctrl: &dyn Controller) -> Result<Command, SimError> {
        let y = self.encoders();
        if let Some(u) = self
            .sampler
            .sample(self.t, y, ctrl, &self.p, &mut self.motors)?
        {
            self.u = u;
        }
        let iw_torque = self.implicit_step(dt)?;
        self.t += dt;
        self.finish_step(iw_torque, dt)
    }

    fn trace_columns(&self) -> Vec<String> {
        super::trace_columns(self.gears.len())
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
        for (b, _) in &self.visuals {
            let (pos, rot) = match *b {
                RBody::Link(i) => {
                    let f = &self.frames[i];
                    (f.o, f.rot())
                }
                RBody::Ball(g) => (self.gears[g].ball.pos, self.gears[g].ball.rot),
                RBody::Wheel(g, k) => {
                    let gear = &self.gears[g];
                    let w = &gear.wheels[k];
                    let f = &self.frames[w.link];
                    let c = match w.spring {
                        Some(si) => {
                            let sp = &gear.springs[si];
                            w.centre_local + sp.dir_local * sp.s
                        }
                        None => w.centre_local,
                    };
                    (
                        f.o + f.rot() * c,
                        f.rot() * Rotation::from_axis_angle(w.axis_local, w.angle),
                    )
                }
                RBody::Tip(g, k) => {
                    let sp = &self.gears[g].springs[k];
                    let f = &self.frames[sp.link];
                    (
                        f.o + f.rot() * (sp.rest_local + sp.dir_local * sp.s),
                        f.rot(),
                    )
                }
            };
            out.push(BodyPose {
                translation: pos.to_array(),
                rotation_xyzw: [rot.x, rot.y, rot.z, rot.w],
            });
        }
    }

    fn visual_contacts(&self, out: &mut Vec<ContactVisual>) {
        out.clone_from(&self.contact_vis);
    }

    fn visual_shafts(&self, out: &mut Vec<ShaftVisual>) {
        Shaft::name_visuals(&self.shafts, out);
        let wheel_pos = |g: usize, k: usize| {
            let w = &self.gears[g].wheels[k];
            let f = &self.frames[w.link];
            f.o + f.rot() * w.centre_local
        };
        for (sh, v) in self.shafts.iter().zip(out.iter_mut()) {
            let from = wheel_pos(sh.input_gear, sh.input_wheel);
            let to = match sh.output {
                ShaftOutput::Joint { index } => self.frames[index + 1].o,
                ShaftOutput::InputWheel { gear } => wheel_pos(gear, IW),
            };
            v.from = from.to_array();
            v.to = to.to_array();
        }
    }

    fn shear_strength_pa(&self) -> Option<f64> {
        Some(self.p.contact.material.shear_strength_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::rig_drive::RigDrive;
    use crate::plant::dynamic::params::RigParams;

    /// Backward Euler only dissipates, so a run cannot make the energy guard fire; this injects
    /// unpaid energy into the state between steps (a free support wheel spun to 1000 rad/s,
    /// ≈ 0.4 J against the rig's ≈ 0.03 J of spring energy) and checks that the guard catches
    /// it and names the wheel.
    #[test]
    fn energy_guard_catches_unpaid_energy_and_names_the_body() {
        let rig = RigParams {
            alpha_rad: 30f64.to_radians(),
            input_speed_radps: 10.0,
            load_torque_n_m: 0.0005,
            ramp_s: 0.02,
        };
        let p = DynamicParams::prototype_rig(rig, 50.0);
        let dt = p.implicit_dt_s;
        let mut plant = ImplicitPlant::new(p, &Configuration::new(&[rig.alpha_rad], 0.0)).unwrap();
        let drive = RigDrive {
            input_speed_radps: 10.0,
            ramp_s: 0.02,
            duration_s: 1.0,
        };
        for _ in 0..10 {
            plant.step(dt, &drive).unwrap();
        }
        plant.energy_check(0.0, dt).unwrap();
        plant.gears[0].wheels[1].rate = 1e3;
        let err = plant.energy_check(0.0, dt).unwrap_err().to_string();
        assert!(err.contains("SW1 of gear 1"), "{err}");
        assert!(err.contains("energy balance"), "{err}");
    }
}
