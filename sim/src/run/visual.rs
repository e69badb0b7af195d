//! What a plant shows a viewer, in viewer-neutral terms: bodies with shapes, arranged in the
//! physical hierarchy (each body names its parent), their world poses, and the contacts with
//! their forces. The viewer crate turns these into its own entities; nothing here knows one.

/// A body's shape in its own frame [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A sphere (balls).
    Sphere {
        /// Radius [m].
        radius: f64,
    },
    /// A cylinder about `axis` through the body origin (wheels).
    Cylinder {
        /// Radius [m].
        radius: f64,
        /// Length along the axis [m].
        length: f64,
        /// Unit axis in the body frame.
        axis: [f64; 3],
    },
    /// A box (links, spring tips).
    Box {
        /// Centre in the body frame [m].
        center: [f64; 3],
        /// Half sizes [m].
        half_size: [f64; 3],
    },
}

/// One body of the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyVisual {
    /// Path in the physical hierarchy below the world, e.g. `base/link1/gear2/OW1`.
    pub path: String,
    /// Index of the parent body in the list (None for the root).
    pub parent: Option<usize>,
    /// Its shape.
    pub shape: Shape,
}

/// A body's world pose.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyPose {
    /// Position [m].
    pub translation: [f64; 3],
    /// Orientation as a unit quaternion (x, y, z, w).
    pub rotation_xyzw: [f64; 4],
}

/// One ball–wheel contact at the last step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactVisual {
    /// Name, e.g. `gear1/OW1`.
    pub name: String,
    /// Contact point [m].
    pub point: [f64; 3],
    /// Normal force on the ball [N].
    pub normal_force: [f64; 3],
    /// Tangential (traction) force on the ball [N].
    pub tangential_force: [f64; 3],
    /// Gross sliding (friction budget exhausted).
    pub sliding: bool,
    /// Slip speed [m/s].
    pub slip_speed_mps: f64,
    /// Maximum subsurface shear stress [Pa].
    pub tau_max_pa: f64,
}

/// A transmission shaft, drawn as a line from the driving wheel to what it drives.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShaftVisual {
    /// Name, e.g. `gear1_OW2_to_joint2`.
    pub name: String,
    /// Driving end [m].
    pub from: [f64; 3],
    /// Driven end [m].
    pub to: [f64; 3],
}
