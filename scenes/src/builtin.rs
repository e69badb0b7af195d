//! Scenes shipped inside the binary (the `.toml` files under `scenes/builtin/`).

use crate::error::SceneError;
use crate::scene::{Scene, MAX_SCENE_BYTES};

/// (name, source) of every shipped scene.
pub const BUILTIN: &[(&str, &str)] = &[
    ("gear/rig", include_str!("../builtin/gear/rig.toml")),
    (
        "gear/rig-alpha0",
        include_str!("../builtin/gear/rig-alpha0.toml"),
    ),
    (
        "gear/rig-alpha60",
        include_str!("../builtin/gear/rig-alpha60.toml"),
    ),
    (
        "gear/rig-flat",
        include_str!("../builtin/gear/rig-flat.toml"),
    ),
    (
        "gear/rig-loaded",
        include_str!("../builtin/gear/rig-loaded.toml"),
    ),
    (
        "gear/rig-overload",
        include_str!("../builtin/gear/rig-overload.toml"),
    ),
    (
        "gear/rig-overpreload",
        include_str!("../builtin/gear/rig-overpreload.toml"),
    ),
    (
        "gear/rig-ramp",
        include_str!("../builtin/gear/rig-ramp.toml"),
    ),
    (
        "gear/rig-ramp-reverse",
        include_str!("../builtin/gear/rig-ramp-reverse.toml"),
    ),
    ("paper/sim1", include_str!("../builtin/paper/sim1.toml")),
    (
        "paper/sim1-limits",
        include_str!("../builtin/paper/sim1-limits.toml"),
    ),
    ("paper/expA", include_str!("../builtin/paper/expA.toml")),
    (
        "paper/expA-dynamic",
        include_str!("../builtin/paper/expA-dynamic.toml"),
    ),
    (
        "paper/expA-compliant",
        include_str!("../builtin/paper/expA-compliant.toml"),
    ),
    (
        "paper/expA-saturating",
        include_str!("../builtin/paper/expA-saturating.toml"),
    ),
    ("paper/sim3", include_str!("../builtin/paper/sim3.toml")),
    (
        "paper/sim3-k4",
        include_str!("../builtin/paper/sim3-k4.toml"),
    ),
    ("paper/sim4", include_str!("../builtin/paper/sim4.toml")),
    (
        "paper/arm6-limits",
        include_str!("../builtin/paper/arm6-limits.toml"),
    ),
    (
        "paper/sim4-limits",
        include_str!("../builtin/paper/sim4-limits.toml"),
    ),
    (
        "paper/sim3-limits",
        include_str!("../builtin/paper/sim3-limits.toml"),
    ),
    ("paper/proto4", include_str!("../builtin/paper/proto4.toml")),
    (
        "paper/proto4-limits",
        include_str!("../builtin/paper/proto4-limits.toml"),
    ),
];

/// The path a shipped scene has in the repository (what error messages name).
pub fn builtin_path(name: &str) -> String {
    format!("scenes/builtin/{name}.toml")
}

/// A scene's text and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSource {
    /// Shipped name or the path given.
    pub name: String,
    /// File named in messages.
    pub file: String,
    /// The TOML text.
    pub text: String,
}

impl SceneSource {
    /// Parses and validates the text.
    pub fn parse(&self) -> Result<Scene, SceneError> {
        Scene::parse(&self.name, &self.file, &self.text)
    }
}

/// Loads `arg`: a shipped scene's name (`paper/sim4`) or a path to a scene file.
pub fn load(arg: &str) -> Result<Scene, SceneError> {
    read_source(arg)?.parse()
}

/// Reads `arg`'s text without validating it: a shipped scene's name or a path to a scene file
/// (at most [`MAX_SCENE_BYTES`], UTF-8).
pub fn read_source(arg: &str) -> Result<SceneSource, SceneError> {
    if let Some((name, src)) = BUILTIN.iter().find(|(n, _)| *n == arg) {
        return Ok(SceneSource {
            name: name.to_string(),
            file: builtin_path(name),
            text: src.to_string(),
        });
    }
    let whole = |message: String| SceneError {
        file: arg.to_string(),
        line: 0,
        column: 0,
        field: String::new(),
        message,
    };
    let src = read_text(arg, MAX_SCENE_BYTES).map_err(|e| match e {
        TextError::Missing(e) => whole(format!(
            "not a shipped scene and not a readable file ({e}); shipped scenes: {}",
            BUILTIN
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        )),
        TextError::Other(m) => whole(m),
    })?;
    Ok(SceneSource {
        name: arg.into(),
        file: arg.into(),
        text: src,
    })
}

/// Why a text file could not be read.
#[derive(Debug)]
pub enum TextError {
    /// It does not exist or cannot be looked at.
    Missing(std::io::Error),
    /// It is not a regular file, too large, unreadable or not UTF-8 (the message says which).
    Other(String),
}

/// The UTF-8 text of the regular file at `path`, at most `max_bytes` long. A directory, a
/// device, a pipe or a socket is refused before it is opened (a stream has no end and a pipe
/// with no writer blocks), and the read stops one byte past the limit, so a file that grows
/// while it is read cannot exhaust memory either.
pub fn read_text(path: &str, max_bytes: usize) -> Result<String, TextError> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(TextError::Missing)?;
    if meta.is_dir() {
        return Err(TextError::Other("a directory, not a file".into()));
    }
    if !meta.is_file() {
        return Err(TextError::Other(
            "not a regular file (a device, pipe or socket): give the path of a TOML file".into(),
        ));
    }
    let too_large = |n: u64| {
        TextError::Other(format!(
            "{n} bytes is larger than the {max_bytes} bytes an input file may have"
        ))
    };
    if meta.len() > max_bytes as u64 {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(max_bytes as u64 + 1).read_to_end(&mut bytes))
        .map_err(|e| TextError::Other(format!("cannot read: {e}")))?;
    if bytes.len() > max_bytes {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        TextError::Other(format!(
            "not UTF-8 text (invalid byte at offset {}): scene and material files are TOML text",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// One-line description of a shipped scene.
pub fn describe(name: &str) -> Option<String> {
    let (n, src) = BUILTIN.iter().find(|(n, _)| *n == name)?;
    Scene::parse(n, &builtin_path(n), src)
        .ok()
        .map(|s| s.description)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_scene_is_valid() {
        for (name, _) in BUILTIN {
            let s = load(name).unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.description.is_empty());
            s.controller().unwrap();
        }
    }

    #[test]
    fn every_toml_under_builtin_is_registered() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("builtin");
        let mut found = vec![];
        let mut stack = vec![dir.clone()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "toml") {
                    let rel = p.strip_prefix(&dir).unwrap().with_extension("");
                    found.push(rel.to_string_lossy().replace('\\', "/"));
                }
            }
        }
        for f in found {
            assert!(
                BUILTIN.iter().any(|(n, _)| *n == f),
                "{f}.toml is not in BUILTIN"
            );
        }
    }
}
