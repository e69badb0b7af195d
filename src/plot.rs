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

/// The paper's Fig. 6: normal force [N] against maximum shear stress [MPa], with the strength
/// (and strength / safety factor) as horizontal lines and the allowable force marked.
pub fn draw_shear_vs_force(
    path: &Path,
    points: &[(f64, f64)],
    strength_pa: f64,
    safety_factor: f64,
    allowable_n: f64,
    material: &str,
    mu: f64,
) -> Result<()> {
    register_font();
    let e = |e: &dyn std::fmt::Display| anyhow!("plotting {}: {e}", path.display());
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let s_mpa = strength_pa * 1e-6;
    let x_hi = points.iter().map(|p| p.0).fold(allowable_n, f64::max) * 1.05;
    let y_hi = points.iter().map(|p| p.1).fold(s_mpa, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Normal force vs maximum shear stress ({material}, μ = {mu})"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_hi, 0.0..y_hi)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("normal force [N]")
        .y_desc("maximum shear stress τmax [MPa]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    let blue = BLUE.to_rgba();
    chart
        .draw_series(LineSeries::new(
            points.iter().cloned(),
            blue.stroke_width(2),
        ))
        .map_err(|x| e(&x))?
        .label("τmax (Hertz + sliding traction)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
    let red = RED.to_rgba();
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, s_mpa), (x_hi, s_mpa)],
            red.stroke_width(2),
        ))
        .map_err(|x| e(&x))?
        .label(format!("shear strength {s_mpa:.0} MPa"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    if safety_factor != 1.0 {
        let lim = s_mpa / safety_factor;
        let orange = Palette99::pick(4).to_rgba();
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, lim), (x_hi, lim)],
                orange.stroke_width(1),
            ))
            .map_err(|x| e(&x))?
            .label(format!("strength / {safety_factor}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(1))
            });
    }
    let green = Palette99::pick(1).to_rgba();
    chart
        .draw_series(LineSeries::new(
            vec![(allowable_n, 0.0), (allowable_n, y_hi)],
            green.stroke_width(2),
        ))
        .map_err(|x| e(&x))?
        .label(format!("allowable force {allowable_n:.0} N"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
