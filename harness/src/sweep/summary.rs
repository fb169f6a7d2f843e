//! Per-cell statistics of a sweep's cost, its table and its plot.
//!
//! Quantiles interpolate linearly between order statistics: the p-quantile
//! of n sorted values x₀..x_{n-1} is x_⌊h⌋ + (h - ⌊h⌋)(x_⌊h⌋+1 - x_⌊h⌋) with
//! h = p (n - 1) (numpy's default); the standard deviation is the
//! population's (divided by n).

use super::{Sweep, TrialResult};
use crate::output::OutputFile;
use crate::plot::{Band, BandPanel, PlotError, plot_bands};
use std::collections::HashMap;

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

/// The statistics of each cell, gathered as the results come in trial
/// order: the costs of the cell being gathered, one number per successful
/// trial, and the statistics of the cells before it.
pub struct Gathered {
    done: Vec<CellStatistics>,
    costs: Vec<f64>,
    failed: u64,
    cells: u64,
    seeds: u64,
}

impl Gathered {
    pub fn new(sweep: &Sweep) -> Self {
        Self::of_shape(sweep.cells(), sweep.seeds_per_cell())
    }

    fn of_shape(cells: u64, seeds: u64) -> Self {
        Gathered {
            done: Vec::new(),
            costs: Vec::new(),
            failed: 0,
            cells,
            seeds,
        }
    }

    /// Closes the cell being gathered.
    fn close(&mut self) {
        let costs = std::mem::take(&mut self.costs);
        self.done.push(CellStatistics::of(costs, self.failed));
        self.failed = 0;
    }

    /// Adds the next result (in trial order).
    pub fn add(&mut self, r: &TrialResult) {
        let cell = r.trial / self.seeds;
        while (self.done.len() as u64) < cell {
            self.close();
        }
        match r.status {
            Ok(()) => self.costs.push(r.sse),
            Err(_) => self.failed += 1,
        }
    }

    /// The statistics of every cell, in cell order (a cell without results
    /// has NaN statistics).
    pub fn statistics(mut self) -> Vec<CellStatistics> {
        while (self.done.len() as u64) < self.cells {
            self.close();
        }
        self.done
    }
}

/// Writes the table of every cell to `out`: its values of each axis, then
/// the statistics, in columns aligned right. Rows are formatted once to
/// measure the columns and again to write them, so the table takes no
/// memory per cell.
pub fn table(
    out: &mut impl std::io::Write,
    sweep: &Sweep,
    statistics: &[CellStatistics],
) -> std::io::Result<()> {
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
    let row = |cell: usize| -> Vec<String> {
        let s = &statistics[cell];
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
        row
    };
    let mut widths: Vec<usize> = header.iter().map(String::len).collect();
    for cell in 0..statistics.len() {
        for (w, c) in widths.iter_mut().zip(row(cell)) {
            *w = (*w).max(c.len());
        }
    }
    let mut write_row = |row: &[String]| -> std::io::Result<()> {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        writeln!(out, "{}", cells.join("  ").trim_end())
    };
    write_row(&header)?;
    for cell in 0..statistics.len() {
        write_row(&row(cell))?;
    }
    Ok(())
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
    let mut panels = Vec::new();
    // A parameter with one value has no curve to draw against it.
    for (a, axis) in axes.iter().enumerate().filter(|(_, axis)| axis.len() > 1) {
        // The other axes' values of each cell name its band.
        let mut bands: Vec<Band> = Vec::new();
        let mut band_of: HashMap<Vec<usize>, usize> = HashMap::new();
        for (cell, s) in statistics.iter().enumerate() {
            let (_, indices) = sweep.cell_of(cell as u64 * sweep.seeds_per_cell());
            let others: Vec<usize> = indices
                .iter()
                .enumerate()
                .filter(|(b, _)| *b != a)
                .map(|(_, &k)| k)
                .collect();
            let band = *band_of.entry(others).or_insert_with(|| {
                let name = axes
                    .iter()
                    .zip(&indices)
                    .enumerate()
                    .filter(|(b, _)| *b != a)
                    .map(|(_, (axis, &k))| axis.label(k))
                    .collect::<Vec<_>>()
                    .join(", ");
                bands.push(Band::new(name));
                bands.len() - 1
            });
            bands[band].push(axis.coordinate(indices[a]), s.q05, s.q50, s.q95);
        }
        panels.push(BandPanel {
            x_label: axis.parameters.join(", "),
            bands,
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
    fn cells_are_summarized_as_their_results_pass() {
        // 3 cells of 4 seeds; trial i costs i, every third trial fails.
        let result = |trial: u64| TrialResult {
            trial,
            seed: 0,
            parameters: Vec::new(),
            sse: trial as f64,
            iae: 0.0,
            max_abs: 0.0,
            counts: Vec::new(),
            samples: Vec::new(),
            status: if trial.is_multiple_of(3) {
                Err("x".into())
            } else {
                Ok(())
            },
        };
        let mut gathered = Gathered::of_shape(3, 4);
        for trial in 0..12 {
            gathered.add(&result(trial));
        }
        let statistics = gathered.statistics();
        // Cell 1 holds trials 4..8, of which 6 failed: costs 4, 5, 7.
        assert_eq!(statistics.len(), 3);
        let cell = &statistics[1];
        assert_eq!((cell.trials, cell.failed, cell.q50), (4, 1, 5.0));
        assert!((cell.mean - 16.0 / 3.0).abs() < 1e-15);
        assert_eq!((statistics[0].failed, statistics[2].failed), (2, 1));
        // A cell no result reached has NaN statistics.
        let mut partial = Gathered::of_shape(2, 4);
        partial.add(&result(1));
        let statistics = partial.statistics();
        assert_eq!(statistics[0].trials, 1);
        assert!(statistics[1].mean.is_nan() && statistics[1].trials == 0);
    }

    #[test]
    fn statistics_of_a_cell() {
        let s = CellStatistics::of(vec![3.0, 1.0, 2.0, 4.0], 2);
        assert_eq!((s.trials, s.failed, s.mean, s.q50), (6, 2, 2.5, 2.5));
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-15);
    }
}
