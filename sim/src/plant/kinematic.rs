//! The kinematic plant: the model (8)–(10) integrated by the classical fourth-order Runge–Kutta
//! method, with the controller's continuous law evaluated at every stage (so an open-loop plan is
//! followed to O(dt⁴)). Encoders are ideal.

use crate::config::{Command, Configuration, MAX_JOINTS};
use crate::control::Controller;
use crate::model::kinematics::{velocity, GearConstants};
use crate::plant::Plant;
use crate::run::visual::{BodyPose, BodyVisual, Shape};
use crate::SimError;

/// Link length used to draw the kinematic plant [m] (the model itself has no geometry).
const DRAW_LINK_M: f64 = 0.12;

/// The kinematic model as a plant.
#[derive(Clone, Debug)]
pub struct KinematicPlant {
    k: GearConstants,
    x: Configuration,
    t: f64,
}

impl KinematicPlant {
    /// A plant at configuration `x0` at t = 0.
    pub fn new(k: GearConstants, x0: Configuration) -> Self {
        Self { k, x: x0, t: 0.0 }
    }

    /// One classical Runge–Kutta step of `h` from (t, x), the command at its start `u0`.
    fn rk4(
        &self,
        t: f64,
        x: &Configuration,
        h: f64,
        u0: Command,
        ctrl: &dyn Controller,
    ) -> Result<Configuration, SimError> {
        let cmd = |tt: f64, y: &Configuration| command(ctrl, tt, y);
        let m = x.joints();
        let mut k1 = [0.0; MAX_JOINTS + 1];
        let mut k2 = k1;
        let mut k3 = k1;
        let mut k4 = k1;
        self.rate(x, u0, &mut k1);
        let x2 = axpy(x, 0.5 * h, &k1);
        self.rate(&x2, cmd(t + 0.5 * h, &x2)?, &mut k2);
        let x3 = axpy(x, 0.5 * h, &k2);
        self.rate(&x3, cmd(t + 0.5 * h, &x3)?, &mut k3);
        let x4 = axpy(x, h, &k3);
        self.rate(&x4, cmd(t + h, &x4)?, &mut k4);
        let mut d = [0.0; MAX_JOINTS + 1];
        for i in 0..=m {
            d[i] = (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
        }
        Ok(axpy(x, h, &d))
    }

    fn rate(&self, x: &Configuration, u: Command, out: &mut [f64; MAX_JOINTS + 1]) {
        let m = x.joints();
        let (th, phi) = out.split_at_mut(m);
        phi[0] = velocity(&self.k, x, u, th);
    }
}

/// The law's command at (t, y), its failure a simulation error at t.
fn command(ctrl: &dyn Controller, t: f64, y: &Configuration) -> Result<Command, SimError> {
    ctrl.command(t, y)
        .map_err(|source| SimError::Control { t, source })
}

/// The most a joint may turn in one step [rad] (about 29°) before the step is called unstable.
pub const MAX_TURN_PER_STEP_RAD: f64 = 0.5;

fn axpy(x: &Configuration, h: f64, d: &[f64; MAX_JOINTS + 1]) -> Configuration {
    let mut y = *x;
    let m = x.joints();
    for (t, dt) in y.theta_mut().iter_mut().zip(d) {
        *t += h * dt;
    }
    y.phi += h * d[m];
    y
}

impl Plant for KinematicPlant {
    fn name(&self) -> &'static str {
        "kinematic"
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn configuration(&self) -> Configuration {
        self.x
    }

    fn visual_bodies(&self) -> Vec<BodyVisual> {
        let mut v = vec![BodyVisual {
            path: "base".into(),
            parent: None,
            shape: Shape::Box {
                center: [0.0, 0.0, -0.03],
                half_size: [0.04, 0.04, 0.005],
            },
        }];
        let mut path = "base".to_string();
        for i in 1..=self.x.joints() {
            path = format!("{path}/link{i}");
            v.push(BodyVisual {
                path: path.clone(),
                parent: Some(i - 1),
                shape: Shape::Box {
                    center: [0.5 * DRAW_LINK_M, 0.0, -0.025],
                    half_size: [0.5 * DRAW_LINK_M, 0.008, 0.003],
                },
            });
            v.push(BodyVisual {
                path: format!("{path}/gear{i}/ball"),
                parent: Some(v.len() - 1),
                shape: Shape::Sphere { radius: 0.019 },
            });
        }
        v
    }

    fn visual_poses(&self, out: &mut Vec<BodyPose>) {
        out.clear();
        out.push(BodyPose {
            translation: [0.0; 3],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        });
        let (mut x, mut y, mut heading) = (0.0, 0.0, 0.0);
        for th in self.x.theta() {
            heading += th;
            let q = [0.0, 0.0, (0.5 * heading).sin(), (0.5 * heading).cos()];
            let pose = BodyPose {
                translation: [x, y, 0.0],
                rotation_xyzw: q,
            };
            out.push(pose);
            out.push(pose);
            x += DRAW_LINK_M * heading.cos();
            y += DRAW_LINK_M * heading.sin();
        }
    }

    fn step(&mut self, dt: f64, ctrl: &dyn Controller) -> Result<Command, SimError> {
        let t = self.t;
        let x = self.x;
        // The command jumps at the law's horizon (an open-loop plan ends, the pseudolinear
        // law's v₁ steps to 0): a stage of RK4 past it would average the two sides, and a run
        // longer than the plan ended off its end point (E = 1e-2° instead of 1e-10° on paper
        // simulation 1 run for 11 s: the step that starts a rounding error before the end took
        // a sixth of the plan's last command). A step that straddles the jump is taken in
        // two; one that starts at it (within rounding of the summed steps) starts on its far
        // side.
        let tol = 1e-6 * dt;
        let jump = ctrl.horizon().filter(|&e| e > t - tol && e < t + dt - tol);
        let at = |tt: f64, y: &Configuration| command(ctrl, tt, y);
        let (u0, next) = match jump {
            Some(e) if e <= t + tol => {
                let u0 = at(e + tol, &x)?;
                (u0, self.rk4(t, &x, dt, u0, ctrl)?)
            }
            Some(e) => {
                let u0 = at(t, &x)?;
                let mid = self.rk4(t, &x, e - t, u0, ctrl)?;
                let far = at(e + tol, &mid)?;
                (u0, self.rk4(e, &mid, t + dt - e, far, ctrl)?)
            }
            None => {
                let u0 = at(t, &x)?;
                (u0, self.rk4(t, &x, dt, u0, ctrl)?)
            }
        };
        if !next.is_finite() {
            return Err(SimError::Unstable {
                body: "the kinematic state".into(),
                reason: "is no longer finite".into(),
                t: t + dt,
            });
        }
        // RK4 follows the rates only while a step turns a joint by well under a radian: past
        // [`MAX_TURN_PER_STEP_RAD`] the command has outrun the step (an open-loop plan of
        // nearly no φ travel asks |u₁| ≈ 1e20 rad/s), and the result means nothing.
        for (i, (a, b)) in x.theta().iter().zip(next.theta()).enumerate() {
            let turn = (b - a).abs();
            if turn > MAX_TURN_PER_STEP_RAD {
                return Err(SimError::Unstable {
                    body: format!("joint {}", i + 1),
                    reason: format!(
                        "turned {:.3e}° in one step of {dt} s (the commanded rate outruns the step)",
                        turn.to_degrees()
                    ),
                    t: t + dt,
                });
            }
        }
        self.x = next;
        self.t = t + dt;
        Ok(u0)
    }
}
