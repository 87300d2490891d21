//! Drawing a prepared figure onto a plotters backend: panels, mesh, curves, titles and legends.

use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::element::{Circle, DashedPathElement, PathElement, Rectangle, Text};
use plotters::prelude::{
    ChartBuilder, ChartContext, DashedLineSeries, DrawingArea, DrawingAreaErrorKind,
    DrawingBackend, LineSeries,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, ShapeStyle, WHITE};

use super::data::{PreparedChart, decimate, equalize};
use super::style::*;
use super::ticks::{TickAxis, Ticks, tick_budget};

/// Sizes shared by all panels of a figure, so their plot areas line up.
pub(super) struct Layout {
    pub(super) panel_height: u32,
    pub(super) legend_width: u32,
    pub(super) y_label_area: u32,
    pub(super) legend_label_width: u32,
}

impl Layout {
    pub(super) fn new(charts: &[PreparedChart<'_>], width: u32, panel_height: u32) -> Self {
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

type AreaResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws every panel of a figure, stacked from the top, on a white background.
pub(super) fn draw_figure<DB: DrawingBackend>(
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

/// One panel: title strip, plot with its mesh and curves, legend to the right.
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
    let plot_size = chart_builder()
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?
        .plotting_area()
        .dim_in_pixel();
    let axes = PanelAxes::new(chart, plot_size);
    let mut ctx = chart_builder().build_cartesian_2d(
        TickAxis::new(axes.x_range, &axes.x_ticks),
        TickAxis::new(axes.y_range, &axes.y_ticks),
    )?;
    draw_mesh(&mut ctx, chart, &axes)?;
    draw_curves(&mut ctx, chart, axes.pixels_per_unit(plot_size))?;
    draw_frame(&ctx, chart, &axes)?;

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

/// The plot context of one panel, on axes that draw their own ticks.
type PanelContext<'a, DB> = ChartContext<'a, DB, Cartesian2d<TickAxis, TickAxis>>;

/// The final ranges and ticks of a panel whose plot area is known.
struct PanelAxes {
    x_range: (f64, f64),
    y_range: (f64, f64),
    x_ticks: Ticks,
    y_ticks: Ticks,
}

impl PanelAxes {
    /// Ranges widened for an equal aspect if the chart asks for it, and as many ticks as fit.
    fn new(chart: &PreparedChart<'_>, (plot_w, plot_h): (u32, u32)) -> Self {
        let (x_range, y_range) = if chart.chart.equal_aspect {
            equalize(chart.x_range, chart.y_range, plot_w, plot_h)
        } else {
            (chart.x_range, chart.y_range)
        };
        let x_budget = tick_budget(plot_w, X_TICK_SPACING, 12);
        let y_budget = tick_budget(plot_h, Y_TICK_SPACING, 10);
        Self {
            x_range,
            y_range,
            x_ticks: Ticks::new(x_range.0, x_range.1, x_budget),
            y_ticks: Ticks::new(y_range.0, y_range.1, y_budget),
        }
    }

    /// Pixels per data unit on each axis of a plot area `plot_w × plot_h`.
    fn pixels_per_unit(&self, (plot_w, plot_h): (u32, u32)) -> (f64, f64) {
        (
            f64::from(plot_w.max(1)) / (self.x_range.1 - self.x_range.0),
            f64::from(plot_h.max(1)) / (self.y_range.1 - self.y_range.0),
        )
    }
}

/// Grid, tick labels and axis descriptions.
fn draw_mesh<DB: DrawingBackend>(
    ctx: &mut PanelContext<'_, DB>,
    chart: &PreparedChart<'_>,
    axes: &PanelAxes,
) -> AreaResult<DB> {
    let x_formatter = |v: &f64| axes.x_ticks.label(*v);
    let y_formatter = |v: &f64| axes.y_ticks.label(*v);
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
        .draw()
}

/// Every series' pieces: a dot for a single point, else a decimated solid or dashed line.
fn draw_curves<DB: DrawingBackend>(
    ctx: &mut PanelContext<'_, DB>,
    chart: &PreparedChart<'_>,
    pixels_per_unit: (f64, f64),
) -> AreaResult<DB> {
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
    Ok(())
}

/// The frame around the plot area, and "no data" in its middle when the chart has nothing to draw.
fn draw_frame<DB: DrawingBackend>(
    ctx: &PanelContext<'_, DB>,
    chart: &PreparedChart<'_>,
    axes: &PanelAxes,
) -> AreaResult<DB> {
    let (x_range, y_range) = (axes.x_range, axes.y_range);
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
    Ok(())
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
