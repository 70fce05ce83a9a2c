//! Tick labels: short, exact numbers.

/// How tick values are written: fixed decimals, or scientific for very large or small values.
pub(super) struct TickFormat {
    decimals: usize,
    scientific: bool,
    step: f64,
}

impl TickFormat {
    pub(super) fn new(ticks: &[f64]) -> Self {
        let step = ticks
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            1.0
        };
        let big = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scientific = big >= 1e6 || (big > 0.0 && big < 1e-3);
        let exact = |d: usize| {
            ticks.iter().all(|&v| {
                let s = if scientific {
                    format!("{v:.d$e}")
                } else {
                    format!("{v:.d$}")
                };
                s.parse::<f64>().is_ok_and(|r| (r - v).abs() <= 1e-6 * step)
            })
        };
        let decimals = (0..=15).find(|&d| exact(d)).unwrap_or(15);
        TickFormat {
            decimals,
            scientific,
            step,
        }
    }

    pub(super) fn format(&self, v: f64) -> String {
        let v = if v.abs() < 1e-9 * self.step { 0.0 } else { v };
        let d = self.decimals;
        if self.scientific && v != 0.0 {
            format!("{v:.d$e}")
        } else {
            format!("{v:.d$}")
        }
    }
}
