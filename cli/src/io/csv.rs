//! The CSV files the commands read and write: torque profiles (`t,tau_1,...`) and servo
//! references (`t,q_1,...,qd_1,...,qdd_1,...`), uniform in time, each written atomically and read
//! within bounds, with the file and line in every message.

use super::{read_text, write_atomic};
use flatarm::fmt::Sig;
use std::fmt::Write as _;
use std::path::Path;

/// A CSV file that cannot be read or written, with the file and line in the message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct CsvError(pub String);

impl From<String> for CsvError {
    fn from(s: String) -> Self {
        CsvError(s)
    }
}

/// Writes a torque profile as CSV with the header `t,tau_1,...,tau_m` (s, N m), atomically
/// ([`write_atomic`]).
pub fn write_profile(path: &Path, t: &[f64], tau: &[Vec<f64>]) -> Result<(), CsvError> {
    let m = tau.first().map_or(0, Vec::len);
    let header: Vec<String> = std::iter::once("t".to_string())
        .chain((1..=m).map(|i| format!("tau_{i}")))
        .collect();
    let rows = t.iter().zip(tau).map(|(ti, row)| {
        std::iter::once(format!("{ti:?}"))
            .chain(row.iter().map(|v| format!("{v:?}")))
            .collect()
    });
    write_csv(path, header, rows)
}

/// Writes a header and rows as CSV to `path`, atomically.
fn write_csv(
    path: &Path,
    header: Vec<String>,
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<(), CsvError> {
    let err = |e: csv::Error| CsvError(format!("cannot write {}: {e}", path.display()));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).map_err(err)?;
    for rec in rows {
        w.write_record(&rec).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CsvError(format!("cannot write {}: {e}", path.display())))?;
    write_atomic(path, &bytes).map_err(|e| CsvError(e.to_string()))
}

/// A torque profile read from CSV: a uniform step and one row of motor torques per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvProfile {
    /// The time step, s.
    pub dt: f64,
    /// Torques per sample.
    pub tau: Vec<Vec<f64>>,
}

impl CsvProfile {
    /// The time of the last sample, s.
    pub fn end_time(&self) -> f64 {
        self.dt * self.tau.len().saturating_sub(1) as f64
    }

    /// A warning when the profile in `file` does not end at the motion's `t_f` (`time`, as
    /// `source` gives it, e.g. `--time`) or does not end on `rest` (the arm's torques at rest at
    /// the target). Its last sample must be at `t_f` or less than one step after it, as
    /// [`write_profile`] samples. The warning says where the profile ends and, off rest, on what
    /// torques: then the profile looks truncated.
    pub fn end_warning(
        &self,
        file: &str,
        (time, source): (f64, &str),
        rest: &[f64],
    ) -> Option<String> {
        let end = self.end_time();
        let tol = 1e-9 * time.abs().max(1.0);
        let (early, late) = (end < time - tol, end >= time + self.dt - tol);
        let last = self.tau.last().map_or(&[][..], Vec::as_slice);
        let peak = self
            .tau
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        let off_rest = last
            .iter()
            .zip(rest)
            .any(|(a, b)| (a - b).abs() > 1e-6 * peak + 1e-12);
        if !(early || late || off_rest) {
            return None;
        }
        // Times as a user wrote them, without the step's rounding (0.30000000000000004).
        let short = |x: f64| (x * 1e9).round() / 1e9;
        let mut s = format!(
            "{file} ends at {} s ({} samples, step {} s), {} the motion's t_f = {time} s ({source})",
            short(end),
            self.tau.len(),
            short(self.dt),
            match (early, late) {
                (true, _) => "before",
                (_, true) => "after",
                _ => "at",
            }
        );
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.5}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if off_rest {
            let _ = write!(
                s,
                ", on torques {} N m where the arm at rest needs {} N m: the profile looks \
                 truncated (was it written to a full disk?); replaying it leaves the arm short of \
                 the target",
                list(last),
                list(rest)
            );
        } else {
            s.push_str(
                ": the residual is measured from t_f on; give the motion time the profile was \
                 planned for",
            );
        }
        Some(s)
    }
}

/// Reads a profile written by [`write_profile`] (or by hand) for a robot with `motors` motors:
/// the header must be `t,tau_1,...,tau_m`, times must start at 0 with a uniform step, and every
/// value must be finite. Errors name the file and the line.
pub fn read_profile(path: &Path, motors: usize) -> Result<CsvProfile, CsvError> {
    read_profile_text(path, motors).map_err(CsvError)
}

fn read_profile_text(path: &Path, motors: usize) -> Result<CsvProfile, String> {
    let want: Vec<String> = std::iter::once("t".to_string())
        .chain((1..=motors).map(|i| format!("tau_{i}")))
        .collect();
    let (dt, tau) = read_uniform(path, &want, motors).map_err(|e| e.0)?;
    Ok(CsvProfile { dt, tau })
}

/// Reads a CSV file with the header `want` (its first column `t`): the uniform time step and the
/// other columns of every row. `motors` is only for the message.
fn read_uniform(
    path: &Path,
    want: &[String],
    motors: usize,
) -> Result<(f64, Vec<Vec<f64>>), CsvError> {
    let name = path.display();
    let text = read_text(path).map_err(|e| e.to_string())?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().map_err(|e| format!("{name}: {e}"))?.clone();
    if header
        .iter()
        .map(str::trim)
        .ne(want.iter().map(String::as_str))
    {
        return Err(format!(
            "{name}:1: the header must be `{}` for a robot with {motors} motor(s); got `{}`",
            want.join(","),
            header.iter().collect::<Vec<_>>().join(",")
        )
        .into());
    }
    let mut t = Vec::new();
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| format!("{name}:{line}: {e}"))?;
        let vals: Vec<f64> = rec
            .iter()
            .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| format!("{name}:{line}: every value must be a finite number"))?;
        t.push(vals[0]);
        rows.push(vals[1..].to_vec());
    }
    if t.len() < 2 {
        return Err(format!(
            "{name}: a profile needs at least 2 samples (got {})",
            t.len()
        )
        .into());
    }
    let dt = t[1] - t[0];
    if t[0].abs() > 1e-12 || dt <= 0.0 {
        return Err(format!(
            "{name}:2: times must start at 0 and increase (got {} then {})",
            t[0], t[1]
        )
        .into());
    }
    for (i, w) in t.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-9 * dt.max(1.0) {
            return Err(format!(
                "{name}:{}: the time step must be uniform ({} s, got {} s)",
                i + 3,
                Sig(dt),
                Sig(w[1] - w[0])
            )
            .into());
        }
    }
    Ok((dt, rows))
}

/// Writes motor references as CSV with the header `t,q_1,...,q_m,qd_1,...,qd_m,qdd_1,...,qdd_m`
/// (s, rad, rad/s, rad/s^2): `rows[i] = [q, qd, qdd]` of the `m` motor joints at `t[i]`;
/// atomically ([`write_atomic`]).
pub fn write_references(path: &Path, t: &[f64], rows: &[[Vec<f64>; 3]]) -> Result<(), CsvError> {
    let m = rows.first().map_or(0, |r| r[0].len());
    let records = t.iter().zip(rows).map(|(ti, row)| {
        std::iter::once(format!("{ti:?}"))
            .chain(row.iter().flatten().map(|v| format!("{v:?}")))
            .collect()
    });
    write_csv(path, reference_header(m), records)
}

fn reference_header(m: usize) -> Vec<String> {
    std::iter::once("t".to_string())
        .chain(
            ["q", "qd", "qdd"]
                .iter()
                .flat_map(|what| (1..=m).map(move |i| format!("{what}_{i}"))),
        )
        .collect()
}

/// Motor references read from CSV: a uniform step and `[q, qd, qdd]` of the motor joints per
/// sample.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvReferences {
    /// The time step, s.
    pub dt: f64,
    /// `[q, qd, qdd]` per sample (each of length `m`).
    pub rows: Vec<[Vec<f64>; 3]>,
}

/// Reads references written by [`write_references`] for a robot with `motors` motors: the header
/// must be `t,q_1,...,q_m,qd_1,...,qd_m,qdd_1,...,qdd_m`, times must start at 0 with a uniform
/// step, and every value must be finite. Errors name the file and the line.
pub fn read_references(path: &Path, motors: usize) -> Result<CsvReferences, CsvError> {
    let (dt, values) = read_uniform(path, &reference_header(motors), motors)?;
    let rows = values
        .into_iter()
        .map(|v| {
            [
                v[..motors].to_vec(),
                v[motors..2 * motors].to_vec(),
                v[2 * motors..].to_vec(),
            ]
        })
        .collect();
    Ok(CsvReferences { dt, rows })
}

#[cfg(test)]
mod tests {
    use super::CsvProfile;

    /// Where a profile ends against `t_f = 0.3 s`, and on what.
    #[test]
    fn a_profile_that_does_not_end_at_rest_at_t_f_is_warned_about() {
        let profile = |tau: &[f64]| CsvProfile {
            dt: 0.1,
            tau: tau.iter().map(|&x| vec![x]).collect(),
        };
        let at = ("--time", 0.3);
        let warn = |p: &CsvProfile, t: f64| p.end_warning("tau.csv", (t, at.0), &[0.0]);
        // Ends at t_f (or less than a step after it) at rest: quiet.
        assert_eq!(warn(&profile(&[0.0, 1.0, -1.0, 0.0]), at.1), None);
        assert_eq!(warn(&profile(&[0.0, 1.0, -1.0, 0.0]), 0.25), None);
        let early = warn(&profile(&[0.0, 1.0, -1.0]), at.1).unwrap();
        assert_eq!(
            early,
            "tau.csv ends at 0.2 s (3 samples, step 0.1 s), before the motion's t_f = 0.3 s \
             (--time), on torques -1.00000 N m where the arm at rest needs 0.00000 N m: the \
             profile looks truncated (was it written to a full disk?); replaying it leaves the \
             arm short of the target"
        );
        let cut_at_tf = warn(&profile(&[0.0, 1.0, -1.0, 0.5]), at.1).unwrap();
        assert!(
            cut_at_tf.contains("at the motion's t_f = 0.3 s"),
            "{cut_at_tf}"
        );
        assert!(cut_at_tf.contains("looks truncated"), "{cut_at_tf}");
        let late = warn(&profile(&[0.0, 1.0, -1.0, 0.0, 0.0]), at.1).unwrap();
        assert!(
            late.contains("ends at 0.4 s (5 samples, step 0.1 s), after the motion's t_f")
                && late.ends_with("give the motion time the profile was planned for"),
            "{late}"
        );
    }
}
