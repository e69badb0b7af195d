//! Metrics of a run: the error index E of (38) and input peaks, collected by an [`Observer`].

use crate::config::Configuration;
use crate::run::{Frame, Observer};
use serde::Serialize;

/// The error index E = Σᵢ |θᵢ,f − θᵢ,d| of (38), in degrees.
pub fn error_index_deg(final_theta: &[f64], target_theta: &[f64]) -> f64 {
    final_theta
        .iter()
        .zip(target_theta)
        .map(|(f, d)| (f - d).abs().to_degrees())
        .sum()
}

/// Collects peaks and the final state of a run.
#[derive(Clone, Debug, Default)]
pub struct RunMetrics {
    /// max |u₁| [rad/s].
    pub max_abs_u1: f64,
    /// max |u₂| [rad/s].
    pub max_abs_u2: f64,
    /// max |θᵢ| over the run, per joint [rad].
    pub max_abs_theta: Vec<f64>,
    /// Last reported configuration.
    pub last: Option<Configuration>,
}

impl Observer for RunMetrics {
    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        self.max_abs_u1 = self.max_abs_u1.max(f.u.u1.abs());
        self.max_abs_u2 = self.max_abs_u2.max(f.u.u2.abs());
        let th = f.y.theta();
        if self.max_abs_theta.len() != th.len() {
            self.max_abs_theta = vec![0.0; th.len()];
        }
        for (m, t) in self.max_abs_theta.iter_mut().zip(th) {
            *m = m.max(t.abs());
        }
        self.last = Some(*f.y);
        Ok(())
    }
}

/// The summary of one run: what `summary.json` holds and what `[expect]` entries check.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RunSummary {
    /// Scene name (shipped name or file path).
    pub scene: String,
    /// Plant that ran ("kinematic" or "dynamic").
    pub plant: String,
    /// Controller that ran.
    pub controller: String,
    /// Number of joints n − 1.
    pub joints: usize,
    /// Simulated time [s] (for a time-scaled plan: the scaled duration).
    pub duration_s: f64,
    /// Integration steps.
    pub steps: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// θ at the end [deg].
    pub final_theta_deg: Vec<f64>,
    /// Target θ_d [deg].
    pub target_theta_deg: Vec<f64>,
    /// φ at the end [rad].
    pub final_phi_rad: f64,
    /// Target φ [rad].
    pub target_phi_rad: f64,
    /// E of (38) [deg].
    pub error_index_deg: f64,
    /// max |u₁| [rad/s].
    pub max_abs_u1: f64,
    /// max |u₂| [rad/s].
    pub max_abs_u2: f64,
    /// max |θᵢ| over the run [deg].
    pub max_abs_theta_deg: Vec<f64>,
    /// The uniform time-scale factor S_f, when the plan was uniformly time-scaled.
    pub time_scale_factor: Option<f64>,
    /// What a limit-aware plan predicted of itself.
    pub planned: Option<crate::control::topp::PlanReport>,
    /// What a time-dilated feedback law did with its clock: the law's clock at the end beside
    /// the simulated `duration_s`.
    pub dilation: Option<crate::control::dilation::DilationReport>,
    /// Wall-clock time of the run loop [s].
    pub wall_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Contacts, motors and limits (dynamic plant only).
    pub dynamic: Option<crate::run::report::DynamicReport>,
}

impl RunSummary {
    /// The rig's ratio error (`dynamic.rig.ratio_error`), when the scene is a rig and its
    /// ratio was measured.
    pub fn rig_ratio_error(&self) -> Option<f64> {
        self.dynamic.as_ref()?.rig.as_ref()?.ratio_error
    }

    /// A summary of every shape a run can give: each optional part present, one element in
    /// each list, all numbers 0. `[expect]` paths are checked against it when a scene loads.
    pub fn template() -> Self {
        use crate::run::report::{
            ContactReport, DynamicReport, GearReport, MotorReport, NewtonReport, RigReport,
        };
        Self {
            final_theta_deg: vec![0.0],
            target_theta_deg: vec![0.0],
            max_abs_theta_deg: vec![0.0],
            time_scale_factor: Some(0.0),
            planned: Some(Default::default()),
            dilation: Some(Default::default()),
            dynamic: Some(DynamicReport {
                gears: vec![GearReport {
                    contacts: vec![ContactReport {
                        first_gross_slip_s: Some(0.0),
                        ..Default::default()
                    }],
                    ..Default::default()
                }],
                motors: vec![MotorReport::default()],
                rig: Some(RigReport {
                    ratio: Some(0.0),
                    ratio_error: Some(0.0),
                    friction_limit_torque_n_m: Some(0.0),
                    ..Default::default()
                }),
                newton: Some(NewtonReport::default()),
                ..Default::default()
            }),
            ..Default::default()
        }
    }

    /// Names an `[expect]` entry may check (array metrics take an index: `final_theta_deg[0]`;
    /// `dynamic` takes a dotted path: `dynamic.rig.ratio_error`, `dynamic.shear_exceeded`).
    pub const METRICS: &'static [&'static str] = &[
        "duration_s",
        "steps",
        "final_theta_deg",
        "target_theta_deg",
        "final_phi_rad",
        "error_index_deg",
        "max_abs_u1",
        "max_abs_u2",
        "max_abs_theta_deg",
        "time_scale_factor",
        "planned",
        "dilation",
        "real_time_factor",
        "dynamic",
    ];
}
