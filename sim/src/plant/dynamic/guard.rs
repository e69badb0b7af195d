//! The numerical guards every step passes, on either stepper: every state finite, every ball
//! within 0.5 mm of its gear centre, and the energy balance. A failure stops the run with an
//! error naming the body and the simulated time, before anything becomes NaN.
//!
//! ## Energy balance
//! The plant's mechanical energy may not grow by more than the work its motors and loads did
//! on it, plus a tolerance. The contacts (Hunt–Crossley, bristle damping, sliding), springs' and
//! shafts' dampers only dissipate, so growth beyond the work is a numerical instability.
//! Energy counted, from the state: kinetic energy of the balls, the wheels' spins, the tips'
//! travel and the links (carrying their wheels); the strain energy of every force law —
//! springs, shafts ([`super::laws`]) and Hertz contacts ([`nhsim_contact::HuntCrossley`]).
//! Not counted (≲ 1e-7 J here): bristle strain, gravity on the balls' micrometre motions.

use super::chain::ChainPose;
use super::model::{GearModel, CONTACT_NAMES, IW, OW1};
use super::recorder::ContactOut;
use super::state::State;
use super::visuals::BodyId;
use crate::SimError;

/// Absolute tolerance [J]: ten times a gear's ball and spring energy at the prototype's preload.
pub const ENERGY_TOL_J: f64 = 0.05;
/// Relative tolerance on the motors' and loads' total |work|.
pub const ENERGY_TOL_REL: f64 = 0.5;
/// Farthest a ball may be from its gear centre before it has left its wheels [m]
/// (micrometre approaches are normal).
pub const BALL_ESCAPE_M: f64 = 5e-4;

/// Running energy balance of one run.
#[derive(Debug, Clone, Default)]
pub struct EnergyGuard {
    e0: Option<f64>,
    work_j: f64,
    abs_work_j: f64,
}

impl EnergyGuard {
    /// Adds the external power over `dt` and compares `energy_j` with the balance. Returns the
    /// excess [J] when it is beyond the tolerance.
    pub fn check(&mut self, energy_j: f64, power_in_w: f64, dt: f64) -> Option<f64> {
        self.work_j += power_in_w * dt;
        self.abs_work_j += power_in_w.abs() * dt;
        let e0 = *self.e0.get_or_insert(energy_j);
        let excess = energy_j - e0 - self.work_j;
        let tol = ENERGY_TOL_J + ENERGY_TOL_REL * (self.abs_work_j + e0.abs());
        (!energy_j.is_finite() || excess > tol).then_some(excess)
    }
}

fn unstable(body: BodyId, reason: impl Into<String>, t: f64) -> SimError {
    SimError::Unstable {
        body: body.name(),
        reason: reason.into(),
        t,
    }
}

/// Every state finite, and every ball within [`BALL_ESCAPE_M`] of its gear centre (the links
/// at `pose`).
pub fn check_state(model: &GearModel, state: &State, pose: &ChainPose) -> Result<(), SimError> {
    let t = state.t;
    for (j, (q, qd)) in state.q.iter().zip(&state.qd).enumerate() {
        if !(q.is_finite() && qd.is_finite()) {
            return Err(unstable(BodyId::Link(j + 1), "is no longer finite", t));
        }
    }
    for (gi, (g, geo)) in state.gears.iter().zip(&model.gears).enumerate() {
        let f = pose.frame(geo.prev);
        let centre = f.o + f.rot() * geo.centre_local;
        let off = (g.ball.pos - centre).length();
        let finite = g.ball.vel.is_finite() && g.ball.angvel.is_finite();
        if !finite || off.is_nan() || off >= BALL_ESCAPE_M {
            let reason = if finite {
                format!("left its wheels ({:.3} mm from the gear centre)", off * 1e3)
            } else {
                "is no longer finite".into()
            };
            return Err(unstable(BodyId::Ball(gi), reason, t));
        }
        for (k, w) in g.wheels.iter().enumerate() {
            if !(w.rate.is_finite() && w.angle.is_finite()) {
                return Err(unstable(BodyId::Wheel(gi, k), "is no longer finite", t));
            }
        }
        for (k, s) in g.tips.iter().enumerate() {
            if !(s.s.is_finite() && s.s_dot.is_finite()) {
                return Err(unstable(BodyId::Tip(gi, k), "is no longer finite", t));
            }
        }
    }
    Ok(())
}

/// The energy balance after a step of `dt` [s] ending in `state` (links at `pose`), with the
/// step's contact outcomes and motor torques (joint 1, input wheel) [N·m].
pub fn check_energy(
    guard: &mut EnergyGuard,
    model: &GearModel,
    state: &State,
    pose: &ChainPose,
    outs: &[[ContactOut; 5]],
    torques: [f64; 2],
    dt: f64,
) -> Result<(), SimError> {
    let k = &model.masses;
    let mut kinetic = 0.0;
    let mut top = (BodyId::Link(0), -1.0);
    let mut consider = |id: BodyId, ke: f64, kinetic: &mut f64| {
        *kinetic += ke;
        if ke > top.1 {
            top = (id, ke);
        }
    };
    let mut strain: f64 = (0..model.shafts.len())
        .map(|s| model.shaft.energy(model.twist(state, s)))
        .sum();
    for (gi, g) in state.gears.iter().enumerate() {
        let b = &g.ball;
        let ke =
            0.5 * k.m_ball * b.vel.length_squared() + 0.5 * k.i_ball * b.angvel.length_squared();
        consider(BodyId::Ball(gi), ke, &mut kinetic);
        for (wi, w) in g.wheels.iter().enumerate() {
            consider(
                BodyId::Wheel(gi, wi),
                0.5 * k.i_wheel * w.rate * w.rate,
                &mut kinetic,
            );
        }
        for (si, sp) in g.tips.iter().enumerate() {
            let ke = 0.5 * (k.m_tip + k.m_wheel) * sp.s_dot * sp.s_dot;
            consider(BodyId::Tip(gi, si), ke, &mut kinetic);
            strain += model.spring.energy(sp.s);
        }
        for o in &outs[gi] {
            strain += model.contact.normal.energy_at_force(o.normal);
        }
    }
    if !model.is_rig() {
        for l in 1..=model.chain.len() {
            let ke = model.chain.link_kinetic_energy(pose, &state.qd, l);
            consider(BodyId::Link(l), ke, &mut kinetic);
        }
    }
    let g0 = &state.gears[0];
    let mut power = (torques[1] * g0.wheels[IW].rate).abs();
    if !model.is_rig() {
        power += (torques[0] * state.qd[0]).abs();
    }
    if let Some(load) = model.load {
        power += load.power_bound(g0.wheels[OW1].rate);
    }
    if let Some(excess) = guard.check(kinetic + strain, power, dt) {
        let (ci, _) = outs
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
        return Err(unstable(
            top.0,
            format!(
                "gained {excess:.3e} J beyond the work of the motors and loads (energy balance; most loaded contact: gear {} {})",
                ci / 5 + 1,
                CONTACT_NAMES[ci % 5]
            ),
            state.t,
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_pays_for_growth_and_unpaid_growth_is_caught() {
        let mut g = EnergyGuard::default();
        assert!(g.check(1.0, 0.0, 1e-3).is_none());
        // 10 W for 1 s pays for 10 J.
        let mut e = 1.0;
        for _ in 0..1000 {
            e += 10.0 * 1e-3;
            assert!(g.check(e, 10.0, 1e-3).is_none());
        }
        // 10 J more without work: beyond 0.05 J + 0.5·(10 + 1) J.
        assert!(g.check(e + 10.0, 0.0, 1e-3).is_some());
        assert!(g.check(f64::NAN, 0.0, 1e-3).is_some());
    }
}
