//! What the mechanism can pass, against what a planned motion asks of it ([`super::demand`]):
//! each contact's traction capacity from the contact law — the steady tangential force at the
//! plant's gross-slip threshold, with the contact's spin creepage taking its share of the
//! friction budget, at the contact's normal force (which the wedge moves) — and the motors'
//! torque and speed limits.
//!
//! Two uses: [`GearModel::margins`] evaluates one instant of a timed motion (the feasibility
//! report), and [`GearModel::limit_rows`] turns a path point into linear constraints on
//! (s̈, ṡ²) for time-optimal scaling: every contact's traction within `margin` × capacity
//! (its disc approximated from inside by a polygon), every motor's torque and speed within
//! `margin` × its limit.

use super::chain::ChainPose;
use super::contact::GROSS_SLIP_MIN_SPEED_MPS;
use super::demand::{Affine, Demand};
use super::feasibility::Assess;
use super::model::GearModel;
use crate::control::path::Path;
use crate::control::path::PathPoint;
use crate::control::topp::{LimitRow, PathLimits, Profile};
use nalgebra::DMatrix;

/// Sides of the polygon that approximates a contact's friction disc from inside.
pub const DISC_SIDES: usize = 16;

/// The margins of one instant: required over available, per contact and per motor.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Margins {
    /// Per gear and contact: |traction required| / capacity (> 1: gross slip).
    pub contacts: Vec<[f64; 5]>,
    /// Per gear and contact: the capacity [N].
    pub capacity_n: Vec<[f64; 5]>,
    /// Per motor (joint 1, input wheel): |torque| / limit.
    pub torque: [f64; 2],
    /// Per motor: |speed| / limit.
    pub speed: [f64; 2],
}

impl Margins {
    /// The largest of every ratio: contacts, motor torques and speeds.
    pub fn peak(&self) -> f64 {
        self.contacts
            .iter()
            .flat_map(|g| g.iter())
            .chain(self.torque.iter())
            .chain(self.speed.iter())
            .cloned()
            .fold(0.0, f64::max)
    }
}

impl GearModel {
    /// Capacity of a contact [N] at normal force `normal` while rolling at `speed` [m/s] and
    /// spinning at `spin` [rad/s], in traction direction `dir` (rolling, lateral; unit): the
    /// steady traction at the plant's gross-slip threshold, a slip of
    /// max(`gross_slip_creepage` × speed, 1 mm/s).`along`: the surfaces pass through the patch along its rolling
    /// axis (the sense of the lateral–spin coupling).
    fn capacity(&self, normal: f64, speed: f64, spin: f64, along: bool, dir: [f64; 2]) -> f64 {
        if normal <= 0.0 {
            return 0.0;
        }
        let slip = (self.contact.gross_slip_creepage * speed).max(GROSS_SLIP_MIN_SPEED_MPS);
        let patch = self.contact.hertz.patch(normal);
        nhsim_contact::traction::capacity_of(
            |kin| self.contact.steady(kin, &patch),
            speed,
            slip,
            spin,
            along,
            dir,
        )
    }

    /// Margins of the demand `d` at s̈ = `u`, ṡ = `sd`.
    pub fn margins(&self, d: &Demand, u: f64, sd: f64) -> Margins {
        let x = sd * sd;
        let mut m = Margins {
            contacts: vec![[0.0; 5]; d.contacts.len()],
            capacity_n: vec![[0.0; 5]; d.contacts.len()],
            ..Default::default()
        };
        for (g, gear) in d.contacts.iter().enumerate() {
            for (k, c) in gear.iter().enumerate() {
                let (fr, fl) = (c.roll.at(u, x), c.lateral.at(u, x));
                let f = fr.hypot(fl);
                let dir = if f > 0.0 {
                    [fr / f, fl / f]
                } else {
                    [1.0, 0.0]
                };
                let cap = self.capacity(
                    c.normal.at(u, x),
                    c.speed * sd,
                    c.spin * sd,
                    c.surfaces_along_x,
                    dir,
                );
                m.capacity_n[g][k] = cap;
                m.contacts[g][k] = if cap > 0.0 { f / cap } else { f64::INFINITY };
            }
        }
        for (i, (md, servo)) in d
            .motors
            .iter()
            .zip([&self.joint_motor, &self.wheel_motor])
            .enumerate()
        {
            m.torque[i] = md.torque.at(u, x).abs() / servo.torque_limit_n_m;
            m.speed[i] = (md.speed * sd).abs() / servo.speed_limit_radps;
        }
        m
    }

    /// The constraints on (s̈, ṡ²) that keep the demand `d` within `margin` of every
    /// capacity, and the largest ṡ² the motors' speed limits allow.
    ///
    /// A contact's capacity is taken as κ N with κ its capacity per newton at the nominal normal
    /// force in each direction, so the wedge (N depends on the tractions) stays linear. It is
    /// evaluated at the fastest speed the motors allow here, where the gross-slip threshold
    /// (1 % of the rolling speed, at least 1 mm/s) leaves the least: below it, it only grows.
    pub fn limit_rows(&self, d: &Demand, margin: f64, rows: &mut Vec<LimitRow>) -> f64 {
        rows.clear();
        let mut x_max = f64::INFINITY;
        for (md, servo) in d.motors.iter().zip([&self.joint_motor, &self.wheel_motor]) {
            if md.speed != 0.0 {
                let v = margin * servo.speed_limit_radps / md.speed.abs();
                x_max = x_max.min(v * v);
            }
        }
        let sd_ref = if x_max.is_finite() { x_max.sqrt() } else { 1.0 };
        let inside = (std::f64::consts::PI / DISC_SIDES as f64).cos();
        for gear in &d.contacts {
            for c in gear {
                let n0 = c.normal.at(0.0, 0.0).max(1e-9);
                for side in 0..DISC_SIDES {
                    let ang = 2.0 * std::f64::consts::PI * side as f64 / DISC_SIDES as f64;
                    let dir = [ang.cos(), ang.sin()];
                    let kappa = self.capacity(
                        n0,
                        c.speed * sd_ref,
                        c.spin * sd_ref,
                        c.surfaces_along_x,
                        dir,
                    ) / n0;
                    // dir·F ≤ margin cos(π/K) κ N.
                    let lhs: Affine =
                        c.roll * dir[0] + c.lateral * dir[1] - c.normal * (margin * inside * kappa);
                    rows.push(LimitRow {
                        a: lhs.u,
                        b: lhs.x,
                        c: lhs.c,
                    });
                }
            }
        }
        for (md, servo) in d.motors.iter().zip([&self.joint_motor, &self.wheel_motor]) {
            let lim = margin * servo.torque_limit_n_m;
            for sign in [1.0, -1.0] {
                let t = md.torque * sign;
                rows.push(LimitRow {
                    a: t.u,
                    b: t.x,
                    c: t.c - lim,
                });
            }
        }
        x_max
    }
}

impl GearModel {
    /// The period of the slowest mode of the passive joints on their shafts at configuration
    /// `q` [s]: each passive joint is driven through its shaft (stiffness k at the output) by
    /// an output wheel that rolls with the gear, joint 1 follows its velocity servo, so the
    /// modes solve k x = ω² M_pp x with M_pp the passive joints' block of the chain's mass
    /// matrix (balls aboard), and the slowest has T = 2π √(λ_max(M_pp)/k). The shafts are the
    /// softest members (the contacts' tangential stiffness is ≈10⁷ N/m), their damping light:
    /// a step in the path acceleration leaves this mode ringing at nearly the step's size.
    pub fn passive_joint_period(&self, q: &[f64]) -> f64 {
        let m = self.gear_count();
        if self.is_rig() || m < 2 {
            return 0.0;
        }
        let mut pose = ChainPose::default();
        self.chain_with_balls.pose(q, &mut pose);
        let mut mm = DMatrix::zeros(m, m);
        let mut h = vec![0.0; m];
        self.chain_with_balls
            .mass_and_bias(&pose, &vec![0.0; m], &mut mm, &mut h);
        let passive = mm.view((1, 1), (m - 1, m - 1)).into_owned();
        let lambda = passive
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        let k = self.shaft.stiffness_n_m_per_rad;
        if k.is_finite() && k > 0.0 {
            2.0 * std::f64::consts::PI * (lambda / k).sqrt()
        } else {
            0.0
        }
    }
}

impl PathLimits for GearModel {
    fn rows(&self, p: &PathPoint, margin: f64, out: &mut Vec<LimitRow>) -> f64 {
        self.limit_rows(&self.demand(p), margin, out)
    }

    fn slowest_period(&self, p: &PathPoint) -> f64 {
        self.passive_joint_period(&p.q[..p.joints()])
    }

    /// The feasibility assessment ([`GearModel::assess`]): each sample's largest
    /// required/available, of every contact with the shafts ringing and of both motors'
    /// torques and speeds, over `margin`.
    fn excess(&self, path: &dyn Path, profile: &Profile, margin: f64) -> Vec<(f64, f64)> {
        let opts = Assess {
            rigid: false,
            stops: true,
        };
        let a = self.assess_with(path, &|t| profile.timing(t), profile.duration(), opts);
        a.samples
            .iter()
            .map(|smp| (smp.timing.s, smp.dynamic.peak() / margin))
            .collect()
    }
}
