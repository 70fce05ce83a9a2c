//! The legend, in the corner of the plotting area that covers the least data.

use super::{K, LEGEND_PX, PlotError, SWATCH_WIDTH, draw_err, font, font_px, style_of, text_width};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Draws the legend in the corner of the plotting area (`size`, canvas coordinates from its top
/// left) that covers the fewest of the `occupied` points.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    size: (i32, i32),
    entries: &[(String, usize)],
    occupied: &[(i32, i32)],
) -> Result<(), PlotError> {
    let k = K as i32;
    let (swatch, pad, inset, clearance) = (30 * k, 8 * k, 10 * k, 6 * k);
    let row = (font_px(LEGEND_PX) * 1.45).ceil() as i32 * k;
    let text_w = entries
        .iter()
        .map(|e| text_width(&e.0, LEGEND_PX))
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
    for (i, (e, style)) in entries.iter().enumerate() {
        let yc = y0 + pad + row * i as i32 + row / 2;
        let (color, _) = style_of(*style);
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
