//! Axis ticks: "nice" positions, their labels, and a plotters axis that draws them.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// Tick positions of one axis: multiples of a "nice" step (1, 2 or 5
/// times a power of ten), and how to print them.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Ticks {
    pub(super) values: Vec<f64>,
    /// Decimal exponent of the step.
    pub(super) exponent: i32,
    pub(super) scientific: bool,
}

impl Ticks {
    /// At most `max_ticks` (at least 2) ticks inside `[lo, hi]`; `lo < hi`.
    pub(super) fn new(lo: f64, hi: f64, max_ticks: usize) -> Self {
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
    pub(super) fn label(&self, value: f64) -> String {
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

    pub(super) fn decimals(&self) -> usize {
        usize::try_from(-self.exponent).unwrap_or(0)
    }
}

/// A linear `f64` axis whose grid lines and labels sit at given ticks.
pub(super) struct TickAxis {
    pub(super) inner: RangedCoordf64,
    pub(super) ticks: Vec<f64>,
}

impl TickAxis {
    pub(super) fn new((lo, hi): (f64, f64), ticks: &Ticks) -> Self {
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
pub(super) fn tick_budget(pixels: u32, spacing: u32, max: u32) -> usize {
    (pixels / spacing).clamp(2, max) as usize
}
