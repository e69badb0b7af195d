//! What a planned motion asks of the mechanism: inverse dynamics along a path, from the same
//! [`GearModel`] the dynamic plant runs. At a path point (θ, θ′, θ″, φ′, φ″ in the plan's time s)
//! every requirement is affine in the path's acceleration s̈ and squared speed ṡ²
//! ([`Affine`]), which is what time-optimal scaling along a fixed path needs:
//!
//! - the links, with their wheels, tips and balls, as a planar chain: τ = M(θ)θ̈ + h(θ, θ̇) with
//!   θ̇ = θ′ṡ, θ̈ = θ″ṡ² + θ′s̈;
//! - each gear rolling without slip (the kinematic model): the ball turns about its input
//!   wheel's axle at Ω = −ρ r/R and with its output link about z; every wheel's spin follows;
//! - each wheel's spin equation: the ball must apply to OW₂ᵢ the torque that drives joint i+1
//!   through η₂ (and accelerates the wheel), to OW₁ᵢ what the next gear's input wheel needs
//!   through η₁; the support wheels only need their own inertia;
//! - each ball's Newton–Euler equations: its moment balance about the input wheel's axle gives
//!   the input wheel's rolling traction; the other two components are carried by lateral
//!   tractions, shared as the smallest that balance them (equal lateral creep stiffness); its
//!   force balance, with the springs' preloads, gives the input and output wheels' normal
//!   forces — so a traction loads or unloads a neighbouring contact (the wedge);
//! - spin moments from the contact law's steady state at each contact's spin creepage: they
//!   resist the ball's relative spin, and at the pole contacts they load the joint.
//!
//! The motors: joint 1 supplies τ₁ (with gear 1's spin friction), the first input wheel what its
//! gear asks. Their speeds are θ′₁ṡ and ρ′ṡ.

use super::chain::ChainPose;
use super::model::{GearModel, IW, OW1, OW2, SW1, SW2};
use crate::control::path::PathPoint;
use nalgebra::{DMatrix, Matrix3, Vector3};
use nhsim_contact::ContactKinematics;
use num_dual::{Dual64, DualNum};
use rapier3d_f64::math::Vector;
use std::ops::{Add, Mul, Neg, Sub};

/// A quantity along a path that is affine in its acceleration s̈ and squared speed ṡ²:
/// `u`·s̈ + `x`·ṡ² + `c`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Affine {
    /// Coefficient of s̈.
    pub u: f64,
    /// Coefficient of ṡ².
    pub x: f64,
    /// Constant part.
    pub c: f64,
}

impl Affine {
    /// The value at s̈ = `u`, ṡ² = `x`.
    pub fn at(&self, u: f64, x: f64) -> f64 {
        self.u * u + self.x * x + self.c
    }

    /// A constant.
    pub fn constant(c: f64) -> Self {
        Self { u: 0.0, x: 0.0, c }
    }
}

impl Add for Affine {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            u: self.u + o.u,
            x: self.x + o.x,
            c: self.c + o.c,
        }
    }
}

impl Sub for Affine {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + -o
    }
}

impl Neg for Affine {
    type Output = Self;
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl Mul<f64> for Affine {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        Self {
            u: self.u * k,
            x: self.x * k,
            c: self.c * k,
        }
    }
}

/// A vector whose components are [`Affine`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct AffineVec([Affine; 3]);

impl AffineVec {
    fn along(v: Vector, a: Affine) -> Self {
        Self([a * v.x, a * v.y, a * v.z])
    }
    fn add(self, o: Self) -> Self {
        Self([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    fn part(&self, f: impl Fn(&Affine) -> f64) -> Vector3<f64> {
        Vector3::new(f(&self.0[0]), f(&self.0[1]), f(&self.0[2]))
    }

    /// A linear map applied to each of the three parts (s̈, ṡ², constant): the N affine
    /// results.
    fn map<const N: usize>(&self, f: impl Fn(Vector3<f64>) -> [f64; N]) -> [Affine; N] {
        let (u, x, c) = (
            f(self.part(|v| v.u)),
            f(self.part(|v| v.x)),
            f(self.part(|v| v.c)),
        );
        std::array::from_fn(|i| Affine {
            u: u[i],
            x: x[i],
            c: c[i],
        })
    }
}

/// What one contact must pass at a path point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactDemand {
    /// Traction on the ball along the contact's rolling direction [N].
    pub roll: Affine,
    /// Traction on the ball along its lateral direction [N].
    pub lateral: Affine,
    /// Normal force [N].
    pub normal: Affine,
    /// Rolling speed per unit path speed: V = `speed` ṡ [m].
    pub speed: f64,
    /// Spin rate per unit path speed: ω_spin = `spin` ṡ [rad] (relative, about the normal).
    pub spin: f64,
    /// The surfaces pass through the patch along the contact's rolling axis t (the wheel
    /// turns positively about its axle at ṡ > 0): the sense of the lateral–spin coupling.
    pub surfaces_along_x: bool,
    /// Spin creepage: spin rate over rolling speed [1/m] (the same at any path speed; 0 when
    /// the contact does not roll).
    pub spin_creepage: f64,
    /// Spin moment on the ball about the normal, from the law's steady state [N·m].
    pub spin_moment: f64,
    /// The contact's rolling, lateral and normal directions (world frame).
    pub axes: [Vector; 3],
}

/// What a base motor must give at a path point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorDemand {
    /// Torque [N·m].
    pub torque: Affine,
    /// Speed per unit path speed: ω = `speed` ṡ [rad].
    pub speed: f64,
}

/// Everything a path point asks of the mechanism.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Demand {
    /// Per gear, its five contacts (IW, SW₁, OW₁, OW₂, SW₂).
    pub contacts: Vec<[ContactDemand; 5]>,
    /// Joint 1 (u₁) and the first input wheel (u₂).
    pub motors: [MotorDemand; 2],
    /// The torque each joint's drive delivers [N·m]: joint 1's motor, each passive joint's
    /// shaft (the chain's inverse dynamics, the pole contacts' spin friction included).
    pub joint_torques: Vec<Affine>,
}

/// The reference geometry of one contact at a path point.
#[derive(Debug, Clone, Copy)]
struct Frame {
    n: Vector,
    t: Vector,
    l: Vector,
    axis: Vector,
    /// The link carrying the wheel.
    link: usize,
}

impl GearModel {
    /// The mechanism's requirements at path point `p`, as affine functions of (s̈, ṡ²).
    pub fn demand(&self, p: &PathPoint) -> Demand {
        self.demand_with(p, &[])
    }

    /// [`Self::demand`] with `extra[j]` [N·m] more delivered to passive joint j (≥ 1) than its
    /// inverse dynamics needs — the torque a ringing shaft passes on top of the rigid path's.
    pub fn demand_with(&self, p: &PathPoint, extra: &[f64]) -> Demand {
        let m = self.gear_count();
        let r_b = self.contact.ball_radius_m;
        let r_w = self.contact.wheel_radius_m;
        let k = &self.masses;
        // Joint angles and rates per ṡ as dual numbers in s: (θ, θ′) and (θ′, θ″).
        let q: Vec<Dual64> = (0..m).map(|j| Dual64::new(p.q[j], p.dq[j])).collect();
        let dq: Vec<Dual64> = (0..m).map(|j| Dual64::new(p.dq[j], p.ddq[j])).collect();
        let qs: Vec<f64> = q.iter().map(|d| d.re).collect();
        let mut pose = ChainPose::default();
        self.chain.pose(&qs, &mut pose);
        // Heading rate of each link per ṡ.
        let mut dpsi = vec![Dual64::from(0.0); m + 1];
        for l in 1..=m {
            dpsi[l] = dpsi[l - 1] + dq[l - 1];
        }
        // The first input wheel's rate per ṡ from φ′ = kₙ Π cos θ ρ₁ (equal radii; kₙ = Π η₁).
        let k_n: f64 = self.shafts_eta1_product();
        let cos_prod = q.iter().fold(Dual64::from(1.0), |a, t| a * t.cos());
        let mut rho = Dual64::new(p.dphi, p.ddphi) / (cos_prod * k_n);

        // Joint torques of the chain with the balls aboard: τ = M θ′ s̈ + (M θ″ + h(θ, θ′)) ṡ².
        let mut mm = DMatrix::zeros(m, m);
        let mut h = vec![0.0; m];
        self.chain_with_balls
            .mass_and_bias(&pose, &p.dq[..m], &mut mm, &mut h);
        let mut tau: Vec<Affine> = (0..m)
            .map(|j| {
                let (mut au, mut ax) = (0.0, h[j]);
                for i in 0..m {
                    au += mm[(j, i)] * p.dq[i];
                    ax += mm[(j, i)] * p.ddq[i];
                }
                Affine {
                    u: au,
                    x: ax,
                    c: 0.0,
                }
            })
            .collect();
        if self.is_rig() {
            tau.iter_mut().for_each(|t| *t = Affine::default());
        }
        for (j, &e) in extra.iter().enumerate().skip(1).take(m.saturating_sub(1)) {
            tau[j] = tau[j] + Affine::constant(e);
        }

        // Gear by gear, forward for the kinematics.
        struct GearKin {
            frames: [Frame; 5],
            /// Wheel rates per ṡ (relative to their links) and their s-derivatives.
            w: [Dual64; 5],
            /// Ball angular velocity per ṡ: Ω about the IW axle, and the output link's z rate.
            omega: Dual64,
            x_axle: Vector,
            dpsi_out: Dual64,
            dpsi_in: Dual64,
        }
        let mut kin = Vec::with_capacity(m);
        for g in 0..m {
            let geo = &self.gears[g];
            let f = pose.frame(geo.prev);
            let centre = f.o + f.rot() * geo.centre_local;
            let frames: [Frame; 5] = std::array::from_fn(|w| {
                let (c_w, a, _) = self.wheel_in_world(g, w, &self.initial.gears[g], &pose);
                let cp = self.contact.locate(centre, c_w, a);
                Frame {
                    n: cp.normal,
                    t: cp.t_roll,
                    l: cp.t_lat,
                    axis: a,
                    link: geo.wheels[w].link,
                }
            });
            let x_axle = frames[IW].axis;
            let omega = -rho * (r_w / r_b);
            let (dpsi_in, dpsi_out) = (dpsi[geo.prev], dpsi[geo.prev + 1]);
            // No slip: ω_k = −R ((Ω − ψ̇_link ẑ) × n)·t / r for every wheel.
            let w: [Dual64; 5] = std::array::from_fn(|wi| {
                let fr = &frames[wi];
                let dpsi_link = dpsi[fr.link];
                let rel_x = omega;
                let rel_z = dpsi_out - dpsi_link;
                let ax = x_axle.cross(fr.n).dot(fr.t);
                let az = Vector::Z.cross(fr.n).dot(fr.t);
                -(rel_x * ax + rel_z * az) * (r_b / r_w)
            });
            kin.push(GearKin {
                frames,
                w,
                omega,
                x_axle,
                dpsi_out,
                dpsi_in,
            });
            if g + 1 < m {
                rho = w[OW1] * self.shafts[2 * g + 1].eta;
            }
        }

        // Gear by gear, backward for the forces.
        let nominal = self.nominal_normals();
        let mut contacts = vec![[ContactDemand::default(); 5]; m];
        let mut iw_shaft_next = Affine::default(); // what gear g+1's input wheel needs
        let mut iw_motor = Affine::default();
        let mut joint1_friction = Affine::default();
        for g in (0..m).rev() {
            let kg = &kin[g];
            let fr = &kg.frames;
            let accel = |d: Dual64| Affine {
                u: d.re,
                x: d.eps,
                c: 0.0,
            };
            // Spin, rolling speed and the law's steady spin moment at each contact.
            let mut spin_m = [0.0; 5];
            for wi in 0..5 {
                let om_b = kg.x_axle * kg.omega.re + Vector::Z * kg.dpsi_out.re;
                let om_w = fr[wi].axis * kg.w[wi].re + Vector::Z * dpsi[fr[wi].link].re;
                let spin = (om_b - om_w).dot(fr[wi].n);
                let speed = kg.w[wi].re.abs() * r_w;
                let creep = if speed > 1e-12 { spin / speed } else { 0.0 };
                let patch = self.contact.hertz.patch(nominal[wi]);
                let st = self.contact.steady(
                    &ContactKinematics {
                        slip_velocity: [0.0, 0.0],
                        spin_rate: spin,
                        rolling_speed: speed,
                        surfaces_along_x: kg.w[wi].re > 0.0,
                    },
                    &patch,
                );
                spin_m[wi] = st.spin_torque;
                contacts[g][wi].speed = speed;
                contacts[g][wi].spin = spin;
                contacts[g][wi].spin_creepage = creep;
                contacts[g][wi].surfaces_along_x = kg.w[wi].re > 0.0;
                contacts[g][wi].spin_moment = st.spin_torque;
            }
            // Torque the ball applies to each wheel about its axle (T = I ω̇ + load), and the
            // rolling traction on the ball, −T/r along t.
            let mut load = [Affine::default(); 5];
            if g + 1 < m {
                load[OW2] = tau[g + 1] * self.shafts[2 * g].eta;
                load[OW1] = iw_shaft_next * self.shafts[2 * g + 1].eta;
            }
            if let Some(l) = &self.load {
                // The rig: its path parameter is time, and OW₁ carries the load.
                load[OW1] = Affine::constant(-l.torque(p.s));
            }
            let mut roll = [Affine::default(); 5];
            for wi in [SW1, OW1, OW2, SW2] {
                let t_ball = accel(kg.w[wi]) * k.i_wheel + load[wi];
                roll[wi] = -(t_ball * (1.0 / r_w));
            }
            // The ball: I_b ω̇ = Σ −R n × f + Σ M n. Its angular acceleration, per component.
            let om_dot = {
                // d/dt(Ω x_axle + ψ̇_out z) = Ω̇ x_axle + Ω ψ̇_in (z × x_axle) + ψ̈_out z.
                let y_axle = Vector::Z.cross(kg.x_axle);
                AffineVec::along(kg.x_axle, accel(kg.omega))
                    .add(AffineVec::along(
                        y_axle,
                        Affine {
                            u: 0.0,
                            x: kg.omega.re * kg.dpsi_in.re,
                            c: 0.0,
                        },
                    ))
                    .add(AffineVec::along(Vector::Z, accel(kg.dpsi_out)))
            };
            // Moments known so far: the rolling tractions of SW₁, OW₁, OW₂, SW₂ and the spin
            // moments; the rest — the IW's rolling traction, the lateral tractions — balance
            // I_b ω̇ minus them.
            let mut known = AffineVec::default();
            for wi in [SW1, OW1, OW2, SW2] {
                known = known.add(AffineVec::along(-fr[wi].n.cross(fr[wi].t) * r_b, roll[wi]));
            }
            for wi in 0..5 {
                known = known.add(AffineVec::along(fr[wi].n, Affine::constant(spin_m[wi])));
            }
            let rest = AffineVec([
                om_dot.0[0] * k.i_ball - known.0[0],
                om_dot.0[1] * k.i_ball - known.0[1],
                om_dot.0[2] * k.i_ball - known.0[2],
            ]);
            // Unknowns y = (f_IW,roll, lateral ×5): A y = rest, the smallest Σ lateral².
            let mut a = DMatrix::zeros(3, 6);
            let col = |v: Vector| -> [f64; 3] { [v.x, v.y, v.z] };
            let m_roll = col(-fr[IW].n.cross(fr[IW].t) * r_b);
            for i in 0..3 {
                a[(i, 0)] = m_roll[i];
            }
            for wi in 0..5 {
                let ml = col(-fr[wi].n.cross(fr[wi].l) * r_b);
                for i in 0..3 {
                    a[(i, 1 + wi)] = ml[i];
                }
            }
            let weights = [1e-9, 1.0, 1.0, 1.0, 1.0, 1.0];
            let solve = |b: Vector3<f64>| -> [f64; 6] {
                let mut awa = Matrix3::zeros();
                for i in 0..3 {
                    for j in 0..3 {
                        awa[(i, j)] = (0..6).map(|c| a[(i, c)] * a[(j, c)] / weights[c]).sum();
                    }
                }
                let lam = awa.lu().solve(&b).unwrap_or_else(Vector3::zeros);
                std::array::from_fn(|c| {
                    (0..3).map(|i| a[(i, c)] * lam[i]).sum::<f64>() / weights[c]
                })
            };
            let y = rest.map(solve);
            roll[IW] = y[0];
            let lateral: [Affine; 5] = std::array::from_fn(|wi| y[1 + wi]);
            // Force balance: m (a_c − g) = Σ N n + Σ f, with the springs' forces at SW₁, SW₂.
            let mut sum_f = AffineVec::default();
            for wi in 0..5 {
                sum_f = sum_f
                    .add(AffineVec::along(fr[wi].t, roll[wi]))
                    .add(AffineVec::along(fr[wi].l, lateral[wi]));
            }
            let spring = |tip: usize| self.spring.elastic_force(self.initial.gears[g].tips[tip].s);
            let (n_sw1, n_sw2) = (spring(0), spring(1));
            sum_f = sum_f
                .add(AffineVec::along(fr[SW1].n, Affine::constant(n_sw1)))
                .add(AffineVec::along(fr[SW2].n, Affine::constant(n_sw2)));
            let acc_c = self.centre_acceleration(&pose, p, g);
            let need = AffineVec([
                acc_c.0[0] * k.m_ball - sum_f.0[0] - Affine::constant(k.m_ball * self.gravity.x),
                acc_c.0[1] * k.m_ball - sum_f.0[1] - Affine::constant(k.m_ball * self.gravity.y),
                acc_c.0[2] * k.m_ball - sum_f.0[2] - Affine::constant(k.m_ball * self.gravity.z),
            ]);
            let nm = Matrix3::from_columns(&[
                Vector3::new(fr[IW].n.x, fr[IW].n.y, fr[IW].n.z),
                Vector3::new(fr[OW1].n.x, fr[OW1].n.y, fr[OW1].n.z),
                Vector3::new(fr[OW2].n.x, fr[OW2].n.y, fr[OW2].n.z),
            ]);
            let lu = nm.lu();
            let n = need.map(|b| {
                let x = lu.solve(&b).unwrap_or_else(Vector3::zeros);
                [x[0], x[1], x[2]]
            });
            let normals = [
                n[0],
                Affine::constant(n_sw1),
                n[1],
                n[2],
                Affine::constant(n_sw2),
            ];
            for wi in 0..5 {
                let c = &mut contacts[g][wi];
                c.roll = roll[wi];
                c.lateral = lateral[wi];
                c.normal = normals[wi];
                c.axes = [fr[wi].t, fr[wi].l, fr[wi].n];
            }
            // The input wheel's axle torque: its inertia and what the ball takes (T = −r f).
            let t_ball_iw = -(roll[IW] * r_w);
            let iw_axle = accel(kg.w[IW]) * k.i_wheel - t_ball_iw;
            // The pole contacts' spin moments pass through the ball to the output link: the
            // joint must overcome them.
            let pole = Affine::constant((0..2).map(|wi| spin_m[wi] * fr[wi].n.z).sum::<f64>());
            if g == 0 {
                iw_motor = iw_axle;
                joint1_friction = -pole;
            } else {
                tau[g] = tau[g] - pole;
            }
            iw_shaft_next = iw_axle;
        }
        let motor1 = if self.is_rig() {
            Affine::default()
        } else {
            tau[0] + joint1_friction
        };
        let rho1 = kin[0].w[IW].re;
        let mut joint_torques = tau;
        if let Some(t) = joint_torques.first_mut() {
            *t = motor1;
        }
        Demand {
            joint_torques,
            contacts,
            motors: [
                MotorDemand {
                    torque: motor1,
                    speed: if self.is_rig() { 0.0 } else { p.dq[0] },
                },
                MotorDemand {
                    torque: iw_motor,
                    speed: rho1,
                },
            ],
        }
    }

    /// Π η₁ over the shafts from each OW₁ to the next input wheel: the φ encoder's ratio to
    /// the first input wheel at θ = 0 (kₙ of (11), with equal radii).
    fn shafts_eta1_product(&self) -> f64 {
        self.params.eta1.iter().product()
    }

    /// The springs' nominal normal forces at each contact: SW₁'s preload on IW and SW₁, SW₂'s
    /// on SW₂ and /√2 on each output wheel [N].
    fn nominal_normals(&self) -> [f64; 5] {
        let f = self.preload_n;
        let e = f / 2f64.sqrt();
        [f, f, e, e, f]
    }

    /// The acceleration of gear g's centre (joint g+1) along the path, per component.
    fn centre_acceleration(&self, pose: &ChainPose, p: &PathPoint, g: usize) -> AffineVec {
        if self.is_rig() {
            return AffineVec::default();
        }
        let c = pose.origin(self.gears[g].prev + 1);
        let l = self.gears[g].prev; // the centre rides on link `l` (its far end)
                                    // a = Σ ẑ×(c − Jⱼ)(θ″ⱼṡ² + θ′ⱼs̈) + the centripetal part at θ̈ = 0 (per ṡ²).
        let mut lin_u = Vector::ZERO;
        let mut lin_x = Vector::ZERO;
        for j in 0..l {
            let col = pose.column(l, j, c);
            lin_u += col * p.dq[j];
            lin_x += col * p.ddq[j];
        }
        let v = pose.point_velocity(l, c, &p.dq);
        let mut cent = Vector::ZERO;
        for i in 0..l {
            // Joint i's position (the origin of link i+1) rides on link i.
            let v_joint = pose.point_velocity(i, pose.origin(i + 1), &p.dq);
            cent += Vector::Z.cross(v - v_joint) * p.dq[i];
        }
        AffineVec([
            Affine {
                u: lin_u.x,
                x: lin_x.x + cent.x,
                c: 0.0,
            },
            Affine {
                u: lin_u.y,
                x: lin_x.y + cent.y,
                c: 0.0,
            },
            Affine {
                u: lin_u.z,
                x: lin_x.z + cent.z,
                c: 0.0,
            },
        ])
    }
}
