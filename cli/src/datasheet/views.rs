//! What the template shows: the datasheet's values formatted (numbers as text with their
//! significant digits, statuses with their CSS class) and its markup checked.

use super::markup::check;
use super::numbers::fmt_sig;
use super::{Datasheet, DatasheetError};
use askama::Template;

/// Significant digits of the parameters and results.
const DIGITS: usize = 4;
/// Significant digits of the derived constants.
const CONSTANT_DIGITS: usize = 6;

fn num(v: f64) -> String {
    fmt_sig(v, DIGITS)
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), num)
}

#[derive(Template)]
#[template(path = "datasheet.html")]
pub(super) struct Page<'a> {
    s: &'a Datasheet,
    links: Vec<Vec<String>>,
    passive: Vec<Vec<String>>,
    /// Whether a passive joint has dry friction: the table then has F, F_s and the stick band.
    friction: bool,
    balance: Vec<BalanceView>,
    all_balanced: bool,
    unbalanced: usize,
    constants: Vec<ConstantView<'a>>,
    modes: Vec<ModeView<'a>>,
    equations: Vec<EquationView<'a>>,
    vibration: Vec<(&'a str, Vec<String>)>,
    recommended: Option<&'a super::Recommended>,
    sensitivity: Vec<(&'a str, Vec<String>)>,
    figures: Vec<FigureView<'a>>,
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

struct ModeView<'a> {
    mode: &'a str,
    polynomial: &'a str,
    index: usize,
    natural_hz: String,
    damping_ratio: String,
}

struct EquationView<'a> {
    number: usize,
    lhs: &'a str,
    rhs: &'a str,
    note: &'a str,
    lhs_mathml: &'a str,
    rhs_mathml: &'a str,
}

struct FigureView<'a> {
    number: usize,
    title: &'a str,
    caption: &'a str,
    svg: &'a str,
}

impl<'a> Page<'a> {
    /// The views of `s`, its markup checked.
    pub(super) fn of(s: &'a Datasheet) -> Result<Self, DatasheetError> {
        let friction = s
            .passive
            .iter()
            .any(|p| p.coulomb > 0.0 || p.stiction > 0.0);
        let unbalanced = s
            .balance
            .iter()
            .filter(|b| b.required && !b.balanced)
            .count();
        Ok(Page {
            s,
            links: link_rows(s),
            passive: passive_rows(s, friction),
            friction,
            balance: balance(s),
            all_balanced: unbalanced == 0,
            unbalanced,
            constants: s
                .constants
                .iter()
                .map(|c| ConstantView {
                    name: &c.name,
                    value: fmt_sig(c.value, CONSTANT_DIGITS),
                    unit: &c.unit,
                    note: &c.note,
                })
                .collect(),
            modes: s
                .modes
                .iter()
                .map(|m| ModeView {
                    mode: &m.mode,
                    polynomial: &m.polynomial,
                    index: m.index,
                    natural_hz: num(m.natural_hz),
                    damping_ratio: num(m.damping_ratio),
                })
                .collect(),
            equations: equations(s)?,
            vibration: vibration_rows(s),
            recommended: s.recommended.as_ref(),
            sensitivity: sensitivity_rows(s),
            figures: figures(s)?,
        })
    }
}

/// Each link's row: its index, mass, inertia, length, centre of mass and counterweight.
fn link_rows(s: &Datasheet) -> Vec<Vec<String>> {
    (s.links.iter())
        .map(|l| {
            let v = [
                l.mass,
                l.inertia,
                l.length,
                l.com,
                l.counterweight_mass,
                l.counterweight_distance,
            ];
            std::iter::once(l.index.to_string())
                .chain(v.map(num))
                .collect()
        })
        .collect()
}

/// Each passive joint's row: `k` and `c`, and with `friction` its dry friction and stick band.
fn passive_rows(s: &Datasheet, friction: bool) -> Vec<Vec<String>> {
    (s.passive.iter())
        .map(|p| {
            let mut row = vec![p.joint.to_string(), num(p.stiffness), num(p.damping)];
            if friction {
                row.extend([
                    num(p.coulomb),
                    num(p.stiction),
                    num((p.coulomb / p.stiffness).to_degrees()),
                ]);
            }
            row
        })
        .collect()
}

/// Each law's run: its time, residual, tip errors, settling and torques.
fn vibration_rows(s: &Datasheet) -> Vec<(&str, Vec<String>)> {
    (s.vibration.iter())
        .map(|v| {
            let cells = [
                num(v.tf_s),
                if v.slowed { "yes, slowed" } else { "yes" }.to_string(),
                num(v.passive_pp_deg),
                num(v.passive_max_deg),
                opt(v.frequency_hz),
                num(v.tip_error_mm),
                num(v.tip_residual_mm),
                opt(v.settle_time_s),
                num(v.peak_torque),
                num(v.rms_torque),
            ];
            (v.law.as_str(), cells.to_vec())
        })
        .collect()
}

/// Each law's sensitivity to errors in `k` and `c`.
fn sensitivity_rows(s: &Datasheet) -> Vec<(&str, Vec<String>)> {
    (s.sensitivity.iter())
        .map(|r| {
            let cells = [
                r.nominal_deg,
                r.k_minus_10_deg,
                r.k_plus_10_deg,
                r.c_extremes_deg,
                r.k_tolerance_pct,
            ];
            (r.law.as_str(), cells.map(opt).to_vec())
        })
        .collect()
}

fn balance(s: &Datasheet) -> Vec<BalanceView> {
    s.balance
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
        .collect()
}

fn equations(s: &Datasheet) -> Result<Vec<EquationView<'_>>, DatasheetError> {
    s.equations
        .iter()
        .enumerate()
        .map(|(i, e)| {
            for m in [&e.lhs_mathml, &e.rhs_mathml] {
                if !m.is_empty() {
                    check(m, "math").map_err(|reason| DatasheetError::MathMl {
                        equation: i + 1,
                        reason,
                    })?;
                }
            }
            Ok(EquationView {
                number: i + 1,
                lhs: &e.lhs,
                rhs: &e.rhs,
                note: &e.note,
                lhs_mathml: e.lhs_mathml.trim(),
                rhs_mathml: e.rhs_mathml.trim(),
            })
        })
        .collect()
}

fn figures(s: &Datasheet) -> Result<Vec<FigureView<'_>>, DatasheetError> {
    s.plots
        .iter()
        .enumerate()
        .map(|(i, f)| {
            check(&f.svg, "svg").map_err(|reason| DatasheetError::Svg {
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
        .collect()
}
