//! PNG plots of a run, like the paper's Figs. 10, 11, 16 and 18: joint angles [deg] and the two
//! inputs [rad/s] against time. Text uses the DejaVu Sans font embedded in the binary, so no
//! system font library is needed.

use anyhow::{anyhow, Result};
use nhsim_sim::run::{Frame, Observer};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// Points kept per series (memory stays bounded on long runs).
const MAX_POINTS: usize = 4000;

/// Registers the embedded font as plotters' "sans-serif".
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is embedded and known-good; failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Keeps a bounded, evenly decimated copy of a run for plotting.
#[derive(Default)]
pub struct PlotRecorder {
    stride: usize,
    seen: usize,
    t: Vec<f64>,
    theta_deg: Vec<Vec<f64>>,
    u1: Vec<f64>,
    u2: Vec<f64>,
}

impl Observer for PlotRecorder {
    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        if self.stride == 0 {
            self.stride = 1;
            self.theta_deg = vec![vec![]; f.y.joints()];
        }
        self.seen += 1;
        if !(self.seen - 1).is_multiple_of(self.stride) {
            return Ok(());
        }
        self.t.push(f.t);
        for (s, th) in self.theta_deg.iter_mut().zip(f.y.theta()) {
            s.push(th.to_degrees());
        }
        self.u1.push(f.u.u1);
        self.u2.push(f.u.u2);
        if self.t.len() >= 2 * MAX_POINTS {
            let half = |v: &mut Vec<f64>| {
                *v = v.iter().step_by(2).cloned().collect();
            };
            half(&mut self.t);
            self.theta_deg.iter_mut().for_each(half);
            half(&mut self.u1);
            half(&mut self.u2);
            self.stride *= 2;
        }
        Ok(())
    }
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// Line series drawn on one panel.
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// y values (same length as the x values).
    pub y: &'a [f64],
}

/// Draws stacked panels sharing an x axis: each panel is (y-axis label, series).
pub fn draw_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    x: &[f64],
    panels: &[(&str, Vec<Series>)],
) -> Result<()> {
    register_font();
    let e = |e: &dyn std::fmt::Display| anyhow!("plotting {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1000, 380 * panels.len() as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|x| e(&x))?;
    let areas = root.split_evenly((panels.len(), 1));
    let (x0, x1) = range(x.iter().cloned());
    for (area, (ylabel, series)) in areas.iter().zip(panels) {
        let (y0, y1) = range(series.iter().flat_map(|s| s.y.iter().cloned()));
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(*ylabel)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(&x))?;
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    x.iter().cloned().zip(s.y.iter().cloned()),
                    color.stroke_width(2),
                ))
                .map_err(|x| e(&x))?
                .label(s.label.clone())
                .legend(move |(lx, ly)| {
                    PathElement::new(vec![(lx, ly), (lx + 20, ly)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

impl PlotRecorder {
    /// Draws joint angles and inputs against time.
    pub fn draw(&self, path: &Path, title: &str) -> Result<()> {
        let angles = self
            .theta_deg
            .iter()
            .enumerate()
            .map(|(i, y)| Series {
                label: format!("θ{} [deg]", i + 1),
                y,
            })
            .collect();
        let inputs = vec![
            Series {
                label: "u1 = dθ1/dt [rad/s]".into(),
                y: &self.u1,
            },
            Series {
                label: "u2 = ρ1 [rad/s]".into(),
                y: &self.u2,
            },
        ];
        draw_panels(
            path,
            title,
            "time [s]",
            &self.t,
            &[("joint angle [deg]", angles), ("input [rad/s]", inputs)],
        )
    }
}
