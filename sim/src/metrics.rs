//! Metrics of a run: the error index E of (38) and input peaks, collected by an [`Observer`].

use crate::config::Configuration;
use crate::run::{Frame, Observer};

/// The error index E = Σᵢ |θᵢ,f − θᵢ,d| of (38), in degrees.
pub fn error_index_deg(final_theta: &[f64], target_theta: &[f64]) -> f64 {
    final_theta
        .iter()
        .zip(target_theta)
        .map(|(f, d)| (f - d).abs().to_degrees())
        .sum()
}

/// Collects peaks and the final state of a run.
#[derive(Clone, Debug, Default)]
pub struct RunMetrics {
    /// max |u₁| [rad/s].
    pub max_abs_u1: f64,
    /// max |u₂| [rad/s].
    pub max_abs_u2: f64,
    /// max |θᵢ| over the run, per joint [rad].
    pub max_abs_theta: Vec<f64>,
    /// Last reported configuration.
    pub last: Option<Configuration>,
}

impl Observer for RunMetrics {
    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        self.max_abs_u1 = self.max_abs_u1.max(f.u.u1.abs());
        self.max_abs_u2 = self.max_abs_u2.max(f.u.u2.abs());
        let th = f.y.theta();
        if self.max_abs_theta.len() != th.len() {
            self.max_abs_theta = vec![0.0; th.len()];
        }
        for (m, t) in self.max_abs_theta.iter_mut().zip(th) {
            *m = m.max(t.abs());
        }
        self.last = Some(*f.y);
        Ok(())
    }
}
