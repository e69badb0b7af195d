//! The body of the scene fuzz target (`fuzz/fuzz_targets/scene.rs`), kept here so the test
//! suite replays the committed corpus through the same code without a fuzzer.
//!
//! Contract checked: any bytes either give a scene or a [`crate::SceneError`] with a message,
//! never a panic; an accepted scene builds its controller (or says why not) and has finite,
//! positive time steps; every line also goes through the sweep's `--set` parser.

use crate::sweep::Axis;
use crate::Scene;

/// Parses, validates and uses `data` as a scene. Err says which contract broke.
pub fn exercise(data: &[u8]) -> Result<(), String> {
    let Ok(text) = std::str::from_utf8(data) else {
        return Ok(());
    };
    for line in text.lines().take(16) {
        let _ = Axis::parse(line);
    }
    match Scene::parse("fuzz", "fuzz.toml", text) {
        Ok(scene) => {
            if !(scene.dt_s.is_finite() && scene.dt_s > 0.0) {
                return Err(format!("accepted dt_s = {}", scene.dt_s));
            }
            let d = &scene.model.params;
            // dt_s is validated to (0, 1e-3); the implicit step to at most the control period.
            let exact_ok = d.dt_s.is_finite() && d.dt_s > 0.0 && d.dt_s < 1e-3;
            let implicit_ok = d.implicit_dt_s.is_finite()
                && d.implicit_dt_s > 0.0
                && d.implicit_dt_s <= d.control_period_s;
            if !(exact_ok && implicit_ok && d.slip_substeps >= 1 && d.exact_pgs_iterations >= 1) {
                return Err(format!(
                    "accepted dynamic dt {} / implicit dt {} (control period {}), {} substeps, {} PGS iterations",
                    d.dt_s, d.implicit_dt_s, d.control_period_s, d.slip_substeps, d.exact_pgs_iterations
                ));
            }
            let preload = scene.model.preload_n;
            if !(preload.is_finite() && preload > 0.0) {
                return Err(format!("accepted preload {preload}"));
            }
            if let Some(s) = scene.duration_s {
                if !(s.is_finite() && s > 0.0) {
                    return Err(format!("accepted duration {s}"));
                }
            }
            let _ = scene.controller();
            Ok(())
        }
        Err(e) => {
            if e.message.is_empty() || e.file != "fuzz.toml" {
                return Err(format!("unhelpful error: {e:?}"));
            }
            Ok(())
        }
    }
}
