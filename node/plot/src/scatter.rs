//! Point and closed-polygon plots to PNG (root loci, attainable-set polygons), with the font
//! handling of [`crate::line`]; the legend in a column right of the data.

use std::path::Path;

use plotters::prelude::*;

use crate::line::{font_available, Series, FAMILY};
use crate::palette::{qualitative, sequential};
use crate::PlotError;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    lo = lo.min(0.0);
    hi = hi.max(0.0);
    let span = hi - lo;
    let pad = if span > 0.0 { 0.08 * span } else { 1.0 };
    (lo - pad, hi + pad)
}

/// Each series as markers; the first `closed` series also as closed outlines (polygons).
/// Colours from the qualitative palette (unrelated series).
pub fn points_plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series], closed: usize) -> Result<(), PlotError> {
    draw(path, title, x_label, y_label, series, closed, &|i| qualitative(i))
}

/// A root locus: each series (one value of a swept parameter, in order) as markers in a
/// sequential colour from the first value to the last, so a root's path reads as a gradient.
pub fn locus_plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<(), PlotError> {
    let n = series.len();
    draw(path, title, x_label, y_label, series, 0, &|i| sequential(i, n))
}

/// Width of the legend column, px.
const LEGEND_W: u32 = 240;

fn draw(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    closed: usize,
    color: &dyn Fn(usize) -> RGBColor,
) -> Result<(), PlotError> {
    let text = font_available();
    let err = |source| PlotError { path: path.to_path_buf(), source };
    let width = 1000 + LEGEND_W;
    let root = BitMapBackend::new(path, (width, 750)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let (y0, y1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let (plot_area, legend_area) = root.split_horizontally(width - LEGEND_W);
    let mut builder = ChartBuilder::on(&plot_area);
    builder.margin(20);
    if text {
        builder.caption(title, (FAMILY, 26)).x_label_area_size(50).y_label_area_size(70);
    } else {
        builder.x_label_area_size(5).y_label_area_size(5);
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
    {
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc(x_label).y_desc(y_label).label_style((FAMILY, 18)).axis_desc_style((FAMILY, 20));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(err)?;
    }
    for (i, s) in series.iter().enumerate() {
        let c = color(i);
        chart.draw_series(s.points.iter().map(|&p| Cross::new(p, 5, c.stroke_width(2)))).map_err(err)?;
        if i < closed && s.points.len() > 1 {
            let mut ring = s.points.clone();
            ring.push(s.points[0]);
            chart.draw_series(LineSeries::new(ring, c.stroke_width(2))).map_err(err)?;
        }
    }
    if text {
        // Rows of 20 px from below the caption; a long list (a fine sweep) in smaller rows.
        let row = if series.len() > 30 { 12 } else { 20 };
        let mut y = 70;
        for (i, s) in series.iter().enumerate() {
            let c = color(i);
            legend_area.draw(&Cross::new((16, y + row / 2 - 1), 5, c.stroke_width(2))).map_err(err)?;
            legend_area.draw(&Text::new(s.name.clone(), (30, y), (FAMILY, row.min(16) - 1))).map_err(err)?;
            y += row;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}
