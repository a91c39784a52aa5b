//! 3-D sets to PNG (attainable sets on three axes, the paper's Figure 22): each set's faces
//! as translucent polygons with their edges, in an oblique projection, one colour per set,
//! the legend in a column right of the drawing.

use std::path::Path;

use plotters::prelude::*;

use crate::line::{font_available, FAMILY};
use crate::palette::qualitative;
use crate::PlotError;

/// A named solid: its faces, each a polygon of 3-D points (closed: the last joins the first).
pub struct Solid {
    pub name: String,
    pub faces: Vec<Vec<[f64; 3]>>,
}

/// Width of the legend column, px.
const LEGEND_W: u32 = 260;

/// The solids on axes named `labels` (x, y, z), in one 1160×850 PNG.
pub fn solid_plot(path: &Path, title: &str, labels: [&str; 3], solids: &[Solid]) -> Result<(), PlotError> {
    let text = font_available();
    let err = |source| PlotError { path: path.to_path_buf(), source };
    let width = 900 + LEGEND_W;
    let root = BitMapBackend::new(path, (width, 850)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let bound = |k: usize| {
        let (lo, hi) = solids
            .iter()
            .flat_map(|s| s.faces.iter().flatten())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[k]), h.max(p[k])));
        if lo.is_finite() && hi > lo {
            let pad = 0.05 * (hi - lo);
            (lo - pad)..(hi + pad)
        } else {
            -1.0..1.0
        }
    };
    let (plot_area, legend_area) = root.split_horizontally(width - LEGEND_W);
    let mut builder = ChartBuilder::on(&plot_area);
    builder.margin(30);
    if text {
        builder.caption(title, (FAMILY, 24));
    }
    let mut chart = builder.build_cartesian_3d(bound(0), bound(1), bound(2)).map_err(err)?;
    chart.with_projection(|mut p| {
        p.pitch = 0.45;
        p.yaw = 0.7;
        p.scale = 0.85;
        p.into_matrix()
    });
    {
        let mut axes = chart.configure_axes();
        if text {
            axes.label_style((FAMILY, 14));
        } else {
            axes.x_labels(0).y_labels(0).z_labels(0);
        }
        axes.draw().map_err(err)?;
    }
    for (i, s) in solids.iter().enumerate() {
        let c = qualitative(i);
        for face in &s.faces {
            let pts: Vec<(f64, f64, f64)> = face.iter().map(|p| (p[0], p[1], p[2])).collect();
            chart.draw_series(std::iter::once(Polygon::new(pts.clone(), c.mix(0.12).filled()))).map_err(err)?;
            let mut ring = pts.clone();
            ring.extend(pts.first().copied());
            chart.draw_series(LineSeries::new(ring, c.stroke_width(2))).map_err(err)?;
        }
    }
    if text {
        let mut y = 70;
        legend_area.draw(&Text::new(format!("x: {}", labels[0]), (10, y), (FAMILY, 15))).map_err(err)?;
        legend_area.draw(&Text::new(format!("y: {}", labels[1]), (10, y + 20), (FAMILY, 15))).map_err(err)?;
        legend_area.draw(&Text::new(format!("z: {}", labels[2]), (10, y + 40), (FAMILY, 15))).map_err(err)?;
        y += 80;
        for (i, s) in solids.iter().enumerate() {
            let c = qualitative(i);
            legend_area.draw(&Rectangle::new([(10, y + 2), (30, y + 14)], c.mix(0.5).filled())).map_err(err)?;
            legend_area.draw(&Text::new(s.name.clone(), (38, y), (FAMILY, 15))).map_err(err)?;
            y += 22;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}
