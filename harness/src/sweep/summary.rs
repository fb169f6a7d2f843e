//! Per-cell statistics of a sweep's cost, its table and its plot.
//!
//! Quantiles interpolate linearly between order statistics: the p-quantile
//! of n sorted values x₀..x_{n-1} is x_⌊h⌋ + (h - ⌊h⌋)(x_⌊h⌋+1 - x_⌊h⌋) with
//! h = p (n - 1) (numpy's default); the standard deviation is the
//! population's (divided by n).

use super::{Sweep, TrialResult};
use crate::output::OutputFile;
use crate::plot::{Band, BandPanel, PlotError, plot_bands};

/// The statistics of `sse` over the trials of one cell that ran to the end.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStatistics {
    pub trials: u64,
    pub failed: u64,
    pub mean: f64,
    pub std: f64,
    pub q05: f64,
    pub q50: f64,
    pub q95: f64,
}

/// The p-quantile of `sorted` (ascending), NaN when empty.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n => {
            let h = p * (n - 1) as f64;
            let low = h.floor() as usize;
            let high = (low + 1).min(n - 1);
            sorted[low] + (h - low as f64) * (sorted[high] - sorted[low])
        }
    }
}

impl CellStatistics {
    /// Of the costs of one cell's successful trials, and how many failed.
    pub fn of(mut costs: Vec<f64>, failed: u64) -> Self {
        costs.sort_by(f64::total_cmp);
        let n = costs.len() as f64;
        let mean = costs.iter().sum::<f64>() / n;
        let variance = costs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / n;
        CellStatistics {
            trials: costs.len() as u64 + failed,
            failed,
            mean,
            std: variance.sqrt(),
            q05: quantile(&costs, 0.05),
            q50: quantile(&costs, 0.5),
            q95: quantile(&costs, 0.95),
        }
    }
}

/// The costs of each cell, gathered as the results come: one number per
/// successful trial.
pub struct Gathered {
    costs: Vec<Vec<f64>>,
    failed: Vec<u64>,
    seeds: u64,
}

impl Gathered {
    pub fn new(sweep: &Sweep) -> Self {
        let cells = sweep.cells() as usize;
        Gathered {
            costs: vec![Vec::new(); cells],
            failed: vec![0; cells],
            seeds: sweep.seeds_per_cell(),
        }
    }

    pub fn add(&mut self, r: &TrialResult) {
        let cell = (r.trial / self.seeds) as usize;
        match r.status {
            Ok(()) => self.costs[cell].push(r.sse),
            Err(_) => self.failed[cell] += 1,
        }
    }

    /// The statistics of every cell, in cell order.
    pub fn statistics(self) -> Vec<CellStatistics> {
        self.costs
            .into_iter()
            .zip(self.failed)
            .map(|(c, f)| CellStatistics::of(c, f))
            .collect()
    }
}

/// The table of every cell: its values of each axis, then the statistics.
pub fn table(sweep: &Sweep, statistics: &[CellStatistics]) -> String {
    let mut header: Vec<String> = sweep
        .axes()
        .iter()
        .map(|a| a.parameters.join(","))
        .collect();
    header.extend(
        [
            "trials", "failed", "mean sse", "std sse", "q05 sse", "q50 sse", "q95 sse",
        ]
        .map(String::from),
    );
    let mut rows = vec![header];
    for (cell, s) in statistics.iter().enumerate() {
        let (_, indices) = sweep.cell_of(cell as u64 * sweep.seeds_per_cell());
        let mut row: Vec<String> = sweep
            .axes()
            .iter()
            .zip(&indices)
            .map(|(a, &k)| {
                a.value(k)
                    .map(super::value_text)
                    .collect::<Vec<_>>()
                    .join(":")
            })
            .collect();
        row.push(s.trials.to_string());
        row.push(s.failed.to_string());
        row.extend([s.mean, s.std, s.q05, s.q50, s.q95].map(|x| format!("{x:.6}")));
        rows.push(row);
    }
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|j| rows.iter().map(|r| r[j].len()).max().unwrap_or(0))
        .collect();
    let mut text = String::new();
    for row in &rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        text.push_str(cells.join("  ").trim_end());
        text.push('\n');
    }
    text
}

/// The cost against each axis: one panel per axis, one band per
/// combination of the other axes' values (the 5-95 % quantiles around the
/// median); without axes, one panel of the seeds' quantiles.
pub fn plot(
    out: &mut OutputFile,
    title: &str,
    sweep: &Sweep,
    statistics: &[CellStatistics],
) -> Result<(), PlotError> {
    let axes = sweep.axes();
    let cell_indices: Vec<Vec<usize>> = (0..statistics.len() as u64)
        .map(|c| sweep.cell_of(c * sweep.seeds_per_cell()).1)
        .collect();
    let mut panels = Vec::new();
    // A parameter with one value has no curve to draw against it.
    for (a, axis) in axes.iter().enumerate().filter(|(_, axis)| axis.len() > 1) {
        // The other axes' values of each cell name its band.
        let mut bands: Vec<(Vec<usize>, Band)> = Vec::new();
        for (cell, indices) in cell_indices.iter().enumerate() {
            let others: Vec<usize> = indices
                .iter()
                .enumerate()
                .filter(|(b, _)| *b != a)
                .map(|(_, &k)| k)
                .collect();
            let band = match bands.iter_mut().find(|(o, _)| *o == others) {
                Some((_, band)) => band,
                None => {
                    let name = axes
                        .iter()
                        .zip(indices)
                        .enumerate()
                        .filter(|(b, _)| *b != a)
                        .map(|(_, (axis, &k))| axis.label(k))
                        .collect::<Vec<_>>()
                        .join(", ");
                    bands.push((others, Band::new(name)));
                    &mut bands.last_mut().expect("just pushed").1
                }
            };
            let s = &statistics[cell];
            band.push(axis.coordinate(indices[a]), s.q05, s.q50, s.q95);
        }
        panels.push(BandPanel {
            x_label: axis.parameters.join(", "),
            bands: bands.into_iter().map(|(_, b)| b).collect(),
        });
    }
    if panels.is_empty() {
        let s = &statistics[0];
        let mut band = Band::new("all trials".into());
        band.push(0.0, s.q05, s.q50, s.q95);
        panels.push(BandPanel {
            x_label: "one cell".into(),
            bands: vec![band],
        });
    }
    plot_bands(out, title, "sse (median, 5-95 %)", &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert!((quantile(&x, 0.05) - 1.2).abs() < 1e-15);
        assert!((quantile(&x, 0.95) - 4.8).abs() < 1e-15);
        assert_eq!(quantile(&[7.0], 0.3), 7.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn statistics_of_a_cell() {
        let s = CellStatistics::of(vec![3.0, 1.0, 2.0, 4.0], 2);
        assert_eq!((s.trials, s.failed, s.mean, s.q50), (6, 2, 2.5, 2.5));
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-15);
    }
}
