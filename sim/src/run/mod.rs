//! The run loop: sample the controller, report to observers, step the plant — until the scene's
//! duration or the controller's planned horizon. It knows nothing of files or viewers: those are
//! [`Observer`]s supplied by the caller.

pub mod columns;
pub mod metrics;
pub mod report;
pub mod visual;

use crate::config::{Command, Configuration};
use crate::control::Controller;
use crate::plant::Plant;
use crate::SimError;
use columns::TraceColumn;
use std::time::Instant;

/// A time-dilated law may take at most this many times its run length of simulated time.
pub const MAX_DILATION: f64 = 50.0;

/// One reported instant of a run.
#[derive(Clone, Copy)]
pub struct Frame<'a> {
    /// Step index (0 at the start; the final frame has index = number of steps).
    pub step: usize,
    /// Simulated time [s].
    pub t: f64,
    /// The law's own clock, for a time-dilated law [s].
    pub clock: Option<f64>,
    /// Encoder reading.
    pub y: &'a Configuration,
    /// Command at this instant.
    pub u: Command,
    /// Plant-specific values (see [`Plant::trace_columns`]).
    pub extra: &'a [f64],
    /// The final frame of the run.
    pub last: bool,
    /// The plant, read-only: for observers that draw it ([`Plant::visual_bodies`] …).
    pub plant: &'a dyn Plant,
}

/// Something that watches a run: a trace writer, metrics, a viewer.
pub trait Observer {
    /// Called once before the run with the plant's extra columns.
    fn start(&mut self, _extra_columns: &[TraceColumn]) -> Result<(), String> {
        Ok(())
    }

    /// Called after every step and once at the end (`last`). An error stops the run.
    fn observe(&mut self, frame: &Frame) -> Result<(), String>;
}

/// How long and how finely to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    /// Time step [s].
    pub dt: f64,
    /// Run length [s]; `None` means the controller's horizon.
    pub duration: Option<f64>,
}

/// What a finished run reports besides the observers' records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOutcome {
    /// Steps taken.
    pub steps: usize,
    /// Simulated time covered [s].
    pub duration_s: f64,
    /// Wall-clock time of the loop [s].
    pub wall_s: f64,
}

/// Runs `controller` on `plant` as `spec` says, reporting each frame to every observer.
pub fn run(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    spec: RunSpec,
    observers: &mut [&mut dyn Observer],
) -> Result<RunOutcome, SimError> {
    let start = Instant::now();
    let t0 = plant.time();
    let y0 = plant.measure();
    controller
        .sample(t0, &y0)
        .map_err(|source| SimError::Control { t: t0, source })?;
    let duration = match spec
        .duration
        .or_else(|| controller.horizon().map(|h| h - t0))
    {
        Some(d) if d > 0.0 && d.is_finite() => d,
        Some(d) => return Err(SimError::Spec(format!("run length {d} s must be > 0"))),
        None => {
            return Err(SimError::Spec(
                "no duration: the scene gives none and the controller has no horizon".into(),
            ))
        }
    };
    if !(spec.dt > 0.0 && spec.dt.is_finite()) {
        return Err(SimError::Spec(format!(
            "time step {} s must be > 0",
            spec.dt
        )));
    }
    // A time-dilated law runs until its own clock has covered the run length: how much
    // simulated time that takes is the dilation's to decide, up to a bound.
    let dilated = controller.clock().is_some();
    let t_end = if dilated {
        t0 + MAX_DILATION * duration
    } else {
        t0 + duration
    };
    let clock_end = controller.clock_end().unwrap_or(t0 + duration);
    let steps = ((t_end - t0) / spec.dt - 1e-9).ceil().max(1.0) as usize;
    let columns = plant.trace_columns();
    for o in observers.iter_mut() {
        o.start(&columns).map_err(SimError::Observer)?;
    }
    let report = |observers: &mut [&mut dyn Observer], frame: Frame| {
        for o in observers.iter_mut() {
            o.observe(&frame).map_err(SimError::Observer)?;
        }
        Ok::<(), SimError>(())
    };
    let mut taken = steps;
    for step in 0..steps {
        let t = plant.time();
        let y = plant.configuration();
        let reading = plant.measure();
        controller
            .sample(t, &reading)
            .map_err(|source| SimError::Control { t, source })?;
        if dilated {
            let clock = controller.clock().unwrap_or(t);
            if clock >= clock_end - 1e-9 * duration.max(1.0) {
                taken = step;
                break;
            }
            if step + 1 == steps {
                return Err(SimError::Spec(format!(
                    "the time-dilated law's clock reached {clock:.3} s of {clock_end:.3} s in {:.1} s of simulated time ({MAX_DILATION}× the run length): the mechanism's limits hold it still",
                    t - t0
                )));
            }
        }
        let h = if step + 1 == steps {
            t_end - t
        } else {
            spec.dt
        };
        let u = plant.step(h, controller)?;
        let frame = Frame {
            step,
            t,
            clock: controller.clock(),
            y: &y,
            u,
            extra: plant.trace_values(),
            last: false,
            plant: &*plant,
        };
        report(observers, frame)?;
    }
    let t = plant.time();
    let y = plant.configuration();
    let reading = plant.measure();
    controller
        .sample(t, &reading)
        .map_err(|source| SimError::Control { t, source })?;
    let u = controller
        .command(t, &reading)
        .map_err(|source| SimError::Control { t, source })?;
    let frame = Frame {
        step: taken,
        t,
        clock: controller.clock(),
        y: &y,
        u,
        extra: plant.trace_values(),
        last: true,
        plant: &*plant,
    };
    report(observers, frame)?;
    Ok(RunOutcome {
        steps: taken,
        duration_s: t - t0,
        wall_s: start.elapsed().as_secs_f64(),
    })
}
