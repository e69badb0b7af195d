//! Statistics of a run of the dynamic plant, kept apart from its state: per contact, per motor,
//! the rig's ratio window and the implicit integrator's iterations. Fed once per (sub)step with
//! what the stepper reports ([`ContactOut`], motor torques); turned into the summary's
//! [`DynamicReport`] at the end.

use super::model::{GearModel, CONTACT_NAMES, IW, OW1, OW2};
use super::sampler::Sample;
use super::state::State;
use crate::run::report::{
    ContactReport, DynamicReport, GearReport, MotorReport, NewtonReport, RigReport,
};
use rapier3d_f64::math::Vector;

/// What one contact did in a step, for statistics, traces and viewers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactOut {
    /// The ball touches the wheel (and presses on it).
    pub active: bool,
    /// Normal force [N].
    pub normal: f64,
    /// Contact point [m].
    pub point: Vector,
    /// Unit normal from wheel to ball.
    pub n: Vector,
    /// Traction on the ball [N].
    pub tangential: Vector,
    /// Slip speed [m/s].
    pub slip_speed: f64,
    /// The friction budget is exhausted.
    pub sliding: bool,
    /// Sliding in gross slip ([`super::contact::ContactModel::is_gross`]).
    pub gross: bool,
    /// Maximum subsurface shear stress τ_max [Pa].
    pub tau: f64,
    /// Rolling-direction traction on the ball [N].
    pub roll_force: f64,
    /// Friction-budget use.
    pub utilisation: f64,
}

#[derive(Debug, Clone)]
struct ContactTally {
    report: ContactReport,
    slip_time_s: f64,
    gross_time_s: f64,
    time_s: f64,
}

#[derive(Debug, Clone)]
struct MotorTally {
    report: MotorReport,
    sat_steps: u64,
    steps: u64,
    clamped: u64,
    commands: u64,
}

#[derive(Debug, Clone)]
struct RigTally {
    report: RigReport,
    ow_angle: f64,
    iw_angle: f64,
    normal_sum: f64,
    samples: u64,
}

/// The running statistics of one run.
#[derive(Debug, Clone)]
pub struct Recorder {
    contacts: Vec<[ContactTally; 5]>,
    motors: [MotorTally; 2],
    rig: Option<RigTally>,
    newton: Option<NewtonReport>,
}

impl Recorder {
    /// Empty statistics for `model`; `newton` when its integrator iterates.
    pub fn new(model: &GearModel, newton: bool) -> Self {
        let contact = |name: &str| ContactTally {
            report: ContactReport {
                name: name.into(),
                min_shear_margin: f64::INFINITY,
                min_rolling_margin: f64::INFINITY,
                ..Default::default()
            },
            slip_time_s: 0.0,
            gross_time_s: 0.0,
            time_s: 0.0,
        };
        let motor = |name: &str, limit: f64| MotorTally {
            report: MotorReport {
                name: name.into(),
                torque_limit_n_m: limit,
                ..Default::default()
            },
            sat_steps: 0,
            steps: 0,
            clamped: 0,
            commands: 0,
        };
        Self {
            contacts: (0..model.gear_count())
                .map(|_| CONTACT_NAMES.map(contact))
                .collect(),
            motors: [
                motor("joint1", model.joint_motor.torque_limit_n_m),
                motor("input_wheel", model.wheel_motor.torque_limit_n_m),
            ],
            rig: model.params.rig.map(|r| RigTally {
                report: RigReport {
                    alpha_deg: r.alpha_rad.to_degrees(),
                    ideal_ratio: r.alpha_rad.cos(),
                    load_torque_n_m: r.load_torque_n_m,
                    window_from_s: 2.0 * r.ramp_s.max(0.01),
                    ..Default::default()
                },
                ow_angle: 0.0,
                iw_angle: 0.0,
                normal_sum: 0.0,
                samples: 0,
            }),
            newton: newton.then(NewtonReport::default),
        }
    }

    /// A control instant: commands given and clamped.
    pub fn sample(&mut self, s: &Sample) {
        for (m, clamped) in self.motors.iter_mut().zip(s.clamped) {
            m.commands += 1;
            if clamped {
                m.clamped += 1;
            }
        }
    }

    /// One stepper call: `solves` linear solves (`factorisations` of them on a system
    /// assembled and factorised afresh), converged or not.
    pub fn newton_step(&mut self, solves: u64, factorisations: u64, converged: bool) {
        if let Some(n) = &mut self.newton {
            n.steps += 1;
            n.solves += solves;
            n.factorisations += factorisations;
            if !converged {
                n.unconverged_steps += 1;
            }
        }
    }

    /// A step taken again in substeps.
    pub fn retaken(&mut self) {
        if let Some(n) = &mut self.newton {
            n.substepped_steps += 1;
        }
    }

    /// Every contact's outcome over a (sub)step of `dt` [s].
    pub fn contacts(&mut self, model: &GearModel, outs: &[[ContactOut; 5]], dt: f64) {
        let strength = model.contact.strength_pa;
        let r_w = model.contact.wheel_radius_m;
        let mu = model.contact.law.mu;
        for (tallies, gear) in self.contacts.iter_mut().zip(outs) {
            for (st, o) in tallies.iter_mut().zip(gear) {
                st.time_s += dt;
                if !o.active {
                    continue;
                }
                let r = &mut st.report;
                r.max_normal_force_n = r.max_normal_force_n.max(o.normal);
                r.max_tau_max_pa = r.max_tau_max_pa.max(o.tau);
                if o.tau > 0.0 {
                    r.min_shear_margin = r.min_shear_margin.min(strength / o.tau);
                }
                r.max_slip_speed_mps = r.max_slip_speed_mps.max(o.slip_speed);
                if o.sliding {
                    st.slip_time_s += dt;
                    if o.gross {
                        st.gross_time_s += dt;
                        r.first_gross_slip_s.get_or_insert(st.time_s);
                    }
                }
                r.max_traction_ratio = r.max_traction_ratio.max(o.utilisation);
                r.max_traction_n = r.max_traction_n.max(o.tangential.length());
                r.max_torque_n_m = r.max_torque_n_m.max(o.roll_force.abs() * r_w);
                if o.roll_force != 0.0 {
                    let margin = mu * o.normal / o.roll_force.abs();
                    r.min_rolling_margin = r.min_rolling_margin.min(margin);
                }
            }
        }
    }

    /// The motors' torques at the end of a step [N·m] (joint 1, input wheel).
    pub fn motors(&mut self, model: &GearModel, torques: [f64; 2]) {
        for ((m, tq), servo) in self
            .motors
            .iter_mut()
            .zip(torques)
            .zip([&model.joint_motor, &model.wheel_motor])
        {
            m.steps += 1;
            m.report.max_abs_torque_n_m = m.report.max_abs_torque_n_m.max(tq.abs());
            if servo.saturated(tq) {
                m.sat_steps += 1;
            }
        }
    }

    /// The rig's ratio window over a step of `dt` [s] ending in `state`; `ow1_normal` is OW₁'s
    /// normal force in it [N].
    pub fn rig(&mut self, state: &State, ow1_normal: f64, dt: f64) {
        let Some(rg) = &mut self.rig else { return };
        if state.t > rg.report.window_from_s {
            let g = &state.gears[0];
            rg.ow_angle += g.wheels[OW1].rate * dt;
            rg.iw_angle += g.wheels[IW].rate * dt;
            rg.normal_sum += ow1_normal;
            rg.samples += 1;
        }
    }

    /// The summary report.
    pub fn report(&self, model: &GearModel) -> DynamicReport {
        let p = &model.params;
        let allowable_n = model.contact.allowable_n;
        let mut r = DynamicReport {
            preload_n: model.preload_n,
            allowable_normal_force_n: allowable_n,
            safety_factor: p.safety_factor,
            min_shear_margin: f64::MAX,
            min_rolling_margin: f64::MAX,
            ..Default::default()
        };
        for (i, g) in self.contacts.iter().enumerate() {
            let mut contacts = Vec::new();
            for (k, st) in g.iter().enumerate() {
                let mut s = st.report.clone();
                if k == OW1 || k == OW2 {
                    r.max_transmitted_torque_n_m =
                        r.max_transmitted_torque_n_m.max(s.max_torque_n_m);
                }
                let frac = |t: f64| {
                    if st.time_s > 0.0 {
                        t / st.time_s
                    } else {
                        0.0
                    }
                };
                s.slip_fraction = frac(st.slip_time_s);
                s.gross_slip_fraction = frac(st.gross_time_s);
                if !s.min_shear_margin.is_finite() {
                    s.min_shear_margin = f64::MAX;
                }
                if !s.min_rolling_margin.is_finite() {
                    s.min_rolling_margin = f64::MAX;
                }
                r.min_rolling_margin = r.min_rolling_margin.min(s.min_rolling_margin);
                r.max_normal_force_n = r.max_normal_force_n.max(s.max_normal_force_n);
                r.max_tau_max_pa = r.max_tau_max_pa.max(s.max_tau_max_pa);
                r.min_shear_margin = r.min_shear_margin.min(s.min_shear_margin);
                r.max_slip_fraction = r.max_slip_fraction.max(s.slip_fraction);
                r.max_gross_slip_fraction = r.max_gross_slip_fraction.max(s.gross_slip_fraction);
                r.max_traction_ratio = r.max_traction_ratio.max(s.max_traction_ratio);
                contacts.push(s);
            }
            r.gears.push(GearReport {
                joint: i + 1,
                contacts,
            });
        }
        r.normal_force_exceeded = r.max_normal_force_n > allowable_n;
        r.shear_exceeded = r.min_shear_margin < p.safety_factor;
        r.motors = self
            .motors
            .iter()
            .map(|m| {
                let mut rep = m.report.clone();
                rep.torque_saturated_fraction = m.sat_steps as f64 / (m.steps.max(1)) as f64;
                rep.speed_clamped_fraction = m.clamped as f64 / (m.commands.max(1)) as f64;
                rep
            })
            .collect();
        r.torque_saturated = self.motors.iter().any(|m| m.sat_steps > 0 || m.clamped > 0);
        r.rig = self.rig.as_ref().map(|rg| {
            let mut rep = rg.report.clone();
            if rg.iw_angle != 0.0 && rg.samples > 0 {
                let ratio = rg.ow_angle / rg.iw_angle;
                rep.ratio = Some(ratio);
                rep.ratio_error = Some(ratio / rep.ideal_ratio - 1.0);
            }
            if rg.samples > 0 {
                rep.friction_limit_torque_n_m =
                    Some(p.contact.mu * rg.normal_sum / rg.samples as f64 * p.gear.wheel_radius_m);
            }
            rep
        });
        r.newton = self.newton.clone();
        r
    }
}
