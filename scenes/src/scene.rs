//! A validated scene: the schema of [`crate::schema`] checked field by field and turned into the
//! core's types. Every rejection is a [`SceneError`] located at the offending field.

use crate::error::SceneError;
use crate::locate::{line_col, SourceMap};
use crate::schema::*;
use nhsim_sim::control::polynomial::PolynomialSteering;
use nhsim_sim::control::pseudolinear::{lqr_gains, Pseudolinear};
use nhsim_sim::control::sordalen::{Sordalen, SordalenGains};
use nhsim_sim::control::time_scaling::TimeScaling;
use nhsim_sim::model::chained::ChainedForm;
use nhsim_sim::model::kinematics::{GearConstants, GearTrain};
use nhsim_sim::plant::dynamic::params::DynamicParams;
use nhsim_sim::plant::dynamic::GearModel;
use nhsim_sim::run::metrics::RunSummary;
use nhsim_sim::{Configuration, ControlError, Controller, MAX_JOINTS, MIN_JOINTS};

/// Largest scene file accepted [bytes].
pub const MAX_SCENE_BYTES: usize = 1 << 20;

/// How an `[expect]` entry judges a metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// |metric − value| ≤ tol.
    Near {
        /// Expected value.
        value: f64,
        /// Tolerance.
        tol: f64,
    },
    /// metric ≤ bound.
    AtMost(f64),
    /// metric ≥ bound.
    AtLeast(f64),
}

impl Check {
    /// Whether `v` passes.
    pub fn passes(&self, v: f64) -> bool {
        match *self {
            Check::Near { value, tol } => (v - value).abs() <= tol,
            Check::AtMost(b) => v <= b,
            Check::AtLeast(b) => v >= b,
        }
    }
}

/// One `[expect]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    /// Summary key, optionally indexed: `final_theta_deg[0]`.
    pub metric: String,
    /// The judgement.
    pub check: Check,
}

/// The manipulator of a scene: model, start, goal and control law.
#[derive(Debug, Clone)]
pub struct ArmSetup {
    /// Gear constants k₂…kₙ.
    pub gears: GearConstants,
    /// The gear train, when the scene gave one.
    pub gear_train: Option<GearTrain>,
    /// θ(0), φ(0) [rad].
    pub initial: Configuration,
    /// θ_d, φ_d [rad].
    pub target: Configuration,
    /// The control law (validated).
    pub controller: ControllerSpec,
}

/// A scene ready to run.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Shipped name or the path given.
    pub name: String,
    /// File the scene came from (for messages).
    pub file: String,
    /// One-line description.
    pub description: String,
    /// The arm, or `None` for a rig scene.
    pub arm: Option<ArmSetup>,
    /// Time step of the kinematic plant [s].
    pub dt_s: f64,
    /// Run length [s], if fixed by the scene.
    pub duration_s: Option<f64>,
    /// Plant named by the scene.
    pub plant: PlantKind,
    /// Checks for `nhsim check`.
    pub expect: Vec<Expectation>,
    /// Material of balls and wheels.
    pub material: nhsim_contact::Material,
    /// The dynamic plant's parameters (the rig's included, when this is a rig scene).
    pub dynamic: DynamicParams,
    /// The dynamic plant's compiled model (of `dynamic`, at the scene's initial configuration).
    pub model: GearModel,
    /// Interval between trace rows on the dynamic plant [s].
    pub trace_interval_s: f64,
}

pub(crate) struct Validator<'a> {
    file: &'a str,
    src: &'a str,
    map: SourceMap<'a>,
}

impl<'a> Validator<'a> {
    pub(crate) fn err(&self, field: &str, message: impl Into<String>) -> SceneError {
        let (line, column) = self
            .map
            .span_of(field)
            .map_or((1, 1), |s| line_col(self.src, s.start));
        SceneError {
            file: self.file.to_string(),
            line,
            column,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// v finite and in (lo, hi) / [lo, hi] as `closed` says.
    pub(crate) fn range(
        &self,
        field: &str,
        v: f64,
        lo: f64,
        hi: f64,
        closed: bool,
    ) -> Result<(), SceneError> {
        let ok = v.is_finite()
            && if closed {
                v >= lo && v <= hi
            } else {
                v > lo && v < hi
            };
        if ok {
            return Ok(());
        }
        let (l, r) = if closed { ('[', ']') } else { ('(', ')') };
        let fmt = |x: f64| {
            if x.is_infinite() {
                if x > 0.0 {
                    "∞".to_string()
                } else {
                    "−∞".to_string()
                }
            } else {
                format!("{x}")
            }
        };
        Err(self.err(
            field,
            format!(
                "{v} is outside the allowed range {l}{}, {}{r}",
                fmt(lo),
                fmt(hi)
            ),
        ))
    }

    pub(crate) fn positive(&self, field: &str, v: f64) -> Result<(), SceneError> {
        self.range(field, v, 0.0, f64::INFINITY, false)
    }

    fn list(&self, field: &str, v: &[f64], len: usize, what: &str) -> Result<(), SceneError> {
        if v.len() != len {
            return Err(self.err(
                field,
                format!("needs {len} values ({what}), got {}", v.len()),
            ));
        }
        Ok(())
    }

    fn angles_deg(&self, field: &str, v: &[f64], joints: usize) -> Result<(), SceneError> {
        self.list(field, v, joints, "one per joint")?;
        for (i, &a) in v.iter().enumerate() {
            // The chained-form chart of Corollary 1, which all three laws use.
            self.range(&format!("{field}[{i}]"), a, -90.0, 90.0, false)
                .map_err(|mut e| {
                    e.message += " (the chained-form domain |θ| < 90° of Corollary 1)";
                    e
                })?;
        }
        Ok(())
    }
}

impl Scene {
    /// Parses and validates scene source `src`, named `name`, read from `file`.
    pub fn parse(name: &str, file: &str, src: &str) -> Result<Self, SceneError> {
        let v = Validator {
            file,
            src,
            map: SourceMap::new(src),
        };
        if src.len() > MAX_SCENE_BYTES {
            return Err(SceneError {
                file: file.into(),
                line: 0,
                column: 0,
                field: String::new(),
                message: format!(
                    "{} bytes is larger than the {} bytes a scene file may have",
                    src.len(),
                    MAX_SCENE_BYTES
                ),
            });
        }
        let raw: SceneFile = toml::from_str(src).map_err(|e| {
            let (line, column, field) = match e.span() {
                Some(s) => {
                    let (l, c) = line_col(src, s.start);
                    let mut field = v.map.path_at(&s);
                    if field.is_empty() {
                        // Not inside a known table (e.g. a table given twice): name the key
                        // the parser stopped at.
                        let text = src.get(s.clone()).unwrap_or("");
                        field = text
                            .trim()
                            .trim_matches(|c| c == '[' || c == ']')
                            .chars()
                            .take(60)
                            .collect();
                    }
                    (l, c, field)
                }
                None => (1, 1, String::new()),
            };
            SceneError {
                file: file.into(),
                line,
                column,
                field,
                message: e.message().trim().to_string(),
            }
        })?;
        Self::validate(name, file, raw, &v)
    }

    fn validate_arm(
        m: &ManipulatorSpec,
        target_spec: &TargetSpec,
        controller: &ControllerSpec,
        s: &SimulationSpec,
        v: &Validator,
    ) -> Result<ArmSetup, SceneError> {
        let joints_allowed = format!("{MIN_JOINTS}..={MAX_JOINTS} joints (n = 3..8)");
        let (gears, gear_train) = match (&m.k, &m.gear_train) {
            (Some(_), Some(_)) => {
                return Err(v.err(
                    "manipulator.gear_train",
                    "give either `k` or `gear_train`, not both",
                ))
            }
            (None, None) => {
                return Err(v.err(
                    "manipulator",
                    "needs the gear constants `k` or a `gear_train` table",
                ))
            }
            (Some(k), None) => {
                if !(MIN_JOINTS..=MAX_JOINTS).contains(&k.len()) {
                    return Err(v.err(
                        "manipulator.k",
                        format!(
                            "{} values means {} joints; allowed {joints_allowed}",
                            k.len(),
                            k.len()
                        ),
                    ));
                }
                for (i, &x) in k.iter().enumerate() {
                    v.positive(&format!("manipulator.k[{i}]"), x)?;
                }
                (GearConstants::new(k).expect("validated"), None)
            }
            (None, Some(g)) => {
                let j = g.r_in_m.len();
                if !(MIN_JOINTS..=MAX_JOINTS).contains(&j) {
                    return Err(v.err(
                        "manipulator.gear_train.r_in_m",
                        format!("{j} gears means {j} joints; allowed {joints_allowed}"),
                    ));
                }
                let p = "manipulator.gear_train";
                for (f, vals, len) in [
                    ("r_in_m", &g.r_in_m, j),
                    ("r_out_m", &g.r_out_m, j),
                    ("eta1", &g.eta1, j - 1),
                    ("eta2", &g.eta2, j - 1),
                ] {
                    v.list(&format!("{p}.{f}"), vals, len, "see (11)")?;
                    for (i, &x) in vals.iter().enumerate() {
                        v.positive(&format!("{p}.{f}[{i}]"), x)?;
                    }
                }
                let train = GearTrain {
                    r_in_m: g.r_in_m.clone(),
                    r_out_m: g.r_out_m.clone(),
                    eta1: g.eta1.clone(),
                    eta2: g.eta2.clone(),
                };
                let k = train
                    .gear_constants()
                    .map_err(|e| v.err("manipulator.gear_train", e.to_string()))?;
                (k, Some(train))
            }
        };
        let joints = gears.joints();
        v.angles_deg("manipulator.theta0_deg", &m.theta0_deg, joints)?;
        v.range("manipulator.phi0_rad", m.phi0_rad, -1e6, 1e6, true)?;
        v.angles_deg("target.theta_deg", &target_spec.theta_deg, joints)?;
        v.range("target.phi_rad", target_spec.phi_rad, -1e6, 1e6, true)?;
        let rad = |d: &[f64]| d.iter().map(|x| x.to_radians()).collect::<Vec<_>>();
        let initial = Configuration::new(&rad(&m.theta0_deg), m.phi0_rad);
        let target = Configuration::new(&rad(&target_spec.theta_deg), target_spec.phi_rad);

        let n = joints + 1;
        match controller {
            ControllerSpec::Polynomial(p) => {
                let f = "controller.polynomial";
                v.range(&format!("{f}.duration_s"), p.duration_s, 0.0, 1e7, false)?;
                if target_spec.phi_rad == m.phi0_rad {
                    return Err(v.err(
                        "target.phi_rad",
                        "must differ from manipulator.phi0_rad: b₀ = 0 makes M of (34) singular",
                    ));
                }
                if let Some(ts) = &p.time_scaling {
                    v.positive(&format!("{f}.time_scaling.u1_max_radps"), ts.u1_max_radps)?;
                }
            }
            ControllerSpec::Sordalen(p) => {
                let f = "controller.sordalen";
                v.positive(&format!("{f}.period_s"), p.period_s)?;
                v.list(&format!("{f}.lambda"), &p.lambda, n - 1, "λ₂…λₙ")?;
                for (i, &x) in p.lambda.iter().enumerate() {
                    v.positive(&format!("{f}.lambda[{i}]"), x)?;
                }
                v.positive(&format!("{f}.kappa"), p.kappa)?;
                v.positive(&format!("{f}.gamma_max"), p.gamma_max)?;
            }
            ControllerSpec::Pseudolinear(p) => {
                let f = "controller.pseudolinear";
                v.range(&format!("{f}.a0_radps"), p.a0_radps, -1e3, 1e3, true)?;
                let dphi = target_spec.phi_rad - m.phi0_rad;
                if p.a0_radps == 0.0 || dphi * p.a0_radps <= 0.0 {
                    return Err(v.err(
                        &format!("{f}.a0_radps"),
                        format!(
                            "must be nonzero with the sign of φd − φ(0) = {dphi} rad, so that z₁ reaches φd in finite time"
                        ),
                    ));
                }
                match (&p.gains, &p.lqr) {
                    (Some(_), Some(_)) => {
                        return Err(v.err(
                            &format!("{f}.lqr"),
                            "give either `gains` or `lqr`, not both",
                        ))
                    }
                    (None, None) => return Err(v.err(f, "needs `gains` or `lqr = { q_diag, r }`")),
                    (Some(g), None) => {
                        v.list(&format!("{f}.gains"), g, n - 1, "g₁…g_{n−1}")?;
                        for (i, &x) in g.iter().enumerate() {
                            v.range(&format!("{f}.gains[{i}]"), x, -1e9, 1e9, true)?;
                        }
                    }
                    (None, Some(l)) => {
                        v.list(
                            &format!("{f}.lqr.q_diag"),
                            &l.q_diag,
                            n - 1,
                            "diagonal of Q",
                        )?;
                        for (i, &x) in l.q_diag.iter().enumerate() {
                            v.range(&format!("{f}.lqr.q_diag[{i}]"), x, 0.0, 1e12, true)?;
                        }
                        v.positive(&format!("{f}.lqr.r"), l.r)?;
                    }
                }
            }
        }
        let _ = s;
        Ok(ArmSetup {
            gears,
            gear_train,
            initial,
            target,
            controller: controller.clone(),
        })
    }

    fn validate(name: &str, file: &str, raw: SceneFile, v: &Validator) -> Result<Self, SceneError> {
        let s = &raw.simulation;
        v.range("simulation.dt_s", s.dt_s, 0.0, 0.1, false)
            .map_err(|mut e| {
                e.message += " s";
                e
            })?;
        if let Some(d) = s.duration_s {
            v.range("simulation.duration_s", d, 0.0, 1e7, false)?;
            if d < s.dt_s {
                return Err(v.err(
                    "simulation.duration_s",
                    format!("{d} s is shorter than one time step dt_s = {} s", s.dt_s),
                ));
            }
        }
        let arm = match (&raw.rig, &raw.manipulator, &raw.target, &raw.controller) {
            (Some(_), None, None, None) => None,
            (Some(_), _, _, _) => {
                return Err(v.err(
                    "rig",
                    "a [rig] scene has no [manipulator], [target] or [controller]",
                ))
            }
            (None, Some(m), Some(t), Some(c)) => Some(Self::validate_arm(m, t, c, s, v)?),
            (None, m, t, _) => {
                let missing = if m.is_none() {
                    "manipulator"
                } else if t.is_none() {
                    "target"
                } else {
                    "controller"
                };
                return Err(v.err(
                    missing,
                    format!("missing table `[{missing}]` (needed unless the scene is a [rig])"),
                ));
            }
        };
        let material = raw
            .material
            .clone()
            .unwrap_or_else(nhsim_contact::Material::suj2);
        material.validate().map_err(|e| {
            let nhsim_contact::material::MaterialError::Range { field, .. } = &e;
            v.err(&format!("material.{field}"), e.to_string())
        })?;
        let (dynamic, model, trace_interval_s) =
            crate::dynamic::validate(&raw.dynamic, raw.rig.as_ref(), arm.as_ref(), &material, v)?;
        let plant = match (raw.rig.is_some(), s.plant) {
            (true, Some(PlantKind::Kinematic)) => {
                return Err(v.err(
                    "simulation.plant",
                    "a [rig] scene runs on the dynamic plant only (allowed: \"dynamic\")",
                ))
            }
            (true, _) => PlantKind::Dynamic,
            (false, p) => p.unwrap_or_default(),
        };
        let mut expect = Vec::new();
        for (metric, e) in &raw.expect {
            let f = format!("expect.{metric}");
            let base = metric.split(['[', '.']).next().unwrap_or("");
            if !RunSummary::METRICS.contains(&base) {
                return Err(v.err(
                    &f,
                    format!(
                        "unknown metric `{metric}`; known: {}",
                        RunSummary::METRICS.join(", ")
                    ),
                ));
            }
            let check = match (e.value, e.tol, e.max, e.min) {
                (Some(value), Some(tol), None, None) => {
                    v.range(&format!("{f}.value"), value, f64::MIN, f64::MAX, true)?;
                    v.range(&format!("{f}.tol"), tol, 0.0, f64::MAX, true)?;
                    Check::Near { value, tol }
                }
                (None, None, Some(b), None) => {
                    v.range(&format!("{f}.max"), b, f64::MIN, f64::MAX, true)?;
                    Check::AtMost(b)
                }
                (None, None, None, Some(b)) => {
                    v.range(&format!("{f}.min"), b, f64::MIN, f64::MAX, true)?;
                    Check::AtLeast(b)
                }
                _ => {
                    return Err(v.err(
                        &f,
                        "must be `{ value = …, tol = … }`, `{ max = … }` or `{ min = … }`",
                    ))
                }
            };
            expect.push(Expectation {
                metric: metric.clone(),
                check,
            });
        }

        Ok(Scene {
            name: name.into(),
            file: file.into(),
            description: raw.description,
            arm,
            dt_s: s.dt_s,
            duration_s: raw.rig.as_ref().map(|r| r.duration_s).or(s.duration_s),
            plant,
            expect,
            material,
            dynamic,
            model,
            trace_interval_s,
        })
    }

    /// Builds the scene's control law (the rig's drive for a rig scene).
    pub fn build_controller(&self) -> Result<Box<dyn Controller + Send>, ControlError> {
        let Some(arm) = &self.arm else {
            let r = self.dynamic.rig.expect("a scene without an arm is a rig");
            return Ok(Box::new(nhsim_sim::control::rig_drive::RigDrive {
                input_speed_radps: r.input_speed_radps,
                ramp_s: r.ramp_s,
                duration_s: self.duration_s.unwrap_or(0.0),
            }));
        };
        let form = ChainedForm::new(arm.gears);
        Ok(match &arm.controller {
            ControllerSpec::Polynomial(p) => {
                let scaling = p.time_scaling.as_ref().map(|t| match t.mode {
                    ScalingMode::Uniform => TimeScaling::Uniform {
                        u1_max: t.u1_max_radps,
                    },
                    ScalingMode::Saturating => TimeScaling::Saturating {
                        u1_max: t.u1_max_radps,
                    },
                });
                Box::new(PolynomialSteering::new(
                    form,
                    arm.target,
                    p.duration_s,
                    scaling,
                )?)
            }
            ControllerSpec::Sordalen(p) => Box::new(Sordalen::new(
                form,
                &arm.target,
                SordalenGains {
                    lambda: p.lambda.clone(),
                    kappa: p.kappa,
                    gamma_max: p.gamma_max,
                    period_s: p.period_s,
                },
            )?),
            ControllerSpec::Pseudolinear(p) => {
                let gains = match (&p.gains, &p.lqr) {
                    (Some(g), _) => g.clone(),
                    (None, Some(l)) => {
                        let q = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(
                            l.q_diag.clone(),
                        ));
                        lqr_gains(arm.gears.dim(), p.a0_radps, &q, l.r)
                            .map_err(|e| ControlError::Plan(e.to_string()))?
                    }
                    (None, None) => {
                        return Err(ControlError::Plan("needs `gains` or `lqr`".into()))
                    }
                };
                Box::new(Pseudolinear::new(form, &arm.target, p.a0_radps, &gains)?)
            }
        })
    }
}
