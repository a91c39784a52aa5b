//! `vtol-plot`: the PNG plots of the `vtol` command and of the validation report
//! (docs/validation.md): line plots, stacked panels sharing an x axis, and point plots with
//! closed polygons (root loci, attainable-set zonogons), grouped bars (normalised authority),
//! 3-D solids (attainable sets on three axes).
//! Depends on plotters only.

mod bars;
mod chart;
mod line;
mod palette;
mod scatter;
mod solid;

use std::path::PathBuf;

use plotters::backend::{BitMapBackend, DrawingBackend};
use plotters::drawing::DrawingAreaErrorKind;

pub use bars::{bar_plot, Bars};
pub use chart::{chart_plot, Chart, Style};
pub use line::{line_plot, panel_plot, Marker, Panel, Series};
pub use palette::{qualitative, sequential};
pub use scatter::{locus_plot, points_plot};
pub use solid::{solid_plot, Solid};

/// What plotters reports when drawing into, or writing, a PNG fails.
pub type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{}", path.display())]
pub struct PlotError {
    /// The PNG file.
    pub path: PathBuf,
    #[source]
    pub source: DrawError,
}
