//! SVG line plots of the planned and simulated motions (end-effector x-y paths, joint rotations,
//! torques and zooms on the end of the motion), drawn with `plotters` from plain data.
//!
//! [`to_svg`] turns a [`Plot`] into a self-contained SVG document: a title, axes labelled by the
//! caller (with units, e.g. `"x (m)"`), tick labels, a faint grid, one line per series in its own
//! colour and dash pattern, and a legend naming every series. Non-finite points are skipped, empty
//! or degenerate data still gives a valid plot, explicit ranges clip the data (zooms), and very
//! long series are thinned to at most [`MAX_POINTS`] points per series while keeping their
//! extremes.
//!
//! Every data line is one `<polyline>` with `class="line sK"` (`K` the series index); a series
//! that leaves and re-enters an explicit range is drawn as one polyline per visible piece, and a
//! series of a single point as a dot (`<circle>`). Legend swatches are polylines with
//! `class="legend-swatch sK"`. The drawing is made on a canvas four times the size asked for
//! (its `viewBox`), so that coordinates have a quarter-pixel resolution, and shown at
//! `width` x `height`. Text is SVG `<text>` in the generic `sans-serif` family: no font is
//! loaded or embedded.

mod bars;
mod finish;
mod geometry;
mod heatmap;
mod legend;
mod ticks;

pub use bars::{Bars, bars_svg};
pub use heatmap::{HeatMap, heatmap_svg};

use finish::finish;
use geometry::{clip_polyline, equalize, extent, padded, simplify, thin};
use legend::draw_legend;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::fmt;
use ticks::TickFormat;

/// The default width of a plot, in pixels.
pub const DEFAULT_WIDTH: u32 = 800;
/// The default height of a plot, in pixels.
pub const DEFAULT_HEIGHT: u32 = 500;
/// The most points one series keeps in the SVG; longer series are thinned (extremes kept).
pub const MAX_POINTS: usize = 4000;
/// The smallest width and height [`to_svg`] accepts, in pixels.
pub const MIN_SIZE: (u32, u32) = (240, 160);
/// The largest magnitude of a coordinate drawn: larger values are skipped like non-finite ones
/// (the axes of wider ranges cannot be computed).
pub const MAX_MAGNITUDE: f64 = 1e300;
/// The largest width and height [`to_svg`] accepts, in pixels.
pub const MAX_SIZE: (u32, u32) = (10_000, 10_000);

/// One line of a plot: `y` against `x`, point by point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The legend text.
    pub label: String,
    /// The abscissae (same length as `y`).
    pub x: Vec<f64>,
    /// The ordinates (same length as `x`).
    pub y: Vec<f64>,
    /// The colour and dash to draw it in, as a series index; `None`: its own index. A series
    /// keeps its style across plots that show only some of the series.
    pub style: Option<usize>,
}

impl Series {
    /// A series from its label and coordinates.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            style: None,
        }
    }

    /// Draws the series in the style of series `index`.
    pub fn with_style(mut self, index: usize) -> Self {
        self.style = Some(index);
        self
    }
}

/// A line plot: labelled axes and one or more series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plot {
    /// The title drawn above the plot (may be empty).
    pub title: String,
    /// The x axis label, with its unit, e.g. `"t (s)"`.
    pub x_label: String,
    /// The y axis label, with its unit, e.g. `"q2 (deg)"`.
    pub y_label: String,
    /// The lines, drawn in order (the first one below the others).
    pub series: Vec<Series>,
    /// One data unit is as long on both axes (for x-y paths in metres).
    pub equal_aspect: bool,
    /// The x range shown, `(min, max)`; `None` fits the data. Data outside is clipped.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown, `(min, max)`; `None` fits the data. Data outside is clipped.
    pub y_range: Option<(f64, f64)>,
}

impl Plot {
    /// An empty plot with its title and axis labels, ranges fitted to the data.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Plot::default()
        }
    }

    /// Adds a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Shows one data unit as long on both axes (for x-y paths).
    pub fn with_equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Shows only `x_range` and/or `y_range` (a zoom); `None` fits that axis to the visible data.
    pub fn with_ranges(mut self, x_range: Option<(f64, f64)>, y_range: Option<(f64, f64)>) -> Self {
        self.x_range = x_range;
        self.y_range = y_range;
        self
    }
}

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// A series has different numbers of x and y values.
    #[error("series {series:?} has {x} x values but {y} y values")]
    LengthMismatch {
        /// The series' label.
        series: String,
        /// The number of x values.
        x: usize,
        /// The number of y values.
        y: usize,
    },
    /// An explicit range is not increasing or has a bound beyond [`MAX_MAGNITUDE`].
    #[error(
        "the {axis} range ({}, {}) must be increasing and within ±{MAX_MAGNITUDE:e}",
        range.0,
        range.1
    )]
    InvalidRange {
        /// `'x'` or `'y'`.
        axis: char,
        /// The range given.
        range: (f64, f64),
    },
    /// The picture is smaller than [`MIN_SIZE`] or larger than [`MAX_SIZE`].
    #[error(
        "a plot of {width}x{height} pixels is outside {}x{} to {}x{}",
        MIN_SIZE.0,
        MIN_SIZE.1,
        MAX_SIZE.0,
        MAX_SIZE.1
    )]
    Size {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// A heat map's values do not fill its grid.
    #[error("a heat map of {columns} x {rows} cells has {values} values")]
    GridMismatch {
        /// Cells along x.
        columns: usize,
        /// Cells along y.
        rows: usize,
        /// Values given.
        values: usize,
    },
    /// The drawing back end failed.
    #[error("drawing the plot failed: {0}")]
    Draw(String),
}

/// A point in data coordinates.
type Pt = (f64, f64);

/// A series ready to draw: its visible pieces, thinned, and why it may have none.
struct Prepared {
    label: String,
    /// The style index ([`style_of`]).
    style: usize,
    pieces: Vec<Vec<Pt>>,
    /// It had no finite point at all.
    empty: bool,
}

/// The line colours, in series order (colour-blind-friendly, none of them the black of the axes).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4), // blue
    RGBColor(0xd6, 0x27, 0x28), // red
    RGBColor(0x2c, 0xa0, 0x2c), // green
    RGBColor(0xff, 0x7f, 0x0e), // orange
    RGBColor(0x94, 0x67, 0xbd), // purple
    RGBColor(0x8c, 0x56, 0x4b), // brown
    RGBColor(0xe3, 0x77, 0xc2), // pink
    RGBColor(0x17, 0xbe, 0xcf), // cyan
];

/// The dash patterns (lengths in pixels, empty for solid), in series order.
const DASHES: [&[u32]; 4] = [&[], &[9, 5], &[2, 4], &[12, 4, 3, 4]];

/// The SVG is drawn on a canvas `K` times the size asked for and scaled down by its `viewBox`:
/// `plotters` writes integer coordinates, and a quarter of a pixel keeps curves smooth.
const K: u32 = 4;
/// The stroke width of data lines in pixels (grid, axes and ticks are 1, legend swatches 3).
const LINE_WIDTH: u32 = 2;
const SWATCH_WIDTH: u32 = 3;
/// The smallest distance in pixels between consecutive points drawn.
const MIN_STEP_PX: f64 = 0.75;

const MARGIN: u32 = 14;
/// Room between the left edge and the rotated y label.
const LEFT_PAD: u32 = 6;
/// Room above and below the title.
const TITLE_PAD: u32 = 8;
const TITLE_GAP: u32 = 4;
const TITLE_PX: f64 = 20.0;
const TICK_PX: f64 = 15.0;
const DESC_PX: f64 = 17.0;
const LEGEND_PX: f64 = 15.0;
const X_LABEL_AREA: u32 = 52;
const TICK_MARK: u32 = 5;

/// The colour and dash of series `i` (unique pairs for the first 32 series).
fn style_of(i: usize) -> (RGBColor, &'static [u32]) {
    (
        PALETTE[i % PALETTE.len()],
        DASHES[(i + i / PALETTE.len()) % DASHES.len()],
    )
}

/// The size that `plotters` writes into the SVG for a font of `size`.
fn font_px(size: f64) -> f64 {
    size / 1.24
}

/// A generous estimate of the width of `text` in a sans-serif font of `size`.
fn text_width(text: &str, size: f64) -> f64 {
    0.6 * font_px(size) * text.chars().count() as f64
}

/// A font of `size` pixels on the canvas.
fn font(size: f64) -> (&'static str, f64) {
    ("sans-serif", size * K as f64)
}

/// The chart of a line plot: data coordinates on the canvas.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// A titled drawing area of the canvas.
type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
/// An x or y range, `(min, max)`.
type Span = (f64, f64);

/// Draws `plot` as an SVG document of `width` x `height` pixels.
///
/// Non-finite points (and those beyond [`MAX_MAGNITUDE`]) are skipped; empty series are listed in
/// the legend as "(no data)"; a series without points in an explicit range as "(outside range)".
/// Degenerate ranges (all values equal, a single point, no data) are widened so that the plot is
/// always drawable.
pub fn to_svg(plot: &Plot, width: u32, height: u32) -> Result<String, PlotError> {
    check_size(width, height)?;
    let x_given = check_range('x', plot.x_range)?;
    let y_given = check_range('y', plot.y_range)?;
    let window = (
        x_given.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
        y_given.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
    );
    let mut prepared = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| prepare(s, i, window))
        .collect::<Result<Vec<_>, _>>()?;
    let visible = || prepared.iter().flat_map(|s| s.pieces.iter().flatten());
    let x_fit = x_given.unwrap_or_else(|| padded(extent(visible().map(|p| p.0))));
    let y_fit = y_given.unwrap_or_else(|| padded(extent(visible().map(|p| p.1))));

    let mut svg = String::new();
    let styles = {
        let root = SVGBackend::with_string(&mut svg, (width * K, height * K)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let area = titled(&root, &plot.title)?;
        let ny = y_label_count(area.dim_in_pixel().1 / K);
        let (xr, yr) = settle_ranges(plot, &area, (x_fit, y_fit), ny);
        let mut chart = ChartBuilder::on(&area)
            .margin_left(LEFT_PAD * K)
            .margin_right(2 * MARGIN * K)
            .margin_bottom(MARGIN * K)
            .x_label_area_size(X_LABEL_AREA * K)
            .y_label_area_size(y_area_width(yr, ny))
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(draw_err)?;
        draw_mesh(&mut chart, plot, (xr, yr), ny)?;
        let mut styles = draw_lines(&mut chart, &mut prepared, (xr, yr))?;
        styles.extend(draw_frame_and_legend(&chart, &prepared)?);
        root.present().map_err(draw_err)?;
        styles
    };
    Ok(finish(&svg, (width, height), &styles))
}

/// A series' visible pieces in `window`, thinned to [`MAX_POINTS`] in all.
fn prepare(s: &Series, index: usize, window: (Span, Span)) -> Result<Prepared, PlotError> {
    if s.x.len() != s.y.len() {
        return Err(PlotError::LengthMismatch {
            series: s.label.clone(),
            x: s.x.len(),
            y: s.y.len(),
        });
    }
    let points: Vec<Pt> =
        s.x.iter()
            .zip(&s.y)
            .map(|(&x, &y)| (x, y))
            .filter(|p| p.0.abs() <= MAX_MAGNITUDE && p.1.abs() <= MAX_MAGNITUDE)
            .collect();
    let pieces = clip_polyline(&points, window);
    let total: usize = pieces.iter().map(Vec::len).sum();
    let pieces = if total > MAX_POINTS {
        pieces
            .iter()
            .map(|p| thin(p, (MAX_POINTS * p.len()).div_ceil(total)))
            .collect()
    } else {
        pieces
    };
    Ok(Prepared {
        label: s.label.clone(),
        style: s.style.unwrap_or(index),
        pieces,
        empty: points.is_empty(),
    })
}

/// The canvas below the title (or below a margin where there is none).
fn titled<'b>(root: &Area<'b>, title: &str) -> Result<Area<'b>, PlotError> {
    if title.trim().is_empty() {
        return Ok(root.margin(MARGIN * K, 0, 0, 0));
    }
    Ok(root
        .margin(TITLE_PAD * K, 0, 0, 0)
        .titled(title, font(TITLE_PX).into_font().color(&BLACK))
        .map_err(draw_err)?
        .margin(TITLE_GAP * K, 0, 0, 0))
}

/// The width of the left label area: the widest y tick label and the rotated y label.
fn y_area_width(y: Span, ny: usize) -> u32 {
    let ticks = RangedCoordf64::from(y.0..y.1).key_points(BoldPoints(ny));
    let fmt = TickFormat::new(&ticks);
    let widest = ticks
        .iter()
        .map(|v| text_width(&fmt.format(*v), TICK_PX))
        .fold(0.0, f64::max);
    (widest + font_px(DESC_PX) * 1.3 + 18.0).ceil() as u32 * K
}

/// The ranges shown. With equal aspect the left label area's width and the ranges depend on each
/// other: two passes settle them.
fn settle_ranges(plot: &Plot, area: &Area<'_>, fit: (Span, Span), ny: usize) -> (Span, Span) {
    if !plot.equal_aspect {
        return fit;
    }
    let (aw, ah) = area.dim_in_pixel();
    let mut ranges = fit;
    for _ in 0..2 {
        let y_area = y_area_width(ranges.1, ny);
        let pw = aw
            .saturating_sub(y_area + (LEFT_PAD + 2 * MARGIN) * K)
            .max(1) as f64;
        let ph = ah.saturating_sub((X_LABEL_AREA + MARGIN) * K).max(1) as f64;
        ranges = equalize(fit.0, fit.1, pw, ph);
    }
    ranges
}

/// Axes, ticks, tick labels, axis labels and the grid.
fn draw_mesh(
    chart: &mut Chart<'_, '_>,
    plot: &Plot,
    (xr, yr): (Span, Span),
    ny: usize,
) -> Result<(), PlotError> {
    let (pw, _) = chart.plotting_area().dim_in_pixel();
    let nx = ((pw / K) as f64 / 90.0).clamp(3.0, 12.0) as usize;
    let x_fmt = TickFormat::new(&RangedCoordf64::from(xr.0..xr.1).key_points(BoldPoints(nx)));
    let y_fmt = TickFormat::new(&RangedCoordf64::from(yr.0..yr.1).key_points(BoldPoints(ny)));
    let fx = |v: &f64| x_fmt.format(*v);
    let fy = |v: &f64| y_fmt.format(*v);
    chart
        .configure_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.12).stroke_width(K))
        .axis_style(BLACK.stroke_width(K))
        .set_all_tick_mark_size(TICK_MARK * K)
        .label_style(font(TICK_PX))
        .axis_desc_style(font(DESC_PX))
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .draw()
        .map_err(draw_err)
}

/// The data: one polyline per visible piece (a dot for a piece of one point), simplified to
/// about a pixel. Returns the class and dash of each polyline drawn, in order.
fn draw_lines(
    chart: &mut Chart<'_, '_>,
    prepared: &mut [Prepared],
    (xr, yr): (Span, Span),
) -> Result<Vec<(String, &'static [u32])>, PlotError> {
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    // Points closer than a pixel add nothing but bytes.
    let scale = (pw as f64 / (xr.1 - xr.0), ph as f64 / (yr.1 - yr.0));
    let mut styles = Vec::new();
    for s in prepared.iter_mut() {
        let (color, dash) = style_of(s.style);
        for piece in &mut s.pieces {
            *piece = simplify(piece, scale, MIN_STEP_PX * K as f64);
            if piece.len() == 1 {
                let dot = Circle::new(piece[0], 3 * K, color.filled());
                chart.draw_series(std::iter::once(dot)).map_err(draw_err)?;
            } else {
                let line =
                    LineSeries::new(piece.iter().copied(), color.stroke_width(LINE_WIDTH * K));
                chart.draw_series(line).map_err(draw_err)?;
                styles.push((format!("line s{}", s.style), dash));
            }
        }
    }
    Ok(styles)
}

/// The frame around the plotting area and the legend, in the corner with the least data. Returns
/// the class and dash of each legend swatch.
fn draw_frame_and_legend(
    chart: &Chart<'_, '_>,
    prepared: &[Prepared],
) -> Result<Vec<(String, &'static [u32])>, PlotError> {
    let pixels = chart.plotting_area().strip_coord_spec();
    let (pw, ph) = pixels.dim_in_pixel();
    let (fw, fh) = (pw as i32 - 1, ph as i32 - 1);
    let frame = vec![(0, 0), (fw, 0), (fw, fh), (0, fh), (0, 0)];
    pixels
        .draw(&PathElement::new(frame, BLACK.mix(0.6).stroke_width(K)))
        .map_err(draw_err)?;
    if prepared.is_empty() {
        return Ok(Vec::new());
    }
    let entries: Vec<(String, usize)> = prepared
        .iter()
        .map(|s| {
            let label = match (s.empty, s.pieces.is_empty()) {
                (true, _) => format!("{} (no data)", s.label),
                (false, true) => format!("{} (outside range)", s.label),
                _ => s.label.clone(),
            };
            (label, s.style)
        })
        .collect();
    // The canvas points the lines pass through, every pixel or so along each segment.
    let (ox, oy) = pixels.get_base_pixel();
    let mut occupied: Vec<(i32, i32)> = Vec::new();
    for piece in prepared.iter().flat_map(|s| &s.pieces) {
        let px: Vec<(i32, i32)> = piece.iter().map(|p| chart.backend_coord(p)).collect();
        occupied.extend(px.first().map(|&(x, y)| (x - ox, y - oy)));
        for w in px.windows(2) {
            let (dx, dy) = ((w[1].0 - w[0].0) as f64, (w[1].1 - w[0].1) as f64);
            let steps = (dx.hypot(dy) / (2 * K) as f64).ceil().clamp(1.0, 4096.0) as i32;
            occupied.extend((1..=steps).map(|k| {
                let f = k as f64 / steps as f64;
                (
                    (w[0].0 as f64 + f * dx) as i32 - ox,
                    (w[0].1 as f64 + f * dy) as i32 - oy,
                )
            }));
        }
    }
    draw_legend(&pixels, (pw as i32, ph as i32), &entries, &occupied)?;
    Ok(prepared
        .iter()
        .map(|s| (format!("legend-swatch s{}", s.style), style_of(s.style).1))
        .collect())
}

fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
    if !(MIN_SIZE.0..=MAX_SIZE.0).contains(&width) || !(MIN_SIZE.1..=MAX_SIZE.1).contains(&height) {
        return Err(PlotError::Size { width, height });
    }
    Ok(())
}

fn draw_err<E: fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

fn check_range(axis: char, range: Option<(f64, f64)>) -> Result<Option<(f64, f64)>, PlotError> {
    match range {
        Some((lo, hi)) if !(lo.abs() <= MAX_MAGNITUDE && hi.abs() <= MAX_MAGNITUDE && lo < hi) => {
            Err(PlotError::InvalidRange {
                axis,
                range: (lo, hi),
            })
        }
        r => Ok(r),
    }
}

fn y_label_count(area_height: u32) -> usize {
    ((area_height as f64) / 55.0).clamp(3.0, 10.0) as usize
}

#[cfg(test)]
mod tests;
