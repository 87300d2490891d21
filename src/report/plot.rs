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

use std::ops::Range;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::element::{Circle, DashedPathElement, PathElement, Rectangle, Text};
use plotters::prelude::{
    BitMapBackend, ChartBuilder, DashedLineSeries, DrawingArea, DrawingAreaErrorKind,
    DrawingBackend, IntoDrawingArea, LineSeries, SVGBackend,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{
    Color, FontStyle, IntoFont, RGBColor, ShapeStyle, TextStyle, WHITE, register_font,
};

/// The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Font family name under which the bundled font is registered.
const FONT_FAMILY: &str = "sans-serif";

/// Largest number of points drawn for one series (after decimation).
const MAX_DRAWN_POINTS: usize = 4000;

/// Values whose magnitude exceeds this are treated like non-finite values.
const MAX_MAGNITUDE: f64 = 1e300;

/// Axis ranges whose magnitude is below this are treated as exactly zero.
const MIN_MAGNITUDE: f64 = 1e-100;

/// Smallest accepted figure width and panel height, in pixels.
const MIN_WIDTH: u32 = 320;
const MIN_PANEL_HEIGHT: u32 = 160;

/// Largest accepted figure width and height, in pixels.
const MAX_SIDE: u32 = 16_384;

// Typography and layout, in pixels.
const TITLE_FONT: f64 = 24.0;
const AXIS_DESC_FONT: f64 = 20.0;
const TICK_FONT: f64 = 18.0;
const LEGEND_FONT: f64 = 18.0;
const PANEL_TOP_GAP: i32 = 10;
const TITLE_STRIP: i32 = 30;
const X_LABEL_AREA: u32 = 58;
const MARGIN_TOP: u32 = 6;
const MARGIN_BOTTOM: u32 = 6;
const MARGIN_LEFT: u32 = 8;
const MARGIN_RIGHT: u32 = 12;
const LEGEND_SAMPLE: i32 = 34;
const LEGEND_ROW: i32 = 24;
const X_TICK_SPACING: u32 = 75;
const Y_TICK_SPACING: u32 = 45;
const LINE_WIDTH: u32 = 2;
const DASH: u32 = 9;
const DASH_GAP: u32 = 6;

/// Series colours, in order: a ten-colour qualitative palette whose first
/// two entries (blue, red) contrast strongly, for desired/actual pairs.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
const GRID_COLOR: RGBColor = RGBColor(226, 226, 226);
const FRAME_COLOR: RGBColor = RGBColor(90, 90, 90);
const TEXT_COLOR: RGBColor = RGBColor(20, 20, 20);
const MUTED_TEXT_COLOR: RGBColor = RGBColor(120, 120, 120);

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

/// Why a figure could not be written. Every message names the file or
/// directory concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure has no panels.
    #[error("cannot write {path}: the figure has no charts")]
    NoCharts {
        /// File that was to be written.
        path: PathBuf,
    },
    /// The file stem is empty, or is not a plain file name.
    #[error("cannot write a figure named {stem:?} in {dir}: the stem must be a plain file name")]
    InvalidStem {
        /// The rejected stem.
        stem: String,
        /// Directory the figure was to be written into.
        dir: PathBuf,
    },
    /// A series has different numbers of x and y values.
    #[error(
        "cannot write {path}: series {series:?} of chart {chart:?} has {x_len} x values but {y_len} y values"
    )]
    LengthMismatch {
        /// File that was to be written.
        path: PathBuf,
        /// Title of the chart holding the series.
        chart: String,
        /// Label of the series.
        series: String,
        /// Number of x values.
        x_len: usize,
        /// Number of y values.
        y_len: usize,
    },
    /// The figure would be larger than 16 384 pixels wide or high.
    #[error("cannot write {path}: a figure of {width} x {height} pixels is too large")]
    TooLarge {
        /// File that was to be written.
        path: PathBuf,
        /// Requested width in pixels.
        width: u32,
        /// Resulting height in pixels.
        height: u64,
    },
    /// The output directory could not be created.
    #[error("cannot create directory {dir} for figure files: {source}")]
    CreateDir {
        /// Directory that could not be created.
        dir: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The bundled font could not be loaded.
    #[error("cannot write {path}: the bundled plot font could not be loaded")]
    Font {
        /// File that was to be written.
        path: PathBuf,
    },
    /// Drawing or encoding the image failed.
    #[error("cannot write {path}: {message}")]
    Draw {
        /// File that was being written.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The finished file could not be written to disk.
    #[error("cannot write {path}: {source}")]
    Write {
        /// File that was being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Draws one or more charts stacked vertically (sub-plots sharing a figure,
/// like a paper's figure with one panel per joint) and writes `<stem>.png`
/// and `<stem>.svg` into `dir`, creating `dir` if needed.
///
/// Uses the default [`FigureOptions`]; see [`write_figure_with`].
pub fn write_figure(dir: &Path, stem: &str, charts: &[Chart<'_>]) -> Result<(), PlotError> {
    write_figure_with(dir, stem, charts, &FigureOptions::default())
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
    let png_path = dir.join(format!("{stem}.png"));
    let svg_path = dir.join(format!("{stem}.svg"));
    if charts.is_empty() {
        return Err(PlotError::NoCharts { path: png_path });
    }
    for chart in charts {
        for series in &chart.series {
            if series.x.len() != series.y.len() {
                return Err(PlotError::LengthMismatch {
                    path: png_path,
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
    let height = match u32::try_from(total_height) {
        Ok(height) if height <= MAX_SIDE && width <= MAX_SIDE => height,
        _ => {
            return Err(PlotError::TooLarge {
                path: png_path,
                width,
                height: total_height,
            });
        }
    };
    if !register_bundled_font() {
        return Err(PlotError::Font { path: png_path });
    }
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        dir: dir.to_owned(),
        source,
    })?;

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

/// Registers the bundled font once; returns whether it is available.
fn register_bundled_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok())
}

fn text_style(size: f64, color: RGBColor) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&color)
}

/// Width in pixels of `text` at the given font size.
fn text_width(text: &str, size: f64) -> u32 {
    (FONT_FAMILY, size)
        .into_font()
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or_else(|_| (text.chars().count() as f64 * size * 0.6).ceil() as u32)
}

/// A series reduced to its drawable pieces: maximal runs of finite points.
struct PreparedSeries<'a> {
    label: &'a str,
    dashed: bool,
    color: RGBColor,
    pieces: Vec<Vec<(f64, f64)>>,
}

impl<'a> PreparedSeries<'a> {
    fn new(series: &Series<'a>, index: usize) -> Self {
        let mut pieces = Vec::new();
        let mut current = Vec::new();
        for (&x, &y) in series.x.iter().zip(series.y) {
            if usable(x) && usable(y) {
                current.push((x, y));
            } else if !current.is_empty() {
                pieces.push(std::mem::take(&mut current));
            }
        }
        if !current.is_empty() {
            pieces.push(current);
        }
        Self {
            label: series.label,
            dashed: series.dashed,
            color: PALETTE[index % PALETTE.len()],
            pieces,
        }
    }

    fn point_count(&self) -> usize {
        self.pieces.iter().map(Vec::len).sum()
    }

    /// Whether the series consists of isolated points only (drawn as dots).
    fn only_dots(&self) -> bool {
        !self.pieces.is_empty() && self.pieces.iter().all(|p| p.len() == 1)
    }
}

fn usable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_MAGNITUDE
}

/// A chart with its data cleaned and its axis ranges computed.
struct PreparedChart<'a> {
    chart: &'a Chart<'a>,
    series: Vec<PreparedSeries<'a>>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    has_data: bool,
}

impl<'a> PreparedChart<'a> {
    fn new(chart: &'a Chart<'a>) -> Self {
        let series: Vec<PreparedSeries<'a>> = chart
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| PreparedSeries::new(s, i))
            .collect();
        let mut bounds: Option<[f64; 4]> = None;
        for &(x, y) in series.iter().flat_map(|s| s.pieces.iter().flatten()) {
            let b = bounds.get_or_insert([x, x, y, y]);
            b[0] = b[0].min(x);
            b[1] = b[1].max(x);
            b[2] = b[2].min(y);
            b[3] = b[3].max(y);
        }
        let has_data = bounds.is_some();
        let [x0, x1, y0, y1] = bounds.unwrap_or([0.0, 1.0, 0.0, 1.0]);
        let x_pad = if chart.equal_aspect { 0.04 } else { 0.0 };
        Self {
            chart,
            series,
            x_range: padded(x0, x1, x_pad),
            y_range: padded(y0, y1, 0.06),
            has_data,
        }
    }
}

/// Widens `[lo, hi]` by `fraction` of its span on each side; a (nearly)
/// constant range is widened around its centre so the axis is never empty.
fn padded(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
    let magnitude = lo.abs().max(hi.abs());
    if magnitude < MIN_MAGNITUDE {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= magnitude * 1e-9 {
        let centre = 0.5 * (lo + hi);
        let pad = magnitude * 0.05;
        return (centre - pad, centre + pad);
    }
    (lo - span * fraction, hi + span * fraction)
}

/// Widens the ranges so one data unit has the same length in pixels on both
/// axes of a plot area `width` × `height` pixels.
fn equalize(x: (f64, f64), y: (f64, f64), width: u32, height: u32) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(width.max(1)), f64::from(height.max(1)));
    let per_pixel = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let grow = |r: (f64, f64), pixels: f64| {
        let centre = 0.5 * (r.0 + r.1);
        let half = 0.5 * per_pixel * pixels;
        (centre - half, centre + half)
    };
    (grow(x, w), grow(y, h))
}

/// Sizes shared by all panels of a figure, so their plot areas line up.
struct Layout {
    panel_height: u32,
    legend_width: u32,
    y_label_area: u32,
    legend_label_width: u32,
}

impl Layout {
    fn new(charts: &[PreparedChart<'_>], width: u32, panel_height: u32) -> Self {
        let plot_height = panel_height.saturating_sub(
            (PANEL_TOP_GAP + TITLE_STRIP) as u32 + MARGIN_TOP + MARGIN_BOTTOM + X_LABEL_AREA,
        );
        let max_legend_label = width / 3;
        let label_width = charts
            .iter()
            .flat_map(|c| c.series.iter())
            .map(|s| text_width(s.label, LEGEND_FONT))
            .max()
            .unwrap_or(0)
            .min(max_legend_label);
        let legend_width = if label_width == 0 {
            12
        } else {
            label_width + LEGEND_SAMPLE as u32 + 46
        };
        let tick_width = charts
            .iter()
            .flat_map(|c| {
                let (lo, hi) = c.y_range;
                let ticks = Ticks::new(lo, hi, tick_budget(plot_height, Y_TICK_SPACING, 10));
                let labels: Vec<String> = ticks.values.iter().map(|&v| ticks.label(v)).collect();
                labels
            })
            .map(|label| text_width(&label, TICK_FONT))
            .max()
            .unwrap_or(0);
        // One digit of slack for ranges widened later for an equal aspect.
        let slack = text_width("0", TICK_FONT);
        let y_label_area = tick_width + slack + AXIS_DESC_FONT as u32 + 24;
        Self {
            panel_height,
            legend_width,
            y_label_area,
            legend_label_width: label_width,
        }
    }
}

/// Tick positions of one axis: multiples of a "nice" step (1, 2 or 5
/// times a power of ten), and how to print them.
#[derive(Debug, Clone, PartialEq)]
struct Ticks {
    values: Vec<f64>,
    /// Decimal exponent of the step.
    exponent: i32,
    scientific: bool,
}

impl Ticks {
    /// At most `max_ticks` (at least 2) ticks inside `[lo, hi]`; `lo < hi`.
    fn new(lo: f64, hi: f64, max_ticks: usize) -> Self {
        let max_ticks = max_ticks.max(2);
        let raw = (hi - lo) / max_ticks as f64;
        let mut exponent = if raw > 0.0 && raw.is_finite() {
            raw.log10().floor() as i32
        } else {
            0
        };
        let mut chosen = None;
        'search: for _ in 0..4 {
            for mantissa in [1.0, 2.0, 5.0] {
                let step = mantissa * 10f64.powi(exponent);
                let first = (lo / step - 1e-9).ceil();
                let last = (hi / step + 1e-9).floor();
                if last - first + 1.0 <= max_ticks as f64 {
                    chosen = Some((step, first, last));
                    break 'search;
                }
            }
            exponent += 1;
        }
        let values = match chosen {
            Some((step, first, last)) if last >= first => {
                let count = (last - first) as usize + 1;
                (0..count).map(|k| (first + k as f64) * step).collect()
            }
            _ => vec![lo, hi],
        };
        let magnitude = lo.abs().max(hi.abs());
        Self {
            values,
            exponent,
            scientific: exponent < -4 || magnitude >= 1e6,
        }
    }

    /// Tick label for `value`, with as many digits as the step needs.
    fn label(&self, value: f64) -> String {
        let step_scale = 10f64.powi(self.exponent);
        if value.abs() < step_scale * 1e-6 {
            return if self.scientific || self.exponent >= 0 {
                "0".to_owned()
            } else {
                format!("{:.*}", self.decimals(), 0.0)
            };
        }
        if self.scientific {
            let digits = (value.abs().log10().floor() as i32 - self.exponent).clamp(0, 6);
            return format!("{:.*e}", digits as usize, value);
        }
        format!("{:.*}", self.decimals(), value)
    }

    fn decimals(&self) -> usize {
        usize::try_from(-self.exponent).unwrap_or(0)
    }
}

/// A linear `f64` axis whose grid lines and labels sit at given ticks.
struct TickAxis {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl TickAxis {
    fn new((lo, hi): (f64, f64), ticks: &Ticks) -> Self {
        Self {
            inner: (lo..hi).into(),
            ticks: ticks.values.clone(),
        }
    }
}

impl Ranged for TickAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// Largest number of ticks on an axis `pixels` long, leaving `spacing`
/// pixels per tick.
fn tick_budget(pixels: u32, spacing: u32, max: u32) -> usize {
    (pixels / spacing).clamp(2, max) as usize
}

/// Reduces a piece of a curve to at most about [`MAX_DRAWN_POINTS`] points
/// in total for its series (`share` is this piece's fraction of the series),
/// without visible change: a piece whose x values are monotonic keeps the
/// minimum and maximum of every bucket of consecutive points, any other
/// piece (a path) drops points closer than half a pixel to the last kept one.
fn decimate(points: &[(f64, f64)], share: f64, pixels_per_unit: (f64, f64)) -> Vec<(f64, f64)> {
    let budget = ((MAX_DRAWN_POINTS as f64 * share).ceil() as usize).max(4);
    if points.len() <= budget {
        return points.to_vec();
    }
    let increasing = points.windows(2).all(|w| w[1].0 >= w[0].0);
    let decreasing = points.windows(2).all(|w| w[1].0 <= w[0].0);
    if increasing || decreasing {
        decimate_min_max(points, (budget - 2) / 2)
    } else {
        let thinned = decimate_path(points, pixels_per_unit);
        if thinned.len() <= budget {
            thinned
        } else {
            let stride = thinned.len().div_ceil(budget);
            let mut out: Vec<(f64, f64)> = thinned.iter().copied().step_by(stride).collect();
            if let (Some(&last), Some(&kept)) = (thinned.last(), out.last())
                && last != kept
            {
                out.push(last);
            }
            out
        }
    }
}

/// Keeps the first and last points and, for each of `buckets` runs of
/// consecutive points, its lowest and highest point in their original order.
fn decimate_min_max(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    let n = points.len();
    if n <= 2 * buckets + 2 || buckets == 0 {
        return points.to_vec();
    }
    let inner = &points[1..n - 1];
    let m = inner.len();
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    for b in 0..buckets {
        let chunk = &inner[b * m / buckets..(b + 1) * m / buckets];
        if chunk.is_empty() {
            continue;
        }
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        out.push(chunk[lo.min(hi)]);
        if lo != hi {
            out.push(chunk[lo.max(hi)]);
        }
    }
    out.push(points[n - 1]);
    out
}

/// Drops points that are less than half a pixel away (on both axes) from
/// the previously kept point; the first and last points are always kept.
fn decimate_path(points: &[(f64, f64)], (sx, sy): (f64, f64)) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let Some((&first, rest)) = points.split_first() else {
        return out;
    };
    out.push(first);
    let mut last = first;
    for (i, &p) in rest.iter().enumerate() {
        let far = ((p.0 - last.0) * sx).abs() >= 0.5 || ((p.1 - last.1) * sy).abs() >= 0.5;
        if far || i + 1 == rest.len() {
            out.push(p);
            last = p;
        }
    }
    out
}

type AreaResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    charts: &[PreparedChart<'_>],
    layout: &Layout,
) -> AreaResult<DB> {
    root.fill(&WHITE)?;
    let mut rest = root.clone();
    for chart in charts {
        let (panel, below) = rest.split_vertically(layout.panel_height);
        draw_panel(&panel, chart, layout)?;
        rest = below;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    chart: &PreparedChart<'_>,
    layout: &Layout,
) -> AreaResult<DB> {
    let panel = panel.margin(PANEL_TOP_GAP, 0, 0, 0);
    let (title_strip, body) = if chart.chart.title.is_empty() {
        (None, panel)
    } else {
        let (strip, body) = panel.split_vertically(TITLE_STRIP);
        (Some(strip), body)
    };
    let body_width = body.dim_in_pixel().0;
    let (plot_part, legend_part) =
        body.split_horizontally(body_width.saturating_sub(layout.legend_width));

    let chart_builder = || {
        let mut builder = ChartBuilder::on(&plot_part);
        builder
            .margin_top(MARGIN_TOP)
            .margin_bottom(MARGIN_BOTTOM)
            .margin_left(MARGIN_LEFT)
            .margin_right(MARGIN_RIGHT)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(layout.y_label_area);
        builder
    };
    // The plot area size does not depend on the ranges: measure it with a
    // provisional chart, then fix the ranges and ticks.
    let (plot_w, plot_h) = chart_builder()
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?
        .plotting_area()
        .dim_in_pixel();
    let (x_range, y_range) = if chart.chart.equal_aspect {
        equalize(chart.x_range, chart.y_range, plot_w, plot_h)
    } else {
        (chart.x_range, chart.y_range)
    };
    let x_ticks = Ticks::new(
        x_range.0,
        x_range.1,
        tick_budget(plot_w, X_TICK_SPACING, 12),
    );
    let y_ticks = Ticks::new(
        y_range.0,
        y_range.1,
        tick_budget(plot_h, Y_TICK_SPACING, 10),
    );
    let mut ctx = chart_builder().build_cartesian_2d(
        TickAxis::new(x_range, &x_ticks),
        TickAxis::new(y_range, &y_ticks),
    )?;
    let x_formatter = |v: &f64| x_ticks.label(*v);
    let y_formatter = |v: &f64| y_ticks.label(*v);
    ctx.configure_mesh()
        .x_label_formatter(&x_formatter)
        .y_label_formatter(&y_formatter)
        .x_desc(chart.chart.x_label)
        .y_desc(chart.chart.y_label)
        .axis_desc_style(text_style(AXIS_DESC_FONT, TEXT_COLOR))
        .label_style(text_style(TICK_FONT, TEXT_COLOR))
        .bold_line_style(GRID_COLOR.stroke_width(1))
        .light_line_style(WHITE.mix(0.0))
        .axis_style(FRAME_COLOR.stroke_width(1))
        .set_all_tick_mark_size(5)
        .draw()?;

    let pixels_per_unit = (
        f64::from(plot_w.max(1)) / (x_range.1 - x_range.0),
        f64::from(plot_h.max(1)) / (y_range.1 - y_range.0),
    );
    for series in &chart.series {
        let line = ShapeStyle::from(series.color).stroke_width(LINE_WIDTH);
        let total = series.point_count().max(1) as f64;
        for piece in &series.pieces {
            if let [point] = piece.as_slice() {
                ctx.draw_series(std::iter::once(Circle::new(
                    *point,
                    3,
                    series.color.filled(),
                )))?;
                continue;
            }
            let points = decimate(piece, piece.len() as f64 / total, pixels_per_unit);
            if series.dashed {
                ctx.draw_series(DashedLineSeries::new(points, DASH, DASH_GAP, line))?;
            } else {
                ctx.draw_series(LineSeries::new(points, line))?;
            }
        }
    }

    ctx.plotting_area().draw(&Rectangle::new(
        [(x_range.0, y_range.0), (x_range.1, y_range.1)],
        FRAME_COLOR.stroke_width(1),
    ))?;
    if !chart.has_data {
        let (w, h) = ctx.plotting_area().dim_in_pixel();
        let centre = (
            i32::try_from(w / 2).unwrap_or(0),
            i32::try_from(h / 2).unwrap_or(0),
        );
        ctx.plotting_area().strip_coord_spec().draw(&Text::new(
            "no data",
            centre,
            text_style(LEGEND_FONT, MUTED_TEXT_COLOR).pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
    }

    let plot_x = ctx.plotting_area().get_pixel_range().0;
    if let Some(strip) = title_strip {
        let centre_x = (plot_x.start + plot_x.end) / 2 - strip.get_base_pixel().0;
        let style = text_style(TITLE_FONT, TEXT_COLOR).pos(Pos::new(HPos::Center, VPos::Center));
        strip.draw(&Text::new(
            chart.chart.title,
            (centre_x, TITLE_STRIP / 2),
            style,
        ))?;
    }

    let plot_top = ctx.plotting_area().get_pixel_range().1.start;
    let legend_top = plot_top - legend_part.get_base_pixel().1;
    draw_legend(&legend_part, chart, layout, legend_top)
}

/// Draws one legend row per series to the right of the plot, from `top`
/// (in pixels within `area`) downwards, as far as the panel has room.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &PreparedChart<'_>,
    layout: &Layout,
    top: i32,
) -> AreaResult<DB> {
    let height = i32::try_from(area.dim_in_pixel().1).unwrap_or(i32::MAX);
    let rows = usize::try_from((height - top) / LEGEND_ROW).unwrap_or(0);
    let shown = if chart.series.len() > rows {
        rows.saturating_sub(1)
    } else {
        chart.series.len()
    };
    let label_style = text_style(LEGEND_FONT, TEXT_COLOR).pos(Pos::new(HPos::Left, VPos::Center));
    let x0 = 10;
    let mut y = top + LEGEND_ROW / 2;
    for series in chart.series.iter().take(shown) {
        let line = ShapeStyle::from(series.color).stroke_width(LINE_WIDTH);
        let ends = vec![(x0, y), (x0 + LEGEND_SAMPLE, y)];
        if series.only_dots() {
            area.draw(&Circle::new(
                (x0 + LEGEND_SAMPLE / 2, y),
                3,
                series.color.filled(),
            ))?;
        } else if series.dashed {
            area.draw(&DashedPathElement::new(ends, DASH, DASH_GAP / 2, line))?;
        } else {
            area.draw(&PathElement::new(ends, line))?;
        }
        let label = fit_text(series.label, layout.legend_label_width);
        area.draw(&Text::new(
            label,
            (x0 + LEGEND_SAMPLE + 10, y),
            label_style.clone(),
        ))?;
        y += LEGEND_ROW;
    }
    if shown < chart.series.len() {
        let more = format!("… {} more", chart.series.len() - shown);
        let style =
            text_style(LEGEND_FONT, MUTED_TEXT_COLOR).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(more, (x0, y), style))?;
    }
    Ok(())
}

/// `text`, shortened with an ellipsis if it is wider than `width` pixels.
fn fit_text(text: &str, width: u32) -> String {
    if text_width(text, LEGEND_FONT) <= width {
        return text.to_owned();
    }
    let mut chars: Vec<char> = text.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let candidate: String = chars.iter().chain(std::iter::once(&'…')).collect();
        if text_width(&candidate, LEGEND_FONT) <= width {
            return candidate;
        }
    }
    "…".to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system temporary directory, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let unique = format!(
                "vdc-plot-{name}-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            );
            let dir = std::env::temp_dir().join(unique);
            let _ = std::fs::remove_dir_all(&dir);
            Self(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn read_outputs(dir: &Path, stem: &str) -> (Vec<u8>, String) {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("PNG written");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written");
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
        assert!(!svg.is_empty());
        (png, svg)
    }

    fn sine(n: usize, dt: f64, phase: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let y = t.iter().map(|&t| (2.0 * t + phase).sin()).collect();
        (t, y)
    }

    #[test]
    fn writes_png_and_svg_with_legend() {
        let tmp = TempDir::new("basic");
        let (t, desired) = sine(20_000, 0.001, 0.0);
        let (_, actual) = sine(20_000, 0.001, 0.1);
        let charts: Vec<Chart<'_>> = (1..=3)
            .map(|_| {
                Chart::new(
                    "Joint tracking",
                    "t [s]",
                    "q [rad]",
                    vec![
                        Series::dashed("q desired", &t, &desired),
                        Series::solid("q actual", &t, &actual),
                    ],
                )
            })
            .collect();
        write_figure(&tmp.0, "tracking", &charts).expect("figure written");
        let (png, svg) = read_outputs(&tmp.0, "tracking");
        assert!(png.len() > 1000);
        assert!(svg.contains("q desired"));
        assert!(svg.contains("q actual"));
        assert!(svg.contains("Joint tracking"));
        assert!(svg.contains("t [s]"));
    }

    #[test]
    fn equal_aspect_path() {
        let tmp = TempDir::new("path");
        let s: Vec<f64> = (0..=500)
            .map(|i| i as f64 / 500.0 * std::f64::consts::TAU)
            .collect();
        let x: Vec<f64> = s.iter().map(|s| 0.4 + 0.1 * s.cos()).collect();
        let y: Vec<f64> = s.iter().map(|s| 0.2 * s.sin()).collect();
        let chart = Chart::new(
            "End effector",
            "x [m]",
            "y [m]",
            vec![Series::solid("path", &x, &y)],
        )
        .with_equal_aspect();
        write_figure(&tmp.0, "path", &[chart]).expect("figure written");
        let (_, svg) = read_outputs(&tmp.0, "path");
        assert!(svg.contains("path"));
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let tmp = TempDir::new("degenerate");
        let empty: [f64; 0] = [];
        let one_x = [1.0];
        let one_y = [2.0];
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let constant = [3.0; 6];
        let zeros = [0.0; 6];
        let gappy = [f64::NAN, 1.0, f64::INFINITY, 2.0, 3.0, f64::NEG_INFINITY];
        let all_nan = [f64::NAN; 6];
        let huge = [1e308, -1e308, f64::MAX, 1.0, 2.0, 3.0];
        let limits = [1e300, -1e300, 0.0, 1e300, -1e300, 1.0];
        let tiny = [1e-320, 0.0, -1e-320, 1e-310, 0.0, 0.0];
        let near_constant = [1.0, 1.0 + 1e-15, 1.0, 1.0 - 1e-15, 1.0, 1.0];
        let charts = vec![
            Chart::new(
                "empty",
                "x",
                "y",
                vec![Series::solid("none", &empty, &empty)],
            ),
            Chart::new("no series", "x", "y", vec![]),
            Chart::default(),
            Chart::new(
                "single point",
                "x",
                "y",
                vec![Series::dashed("one", &one_x, &one_y)],
            ),
            Chart::new(
                "constant",
                "x",
                "y",
                vec![Series::solid("c", &t, &constant)],
            ),
            Chart::new("zeros", "x", "y", vec![Series::dashed("z", &t, &zeros)]),
            Chart::new("gaps", "x", "y", vec![Series::solid("g", &t, &gappy)]),
            Chart::new("all NaN", "x", "y", vec![Series::solid("n", &t, &all_nan)]),
            Chart::new("huge", "x", "y", vec![Series::solid("h", &t, &huge)]),
            Chart::new("limits", "x", "y", vec![Series::solid("l", &t, &limits)]),
            Chart::new(
                "limits path",
                "x",
                "y",
                vec![Series::solid("l", &limits, &t)],
            )
            .with_equal_aspect(),
            Chart::new("tiny", "x", "y", vec![Series::solid("t", &t, &tiny)]),
            Chart::new(
                "near constant",
                "x",
                "y",
                vec![Series::solid("n", &t, &near_constant)],
            ),
            Chart::new(
                "constant path",
                "x",
                "y",
                vec![Series::solid("p", &constant, &constant)],
            )
            .with_equal_aspect(),
            Chart::new(
                "empty path",
                "x",
                "y",
                vec![Series::solid("p", &empty, &empty)],
            )
            .with_equal_aspect(),
        ];
        write_figure(&tmp.0, "degenerate", &charts).expect("figure written");
        let (_, svg) = read_outputs(&tmp.0, "degenerate");
        assert!(svg.contains("no data"));

        let tiny_size = FigureOptions {
            width: 1,
            panel_height: 1,
        };
        write_figure_with(&tmp.0, "small", &charts[..3], &tiny_size).expect("figure written");
        read_outputs(&tmp.0, "small");
    }

    #[test]
    fn many_series_and_long_labels() {
        let tmp = TempDir::new("many");
        let (t, y) = sine(100, 0.01, 0.0);
        let labels: Vec<String> = (0..30)
            .map(|i| format!("series {i} with a rather long label <&> that needs shortening"))
            .collect();
        let series = labels.iter().map(|l| Series::solid(l, &t, &y)).collect();
        let chart = Chart::new("many", "t [s]", "y", series);
        write_figure(&tmp.0, "many", &[chart]).expect("figure written");
        let (_, svg) = read_outputs(&tmp.0, "many");
        assert!(svg.contains("more"));
        assert!(svg.contains("&lt;&amp;&gt;"));
    }

    #[test]
    fn invalid_requests_are_errors() {
        let tmp = TempDir::new("errors");
        let x = [0.0, 1.0];
        let y = [0.0];
        let chart = Chart::new("bad", "x", "y", vec![Series::solid("short", &x, &y)]);
        let err = write_figure(&tmp.0, "bad", &[chart]).unwrap_err();
        assert!(matches!(err, PlotError::LengthMismatch { .. }));
        assert!(err.to_string().contains("bad.png"));

        let err = write_figure(&tmp.0, "none", &[]).unwrap_err();
        assert!(matches!(err, PlotError::NoCharts { .. }));
        assert!(err.to_string().contains("none.png"));

        let err = write_figure_with(
            &tmp.0,
            "wide",
            &[Chart::default()],
            &FigureOptions {
                width: 100_000,
                panel_height: 300,
            },
        )
        .unwrap_err();
        assert!(matches!(err, PlotError::TooLarge { .. }));
        let many = vec![Chart::default(); 1000];
        let err = write_figure(&tmp.0, "tall", &many).unwrap_err();
        assert!(matches!(err, PlotError::TooLarge { .. }));
        assert!(err.to_string().contains("tall.png"));

        for stem in ["", ".", "..", "a/b", "a\\b"] {
            let err = write_figure(&tmp.0, stem, &[Chart::default()]).unwrap_err();
            assert!(matches!(err, PlotError::InvalidStem { .. }), "{stem:?}");
        }

        // A directory that cannot be created: a path below a regular file.
        std::fs::create_dir_all(&tmp.0).unwrap();
        let file = tmp.0.join("file");
        std::fs::write(&file, b"x").unwrap();
        let err = write_figure(&file.join("sub"), "f", &[Chart::default()]).unwrap_err();
        assert!(matches!(err, PlotError::CreateDir { .. }));
        assert!(err.to_string().contains("sub"));

        // Output paths that are taken by directories.
        std::fs::create_dir_all(tmp.0.join("taken.png")).unwrap();
        let err = write_figure(&tmp.0, "taken", &[Chart::default()]).unwrap_err();
        assert!(matches!(err, PlotError::Draw { .. }), "{err}");
        assert!(err.to_string().contains("taken.png"), "{err}");
        assert!(!err.to_string().contains('\n'), "{err}");
        std::fs::create_dir_all(tmp.0.join("svg_taken.svg")).unwrap();
        let err = write_figure(&tmp.0, "svg_taken", &[Chart::default()]).unwrap_err();
        assert!(matches!(err, PlotError::Write { .. }), "{err}");
        assert!(err.to_string().contains("svg_taken.svg"), "{err}");
    }

    #[test]
    fn min_max_decimation_keeps_peaks() {
        let n = 20_000;
        let mut points: Vec<(f64, f64)> = (0..n).map(|i| (i as f64, 0.0)).collect();
        points[7_777].1 = 5.0;
        points[12_345].1 = -3.0;
        let out = decimate(&points, 1.0, (1.0, 1.0));
        assert!(out.len() <= MAX_DRAWN_POINTS);
        assert!(out.contains(&(7_777.0, 5.0)));
        assert!(out.contains(&(12_345.0, -3.0)));
        assert_eq!(out.first(), points.first());
        assert_eq!(out.last(), points.last());
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn path_decimation_keeps_shape() {
        let n = 50_000;
        let points: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let s = i as f64 / n as f64 * std::f64::consts::TAU;
                (s.cos(), s.sin())
            })
            .collect();
        let out = decimate(&points, 1.0, (300.0, 300.0));
        assert!(out.len() <= MAX_DRAWN_POINTS);
        assert!(out.len() > 1000);
        assert_eq!(out.first(), points.first());
        assert_eq!(out.last(), points.last());
    }

    #[test]
    fn tick_labels() {
        let t = Ticks::new(0.0, 19.999, 10);
        assert_eq!(
            t.values,
            [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0]
        );
        assert_eq!(t.label(4.0), "4");
        let t = Ticks::new(2.85, 3.15, 4);
        let labels: Vec<String> = t.values.iter().map(|&v| t.label(v)).collect();
        assert_eq!(labels, ["2.9", "3.0", "3.1"]);
        let t = Ticks::new(-1.1, 1.1, 6);
        assert_eq!(t.label(0.5), "0.5");
        assert_eq!(t.label(-1e-17), "0.0");
        let t = Ticks::new(-2e-6, 2e-6, 6);
        assert_eq!(t.label(1e-6), "1e-6");
        let t = Ticks::new(-2e-6, 2e-6, 10);
        assert_eq!(t.label(1.5e-6), "1.5e-6");
        assert_eq!(t.label(-5e-7), "-5e-7");
        let t = Ticks::new(1e6, 3e6, 5);
        assert_eq!(t.label(2e6), "2.0e6");
        assert_eq!(t.label(2.5e6), "2.5e6");
        assert_eq!(padded(2.0, 2.0, 0.1), (1.9, 2.1));
        assert_eq!(padded(0.0, 0.0, 0.1), (-1.0, 1.0));
    }
}
