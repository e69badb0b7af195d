//! # nhsim-viewer: stream simulations to the Rerun viewer
//!
//! [`RerunLogger`] is a run-loop [`Observer`]: it logs, at a decimated rate of simulated time,
//!
//! - `world/…`: the plant's bodies in their physical hierarchy (`world/base/link1/gear2/OW1`),
//!   a `Transform3D` per body per frame (relative to its parent), geometry once as static
//!   (balls as spheres, wheels as cylinders, links as boxes, real dimensions) under `…/geom`;
//! - `world/shafts/…`: each transmission shaft as a line from its driving wheel to the joint or
//!   input wheel it drives;
//! - `world/contacts/gear{i}/{IW,SW1,OW1,OW2,SW2}`: contact points with normal and tangential
//!   force arrows (1 mm per N normal, 10 mm per N tangential), green sticking, red sliding;
//! - `plots/…`: θᵢ and φ, u₁ and u₂, motor torques, per-contact normal force, slip speed and
//!   τ_max with the material's strength as a line, and the error index E.
//!
//! Time lines: `sim_time` (seconds) and `step`. View coordinates: right-handed, z up. The
//! recording carries a blueprint with the 3-D view beside the plots.

use nhsim_sim::run::columns::{ColumnKind, TraceColumn};
use nhsim_sim::run::visual::{BodyPose, BodyVisual, ContactVisual, ShaftVisual, Shape};
use nhsim_sim::run::{Frame, Observer};
use rerun::blueprint::{Blueprint, Horizontal, Spatial3DView, TimeSeriesView, Vertical};
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::PathBuf;
use thiserror::Error;

/// Default logging rate [Hz of simulated time].
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// How long a viewer is given, at the end of a run, to take what is left of the stream.
pub const STREAM_FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// Where a running viewer listens unless told otherwise (the SDK's default).
pub const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An `.rrd` file.
    File(PathBuf),
    /// A running viewer (`None`: the viewer's default local address).
    Connect(Option<String>),
    /// A viewer started from the `rerun` binary on PATH.
    Spawn,
    /// Memory (for tests).
    Memory,
}

/// Why a recording could not be set up.
#[derive(Debug, Error)]
pub enum ViewerError {
    /// The SDK refused the sink.
    #[error("rerun: {0}")]
    Sdk(String),
    /// `--spawn` without a viewer binary.
    #[error("no `rerun` viewer on PATH: install one with `pip install rerun-sdk==0.36.3`, or record with --rrd FILE and open it later")]
    NoViewer,
    /// `--connect` to an address where no viewer listens.
    #[error("no Rerun viewer is listening at {url} ({reason}): start one first (`pip install rerun-sdk==0.36.3`, then `rerun`), or record with --rrd FILE and open it later with `rerun FILE`")]
    Unreachable {
        /// The address.
        url: String,
        /// Why it could not be reached.
        reason: String,
    },
    /// A `--connect` address that is not `rerun+http://HOST:PORT/proxy`.
    #[error("--connect {0}: not a viewer address (expected rerun+http://HOST:PORT/proxy, e.g. {DEFAULT_URL})")]
    BadUrl(String),
    /// An `.rrd` path the recording cannot be written to.
    #[error("--rrd {path}: {reason}")]
    BadFile {
        /// The path given.
        path: String,
        /// Why it cannot be written.
        reason: String,
    },
}

impl Sink {
    /// Checks, without creating anything, what [`RerunLogger::new`] would refuse: an `.rrd`
    /// path that is a directory or lies in a directory that does not exist, a `--connect`
    /// address that is not a viewer's or where none listens (a connection is opened and
    /// closed), `--spawn` without a viewer on PATH.
    pub fn check(&self) -> Result<(), ViewerError> {
        match self {
            Sink::File(p) => {
                let bad = |reason: String| ViewerError::BadFile {
                    path: p.display().to_string(),
                    reason,
                };
                if p.is_dir() {
                    return Err(bad(
                        "is a directory; give the path of an .rrd file to write".into(),
                    ));
                }
                let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
                match dir.filter(|d| !d.is_dir()) {
                    Some(d) => Err(bad(format!("the directory {} does not exist", d.display()))),
                    None => Ok(()),
                }
            }
            Sink::Connect(url) => reach(url.as_deref()).map(|_| ()),
            Sink::Spawn if !viewer_on_path() => Err(ViewerError::NoViewer),
            Sink::Spawn | Sink::Memory => Ok(()),
        }
    }
}

/// Checks that a viewer listens at `url` (default [`DEFAULT_URL`]): its host and port accept a
/// connection within a second. The SDK itself drops a stream to an absent viewer silently.
pub fn reach(url: Option<&str>) -> Result<String, ViewerError> {
    use std::net::{TcpStream, ToSocketAddrs};
    let url = url.unwrap_or(DEFAULT_URL).to_string();
    let rest = url
        .strip_prefix("rerun+http://")
        .or_else(|| url.strip_prefix("rerun+https://"))
        .or_else(|| url.strip_prefix("rerun://"))
        .ok_or_else(|| ViewerError::BadUrl(url.clone()))?;
    let host_port = rest.split('/').next().unwrap_or("");
    let addr = host_port
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| ViewerError::BadUrl(url.clone()))?;
    TcpStream::connect_timeout(&addr, std::time::Duration::from_secs(1))
        .map(|_| url.clone())
        .map_err(|e| ViewerError::Unreachable {
            url: url.clone(),
            reason: e.to_string(),
        })
}

/// Logs a run to Rerun.
pub struct RerunLogger {
    rec: RecordingStream,
    period_s: f64,
    t0: Option<f64>,
    frames: u64,
    bodies: Vec<BodyVisual>,
    poses: Vec<BodyPose>,
    contacts: Vec<ContactVisual>,
    shafts: Vec<ShaftVisual>,
    extra_columns: Vec<TraceColumn>,
    target_theta: Vec<f64>,
    strength_pa: Option<f64>,
    /// The sink is a viewer over the network (its flush is bounded in time).
    network: bool,
}

fn blueprint() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Spatial3DView::new("Manipulator")
            .with_origin("/world")
            .into(),
        Vertical::new([
            TimeSeriesView::new("Joint angles [deg]")
                .with_origin("/plots/theta")
                .into(),
            TimeSeriesView::new("Inputs [rad/s]")
                .with_origin("/plots/inputs")
                .into(),
            TimeSeriesView::new("Normal force [N]")
                .with_origin("/plots/normal_force")
                .into(),
            TimeSeriesView::new("τmax [MPa]")
                .with_origin("/plots/tau_max")
                .into(),
            TimeSeriesView::new("Slip speed [m/s]")
                .with_origin("/plots/slip")
                .into(),
        ])
        .into(),
    ]))
}

/// Whether an executable named `rerun` is on PATH.
pub fn viewer_on_path() -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("rerun").is_file()))
}

impl RerunLogger {
    /// A logger to `sink` at `rate_hz`; `target_theta_rad` gives E. For [`Sink::Memory`] the
    /// storage is returned too.
    pub fn new(
        sink: &Sink,
        rate_hz: f64,
        recording: &str,
        target_theta_rad: &[f64],
    ) -> Result<(Self, Option<rerun::sink::MemorySinkStorage>), ViewerError> {
        let b = RecordingStreamBuilder::new("nhsim")
            .recording_name(recording)
            .with_blueprint(blueprint());
        let e = |x: rerun::RecordingStreamError| ViewerError::Sdk(x.to_string());
        let (rec, storage) = match sink {
            Sink::File(p) => (b.save(p).map_err(e)?, None),
            Sink::Connect(url) => {
                // Probed again though [`Sink::check`] did before the run's planning: a viewer
                // closed since then would take the stream silently.
                let url = reach(url.as_deref())?;
                (b.connect_grpc_opts(url).map_err(e)?, None)
            }
            Sink::Spawn => {
                if !viewer_on_path() {
                    return Err(ViewerError::NoViewer);
                }
                (b.spawn().map_err(e)?, None)
            }
            Sink::Memory => {
                let (rec, storage) = b.memory().map_err(e)?;
                (rec, Some(storage))
            }
        };
        Ok((
            Self {
                rec,
                period_s: 1.0 / rate_hz,
                t0: None,
                frames: 0,
                bodies: Vec::new(),
                poses: Vec::new(),
                contacts: Vec::new(),
                shafts: Vec::new(),
                extra_columns: Vec::new(),
                target_theta: target_theta_rad.to_vec(),
                strength_pa: None,
                network: matches!(sink, Sink::Connect(_) | Sink::Spawn),
            },
            storage,
        ))
    }

    /// Frames logged so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Flushes everything logged so far to its sink (call before exit, and on Ctrl-C), and
    /// says whether it was delivered: a file is written in full; a viewer is given
    /// [`STREAM_FLUSH_TIMEOUT`] to take the rest of the stream.
    pub fn flush(&self) -> bool {
        let done = if self.network {
            self.rec.flush_with_timeout(STREAM_FLUSH_TIMEOUT)
        } else {
            self.rec.flush_blocking()
        };
        done.is_ok()
    }

    fn log_static(&mut self, f: &Frame) -> Result<(), rerun::RecordingStreamError> {
        self.rec
            .log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        self.bodies = f.plant.visual_bodies();
        self.strength_pa = f.plant.shear_strength_pa();
        let grey = rerun::Color::from_rgb(150, 150, 160);
        let steel = rerun::Color::from_rgb(190, 195, 205);
        for b in &self.bodies {
            let path = format!("world/{}/geom", b.path);
            match b.shape {
                Shape::Sphere { radius } => self.rec.log_static(
                    path,
                    &rerun::Ellipsoids3D::from_radii([radius as f32])
                        .with_colors([steel])
                        .with_fill_mode(rerun::FillMode::Solid),
                )?,
                Shape::Cylinder {
                    radius,
                    length,
                    axis,
                } => {
                    let q = z_to(axis);
                    self.rec.log_static(
                        path,
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [length as f32],
                            [radius as f32],
                        )
                        .with_quaternions([rerun::Quaternion::from_xyzw(q)])
                        .with_colors([grey])
                        .with_fill_mode(rerun::FillMode::Solid),
                    )?
                }
                Shape::Box { center, half_size } => self.rec.log_static(
                    path,
                    &rerun::Boxes3D::from_centers_and_half_sizes(
                        [f32x3(center)],
                        [f32x3(half_size)],
                    )
                    .with_colors([rerun::Color::from_rgb(90, 110, 140)])
                    .with_fill_mode(rerun::FillMode::Solid),
                )?,
            }
        }
        Ok(())
    }

    fn log_frame(&mut self, f: &Frame) -> Result<(), rerun::RecordingStreamError> {
        let rec = &self.rec;
        rec.set_duration_secs("sim_time", f.t);
        rec.set_time_sequence("step", f.step as i64);
        f.plant.visual_poses(&mut self.poses);
        for (b, pose) in self.bodies.iter().zip(&self.poses) {
            let rel = match b.parent {
                Some(p) => relative(&self.poses[p], pose),
                None => *pose,
            };
            rec.log(
                format!("world/{}", b.path),
                &rerun::Transform3D::from_translation_rotation(
                    f32x3(rel.translation),
                    rerun::Quaternion::from_xyzw(rel.rotation_xyzw.map(|x| x as f32)),
                ),
            )?;
        }
        f.plant.visual_contacts(&mut self.contacts);
        for c in &self.contacts {
            let color = if c.sliding {
                rerun::Color::from_rgb(230, 60, 50)
            } else {
                rerun::Color::from_rgb(60, 190, 90)
            };
            let p = f32x3(c.point);
            let n = c.normal_force.map(|x| (x * 1e-3) as f32);
            let t = c.tangential_force.map(|x| (x * 1e-2) as f32);
            rec.log(
                format!("world/contacts/{}", c.name),
                &rerun::Arrows3D::from_vectors([n, t])
                    .with_origins([p, p])
                    .with_colors([color, color]),
            )?;
            let fnorm = c.normal_force.iter().map(|x| x * x).sum::<f64>().sqrt();
            rec.log(
                format!("plots/tau_max/{}", c.name),
                &rerun::Scalars::single(c.tau_max_pa * 1e-6),
            )?;
            rec.log(
                format!("plots/normal_force/{}", c.name),
                &rerun::Scalars::single(fnorm),
            )?;
            rec.log(
                format!("plots/slip/{}", c.name),
                &rerun::Scalars::single(c.slip_speed_mps),
            )?;
        }
        f.plant.visual_shafts(&mut self.shafts);
        for sh in &self.shafts {
            rec.log(
                format!("world/shafts/{}", sh.name),
                &rerun::LineStrips3D::new([[f32x3(sh.from), f32x3(sh.to)]])
                    .with_colors([rerun::Color::from_rgb(200, 160, 60)]),
            )?;
        }
        if let Some(s) = self.strength_pa {
            rec.log("plots/tau_max/strength", &rerun::Scalars::single(s * 1e-6))?;
        }
        for (i, th) in f.y.theta().iter().enumerate() {
            rec.log(
                format!("plots/theta/theta{}", i + 1),
                &rerun::Scalars::single(th.to_degrees()),
            )?;
        }
        rec.log("plots/phi", &rerun::Scalars::single(f.y.phi))?;
        rec.log("plots/inputs/u1", &rerun::Scalars::single(f.u.u1))?;
        rec.log("plots/inputs/u2", &rerun::Scalars::single(f.u.u2))?;
        for (c, v) in self.extra_columns.iter().zip(f.extra) {
            if let ColumnKind::MotorTorque { motor } = c.kind {
                rec.log(
                    format!("plots/motor_torque/motor{}", motor + 1),
                    &rerun::Scalars::single(*v),
                )?;
            }
        }
        if self.target_theta.len() == f.y.joints() {
            let e: f64 =
                f.y.theta()
                    .iter()
                    .zip(&self.target_theta)
                    .map(|(a, b)| (a - b).abs().to_degrees())
                    .sum();
            rec.log("plots/error_index_deg", &rerun::Scalars::single(e))?;
        }
        Ok(())
    }
}

impl Observer for RerunLogger {
    fn start(&mut self, extra_columns: &[TraceColumn]) -> Result<(), String> {
        self.extra_columns = extra_columns.to_vec();
        Ok(())
    }

    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        let t0 = *self.t0.get_or_insert(f.t);
        if self.frames == 0 {
            self.log_static(f).map_err(|e| e.to_string())?;
        }
        // Frame k is due at t0 + k/rate; the last frame is always logged.
        let due = t0 + self.frames as f64 * self.period_s;
        if f.t + 1e-9 * self.period_s < due && !f.last {
            return Ok(());
        }
        self.log_frame(f).map_err(|e| e.to_string())?;
        self.frames += 1;
        if f.last {
            // Without waiting: the caller's flush waits (bounded for a viewer).
            self.rec.flush_async().ok();
        }
        Ok(())
    }
}

fn f32x3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Quaternion (x, y, z, w) rotating +z onto `axis`.
fn z_to(axis: [f64; 3]) -> [f32; 4] {
    let (ax, ay, az) = (axis[0], axis[1], axis[2]);
    // q = (z × a, 1 + z·a), normalised; a = −z is a half turn about x.
    let (x, y, z, w) = (-ay, ax, 0.0, 1.0 + az);
    let n = (x * x + y * y + z * z + w * w).sqrt();
    if n < 1e-12 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    [
        (x / n) as f32,
        (y / n) as f32,
        (z / n) as f32,
        (w / n) as f32,
    ]
}

fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn qrot(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let r = qmul(
        qmul(q, [v[0], v[1], v[2], 0.0]),
        [-q[0], -q[1], -q[2], q[3]],
    );
    [r[0], r[1], r[2]]
}

/// The child's pose in the parent's frame.
fn relative(parent: &BodyPose, child: &BodyPose) -> BodyPose {
    let qi = [
        -parent.rotation_xyzw[0],
        -parent.rotation_xyzw[1],
        -parent.rotation_xyzw[2],
        parent.rotation_xyzw[3],
    ];
    let d = [
        child.translation[0] - parent.translation[0],
        child.translation[1] - parent.translation[1],
        child.translation[2] - parent.translation[2],
    ];
    BodyPose {
        translation: qrot(qi, d),
        rotation_xyzw: qmul(qi, child.rotation_xyzw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_pose_undoes_the_parent() {
        let h = std::f64::consts::FRAC_PI_4;
        let parent = BodyPose {
            translation: [1.0, 2.0, 0.0],
            rotation_xyzw: [0.0, 0.0, (h / 2.0).sin(), (h / 2.0).cos()],
        };
        let child = BodyPose {
            translation: [1.0 + h.cos(), 2.0 + h.sin(), 0.5],
            rotation_xyzw: parent.rotation_xyzw,
        };
        let r = relative(&parent, &child);
        assert!((r.translation[0] - 1.0).abs() < 1e-12 && r.translation[1].abs() < 1e-12);
        assert!((r.translation[2] - 0.5).abs() < 1e-12);
        assert!((r.rotation_xyzw[3] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cylinder_axis_rotation_maps_z_onto_the_axis() {
        for a in [
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.6, 0.8, 0.0],
        ] {
            let q = z_to(a).map(|x| x as f64);
            let v = qrot(q, [0.0, 0.0, 1.0]);
            for i in 0..3 {
                assert!((v[i] - a[i]).abs() < 1e-6, "{a:?} → {v:?}");
            }
        }
    }
}
