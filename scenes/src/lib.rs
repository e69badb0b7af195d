//! # nhsim-scenes: scene files
//!
//! The TOML scene format ([`schema`]), its validation into a runnable [`Scene`] with errors that
//! name file, line, column, field and allowed range ([`SceneError`]), and the shipped scenes
//! ([`builtin`]).

pub mod builtin;
mod dynamic;
pub mod error;
pub mod fuzzing;
pub mod locate;
pub mod scene;
pub mod schema;
pub mod sweep;

pub use builtin::{load, read_source, SceneSource, BUILTIN};
pub use error::SceneError;
pub use scene::{ArmSetup, Check, Expectation, Scene};
