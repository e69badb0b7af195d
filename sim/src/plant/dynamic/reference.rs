//! The one-gear rig's quasi-static steady state: the reference the dynamic plant's ratio error
//! is checked against, and the split of that error into its parts.
//!
//! The rig turns steadily: IW at ρ, the ball and the free wheels at constant rates, nothing
//! accelerating. Its steady state is then the root of twelve equations in twelve unknowns —
//! the ball's centre (3) and the two spring tips' travel (2), which set every contact's
//! geometry and Hertz normal force exactly as the plant's model computes them
//! ([`super::contact::ContactModel::locate`], the normal law at zero rate), the ball's angular
//! velocity Ω (3) and the rates of SW₁, OW₁, OW₂, SW₂ (4):
//!
//! - the ball's forces balance (normal and tangential forces at the five contacts, its weight);
//! - each tip's spring balances its contact's push along the guide (and the wheel's weight);
//! - the ball's moments balance (tangential forces about the centre, spin moments);
//! - each free wheel's axle torque is zero, OW₁'s is the load.
//!
//! The tangential forces come from a steady creep law at each contact's creepages — FASTSIM
//! ([`nhsim_contact::fastsim`]) for the reference, the plant's own law's steady state to tell
//! the law from the dynamics, or rigid rolling for the geometry's share — so that the plant and
//! the reference share geometry, normal law and Kalker's coefficients, and differ only where
//! the runtime law differs from FASTSIM and where the plant is not steady. Newton's method on
//! a finite-difference Jacobian, from rigid rolling on the undeformed geometry.

use super::model::{GearModel, IW, OW1, OW2, SW1, SW2};
use super::state::GearState;
use nalgebra::{DMatrix, DVector};
use nhsim_contact::fastsim::Fastsim;
use nhsim_contact::ContactKinematics;
use rapier3d_f64::math::Vector;

/// How one contact's tangential traction is computed in the steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SteadyLaw {
    /// Kalker's simplified theory on the Hertz bound (the reference).
    Fastsim,
    /// The plant's traction law at its steady state.
    Runtime,
}

/// The rig's steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct RigSteady {
    /// ω_OW₁/ρ.
    pub ratio: f64,
    /// ratio/cos α − 1 (the plant's `rig.ratio_error`).
    pub ratio_error: f64,
    /// The ratio error's parts.
    pub split: RatioSplit,
    /// The ball centre's offset from the model's initial centre [m].
    pub ball_offset_m: [f64; 3],
    /// Normal force per contact, IW, SW₁, OW₁, OW₂, SW₂ [N].
    pub normal_n: [f64; 5],
    /// Creepages (ξ, η along the contact's rolling and lateral axes; φ [rad/m]) per contact.
    pub creepage: [[f64; 3]; 5],
    /// OW₁'s contact latitude: π/2 less the angle between the ball's axis Ω and its radius
    /// to OW₁'s contact point [rad] (α on the undeformed rig, where OW₁ turns at cos α).
    pub ow1_latitude_rad: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// The solution in the solver's unknowns (ball offset and tip travel [µm], Ω and the free
    /// wheels' rates [rad/s]), for a warm start.
    pub unknowns: [f64; 12],
}

/// The ratio error's parts (each a ratio error; they add up to the whole).
///
/// The geometry's share is the ratio of rolling without creep on the loaded geometry (the
/// rates that null the rolling and lateral slip at all five contacts in the least-squares
/// sense weighted by Kalker's stiffnesses, spin free); of it, the contact-angle shift is
/// cos(α + Δα)/cos α − 1 with Δα OW₁'s latitude shift, the rest the rolling radii and the
/// tilt of the ball's axis. The creep's share is the rest of the error: IW's and OW₁'s
/// longitudinal creepages carry the ball's and OW₁'s surface speeds directly (+ξ_IW and −ξ_OW₁
/// along the surfaces' passage); what remains is the other contacts' creep tilting the
/// ball's axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RatioSplit {
    /// The shift of OW₁'s contact latitude by the elastic approach.
    pub contact_angle: f64,
    /// The rolling radii and the ball's axis on the loaded geometry.
    pub radii_and_axis: f64,
    /// IW's longitudinal creep.
    pub iw_creep: f64,
    /// OW₁'s longitudinal creep.
    pub ow1_creep: f64,
    /// The other contacts' creep (SW₁, OW₂, SW₂) and the interactions.
    pub rest: f64,
}

/// Why the steady state was not found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyError {
    /// The model is not the one-gear rig.
    #[error("the quasi-static steady state is defined for the one-gear test rig only")]
    NotARig,
    /// Newton's method did not converge.
    #[error("the rig's steady state did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// The scaled residual's norm at the end.
        residual: f64,
    },
}

/// The twelve unknowns, scaled: ball offset and tip travel in µm, rates in rad/s.
const N_UNKNOWNS: usize = 12;
const MICRON: f64 = 1e-6;

impl GearModel {
    /// The rig's quasi-static steady state with `laws[k]` at contact k (IW, SW₁, OW₁, OW₂,
    /// SW₂), under its full load.
    pub fn rig_steady(&self, laws: [SteadyLaw; 5]) -> Result<RigSteady, SteadyError> {
        self.rig_steady_from(laws, None)
    }

    /// [`Self::rig_steady`] from the solution `start` (a warm start; None: rigid rolling on
    /// the undeformed geometry).
    pub fn rig_steady_from(
        &self,
        laws: [SteadyLaw; 5],
        start: Option<&RigSteady>,
    ) -> Result<RigSteady, SteadyError> {
        let rig = self.params.rig.ok_or(SteadyError::NotARig)?;
        let solver = Steady {
            model: self,
            laws,
            rho: rig.input_speed_radps,
            load: self.load.map_or(0.0, |l| l.torque(f64::INFINITY)),
        };
        let mut x = match start {
            Some(s) => DVector::from_row_slice(&s.unknowns),
            None => solver.rigid_start(),
        };
        let mut r = solver.residual(&x).0;
        let mut iterations = 0;
        let tol = 1e-9;
        while r.norm() > tol && iterations < 100 {
            iterations += 1;
            let jac = solver.jacobian(&x, &r);
            let Some(mut dx) = jac.lu().solve(&(-&r)) else {
                break;
            };
            // A trust region on the geometry: at most half a micrometre a step, so that no
            // contact is lost on the way.
            let big = (0..5).map(|i| dx[i].abs()).fold(0.0, f64::max);
            if big > 0.5 {
                dx *= 0.5 / big;
            }
            // Backtracking on the residual's norm.
            let mut step = 1.0;
            let r0 = r.norm();
            loop {
                let xt = &x + &dx * step;
                let rt = solver.residual(&xt).0;
                if rt.norm() < r0 || step < 1e-3 {
                    x = xt;
                    r = rt;
                    break;
                }
                step *= 0.5;
            }
        }
        let converged = r.norm() <= 1e-8;
        if !converged {
            return Err(SteadyError::NoConvergence {
                iterations,
                residual: r.norm(),
            });
        }
        let (_, info) = solver.residual(&x);
        let ratio = x[8] / solver.rho;
        let cos_a = rig.alpha_rad.cos();
        let latitude = std::f64::consts::FRAC_PI_2 - info.ow1_polar;
        let ratio_error = ratio / cos_a - 1.0;
        let geometric = solver.rolling_ratio(&x) / cos_a - 1.0;
        let angle = latitude.cos() / cos_a - 1.0;
        let iw = info.sense[IW] * info.creepage[IW][0];
        let ow = -info.sense[OW1] * info.creepage[OW1][0];
        let split = RatioSplit {
            contact_angle: angle,
            radii_and_axis: geometric - angle,
            iw_creep: iw,
            ow1_creep: ow,
            rest: ratio_error - geometric - iw - ow,
        };
        Ok(RigSteady {
            ratio,
            ratio_error,
            split,
            ball_offset_m: [x[0] * MICRON, x[1] * MICRON, x[2] * MICRON],
            normal_n: info.normal,
            creepage: info.creepage,
            ow1_latitude_rad: latitude,
            iterations,
            unknowns: std::array::from_fn(|i| x[i]),
        })
    }
}

impl RigSteady {
    /// The shift Δα of OW₁'s contact latitude from the nominal α [rad]; OW₁ then turns at
    /// cos(α + Δα), a ratio error of about −tan α Δα.
    pub fn contact_angle_shift_rad(&self, alpha_rad: f64) -> f64 {
        self.ow1_latitude_rad - alpha_rad
    }
}

/// What one evaluation of the residual found at the contacts.
#[derive(Debug, Clone, Copy, Default)]
struct ContactInfo {
    normal: [f64; 5],
    creepage: [[f64; 3]; 5],
    /// +1 where the surfaces pass along the contact's rolling axis, −1 against it.
    sense: [f64; 5],
    ow1_polar: f64,
}

struct Steady<'a> {
    model: &'a GearModel,
    laws: [SteadyLaw; 5],
    /// IW's rate [rad/s].
    rho: f64,
    /// The load torque on OW₁ [N·m].
    load: f64,
}

/// The free wheels (IW is driven).
const FREE: [usize; 4] = [SW1, OW1, OW2, SW2];

impl Steady<'_> {
    /// The model's initial geometry, rolling without creep.
    fn rigid_start(&self) -> DVector<f64> {
        let m = self.model;
        let mut x = DVector::zeros(N_UNKNOWNS);
        let r_w = m.contact.wheel_radius_m;
        let r_b = m.contact.ball_radius_m;
        let gear = &m.initial.gears[0];
        let c = gear.ball.pos;
        let (_, a_iw, _) = m.wheel_in_world(0, IW, gear, &m.pose0);
        let omega = -self.rho * (r_w / r_b) * a_iw;
        x[5] = omega.x;
        x[6] = omega.y;
        x[7] = omega.z;
        for k in FREE {
            let (w, a, _) = m.wheel_in_world(0, k, gear, &m.pose0);
            let cp = m.contact.locate(c, w, a);
            let vb = omega.cross(cp.point - c).dot(cp.t_roll);
            let per = a.cross(cp.point - w).dot(cp.t_roll);
            if let Some(i) = Self::rate_index(k) {
                x[i] = if per.abs() > 0.0 { vb / per } else { 0.0 };
            }
        }
        x
    }

    /// Free wheel k's unknown's index (OW₁ at 8, then SW₁, OW₂, SW₂).
    fn rate_index(k: usize) -> Option<usize> {
        match k {
            OW1 => Some(8),
            SW1 => Some(9),
            OW2 => Some(10),
            SW2 => Some(11),
            _ => None,
        }
    }

    /// The ball's centre and the gear state (tips moved) that the unknowns `x` set.
    fn geometry(&self, x: &DVector<f64>) -> (Vector, GearState) {
        let mut gear = self.model.initial.gears[0];
        let c = gear.ball.pos + Vector::new(x[0], x[1], x[2]) * MICRON;
        gear.tips[0].s += x[3] * MICRON;
        gear.tips[1].s += x[4] * MICRON;
        (c, gear)
    }

    /// The scaled residual at `x`: forces [N], moments and torques over the ball's radius [N].
    fn residual(&self, x: &DVector<f64>) -> (DVector<f64>, ContactInfo) {
        let m = self.model;
        let r_b = m.contact.ball_radius_m;
        let (c, gear) = self.geometry(x);
        let omega = Vector::new(x[5], x[6], x[7]);
        let mut force = m.masses.m_ball * m.gravity;
        let mut moment = Vector::ZERO;
        let mut res = DVector::zeros(N_UNKNOWNS);
        let mut info = ContactInfo::default();
        for k in 0..5 {
            let (w, a, guide) = m.wheel_in_world(0, k, &gear, &m.pose0);
            let rate = Self::rate_index(k).map_or(self.rho, |i| x[i]);
            let cp = m.contact.locate(c, w, a);
            let n_force = if cp.delta > 0.0 {
                m.contact.normal.force(cp.delta, 0.0).max(0.0)
            } else {
                0.0
            };
            let r_ball = cp.point - c;
            let r_wheel = cp.point - w;
            let v_ball = omega.cross(r_ball);
            let v_wheel = (a * rate).cross(r_wheel);
            let rel = v_ball - v_wheel;
            let mean = 0.5 * (v_ball + v_wheel);
            let mean_t = mean - cp.normal * mean.dot(cp.normal);
            let speed = mean_t.length();
            let spin = (omega - a * rate).dot(cp.normal);
            let (ft, fl, mz) = if n_force > 0.0 {
                self.traction(
                    k,
                    n_force,
                    rel.dot(cp.t_roll),
                    rel.dot(cp.t_lat),
                    spin,
                    speed,
                    mean.dot(cp.t_roll) > 0.0,
                )
            } else {
                (0.0, 0.0, 0.0)
            };
            if speed > 0.0 {
                info.creepage[k] = [
                    rel.dot(cp.t_roll) / speed,
                    rel.dot(cp.t_lat) / speed,
                    spin / speed,
                ];
            }
            info.normal[k] = n_force;
            info.sense[k] = if mean.dot(cp.t_roll) > 0.0 { 1.0 } else { -1.0 };
            if k == OW1 {
                let axis = omega.normalize_or_zero();
                info.ow1_polar = r_ball.normalize_or_zero().dot(axis).clamp(-1.0, 1.0).acos();
            }
            // On the ball.
            let f = cp.normal * n_force + cp.t_roll * ft + cp.t_lat * fl;
            force += f;
            moment += r_ball.cross(f) + cp.normal * mz;
            // On the wheel: the reaction, about its axle.
            if let Some(i) = Self::rate_index(k) {
                let mut tau = r_wheel.cross(-f).dot(a) - mz * cp.normal.dot(a);
                if k == OW1 {
                    tau += self.load;
                }
                res[i] = tau / r_b;
            }
            if let Some(dir) = guide {
                let s = if k == SW1 { 0 } else { 1 };
                res[3 + s] = m.spring.elastic_force(gear.tips[s].s)
                    + m.masses.m_wheel * m.gravity.dot(dir)
                    - f.dot(dir);
            }
        }
        for i in 0..3 {
            res[i] = force[i];
            res[5 + i] = moment[i] / r_b;
        }
        (res, info)
    }

    /// Tangential force (rolling, lateral) and spin moment on the ball at contact `k`.
    #[allow(clippy::too_many_arguments)]
    fn traction(
        &self,
        k: usize,
        normal: f64,
        slip_roll: f64,
        slip_lat: f64,
        spin: f64,
        speed: f64,
        surfaces_along_x: bool,
    ) -> (f64, f64, f64) {
        let contact = &self.model.contact;
        let patch = contact.hertz.patch(normal);
        let law = &contact.law;
        match self.laws[k] {
            SteadyLaw::Runtime => {
                let t = contact.steady(
                    &ContactKinematics {
                        slip_velocity: [slip_roll, slip_lat],
                        spin_rate: spin,
                        rolling_speed: speed,
                        surfaces_along_x,
                    },
                    &patch,
                );
                (t.force[0], t.force[1], t.spin_torque)
            }
            SteadyLaw::Fastsim => {
                let fs = Fastsim::new(
                    patch.a_x,
                    patch.a_y,
                    normal,
                    law.mu,
                    law.moduli.g_combined,
                    law.creep.into(),
                );
                let v = speed.max(1e-12);
                // FASTSIM's x runs against the surfaces' passage (particles enter at x = +a):
                // turned half round when they pass along +t_roll.
                let sg = if surfaces_along_x { -1.0 } else { 1.0 };
                let r = fs.solve(sg * slip_roll / v, sg * slip_lat / v, spin / v);
                (sg * r.fx, sg * r.fy, r.mz)
            }
        }
    }

    /// ω_OW₁/ρ of rolling without creep on the geometry of `x`: the ball's Ω and the free
    /// wheels' rates that null the rolling and lateral slip at the five contacts in the
    /// least-squares sense, each row weighted by the square root of its Kalker stiffness.
    fn rolling_ratio(&self, x: &DVector<f64>) -> f64 {
        let m = self.model;
        let (c, gear) = self.geometry(x);
        let law = &m.contact.law;
        let mut a = DMatrix::zeros(10, 7);
        let mut b = DVector::zeros(10);
        for k in 0..5 {
            let (w, axle, _) = m.wheel_in_world(0, k, &gear, &m.pose0);
            let cp = m.contact.locate(c, w, axle);
            let n_force = m.contact.normal.force(cp.delta.max(0.0), 0.0).max(0.0);
            let cc = m.contact.hertz.patch(n_force.max(1e-9)).c();
            let g = law.moduli.g_combined * cc * cc;
            for (row, (t, coeff)) in [(cp.t_roll, law.creep.c11), (cp.t_lat, law.creep.c22)]
                .into_iter()
                .enumerate()
            {
                let i = 2 * k + row;
                let wt = (g * coeff).sqrt();
                let rb = (cp.point - c).cross(t);
                a[(i, 0)] = wt * rb.x;
                a[(i, 1)] = wt * rb.y;
                a[(i, 2)] = wt * rb.z;
                let per = axle.cross(cp.point - w).dot(t);
                match Self::rate_index(k) {
                    Some(j) => a[(i, 3 + j - 8)] = -wt * per,
                    None => b[i] = wt * self.rho * per,
                }
            }
        }
        let y = a
            .svd(true, true)
            .solve(&b, 1e-14)
            .unwrap_or_else(|_| DVector::zeros(7));
        y[3] / self.rho
    }

    /// The residual's Jacobian by forward differences.
    fn jacobian(&self, x: &DVector<f64>, r: &DVector<f64>) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(N_UNKNOWNS, N_UNKNOWNS);
        for j in 0..N_UNKNOWNS {
            let h = if j < 5 {
                1e-5
            } else {
                1e-7 * x[j].abs().max(1.0)
            };
            let mut xp = x.clone();
            xp[j] += h;
            let rp = self.residual(&xp).0;
            for i in 0..N_UNKNOWNS {
                jac[(i, j)] = (rp[i] - r[i]) / h;
            }
        }
        jac
    }
}
