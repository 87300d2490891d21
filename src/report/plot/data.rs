//! The data of a chart made drawable: finite pieces, padded axis ranges, decimated curves.

use super::Chart;
use super::Series;
use plotters::style::RGBColor;

use super::style::PALETTE;

/// Largest number of points drawn for one series (after decimation).
pub(super) const MAX_DRAWN_POINTS: usize = 4000;

/// Values whose magnitude exceeds this are treated like non-finite values.
pub(super) const MAX_MAGNITUDE: f64 = 1e300;

/// Axis ranges whose magnitude is below this are treated as exactly zero.
pub(super) const MIN_MAGNITUDE: f64 = 1e-100;

/// A series reduced to its drawable pieces: maximal runs of finite points.
pub(super) struct PreparedSeries<'a> {
    pub(super) label: &'a str,
    pub(super) dashed: bool,
    pub(super) color: RGBColor,
    pub(super) pieces: Vec<Vec<(f64, f64)>>,
}

impl<'a> PreparedSeries<'a> {
    pub(super) fn new(series: &Series<'a>, index: usize) -> Self {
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

    pub(super) fn point_count(&self) -> usize {
        self.pieces.iter().map(Vec::len).sum()
    }

    /// Whether the series consists of isolated points only (drawn as dots).
    pub(super) fn only_dots(&self) -> bool {
        !self.pieces.is_empty() && self.pieces.iter().all(|p| p.len() == 1)
    }
}

fn usable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_MAGNITUDE
}

/// A chart with its data cleaned and its axis ranges computed.
pub(super) struct PreparedChart<'a> {
    pub(super) chart: &'a Chart<'a>,
    pub(super) series: Vec<PreparedSeries<'a>>,
    pub(super) x_range: (f64, f64),
    pub(super) y_range: (f64, f64),
    pub(super) has_data: bool,
}

impl<'a> PreparedChart<'a> {
    pub(super) fn new(chart: &'a Chart<'a>) -> Self {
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
pub(super) fn padded(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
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
pub(super) fn equalize(
    x: (f64, f64),
    y: (f64, f64),
    width: u32,
    height: u32,
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(width.max(1)), f64::from(height.max(1)));
    let per_pixel = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let grow = |r: (f64, f64), pixels: f64| {
        let centre = 0.5 * (r.0 + r.1);
        let half = 0.5 * per_pixel * pixels;
        (centre - half, centre + half)
    };
    (grow(x, w), grow(y, h))
}

/// Reduces a piece of a curve to at most about [`MAX_DRAWN_POINTS`] points
/// in total for its series (`share` is this piece's fraction of the series),
/// without visible change: a piece whose x values are monotonic keeps the
/// minimum and maximum of every bucket of consecutive points, any other
/// piece (a path) drops points closer than half a pixel to the last kept one.
pub(super) fn decimate(
    points: &[(f64, f64)],
    share: f64,
    pixels_per_unit: (f64, f64),
) -> Vec<(f64, f64)> {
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
