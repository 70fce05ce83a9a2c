//! One flat output's trajectory: a single rest-to-rest polynomial, or a piecewise one through
//! via points. The torque laws see only [`Curve::eval`], so they work on either.

use super::piecewise::Piecewise;
use super::rest_to_rest::RestToRest;

/// The trajectory of one flat output.
#[derive(Clone, Debug, PartialEq)]
pub enum Curve {
    /// A rest-to-rest polynomial (a single point-to-point motion).
    RestToRest(RestToRest),
    /// A piecewise polynomial through via points.
    Piecewise(Piecewise),
}

impl Curve {
    /// Polynomial degree (of every segment).
    pub fn degree(&self) -> usize {
        match self {
            Curve::RestToRest(y) => y.degree(),
            Curve::Piecewise(y) => y.degree(),
        }
    }

    /// `t_f`, s.
    pub fn duration(&self) -> f64 {
        match self {
            Curve::RestToRest(y) => y.duration(),
            Curve::Piecewise(y) => y.duration(),
        }
    }

    /// Value at `t = 0`.
    pub fn start(&self) -> f64 {
        match self {
            Curve::RestToRest(y) => y.start(),
            Curve::Piecewise(y) => y.start(),
        }
    }

    /// Value at `t = t_f`.
    pub fn end(&self) -> f64 {
        match self {
            Curve::RestToRest(y) => y.end(),
            Curve::Piecewise(y) => y.end(),
        }
    }

    /// The interior knots (the via points' times), s; empty for a single polynomial.
    pub fn interior_knots(&self) -> &[f64] {
        match self {
            Curve::RestToRest(_) => &[],
            Curve::Piecewise(y) => {
                let k = y.knots();
                &k[1..k.len() - 1]
            }
        }
    }

    /// Writes `y^(k)(t)` into `out[k]` for `k = 0 .. out.len()`; at rest before `0` and after
    /// `t_f`.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        match self {
            Curve::RestToRest(y) => y.eval(t, out),
            Curve::Piecewise(y) => y.eval(t, out),
        }
    }

    /// `y(t)`.
    pub fn value(&self, t: f64) -> f64 {
        self.derivative(t, 0)
    }

    /// `y^(k)(t)` (k = 0 is the value).
    pub fn derivative(&self, t: f64, k: usize) -> f64 {
        let mut out = vec![0.0; k + 1];
        self.eval(t, &mut out);
        out[k]
    }
}
