//! The damped sinusoid `q = e^(-sigma t) (a cos w t + b sin w t) + offset + drift t`, fitted by
//! Levenberg-Marquardt (the `levenberg-marquardt` crate) from a guess without an FFT: the
//! frequency from zero crossings (with hysteresis against noise), the decay from the peaks of
//! successive half cycles, the amplitudes and the line by linear least squares.

use super::{Decay, IdentifyError};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra034 as na;

/// Fewest samples of a decay.
pub const MIN_SAMPLES: usize = 50;

/// Fewest periods of oscillation a decay must show.
pub const MIN_PERIODS: f64 = 3.0;

/// A fitted decay.
#[derive(Clone, Debug, PartialEq)]
pub struct DecayFit {
    /// `sigma = zeta w_n`, 1/s.
    pub sigma: f64,
    /// `w_d = w_n sqrt(1 - zeta^2)`, rad/s.
    pub omega_d: f64,
    /// Amplitude at the first sample, rad.
    pub amplitude: f64,
    /// The offset at the first sample, rad.
    pub offset: f64,
    /// The offset's drift, rad/s.
    pub drift: f64,
    /// RMS of the residual, rad.
    pub residual_rms: f64,
    /// RMS of the fitted oscillation (without its offset and drift) over the record, rad.
    pub signal_rms: f64,
    /// The damped frequency the zero crossings give (the fit's starting point), rad/s.
    pub crossing_omega: f64,
    /// Periods of oscillation in the record.
    pub periods: f64,
    /// Covariance of `(sigma, w_d)`.
    pub cov_sigma_omega: [[f64; 2]; 2],
}

impl DecayFit {
    /// `w_n`, rad/s.
    pub fn omega_n(&self) -> f64 {
        self.omega_d.hypot(self.sigma)
    }

    /// `zeta`.
    pub fn zeta(&self) -> f64 {
        self.sigma / self.omega_n()
    }
}

/// Parameters: `[a, b, sigma, w, offset, drift]`, time from the first sample.
type Params = na::Vector6<f64>;

struct Problem<'a> {
    t: &'a [f64],
    q: &'a [f64],
    x: Params,
}

impl Problem<'_> {
    fn model(&self, t: f64) -> f64 {
        let x = &self.x;
        (-x[2] * t).exp() * (x[0] * (x[3] * t).cos() + x[1] * (x[3] * t).sin()) + x[4] + x[5] * t
    }

    fn jacobian_rows(&self) -> na::OMatrix<f64, na::Dyn, na::U6> {
        let x = &self.x;
        na::OMatrix::<f64, na::Dyn, na::U6>::from_fn(self.t.len(), |i, j| {
            let t = self.t[i];
            let e = (-x[2] * t).exp();
            let (c, s) = ((x[3] * t).cos(), (x[3] * t).sin());
            match j {
                0 => e * c,
                1 => e * s,
                2 => -t * e * (x[0] * c + x[1] * s),
                3 => t * e * (-x[0] * s + x[1] * c),
                4 => 1.0,
                _ => t,
            }
        })
    }
}

impl LeastSquaresProblem<f64, na::Dyn, na::U6> for Problem<'_> {
    type ResidualStorage = na::storage::Owned<f64, na::Dyn>;
    type JacobianStorage = na::storage::Owned<f64, na::Dyn, na::U6>;
    type ParameterStorage = na::storage::Owned<f64, na::U6>;

    fn set_params(&mut self, x: &Params) {
        self.x = *x;
    }

    fn params(&self) -> Params {
        self.x
    }

    fn residuals(&self) -> Option<na::DVector<f64>> {
        Some(na::DVector::from_iterator(
            self.t.len(),
            self.t.iter().zip(self.q).map(|(&t, &q)| self.model(t) - q),
        ))
    }

    fn jacobian(&self) -> Option<na::OMatrix<f64, na::Dyn, na::U6>> {
        Some(self.jacobian_rows())
    }
}

/// Least squares of `y` on the columns of `a` (by SVD).
fn linear_fit(a: &na::DMatrix<f64>, y: &na::DVector<f64>) -> Option<na::DVector<f64>> {
    a.clone().svd(true, true).solve(y, 1e-12).ok()
}

/// Zero crossings of `x` (interpolated times), counted only once the signal has passed `h` on
/// the other side, so that noise near zero does not add crossings.
fn crossings(t: &[f64], x: &[f64], h: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut state = 0.0;
    let mut last_zero = None;
    for i in 0..x.len() {
        if i > 0 && (x[i - 1] <= 0.0) != (x[i] <= 0.0) {
            let f = x[i - 1] / (x[i - 1] - x[i]);
            last_zero = Some(t[i - 1] + f * (t[i] - t[i - 1]));
        }
        let side = if x[i] > h {
            1.0
        } else if x[i] < -h {
            -1.0
        } else {
            continue;
        };
        if state != 0.0 && side != state {
            out.extend(last_zero);
        }
        state = side;
    }
    out
}

/// The starting point: frequency from the crossings, decay from the half cycles' peaks, then
/// amplitudes and line linear.
fn guess(t: &[f64], q: &[f64]) -> Result<(Params, f64), IdentifyError> {
    let n = t.len();
    let line = na::DMatrix::from_fn(n, 2, |i, j| if j == 0 { 1.0 } else { t[i] });
    let y = na::DVector::from_column_slice(q);
    let l = linear_fit(&line, &y).ok_or_else(|| IdentifyError::FitFailed("line".into()))?;
    let x: Vec<f64> = (0..n).map(|i| q[i] - l[0] - l[1] * t[i]).collect();
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let c = crossings(t, &x, 0.1 * peak);
    let duration = t[n - 1];
    if c.len() < 2 {
        return Err(IdentifyError::TooFewPeriods {
            periods: c.len() as f64 / 2.0,
        });
    }
    let half = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let omega = std::f64::consts::PI / half;
    let periods = duration / (2.0 * half);
    if periods < MIN_PERIODS || c.len() < 2 * MIN_PERIODS as usize {
        return Err(IdentifyError::TooFewPeriods { periods });
    }
    // ln of each half cycle's peak against its time: slope -sigma.
    let (mut pt, mut pa) = (Vec::new(), Vec::new());
    for w in c.windows(2) {
        let (i0, i1) = (
            t.partition_point(|&s| s < w[0]),
            t.partition_point(|&s| s < w[1]),
        );
        if let Some((i, v)) = (i0..i1)
            .map(|i| (i, x[i].abs()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|(_, v)| *v > 0.2 * peak)
        {
            pt.push(t[i]);
            pa.push(v.ln());
        }
    }
    let sigma = if pt.len() >= 2 {
        let a = na::DMatrix::from_fn(pt.len(), 2, |i, j| if j == 0 { 1.0 } else { pt[i] });
        linear_fit(&a, &na::DVector::from_vec(pa)).map_or(0.0, |s| -s[1])
    } else {
        0.0
    };
    let basis = na::DMatrix::from_fn(n, 4, |i, j| {
        let e = (-sigma * t[i]).exp();
        match j {
            0 => e * (omega * t[i]).cos(),
            1 => e * (omega * t[i]).sin(),
            2 => 1.0,
            _ => t[i],
        }
    });
    let ab = linear_fit(&basis, &y).ok_or_else(|| IdentifyError::FitFailed("amplitudes".into()))?;
    Ok((
        Params::new(ab[0], ab[1], sigma, omega, ab[2], ab[3]),
        periods,
    ))
}

/// The damped frequency from the zero crossings of the record less the fitted offset and drift,
/// counted where the fitted envelope stands above eight times the residual RMS (so that noise
/// around a decayed signal adds no crossings), with hysteresis at half that (noise seldom reaches four standard deviations); NaN if that part of
/// the record has fewer than three crossings.
fn crossing_omega(t: &[f64], q: &[f64], x: &Params, residual_rms: f64) -> f64 {
    let amplitude = x[0].hypot(x[1]);
    let end = t.partition_point(|&t| amplitude * (-x[2] * t).exp() > 8.0 * residual_rms);
    let centred: Vec<f64> = (0..end).map(|i| q[i] - x[4] - x[5] * t[i]).collect();
    let c = crossings(&t[..end], &centred, 4.0 * residual_rms);
    match (c.first(), c.last()) {
        (Some(a), Some(b)) if c.len() >= 3 => std::f64::consts::PI * (c.len() - 1) as f64 / (b - a),
        _ => f64::NAN,
    }
}

/// Fits the damped sinusoid to `decay`.
///
/// # Errors
/// [`IdentifyError::TooFewPeriods`] below [`MIN_PERIODS`], [`IdentifyError::FitFailed`] if the fit does not converge.
pub fn fit_decay(decay: &Decay) -> Result<DecayFit, IdentifyError> {
    let t0 = decay.t[0];
    let t: Vec<f64> = decay.t.iter().map(|s| s - t0).collect();
    let (x0, _) = guess(&t, &decay.q)?;
    let problem = Problem {
        t: &t,
        q: &decay.q,
        x: x0,
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return Err(IdentifyError::FitFailed(format!(
            "{:?}",
            report.termination
        )));
    }
    let x = problem.x;
    let (m, p) = (t.len(), 6);
    let rss: f64 = problem.residuals().map_or(f64::NAN, |r| r.norm_squared());
    let s2 = rss / (m - p) as f64;
    let jac = problem.jacobian_rows();
    let cov = (jac.transpose() * &jac)
        .try_inverse()
        .ok_or_else(|| IdentifyError::FitFailed("singular normal matrix".into()))?
        * s2;
    let sigma = x[2];
    let omega_d = x[3].abs();
    let signal_ss: f64 = t
        .iter()
        .map(|&t| {
            let e = (-sigma * t).exp();
            (e * (x[0] * (x[3] * t).cos() + x[1] * (x[3] * t).sin())).powi(2)
        })
        .sum();
    let fit = DecayFit {
        sigma,
        omega_d,
        amplitude: x[0].hypot(x[1]),
        offset: x[4],
        drift: x[5],
        residual_rms: (rss / m as f64).sqrt(),
        signal_rms: (signal_ss / m as f64).sqrt(),
        crossing_omega: crossing_omega(&t, &decay.q, &x, (rss / m as f64).sqrt()),
        periods: omega_d * t[m - 1] / std::f64::consts::TAU,
        cov_sigma_omega: [[cov[(2, 2)], cov[(2, 3)]], [cov[(3, 2)], cov[(3, 3)]]],
    };
    Ok(fit)
}
