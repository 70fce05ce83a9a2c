//! Whether a fitted decay can carry the numbers it gives: the fit judges itself before `identify`
//! prints `k` and `c` as results, and before `--write` puts them into a robot file.
//!
//! Two kinds of doubt:
//! - **refusals**, from the record alone: no decay, a residual that is not small against the oscillation
//!   (noise fitted as signal), zero crossings that disagree with the fitted frequency (no single
//!   mode), too few samples per period, or too few periods. Such a fit is printed for diagnosis,
//!   marked refused, never written, and the command fails.
//! - **suspicions**, against the robot file: a `k` or `c` far from the file's, or a frequency the
//!   file predicts above the record's Nyquist frequency. A time column in ms (`k` then comes out
//!   1e-6 of the truth) or an aliased record (sampled below twice the true frequency, which then
//!   shows as a clean, wrong one) give exactly these. They are printed as warnings, and `--write`
//!   refuses them unless `--force` says the file's value was only a guess.

use super::DecayFit;

/// The largest residual RMS against the fitted oscillation's RMS: beyond a third, the record is
/// mostly noise and the fitted frequency and decay are not supported by it.
pub const MAX_NOISE_RATIO: f64 = 1.0 / 3.0;

/// The largest relative difference between the frequency of the zero crossings (where the
/// signal stands above the noise) and the fitted one: a free decay of one mode has both the same
/// to well under this.
pub const MAX_FREQUENCY_DISAGREEMENT: f64 = 0.05;

/// Fewest samples per fitted period. Near the Nyquist limit (2) a sinusoid is no longer resolved
/// well enough to fit its decay.
pub const MIN_SAMPLES_PER_PERIOD: f64 = 6.0;

/// The factor by which `k` may differ from the robot file's before it is suspected.
pub const STIFFNESS_FACTOR: f64 = 4.0;

/// The factor by which `c` may differ from the robot file's before it is suspected (damping is
/// the less well known of the two).
pub const DAMPING_FACTOR: f64 = 10.0;

/// What the fit says about itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdict {
    /// Why the record cannot support the fit; empty when it can.
    pub refusals: Vec<String>,
    /// Why the result disagrees with the robot file in a way that suggests a bad record.
    pub suspicions: Vec<String>,
}

impl Verdict {
    /// Whether the fit may be printed as a result.
    pub fn accepted(&self) -> bool {
        self.refusals.is_empty()
    }
}

/// What the robot file says about the joint, to judge the fit against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileValues {
    /// The file's `k`, N m/rad.
    pub stiffness: f64,
    /// The file's `c`, N m s/rad.
    pub damping: f64,
    /// The inertia the joint turns, kg m^2.
    pub inertia: f64,
}

/// Judges `fit`, whose identified values are `k` and `c`, of a record sampled every `dt` s.
pub fn judge(fit: &DecayFit, dt: f64, (k, c): (f64, f64), file: FileValues) -> Verdict {
    let mut v = Verdict::default();
    let decays = fit.sigma > 0.0; // false for NaN too
    if !decays {
        v.refusals.push(format!(
            "the oscillation does not decay (fitted damping ratio {:.2e} <= 0: it {}): a free \
             passive joint with a damper decays; check that the motors are held still and the \
             record is of the passive joint",
            fit.zeta(),
            if fit.sigma < 0.0 {
                "grows"
            } else {
                "keeps its amplitude"
            }
        ));
    }
    let noise = fit.residual_rms / fit.signal_rms;
    let quiet = noise <= MAX_NOISE_RATIO;
    if !quiet {
        v.refusals.push(format!(
            "the fit's residual RMS ({:.3e} deg) is {:.0} % of the fitted oscillation's RMS \
             ({:.3e} deg), above {:.0} %: the record is mostly noise, or not a free decay",
            fit.residual_rms.to_degrees(),
            100.0 * noise,
            fit.signal_rms.to_degrees(),
            100.0 * MAX_NOISE_RATIO
        ));
    }
    let disagreement = fit.crossing_omega / fit.omega_d - 1.0;
    let agree = disagreement.abs() <= MAX_FREQUENCY_DISAGREEMENT;
    if !agree {
        v.refusals.push(format!(
            "the zero crossings above the noise give {:.4} Hz and the fit {:.4} Hz ({:+.1} % \
             apart, more than {:.0} %; NaN: too few crossings above the noise): the record is \
             not one decaying mode",
            fit.crossing_omega / core::f64::consts::TAU,
            fit.omega_d / core::f64::consts::TAU,
            100.0 * disagreement,
            100.0 * MAX_FREQUENCY_DISAGREEMENT
        ));
    }
    let per_period = core::f64::consts::TAU / (fit.omega_d * dt);
    let resolved = per_period >= MIN_SAMPLES_PER_PERIOD;
    if !resolved {
        v.refusals.push(format!(
            "{per_period:.1} samples per period of the fitted {:.4} Hz: at least \
             {MIN_SAMPLES_PER_PERIOD} are needed; sample faster than {:.4} Hz",
            fit.omega_d / core::f64::consts::TAU,
            MIN_SAMPLES_PER_PERIOD * fit.omega_d / core::f64::consts::TAU
        ));
    }
    let long_enough = fit.periods >= super::MIN_PERIODS;
    if !long_enough {
        v.refusals.push(format!(
            "the fitted frequency gives {:.1} periods in the record: at least {} are needed",
            fit.periods,
            super::MIN_PERIODS
        ));
    }
    suspect(&mut v, dt, (k, c), file);
    v
}

/// The suspicions against the file (see the module docs).
fn suspect(v: &mut Verdict, dt: f64, (k, c): (f64, f64), file: FileValues) {
    let file_hz = (file.stiffness / file.inertia).sqrt() / core::f64::consts::TAU;
    let nyquist = 0.5 / dt;
    let hint = "a time column in ms instead of s, or a record sampled below twice the joint's \
                true frequency (aliased), give such a value";
    let ratio = k / file.stiffness;
    if !(1.0 / STIFFNESS_FACTOR..=STIFFNESS_FACTOR).contains(&ratio) {
        v.suspicions.push(format!(
            "k is {ratio:.3e} times the robot file's {:.4e} N m/rad (more than a factor of \
             {STIFFNESS_FACTOR}): {hint}",
            file.stiffness
        ));
    }
    let ratio = c / file.damping;
    if file.damping > 0.0 && !(1.0 / DAMPING_FACTOR..=DAMPING_FACTOR).contains(&ratio) {
        v.suspicions.push(format!(
            "c is {ratio:.3e} times the robot file's {:.4e} N m s/rad (more than a factor of \
             {DAMPING_FACTOR})",
            file.damping
        ));
    }
    if file_hz > nyquist {
        v.suspicions.push(format!(
            "the robot file's k and J give {file_hz:.4} Hz, above the record's Nyquist frequency \
             {nyquist:.4} Hz (samples every {dt:e} s): if the file is near the truth, the record \
             is aliased; sample faster than {:.4} Hz",
            2.0 * MIN_SAMPLES_PER_PERIOD * file_hz
        ));
    }
}
