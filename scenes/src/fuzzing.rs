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
            let d = &scene.dynamic;
            let ok = |x: f64| x.is_finite() && x > 0.0 && x <= d.control_period_s;
            if !(ok(d.dt_s) && ok(d.implicit_dt_s)) {
                return Err(format!(
                    "accepted dynamic dt {} / implicit dt {} (control period {})",
                    d.dt_s, d.implicit_dt_s, d.control_period_s
                ));
            }
            if !(d.gear.preload_n().is_finite() && d.gear.preload_n() > 0.0) {
                return Err(format!("accepted preload {}", d.gear.preload_n()));
            }
            if let Some(s) = scene.duration_s {
                if !(s.is_finite() && s > 0.0) {
                    return Err(format!("accepted duration {s}"));
                }
            }
            let _ = scene.build_controller();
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
