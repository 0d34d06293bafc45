//! When the runner writes: output times are the multiples k·Δ of each interval, and a step
//! lands on the next one (the step is cut); checkpoints are written at the end of the first
//! step past each multiple of theirs (no step is cut).

use crate::{RunError, Simulation};

/// Relative tolerance on output times: an output is due when t ≥ t_k − 1e-9 interval.
pub(crate) const OUTPUT_EPS: f64 = 1e-9;

/// Whether output `next` of interval `dt` (s) is due at time `t` (s).
pub(crate) fn is_due(next: u64, dt: Option<f64>, t: f64) -> bool {
    dt.is_some_and(|dt| t >= (next as f64 - OUTPUT_EPS) * dt)
}

/// Moves `next` to the index of the first output of interval `dt` (s) after time `t` (s).
pub(crate) fn advance_past(next: &mut u64, dt: f64, t: f64) {
    while *next as f64 * dt <= t * (1.0 + OUTPUT_EPS) + OUTPUT_EPS * dt {
        *next += 1;
    }
}

impl Simulation {
    pub(crate) fn next_output_time(&self) -> f64 {
        let mut t = f64::INFINITY;
        if let Some(w) = &self.writers {
            if w.series.is_some()
                && let Some(dt) = self.output.series
            {
                t = t.min(self.st.next_series as f64 * dt);
            }
            if w.frames.is_some()
                && let Some(dt) = self.output.frames
            {
                t = t.min(self.st.next_frame as f64 * dt);
            }
            if !w.tables.is_empty()
                && let Some(dt) = self.output.probes
            {
                t = t.min(self.st.next_probe as f64 * dt);
            }
            if w.energy.is_some()
                && let Some(e) = &self.output.energy
            {
                t = t.min(self.st.next_energy as f64 * e.interval);
            }
        }
        t
    }

    /// Writes a checkpoint when the step just taken reached the next multiple of
    /// `output.checkpoint` (checkpoints do not cut steps).
    pub(crate) fn checkpoint_if_due(&mut self) -> Result<(), RunError> {
        let Some(dt) = self.output.checkpoint else {
            return Ok(());
        };
        if self.writers.is_none() {
            return Ok(());
        }
        let t = self.fluid.time();
        if is_due(self.st.next_checkpoint, Some(dt), t) {
            advance_past(&mut self.st.next_checkpoint, dt, t);
            self.checkpoint()?;
        }
        Ok(())
    }
}
