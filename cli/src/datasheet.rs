//! A self-contained HTML datasheet of one robot: its parameters, the balance check, the derived
//! constants and equations, the planned motion, the residual vibration of each torque law and the
//! plots, rendered with `askama` from `templates/datasheet.html`.
//!
//! The data are plain values, filled in by the caller; [`render`] formats the numbers (see
//! [`fmt_sig`]), escapes every text and inlines the SVG of each figure (the output of
//! [`crate::plot::to_svg`], trusted and therefore not escaped). The page has inline CSS only: no
//! script, no external style sheet, font or image.
//!
//! Its sections have the ids `parameters`, `balance`, `constants`, `equations`, `motion`,
//! `vibration` and `plots`; figure `k` (1-based) has the id `fig-k`.

use askama::Template;
use std::fmt;

/// The data of a datasheet.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Datasheet {
    /// The robot's name (the page title).
    pub name: String,
    /// The description file it was read from.
    pub file: String,
    /// A paragraph describing the robot (may be empty).
    pub description: String,
    /// The plane of motion, e.g. `"horizontal plane"` or `"vertical plane, g = 9.81 m/s^2"`.
    pub plane: String,
    /// The links, base to tip.
    pub links: Vec<LinkRow>,
    /// The passive (spring and damper) joints.
    pub passive: Vec<PassiveRow>,
    /// The balance check of each link.
    pub balance: Vec<BalanceRow>,
    /// The derived constants.
    pub constants: Vec<Constant>,
    /// The equations of the model, as plain-text formulas.
    pub equations: Vec<Equation>,
    /// A sentence describing the planned motion.
    pub motion: String,
    /// The residual vibration of each torque law.
    pub vibration: Vec<VibrationRow>,
    /// The plots, in order.
    pub plots: Vec<Figure>,
}

/// The parameters of one link.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkRow {
    /// The link number, 1-based from the base.
    pub index: usize,
    /// The mass without counterweight (kg).
    pub mass: f64,
    /// The inertia about the centre of mass (kg m^2).
    pub inertia: f64,
    /// The length, joint to joint (m).
    pub length: f64,
    /// The distance of the centre of mass from the proximal joint (m).
    pub com: f64,
    /// The counterweight mass (kg).
    pub counterweight_mass: f64,
    /// The counterweight's distance behind the proximal joint (m).
    pub counterweight_distance: f64,
}

/// A passive joint: a torsional spring and a viscous damper.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PassiveRow {
    /// The joint number, 1-based.
    pub joint: usize,
    /// The spring stiffness (N m/rad).
    pub stiffness: f64,
    /// The damping coefficient (N m s/rad).
    pub damping: f64,
}

/// The balance check of one link.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BalanceRow {
    /// The link number, 1-based.
    pub link: usize,
    /// The residual static moment about its joint of the link and everything distal (kg m).
    pub static_moment: f64,
    /// The offset of their centre of mass from the joint (mm).
    pub offset_mm: f64,
    /// Flatness needs this link balanced.
    pub required: bool,
    /// The link is balanced within the tolerance.
    pub balanced: bool,
}

/// A derived constant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Constant {
    /// Its symbol, e.g. `"I*_3"`.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Its unit, e.g. `"kg m^2"` (may be empty).
    pub unit: String,
    /// What it is, e.g. `"natural frequency (eq. 19)"`.
    pub note: String,
}

/// An equation `lhs = rhs`, as plain text.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Equation {
    /// The left-hand side, e.g. `"M_11"`.
    pub lhs: String,
    /// The right-hand side, e.g. `"J_1 + J_2 + 2 H_1_2 cos(q2)"`.
    pub rhs: String,
}

/// The residual vibration and torque of one torque law.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VibrationRow {
    /// The torque law, e.g. `"11th-degree polynomial, c2 compensated"`.
    pub law: String,
    /// The peak-to-peak rotation of the passive joint after the motion (deg).
    pub passive_pp_deg: f64,
    /// The largest rotation of the passive joint after the motion (deg).
    pub passive_max_deg: f64,
    /// The frequency of the residual oscillation (Hz), `None` where there is none to measure.
    pub frequency_hz: Option<f64>,
    /// The end-effector's distance from its target at the end of the motion (mm).
    pub tip_error_mm: f64,
    /// The end-effector's residual vibration amplitude after the motion (mm).
    pub tip_residual_mm: f64,
    /// The time to settle after the motion (s), `None` if it does not settle in the simulation.
    pub settle_time_s: Option<f64>,
    /// The largest motor torque (N m).
    pub peak_torque: f64,
    /// The RMS motor torque (N m).
    pub rms_torque: f64,
}

/// A plot with its caption.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// The heading above the plot.
    pub title: String,
    /// The caption below it.
    pub caption: String,
    /// The SVG document from [`crate::plot::to_svg`], inlined as it is.
    pub svg: String,
}

/// Why a datasheet could not be rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum DatasheetError {
    /// A figure's `svg` is not an SVG document of the kind [`crate::plot::to_svg`] writes, so
    /// it cannot be inlined without escaping.
    Svg {
        /// The figure number, 1-based.
        figure: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The template failed.
    Render(String),
}

impl fmt::Display for DatasheetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DatasheetError::Svg { figure, reason } => {
                write!(f, "figure {figure} cannot be inlined: {reason}")
            }
            DatasheetError::Render(e) => write!(f, "rendering the datasheet failed: {e}"),
        }
    }
}

impl std::error::Error for DatasheetError {}

/// Significant digits of the parameters and results.
const DIGITS: usize = 4;
/// Significant digits of the derived constants.
const CONSTANT_DIGITS: usize = 6;

/// Renders `sheet` as a self-contained HTML page.
pub fn render(sheet: &Datasheet) -> Result<String, DatasheetError> {
    let num = |v: f64| fmt_sig(v, DIGITS);
    let opt = |v: Option<f64>| v.map_or_else(|| "—".to_string(), num);
    let figures = sheet
        .plots
        .iter()
        .enumerate()
        .map(|(i, f)| {
            check_svg(&f.svg).map_err(|reason| DatasheetError::Svg {
                figure: i + 1,
                reason,
            })?;
            Ok(FigureView {
                number: i + 1,
                title: &f.title,
                caption: &f.caption,
                svg: f.svg.trim(),
            })
        })
        .collect::<Result<Vec<_>, DatasheetError>>()?;
    let unbalanced = sheet
        .balance
        .iter()
        .filter(|b| b.required && !b.balanced)
        .count();
    let page = Page {
        s: sheet,
        links: sheet
            .links
            .iter()
            .map(|l| LinkView {
                index: l.index,
                mass: num(l.mass),
                inertia: num(l.inertia),
                length: num(l.length),
                com: num(l.com),
                counterweight_mass: num(l.counterweight_mass),
                counterweight_distance: num(l.counterweight_distance),
            })
            .collect(),
        passive: sheet
            .passive
            .iter()
            .map(|p| PassiveView {
                joint: p.joint,
                stiffness: num(p.stiffness),
                damping: num(p.damping),
            })
            .collect(),
        balance: sheet
            .balance
            .iter()
            .map(|b| {
                let (status, class) = match (b.required, b.balanced) {
                    (true, true) => ("balanced (required)", "ok"),
                    (true, false) => ("NOT BALANCED (required)", "bad"),
                    (false, true) => ("balanced", "ok"),
                    (false, false) => ("not required", "none"),
                };
                BalanceView {
                    link: b.link,
                    static_moment: num(b.static_moment),
                    offset_mm: num(b.offset_mm),
                    status,
                    class,
                }
            })
            .collect(),
        all_balanced: unbalanced == 0,
        unbalanced,
        constants: sheet
            .constants
            .iter()
            .map(|c| ConstantView {
                name: &c.name,
                value: fmt_sig(c.value, CONSTANT_DIGITS),
                unit: &c.unit,
                note: &c.note,
            })
            .collect(),
        vibration: sheet
            .vibration
            .iter()
            .map(|v| VibrationView {
                law: &v.law,
                passive_pp_deg: num(v.passive_pp_deg),
                passive_max_deg: num(v.passive_max_deg),
                frequency_hz: opt(v.frequency_hz),
                tip_error_mm: num(v.tip_error_mm),
                tip_residual_mm: num(v.tip_residual_mm),
                settle_time_s: opt(v.settle_time_s),
                peak_torque: num(v.peak_torque),
                rms_torque: num(v.rms_torque),
            })
            .collect(),
        figures,
    };
    page.render()
        .map_err(|e| DatasheetError::Render(e.to_string()))
}

/// `value` with `digits` significant digits (at least 1), trailing zeros dropped: plain decimals
/// for magnitudes from 0.001 to below 1e6, otherwise a power of ten (`2.6×10⁻⁵`).
pub fn fmt_sig(value: f64, digits: usize) -> String {
    if value.is_nan() {
        return "NaN".to_string();
    }
    if value.is_infinite() {
        return if value > 0.0 { "∞" } else { "-∞" }.to_string();
    }
    if value == 0.0 {
        return "0".to_string();
    }
    let digits = digits.max(1);
    // The exponent after rounding to `digits` (9.99995 is 10.00 to 4 digits).
    let sci = format!("{:.*e}", digits - 1, value);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-3..6).contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        trim_zeros(format!("{value:.decimals$}"))
    } else {
        let mantissa = trim_zeros(mantissa.to_string());
        format!("{mantissa}×10{}", superscript(exp))
    }
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A figure's SVG may be inlined unescaped only if it is one SVG element without scripts or
/// external references (what [`crate::plot::to_svg`] writes).
fn check_svg(svg: &str) -> Result<(), &'static str> {
    let s = svg.trim();
    let lower = s.to_ascii_lowercase();
    if !lower.starts_with("<svg") || !lower.ends_with("</svg>") {
        return Err("it is not one <svg> element");
    }
    if lower.matches("<svg").count() != 1 {
        return Err("it nests <svg> elements");
    }
    if lower.contains("<script")
        || lower.contains("javascript:")
        || lower.contains("<foreignobject")
    {
        return Err("it contains a script or foreign content");
    }
    if lower.contains("href") || lower.contains("url(") {
        return Err("it refers to external resources");
    }
    if has_event_attr(&lower) {
        return Err("it has event handler attributes");
    }
    Ok(())
}

/// Whether an attribute like `onload=` appears in `svg` (lower-cased).
fn has_event_attr(svg: &str) -> bool {
    svg.match_indices(" on").any(|(i, _)| {
        let rest = &svg[i + 3..];
        let name_len = rest.chars().take_while(|c| c.is_ascii_alphabetic()).count();
        name_len > 0 && rest[name_len..].trim_start().starts_with('=')
    })
}

#[derive(Template)]
#[template(path = "datasheet.html")]
struct Page<'a> {
    s: &'a Datasheet,
    links: Vec<LinkView>,
    passive: Vec<PassiveView>,
    balance: Vec<BalanceView>,
    all_balanced: bool,
    unbalanced: usize,
    constants: Vec<ConstantView<'a>>,
    vibration: Vec<VibrationView<'a>>,
    figures: Vec<FigureView<'a>>,
}

struct LinkView {
    index: usize,
    mass: String,
    inertia: String,
    length: String,
    com: String,
    counterweight_mass: String,
    counterweight_distance: String,
}

struct PassiveView {
    joint: usize,
    stiffness: String,
    damping: String,
}

struct BalanceView {
    link: usize,
    static_moment: String,
    offset_mm: String,
    status: &'static str,
    class: &'static str,
}

struct ConstantView<'a> {
    name: &'a str,
    value: String,
    unit: &'a str,
    note: &'a str,
}

struct VibrationView<'a> {
    law: &'a str,
    passive_pp_deg: String,
    passive_max_deg: String,
    frequency_hz: String,
    tip_error_mm: String,
    tip_residual_mm: String,
    settle_time_s: String,
    peak_torque: String,
    rms_torque: String,
}

struct FigureView<'a> {
    number: usize,
    title: &'a str,
    caption: &'a str,
    svg: &'a str,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text of the element with `id`, up to its closing `</section>`.
    fn section<'a>(html: &'a str, id: &str) -> &'a str {
        let start = html
            .find(&format!("<section id=\"{id}\">"))
            .unwrap_or_else(|| panic!("no section {id}"));
        let end = html[start..].find("</section>").unwrap();
        &html[start..start + end]
    }

    fn body_rows(section: &str) -> usize {
        section
            .split("<tbody>")
            .skip(1)
            .map(|b| b[..b.find("</tbody>").unwrap()].matches("<tr>").count())
            .sum()
    }

    fn svg(tag: &str) -> String {
        format!(
            "<svg width=\"10\" height=\"10\" viewBox=\"0 0 10 10\" xmlns=\"http://www.w3.org/2000/svg\">\n<text>{tag}</text>\n</svg>\n"
        )
    }

    fn sample() -> Datasheet {
        Datasheet {
            name: "2-DOF prototype".into(),
            file: "robots/2dof.yaml".into(),
            description:
                "The planar prototype of Tonan et al., with a torsional spring at joint 2.".into(),
            plane: "horizontal plane".into(),
            links: vec![
                LinkRow {
                    index: 1,
                    mass: 0.0583,
                    inertia: 1.52e-4,
                    length: 0.15,
                    com: 0.075,
                    counterweight_mass: 0.0,
                    counterweight_distance: 0.0,
                },
                LinkRow {
                    index: 2,
                    mass: 0.021,
                    inertia: 3.1e-5,
                    length: 0.1,
                    com: 0.0123456,
                    counterweight_mass: 0.0105,
                    counterweight_distance: 0.03,
                },
            ],
            passive: vec![PassiveRow {
                joint: 2,
                stiffness: 0.0026,
                damping: 1.9e-5,
            }],
            balance: vec![
                BalanceRow {
                    link: 1,
                    static_moment: 0.0123,
                    offset_mm: 51.2,
                    required: false,
                    balanced: false,
                },
                BalanceRow {
                    link: 2,
                    static_moment: 2.0e-18,
                    offset_mm: 0.0,
                    required: true,
                    balanced: true,
                },
            ],
            constants: vec![
                Constant {
                    name: "I*_2".into(),
                    value: 4.123456789e-5,
                    unit: "kg m^2".into(),
                    note: "tail inertia".into(),
                },
                Constant {
                    name: "omega_n".into(),
                    value: 8.796459,
                    unit: "rad/s".into(),
                    note: "natural frequency (eq. 19)".into(),
                },
            ],
            equations: vec![
                Equation {
                    lhs: "M_11".into(),
                    rhs: "J_1 + J_2 + 2 H_1_2 cos(q2)".into(),
                },
                Equation {
                    lhs: "tau_1".into(),
                    rhs: "M_11 ddq1 + M_12 ddq2 - H_1_2 sin(q2) (2 dq1 dq2 + dq2^2)".into(),
                },
            ],
            motion: "Joint 1 from 0 to 90 deg in 1.5 s (rest to rest), then 1.5 s at rest.".into(),
            vibration: vec![
                VibrationRow {
                    law: "9th-degree polynomial, c2 = 0".into(),
                    passive_pp_deg: 21.53,
                    passive_max_deg: 10.9,
                    frequency_hz: Some(1.4),
                    tip_error_mm: 3.2,
                    tip_residual_mm: 18.77,
                    settle_time_s: None,
                    peak_torque: 0.0123,
                    rms_torque: 0.00612,
                },
                VibrationRow {
                    law: "11th-degree polynomial, c2 = 0".into(),
                    passive_pp_deg: 19.1,
                    passive_max_deg: 9.7,
                    frequency_hz: Some(1.4),
                    tip_error_mm: 2.9,
                    tip_residual_mm: 16.4,
                    settle_time_s: None,
                    peak_torque: 0.0131,
                    rms_torque: 0.0065,
                },
                VibrationRow {
                    law: "11th-degree polynomial, c2 compensated".into(),
                    passive_pp_deg: 0.0021,
                    passive_max_deg: 0.0012,
                    frequency_hz: None,
                    tip_error_mm: 0.0004,
                    tip_residual_mm: 1.7e-6,
                    settle_time_s: Some(0.0),
                    peak_torque: 0.0131,
                    rms_torque: 0.0066,
                },
            ],
            plots: vec![
                Figure {
                    title: "End-effector path".into(),
                    caption: "x-y path of the tip.".into(),
                    svg: svg("path-A"),
                },
                Figure {
                    title: "Joint rotations".into(),
                    caption: "q1 and q2 against time.".into(),
                    svg: svg("joints-B"),
                },
                Figure {
                    title: "Zoom".into(),
                    caption: "The end of the motion.".into(),
                    svg: svg("zoom-C"),
                },
            ],
        }
    }

    #[test]
    fn every_section_row_and_plot_is_there() {
        let sheet = sample();
        let html = render(&sheet).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
        for id in [
            "parameters",
            "balance",
            "constants",
            "equations",
            "motion",
            "vibration",
            "plots",
        ] {
            assert_eq!(
                html.matches(&format!("id=\"{id}\"")).count(),
                1,
                "section {id}"
            );
            assert!(
                html.contains(&format!("href=\"#{id}\"")),
                "nav link to {id}"
            );
        }
        for (i, f) in sheet.plots.iter().enumerate() {
            assert_eq!(
                html.matches(f.svg.trim()).count(),
                1,
                "figure {i} inlined once, unescaped"
            );
            assert!(html.contains(&format!("id=\"fig-{}\"", i + 1)));
            assert!(html.contains(&f.caption) && html.contains(&f.title));
        }
        assert_eq!(html.matches("<svg").count(), sheet.plots.len());

        let params = section(&html, "parameters");
        assert_eq!(body_rows(params), sheet.links.len() + sheet.passive.len());
        assert!(
            params.contains("0.0583") && params.contains("1.52×10⁻⁴") && params.contains("0.01235")
        );
        assert!(params.contains("0.0026") && params.contains("1.9×10⁻⁵"));

        let balance = section(&html, "balance");
        assert_eq!(body_rows(balance), sheet.balance.len());
        assert!(balance.contains("not required") && balance.contains("balanced (required)"));
        assert!(balance.contains("2×10⁻¹⁸") && balance.contains("51.2"));
        assert!(balance.contains("Every link that must be balanced is balanced"));

        let constants = section(&html, "constants");
        assert_eq!(body_rows(constants), 2);
        assert!(constants.contains("4.12346×10⁻⁵") && constants.contains("8.79646"));
        assert!(constants.contains("natural frequency (eq. 19)") && constants.contains("I*_2"));

        let equations = section(&html, "equations");
        assert_eq!(body_rows(equations), 2);
        assert!(equations.contains("J_1 + J_2 + 2 H_1_2 cos(q2)"));

        assert!(section(&html, "motion").contains(&sheet.motion));

        let vibration = section(&html, "vibration");
        assert_eq!(
            body_rows(vibration),
            sheet.vibration.len(),
            "one row per law"
        );
        for v in &sheet.vibration {
            assert_eq!(vibration.matches(&format!("<td>{}</td>", v.law)).count(), 1);
        }
        assert!(
            vibration.contains("21.53")
                && vibration.contains("1.7×10⁻⁶")
                && vibration.contains("—")
        );

        // Self-contained: inline CSS, no scripts, no external resources.
        assert!(html.contains("<style>"));
        for bad in ["<script", "<link", "src=", "@import", "url(", "href=\"http"] {
            assert!(!html.contains(bad), "{bad}");
        }
    }

    #[test]
    fn text_is_escaped_but_svg_is_not() {
        let mut sheet = sample();
        sheet.name = "<script>alert('x')</script> & co".into();
        sheet.description = "a <b>bold</b> claim".into();
        sheet.vibration[0].law = "law <i>".into();
        sheet.equations[0].rhs = "a < b && c > d".into();
        sheet.plots[0].caption = "<img src=x onerror=alert(1)>".into();
        let html = render(&sheet).unwrap();
        assert!(
            !html.to_ascii_lowercase().contains("<script"),
            "the name is escaped"
        );
        assert!(
            html.contains("&#60;script&#62;alert(&#39;x&#39;)&#60;/script&#62; &#38; co"),
            "{html}"
        );
        assert!(
            !html.contains("<b>bold</b>") && !html.contains("law <i>") && !html.contains("<img")
        );
        assert!(html.contains("a &#60; b &#38;&#38; c &#62; d"));
        assert!(
            html.contains("<text>path-A</text>"),
            "the SVG is inlined as markup"
        );
    }

    #[test]
    fn unsafe_svg_is_refused() {
        for (bad, why) in [
            ("<p>not svg</p>", "not one"),
            ("<svg><script>alert(1)</script></svg>", "script"),
            ("<svg onload=\"alert(1)\"></svg>", "event"),
            ("<svg><image href=\"http://x/y.png\"/></svg>", "external"),
            ("<svg></svg><svg></svg>", "nests"),
        ] {
            let mut sheet = sample();
            sheet.plots[1].svg = bad.into();
            let e = render(&sheet).unwrap_err();
            assert!(
                matches!(e, DatasheetError::Svg { figure: 2, .. }),
                "{bad}: {e}"
            );
            assert!(e.to_string().contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn empty_sheet_renders_every_section() {
        let html = render(&Datasheet::default()).unwrap();
        for id in [
            "parameters",
            "balance",
            "constants",
            "equations",
            "motion",
            "vibration",
            "plots",
        ] {
            assert!(html.contains(&format!("<section id=\"{id}\">")), "{id}");
            assert_eq!(body_rows(section(&html, id)), 0);
        }
        assert!(html.contains("No plots.") && html.contains("No torque laws simulated."));
    }

    #[test]
    fn unbalanced_design_is_flagged() {
        let mut sheet = sample();
        sheet.balance[1].balanced = false;
        let html = render(&sheet).unwrap();
        let balance = section(&html, "balance");
        assert!(
            balance.contains("NOT BALANCED (required)")
                && balance.contains("1 required link(s) not balanced")
        );
    }

    #[test]
    fn significant_digits() {
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (1.0, "1"),
            (0.0026, "0.0026"),
            (0.15, "0.15"),
            (123.456, "123.5"),
            (-123.456, "-123.5"),
            (9.99995, "10"),
            (0.001, "0.001"),
            (0.000999999, "0.001"),
            (0.00099, "9.9×10⁻⁴"),
            (1.52e-4, "1.52×10⁻⁴"),
            (2.0e-18, "2×10⁻¹⁸"),
            (123456.0, "123456"),
            (1234567.0, "1.235×10⁶"),
            (99999.0, "99999"),
            (1.5e7, "1.5×10⁷"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-∞"),
        ];
        for (v, want) in cases {
            assert_eq!(fmt_sig(v, 4), want, "{v}");
        }
        assert_eq!(fmt_sig(8.796459, 6), "8.79646");
        assert_eq!(fmt_sig(2.7, 0), "3");
    }
}
