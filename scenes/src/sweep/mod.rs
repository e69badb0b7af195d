//! Design studies: a scene run over the Cartesian product of values of some of its fields.
//!
//! [`fields`] says which fields may be swept, [`plan`] orders the cases and writes each case's
//! scene, [`record`] is what is kept of a case, and [`recommend`] picks the preload. Running
//! the cases and writing files is the caller's business.

pub mod fields;
pub mod plan;
pub mod recommend;
pub mod record;

pub use fields::{FieldKind, FieldPath};
pub use plan::{Axis, Plan, Shard, Value};
pub use recommend::{recommend, Criteria, Recommendation};
pub use record::{table_csv, CaseMetrics, CaseRecord, Manifest, Status};

/// A study that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A path that is not a sweepable field of this scene.
    #[error("--set {path}: {message}")]
    Path {
        /// The path as given.
        path: String,
        /// What is wrong, and what is valid.
        message: String,
    },
    /// A value or range that cannot be used for its field.
    #[error("--set {path}: {message}")]
    Value {
        /// The path.
        path: String,
        /// What is wrong, and what is allowed.
        message: String,
    },
    /// A bad `--shard`.
    #[error("--shard {0}")]
    Shard(String),
    /// The base scene's source is not TOML.
    #[error("scene: {0}")]
    Scene(String),
}

#[cfg(test)]
mod tests;
