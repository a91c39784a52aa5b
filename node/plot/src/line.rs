//! Line plots to PNG with plotters.
//!
//! plotters' `ab_glyph` text backend has no built-in font: a TTF is registered at run time.
//! We look for DejaVu Sans (Debian `fonts-dejavu-core`) under /usr/share/fonts, or take the
//! file named by `VTOL_PLOT_FONT`. Without a font the plot is drawn without any text and a
//! warning goes to stderr: a missing font never fails an analysis.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::PlotError;

/// Font family name the plots use once the TTF is registered.
pub(crate) const FAMILY: &str = "sans-serif";

/// One curve.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A named curve as the analyses return it: `(name, points)`.
impl From<(String, Vec<(f64, f64)>)> for Series {
    fn from((name, points): (String, Vec<(f64, f64)>)) -> Self {
        Series { name, points }
    }
}

impl Panel {
    /// A panel of `series` under `title`, with no shaded spans or markers.
    pub fn of(title: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Panel { title: title.into(), y_label: y_label.into(), series, ..Default::default() }
    }
}

/// Registers the font once; false (after one warning) when there is none.
pub(crate) fn font_available() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| match find_font() {
        Some(path) if !path.is_file() => {
            eprintln!("warning: VTOL_PLOT_FONT={} is not a file; plots are drawn without text", path.display());
            false
        }
        Some(path) => match std::fs::read(&path) {
            Ok(bytes) => {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                let ok = plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).is_ok();
                if !ok {
                    eprintln!("warning: {} is not a usable TrueType font; plots are drawn without text", path.display());
                }
                ok
            }
            Err(e) => {
                eprintln!("warning: cannot read the font {}: {e}; plots are drawn without text", path.display());
                false
            }
        },
        None => {
            eprintln!(
                "warning: no DejaVuSans.ttf under /usr/share/fonts (install fonts-dejavu-core, or set VTOL_PLOT_FONT); plots are drawn without text"
            );
            false
        }
    })
}

fn find_font() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("VTOL_PLOT_FONT") {
        return Some(PathBuf::from(p));
    }
    let usual = Path::new("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
    if usual.is_file() {
        return Some(usual.to_path_buf());
    }
    find_file(Path::new("/usr/share/fonts"), "DejaVuSans.ttf", 4)
}

fn find_file(dir: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    let entries = std::fs::read_dir(dir).ok()?;
    let mut dirs = Vec::new();
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            dirs.push(p);
        } else if p.file_name().is_some_and(|n| n == name) {
            return Some(p);
        }
    }
    if depth == 0 {
        return None;
    }
    dirs.sort();
    dirs.iter().find_map(|d| find_file(d, name, depth - 1))
}

/// Axis range with a margin; never empty.
pub(crate) fn range(values: impl Iterator<Item = f64>, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 { 0.05 * span } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

/// Draws `series` as lines with markers, the y axis from zero, the legend right of the
/// data ([`crate::chart_plot`] with every style [`crate::Style::LineMarkers`]).
pub fn line_plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<(), PlotError> {
    crate::chart_plot(path, &crate::Chart { title, x_label, y_label, series, styles: &[], colors: &[], y_from_zero: true })
}

/// The legend box in the chart's upper right corner (scatter plots, bar charts).
pub(crate) fn legend_upper_right<'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
) -> Result<(), crate::DrawError> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, 16))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
}

/// A vertical line across a panel at `x`, labelled (an event: a failure).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub x: f64,
    pub label: String,
}

/// One panel of a [`panel_plot`]: curves sharing a y axis, shaded x intervals (`spans`,
/// e.g. saturated stretches) and [`Marker`]s.
#[derive(Default)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub spans: Vec<(f64, f64)>,
    pub markers: Vec<Marker>,
}

/// Width of the legend column right of every panel, px: legends never cover the data.
const LEGEND_W: u32 = 210;

/// Panels stacked vertically sharing the x axis (time histories, like the paper's
/// Figure 25); lines only, no markers. Each panel's legend is drawn in a column to the right
/// of its chart, its spans shaded under the curves, its markers drawn over them.
pub fn panel_plot(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<(), PlotError> {
    let text = font_available();
    let err = |source| PlotError { path: path.to_path_buf(), source };
    let height = 60 + 260 * panels.len().max(1) as u32;
    let width = 1100 + LEGEND_W;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = if text { root.titled(title, (FAMILY, 26)).map_err(err)? } else { root };
    let areas = root.split_evenly((panels.len().max(1), 1));
    let (x0, x1) = range(panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0))), false);
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (chart_area, legend_area) = area.split_horizontally(width - LEGEND_W);
        let (y0, y1) = range(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)), true);
        let mut builder = ChartBuilder::on(&chart_area);
        builder.margin(12);
        if text {
            builder.caption(&panel.title, (FAMILY, 20)).x_label_area_size(35).y_label_area_size(70);
        } else {
            builder.x_label_area_size(5).y_label_area_size(5);
        }
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        {
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc(x_label).y_desc(panel.y_label.as_str()).label_style((FAMILY, 15)).axis_desc_style((FAMILY, 16));
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(err)?;
        }
        let shade = RGBColor(230, 60, 60).mix(0.18);
        chart.draw_series(panel.spans.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b.max(a), y1)], shade.filled()))).map_err(err)?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = crate::palette::qualitative(i);
            chart.draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2))).map_err(err)?;
        }
        let red = RGBColor(200, 0, 0);
        for m in &panel.markers {
            chart.draw_series(std::iter::once(PathElement::new(vec![(m.x, y0), (m.x, y1)], red.stroke_width(2)))).map_err(err)?;
            if text {
                let label = EmptyElement::at((m.x, y1)) + Text::new(m.label.clone(), (4, 2), (FAMILY, 14).into_font().color(&red));
                chart.draw_series(std::iter::once(label)).map_err(err)?;
            }
        }
        if text {
            let mut y = 28;
            for (i, s) in panel.series.iter().enumerate() {
                let color = crate::palette::qualitative(i);
                legend_area.draw(&PathElement::new(vec![(6, y + 7), (28, y + 7)], color.stroke_width(3))).map_err(err)?;
                legend_area.draw(&Text::new(s.name.clone(), (34, y), (FAMILY, 12))).map_err(err)?;
                y += 13;
            }
            if !panel.spans.is_empty() {
                legend_area.draw(&Rectangle::new([(6, y + 2), (28, y + 12)], shade.filled())).map_err(err)?;
                legend_area.draw(&Text::new("saturated", (34, y), (FAMILY, 12))).map_err(err)?;
            }
        }
    }
    root.present().map_err(err)?;
    Ok(())
}
