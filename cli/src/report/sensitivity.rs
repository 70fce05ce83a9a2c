//! How the residual vibration grows when the real springs and dampers differ from the model's:
//! curves of the residual against a relative error in every stiffness `k` and, apart, in every
//! damping coefficient `c`, for each law on the damped flat output, and a heat map over both
//! errors for one law. Each point simulates the true arm under the torques planned on the nominal
//! one, through `flatarm::experiments::sweep`, in parallel.

use super::paper::Named;
use super::runs::{Run, job_of};
use super::{MotionSpec, ReportError, figure};
use crate::datasheet::Figure;
use crate::plot::{self, HeatMap, Plot, Series};
use flatarm::FlatRobot;
use flatarm::experiments::job::{Job, JobError};
use flatarm::experiments::sweep::{self, Command, Parameter, SweepError, SweepOptions, Trial};
use flatarm::motion::laws::Law;
use flatarm::motion::laws::Motion;
use flatarm::motion::simulate::SimOptions;

/// The grids of the sensitivity figures.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityOptions {
    /// The relative errors of the curves (`-0.3` is 30 % too low), in increasing order.
    pub curve_errors: Vec<f64>,
    /// The relative errors along each axis of the heat map, in increasing order.
    pub map_errors: Vec<f64>,
    /// The law of the heat map; `None`: the exact law if a scenario has it, else the first.
    pub law: Option<Law>,
    /// A residual a user may accept, deg: the datasheet gives the range of stiffness errors that
    /// keeps each law below it.
    pub tolerance_deg: f64,
}

impl Default for SensitivityOptions {
    /// -30 % to +30 %: in steps of 5 % for the curves, 10 % for the map; 0.1 deg accepted.
    fn default() -> Self {
        SensitivityOptions {
            curve_errors: (-6..=6).map(|i| i as f64 * 0.05).collect(),
            map_errors: (-3..=3).map(|i| i as f64 * 0.1).collect(),
            law: None,
            tolerance_deg: 0.1,
        }
    }
}

/// The residual of one law against the stiffness and the damping errors.
#[derive(Clone, Debug, PartialEq)]
pub struct LawSensitivity {
    /// The index of the law's scenario (its colour).
    pub scenario: usize,
    /// The scenario's label.
    pub label: String,
    /// The residuals at each curve error in `k`.
    pub k: sweep::Curve,
    /// The same at each curve error in `c`.
    pub c: sweep::Curve,
    /// The largest `e` such that every stiffness error in `-e..=e` leaves at most the accepted
    /// residual (linear between grid points); `None` when not even the nominal arm does.
    pub k_tolerance: Option<f64>,
}

/// The computed sensitivity of a report.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensitivity {
    /// The options it was computed with.
    pub options: SensitivityOptions,
    /// One entry per law on the damped flat output (or the heat map's law alone).
    pub curves: Vec<LawSensitivity>,
    /// The index of the heat map's scenario.
    pub map_scenario: usize,
    /// The heat map's law, as its scenario's label.
    pub map_label: String,
    /// The residuals over `map_errors` in `k` times `map_errors` in `c`; `None` without runs.
    pub map: Option<sweep::SensitivityMap>,
}

/// Why a point of the sensitivity could not be computed: the plan, or a simulation.
enum Failure {
    Job(JobError),
    Sweep(SweepError),
}

impl From<JobError> for Failure {
    fn from(e: JobError) -> Self {
        Failure::Job(e)
    }
}

/// The passive residuals of a sweep, deg.
pub(crate) fn degrees(residuals: &[sweep::Residual]) -> Vec<f64> {
    residuals.iter().map(|r| r.passive.to_degrees()).collect()
}

/// The trial of `job` on `robot`: the true arm driven by the nominal plan's torques, open loop.
fn trial<'a, R: FlatRobot + Sync + ?Sized>(
    robot: &'a R,
    job: &'a Job,
    motion: &'a Motion<'a, R>,
) -> Trial<'a, R> {
    Trial {
        robot,
        command: Command::Torques(motion),
        start: &job.start,
        target: &job.end,
        end_time: motion.end_time(),
        options: SweepOptions {
            window: job.window,
            rate: None,
            sim: SimOptions {
                output_dt: job.output_dt,
                ..SimOptions::default()
            },
        },
    }
}

/// Each grid of relative errors must be non-empty and increasing (the plots' axes), and each
/// error one the sweeps take ([`sweep::check_error`]: a stiffness error is the stricter).
fn check_grids(options: &SensitivityOptions) -> Result<(), ReportError> {
    for (grid, errors) in [
        ("curve_errors", &options.curve_errors),
        ("map_errors", &options.map_errors),
    ] {
        let increasing = errors.windows(2).all(|w| w[0] < w[1]);
        let valid = |e: &f64| sweep::check_error(Parameter::Stiffness, *e).is_ok();
        if errors.is_empty() || !increasing || !errors.iter().all(valid) {
            return Err(ReportError::Grid {
                grid,
                errors: errors.clone(),
            });
        }
    }
    Ok(())
}

impl Sensitivity {
    /// Simulates every point of the curves and the heat map.
    pub(super) fn compute(
        robot: &(dyn FlatRobot + Sync),
        name: &str,
        motion: &MotionSpec,
        runs: &[Run],
        options: &SensitivityOptions,
    ) -> Result<Sensitivity, ReportError> {
        check_grids(options)?;
        let map_scenario = options
            .law
            .or(Some(Law::Exact))
            .and_then(|l| runs.iter().position(|(s, _)| s.law == l))
            .unwrap_or(0);
        let mut on_w: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].0.law.robustness().is_some())
            .collect();
        if on_w.is_empty() && !runs.is_empty() {
            on_w.push(map_scenario);
        }
        let fail = |i: usize| {
            let scenario = format!("sensitivity of {}", runs[i].0.label());
            let robot = name.to_string();
            move |source| match source {
                Failure::Job(e) => ReportError::Job {
                    robot,
                    scenario,
                    source: Box::new(e),
                },
                Failure::Sweep(e) => ReportError::Sweep {
                    robot,
                    scenario,
                    source: Box::new(e),
                },
            }
        };
        let errors = &options.curve_errors;
        let mut curves = Vec::new();
        for i in on_w {
            let job = job_of(motion, &runs[i].0);
            let planned = job.motion(robot).map_err(|e| fail(i)(e.into()))?;
            let trial = trial(robot, &job, &planned);
            let curve = |parameter| sweep::curve(&trial, parameter, errors, &sweep::no_progress);
            let k = curve(Parameter::Stiffness).map_err(|e| fail(i)(Failure::Sweep(e)))?;
            let c = curve(Parameter::Damping).map_err(|e| fail(i)(Failure::Sweep(e)))?;
            let k_tolerance = tolerance(errors, &degrees(&k.residuals), options.tolerance_deg);
            curves.push(LawSensitivity {
                scenario: i,
                label: runs[i].0.label(),
                k,
                c,
                k_tolerance,
            });
        }
        let (map_label, map) = match runs.get(map_scenario) {
            Some((s, _)) => {
                let job = job_of(motion, s);
                let planned = job
                    .motion(robot)
                    .map_err(|e| fail(map_scenario)(e.into()))?;
                let grid = &options.map_errors;
                let map = sweep::map(
                    &trial(robot, &job, &planned),
                    grid,
                    grid,
                    &sweep::no_progress,
                )
                .map_err(|e| fail(map_scenario)(Failure::Sweep(e)))?;
                (s.label(), Some(map))
            }
            None => (String::new(), None),
        };
        Ok(Sensitivity {
            options: options.clone(),
            curves,
            map_scenario,
            map_label,
            map,
        })
    }
}

/// The largest `e` with `values <= limit` over `-e..=e`, linear between the grid's points, from
/// the point nearest to 0 outward; `None` when that point is already above `limit`.
pub fn tolerance(errors: &[f64], values: &[f64], limit: f64) -> Option<f64> {
    let centre = (0..errors.len()).min_by(|&a, &b| errors[a].abs().total_cmp(&errors[b].abs()))?;
    let within = |v: f64| v <= limit; // false for NaN
    if !within(values[centre]) {
        return None;
    }
    // Where the curve first crosses `limit` walking from the centre towards `step`.
    let reach = |step: isize| {
        let mut i = centre;
        loop {
            let j = i as isize + step;
            if j < 0 || j as usize >= errors.len() {
                return errors[i].abs();
            }
            let j = j as usize;
            if !within(values[j]) {
                let f = if values[j].is_finite() {
                    (limit - values[i]) / (values[j] - values[i])
                } else {
                    0.0
                };
                return (errors[i] + f * (errors[j] - errors[i])).abs();
            }
            i = j;
        }
    };
    Some(reach(-1).min(reach(1)))
}

/// The sensitivity figures: the curves in `k` and in `c`, and the heat map.
pub(super) fn figures(
    name: &str,
    motion: &MotionSpec,
    s: &Sensitivity,
) -> Result<Vec<Named>, ReportError> {
    let percent: Vec<f64> = s.options.curve_errors.iter().map(|e| 100.0 * e).collect();
    let tf = motion.time();
    let mut out = Vec::new();
    for (what, symbol, file) in [
        ("stiffness", "k", "sensitivity_k"),
        ("damping", "c", "sensitivity_c"),
    ] {
        let mut pl = Plot::new(
            format!("{name}: residual against an error in the {what} {symbol}"),
            format!("error in {symbol} (%)"),
            "largest passive residual (deg)",
        );
        for c in &s.curves {
            let v = degrees(&if symbol == "k" { &c.k } else { &c.c }.residuals);
            pl = pl.with_series(
                Series::new(c.label.clone(), percent.clone(), v).with_style(c.scenario),
            );
        }
        let caption = format!(
            "The largest rotation of a passive joint after t_f = {tf} s when every real {what} is \
             the model's times (1 + error), under torques planned on the model; one line per law on \
             the damped flat output, in its colour of the other plots."
        );
        out.push((file.to_string(), figure(&pl, &caption)?));
    }
    out.push(("sensitivity_map".into(), heat_map(name, tf, s)?));
    Ok(out)
}

/// Whether the positive values span more than a decade (then colours follow their logarithm).
fn spans_decades(values: &[f64]) -> bool {
    let positive = values.iter().copied().filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    lo.is_finite() && hi > 10.0 * lo
}

fn heat_map(name: &str, tf: f64, s: &Sensitivity) -> Result<Figure, ReportError> {
    let percent: Vec<f64> = s.options.map_errors.iter().map(|e| 100.0 * e).collect();
    // The runtime's map has a row per error in k; the plot a row per error in c (its y axis).
    let values: Vec<f64> = match &s.map {
        Some(m) => (0..m.c_errors.len())
            .flat_map(|r| (0..m.k_errors.len()).map(move |j| (j, r)))
            .map(|(j, r)| m.at(j, r).map_or(f64::NAN, |x| x.passive.to_degrees()))
            .collect(),
        None => Vec::new(),
    };
    let map = HeatMap {
        title: format!("{name}: residual over the errors in k and c"),
        x_label: "error in k (%)".into(),
        y_label: "error in c (%)".into(),
        value_label: "residual (deg)".into(),
        x: percent.clone(),
        y: percent,
        log: spans_decades(&values),
        values,
    };
    let svg =
        plot::heatmap_svg(&map, plot::DEFAULT_WIDTH, plot::DEFAULT_HEIGHT).map_err(|source| {
            ReportError::Plot {
                title: map.title.clone(),
                source,
            }
        })?;
    Ok(Figure {
        title: map.title,
        caption: format!(
            "{}: the largest passive-joint residual after t_f = {tf} s (deg, written in each cell; \
             {} colours) for every pair of relative errors in the stiffnesses and the damping \
             coefficients.",
            s.map_label,
            if map.log { "logarithmic" } else { "linear" }
        ),
        svg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tape_robot::TapeRobot;

    #[test]
    fn bad_grids_are_clear_errors() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/2dof.yaml");
        let robot = TapeRobot::load(&root, "robots/2dof.yaml").unwrap();
        let motion = MotionSpec::rest_to_rest(vec![0.0, 0.0], vec![90.0, 0.0], 1.0, 0.5);
        for (curve, map) in [
            (vec![], vec![0.0]),
            (vec![0.1, 0.0], vec![0.0]),
            (vec![0.0], vec![-1.0, 0.0]),
            (vec![0.0], vec![f64::NAN]),
        ] {
            let options = SensitivityOptions {
                curve_errors: curve,
                map_errors: map,
                ..SensitivityOptions::default()
            };
            let e = Sensitivity::compute(&robot, "paper_2dof", &motion, &[], &options).unwrap_err();
            assert!(matches!(e, ReportError::Grid { .. }), "{e}");
            assert!(
                e.to_string()
                    .contains("increasing relative errors above -1"),
                "{e}"
            );
        }
    }

    #[test]
    fn tolerance_interpolates_from_the_centre_outward() {
        let e = [-0.2, -0.1, 0.0, 0.1, 0.2];
        // 0.3 reached a quarter of the way from 0.1 to 0.2 on the right, never on the left.
        let t = tolerance(&e, &[0.2, 0.1, 0.0, 0.2, 0.6], 0.3).unwrap();
        assert!((t - 0.125).abs() < 1e-12, "{t}");
        assert_eq!(tolerance(&e, &[0.0; 5], 0.3), Some(0.2), "the whole grid");
        assert_eq!(tolerance(&e, &[0.0, 0.0, 0.5, 0.0, 0.0], 0.3), None);
        assert_eq!(
            tolerance(&e, &[f64::NAN, 0.0, 0.0, 0.0, 0.0], 0.3),
            Some(0.1)
        );
        assert_eq!(tolerance(&[], &[], 0.3), None);
    }
}
