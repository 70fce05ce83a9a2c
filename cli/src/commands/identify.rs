//! `flatarm identify`: a passive joint's stiffness and damping from a free decay of its angle.

use super::{load, out};
use anyhow::{Result, bail};
use flatarm::FlatRobot;
use flatarm_cli::identify::{self, Decay, Identified};
use std::path::Path;

/// Fits the decay in `csv`, prints `k` and `c` with their uncertainty and the fit's verdict on
/// itself, and writes them into the robot file (`write`) or prints the line to paste. A refused
/// fit is printed, never written, and fails; a suspected one is written only with `force`.
pub fn run(path: &Path, csv: &Path, joint: Option<usize>, write: bool, force: bool) -> Result<()> {
    let robot = load(path)?;
    let spec = robot.spec();
    let joint = joint.unwrap_or(spec.dof());
    let decay = identify::read_decay(csv)?;
    let id = identify::identify(&spec, joint, &decay)?;
    let (k, c) = (id.stiffness.0, id.damping.0);
    let mut text = fit_text(&spec, joint, &id, &decay);
    let verdict = &id.verdict;
    if !verdict.accepted() {
        // The fit is shown so that the record can be judged, but it is not a result.
        out(&text)?;
        bail!(
            "the decay in {} cannot support k and c ({} reason(s) above); nothing was written",
            csv.display(),
            verdict.refusals.len()
        );
    }
    if write && !verdict.suspicions.is_empty() && !force {
        out(&text)?;
        bail!(
            "not writing {}: the fit disagrees with the file as a bad record would (see the \
             warnings); check the record, or pass --force if the file's values were only a guess",
            path.display()
        );
    }
    if write {
        // The fit is printed before the file is touched, so that a failed write loses nothing.
        out(&text)?;
        let file = path.display().to_string();
        let yaml = flatarm_cli::io::read_text(path)?;
        let edited = identify::set_passive_joint(&yaml, &file, joint, k, c)?;
        flatarm_cli::io::write_atomic(path, edited.as_bytes())?;
        return out(&format!(
            "wrote {file}: stiffness and damping of joint {joint} (comments and layout kept)\n"
        ));
    }
    text += &format!(
        "paste into passive_joints (or run again with --write):\n  - {{ joint: {joint}, \
         stiffness: {k:.4e}, damping: {c:.4e} }}\n"
    );
    out(&text)
}

/// The fit as a user reads it: the record, `k` and `c` with their uncertainty against the file's,
/// and the fit's verdict on itself.
fn fit_text(spec: &flatarm::Spec, joint: usize, id: &Identified, decay: &Decay) -> String {
    let fit = &id.fit;
    let (k, sk) = id.stiffness;
    let (c, sc) = id.damping;
    let i = joint - spec.motors() - 1;
    let was = spec.passive[i];
    let held = if spec.passive_count() > 1 {
        format!(
            ", links {joint}..={} as one body: the other passive joints clamped",
            spec.dof()
        )
    } else {
        String::new()
    };
    let mut text = format!(
        "{}, passive joint {joint} (J = {:.4e} kg m^2 with the motors held{held}):\n  \
         fit of {} samples: {:.4} Hz damped, zeta = {:.4e}, {:.1} periods, amplitude {:.4} deg, \
         residual RMS {:.2e} deg, drift {:.2e} deg/s\n  \
         stiffness k = {k:.4e} N m/rad +- {sk:.2e} ({:.3} %; the file has {:.4e}, {:+.2} %)\n  \
         damping   c = {c:.4e} N m s/rad +- {sc:.2e} ({:.2} %; the file has {:.4e}, {:+.2} %)\n",
        spec.name,
        id.inertia,
        decay.t.len(),
        fit.omega_d / std::f64::consts::TAU,
        fit.zeta(),
        fit.periods,
        fit.amplitude.to_degrees(),
        fit.residual_rms.to_degrees(),
        fit.drift.to_degrees(),
        100.0 * sk / k,
        was.stiffness,
        100.0 * (k / was.stiffness - 1.0),
        100.0 * sc / c,
        was.damping,
        100.0 * (c / was.damping - 1.0),
    );
    for why in &id.verdict.refusals {
        text += &format!("  REFUSED: {why}\n");
    }
    for why in &id.verdict.suspicions {
        text += &format!("  warning: {why}\n");
    }
    text
}
