//! Line charts with a style per series (measured points as markers only, models as lines),
//! the legend in a column right of the data (it never hides a point) and a y axis that
//! starts at zero only when asked: a 2.5 % effect on a power axis from zero is a flat line.

use std::path::Path;

use plotters::prelude::*;

use crate::line::{font_available, range, Series, FAMILY};
use crate::palette::qualitative;
use crate::PlotError;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Style {
    /// A line through the points (a model, a computed curve).
    Line,
    /// Markers only, no line (measured points: a line through scattered measurements
    /// zig-zags).
    Markers,
    /// Both (few computed points).
    #[default]
    LineMarkers,
}

/// A line chart: `series[i]` drawn with `styles[i]` (missing styles: [`Style::LineMarkers`])
/// in colour `colors[i]` when given (series that belong together, e.g. measured CT and its
/// model, share a colour), else the qualitative palette.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
    pub styles: &'a [Style],
    pub colors: &'a [usize],
    /// Whether the y axis includes zero.
    pub y_from_zero: bool,
}

/// Width of the legend column, px.
const LEGEND_W: u32 = 260;

/// Draws `chart` into a 1260×650 PNG at `path`.
pub fn chart_plot(path: &Path, chart: &Chart) -> Result<(), PlotError> {
    let text = font_available();
    let err = |source| PlotError { path: path.to_path_buf(), source };
    let width = 1000 + LEGEND_W;
    let root = BitMapBackend::new(path, (width, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let series = chart.series;
    let (x0, x1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)), false);
    let (y0, y1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)), chart.y_from_zero);
    let (plot_area, legend_area) = root.split_horizontally(width - LEGEND_W);
    let mut builder = ChartBuilder::on(&plot_area);
    builder.margin(20);
    if text {
        builder.caption(chart.title, (FAMILY, 26)).x_label_area_size(50).y_label_area_size(80);
    } else {
        builder.x_label_area_size(5).y_label_area_size(5);
    }
    let mut ctx = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
    {
        let mut mesh = ctx.configure_mesh();
        if text {
            mesh.x_desc(chart.x_label).y_desc(chart.y_label).label_style((FAMILY, 18)).axis_desc_style((FAMILY, 20));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(err)?;
    }
    let style = |i: usize| chart.styles.get(i).copied().unwrap_or_default();
    let color = |i: usize| qualitative(chart.colors.get(i).copied().unwrap_or(i));
    for (i, s) in series.iter().enumerate() {
        let c = color(i);
        if style(i) != Style::Markers {
            ctx.draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(3))).map_err(err)?;
        }
        match style(i) {
            Style::Markers => {
                ctx.draw_series(s.points.iter().map(|&p| Circle::new(p, 5, c.stroke_width(2)))).map_err(err)?;
            }
            Style::LineMarkers => {
                ctx.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, c.filled()))).map_err(err)?;
            }
            Style::Line => {}
        }
    }
    if text {
        let mut y = 70;
        for (i, s) in series.iter().enumerate() {
            let c = color(i);
            if style(i) != Style::Markers {
                legend_area.draw(&PathElement::new(vec![(6, y + 8), (34, y + 8)], c.stroke_width(3))).map_err(err)?;
            }
            if style(i) != Style::Line {
                legend_area.draw(&Circle::new((20, y + 8), 5, c.stroke_width(2))).map_err(err)?;
            }
            legend_area.draw(&Text::new(s.name.clone(), (42, y), (FAMILY, 15))).map_err(err)?;
            y += 22;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}
