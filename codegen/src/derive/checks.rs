//! Checks of a derived model: every emitted constant must be a finite number, and a design that
//! builds but looks wrong (units off by 1000) gets a warning.

use flatarm_core::mass::LinkMass;
use flatarm_core::tail::TailLaw;

use crate::error::Error;
use crate::expr::{Graph, Id};
use crate::model::Robot;
use flatarm_core::fmt::Sig;

/// Every named constant, tail coefficient and tail inertia must be a finite number: values that
/// pass validation one by one can still overflow (`com: 1e200` makes `J_1` infinite) or underflow
/// (masses of 1e-308 kg make `J_k` zero) when combined, and then no law can be emitted.
pub(crate) fn finite(
    robot: &Robot,
    g: &Graph,
    tail: &[TailLaw<Id>],
    tail_inertias: &[f64],
) -> Result<(), Error> {
    let fail = |what: String| {
        Err(Error::single(
            &robot.file,
            "",
            None,
            format!(
                "{what}: the description's numbers overflow or underflow double precision when combined; \
                 flatarm expects SI units (kg, m, kg m^2, N m/rad, N m s/rad) of a physical arm"
            ),
        ))
    };
    for s in g.symbols() {
        if !s.value.is_finite() {
            return fail(format!("the derived constant {} is {}", s.name, s.value));
        }
    }
    for t in tail {
        for (d, &c) in t.torque.iter().enumerate() {
            let v = g.eval(c, &[]);
            if !v.is_finite() {
                return fail(format!(
                    "the {} law's coefficient of y1^({d}) is {v}",
                    t.law.suffix()
                ));
            }
        }
    }
    for (i, w) in tail_inertias.windows(2).enumerate() {
        if !(w[0].is_finite() && w[0] - w[1] > 0.0 && w[1] > 0.0) {
            return fail(format!(
                "the tail inertias I*_{} = {:e} and I*_{} = {:e} must be finite with I*_{} > I*_{} > 0 (eq. 19)",
                robot.motors() + i,
                w[0],
                robot.motors() + i + 1,
                w[1],
                robot.motors() + i,
                robot.motors() + i + 1
            ));
        }
    }
    Ok(())
}

/// Natural frequencies outside this band (Hz) are reported as implausible.
pub const PLAUSIBLE_FREQUENCY_HZ: (f64, f64) = (0.01, 1000.0);

/// Warnings for a design that builds but looks wrong: the usual cause is units off by 1000
/// (mm for m, g for kg, N mm for N m).
pub(crate) fn plausibility(
    robot: &Robot,
    props: &[LinkMass],
    natural_frequency: Option<f64>,
) -> Vec<String> {
    let mut out = Vec::new();
    let units = "flatarm expects SI units (kg, m, kg m^2, N m/rad, N m s/rad): are some values in g, mm or N mm?";
    let (lo, hi) = PLAUSIBLE_FREQUENCY_HZ;
    let n = robot.dof();
    let mut frequencies: Vec<(String, f64)> = Vec::new();
    if let Some(w) = natural_frequency {
        frequencies.push(("the tail's natural frequency (eq. 19)".into(), w));
    }
    for (i, pj) in robot.passive.iter().enumerate() {
        let joint = robot.passive_joint(i);
        let j = props[joint - 1].inertia;
        frequencies.push((
            format!("passive joint {joint}'s frequency with the motors locked"),
            (pj.stiffness / j).sqrt(),
        ));
    }
    for (what, w) in frequencies {
        let hz = w / std::f64::consts::TAU;
        if !(lo..=hi).contains(&hz) {
            out.push(format!(
                "{}: {what} is {} Hz, outside the plausible {lo} to {hi} Hz; {units}",
                robot.file,
                Sig(hz)
            ));
        }
    }
    for (k, l) in robot.links.iter().enumerate().take(n) {
        if l.length > 10.0 {
            out.push(format!(
                "{}: links[{k}].length is {} m; {units}",
                robot.file,
                Sig(l.length)
            ));
        }
        if l.mass > 1000.0 {
            out.push(format!(
                "{}: links[{k}].mass is {} kg; {units}",
                robot.file,
                Sig(l.mass)
            ));
        }
    }
    out
}
