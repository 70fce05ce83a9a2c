//! Heat maps: a value over a grid of two parameters, one coloured cell per grid point with its
//! value written in it, and a colour scale beside the map.
//!
//! Cells are `<rect>` elements with `class="cell"`; the colour scale is a column of `<rect>`
//! elements with `class="scale"`. The colours run from dark blue (small) through green to yellow
//! (large), a perceptually ordered map readable in grey too; on a logarithmic scale they follow
//! `log10` of the value, so that values over several decades stay apart. A cell without a finite
//! value is light grey and reads `—`.

use super::{
    Area, DESC_PX, K, LEFT_PAD, MARGIN, PlotError, Span, TICK_MARK, TICK_PX, X_LABEL_AREA,
    check_size, draw_err, font, titled, y_area_width, y_label_count,
};
use crate::datasheet::fmt_sig;
use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt::Write;

/// A value over a grid: `values[row * x.len() + column]` at `(x[column], y[row])`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeatMap {
    /// The title drawn above the map (may be empty).
    pub title: String,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// What the colours show, with its unit, e.g. `"residual (deg)"`.
    pub value_label: String,
    /// The cell centres along x, strictly increasing.
    pub x: Vec<f64>,
    /// The cell centres along y, strictly increasing.
    pub y: Vec<f64>,
    /// The values, row by row (`y[0]` first).
    pub values: Vec<f64>,
    /// Colours follow `log10` of the value (non-positive values take the smallest colour).
    pub log: bool,
}

/// The colour map's anchors, small to large (after matplotlib's viridis).
const RAMP: [(u8, u8, u8); 6] = [
    (0x44, 0x01, 0x54),
    (0x41, 0x44, 0x87),
    (0x2a, 0x78, 0x8e),
    (0x22, 0xa8, 0x84),
    (0x7a, 0xd1, 0x51),
    (0xfd, 0xe7, 0x25),
];
/// The colour of a cell without a value.
const MISSING: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);
/// The width of the colour scale's column, with its labels, in pixels.
const SCALE_AREA: u32 = 120;
/// The steps of the colour scale.
const SCALE_STEPS: usize = 64;
/// Values are written in their cells up to this many cells in all.
const MAX_LABELLED: usize = 400;

/// The colour at `f` in `0..=1` along the ramp.
fn ramp(f: f64) -> RGBColor {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let pos = f * (RAMP.len() - 1) as f64;
    let i = (pos.floor() as usize).min(RAMP.len() - 2);
    let t = pos - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + t * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Maps values to `0..=1`: linearly or by `log10`, over the range of the finite values.
struct Scale {
    log: bool,
    lo: f64,
    hi: f64,
}

impl Scale {
    fn new(values: &[f64], log: bool) -> Self {
        let t: Vec<f64> = values
            .iter()
            .filter(|v| v.is_finite() && (!log || **v > 0.0))
            .map(|&v| if log { v.log10() } else { v })
            .collect();
        let lo = t.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = match (lo.is_finite(), hi - lo) {
            (false, _) => (0.0, 1.0),
            (true, span) if span <= 1e-12 * lo.abs().max(1.0) => (lo - 0.5, hi + 0.5),
            _ => (lo, hi),
        };
        Scale { log, lo, hi }
    }

    /// The position of a value on the scale, `None` for a non-finite one.
    fn at(&self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            return None;
        }
        let t = if self.log {
            if v > 0.0 { v.log10() } else { self.lo }
        } else {
            v
        };
        Some(((t - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0))
    }

    /// The value at position `f`.
    fn value(&self, f: f64) -> f64 {
        let t = self.lo + f * (self.hi - self.lo);
        if self.log { 10f64.powf(t) } else { t }
    }
}

/// The cell edges around `centres`: midway between neighbours, half a step beyond the ends.
fn edges(axis: char, centres: &[f64]) -> Result<Vec<f64>, PlotError> {
    let bad = || PlotError::InvalidRange {
        axis,
        range: (
            centres.first().copied().unwrap_or(f64::NAN),
            centres.last().copied().unwrap_or(f64::NAN),
        ),
    };
    if centres.is_empty() || centres.iter().any(|c| !c.is_finite() || c.abs() > 1e300) {
        return Err(bad());
    }
    if centres.windows(2).any(|w| w[0] >= w[1]) {
        return Err(bad());
    }
    let half = if centres.len() == 1 {
        0.5 * centres[0].abs().max(1.0)
    } else {
        0.5 * (centres[1] - centres[0])
    };
    let last_half = if centres.len() == 1 {
        half
    } else {
        0.5 * (centres[centres.len() - 1] - centres[centres.len() - 2])
    };
    let mut e = vec![centres[0] - half];
    e.extend(centres.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(centres[centres.len() - 1] + last_half);
    Ok(e)
}

/// Draws `map` as an SVG document of `width` x `height` pixels.
pub fn heatmap_svg(map: &HeatMap, width: u32, height: u32) -> Result<String, PlotError> {
    check_size(width, height)?;
    let (xe, ye) = (edges('x', &map.x)?, edges('y', &map.y)?);
    if map.values.len() != map.x.len() * map.y.len() {
        return Err(PlotError::GridMismatch {
            columns: map.x.len(),
            rows: map.y.len(),
            values: map.values.len(),
        });
    }
    let scale = Scale::new(&map.values, map.log);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width * K, height * K)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let area = titled(&root, &map.title)?;
        let (aw, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(aw.saturating_sub(SCALE_AREA * K));
        let xr = (xe[0], xe[xe.len() - 1]);
        let yr = (ye[0], ye[ye.len() - 1]);
        let ny = y_label_count(left.dim_in_pixel().1 / K).min(map.y.len().max(3));
        let mut chart = ChartBuilder::on(&left)
            .margin_left(LEFT_PAD * K)
            .margin_right(MARGIN * K)
            .margin_bottom(MARGIN * K)
            .x_label_area_size(X_LABEL_AREA * K)
            .y_label_area_size(y_area_width(yr, ny))
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(draw_err)?;
        draw_cells(&mut chart, map, (&xe, &ye), &scale)?;
        draw_axes(&mut chart, map, (xr, yr), ny)?;
        draw_scale(&right, &scale, &map.value_label)?;
        root.present().map_err(draw_err)?;
    }
    Ok(tag(&svg, (width, height), map.values.len()))
}

fn draw_cells(
    chart: &mut super::Chart<'_, '_>,
    map: &HeatMap,
    (xe, ye): (&[f64], &[f64]),
    scale: &Scale,
) -> Result<(), PlotError> {
    let nx = map.x.len();
    let labelled = map.values.len() <= MAX_LABELLED;
    for (i, &v) in map.values.iter().enumerate() {
        let (r, c) = (i / nx, i % nx);
        let f = scale.at(v);
        let color = f.map_or(MISSING, ramp);
        let cell = Rectangle::new([(xe[c], ye[r]), (xe[c + 1], ye[r + 1])], color.filled());
        chart.draw_series(std::iter::once(cell)).map_err(draw_err)?;
        if labelled {
            // Dark cells get white text.
            let ink = if f.is_some_and(|f| f < 0.55) {
                WHITE
            } else {
                BLACK
            };
            let text = if v.is_finite() {
                fmt_sig(v, 2)
            } else {
                "—".into()
            };
            let style = font(12.0)
                .into_font()
                .color(&ink)
                .pos(Pos::new(HPos::Center, VPos::Center));
            let label = Text::new(text, (map.x[c], map.y[r]), style);
            chart
                .draw_series(std::iter::once(label))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

fn draw_axes(
    chart: &mut super::Chart<'_, '_>,
    map: &HeatMap,
    (xr, yr): (Span, Span),
    ny: usize,
) -> Result<(), PlotError> {
    let nx = map.x.len().clamp(3, 10);
    let x_fmt =
        super::TickFormat::new(&RangedCoordf64::from(xr.0..xr.1).key_points(BoldPoints(nx)));
    let y_fmt =
        super::TickFormat::new(&RangedCoordf64::from(yr.0..yr.1).key_points(BoldPoints(ny)));
    let fx = |v: &f64| x_fmt.format(*v);
    let fy = |v: &f64| y_fmt.format(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .axis_style(BLACK.stroke_width(K))
        .set_all_tick_mark_size(TICK_MARK * K)
        .label_style(font(TICK_PX))
        .axis_desc_style(font(DESC_PX))
        .x_desc(map.x_label.as_str())
        .y_desc(map.y_label.as_str())
        .draw()
        .map_err(draw_err)
}

/// The colour scale: a column of colours, small values at the bottom, with five labelled ticks
/// and the value's name above.
fn draw_scale(area: &Area<'_>, scale: &Scale, label: &str) -> Result<(), PlotError> {
    let k = K as i32;
    let (_, h) = area.dim_in_pixel();
    let (x0, bar) = (10 * k, 18 * k);
    let (top, bottom) = (40 * k, h as i32 - (X_LABEL_AREA + MARGIN) as i32 * k);
    if bottom <= top {
        return Ok(());
    }
    let title = font(13.0)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Bottom));
    area.draw(&Text::new(label.to_string(), (4 * k, top - 8 * k), title))
        .map_err(draw_err)?;
    let span = (bottom - top) as f64;
    for s in 0..SCALE_STEPS {
        let (a, b) = (
            s as f64 / SCALE_STEPS as f64,
            (s + 1) as f64 / SCALE_STEPS as f64,
        );
        let y1 = bottom - (a * span) as i32;
        let y0 = bottom - (b * span).ceil() as i32;
        let rect = Rectangle::new([(x0, y0), (x0 + bar, y1)], ramp(0.5 * (a + b)).filled());
        area.draw(&rect).map_err(draw_err)?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x0 + bar, bottom)],
        BLACK.stroke_width(K),
    ))
    .map_err(draw_err)?;
    let text = font(TICK_PX)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, value) in scale_labels(scale).into_iter().enumerate() {
        let f = i as f64 / 4.0;
        let y = bottom - (f * span) as i32;
        let tick = PathElement::new(
            vec![(x0 + bar, y), (x0 + bar + 5 * k, y)],
            BLACK.stroke_width(K),
        );
        area.draw(&tick).map_err(draw_err)?;
        area.draw(&Text::new(value, (x0 + bar + 8 * k, y), text.clone()))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The labels of the colour scale's five ticks, with the fewest significant digits (2 to 6)
/// that tell them apart.
fn scale_labels(scale: &Scale) -> Vec<String> {
    let at = |d: usize| -> Vec<String> {
        (0..=4)
            .map(|i| fmt_sig(scale.value(i as f64 / 4.0), d))
            .collect()
    };
    (2..=6)
        .map(at)
        .find(|l| l.windows(2).all(|w| w[0] != w[1]))
        .unwrap_or_else(|| at(6))
}

/// Shows the canvas at `size` and gives the filled rectangles their class: the first `cells`
/// (after the white background) are the map's, the next ones the colour scale's steps.
fn tag(svg: &str, size: (u32, u32), cells: usize) -> String {
    let svg = super::finish::finish(svg, size, &[]);
    let mut out = String::with_capacity(svg.len() + 16 * (cells + SCALE_STEPS));
    let mut rest = svg.as_str();
    let mut filled = 0usize;
    while let Some(i) = rest.find("<rect ") {
        out.push_str(&rest[..i + 5]);
        rest = &rest[i + 5..];
        let end = rest.find("/>").unwrap_or(rest.len());
        let attrs = &rest[..end];
        if attrs.contains("fill=\"#") && !attrs.contains("fill=\"#FFFFFF\"") {
            let class = if filled < cells { "cell" } else { "scale" };
            let _ = write!(out, " class=\"{class}\"");
            filled += 1;
        }
    }
    out.push_str(rest);
    out
}
