//! Look of the figures: fonts, sizes in pixels, colours, and text measurement.

use std::sync::OnceLock;

use plotters::style::{FontStyle, IntoFont, RGBColor, TextStyle, register_font};

/// The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`).
pub(super) static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Font family name under which the bundled font is registered.
pub(super) const FONT_FAMILY: &str = "sans-serif";

// Typography and layout, in pixels.
pub(super) const TITLE_FONT: f64 = 24.0;
pub(super) const AXIS_DESC_FONT: f64 = 20.0;
pub(super) const TICK_FONT: f64 = 18.0;
pub(super) const LEGEND_FONT: f64 = 18.0;
pub(super) const PANEL_TOP_GAP: i32 = 10;
pub(super) const TITLE_STRIP: i32 = 30;
pub(super) const X_LABEL_AREA: u32 = 58;
pub(super) const MARGIN_TOP: u32 = 6;
pub(super) const MARGIN_BOTTOM: u32 = 6;
pub(super) const MARGIN_LEFT: u32 = 8;
pub(super) const MARGIN_RIGHT: u32 = 12;
pub(super) const LEGEND_SAMPLE: i32 = 34;
pub(super) const LEGEND_ROW: i32 = 24;
pub(super) const X_TICK_SPACING: u32 = 75;
pub(super) const Y_TICK_SPACING: u32 = 45;
pub(super) const LINE_WIDTH: u32 = 2;
pub(super) const DASH: u32 = 9;
pub(super) const DASH_GAP: u32 = 6;

/// Series colours, in order: a ten-colour qualitative palette whose first
/// two entries (blue, red) contrast strongly, for desired/actual pairs.
pub(super) const PALETTE: [RGBColor; 10] = [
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
pub(super) const GRID_COLOR: RGBColor = RGBColor(226, 226, 226);
pub(super) const FRAME_COLOR: RGBColor = RGBColor(90, 90, 90);
pub(super) const TEXT_COLOR: RGBColor = RGBColor(20, 20, 20);
pub(super) const MUTED_TEXT_COLOR: RGBColor = RGBColor(120, 120, 120);

/// Registers the bundled font once; returns whether it is available.
pub(super) fn register_bundled_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok())
}

pub(super) fn text_style(size: f64, color: RGBColor) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&color)
}

/// Width in pixels of `text` at the given font size.
pub(super) fn text_width(text: &str, size: f64) -> u32 {
    (FONT_FAMILY, size)
        .into_font()
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or_else(|_| (text.chars().count() as f64 * size * 0.6).ceil() as u32)
}

/// `text`, shortened with an ellipsis if it is wider than `width` pixels.
pub(super) fn fit_text(text: &str, width: u32) -> String {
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
