//! Grouped bar charts to PNG (the normalised attainable authority per axis over a cant
//! sweep, the paper's Figure 23), with the font handling of [`crate::line`].

use std::path::Path;

use plotters::prelude::*;

use crate::line::{font_available, legend_upper_right, FAMILY};
use crate::PlotError;

/// One series of bars: a value per category (`None`: no bar, e.g. an axis the baseline has
/// no authority on).
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    pub name: String,
    pub values: Vec<Option<f64>>,
}

/// Bars grouped by category (x), one colour per series, the legend right of the groups.
pub fn bar_plot(path: &Path, title: &str, y_label: &str, categories: &[String], series: &[Bars]) -> Result<(), PlotError> {
    let text = font_available();
    let err = |source| PlotError { path: path.to_path_buf(), source };
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let top = series.iter().flat_map(|s| s.values.iter().flatten()).fold(0.0f64, |m, v| m.max(*v)).max(1e-12) * 1.1;
    let n = categories.len().max(1) as f64;
    // Room on the right for the legend, so that it hides no bar.
    let x1 = if text { n - 0.5 + 0.45 * n } else { n - 0.5 };
    let mut builder = ChartBuilder::on(&root);
    builder.margin(20);
    if text {
        builder.caption(title, (FAMILY, 26)).x_label_area_size(45).y_label_area_size(70);
    } else {
        builder.x_label_area_size(5).y_label_area_size(5);
    }
    let mut chart = builder.build_cartesian_2d(-0.5..x1, 0.0..top).map_err(err)?;
    {
        let label = |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < categories.len() {
                categories[k as usize].clone()
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.disable_x_mesh().x_label_formatter(&label);
        if text {
            mesh.x_labels(categories.len() * 2 + 1).y_desc(y_label).label_style((FAMILY, 18)).axis_desc_style((FAMILY, 20));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(err)?;
    }
    let width = 0.8 / series.len().max(1) as f64;
    for (i, s) in series.iter().enumerate() {
        let color = crate::palette::qualitative(i);
        let bars = s.values.iter().enumerate().filter_map(|(k, v)| v.map(|v| (k, v))).map(move |(k, v)| {
            let x = k as f64 - 0.4 + width * i as f64;
            Rectangle::new([(x, 0.0), (x + width * 0.9, v)], color.filled())
        });
        let drawn = chart.draw_series(bars).map_err(err)?;
        if text {
            drawn.label(s.name.as_str()).legend(move |(x, y)| Rectangle::new([(x + 4, y - 5), (x + 16, y + 5)], color.filled()));
        }
    }
    if text && !series.is_empty() {
        legend_upper_right(&mut chart).map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
