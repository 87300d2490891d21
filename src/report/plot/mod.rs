//! Figures for simulation reports, written as both PNG and SVG.
//!
//! The simulator uses this module to draw the curves a reader compares with a
//! paper's figures: joint tracking (desired against actual), tracking errors,
//! end-effector paths in a plane and parameter estimates over time. The module
//! knows nothing about robots: it takes plain numeric series and writes files.
//!
//! A figure is a vertical stack of [`Chart`] panels (one panel per joint, say),
//! each with its own title, axis labels, grid and legend. [`write_figure`]
//! draws it twice, into `<stem>.png` and `<stem>.svg`.
//!
//! Text is rendered with the DejaVu Sans font bundled with the crate, so no
//! system font library is needed. Data is handled defensively: non-finite
//! values break a curve into separate pieces instead of being drawn, a
//! constant or single-point series gets a padded axis range, and long series
//! are decimated (keeping the minimum and maximum of every bucket, so peaks
//! survive) to keep drawing fast.

use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};

mod data;
mod draw;
mod error;
mod style;
#[cfg(test)]
mod tests;
mod ticks;

use data::PreparedChart;
use draw::{Layout, draw_figure};
pub use error::PlotError;
use style::register_bundled_font;

/// Smallest accepted figure width and panel height, in pixels.
const MIN_WIDTH: u32 = 320;
const MIN_PANEL_HEIGHT: u32 = 160;

/// Largest accepted figure width and height, in pixels.
const MAX_SIDE: u32 = 16_384;

/// One curve of a chart: `y[i]` plotted against `x[i]`.
///
/// `x` and `y` must have the same length. Points where either coordinate is
/// NaN or infinite are skipped and split the curve into separate pieces. A
/// piece made of a single point is drawn as a dot.
#[derive(Debug, Clone, Copy, Default)]
pub struct Series<'a> {
    /// Legend text, e.g. `"q1 desired"`.
    pub label: &'a str,
    /// Abscissae, e.g. time in seconds, or x coordinates of a path.
    pub x: &'a [f64],
    /// Ordinates, one per abscissa.
    pub y: &'a [f64],
    /// Draw a dashed line (e.g. for a desired trajectory) instead of a solid one.
    pub dashed: bool,
}

impl<'a> Series<'a> {
    /// A series drawn as a solid line.
    pub fn solid(label: &'a str, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            label,
            x,
            y,
            dashed: false,
        }
    }

    /// A series drawn as a dashed line.
    pub fn dashed(label: &'a str, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            label,
            x,
            y,
            dashed: true,
        }
    }
}

/// One panel of a figure: axes, grid, legend and any number of series.
///
/// Series get colours from a fixed palette in order, so the same position in
/// `series` has the same colour in every panel.
#[derive(Debug, Clone, Default)]
pub struct Chart<'a> {
    /// Panel title, drawn above the plot (omitted when empty).
    pub title: &'a str,
    /// Horizontal axis description, including units, e.g. `"t [s]"`.
    pub x_label: &'a str,
    /// Vertical axis description, including units, e.g. `"q1 [rad]"`.
    pub y_label: &'a str,
    /// The curves to draw, in drawing order (later ones on top).
    pub series: Vec<Series<'a>>,
    /// Use the same scale on both axes (for paths in a plane), so that a
    /// circle looks like a circle. The axis ranges are widened as needed.
    pub equal_aspect: bool,
}

impl<'a> Chart<'a> {
    /// A chart with the given title, axis descriptions and series, with
    /// independent axis scales.
    pub fn new(
        title: &'a str,
        x_label: &'a str,
        y_label: &'a str,
        series: Vec<Series<'a>>,
    ) -> Self {
        Self {
            title,
            x_label,
            y_label,
            series,
            equal_aspect: false,
        }
    }

    /// The same chart with equal scales on both axes (see [`Chart::equal_aspect`]).
    pub fn with_equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }
}

/// Size of a figure written by [`write_figure_with`]. Neither the width nor
/// the total height may exceed 16 384 pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FigureOptions {
    /// Width of the figure in pixels. Smaller values are raised to 320.
    pub width: u32,
    /// Height of each panel in pixels. Smaller values are raised to 160.
    /// The figure is `panel_height * charts.len()` pixels high.
    pub panel_height: u32,
}

impl Default for FigureOptions {
    /// 1100 pixels wide, 340 pixels per panel.
    fn default() -> Self {
        Self {
            width: 1100,
            panel_height: 340,
        }
    }
}
/// Draws one or more charts stacked vertically (sub-plots sharing a figure,
/// like a paper's figure with one panel per joint) and writes `<stem>.png`
/// and `<stem>.svg` into `dir`, creating `dir` if needed.
///
/// Uses the default [`FigureOptions`]; see [`write_figure_with`].
pub fn write_figure(dir: &Path, stem: &str, charts: &[Chart<'_>]) -> Result<(), PlotError> {
    write_figure_with(dir, stem, charts, &FigureOptions::default())
}

/// The most panels (charts stacked one above the other) a figure of `options` holds: its height is at most
/// 16 384 pixels.
pub fn most_panels(options: &FigureOptions) -> usize {
    (MAX_SIDE / options.panel_height.max(MIN_PANEL_HEIGHT)) as usize
}

/// Like [`write_figure`], with an explicit figure size.
///
/// Existing files of the same name are replaced.
pub fn write_figure_with(
    dir: &Path,
    stem: &str,
    charts: &[Chart<'_>],
    options: &FigureOptions,
) -> Result<(), PlotError> {
    let (png_path, svg_path) = output_paths(dir, stem)?;
    let (width, height) = checked_size(&png_path, charts, options)?;
    if !register_bundled_font() {
        return Err(PlotError::Font { path: png_path });
    }
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        dir: dir.to_owned(),
        source,
    })?;
    let panel_height = options.panel_height.max(MIN_PANEL_HEIGHT);

    let prepared: Vec<PreparedChart<'_>> = charts.iter().map(PreparedChart::new).collect();
    let layout = Layout::new(&prepared, width, panel_height);

    // Plotters may panic on inputs its authors did not foresee; such a panic
    // is turned into an error rather than taking the caller down.
    guarded(&png_path, || {
        let root = BitMapBackend::new(&png_path, (width, height)).into_drawing_area();
        draw_figure(&root, &prepared, &layout).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    })?;

    let mut svg = String::new();
    guarded(&svg_path, || {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        draw_figure(&root, &prepared, &layout).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    })?;
    std::fs::write(&svg_path, svg).map_err(|source| PlotError::Write {
        path: svg_path,
        source,
    })
}

/// `<stem>.png` and `<stem>.svg` in `dir`, once the stem is known to be a plain file name.
fn output_paths(dir: &Path, stem: &str) -> Result<(PathBuf, PathBuf), PlotError> {
    if stem.is_empty()
        || stem == "."
        || stem == ".."
        || stem.contains(['/', '\\'])
        || stem.contains('\0')
    {
        return Err(PlotError::InvalidStem {
            stem: stem.to_owned(),
            dir: dir.to_owned(),
        });
    }
    Ok((
        dir.join(format!("{stem}.png")),
        dir.join(format!("{stem}.svg")),
    ))
}

/// The figure's width and height in pixels, once it is known to have charts whose series pair every x
/// with a y, and to fit within [`MAX_SIDE`].
fn checked_size(
    png_path: &Path,
    charts: &[Chart<'_>],
    options: &FigureOptions,
) -> Result<(u32, u32), PlotError> {
    if charts.is_empty() {
        return Err(PlotError::NoCharts {
            path: png_path.to_owned(),
        });
    }
    for chart in charts {
        for series in &chart.series {
            if series.x.len() != series.y.len() {
                return Err(PlotError::LengthMismatch {
                    path: png_path.to_owned(),
                    chart: chart.title.to_owned(),
                    series: series.label.to_owned(),
                    x_len: series.x.len(),
                    y_len: series.y.len(),
                });
            }
        }
    }
    let width = options.width.max(MIN_WIDTH);
    let panel_height = options.panel_height.max(MIN_PANEL_HEIGHT);
    let total_height = (charts.len() as u64).saturating_mul(u64::from(panel_height));
    match u32::try_from(total_height) {
        Ok(height) if height <= MAX_SIDE && width <= MAX_SIDE => Ok((width, height)),
        _ => Err(PlotError::TooLarge {
            path: png_path.to_owned(),
            width,
            height: total_height,
        }),
    }
}

/// Runs a drawing step, turning both its error and any panic into a
/// [`PlotError::Draw`] naming `path`.
fn guarded(path: &Path, step: impl FnOnce() -> Result<(), String>) -> Result<(), PlotError> {
    let outcome = panic::catch_unwind(AssertUnwindSafe(step)).unwrap_or_else(|payload| {
        let detail = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_owned());
        Err(format!("the plotting library failed: {detail}"))
    });
    outcome.map_err(|message| PlotError::Draw {
        path: path.to_owned(),
        message,
    })
}
