//! The last touches to the SVG text that `plotters` cannot write: the size shown, and the class
//! and dash pattern of each data line and legend swatch.

use super::{K, LINE_WIDTH, SWATCH_WIDTH};

/// Scales the canvas down to `size` pixels and gives the data lines and legend swatches (the
/// polylines of their stroke widths, in drawing order) their class and dash pattern, which the
/// SVG back end of `plotters` cannot express.
pub(super) fn finish(svg: &str, size: (u32, u32), styles: &[(String, &[u32])]) -> String {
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
