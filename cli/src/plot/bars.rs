//! Horizontal bar charts: one bar per labelled value, its label and value written at its end,
//! a bar without a value marked "never"; highlighted bars are drawn darker.

use super::{
    Area, DESC_PX, K, MARGIN, PlotError, TICK_MARK, TICK_PX, X_LABEL_AREA, check_size, draw_err,
    font, titled,
};
use crate::datasheet::fmt_sig;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Labelled values as horizontal bars.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bars {
    /// The title drawn above the chart (may be empty).
    pub title: String,
    /// The value axis label, with its unit.
    pub x_label: String,
    /// The bars, top to bottom: a label and a value (`None`: drawn as "never").
    pub bars: Vec<(String, Option<f64>)>,
    /// The indices of the bars to highlight.
    pub highlight: Vec<usize>,
}

/// The colours of a bar and of a highlighted one.
const BAR: RGBColor = RGBColor(0x9e, 0xb3, 0xc8);
const BEST: RGBColor = RGBColor(0x1f, 0x5f, 0x99);

/// Draws `bars` as an SVG document of `width` x `height` pixels.
///
/// # Errors
/// [`PlotError::Size`] for a size out of range, and drawing errors.
pub fn bars_svg(bars: &Bars, width: u32, height: u32) -> Result<String, PlotError> {
    check_size(width, height)?;
    let longest = bars
        .bars
        .iter()
        .filter_map(|b| b.1)
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold(0.0f64, f64::max);
    // Room after the longest bar for its label.
    let x_max = if longest > 0.0 { longest * 2.2 } else { 1.0 };
    let n = bars.bars.len().max(1) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width * K, height * K)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let area: Area = titled(&root, &bars.title)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(MARGIN * K)
            .margin_right(2 * MARGIN * K)
            .margin_bottom(MARGIN * K)
            .x_label_area_size(X_LABEL_AREA * K)
            .build_cartesian_2d(0.0..x_max, 0.0..n)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .axis_style(BLACK.stroke_width(K))
            .set_all_tick_mark_size(TICK_MARK * K)
            .label_style(font(TICK_PX))
            .axis_desc_style(font(DESC_PX))
            .x_desc(bars.x_label.as_str())
            .draw()
            .map_err(draw_err)?;
        for (i, (label, v)) in bars.bars.iter().enumerate() {
            let top = n - i as f64 - 0.15;
            let bottom = n - i as f64 - 0.85;
            let style = TextStyle::from(font(TICK_PX)).pos(Pos::new(HPos::Left, VPos::Center));
            match v.filter(|v| v.is_finite() && *v > 0.0) {
                Some(v) => {
                    let colour = if bars.highlight.contains(&i) {
                        BEST
                    } else {
                        BAR
                    };
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(0.0, bottom), (v, top)],
                            colour.filled(),
                        )))
                        .map_err(draw_err)?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!(" {label}: {} s", fmt_sig(v, 4)),
                            (v, n - i as f64 - 0.5),
                            style,
                        )))
                        .map_err(draw_err)?;
                }
                None => {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!(" {label}: never"),
                            (0.0, n - i as f64 - 0.5),
                            style,
                        )))
                        .map_err(draw_err)?;
                }
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(super::finish::finish(&svg, (width, height), &[]))
}
