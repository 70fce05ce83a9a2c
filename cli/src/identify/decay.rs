//! A decay record: the CSV `t,q` (s, rad), uniform in time.

use super::IdentifyError;
use super::fit::MIN_SAMPLES;
use std::path::Path;

/// A free decay of a passive joint's angle.
#[derive(Clone, Debug, PartialEq)]
pub struct Decay {
    /// Sample times, s (uniform).
    pub t: Vec<f64>,
    /// The joint angle, rad.
    pub q: Vec<f64>,
}

impl Decay {
    /// A decay from its samples, checked: finite, at least [`MIN_SAMPLES`], increasing times with
    /// a step within 1 % of the mean.
    ///
    /// # Errors
    /// [`IdentifyError::TooShort`], [`IdentifyError::NonUniform`], [`IdentifyError::Csv`] for
    /// values that are not finite.
    pub fn new(t: Vec<f64>, q: Vec<f64>) -> Result<Self, IdentifyError> {
        if t.len() != q.len() {
            return Err(IdentifyError::Csv(format!(
                "{} times for {} angles",
                t.len(),
                q.len()
            )));
        }
        if let Some(i) = (0..t.len()).find(|&i| !(t[i].is_finite() && q[i].is_finite())) {
            return Err(IdentifyError::Csv(format!(
                "sample {} is not finite: t = {}, q = {}",
                i + 1,
                t[i],
                q[i]
            )));
        }
        if t.len() < MIN_SAMPLES {
            return Err(IdentifyError::TooShort { found: t.len() });
        }
        let mean = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        for w in t.windows(2) {
            let step = w[1] - w[0];
            if !(mean > 0.0 && (step - mean).abs() <= 0.01 * mean) {
                return Err(IdentifyError::NonUniform {
                    step,
                    t: w[0],
                    mean,
                });
            }
        }
        Ok(Decay { t, q })
    }

    /// The mean sample step, s (uniform to 1 % by construction).
    pub fn step(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }
}

/// Reads a decay: a CSV with the header `t,q` (s, rad), one sample per row.
///
/// # Errors
/// [`IdentifyError::Csv`] naming the file and line for anything but a `t,q` table of numbers,
/// and the errors of [`Decay::new`].
pub fn read_decay(path: &Path) -> Result<Decay, IdentifyError> {
    let name = path.display();
    let bad = |msg: String| IdentifyError::Csv(format!("{name}: {msg}"));
    let text = crate::io::read_text(path).map_err(|e| IdentifyError::Csv(e.to_string()))?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| bad(format!("{e}")))?
        .iter()
        .map(str::to_string)
        .collect::<Vec<_>>();
    if header != ["t", "q"] {
        return Err(bad(format!(
            "the header is `{}`: a decay file has the columns `t,q` (s, rad of the passive joint)",
            header.join(",")
        )));
    }
    let (mut t, mut q) = (Vec::new(), Vec::new());
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let num = |k: usize, what: &str| {
            rec.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| bad(format!("line {line}: {what} is not a number")))
        };
        t.push(num(0, "t")?);
        q.push(num(1, "q")?);
    }
    Decay::new(t, q).map_err(|e| match e {
        IdentifyError::Csv(m) => bad(m),
        other => other,
    })
}
