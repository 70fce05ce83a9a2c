//! What `flatarm compare` shows: the methods' sensitivity to errors in `k` and `c` and their
//! price as a table, and the sensitivity curves as SVG plots.

use crate::plot::{self, Plot, PlotError, Series};
use flatarm::experiments::compare::{Row, worst_within};
use flatarm::experiments::sweep::Curve;
use flatarm::motion::laws::Mode;
use std::fmt::Write as _;

/// The residual (deg) of `curve` at the relative error `e`, if it was swept.
fn at(curve: &Curve, e: f64) -> Option<f64> {
    curve
        .errors
        .iter()
        .zip(&curve.residuals)
        .find(|(x, _)| (**x - e).abs() < 1e-9)
        .map(|(_, r)| r.passive.to_degrees())
}

fn cell(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.4}"))
}

/// The table: per method its price and its largest passive-joint residual (deg) at the errors
/// swept. `span` is the largest error swept.
pub fn table(rows: &[Row], mode: Mode, time: f64, span: f64) -> String {
    let price = match mode {
        Mode::Torque => "peak torque (N m)",
        Mode::Position => "peak thdd_m0 (rad/s^2)",
    };
    let mut s = format!(
        "{mode} mode, every method in {time} s; largest passive-joint residual after the motion \
         (deg) with the true k or c off by the given relative error\n"
    );
    let pct = (span * 100.0).round();
    let _ = writeln!(
        s,
        "{:<40} {:>22} {:>9} {:>9} {:>9} {:>11} {:>11} {:>11}",
        "method",
        price,
        "nominal",
        "k -10 %",
        "k +10 %",
        "k +-10 %",
        format!("k +-{pct} %"),
        format!("c +-{pct} %"),
    );
    for r in rows {
        if let Some(why) = &r.does_not_fit {
            let _ = writeln!(s, "{:<40} does not fit: {why}", r.method.to_string());
            continue;
        }
        let _ = writeln!(
            s,
            "{:<40} {:>22.5} {:>9} {:>9} {:>9} {:>11.4} {:>11.4} {:>11.4}",
            r.method.to_string(),
            r.peak,
            cell(at(&r.k_curve, 0.0)),
            cell(at(&r.k_curve, -0.1)),
            cell(at(&r.k_curve, 0.1)),
            worst_within(&r.k_curve, 0.1).to_degrees(),
            worst_within(&r.k_curve, span).to_degrees(),
            worst_within(&r.c_curve, span).to_degrees(),
        );
    }
    s
}

/// The sensitivity plot of one parameter: residual (deg) against the relative error (%), one
/// line per method that fits.
pub fn curves_svg(rows: &[Row], stiffness: bool, title: &str) -> Result<String, PlotError> {
    let name = if stiffness { "k" } else { "c" };
    let mut p = Plot::new(
        title,
        format!("relative error in {name} (%)"),
        "largest passive-joint residual (deg)",
    );
    for r in rows.iter().filter(|r| r.does_not_fit.is_none()) {
        let c = if stiffness { &r.k_curve } else { &r.c_curve };
        p = p.with_series(Series::new(
            r.method.to_string(),
            c.errors.iter().map(|e| 100.0 * e).collect(),
            c.residuals.iter().map(|x| x.passive.to_degrees()).collect(),
        ));
    }
    plot::to_svg(&p, plot::DEFAULT_WIDTH, plot::DEFAULT_HEIGHT)
}
