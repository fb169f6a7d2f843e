//! The error's mean and spread at each sample over a cell's trials
//! (`harness sweep --moments`), for checking an exact analysis sample by
//! sample.
//!
//! Rows are per cell and sample: each varied parameter's value (as the
//! summary table writes it), `time`, `trials` (those that ran to the end),
//! `mean` and `std` of `e = A - B` at that sample, `std` the sample
//! standard deviation (divided by n - 1; 0 for one trial). The moments are
//! Welford's running ones, so a million trials keep their digits; a cell is
//! written when its last trial has passed, so memory holds one cell's
//! samples.

use super::{Sweep, TrialResult, value_text};
use crate::table::{push_field, push_number};
use std::io::Write;

/// Welford's running mean and sum of squared deviations, per sample.
#[derive(Debug, Default)]
struct Running {
    trials: u64,
    times: Vec<f64>,
    mean: Vec<f64>,
    /// Σ (e - mean)² per sample.
    squares: Vec<f64>,
}

impl Running {
    /// Adds one trial's `(time, e)`; `Err` holds the samples expected when
    /// the trial has another count.
    fn add(&mut self, samples: &[(f64, f64)]) -> Result<(), usize> {
        if self.trials == 0 {
            self.times = samples.iter().map(|&(t, _)| t).collect();
            self.mean = vec![0.0; samples.len()];
            self.squares = vec![0.0; samples.len()];
        } else if samples.len() != self.times.len() {
            return Err(self.times.len());
        }
        self.trials += 1;
        let n = self.trials as f64;
        for ((&(_, e), mean), squares) in samples.iter().zip(&mut self.mean).zip(&mut self.squares)
        {
            let before = *mean;
            *mean += (e - before) / n;
            *squares += (e - before) * (e - *mean);
        }
        Ok(())
    }

    /// The sample standard deviation at sample k (n - 1; 0 for one trial).
    fn std(&self, k: usize) -> f64 {
        (self.squares[k] / (self.trials.max(2) - 1) as f64).sqrt()
    }
}

/// The moments of one cell at a time, written to `out` cell by cell.
pub struct PerSample<'a, W: Write> {
    sweep: &'a Sweep,
    out: W,
    cell: u64,
    running: Running,
}

impl<'a, W: Write> PerSample<'a, W> {
    /// Writes the header; the sweep must keep its samples.
    pub fn new(sweep: &'a Sweep, mut out: W) -> std::io::Result<Self> {
        let mut line = Vec::new();
        for axis in sweep.axes() {
            push_field(&mut line, &axis.parameters.join(","));
            line.push(b',');
        }
        line.extend_from_slice(b"time,trials,mean,std\n");
        out.write_all(&line)?;
        Ok(PerSample {
            sweep,
            out,
            cell: 0,
            running: Running::default(),
        })
    }

    /// Adds the next result (in trial order); a failed trial adds nothing.
    pub fn add(&mut self, r: &TrialResult) -> Result<(), String> {
        let (cell, _) = self.sweep.cell_of(r.trial);
        if cell != self.cell {
            self.close().map_err(|e| e.to_string())?;
            self.cell = cell;
        }
        if r.status.is_err() {
            return Ok(());
        }
        self.running.add(&r.samples).map_err(|expected| {
            format!(
                "trial {} recorded {} samples, the first trial of its cell {expected}",
                r.trial,
                r.samples.len()
            )
        })
    }

    /// Writes the cell being gathered, if any of its trials ran to the end.
    fn close(&mut self) -> std::io::Result<()> {
        let running = std::mem::take(&mut self.running);
        if running.trials == 0 {
            return Ok(());
        }
        let (_, indices) = self.sweep.cell_of(self.cell * self.sweep.seeds_per_cell());
        let mut prefix = Vec::new();
        for (axis, &k) in self.sweep.axes().iter().zip(&indices) {
            let text: Vec<String> = axis.value(k).map(value_text).collect();
            push_field(&mut prefix, &text.join(":"));
            prefix.push(b',');
        }
        let mut line = Vec::new();
        for (k, &t) in running.times.iter().enumerate() {
            line.clear();
            line.extend_from_slice(&prefix);
            push_number(&mut line, t);
            line.push(b',');
            line.extend_from_slice(running.trials.to_string().as_bytes());
            line.push(b',');
            push_number(&mut line, running.mean[k]);
            line.push(b',');
            push_number(&mut line, running.std(k));
            line.push(b'\n');
            self.out.write_all(&line)?;
        }
        Ok(())
    }

    /// Writes the last cell and hands the writer back.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.close()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::Running;

    #[test]
    fn the_running_moments_equal_the_two_pass_ones_far_from_zero() {
        // Values near 1e8 with a spread of 1: a sum of squares loses every
        // digit of the variance there, the two-pass formula none.
        let trials: Vec<Vec<(f64, f64)>> = (0..1000)
            .map(|i| {
                let x = f64::from(i);
                vec![
                    (0.0, 1e8 + (x * 0.37).sin()),
                    (0.5, -3.0 + (x * 1.3).cos() * 1e-3),
                ]
            })
            .collect();
        let mut running = Running::default();
        for t in &trials {
            running.add(t).unwrap();
        }
        for k in 0..2 {
            let values: Vec<f64> = trials.iter().map(|t| t[k].1).collect();
            let mean = values.iter().sum::<f64>() / 1000.0;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 999.0;
            assert!((running.mean[k] - mean).abs() <= 1e-12 * mean.abs().max(1.0));
            assert!(
                (running.std(k) - var.sqrt()).abs() <= 1e-9 * var.sqrt(),
                "{k}"
            );
        }
        assert_eq!(running.times, [0.0, 0.5]);
        assert_eq!(running.add(&[(0.0, 1.0)]), Err(2));
    }
}
