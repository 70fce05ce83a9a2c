//! What a user reads after a simulation: residual vibration, frequency, settling time, peaks,
//! RMS and end-effector errors.
//!
//! Pure functions over sampled signals: a signal is a pair of slices `t` (s, strictly
//! increasing) and `x` (any unit) of the same length, so these do not depend on the simulator's
//! types. Intervals `[from, to]` are closed and select the samples whose time lies in them.

/// Why a metric could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// `t` and `x` have different lengths.
    #[error("the signal has {t} times but {x} values: give one value per sample time")]
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `x`.
        x: usize,
    },
    /// The signal has no samples.
    #[error("the signal has no samples: give at least one")]
    Empty,
    /// A time or a value is NaN or infinite.
    #[error("sample {index} has {what} {value}: every time and value must be finite")]
    NonFinite {
        /// `"time"` or `"value"`.
        what: &'static str,
        /// Index of the sample.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// The times are not strictly increasing.
    #[error(
        "sample {index} is not later than sample {}: sample times must be strictly increasing",
        .index.saturating_sub(1)
    )]
    NotIncreasing {
        /// Index of the first sample whose time is not after the previous one.
        index: usize,
    },
    /// An interval bound is NaN, or `from > to`.
    #[error("interval [{from}, {to}] s is not valid: the bounds must be numbers with from <= to")]
    BadInterval {
        /// Start of the interval, s.
        from: f64,
        /// End of the interval, s.
        to: f64,
    },
    /// No sample lies in the interval.
    #[error("no sample lies in [{from}, {to}] s: the signal covers [{first}, {last}] s")]
    EmptyInterval {
        /// Start of the interval, s.
        from: f64,
        /// End of the interval, s.
        to: f64,
        /// First sample time, s.
        first: f64,
        /// Last sample time, s.
        last: f64,
    },
    /// A settling band is not a positive finite number.
    #[error("settling band {band} is not valid: it must be a finite number greater than 0")]
    BadBand {
        /// The band given.
        band: f64,
    },
    /// A target or reference value (such as `t_f`) is NaN or infinite.
    #[error("{what} is {value}: it must be a finite number")]
    BadReference {
        /// Which value.
        what: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Checks that `t` and `x` form a signal: same nonzero length, finite, `t` strictly increasing.
///
/// # Errors
/// [`MetricsError::LengthMismatch`], [`MetricsError::Empty`], [`MetricsError::NonFinite`],
/// [`MetricsError::NotIncreasing`].
pub fn check_signal(t: &[f64], x: &[f64]) -> Result<(), MetricsError> {
    if t.len() != x.len() {
        return Err(MetricsError::LengthMismatch {
            t: t.len(),
            x: x.len(),
        });
    }
    if t.is_empty() {
        return Err(MetricsError::Empty);
    }
    for (index, (&ti, &xi)) in t.iter().zip(x).enumerate() {
        if !ti.is_finite() {
            return Err(MetricsError::NonFinite {
                what: "time",
                index,
                value: ti,
            });
        }
        if !xi.is_finite() {
            return Err(MetricsError::NonFinite {
                what: "value",
                index,
                value: xi,
            });
        }
        if index > 0 && ti <= t[index - 1] {
            return Err(MetricsError::NotIncreasing { index });
        }
    }
    Ok(())
}

fn check_reference(what: &'static str, value: f64) -> Result<(), MetricsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MetricsError::BadReference { what, value })
    }
}

/// The samples of a checked signal whose times lie in `[from, to]` (either bound may be
/// infinite).
///
/// # Errors
/// Those of [`check_signal`], [`MetricsError::BadInterval`] if a bound is NaN or `from > to`,
/// [`MetricsError::EmptyInterval`] if no sample lies in the interval.
pub fn window<'a>(
    t: &'a [f64],
    x: &'a [f64],
    from: f64,
    to: f64,
) -> Result<(&'a [f64], &'a [f64]), MetricsError> {
    check_signal(t, x)?;
    if from.is_nan() || to.is_nan() || from > to {
        return Err(MetricsError::BadInterval { from, to });
    }
    let start = t.partition_point(|&ti| ti < from);
    let end = t.partition_point(|&ti| ti <= to);
    if start >= end {
        return Err(MetricsError::EmptyInterval {
            from,
            to,
            first: t[0],
            last: t[t.len() - 1],
        });
    }
    Ok((&t[start..end], &x[start..end]))
}

/// Residual vibration of a signal over an interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// `max x - min x` over the interval.
    pub peak_to_peak: f64,
    /// `max |x - target|` over the interval: the largest departure from the planned final
    /// value.
    pub max_deviation: f64,
    /// Number of samples in the interval.
    pub samples: usize,
}

/// Residual vibration after the motion: over `[from, to]` (typically `from = t_f` and `to` a
/// window later), the peak-to-peak of `x` and its largest departure from `target`, the planned
/// final value.
///
/// # Errors
/// Those of [`window`], and [`MetricsError::BadReference`] for a non-finite `target`.
pub fn residual_vibration(
    t: &[f64],
    x: &[f64],
    target: f64,
    from: f64,
    to: f64,
) -> Result<Residual, MetricsError> {
    check_reference("target", target)?;
    let (_, xs) = window(t, x, from, to)?;
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let max_deviation = xs.iter().map(|v| (v - target).abs()).fold(0.0, f64::max);
    Ok(Residual {
        peak_to_peak: hi - lo,
        max_deviation,
        samples: xs.len(),
    })
}

/// The worst [`residual_vibration`] of several signals on the same times (the passive joints of
/// one run): the largest peak-to-peak and the largest departure, each over all of them.
///
/// # Errors
/// As [`residual_vibration`], for the first signal that fails.
pub fn worst_residual<'a>(
    t: &[f64],
    signals: impl IntoIterator<Item = (&'a [f64], f64)>,
    from: f64,
    to: f64,
) -> Result<Residual, MetricsError> {
    let mut worst = Residual {
        peak_to_peak: 0.0,
        max_deviation: 0.0,
        samples: 0,
    };
    for (x, target) in signals {
        let r = residual_vibration(t, x, target, from, to)?;
        worst.peak_to_peak = worst.peak_to_peak.max(r.peak_to_peak);
        worst.max_deviation = worst.max_deviation.max(r.max_deviation);
        worst.samples = r.samples;
    }
    Ok(worst)
}

/// Times at which `x` crosses `level`, by linear interpolation between the samples on either
/// side. A run of samples exactly at `level` between samples on opposite sides counts as one
/// crossing at the middle of the run; touching the level without changing side is no crossing.
///
/// # Errors
/// Those of [`check_signal`], and [`MetricsError::BadReference`] for a non-finite `level`.
pub fn crossings(t: &[f64], x: &[f64], level: f64) -> Result<Vec<f64>, MetricsError> {
    check_signal(t, x)?;
    check_reference("crossing level", level)?;
    Ok(crossings_unchecked(t, x, level)
        .into_iter()
        .map(|(tc, _)| tc)
        .collect())
}

/// Crossing times and directions (`true`: upward).
fn crossings_unchecked(t: &[f64], x: &[f64], level: f64) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    let mut last: Option<(f64, f64)> = None;
    let mut on_level: Option<(f64, f64)> = None;
    for (&ti, &xi) in t.iter().zip(x) {
        let v = xi - level;
        if v == 0.0 {
            on_level = Some(on_level.map_or((ti, ti), |(a, _)| (a, ti)));
            continue;
        }
        if let Some((ta, va)) = last
            && (va < 0.0) != (v < 0.0)
        {
            let tc = match on_level {
                Some((a, b)) => 0.5 * (a + b),
                None => ta + (ti - ta) * va / (va - v),
            };
            out.push((tc, v > 0.0));
        }
        on_level = None;
        last = Some((ti, v));
    }
    out
}

/// Dominant frequency of `x` in Hz, from the crossings of `x - mean(x)` (linearly
/// interpolated). The period is measured between successive crossings in the same direction
/// (upward to upward, downward to downward), which cancels the alternating shift that an offset
/// between the mean and the oscillation's centre causes; the two estimates are averaged,
/// weighted by their numbers of periods. For `N` evenly spaced crossings this is
/// `(N - 1) / (2 (t_N - t_1))`. `None` when there are fewer than 3 crossings (not a full
/// period). Select an interval first with [`window`], for example the residual vibration after
/// `t_f`.
///
/// # Errors
/// Those of [`check_signal`].
pub fn dominant_frequency(t: &[f64], x: &[f64]) -> Result<Option<f64>, MetricsError> {
    check_signal(t, x)?;
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let c = crossings_unchecked(t, x, mean);
    if c.len() < 3 {
        return Ok(None);
    }
    let mut periods = 0.0;
    let mut span = 0.0;
    for dir in [true, false] {
        let times: Vec<f64> = c
            .iter()
            .filter(|(_, d)| *d == dir)
            .map(|(tc, _)| *tc)
            .collect();
        if times.len() >= 2 {
            periods += (times.len() - 1) as f64;
            span += times[times.len() - 1] - times[0];
        }
    }
    if span <= 0.0 {
        return Ok(None);
    }
    Ok(Some(periods / span))
}

/// Settling time relative to `tf`: the instant after which `|x - target| <= band` for the rest
/// of the record, minus `tf` (negative if the signal settled before `tf`). The instant is
/// interpolated linearly between the last sample outside the band and the next one. If no
/// sample is outside the band this is `t[0] - tf`; `None` if the last sample is still outside
/// (not settled within the record).
///
/// # Errors
/// Those of [`check_signal`], [`MetricsError::BadBand`] if `band` is not positive and finite,
/// [`MetricsError::BadReference`] for a non-finite `target` or `tf`.
pub fn settling_time(
    t: &[f64],
    x: &[f64],
    target: f64,
    band: f64,
    tf: f64,
) -> Result<Option<f64>, MetricsError> {
    check_signal(t, x)?;
    check_reference("target", target)?;
    check_reference("t_f", tf)?;
    if !(band.is_finite() && band > 0.0) {
        return Err(MetricsError::BadBand { band });
    }
    let dev = |i: usize| (x[i] - target).abs();
    let Some(last_out) = (0..x.len()).rev().find(|&i| dev(i) > band) else {
        return Ok(Some(t[0] - tf));
    };
    if last_out + 1 == x.len() {
        return Ok(None);
    }
    let (ea, eb) = (dev(last_out), dev(last_out + 1));
    let (ta, tb) = (t[last_out], t[last_out + 1]);
    let frac = if ea > eb {
        (ea - band) / (ea - eb)
    } else {
        1.0
    };
    Ok(Some(ta + (tb - ta) * frac.clamp(0.0, 1.0) - tf))
}

/// The largest `|x|` over the samples in `[from, to]`.
///
/// # Errors
/// Those of [`window`].
pub fn peak_abs(t: &[f64], x: &[f64], from: f64, to: f64) -> Result<f64, MetricsError> {
    let (_, xs) = window(t, x, from, to)?;
    Ok(xs.iter().map(|v| v.abs()).fold(0.0, f64::max))
}

/// Root mean square of `x` over the samples in `[from, to]`, time-weighted (trapezoidal rule:
/// `sqrt(int x^2 dt / (t_last - t_first))`, which equals the plain RMS of the samples for a
/// uniform step up to the end samples' half weights); `|x|` for a single sample.
///
/// # Errors
/// Those of [`window`].
pub fn rms(t: &[f64], x: &[f64], from: f64, to: f64) -> Result<f64, MetricsError> {
    let (ts, xs) = window(t, x, from, to)?;
    if ts.len() == 1 {
        return Ok(xs[0].abs());
    }
    let integral: f64 = ts
        .windows(2)
        .zip(xs.windows(2))
        .map(|(tw, xw)| 0.5 * (tw[1] - tw[0]) * (xw[0] * xw[0] + xw[1] * xw[1]))
        .sum();
    Ok((integral / (ts[ts.len() - 1] - ts[0])).sqrt())
}

/// Euclidean distance between two points given in metres, in millimetres.
pub fn distance_mm(a: [f64; 2], b: [f64; 2]) -> f64 {
    1000.0 * (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The distance of every point of a path (m) from `target` (m), in millimetres: the
/// end-effector error signal, to pass to the other metrics with target 0.
pub fn distances_mm(path: &[[f64; 2]], target: [f64; 2]) -> Vec<f64> {
    path.iter().map(|p| distance_mm(*p, target)).collect()
}

/// The largest end-effector error (mm) from `target` over the samples in `[from, to]`, for a
/// path sampled at times `t` (positions in m).
///
/// # Errors
/// Those of [`window`] (a non-finite coordinate is reported as a non-finite value).
pub fn max_distance_mm(
    t: &[f64],
    path: &[[f64; 2]],
    target: [f64; 2],
    from: f64,
    to: f64,
) -> Result<f64, MetricsError> {
    check_reference("target x", target[0])?;
    check_reference("target y", target[1])?;
    let d = distances_mm(path, target);
    peak_abs(t, &d, from, to)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    fn grid(t0: f64, t1: f64, n: usize) -> Vec<f64> {
        (0..=n)
            .map(|i| t0 + (t1 - t0) * i as f64 / n as f64)
            .collect()
    }

    #[test]
    fn the_worst_residual_is_the_worst_of_each_figure() {
        // Two signals whose worst figures come from different ones: a wide swing about its
        // target, and a small swing far from its own.
        let t = grid(0.0, 1.0, 100);
        let wide: Vec<f64> = t.iter().map(|&ti| 2.0 * (6.0 * ti).sin()).collect();
        let off: Vec<f64> = t.iter().map(|&ti| 5.0 + 0.1 * (6.0 * ti).sin()).collect();
        let w = worst_residual(&t, [(&wide[..], 0.0), (&off[..], 2.0)], 0.0, 1.0).unwrap();
        let a = residual_vibration(&t, &wide, 0.0, 0.0, 1.0).unwrap();
        let b = residual_vibration(&t, &off, 2.0, 0.0, 1.0).unwrap();
        assert_eq!(w.peak_to_peak, a.peak_to_peak);
        assert_eq!(w.max_deviation, b.max_deviation);
        assert!(a.peak_to_peak > b.peak_to_peak && b.max_deviation > a.max_deviation);
    }

    #[test]
    fn damped_sine_frequency_and_decay() {
        let (f, zeta_rate, amp) = (1.42, 0.8, 0.05);
        let t = grid(0.0, 10.0, 10_000);
        let target = 1.0;
        let x: Vec<f64> = t
            .iter()
            .map(|&ti| target + amp * (-zeta_rate * ti).exp() * (2.0 * PI * f * ti).sin())
            .collect();
        let est = dominant_frequency(&t, &x).unwrap().unwrap();
        // The decay biases the mean and shifts crossings slightly; 0.5 % is plenty.
        assert!((est - f).abs() / f < 5e-3, "{est}");
        // An undamped sine: essentially exact.
        let y: Vec<f64> = t
            .iter()
            .map(|&ti| (2.0 * PI * f * ti + 0.3).sin())
            .collect();
        let est = dominant_frequency(&t, &y).unwrap().unwrap();
        assert!((est - f).abs() / f < 1e-6, "{est}");
        // Residual over [2, 3]: the envelope at 2 s bounds the deviation.
        let r = residual_vibration(&t, &x, target, 2.0, 3.0).unwrap();
        // The envelope bounds it: a full period lies in the window, so both a maximum and a
        // minimum fall within [2, 2 + T].
        let env = |t: f64| amp * (-zeta_rate * t).exp();
        let period = 1.0 / f;
        assert!(r.max_deviation <= env(2.0) && r.max_deviation >= env(2.0 + period / 2.0));
        assert!(r.peak_to_peak <= 2.0 * env(2.0), "{r:?}");
        assert!(
            r.peak_to_peak >= env(2.0 + period / 2.0) + env(2.0 + period),
            "{r:?}"
        );
        assert_eq!(r.samples, 1001);
        // Logarithmic decrement: windows two periods apart see the same phase, so the ratio of
        // their maximum deviations is e^(-rate 2T).
        let r1 = residual_vibration(&t, &x, target, 4.0, 4.0 + period).unwrap();
        let r2 =
            residual_vibration(&t, &x, target, 4.0 + 2.0 * period, 4.0 + 3.0 * period).unwrap();
        let rate = (r1.max_deviation / r2.max_deviation).ln() / (2.0 * period);
        assert!((rate - zeta_rate).abs() < 1e-3, "{rate}");
    }

    #[test]
    fn frequency_needs_three_crossings() {
        let t = grid(0.0, 1.0, 1000);
        // Half a period about its mean: at most 2 crossings.
        let x: Vec<f64> = t.iter().map(|&ti| (PI * ti).cos()).collect();
        assert_eq!(dominant_frequency(&t, &x).unwrap(), None);
        let flat = vec![2.0; t.len()];
        assert_eq!(dominant_frequency(&t, &flat).unwrap(), None);
        // Crossings interpolate linearly and skip exact hits.
        let c = crossings(&[0.0, 1.0, 2.0, 3.0], &[-1.0, 3.0, 0.0, -1.0], 0.0).unwrap();
        assert_eq!(c, vec![0.25, 2.0]);
        let c = crossings(&[0.0, 1.0, 2.0, 3.0, 4.0], &[1.0, 0.0, 0.0, -1.0, 0.0], 0.0).unwrap();
        assert_eq!(c, vec![1.5]);
        let c = crossings(&[0.0, 1.0, 2.0], &[1.0, 0.0, 1.0], 0.0).unwrap();
        assert!(c.is_empty());
    }

    #[test]
    fn settling_into_a_band() {
        // A step that relaxes exponentially: |x - 1| = e^{-(t - 1)/0.1} after t = 1.
        let t = grid(0.0, 3.0, 30_000);
        let x: Vec<f64> = t
            .iter()
            .map(|&ti| {
                if ti < 1.0 {
                    0.0
                } else {
                    1.0 - (-(ti - 1.0) / 0.1).exp()
                }
            })
            .collect();
        let band = 1e-3;
        let ts = settling_time(&t, &x, 1.0, band, 1.0).unwrap().unwrap();
        let exact = -0.1 * band.ln();
        assert!((ts - exact).abs() < 1e-6, "{ts} vs {exact}");
        // Never outside: settled at the first sample.
        let calm = vec![1.0005; t.len()];
        assert_eq!(
            settling_time(&t, &calm, 1.0, band, 0.5).unwrap(),
            Some(-0.5)
        );
        // Still outside at the end: not settled.
        let x2: Vec<f64> = t.iter().map(|&ti| (-(ti) / 10.0).exp()).collect();
        assert_eq!(settling_time(&t, &x2, 0.0, band, 1.0).unwrap(), None);
        // A late excursion resets it.
        let mut x3 = calm.clone();
        x3[20_000] = 1.5;
        let ts = settling_time(&t, &x3, 1.0, band, 1.0).unwrap().unwrap();
        assert!(ts > 1.0 && ts < 1.0001 + 1e-12, "{ts}");
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                settling_time(&t, &x, 1.0, bad, 1.0),
                Err(MetricsError::BadBand { .. })
            ));
        }
        assert!(matches!(
            settling_time(&t, &x, f64::NAN, band, 1.0),
            Err(MetricsError::BadReference { .. })
        ));
    }

    #[test]
    fn peak_and_rms() {
        let t = grid(0.0, 2.0, 20_000);
        let x: Vec<f64> = t
            .iter()
            .map(|&ti| 3.0 * (2.0 * PI * 5.0 * ti).sin())
            .collect();
        let p = peak_abs(&t, &x, 0.0, 2.0).unwrap();
        assert!((p - 3.0).abs() < 1e-6);
        let r = rms(&t, &x, 0.0, 2.0).unwrap();
        assert!((r - 3.0 / 2f64.sqrt()).abs() < 1e-9, "{r}");
        // A constant's RMS is itself; a single sample gives |x|.
        let c = vec![-2.0; t.len()];
        assert!((rms(&t, &c, 0.5, 1.5).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(rms(&t, &c, 1.0, 1.0).unwrap(), 2.0);
        // Non-uniform sampling of a ramp: RMS of x = t over [0, 1] is 1/sqrt(3).
        let tn: Vec<f64> = (0..=2000).map(|i| (i as f64 / 2000.0).powi(2)).collect();
        let r = rms(&tn, &tn, 0.0, 1.0).unwrap();
        assert!((r - 1.0 / 3f64.sqrt()).abs() < 1e-6, "{r}");
        // Interval selection is inclusive.
        let p = peak_abs(&[0.0, 1.0, 2.0], &[5.0, -7.0, 9.0], 0.5, 1.0).unwrap();
        assert_eq!(p, 7.0);
    }

    #[test]
    fn distances() {
        assert!((distance_mm([0.0, 0.0], [0.003, 0.004]) - 5.0).abs() < 1e-12);
        let path = [[0.21, 0.0], [0.2, 0.001], [0.2, 0.0]];
        let d = distances_mm(&path, [0.2, 0.0]);
        assert!((d[0] - 10.0).abs() < 1e-9 && (d[1] - 1.0).abs() < 1e-9 && d[2] == 0.0);
        let m = max_distance_mm(&[0.0, 0.5, 1.0], &path, [0.2, 0.0], 0.4, 2.0).unwrap();
        assert!((m - 1.0).abs() < 1e-9);
        assert!(matches!(
            max_distance_mm(&[0.0, 0.5, 1.0], &path, [f64::NAN, 0.0], 0.0, 1.0),
            Err(MetricsError::BadReference { .. })
        ));
    }

    #[test]
    fn bad_signals() {
        assert_eq!(
            peak_abs(&[0.0, 1.0], &[1.0], 0.0, 1.0),
            Err(MetricsError::LengthMismatch { t: 2, x: 1 })
        );
        assert_eq!(peak_abs(&[], &[], 0.0, 1.0), Err(MetricsError::Empty));
        assert!(matches!(
            rms(&[0.0, f64::NAN], &[1.0, 1.0], 0.0, 1.0),
            Err(MetricsError::NonFinite {
                what: "time",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            rms(&[0.0, 1.0], &[1.0, f64::INFINITY], 0.0, 1.0),
            Err(MetricsError::NonFinite { what: "value", .. })
        ));
        let e = rms(&[0.0, 1.0, 1.0], &[1.0; 3], 0.0, 1.0).unwrap_err();
        assert_eq!(e, MetricsError::NotIncreasing { index: 2 });
        assert!(e.to_string().contains("strictly increasing"));
        assert!(matches!(
            residual_vibration(&[0.0, 1.0], &[0.0, 0.0], 0.0, 2.0, 1.0),
            Err(MetricsError::BadInterval { .. })
        ));
        let e = residual_vibration(&[0.0, 1.0], &[0.0, 0.0], 0.0, 2.0, 3.0).unwrap_err();
        assert!(matches!(e, MetricsError::EmptyInterval { .. }));
        assert!(e.to_string().contains("covers [0, 1] s"), "{e}");
        assert!(window(&[0.0, 1.0], &[0.0, 0.0], f64::NEG_INFINITY, f64::INFINITY).is_ok());
        assert!(matches!(
            dominant_frequency(&[1.0, 0.0], &[0.0, 0.0]),
            Err(MetricsError::NotIncreasing { .. })
        ));
    }
}
