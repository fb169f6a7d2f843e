//! What a run keeps of its samples for a plot: every sample of a short run,
//! a fixed number of points of a long one.

use crate::master::Recorder;

/// Spans a long run is cut into for a plot.
pub const PLOT_SPANS: usize = 1000;

/// The samples of some columns for a plot, in bounded memory: a run of at
/// most 2 · [`PLOT_SPANS`] samples keeps every sample; a longer one is cut
/// into [`PLOT_SPANS`] spans of consecutive samples, each drawn by its
/// smallest and largest value of each column (in the order they occurred,
/// at the span's first and last time), so that no peak is lost.
pub struct Decimated {
    /// The plotted columns' positions among the recorded ones.
    columns: Vec<usize>,
    /// Samples per span (1: every sample is kept).
    span: usize,
    /// Samples seen in the current span.
    filled: usize,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    /// Per column of the current span: (index, value) of its minimum and maximum.
    low: Vec<(usize, f64)>,
    high: Vec<(usize, f64)>,
    span_start: f64,
    span_end: f64,
}

impl Decimated {
    /// Keeps the recorded columns at `columns` of a run of `samples` samples.
    pub fn new(columns: Vec<usize>, samples: usize) -> Self {
        let span = if samples <= 2 * PLOT_SPANS {
            1
        } else {
            samples.div_ceil(PLOT_SPANS)
        };
        let n = columns.len();
        Decimated {
            columns,
            span,
            filled: 0,
            times: Vec::new(),
            values: vec![Vec::new(); n],
            low: vec![(0, f64::NAN); n],
            high: vec![(0, f64::NAN); n],
            span_start: 0.0,
            span_end: 0.0,
        }
    }

    /// The kept times.
    pub fn times(&mut self) -> &[f64] {
        self.close_span();
        &self.times
    }

    /// The kept values of each column, at [`Self::times`].
    pub fn values(&mut self) -> &[Vec<f64>] {
        self.close_span();
        &self.values
    }

    fn close_span(&mut self) {
        if self.filled == 0 || self.span == 1 {
            return;
        }
        self.times.push(self.span_start);
        self.times.push(self.span_end);
        for ((values, low), high) in self.values.iter_mut().zip(&self.low).zip(&self.high) {
            let (first, second) = if low.0 <= high.0 {
                (low.1, high.1)
            } else {
                (high.1, low.1)
            };
            values.push(first);
            values.push(second);
        }
        self.filled = 0;
    }
}

impl Recorder for Decimated {
    fn record(&mut self, time: f64, row: &[f64]) -> Result<(), String> {
        if self.span == 1 {
            self.times.push(time);
            for (values, &j) in self.values.iter_mut().zip(&self.columns) {
                values.push(row[j]);
            }
            return Ok(());
        }
        if self.filled == 0 {
            self.span_start = time;
        }
        let i = self.filled;
        for (k, &j) in self.columns.iter().enumerate() {
            let v = row[j];
            // NaN never wins a comparison: a span of NaN alone draws NaN.
            if i == 0 || v < self.low[k].1 || self.low[k].1.is_nan() {
                self.low[k] = (i, v);
            }
            if i == 0 || v > self.high[k].1 || self.high[k].1.is_nan() {
                self.high[k] = (i, v);
            }
        }
        self.span_end = time;
        self.filled += 1;
        if self.filled == self.span {
            self.close_span();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_run_keeps_every_sample() {
        let mut d = Decimated::new(vec![1], 5);
        for n in 0..5 {
            d.record(n as f64, &[0.0, n as f64 * 2.0]).unwrap();
        }
        assert_eq!(d.times(), [0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(d.values()[0], [0.0, 2.0, 4.0, 6.0, 8.0]);
    }

    #[test]
    fn a_long_run_keeps_each_spans_extremes_in_their_order() {
        let samples = 10 * PLOT_SPANS + 3;
        let mut d = Decimated::new(vec![0], samples);
        // A slow ramp with one spike up at sample 5003 and one down at 7007.
        let value = |n: usize| match n {
            5003 => 100.0,
            7007 => -100.0,
            _ => n as f64 * 1e-3,
        };
        for n in 0..samples {
            d.record(n as f64, &[value(n)]).unwrap();
        }
        let times = d.times().to_vec();
        let values = d.values()[0].clone();
        assert!(times.len() <= 2 * PLOT_SPANS + 2, "{} points", times.len());
        assert_eq!(times.len(), values.len());
        assert!(times.windows(2).all(|w| w[0] <= w[1]));
        let top = values.iter().cloned().fold(f64::MIN, f64::max);
        let bottom = values.iter().cloned().fold(f64::MAX, f64::min);
        assert_eq!((top, bottom), (100.0, -100.0));
        // Every kept value is a sample's value, and the last sample is kept.
        assert!(values.iter().all(|v| (0..samples).any(|n| value(n) == *v)));
        assert_eq!(*times.last().unwrap(), (samples - 1) as f64);
    }
}
