//! A trajectory through via points: one polynomial of degree `2r + 1` per segment between
//! consecutive knots, at rest (derivatives `1 ..= r` zero) at the first and last knot.
//!
//! - **pass-through**: the polynomials join with continuous derivatives up to `2r` (the complete
//!   spline of odd degree `2r + 1`, which exists and is unique for distinct knots and minimises
//!   `integral (y^(r+1))^2`); every law needs `z` continuous only up to its derivative count
//!   `d <= r`, so its torque stays continuous through the via points.
//! - **stop-and-go**: derivatives `1 ..= r` are zero at every knot: consecutive rest-to-rest
//!   motions.
//!
//! Each segment is written in the Hermite basis ([`super::hermite`]) over its own normalised time
//! `u in [0, 1]`: values and derivatives `1 ..= r` at its ends. For pass-through the unknown
//! derivatives at the interior knots come from the continuity of derivatives `r+1 ..= 2r` there:
//! a square system of `r (K - 1)` equations for `K` segments, scaled by each knot's local time so
//! that it is dimensionless, solved by LU with iterative refinement.

use nalgebra::{DMatrix, DVector};

use super::error::PlanError;
use super::hermite::Hermite;
use super::rest_to_rest::{derivative_table, horner, solve_refined};

/// How a plan treats its via points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ViaKind {
    /// The flat outputs pass the via points without stopping, smooth up to derivative `2r`.
    #[default]
    PassThrough,
    /// The arm stops at every via point (consecutive rest-to-rest motions).
    StopAndGo,
}

impl ViaKind {
    /// `pass-through` or `stop-and-go`, as the command line and motion files spell it.
    pub fn name(self) -> &'static str {
        match self {
            ViaKind::PassThrough => "pass-through",
            ViaKind::StopAndGo => "stop-and-go",
        }
    }
}

/// One segment's polynomial in its normalised time `u`: derivative tables about `u = 0`
/// (`left[k][i]`: coefficient of `u^i` in `p^(k)`) and about `u = 1` (`right[k][i]`: of `w^i`
/// in `d^k p(1 - w) / dw^k`).
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    left: Vec<Vec<f64>>,
    right: Vec<Vec<f64>>,
}

/// A piecewise polynomial trajectory through values at knots `0 = t_0 < ... < t_K = t_f` (see
/// the module docs). Before `0` and after `t_f` it is at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise {
    knots: Vec<f64>,
    values: Vec<f64>,
    degree: usize,
    kind: ViaKind,
    segments: Vec<Segment>,
}

impl Piecewise {
    /// The trajectory of odd `degree` through `values[m]` at `knots[m]` (seconds, strictly
    /// increasing from 0; at least 2 knots), at rest at the first and last.
    ///
    /// # Errors
    /// [`PlanError::BadDegree`] for an even degree, below 3 or above [`super::MAX_DEGREE`];
    /// [`PlanError::Waypoint`] for knots that are not strictly increasing from 0, or a value or
    /// knot that is not finite; [`PlanError::Singular`] if the continuity system cannot be solved.
    pub fn new(
        knots: &[f64],
        values: &[f64],
        degree: usize,
        kind: ViaKind,
    ) -> Result<Self, PlanError> {
        if degree < 3 || degree.is_multiple_of(2) || degree > super::MAX_DEGREE {
            return Err(PlanError::BadDegree {
                what: "trajectory",
                degree,
            });
        }
        check_knots(knots, values)?;
        let r = (degree - 1) / 2;
        let basis = Hermite::new(r);
        let derivs = match kind {
            ViaKind::StopAndGo => rest_derivatives(values, r),
            ViaKind::PassThrough => knot_derivatives(knots, values, &basis, degree)?,
        };
        let segments = (0..knots.len() - 1)
            .map(|k| segment(&basis, knots[k + 1] - knots[k], &derivs[k], &derivs[k + 1]))
            .collect();
        Ok(Piecewise {
            knots: knots.to_vec(),
            values: values.to_vec(),
            degree,
            kind,
            segments,
        })
    }

    /// Polynomial degree `2r + 1` of every segment.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// How the via points are passed.
    pub fn kind(&self) -> ViaKind {
        self.kind
    }

    /// The knots `0 = t_0 < ... < t_K = t_f`, s.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The values at the knots.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// `t_f`, s.
    pub fn duration(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }

    /// Value at `t = 0`.
    pub fn start(&self) -> f64 {
        self.values[0]
    }

    /// Value at `t = t_f`.
    pub fn end(&self) -> f64 {
        self.values[self.values.len() - 1]
    }

    /// Writes `y^(k)(t)` into `out[k]`; at rest outside `[0, t_f]`, NaN for a NaN `t`. At a knot
    /// the segment that starts there is used.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if t.is_nan() {
            out.fill(f64::NAN);
            return;
        }
        if t <= 0.0 || t >= self.duration() {
            out.fill(0.0);
            if let Some(v) = out.first_mut() {
                *v = if t <= 0.0 { self.start() } else { self.end() };
            }
            return;
        }
        let k = self.knots.partition_point(|&x| x <= t).saturating_sub(1);
        let k = k.min(self.segments.len() - 1);
        let h = self.knots[k + 1] - self.knots[k];
        let u = ((t - self.knots[k]) / h).clamp(0.0, 1.0);
        let seg = &self.segments[k];
        let mut scale = 1.0;
        for (i, o) in out.iter_mut().enumerate() {
            let v = if u <= 0.5 {
                seg.left.get(i).map_or(0.0, |c| horner(c, u))
            } else {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                sign * seg.right.get(i).map_or(0.0, |c| horner(c, 1.0 - u))
            };
            *o = v * scale;
            scale /= h;
        }
    }
}

fn check_knots(knots: &[f64], values: &[f64]) -> Result<(), PlanError> {
    let bad = |index: usize, reason: String| Err(PlanError::Waypoint { index, reason });
    if knots.len() < 2 || knots.len() != values.len() {
        return bad(
            0,
            format!(
                "a piecewise trajectory needs at least 2 knots and one value per knot (got {} knots, {} values)",
                knots.len(),
                values.len()
            ),
        );
    }
    if knots[0] != 0.0 {
        return bad(
            0,
            format!("the first knot must be at t = 0 (got {})", knots[0]),
        );
    }
    for (m, (w, v)) in knots.windows(2).zip(&values[1..]).enumerate() {
        if !(w[1].is_finite() && w[1] > w[0]) {
            return bad(
                m + 1,
                format!("times must increase strictly: {} s after {} s", w[1], w[0]),
            );
        }
        if !v.is_finite() {
            return bad(m + 1, format!("value {v} is not finite"));
        }
    }
    if !values[0].is_finite() {
        return bad(0, format!("value {} is not finite", values[0]));
    }
    Ok(())
}

/// Every knot at rest: value, then `r` zero derivatives.
fn rest_derivatives(values: &[f64], r: usize) -> Vec<Vec<f64>> {
    values
        .iter()
        .map(|&v| {
            let mut d = vec![0.0; r + 1];
            d[0] = v;
            d
        })
        .collect()
}

/// The pass-through spline's derivatives `0 ..= r` (in seconds) at every knot: zero beyond the
/// value at the ends, from the continuity of derivatives `r+1 ..= 2r` at the interior knots.
fn knot_derivatives(
    knots: &[f64],
    values: &[f64],
    basis: &Hermite,
    degree: usize,
) -> Result<Vec<Vec<f64>>, PlanError> {
    let r = basis.r;
    let segments = knots.len() - 1;
    let mut derivs = rest_derivatives(values, r);
    let interior = segments - 1;
    if interior == 0 || r == 0 {
        return Ok(derivs);
    }
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    // Each interior knot's time scale: unknowns E = D H^j are dimensionless ratios of values.
    let scale: Vec<f64> = (0..=segments)
        .map(|m| match m {
            0 => h[0],
            m if m == segments => h[segments - 1],
            m => (h[m - 1] * h[m]).sqrt(),
        })
        .collect();
    let size = r * interior;
    let mut a = DMatrix::<f64>::zeros(size, size);
    let mut b = DVector::<f64>::zeros(size);
    for m in 1..=interior {
        for i in r + 1..=2 * r {
            let row = (m - 1) * r + (i - r - 1);
            let sign_i = if i % 2 == 0 { 1.0 } else { -1.0 };
            let left = sign_i * (scale[m] / h[m - 1]).powi(i as i32);
            let right = -(scale[m] / h[m]).powi(i as i32);
            // (knot, segment length, factor, coefficient of A_j or B_j at this end).
            let mut add = |knot: usize, j: usize, c: f64| {
                if j == 0 {
                    b[row] -= c * values[knot];
                } else if knot != 0 && knot != segments {
                    let col = (knot - 1) * r + (j - 1);
                    a[(row, col)] += c / scale[knot].powi(j as i32);
                }
            };
            for j in 0..=r {
                let sign_j = if j % 2 == 0 { 1.0 } else { -1.0 };
                let (hl, hr) = (h[m - 1].powi(j as i32), h[m].powi(j as i32));
                add(m - 1, j, left * hl * basis.at1[j][i]);
                add(m, j, left * hl * sign_j * basis.at0[j][i]);
                add(m, j, right * hr * basis.at0[j][i]);
                add(m + 1, j, right * hr * sign_j * basis.at1[j][i]);
            }
        }
    }
    let x = solve_refined(&a, &b, 3, degree)?;
    for m in 1..=interior {
        for j in 1..=r {
            derivs[m][j] = x[(m - 1) * r + (j - 1)] / scale[m].powi(j as i32);
        }
    }
    Ok(derivs)
}

/// The segment of length `h` (s) from the derivatives `d0` at its start to `d1` at its end (in
/// seconds), as derivative tables in its normalised time.
fn segment(basis: &Hermite, h: f64, d0: &[f64], d1: &[f64]) -> Segment {
    let len = basis.at0[0].len();
    let mut left = vec![0.0; len];
    let mut right = vec![0.0; len];
    let mut hj = 1.0;
    for j in 0..=basis.r {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        let (a, b) = (d0[j] * hj, d1[j] * hj);
        for i in 0..len {
            left[i] += a * basis.at0[j][i] + sign * b * basis.at1[j][i];
            right[i] += a * basis.at1[j][i] + sign * b * basis.at0[j][i];
        }
        hj *= h;
    }
    Segment {
        left: derivative_table(&left),
        right: derivative_table(&right),
    }
}

#[cfg(test)]
mod tests;
