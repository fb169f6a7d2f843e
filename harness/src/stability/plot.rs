//! Heat maps of a rate over a grid (the paper's Fig. 5: the largest
//! closed-loop pole modulus over forward and backward delays), with the unit
//! contour drawn where the grid crosses 1.

use crate::output::OutputFile;
use crate::plot::{PlotError, write_png};
use plotters::prelude::*;

/// One axis of a heat map: its grid values, increasing, its label, and the
/// decimals of its tick labels.
pub struct Axis<'a> {
    pub values: Vec<f64>,
    pub label: &'a str,
    pub decimals: usize,
}

/// A rate over the grid `x` × `y`, `values[i * y.len() + j]` at
/// `(x[i], y[j])`, and optionally a second rate on the same grid whose unit
/// contour is drawn too (in white).
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub x: Axis<'a>,
    pub y: Axis<'a>,
    pub values: Vec<f64>,
    pub bar_label: &'a str,
    pub second: Option<Vec<f64>>,
}

/// A perceptually ordered colour ramp (dark blue, teal, yellow) at t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    let stops = [
        (0.0, (33.0, 25.0, 90.0)),
        (0.35, (31.0, 120.0, 140.0)),
        (0.7, (90.0, 190.0, 100.0)),
        (1.0, (250.0, 230.0, 40.0)),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = stops.windows(2).position(|w| t <= w[1].0).unwrap_or(2);
    let ((t0, c0), (t1, c1)) = (stops[k], stops[k + 1]);
    let s = (t - t0) / (t1 - t0);
    let mix = |a: f64, b: f64| (a + s * (b - a)).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// Segments of the level-1 contour by marching squares over the grid
/// (cell corners at the grid points, linear interpolation along edges).
fn unit_contour(
    forward: &[f64],
    backward: &[f64],
    value: &dyn Fn(usize, usize) -> f64,
) -> Vec<[(f64, f64); 2]> {
    let mut segments = Vec::new();
    for i in 0..forward.len().saturating_sub(1) {
        for j in 0..backward.len().saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let at = |c: (usize, usize)| (forward[c.0], backward[c.1], value(c.0, c.1) - 1.0);
            let mut crossings = Vec::new();
            for e in 0..4 {
                let (x0, y0, v0) = at(corners[e]);
                let (x1, y1, v1) = at(corners[(e + 1) % 4]);
                if (v0 < 0.0) != (v1 < 0.0) {
                    let s = v0 / (v0 - v1);
                    crossings.push((x0 + s * (x1 - x0), y0 + s * (y1 - y0)));
                }
            }
            // Two crossings: one segment; four (a saddle): two.
            for pair in crossings.chunks_exact(2) {
                segments.push([pair[0], pair[1]]);
            }
        }
    }
    segments
}

/// A tick label to `decimals` places; none between the integers of an
/// integer axis (delays), where a few cells would give ticks at halves.
fn tick(v: f64, decimals: usize) -> String {
    if decimals == 0 && (v - v.round()).abs() > 1e-9 {
        return String::new();
    }
    // -0.0 prints as "-0".
    format!("{:.*}", decimals, if v == 0.0 { 0.0 } else { v })
}

/// Writes `map` to a PNG file.
pub fn heat_map(out: &mut OutputFile, map: &HeatMap) -> Result<(), PlotError> {
    let path = out.path().to_path_buf();
    let path = path.as_path();
    let fail = |e: &dyn std::fmt::Display| PlotError::at(path, e);
    let (forward, backward) = (&map.x.values[..], &map.y.values[..]);
    let value = |i: usize, j: usize| map.values[i * backward.len() + j];
    let lo = map.values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = map.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = (hi - lo).max(1e-12);
    write_png(out, (1000, 760), |root| {
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let (plot_area, bar_area) = root.split_horizontally(860);
        let half = |v: &[f64], k: usize| -> (f64, f64) {
            // Cell k reaches halfway to its neighbours; the end cells as far out.
            let x = v[k];
            let gap = |a: usize, b: usize| (v[b] - v[a]) * 0.5;
            let (below, above) = match v.len() {
                1 => (0.5, 0.5),
                len => (
                    gap(
                        k.saturating_sub(1).min(len - 2),
                        k.saturating_sub(1).min(len - 2) + 1,
                    ),
                    gap(k.min(len - 2), k.min(len - 2) + 1),
                ),
            };
            (x - below, x + above)
        };
        let x_range = half(forward, 0).0..half(forward, forward.len() - 1).1;
        let y_range = half(backward, 0).0..half(backward, backward.len() - 1).1;
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(map.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range, y_range)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&|v| tick(*v, map.x.decimals))
            .y_label_formatter(&|v| tick(*v, map.y.decimals))
            .x_desc(map.x.label)
            .y_desc(map.y.label)
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| fail(&e))?;
        let cells = (0..forward.len()).flat_map(|i| (0..backward.len()).map(move |j| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let (x0, x1) = half(forward, i);
                let (y0, y1) = half(backward, j);
                let colour = ramp((value(i, j) - lo) / span);
                Rectangle::new([(x0, y0), (x1, y1)], colour.filled())
            }))
            .map_err(|e| fail(&e))?;
        let contour = unit_contour(forward, backward, &value);
        chart
            .draw_series(
                contour
                    .iter()
                    .map(|s| PathElement::new(s.to_vec(), ShapeStyle::from(&RED).stroke_width(3))),
            )
            .map_err(|e| fail(&e))?;
        if let Some(second) = &map.second {
            let second = |i: usize, j: usize| second[i * backward.len() + j];
            chart
                .draw_series(unit_contour(forward, backward, &second).iter().map(|s| {
                    PathElement::new(s.to_vec(), ShapeStyle::from(&WHITE).stroke_width(3))
                }))
                .map_err(|e| fail(&e))?;
        }
        // Cells at or above modulus 1 are outlined, so that the unstable region
        // shows even where the contour has no interior crossing.
        chart
            .draw_series(
                (0..forward.len())
                    .flat_map(|i| (0..backward.len()).map(move |j| (i, j)))
                    .filter(|&(i, j)| value(i, j) >= 1.0)
                    .map(|(i, j)| {
                        let (x0, x1) = half(forward, i);
                        let (y0, y1) = half(backward, j);
                        Rectangle::new([(x0, y0), (x1, y1)], ShapeStyle::from(&RED).stroke_width(1))
                    }),
            )
            .map_err(|e| fail(&e))?;
        // Colour bar with the unit level marked.
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(50)
            .margin_bottom(60)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo..lo + span)
            .map_err(|e| fail(&e))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(map.bar_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| fail(&e))?;
        let steps = 200;
        bar.draw_series((0..steps).map(|s| {
            let v0 = lo + span * s as f64 / steps as f64;
            let v1 = lo + span * (s + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, v0), (1.0, v1)],
                ramp(s as f64 / steps as f64).filled(),
            )
        }))
        .map_err(|e| fail(&e))?;
        if (lo..=lo + span).contains(&1.0) {
            bar.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 1.0), (1.0, 1.0)],
                ShapeStyle::from(&RED).stroke_width(3),
            )))
            .map_err(|e| fail(&e))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contour_crosses_where_the_values_do() {
        // Values k / 2 on a 4 x 2 grid: the unit level is the line k = 2.
        let forward = [0.0, 1.0, 2.0, 3.0];
        let backward = [0.0, 10.0];
        let segments = unit_contour(&forward, &backward, &|i, _| forward[i] / 2.0 + 1e-9);
        assert!(!segments.is_empty());
        for s in &segments {
            for &(x, _) in s {
                assert!((x - 2.0).abs() < 1e-6, "{segments:?}");
            }
        }
        assert!(unit_contour(&forward, &backward, &|_, _| 0.5).is_empty());
    }
}
