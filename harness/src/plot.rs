//! PNG plots of recorded signals.

use crate::output::OutputFile;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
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

/// Draws a picture of `size` pixels with `draw` and writes it to `out` as
/// a PNG (whatever the destination's name: a device too).
pub fn write_png(
    out: &mut OutputFile,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let path = out.path().to_path_buf();
    let fail = |e: &dyn std::fmt::Display| PlotError::at(&path, e);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| fail(&e))?;
    }
    let mut buffered = std::io::BufWriter::new(out);
    let mut encoder = png::Encoder::new(&mut buffered, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| fail(&e))?;
    writer.write_image_data(&pixels).map_err(|e| fail(&e))?;
    writer.finish().map_err(|e| fail(&e))?;
    // Dropping a BufWriter would swallow the error of its last write.
    std::io::Write::flush(&mut buffered).map_err(|e| fail(&e))
}

/// One curve: a name and its values at the common times.
pub struct Curve<'a> {
    pub name: &'a str,
    pub values: &'a [f64],
}

/// The legend of a chart's labelled series, on a translucent white box.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// The y axis of a plot of `values`: their finite range and 5 % beyond
/// (-1..1 when none is finite).
fn value_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    let margin = ((hi - lo) * 0.05).max(1e-9);
    (lo - margin)..(hi + margin)
}

/// The x axis of a plot over `times`: for a fixed-step run (`step` h) the
/// sample numbers t / h, labelled with the step, else the times in seconds.
fn x_axis(times: &[f64], step: Option<f64>) -> (Vec<f64>, String) {
    match step {
        Some(h) if h > 0.0 => {
            let samples = times.iter().map(|t| t / h).collect();
            (samples, format!("sample (Ts = {h} s)"))
        }
        _ => (times.to_vec(), "time [s]".to_string()),
    }
}

/// Plots `curves` over `times` (of a run with this fixed `step`, if any)
/// as a PNG into `out`.
pub fn plot_curves(
    out: &mut OutputFile,
    title: &str,
    times: &[f64],
    step: Option<f64>,
    curves: &[Curve],
) -> Result<(), PlotError> {
    let path = out.path().to_path_buf();
    let path = path.as_path();
    let fail = |e: &dyn std::fmt::Display| PlotError::at(path, e);
    if times.is_empty() || curves.is_empty() {
        return Err(PlotError::at(path, "nothing to plot"));
    }
    let y_range = value_range(curves.iter().flat_map(|c| c.values.iter().copied()));
    let (xs, x_label) = x_axis(times, step);
    let (t0, t1) = (xs[0], *xs.last().expect("not empty"));
    write_png(out, (1000, 600), |root| {
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), y_range)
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
        draw_legend(&mut chart).map_err(|e| fail(&e))
    })
}

/// A fan chart over the samples `0..mean.len()` (of period `step`): the
/// band `mean ± 2 std`, the mean, and the `trajectories` thin and grey
/// beneath, as a PNG into `out`.
pub fn plot_fan(
    out: &mut OutputFile,
    title: &str,
    step: f64,
    mean: &[f64],
    std: &[f64],
    trajectories: &[Vec<f64>],
) -> Result<(), PlotError> {
    let path = out.path().to_path_buf();
    let fail = |e: &dyn std::fmt::Display| PlotError::at(&path, e);
    if mean.is_empty() {
        return Err(PlotError::at(&path, "nothing to plot"));
    }
    let low: Vec<f64> = mean.iter().zip(std).map(|(m, s)| m - 2.0 * s).collect();
    let high: Vec<f64> = mean.iter().zip(std).map(|(m, s)| m + 2.0 * s).collect();
    let y_range = value_range(
        trajectories
            .iter()
            .flatten()
            .chain(&low)
            .chain(&high)
            .copied(),
    );
    let last = (mean.len() - 1) as f64;
    write_png(out, (1000, 600), |root| {
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..last.max(1.0), y_range)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc(format!("sample (Ts = {step} s)"))
            .draw()
            .map_err(|e| fail(&e))?;
        let grey = RGBColor(150, 150, 150).mix(0.5);
        for (i, y) in trajectories.iter().enumerate() {
            let series = chart
                .draw_series(LineSeries::new(
                    y.iter().enumerate().map(|(t, v)| (t as f64, *v)),
                    grey.stroke_width(1),
                ))
                .map_err(|e| fail(&e))?;
            if i == 0 {
                series
                    .label(format!("{} Monte Carlo runs", trajectories.len()))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
            }
        }
        let band = RGBColor(30, 90, 200);
        let outline: Vec<(f64, f64)> = high
            .iter()
            .enumerate()
            .map(|(t, v)| (t as f64, *v))
            .chain(low.iter().enumerate().rev().map(|(t, v)| (t as f64, *v)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                band.mix(0.25).filled(),
            )))
            .map_err(|e| fail(&e))?
            .label("exact mean ± 2σ")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], band.mix(0.25).filled())
            });
        chart
            .draw_series(LineSeries::new(
                mean.iter().enumerate().map(|(t, v)| (t as f64, *v)),
                band.stroke_width(2),
            ))
            .map_err(|e| fail(&e))?
            .label("exact mean")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], band.stroke_width(2))
            });
        draw_legend(&mut chart).map_err(|e| fail(&e))
    })
}

/// A median curve with a band from a low to a high quantile, over x.
pub struct Band {
    pub name: String,
    /// (x, low, median, high), in the order pushed.
    points: Vec<(f64, f64, f64, f64)>,
}

impl Band {
    pub fn new(name: String) -> Self {
        Band {
            name,
            points: Vec::new(),
        }
    }

    pub fn push(&mut self, x: f64, low: f64, median: f64, high: f64) {
        self.points.push((x, low, median, high));
    }
}

/// One panel of [`plot_bands`]: its x axis and its bands.
pub struct BandPanel {
    pub x_label: String,
    pub bands: Vec<Band>,
}

/// Bands at most a plot's legend lists.
const LEGEND: usize = 12;

/// The width in pixels of one panel of a band plot.
const PANEL_WIDTH: u32 = 560;

/// Plots `panels` side by side as a PNG into `out`, each band's median as
/// a line with its quantile band shaded; the y axis (`y_label`) is
/// logarithmic when the values are positive and span more than two decades.
pub fn plot_bands(
    out: &mut OutputFile,
    title: &str,
    y_label: &str,
    panels: &[BandPanel],
) -> Result<(), PlotError> {
    let path = out.path().to_path_buf();
    let path = path.as_path();
    let fail = |e: &dyn std::fmt::Display| PlotError::at(path, e);
    let values = || {
        panels
            .iter()
            .flat_map(|p| &p.bands)
            .flat_map(|b| &b.points)
            .flat_map(|&(_, l, m, h)| [l, m, h])
            .filter(|v| v.is_finite())
    };
    let (lo, hi) = values().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return Err(PlotError::at(
            path,
            "nothing to plot: no trial ran to its end",
        ));
    }
    let logarithmic = lo > 0.0 && hi / lo > 100.0;
    let width = PANEL_WIDTH * panels.len().max(1) as u32;
    write_png(out, (width, 520), |root| {
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| fail(&e))?;
        for (panel, area) in panels.iter().zip(root.split_evenly((1, panels.len()))) {
            let xs = || panel.bands.iter().flat_map(|b| &b.points).map(|p| p.0);
            let x0 = xs().fold(f64::INFINITY, f64::min);
            let x1 = xs().fold(f64::NEG_INFINITY, f64::max);
            let pad = ((x1 - x0) * 0.03).max(0.5);
            let mut builder = ChartBuilder::on(&area);
            builder
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70);
            let legend =
                panel.bands.len() <= LEGEND && panel.bands.iter().any(|b| !b.name.is_empty());
            macro_rules! draw {
                ($chart:expr) => {{
                    let mut chart = $chart;
                    chart
                        .configure_mesh()
                        .x_desc(panel.x_label.as_str())
                        .y_desc(y_label)
                        .draw()
                        .map_err(|e| fail(&e))?;
                    for (i, band) in panel.bands.iter().enumerate() {
                        let color = Palette99::pick(i).to_rgba();
                        let mut outline: Vec<(f64, f64)> =
                            band.points.iter().map(|p| (p.0, p.3)).collect();
                        outline.extend(band.points.iter().rev().map(|p| (p.0, p.1)));
                        chart
                            .draw_series(std::iter::once(Polygon::new(outline, color.mix(0.15))))
                            .map_err(|e| fail(&e))?;
                        let series = chart
                            .draw_series(LineSeries::new(
                                band.points.iter().map(|p| (p.0, p.2)),
                                color.stroke_width(2),
                            ))
                            .map_err(|e| fail(&e))?;
                        if legend {
                            series.label(band.name.as_str()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                            });
                        }
                    }
                    if legend {
                        chart
                            .configure_series_labels()
                            .background_style(WHITE.mix(0.8))
                            .border_style(BLACK)
                            .label_font(("sans-serif", 11))
                            .draw()
                            .map_err(|e| fail(&e))?;
                    }
                }};
            }
            let x_range = (x0 - pad)..(x1 + pad);
            if logarithmic {
                draw!(
                    builder
                        .build_cartesian_2d(x_range, (lo * 0.8..hi * 1.25).log_scale())
                        .map_err(|e| fail(&e))?
                );
            } else {
                let margin = ((hi - lo) * 0.05).max(1e-9);
                draw!(
                    builder
                        .build_cartesian_2d(x_range, (lo - margin)..(hi + margin))
                        .map_err(|e| fail(&e))?
                );
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_steps_are_plotted_over_the_sample_number() {
        let (xs, label) = x_axis(&[0.0, 0.5, 1.5], Some(0.5));
        assert_eq!(
            (xs, label.as_str()),
            (vec![0.0, 1.0, 3.0], "sample (Ts = 0.5 s)")
        );
        let (xs, label) = x_axis(&[0.0, 1.0, 3.0], None);
        assert_eq!((xs, label.as_str()), (vec![0.0, 1.0, 3.0], "time [s]"));
    }

    /// Decodes the PNG at `path` to its size, whatever the name ends with.
    fn png_size(path: &Path) -> (u32, u32) {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let reader = decoder.read_info().unwrap();
        let info = reader.info();
        (info.width, info.height)
    }

    #[test]
    fn writes_a_png_of_bands() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("bands.out");
        let mut band = Band::new("b".into());
        for x in 0..5 {
            let m = f64::from(x + 1);
            band.push(f64::from(x), m / 2.0, m, 2.0 * m);
        }
        let panel = BandPanel {
            x_label: "x".into(),
            bands: vec![band],
        };
        let mut out = OutputFile::create(&path).unwrap();
        plot_bands(&mut out, "test", "cost", &[panel]).unwrap();
        out.commit().unwrap();
        assert_eq!(png_size(&path), (PANEL_WIDTH, 520));
    }

    #[test]
    fn writes_a_png_whatever_its_name() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("curves.data");
        let times: Vec<f64> = (0..50).map(f64::from).collect();
        let y: Vec<f64> = times.iter().map(|t| (t / 5.0).sin()).collect();
        let mut out = OutputFile::create(&path).unwrap();
        plot_curves(
            &mut out,
            "test",
            &times,
            Some(1.0),
            &[Curve {
                name: "y",
                values: &y,
            }],
        )
        .unwrap();
        out.commit().unwrap();
        assert_eq!(png_size(&path), (1000, 600));
    }
}
