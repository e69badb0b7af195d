//! `nhsim run SCENE`.

use super::{load_scene, make_exact, simulate_prepared};
use crate::cli::{PlantArg, RunArgs};
use crate::output::Interrupt;
use crate::output::{write_atomic, Discard, RunProgress, TraceWriter};
use crate::plot::PlotRecorder;
use crate::Failure;
use anyhow::{anyhow, Context};
use nhsim_contact::fastsim::{CROWNED_RIM_AGREEMENT, FLAT_RIM_AGREEMENT};
use nhsim_contact::text::number;
use nhsim_contact::RimProfile;
use nhsim_scenes::schema::PlantKind;
use nhsim_scenes::Scene;
use nhsim_sim::run::metrics::RunSummary;
use nhsim_sim::run::Observer;
use nhsim_viewer::{RerunLogger, Sink};
use std::path::PathBuf;

/// Runs the scene, writes DIR/trace.csv and DIR/summary.json, prints the summary.
pub fn main(a: RunArgs) -> Result<(), Failure> {
    let mut scene = load_scene(&a.scene)?;
    if a.exact {
        make_exact(&mut scene);
    }
    let plant = match a.plant {
        Some(PlantArg::Kinematic) => PlantKind::Kinematic,
        Some(PlantArg::Dynamic) => PlantKind::Dynamic,
        None => scene.plant,
    };
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = scene
            .name
            .trim_end_matches(".toml")
            .replace(['\\', ':'], "_");
        PathBuf::from("out").join(stem.trim_start_matches(['/', '.']))
    });
    // The arguments are checked before the output directory is made.
    let sink = match (&a.rrd, &a.connect, a.spawn) {
        (Some(p), None, false) => Some(Sink::File(p.clone())),
        (None, Some(u), false) => Some(Sink::Connect((!u.is_empty()).then(|| u.clone()))),
        (None, None, true) => Some(Sink::Spawn),
        (None, None, false) => None,
        _ => {
            return Err(Failure::Input(anyhow!(
                "--rrd, --connect and --spawn are alternatives: give one"
            )))
        }
    };
    if let Some(s) = &sink {
        s.check().map_err(|e| Failure::Input(anyhow!("{e}")))?;
    }
    if a.log_rate.is_some() && sink.is_none() {
        return Err(Failure::Input(anyhow!(
            "--log-rate sets the viewer's logging rate: give it with --rrd, --connect or --spawn"
        )));
    }
    if plant == PlantKind::Kinematic && a.exact {
        return Err(Failure::Input(anyhow!(
            "--exact integrates the dynamic plant, and this run is on the kinematic one (the scene's simulation.plant or --plant): drop --exact or add --plant dynamic"
        )));
    }
    if !(a.log_rate_hz().is_finite() && a.log_rate_hz() > 0.0) {
        return Err(Failure::Input(anyhow!(
            "--log-rate: {} Hz is outside the allowed range (0, ∞): a finite rate above 0",
            number(a.log_rate_hz())
        )));
    }
    scene.runs_on(plant).map_err(super::failure)?;
    // The plot is drawn after the run: a path it cannot be written to is refused before it.
    if let Some(p) = &a.plot {
        crate::plot::check_path(p).map_err(Failure::Input)?;
    }
    let io = |e: anyhow::Error| Failure::Input(e);
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output directory {}", out.display()))
        .map_err(io)?;
    // A summary from an earlier run in the same directory would stand beside this run's trace
    // if this one fails: it goes now, and this run's is written only when it succeeds.
    let summary_path = out.join("summary.json");
    let replace = |e: std::io::Error| {
        io(anyhow::Error::new(e).context(format!("cannot replace {}", summary_path.display())))
    };
    // A regular file is removed in the background (it may wait on the disk); the run waits
    // for that only as it returns.
    let earlier_summary = match std::fs::symlink_metadata(&summary_path) {
        Ok(m) if m.is_dir() => {
            return Err(Failure::Input(anyhow!(
                "{} is a directory: the run's summary cannot be written there",
                summary_path.display()
            )))
        }
        Ok(m) if m.is_file() => Discard::earlier(&summary_path).map_err(replace)?,
        Ok(_) => {
            std::fs::remove_file(&summary_path).map_err(replace)?;
            Discard::default()
        }
        Err(_) => Discard::default(),
    };
    // Built and, if its law has the horizon, planned: the length for the output check, and the
    // run that is then simulated (one planning).
    let prepared = scene.prepare(plant).map_err(crate::cmd::failure)?;
    let length = prepared.length();
    crate::budget::check(
        &scene,
        plant,
        length,
        &out,
        true,
        (a.rrd.is_some()).then_some(a.log_rate_hz()),
    )?;
    let duration_s = length.0;
    if let Some(line) = crate::budget::long_run_note(&scene, plant, length) {
        note!("{line}");
    }
    if let Some(line) = traction_note(&scene, plant) {
        note!("{line}");
    }
    let mut viewer = match &sink {
        Some(s) => {
            let target = scene
                .arm
                .as_ref()
                .map(|x| x.target.theta().to_vec())
                .unwrap_or_default();
            Some(
                RerunLogger::new(s, a.log_rate_hz(), &scene.name, &target)
                    .map_err(|e| Failure::Input(anyhow!("{e}")))?
                    .0,
            )
        }
        None => None,
    };
    let trace_path = out.join("trace.csv");
    let interval = match plant {
        PlantKind::Kinematic => 0.0,
        PlantKind::Dynamic => scene.trace_interval_s,
    };
    let mut trace = TraceWriter::create(&trace_path, interval).map_err(io)?;
    let mut plot = PlotRecorder::default();
    let mut interrupt = Interrupt::install();
    let mut progress = RunProgress::new(duration_s);
    let result = {
        let mut obs: Vec<&mut dyn Observer> = vec![&mut interrupt, &mut trace, &mut progress];
        if a.plot.is_some() {
            obs.push(&mut plot);
        }
        if let Some(v) = viewer.as_mut() {
            obs.push(v);
        }
        simulate_prepared(&scene, prepared, &mut obs)
    };
    progress.finish();
    // The trace and the recording up to a failure or an interrupt are kept either way.
    let flushed = trace.finish();
    let delivered = viewer.as_ref().is_none_or(|v| v.flush());
    let frames = viewer.as_ref().map(|v| v.frames());
    if !delivered {
        // The SDK would wait on exit, without bound, for a stream nobody takes: leave it.
        std::mem::forget(viewer.take());
    }
    if interrupt.fired() {
        match &flushed {
            Ok(()) => note!(
                "interrupted: the trace ({}) and any recording hold everything simulated so far; no summary was written",
                trace_path.display()
            ),
            Err(e) => note!(
                "interrupted, and the trace could not be written in full ({e:#}); any recording holds everything simulated so far; no summary was written"
            ),
        }
        // `exit` runs no destructor: the earlier summary's removal is waited for here.
        drop(earlier_summary);
        std::process::exit(130);
    }
    let summary = result?;
    flushed.map_err(Failure::Sim)?;
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    write_atomic(&summary_path, json.as_bytes()).map_err(Failure::Sim)?;
    if let Some(p) = &a.plot {
        let title = format!(
            "{} — {} on the {} plant",
            scene.name, summary.controller, summary.plant
        );
        plot.draw(p, &title)
            .map_err(|e| Failure::Sim(anyhow!("{e:#}")))?;
    }
    if a.json {
        say!("{json}");
    } else {
        print_human(&summary);
        say!(
            "wrote     {}, {}",
            trace_path.display(),
            out.join("summary.json").display()
        );
        if let Some(p) = &a.plot {
            say!("plot      {}", p.display());
        }
        match (&sink, &frames) {
            (Some(Sink::File(p)), Some(n)) => say!(
                "recording {} ({n} frames, {})",
                p.display(),
                log_rate_text(a.log_rate_hz(), scene.step_s(plant))
            ),
            (Some(Sink::Connect(url)), Some(n)) => {
                let url = url.as_deref().unwrap_or(nhsim_viewer::DEFAULT_URL);
                if delivered {
                    say!(
                        "viewer    reached at {url}: streamed {n} frames, {}",
                        log_rate_text(a.log_rate_hz(), scene.step_s(plant))
                    );
                } else {
                    say!(
                        "viewer    at {url} did not take the whole stream within {} s: {n} frames sent, not all confirmed (is it a Rerun viewer?)",
                        nhsim_viewer::STREAM_FLUSH_TIMEOUT.as_secs(),
                    );
                }
            }
            (Some(Sink::Spawn), Some(n)) => say!(
                "viewer    started: streamed {n} frames, {}{}",
                log_rate_text(a.log_rate_hz(), scene.step_s(plant)),
                if delivered {
                    ""
                } else {
                    " (not all confirmed)"
                }
            ),
            _ => {}
        }
    }
    Ok(())
}

fn list(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", s.join(", "))
}

/// A note before a run on the dynamic plant whose contacts are not on the closed-form law's
/// validated ground: on the brush (Kalker's simplified theory in time: FASTSIM itself, tens
/// of times the closed-form law's cost — the default on flat rims, whose elliptical patch the
/// closed-form law meets only within [`FLAT_RIM_AGREEMENT`] of the friction budget against
/// [`CROWNED_RIM_AGREEMENT`] on a crowned rim's circle), or flat rims on the closed form
/// (docs/contact.md, "The runtime law against FASTSIM").
fn traction_note(scene: &Scene, plant: PlantKind) -> Option<String> {
    if plant != PlantKind::Dynamic {
        return None;
    }
    let flat = matches!(scene.model.params.gear.rim, RimProfile::Flat);
    match (scene.model.contact.brush, flat) {
        (Some(b), _) => Some(format!(
            "note: the contacts' traction is Kalker's simplified theory in time (traction_law = \"brush\", {} × {} elements a contact: FASTSIM's steady state), some 75 times slower than the closed-form law on the rig{}; traction_law = \"closed_form\" runs fast (docs/contact.md)",
            b.strips,
            b.elements,
            if flat {
                format!(
                    ", and the default on a flat-rimmed rig: on its ellipse the closed-form law agrees with FASTSIM only within about {FLAT_RIM_AGREEMENT:.2} of the friction budget (μN; μNc for the spin moment), against {CROWNED_RIM_AGREEMENT:.2} on a crowned rim's circle"
                )
            } else {
                String::new()
            }
        )),
        (None, true) => Some(format!(
            "note: flat rims on the closed-form traction law: it agrees with FASTSIM within {CROWNED_RIM_AGREEMENT:.2} of the friction budget (μN; μNc for the spin moment) on a crowned rim's circular patch, on a flat rim's ellipse only within about {FLAT_RIM_AGREEMENT:.2} (partial slip under spin); {} (docs/contact.md)",
            if scene.model.is_rig() {
                "traction_law = \"brush\", a flat-rimmed rig's default, runs FASTSIM itself"
            } else {
                "traction_law = \"brush\" runs FASTSIM itself, at some hundred times the cost a contact"
            }
        )),
        (None, false) => None,
    }
}

/// The short human summary.
pub fn print_human(s: &RunSummary) {
    say!(
        "scene     {} ({} law, {} plant, {} joint{})",
        s.scene,
        s.controller,
        s.plant,
        s.joints,
        if s.joints == 1 { "" } else { "s" }
    );
    say!(
        "ran       {:.4} s simulated in {} steps of {} s ({:.3} s wall)",
        s.duration_s,
        s.steps,
        s.dt_s,
        s.wall_s
    );
    if let Some(f) = s.time_scale_factor {
        say!("scaling   uniform time scale S_f = {f:.4}");
    }
    if let Some(p) = &s.planned {
        say!(
            "planned   {:.3} s within {:.0} % of every capacity (shaped over {:.3} s); predicted peak use {:.1} %, min margin {:.1} %",
            p.duration_s,
            100.0 * p.margin,
            p.window_s,
            100.0 * p.peak_use,
            100.0 * p.min_margin
        );
    }
    if let Some(d) = &s.dilation {
        say!(
            "clock     the law's clock read {:.3} s after {:.3} s simulated (mean λ = {:.3}, within {:.0} % of every capacity)",
            d.clock_s,
            d.simulated_s,
            d.mean_lambda,
            100.0 * d.margin
        );
    }
    // A rig holds α and turns its input wheel: it has no target and no error index.
    let rig = s.dynamic.as_ref().is_some_and(|d| d.rig.is_some());
    if rig {
        say!(
            "final φ   {:.6} rad (OW₁'s angle: the output wheel's)",
            s.final_phi_rad
        );
    } else {
        say!(
            "final θ   {} deg   (target {})",
            list(&s.final_theta_deg),
            list(&s.target_theta_deg)
        );
        say!(
            "final φ   {:.6} rad (target {:.6})",
            s.final_phi_rad,
            s.target_phi_rad
        );
        say!(
            "E         {:.6e} deg  (Σ|θf − θd|, eq. 38)",
            s.error_index_deg
        );
    }
    say!(
        "inputs    max |u1| = {:.4} rad/s, max |u2| = {:.4} rad/s; max |θ| = {} deg",
        s.max_abs_u1,
        s.max_abs_u2,
        list(&s.max_abs_theta_deg)
    );
    if let Some(d) = &s.dynamic {
        say!(
            "contacts  preload {:.1} N; peak normal force {:.1} N (allowable {:.1} N); peak τmax {:.0} MPa, min shear margin {:.3} (safety factor {})",
            d.preload_n,
            d.max_normal_force_n,
            d.allowable_normal_force_n,
            d.max_tau_max_pa * 1e-6,
            d.min_shear_margin,
            d.safety_factor
        );
        for g in &d.gears {
            let cells: Vec<String> = g
                .contacts
                .iter()
                .map(|c| {
                    let margin = if c.min_rolling_margin < 1e300 {
                        format!("{:.1}×", c.min_rolling_margin)
                    } else {
                        "—".into()
                    };
                    format!(
                        "{} {:.1} N: rolling margin {margin}, gross slip {}; budget full {} of the run, μ-use {:.2} (spin included); slip ≤ {:.2e} m/s",
                        c.name,
                        c.max_normal_force_n,
                        percent(c.gross_slip_fraction, 1),
                        percent(c.slip_fraction, 0),
                        c.max_traction_ratio,
                        c.max_slip_speed_mps,
                    )
                })
                .collect();
            say!("gear {}", g.joint);
            for cell in cells {
                say!("          {cell}");
            }
        }
        for m in &d.motors {
            say!(
                "motor     {}: max |τ| {:.4} N·m of {:.2} (at limit {} of steps; speed clamped {} of commands)",
                m.name,
                m.max_abs_torque_n_m,
                m.torque_limit_n_m,
                percent(m.torque_saturated_fraction, 2),
                percent(m.speed_clamped_fraction, 1)
            );
        }
        if let Some(r) = &d.rig {
            match (r.ratio, r.ratio_error, r.friction_limit_torque_n_m) {
                (Some(ratio), Some(e), Some(limit)) => say!(
                    "rig       α = {:.1}°: ω_OW/ρ = {ratio:.6} vs (r_I/r_O)cos α = {:.6} (error {:+.4} %); load {:.4} N·m vs friction limit μNr {limit:.4} N·m",
                    r.alpha_deg,
                    r.ideal_ratio,
                    100.0 * e,
                    r.load_torque_n_m,
                ),
                _ => say!(
                    "rig       α = {:.1}°: ratio not measured: the run ends before its window opens at 2·max(ramp_s, 0.01 s) = {} s",
                    r.alpha_deg, r.window_from_s
                ),
            }
        }
        say!(
            "flags     normal_force_exceeded = {}, shear_exceeded = {}, torque_saturated = {}",
            d.normal_force_exceeded,
            d.shear_exceeded,
            d.torque_saturated
        );
        if let Some(n) = &d.newton {
            say!(
                "implicit  {:.2} Newton solves per step ({:.2} factorised); {} steps retaken in substeps (gross slip, Newton short or a joint's rate jump); {} of {} steps unconverged{}",
                n.solves as f64 / n.steps.max(1) as f64,
                n.factorisations as f64 / n.steps.max(1) as f64,
                n.substepped_steps,
                n.unconverged_steps,
                n.steps,
                if n.unconverged_steps > 0 {
                    " (accepted at the iteration limit: try a smaller implicit_dt_s)"
                } else {
                    ""
                }
            );
        }
    }
}

/// The recording's rate as logged: at most one frame per step of `step_s` [s].
fn log_rate_text(asked_hz: f64, step_s: f64) -> String {
    if asked_hz * step_s > 1.0 {
        format!(
            "one per step at {} Hz (--log-rate {} Hz is above the step rate)",
            number(1.0 / step_s),
            number(asked_hz)
        )
    } else {
        format!("at {} Hz", number(asked_hz))
    }
}

/// A fraction as a percentage to `decimals` places; one that is not zero but would print as
/// zero reads "< 0.01 %" (at two places), so a peak at a limit is never shown beside "0 %".
fn percent(fraction: f64, decimals: usize) -> String {
    let p = 100.0 * fraction;
    let least = 10f64.powi(-(decimals as i32));
    if p > 0.0 && p < 0.5 * least {
        format!("< {least:.decimals$} %")
    } else {
        format!("{p:.decimals$} %")
    }
}

#[cfg(test)]
mod tests {
    use super::{percent, traction_note, FLAT_RIM_AGREEMENT};
    use nhsim_scenes::schema::PlantKind;
    use nhsim_scenes::{read_source, Scene};

    /// A rig with flat rims runs on the brush by default and is told why and what it costs; on
    /// the closed form it is told how far that law is validated on their patch, as is an arm
    /// with flat rims, which takes the closed form; on crowned rims (the shipped scenes')
    /// nothing is said unless the brush is asked for, and the kinematic plant has no contacts
    /// to speak of.
    #[test]
    fn runs_are_told_which_traction_law_their_contacts_take() {
        let text = read_source("gear/rig").unwrap().text;
        let crowned = Scene::parse("rig", "rig.toml", &text).unwrap();
        assert_eq!(traction_note(&crowned, PlantKind::Dynamic), None);
        let with = |extra: &str| {
            let t = text.replace("[dynamic]\n", &format!("[dynamic]\n{extra}\n"));
            assert_ne!(t, text, "the rig has a [dynamic] table to set the rim in");
            Scene::parse("rig", "rig.toml", &t).unwrap()
        };
        let flat = with("flat_rim = true");
        assert!(flat.model.contact.brush.is_some());
        let line = traction_note(&flat, PlantKind::Dynamic).unwrap();
        assert!(
            line.contains("64 × 64")
                && line.contains(&format!("within about {FLAT_RIM_AGREEMENT:.2} "))
                && line.contains("closed_form"),
            "{line}"
        );
        assert_eq!(traction_note(&flat, PlantKind::Kinematic), None);
        let fast = with("flat_rim = true\ntraction_law = \"closed_form\"");
        assert!(fast.model.contact.brush.is_none());
        let line = traction_note(&fast, PlantKind::Dynamic).unwrap();
        assert!(
            line.contains(&format!("within about {FLAT_RIM_AGREEMENT:.2} ")),
            "{line}"
        );
        let brush = with("traction_law = \"brush\"\nbrush_strips = 20");
        let line = traction_note(&brush, PlantKind::Dynamic).unwrap();
        assert!(line.contains("20 × 64") && !line.contains("flat"), "{line}");
        // An arm with flat rims takes the closed form, and is told why.
        let arm = read_source("paper/expA-dynamic").unwrap().text;
        let arm = arm.replace("[dynamic]\n", "[dynamic]\nflat_rim = true\n");
        let arm = Scene::parse("arm", "arm.toml", &arm).unwrap();
        assert!(arm.model.contact.brush.is_none());
        let line = traction_note(&arm, PlantKind::Dynamic).unwrap();
        assert!(line.contains("hundred times the cost"), "{line}");
    }

    /// A fraction too small for the places shown reads as under the last place, not as zero;
    /// zero and the rest print as they are.
    #[test]
    fn a_fraction_that_rounds_to_zero_reads_as_under_the_last_place() {
        assert_eq!(percent(0.0, 2), "0.00 %");
        assert_eq!(percent(3.0 / 84_865.0, 2), "< 0.01 %");
        assert_eq!(percent(0.0015, 2), "0.15 %");
        assert_eq!(percent(0.004, 0), "< 1 %");
        assert_eq!(percent(0.5, 0), "50 %");
    }
}
