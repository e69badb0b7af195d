//! Scene errors: every one names the file, the line and column, the field and what is allowed.

use std::fmt;

/// A scene that cannot be used, located in its source.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// File path or shipped scene's path.
    pub file: String,
    /// 1-based line (0 when the error is about the whole file).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// Dotted field path (`manipulator.k[1]`), empty when not about one field.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// Where a part of a scene file is, kept past validation for the errors that only building
/// its law can find (a limits plan that no motion meets, a Riccati equation without a
/// stabilising solution).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Site {
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// Dotted field path.
    pub field: String,
}

impl Site {
    /// `message` as an error of `file` at this site.
    pub fn error(&self, file: &str, message: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_string(),
            line: self.line,
            column: self.column,
            field: self.field.clone(),
            message: message.into(),
        }
    }
}
