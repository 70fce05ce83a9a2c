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

use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt;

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
}

impl Series {
    /// A series from its label and coordinates.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
        }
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
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// A series has different numbers of x and y values.
    LengthMismatch {
        /// The series' label.
        series: String,
        /// The number of x values.
        x: usize,
        /// The number of y values.
        y: usize,
    },
    /// An explicit range is not increasing or has a bound beyond [`MAX_MAGNITUDE`].
    InvalidRange {
        /// `'x'` or `'y'`.
        axis: char,
        /// The range given.
        range: (f64, f64),
    },
    /// The picture is smaller than [`MIN_SIZE`] or larger than [`MAX_SIZE`].
    Size {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// The drawing back end failed.
    Draw(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::LengthMismatch { series, x, y } => {
                write!(f, "series {series:?} has {x} x values but {y} y values")
            }
            PlotError::InvalidRange { axis, range } => {
                write!(
                    f,
                    "the {axis} range ({}, {}) must be increasing and within ±{MAX_MAGNITUDE:e}",
                    range.0, range.1
                )
            }
            PlotError::Size { width, height } => write!(
                f,
                "a plot of {width}x{height} pixels is outside {}x{} to {}x{}",
                MIN_SIZE.0, MIN_SIZE.1, MAX_SIZE.0, MAX_SIZE.1
            ),
            PlotError::Draw(e) => write!(f, "drawing the plot failed: {e}"),
        }
    }
}

impl std::error::Error for PlotError {}

/// A point in data coordinates.
type Pt = (f64, f64);

/// A series ready to draw: its visible pieces, thinned, and why it may have none.
struct Prepared {
    label: String,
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

/// Draws `plot` as an SVG document of `width` x `height` pixels.
///
/// Non-finite points (and those beyond [`MAX_MAGNITUDE`]) are skipped; empty series are listed in the legend as "(no data)"; a
/// series without points in an explicit range as "(outside range)". Degenerate ranges (all
/// values equal, a single point, no data) are widened so that the plot is always drawable.
pub fn to_svg(plot: &Plot, width: u32, height: u32) -> Result<String, PlotError> {
    if !(MIN_SIZE.0..=MAX_SIZE.0).contains(&width) || !(MIN_SIZE.1..=MAX_SIZE.1).contains(&height) {
        return Err(PlotError::Size { width, height });
    }
    let x_given = check_range('x', plot.x_range)?;
    let y_given = check_range('y', plot.y_range)?;
    let window = (
        x_given.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
        y_given.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
    );

    let mut prepared = Vec::with_capacity(plot.series.len());
    for s in &plot.series {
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
        prepared.push(Prepared {
            label: s.label.clone(),
            pieces,
            empty: points.is_empty(),
        });
    }

    let visible = || prepared.iter().flat_map(|s| s.pieces.iter().flatten());
    let x_fit = x_given.unwrap_or_else(|| padded(extent(visible().map(|p| p.0))));
    let y_fit = y_given.unwrap_or_else(|| padded(extent(visible().map(|p| p.1))));

    let mut svg = String::new();
    let dashes = {
        let root = SVGBackend::with_string(&mut svg, (width * K, height * K)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let area = if plot.title.trim().is_empty() {
            root.margin(MARGIN * K, 0, 0, 0)
        } else {
            root.margin(TITLE_PAD * K, 0, 0, 0)
                .titled(&plot.title, font(TITLE_PX).into_font().color(&BLACK))
                .map_err(draw_err)?
                .margin(TITLE_GAP * K, 0, 0, 0)
        };
        let (aw, ah) = area.dim_in_pixel();

        // The left label area holds the y tick labels and the rotated y label; its width and, for
        // equal aspect, the ranges depend on each other: settle them in two passes.
        let ny = y_label_count(ah / K);
        let mut ranges = (x_fit, y_fit);
        let mut y_area = 0u32;
        for _ in 0..2 {
            let ticks = RangedCoordf64::from(ranges.1.0..ranges.1.1).key_points(BoldPoints(ny));
            let fmt = TickFormat::new(&ticks);
            let widest = ticks
                .iter()
                .map(|v| text_width(&fmt.format(*v), TICK_PX))
                .fold(0.0, f64::max);
            y_area = (widest + font_px(DESC_PX) * 1.3 + 18.0).ceil() as u32 * K;
            if plot.equal_aspect {
                let pw = aw
                    .saturating_sub(y_area + (LEFT_PAD + 2 * MARGIN) * K)
                    .max(1) as f64;
                let ph = ah.saturating_sub((X_LABEL_AREA + MARGIN) * K).max(1) as f64;
                ranges = equalize(x_fit, y_fit, pw, ph);
            }
        }
        let (xr, yr) = ranges;

        let mut chart = ChartBuilder::on(&area)
            .margin_left(LEFT_PAD * K)
            .margin_right(2 * MARGIN * K)
            .margin_bottom(MARGIN * K)
            .x_label_area_size(X_LABEL_AREA * K)
            .y_label_area_size(y_area)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(draw_err)?;
        let (pw, ph) = chart.plotting_area().dim_in_pixel();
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
            .map_err(draw_err)?;

        // Points closer than a pixel add nothing but bytes.
        let scale = (pw as f64 / (xr.1 - xr.0), ph as f64 / (yr.1 - yr.0));
        for s in &mut prepared {
            for piece in &mut s.pieces {
                *piece = simplify(piece, scale, MIN_STEP_PX * K as f64);
            }
        }

        let mut dashes = Vec::new();
        for (i, s) in prepared.iter().enumerate() {
            let (color, dash) = style_of(i);
            for piece in &s.pieces {
                if piece.len() == 1 {
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            piece[0],
                            3 * K,
                            color.filled(),
                        )))
                        .map_err(draw_err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(
                            piece.iter().copied(),
                            color.stroke_width(LINE_WIDTH * K),
                        ))
                        .map_err(draw_err)?;
                    dashes.push((format!("line s{i}"), dash));
                }
            }
        }

        // The frame around the plotting area.
        let pixels = chart.plotting_area().strip_coord_spec();
        let (fw, fh) = (pw as i32 - 1, ph as i32 - 1);
        let frame = vec![(0, 0), (fw, 0), (fw, fh), (0, fh), (0, 0)];
        pixels
            .draw(&PathElement::new(frame, BLACK.mix(0.6).stroke_width(K)))
            .map_err(draw_err)?;

        if !prepared.is_empty() {
            let entries: Vec<String> = prepared
                .iter()
                .map(|s| match (s.empty, s.pieces.is_empty()) {
                    (true, _) => format!("{} (no data)", s.label),
                    (false, true) => format!("{} (outside range)", s.label),
                    _ => s.label.clone(),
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
            for i in 0..prepared.len() {
                dashes.push((format!("legend-swatch s{i}"), style_of(i).1));
            }
        }
        root.present().map_err(draw_err)?;
        dashes
    };
    Ok(finish(&svg, (width, height), &dashes))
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

/// The smallest and largest of `values`, `None` for none.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A data extent with a 4 % margin each side; a degenerate one widened around its value.
fn padded(extent: Option<(f64, f64)>) -> (f64, f64) {
    let Some((lo, hi)) = extent else {
        return (0.0, 1.0);
    };
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-10 * scale || span <= f64::MIN_POSITIVE {
        let c = 0.5 * (lo + hi);
        let half = if scale > 0.0 { 0.05 * scale } else { 1.0 };
        return (c - half, c + half);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

/// Widens one of the ranges about its centre so that a data unit has the same length in pixels
/// on both axes of a `pw` x `ph` plotting area.
fn equalize(x: (f64, f64), y: (f64, f64), pw: f64, ph: f64) -> ((f64, f64), (f64, f64)) {
    let per_px = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let widen = |r: (f64, f64), px: f64| {
        let (c, half) = (0.5 * (r.0 + r.1), 0.5 * per_px * px);
        (
            c - half.max(0.5 * (r.1 - r.0)),
            c + half.max(0.5 * (r.1 - r.0)),
        )
    };
    (widen(x, pw), widen(y, ph))
}

/// Clips a polyline to `window` (bounds may be infinite): the visible pieces, in order. A single
/// point is one piece of one point if it is inside.
fn clip_polyline(points: &[Pt], window: ((f64, f64), (f64, f64))) -> Vec<Vec<Pt>> {
    let inside =
        |p: Pt| p.0 >= window.0.0 && p.0 <= window.0.1 && p.1 >= window.1.0 && p.1 <= window.1.1;
    let mut pieces = Vec::new();
    if points.len() == 1 {
        if inside(points[0]) {
            pieces.push(vec![points[0]]);
        }
        return pieces;
    }
    let mut current: Vec<Pt> = Vec::new();
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], window) {
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
            Some((a, b, a_cut, b_cut)) => {
                if a_cut || current.is_empty() {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
                if b_cut {
                    pieces.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// Liang-Barsky clipping of the segment `a`-`b`: the visible part and whether each end was cut.
fn clip_segment(a: Pt, b: Pt, window: ((f64, f64), (f64, f64))) -> Option<(Pt, Pt, bool, bool)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - window.0.0),
        (dx, window.0.1 - a.0),
        (-dy, a.1 - window.1.0),
        (dy, window.1.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    let pa = if t0 > 0.0 { at(t0) } else { a };
    let pb = if t1 < 1.0 { at(t1) } else { b };
    Some((pa, pb, t0 > 0.0, t1 < 1.0))
}

/// Thins a polyline to about `budget` points: in each of `budget / 4` buckets of consecutive
/// points it keeps those with the smallest and largest x and y, in their order, so that the
/// envelope of oscillations and the turning points of paths survive. Ends are kept.
fn thin(points: &[Pt], budget: usize) -> Vec<Pt> {
    let buckets = (budget / 4).max(1);
    if points.len() <= budget.max(4) {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * buckets + 2);
    out.push(points[0]);
    let n = points.len();
    for b in 0..buckets {
        let (s, e) = (b * n / buckets, ((b + 1) * n / buckets).min(n));
        if s >= e {
            continue;
        }
        let chunk = &points[s..e];
        let arg = |key: &dyn Fn(&Pt) -> f64, max: bool| {
            let mut best = 0;
            for (i, p) in chunk.iter().enumerate() {
                let (k, kb) = (key(p), key(&chunk[best]));
                if (max && k > kb) || (!max && k < kb) {
                    best = i;
                }
            }
            best
        };
        let mut idx = [
            arg(&|p| p.0, false),
            arg(&|p| p.0, true),
            arg(&|p| p.1, false),
            arg(&|p| p.1, true),
        ];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last && s + i != 0 && s + i != n - 1 {
                out.push(chunk[i]);
            }
            last = i;
        }
    }
    out.push(points[n - 1]);
    out
}

/// Drops every point closer than `min_px` pixels (at `scale` pixels per data unit on x and y) to
/// the last point kept; the ends are kept. Lines move by less than `min_px` from where the data
/// put them, and spikes survive since a point far from its predecessor is always kept.
fn simplify(points: &[Pt], scale: (f64, f64), min_px: f64) -> Vec<Pt> {
    let Some((&first, rest)) = points.split_first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut last = first;
    for (i, &p) in rest.iter().enumerate() {
        let far = ((p.0 - last.0) * scale.0).hypot((p.1 - last.1) * scale.1) >= min_px;
        if far || i + 1 == rest.len() {
            out.push(p);
            last = p;
        }
    }
    out
}

/// How tick values are written: fixed decimals, or scientific for very large or small values.
struct TickFormat {
    decimals: usize,
    scientific: bool,
    step: f64,
}

impl TickFormat {
    fn new(ticks: &[f64]) -> Self {
        let step = ticks
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            1.0
        };
        let big = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scientific = big >= 1e6 || (big > 0.0 && big < 1e-3);
        let exact = |d: usize| {
            ticks.iter().all(|&v| {
                let s = if scientific {
                    format!("{v:.d$e}")
                } else {
                    format!("{v:.d$}")
                };
                s.parse::<f64>().is_ok_and(|r| (r - v).abs() <= 1e-6 * step)
            })
        };
        let decimals = (0..=15).find(|&d| exact(d)).unwrap_or(15);
        TickFormat {
            decimals,
            scientific,
            step,
        }
    }

    fn format(&self, v: f64) -> String {
        let v = if v.abs() < 1e-9 * self.step { 0.0 } else { v };
        let d = self.decimals;
        if self.scientific && v != 0.0 {
            format!("{v:.d$e}")
        } else {
            format!("{v:.d$}")
        }
    }
}

/// Draws the legend in the corner of the plotting area (`size`, canvas coordinates from its top
/// left) that covers the fewest of the `occupied` points.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    size: (i32, i32),
    entries: &[String],
    occupied: &[(i32, i32)],
) -> Result<(), PlotError> {
    let k = K as i32;
    let (swatch, pad, inset, clearance) = (30 * k, 8 * k, 10 * k, 6 * k);
    let row = (font_px(LEGEND_PX) * 1.45).ceil() as i32 * k;
    let text_w = entries
        .iter()
        .map(|e| text_width(e, LEGEND_PX))
        .fold(0.0, f64::max)
        .ceil() as i32
        * k;
    let (w, h) = (
        pad * 3 + swatch + text_w,
        pad * 2 + row * entries.len() as i32,
    );
    let corners = [
        (size.0 - w - inset, inset),              // upper right
        (inset, inset),                           // upper left
        (size.0 - w - inset, size.1 - h - inset), // lower right
        (inset, size.1 - h - inset),              // lower left
    ];
    let covered = |(x0, y0): (i32, i32)| {
        let (x1, y1) = (x0 + w + clearance, y0 + h + clearance);
        let (x0, y0) = (x0 - clearance, y0 - clearance);
        occupied
            .iter()
            .filter(|&&(x, y)| x >= x0 && x <= x1 && y >= y0 && y <= y1)
            .count()
    };
    let (x0, y0) = corners
        .iter()
        .copied()
        .min_by_key(|&c| covered(c))
        .unwrap_or(corners[0]);
    let rect = [(x0, y0), (x0 + w, y0 + h)];
    area.draw(&Rectangle::new(rect, WHITE.mix(0.9).filled()))
        .map_err(draw_err)?;
    area.draw(&Rectangle::new(rect, BLACK.mix(0.5).stroke_width(K)))
        .map_err(draw_err)?;
    let text = font(LEGEND_PX)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, e) in entries.iter().enumerate() {
        let yc = y0 + pad + row * i as i32 + row / 2;
        let (color, _) = style_of(i);
        let line = vec![(x0 + pad, yc), (x0 + pad + swatch, yc)];
        area.draw(&PathElement::new(
            line,
            color.stroke_width(SWATCH_WIDTH * K),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(
            e.as_str(),
            (x0 + 2 * pad + swatch, yc),
            text.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

/// Scales the canvas down to `size` pixels and gives the data lines and legend swatches (the
/// polylines of their stroke widths, in drawing order) their class and dash pattern, which the
/// SVG back end of `plotters` cannot express.
fn finish(svg: &str, size: (u32, u32), styles: &[(String, &[u32])]) -> String {
    let canvas = format!("<svg width=\"{}\" height=\"{}\" ", size.0 * K, size.1 * K);
    let svg = match svg.strip_prefix(&canvas) {
        Some(rest) => format!("<svg width=\"{}\" height=\"{}\" {rest}", size.0, size.1),
        None => {
            debug_assert!(
                false,
                "unexpected SVG header {:?}",
                &svg[..svg.len().min(80)]
            );
            svg.to_string()
        }
    };
    let widths = [
        format!("stroke-width=\"{}\"", LINE_WIDTH * K),
        format!("stroke-width=\"{}\"", SWATCH_WIDTH * K),
    ];
    let tags: Vec<usize> = svg
        .match_indices("<polyline ")
        .filter_map(|(s, _)| svg[s..].find("/>").map(|e| (s, s + e)))
        .filter(|&(s, e)| widths.iter().any(|w| svg[s..e].contains(w.as_str())))
        .map(|(s, _)| s)
        .collect();
    if tags.len() != styles.len() {
        debug_assert!(
            false,
            "{} styled polylines for {} lines",
            tags.len(),
            styles.len()
        );
        return svg;
    }
    let mut out = String::with_capacity(svg.len() + 80 * styles.len());
    let mut at = 0;
    for (&s, (class, dash)) in tags.iter().zip(styles) {
        let insert = s + "<polyline".len();
        out.push_str(&svg[at..insert]);
        out.push_str(&format!(
            " class=\"{class}\" stroke-linejoin=\"round\" stroke-linecap=\"round\""
        ));
        if !dash.is_empty() {
            let dash: Vec<String> = dash.iter().map(|d| (d * K).to_string()).collect();
            out.push_str(&format!(" stroke-dasharray=\"{}\"", dash.join(" ")));
        }
        at = insert;
    }
    out.push_str(&svg[at..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(hay: &str, needle: &str) -> usize {
        hay.matches(needle).count()
    }

    /// The data lines of an SVG: polylines of the data stroke width.
    fn data_lines(svg: &str) -> usize {
        svg.split("<polyline ")
            .skip(1)
            .filter(|t| {
                t[..t.find("/>").unwrap()].contains(&format!("stroke-width=\"{}\"", LINE_WIDTH * K))
            })
            .count()
    }

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text ")
            .skip(1)
            .map(|t| {
                t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()]
                    .trim()
                    .to_string()
            })
            .collect()
    }

    fn well_formed(svg: &str) {
        assert!(svg.starts_with("<svg "), "{}", &svg[..svg.len().min(80)]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(count(svg, "<text "), count(svg, "</text>"));
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "non-finite coordinates in the SVG"
        );
    }

    fn sample() -> Plot {
        let t: Vec<f64> = (0..=500).map(|i| i as f64 * 0.01).collect();
        let q: Vec<f64> = t
            .iter()
            .map(|t| 10.0 * (-0.5 * t).exp() * (8.8 * t).sin())
            .collect();
        let q0: Vec<f64> = t
            .iter()
            .map(|t| 10.0 * (-2.0 * t).exp() * (8.8 * t).sin())
            .collect();
        let q1: Vec<f64> = t.iter().map(|t| 2.0 * (1.0 - (-t).exp())).collect();
        Plot::new("Joint 2 <passive> & friends", "t (s)", "q2 (deg)")
            .with_series(Series::new("c2 = 0 law", t.clone(), q))
            .with_series(Series::new("c2 != 0 law", t.clone(), q0))
            .with_series(Series::new("reference", t, q1))
    }

    #[test]
    fn one_line_per_series_with_labels_and_legend() {
        let plot = sample();
        let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        well_formed(&svg);
        assert!(
            svg.starts_with("<svg width=\"800\" height=\"500\" viewBox=\"0 0 3200 2000\""),
            "{}",
            &svg[..90]
        );
        assert_eq!(data_lines(&svg), 3);
        for i in 0..3 {
            assert_eq!(count(&svg, &format!("class=\"line s{i}\"")), 1);
            assert_eq!(count(&svg, &format!("class=\"legend-swatch s{i}\"")), 1);
        }
        let texts = texts(&svg);
        for want in [
            "t (s)",
            "q2 (deg)",
            "c2 = 0 law",
            "c2 != 0 law",
            "reference",
            "Joint 2 &lt;passive&gt; &amp; friends",
        ] {
            assert!(
                texts.iter().any(|t| t == want),
                "no <text> {want:?} in {texts:?}"
            );
        }
        // Tick labels are plain, short numbers.
        assert!(texts.iter().any(|t| t == "0" || t == "0.0"), "{texts:?}");
        assert!(texts.iter().all(|t| t.len() < 40), "{texts:?}");
        // Distinct colours and dashes.
        let strokes: Vec<&str> = svg
            .split("class=\"line s")
            .skip(1)
            .map(|t| &t[t.find("stroke=\"").unwrap() + 8..][..7])
            .collect();
        assert_eq!(strokes.len(), 3);
        assert!(
            strokes[0] != strokes[1] && strokes[1] != strokes[2] && strokes[0] != strokes[2],
            "{strokes:?}"
        );
        assert_eq!(
            count(&svg, "stroke-dasharray"),
            2 * 2,
            "series 1 and 2 dashed, in lines and swatches"
        );
    }

    #[test]
    fn styles_are_distinct_for_many_series() {
        let mut seen = std::collections::HashSet::new();
        for i in 0..32 {
            let (c, d) = style_of(i);
            assert!(
                seen.insert((c.0, c.1, c.2, d)),
                "series {i} repeats a style"
            );
        }
    }

    #[test]
    fn nan_empty_single_and_constant_inputs_draw() {
        let plot = Plot::new("degenerate", "x (m)", "y (m)")
            .with_series(Series::new("empty", vec![], vec![]))
            .with_series(Series::new(
                "all nan",
                vec![f64::NAN, 1.0],
                vec![0.0, f64::INFINITY],
            ))
            .with_series(Series::new(
                "gappy",
                vec![0.0, 1.0, f64::NAN, 3.0],
                vec![1.0, 1.0, 5.0, 1.0],
            ))
            .with_series(Series::new("point", vec![2.0], vec![1.0]))
            .with_equal_aspect();
        let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        well_formed(&svg);
        assert_eq!(data_lines(&svg), 1, "only the gappy series has a line");
        assert_eq!(count(&svg, "<circle"), 1, "the single point is a dot");
        let texts = texts(&svg);
        assert!(texts.contains(&"empty (no data)".to_string()), "{texts:?}");
        assert!(
            texts.contains(&"all nan (no data)".to_string()),
            "{texts:?}"
        );
        assert!(texts.contains(&"gappy".to_string()) && texts.contains(&"point".to_string()));

        // No series at all, a single point, all-equal values.
        for plot in [
            Plot::new("", "x (m)", "y (m)"),
            Plot::new("one", "x (m)", "y (m)").with_series(Series::new("p", vec![0.0], vec![0.0])),
            Plot::new("flat", "t (s)", "q (deg)").with_series(Series::new(
                "c",
                vec![1.0; 10],
                vec![3.0; 10],
            )),
            Plot::new("huge", "t (s)", "q (deg)")
                .with_series(Series::new(
                    "h",
                    vec![-1e308, 1e308],
                    vec![f64::MAX, -f64::MAX],
                ))
                .with_series(Series::new("b", vec![-1e300, 1e300], vec![1e300, -1e300])),
            Plot::new("tiny", "t (s)", "q (deg)").with_series(Series::new(
                "c",
                vec![0.0, 1e-300],
                vec![0.0, 1e-300],
            )),
        ] {
            let svg = to_svg(&plot, 400, 300).unwrap();
            well_formed(&svg);
            assert!(super::tests::texts(&svg).iter().any(|t| t == &plot.x_label));
        }
    }

    #[test]
    fn bad_inputs_are_clear_errors() {
        let plot =
            Plot::new("bad", "x", "y").with_series(Series::new("s", vec![0.0, 1.0], vec![0.0]));
        let e = to_svg(&plot, 800, 500).unwrap_err();
        assert_eq!(
            e,
            PlotError::LengthMismatch {
                series: "s".into(),
                x: 2,
                y: 1
            }
        );
        assert!(e.to_string().contains("2 x values but 1 y values"));
        let plot = Plot::new("bad", "x", "y").with_ranges(Some((1.0, 1.0)), None);
        assert!(matches!(
            to_svg(&plot, 800, 500),
            Err(PlotError::InvalidRange { axis: 'x', .. })
        ));
        let plot = Plot::new("bad", "x", "y").with_ranges(None, Some((0.0, f64::NAN)));
        assert!(matches!(
            to_svg(&plot, 800, 500),
            Err(PlotError::InvalidRange { axis: 'y', .. })
        ));
        let plot = Plot::new("bad", "x", "y").with_ranges(Some((-1e308, 1e308)), None);
        assert!(matches!(
            to_svg(&plot, 800, 500),
            Err(PlotError::InvalidRange { axis: 'x', .. })
        ));
        assert!(matches!(
            to_svg(&sample(), 10, 10),
            Err(PlotError::Size { .. })
        ));
        let e = to_svg(&sample(), 800, u32::MAX).unwrap_err();
        assert!(
            e.to_string().contains("outside 240x160 to 10000x10000"),
            "{e}"
        );
    }

    #[test]
    fn long_series_are_thinned_but_keep_their_peaks() {
        let n = 200_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let mut y: Vec<f64> = t.iter().map(|t| (40.0 * t).sin()).collect();
        y[123_457] = 5.0; // a one-sample spike must survive
        let plot = Plot::new("long", "t (s)", "y (-)").with_series(Series::new("s", t, y));
        let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        well_formed(&svg);
        assert_eq!(data_lines(&svg), 1);
        let line = svg.split("class=\"line s0\"").nth(1).unwrap();
        let points = line[line.find("points=\"").unwrap() + 8..]
            .split('"')
            .next()
            .unwrap();
        let pts: Vec<(i32, i32)> = points
            .split_whitespace()
            .map(|p| {
                let (a, b) = p.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        assert!(pts.len() <= MAX_POINTS + 2, "{} points", pts.len());
        let top = pts.iter().map(|p| p.1).min().unwrap();
        assert!(
            top < 100 * K as i32,
            "the spike is lost: highest point at y = {top} px"
        );
        assert!(svg.len() < 200_000, "{} bytes", svg.len());

        let pts = thin(
            &(0..10_000)
                .map(|i| (i as f64, (i % 7) as f64))
                .collect::<Vec<_>>(),
            400,
        );
        assert!(
            pts.len() <= 402
                && pts.first() == Some(&(0.0, 0.0))
                && pts.last() == Some(&(9999.0, 3.0))
        );
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "order kept");
    }

    #[test]
    fn explicit_ranges_clip_and_zoom() {
        // A decaying oscillation about 1: zoom on its end in time, y fitted to what is visible.
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 1.0 + 0.01 * (-0.3 * t).exp() * (6.0 * t).sin())
            .collect();
        let zoom = Plot::new("end", "t (s)", "x (m)")
            .with_series(Series::new("tip", t.clone(), y.clone()))
            .with_series(Series::new("gone", vec![0.0, 1.0], vec![0.0, 0.0]))
            .with_ranges(Some((8.0, 10.0)), None);
        let svg = to_svg(&zoom, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        well_formed(&svg);
        assert_eq!(data_lines(&svg), 1);
        let texts = texts(&svg);
        assert!(
            texts.contains(&"gone (outside range)".to_string()),
            "{texts:?}"
        );
        assert!(
            texts
                .iter()
                .any(|t| t.starts_with("0.99") || t.starts_with("1.00")),
            "y fitted to the zoom: {texts:?}"
        );

        // A band in y cuts the oscillation into several pieces, each a polyline.
        let band = Plot::new("band", "t (s)", "x (m)")
            .with_series(Series::new("tip", t, y))
            .with_ranges(None, Some((1.002, 1.02)));
        let svg = to_svg(&band, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        well_formed(&svg);
        assert!(data_lines(&svg) > 3);
        assert_eq!(count(&svg, "class=\"line s0\""), data_lines(&svg));
    }

    #[test]
    fn clipping_and_ranges_helpers() {
        let w = ((0.0, 1.0), (0.0, 1.0));
        assert_eq!(
            clip_segment((-1.0, 0.5), (2.0, 0.5), w),
            Some(((0.0, 0.5), (1.0, 0.5), true, true))
        );
        assert_eq!(
            clip_segment((0.2, 0.2), (0.8, 0.8), w),
            Some(((0.2, 0.2), (0.8, 0.8), false, false))
        );
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), w), None);
        let open = (
            (f64::NEG_INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::INFINITY),
        );
        assert_eq!(
            clip_polyline(&[(0.0, 0.0), (1e9, -1e9), (2.0, 3.0)], open).len(),
            1
        );
        let pieces = clip_polyline(&[(0.5, 0.5), (0.5, 2.0), (0.6, 0.5), (0.7, 0.6)], w);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.5, 0.5), (0.5, 1.0)]);
        assert!((pieces[1][0].0 - (0.5 + 0.1 / 1.5)).abs() < 1e-12 && pieces[1][0].1 == 1.0);
        assert_eq!(pieces[1][1..], [(0.6, 0.5), (0.7, 0.6)]);

        assert_eq!(padded(None), (0.0, 1.0));
        assert_eq!(padded(Some((0.0, 0.0))), (-1.0, 1.0));
        let (lo, hi) = padded(Some((2.0, 2.0)));
        assert!(lo < 2.0 && hi > 2.0);
        let (x, y) = equalize((0.0, 1.0), (0.0, 1.0), 200.0, 100.0);
        assert!(
            ((x.1 - x.0) / 200.0 - (y.1 - y.0) / 100.0).abs() < 1e-12
                && x == (-0.5, 1.5)
                && y == (0.0, 1.0)
        );
    }

    #[test]
    fn equal_aspect_gives_equal_scales() {
        let th: Vec<f64> = (0..=360).map(|i| (i as f64).to_radians()).collect();
        let plot = Plot::new("circle", "x (m)", "y (m)")
            .with_series(Series::new(
                "tip",
                th.iter().map(|t| 0.3 * t.cos()).collect(),
                th.iter().map(|t| 0.3 * t.sin()).collect(),
            ))
            .with_equal_aspect();
        let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        let line = svg.split("class=\"line s0\"").nth(1).unwrap();
        let points = line[line.find("points=\"").unwrap() + 8..]
            .split('"')
            .next()
            .unwrap();
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for p in points.split_whitespace() {
            let (a, b) = p.split_once(',').unwrap();
            xs.push(a.parse::<i32>().unwrap());
            ys.push(b.parse::<i32>().unwrap());
        }
        let wx = xs.iter().max().unwrap() - xs.iter().min().unwrap();
        let wy = ys.iter().max().unwrap() - ys.iter().min().unwrap();
        assert!(
            (wx - wy).abs() <= 2 * K as i32,
            "a circle drawn {wx} x {wy} px"
        );
    }

    #[test]
    fn legend_avoids_the_data() {
        // y = x^4 fills the lower left and the upper right: the legend goes to the upper left.
        let x: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let plot = Plot::new("", "x (m)", "y (m)").with_series(Series::new(
            "quartic",
            x.clone(),
            x.iter().map(|x| x.powi(4)).collect(),
        ));
        let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
        let legend = svg
            .split("<rect ")
            .find(|r| r.contains("opacity=\"0.9\""))
            .expect("a legend box");
        let x0: i32 = legend[legend.find("x=\"").unwrap() + 3..]
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        let y0: i32 = legend[legend.find("y=\"").unwrap() + 3..]
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            x0 < (DEFAULT_WIDTH * K) as i32 / 2 && y0 < (DEFAULT_HEIGHT * K) as i32 / 2,
            "legend at {x0}, {y0}"
        );
    }

    #[test]
    fn simplify_keeps_ends_and_spikes() {
        let pts: Vec<Pt> = (0..1000)
            .map(|i| (i as f64 * 0.001, if i == 500 { 1.0 } else { 0.0 }))
            .collect();
        let out = simplify(&pts, (100.0, 100.0), 2.0);
        assert_eq!((out.first(), out.last()), (pts.first(), pts.last()));
        assert!(out.contains(&(0.5, 1.0)), "the spike survives");
        assert!(out.len() < 60, "{} points", out.len());
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(simplify(&[(1.0, 1.0)], (1.0, 1.0), 2.0), vec![(1.0, 1.0)]);
        assert!(simplify(&[], (1.0, 1.0), 2.0).is_empty());
    }

    #[test]
    fn random_inputs_never_panic() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..150 {
            let mut plot = Plot::new(format!("case {case}"), "x (m)", "y (m)");
            plot.equal_aspect = next() < 0.3;
            let scale = 10f64.powi((next() * 40.0 - 20.0) as i32);
            let offset = (next() - 0.5) * 10.0 * scale * 10f64.powi((next() * 6.0) as i32);
            for s in 0..(next() * 5.0) as usize {
                let n = [0, 1, 2, 3, 50, 5000][(next() * 6.0) as usize];
                let pick = |u: f64, v: f64| match (u * 40.0) as u32 {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => offset,
                    _ => offset + (v - 0.5) * scale,
                };
                let x: Vec<f64> = (0..n).map(|_| pick(next(), next())).collect();
                let y: Vec<f64> = (0..n).map(|_| pick(next(), next())).collect();
                plot.series.push(Series::new(format!("s{s}"), x, y));
            }
            if next() < 0.3 {
                let (a, b) = (offset + (next() - 0.5) * scale, next() * scale);
                plot.x_range = Some((a, a + b.max(scale * 1e-3)));
            }
            if next() < 0.3 {
                let (a, b) = (offset + (next() - 0.5) * scale, next() * scale);
                plot.y_range = Some((a, a + b.max(scale * 1e-3)));
            }
            let (w, h) = (
                240 + (next() * 1500.0) as u32,
                160 + (next() * 1000.0) as u32,
            );
            match to_svg(&plot, w, h) {
                Ok(svg) => well_formed(&svg),
                Err(e) => assert!(
                    matches!(e, PlotError::InvalidRange { .. }),
                    "case {case}: {e}"
                ),
            }
        }
    }

    #[test]
    fn tick_format_is_short() {
        let f = TickFormat::new(&[0.0, 0.25, 0.5, 0.75]);
        assert_eq!(
            (f.format(0.25), f.format(-1e-17), f.format(0.5)),
            ("0.25".into(), "0.00".into(), "0.50".into())
        );
        let f = TickFormat::new(&[0.1, 0.2, 0.30000000000000004]);
        assert_eq!(f.format(0.30000000000000004), "0.3");
        let f = TickFormat::new(&[0.0, 1e-4, 2e-4]);
        assert_eq!(f.format(2e-4), "2e-4");
        let f = TickFormat::new(&[0.49995, 0.5, 0.50005]);
        assert_eq!(f.format(0.49995), "0.49995");
    }
}
