//! The tail's free modes in each actuation mode: the roots of the mode polynomials `D_T` (the
//! motors apply planned torques) and `D_P` (the motors hold planned angles), as natural
//! frequencies and damping ratios.

use flatarm_core::Mode;
use flatarm_core::algebra::Numeric;
use flatarm_core::tail::{TailSymbols, mode_polynomial};
use nalgebra::DMatrix;
use nalgebra::linalg::Schur;

use super::LawError;
use super::tail::tail_symbols;
use crate::Spec;

/// One mode of the tail: a pair of roots `s = -zeta w_n +- i w_n sqrt(1 - zeta^2)` of a mode
/// polynomial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeInfo {
    /// Undamped natural frequency `w_n = |s|`, rad/s.
    pub natural: f64,
    /// Damping ratio `zeta` (above 1 for an overdamped pair of real roots).
    pub damping_ratio: f64,
}

impl ModeInfo {
    /// `w_n` in Hz.
    pub fn natural_hz(&self) -> f64 {
        self.natural / std::f64::consts::TAU
    }

    /// The damped frequency `w_d = w_n sqrt(1 - zeta^2)`, rad/s (0 when overdamped).
    pub fn damped(&self) -> f64 {
        self.natural
            * (1.0 - self.damping_ratio * self.damping_ratio)
                .max(0.0)
                .sqrt()
    }
}

/// The roots of `sum_i p[i] s^i` (highest coefficient nonzero) as `(re, im)`, from the
/// eigenvalues of the companion matrix.
fn roots(p: &[f64]) -> Option<Vec<(f64, f64)>> {
    let p: Vec<f64> = {
        let mut p = p.to_vec();
        while p.last() == Some(&0.0) {
            p.pop();
        }
        p
    };
    let m = p.len().checked_sub(1)?;
    if m == 0 {
        return Some(Vec::new());
    }
    let lead = p[m];
    let companion = DMatrix::from_fn(m, m, |r, c| {
        if r == 0 {
            -p[m - 1 - c] / lead
        } else if r == c + 1 {
            1.0
        } else {
            0.0
        }
    });
    let schur = Schur::try_new(companion, 1e-15, 10_000)?;
    Some(
        schur
            .complex_eigenvalues()
            .iter()
            .map(|z| (z.re, z.im))
            .collect(),
    )
}

/// Pairs roots into modes: complex conjugates, and the real roots two by two (sorted), in
/// ascending natural frequency.
fn pair(mut roots: Vec<(f64, f64)>) -> Vec<ModeInfo> {
    let scale = roots.iter().fold(0.0f64, |m, r| m.max(r.0.hypot(r.1)));
    let is_real = |r: &(f64, f64)| r.1.abs() <= 1e-9 * scale;
    let mut modes: Vec<ModeInfo> = roots
        .iter()
        .filter(|r| !is_real(r) && r.1 > 0.0)
        .map(|&(re, im)| {
            let w = re.hypot(im);
            ModeInfo {
                natural: w,
                damping_ratio: -re / w,
            }
        })
        .collect();
    roots.retain(is_real);
    roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    for pair in roots.chunks(2) {
        if let [a, b] = pair {
            let w = (a.0 * b.0).abs().sqrt();
            modes.push(ModeInfo {
                natural: w,
                damping_ratio: -(a.0 + b.0) / (2.0 * w),
            });
        }
    }
    modes.sort_by(|a, b| a.natural.total_cmp(&b.natural));
    modes
}

pub(super) fn modes_of(sym: &TailSymbols<f64>, mode: Mode) -> Result<Vec<ModeInfo>, LawError> {
    let d = mode_polynomial(&mut Numeric, sym, mode);
    let r = roots(&d).ok_or(LawError::NonFinite { t: 0.0 })?;
    Ok(pair(r))
}

/// The tail's `p` modes in `mode`, with damping: the roots of `D_T` (torque mode; for `p = 1`
/// the paper's eq. 19 when undamped) or `D_P` (position mode: the passive links with link `m0`
/// clamped), in ascending natural frequency.
///
/// # Errors
/// As [`super::tail_symbols`].
pub fn modes(spec: &Spec, mode: Mode) -> Result<Vec<ModeInfo>, LawError> {
    modes_of(&tail_symbols(spec)?, mode)
}

/// The nonzero natural frequencies (rad/s, ascending) of the tail with the last motor's torque
/// zero and no damping: the undamped torque-mode frequencies. For `p = 1` this is the paper's
/// eq. 19, `w_n = sqrt(k_n I*_{n-1} / (I*_n (I*_{n-1} - I*_n)))`.
///
/// # Errors
/// As [`super::tail_symbols`].
pub fn tail_natural_frequencies(spec: &Spec) -> Result<Vec<f64>, LawError> {
    let mut sym = tail_symbols(spec)?;
    sym.c.iter_mut().for_each(|c| *c = None);
    Ok(modes_of(&sym, Mode::Torque)?
        .iter()
        .map(|m| m.natural)
        .collect())
}
