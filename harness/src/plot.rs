//! PNG plots of recorded signals.

use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A plot that could not be drawn or written.
#[derive(Debug)]
pub struct PlotError {
    pub path: PathBuf,
    pub problem: String,
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plotting {}: {}", self.path.display(), self.problem)
    }
}

impl std::error::Error for PlotError {}

impl PlotError {
    /// The error for `path` whose cause is `problem`.
    pub fn at(path: &Path, problem: impl std::fmt::Display) -> Self {
        PlotError {
            path: path.to_path_buf(),
            problem: problem.to_string(),
        }
    }
}

/// One curve: a name and its values at the common times.
pub struct Curve<'a> {
    pub name: &'a str,
    pub values: &'a [f64],
}

/// The x axis of a plot over `times`: for a fixed-step run (times evenly
/// spaced by h > 0) the sample numbers t / h, labelled with the step, else the
/// times in seconds.
fn x_axis(times: &[f64]) -> (Vec<f64>, String) {
    if let [t0, t1, ..] = times {
        let h = t1 - t0;
        let even = times
            .iter()
            .enumerate()
            .all(|(k, &t)| (t - (t0 + k as f64 * h)).abs() <= 1e-9 * t.abs().max(1.0));
        if h > 0.0 && even {
            let samples = times.iter().map(|t| t / h).collect();
            return (samples, format!("sample (Ts = {h} s)"));
        }
    }
    (times.to_vec(), "time [s]".to_string())
}

/// Plots `curves` over `times` into a PNG at `path`.
pub fn plot_curves(
    path: &Path,
    title: &str,
    times: &[f64],
    curves: &[Curve],
) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError::at(path, e);
    if times.is_empty() || curves.is_empty() {
        return Err(PlotError::at(path, "nothing to plot"));
    }
    let finite = || {
        curves
            .iter()
            .flat_map(|c| c.values.iter().copied())
            .filter(|v| v.is_finite())
    };
    let (mut lo, mut hi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    let margin = ((hi - lo) * 0.05).max(1e-9);
    let (xs, x_label) = x_axis(times);
    let (t0, t1) = (xs[0], *xs.last().expect("not empty"));
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (lo - margin)..(hi + margin))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .x_label_formatter(&|x| format!("{}", (x * 1e6).round() / 1e6))
        .draw()
        .map_err(|e| fail(&e))?;
    for (i, curve) in curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points = xs.iter().copied().zip(curve.values.iter().copied());
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(curve.name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_steps_are_plotted_over_the_sample_number() {
        let (xs, label) = x_axis(&[0.0, 0.5, 1.0, 1.5]);
        assert_eq!(
            (xs, label.as_str()),
            (vec![0.0, 1.0, 2.0, 3.0], "sample (Ts = 0.5 s)")
        );
        let (xs, label) = x_axis(&[0.0, 1.0, 3.0]);
        assert_eq!((xs, label.as_str()), (vec![0.0, 1.0, 3.0], "time [s]"));
        assert_eq!(x_axis(&[2.0]).1, "time [s]");
    }

    #[test]
    fn writes_a_png() {
        let path = std::env::temp_dir().join(format!("harness-plot-{}.png", std::process::id()));
        let times: Vec<f64> = (0..50).map(f64::from).collect();
        let y: Vec<f64> = times.iter().map(|t| (t / 5.0).sin()).collect();
        plot_curves(
            &path,
            "test",
            &times,
            &[Curve {
                name: "y",
                values: &y,
            }],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::remove_file(&path).unwrap();
    }
}
