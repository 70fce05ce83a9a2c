//! The piecewise trajectory against a single rest-to-rest polynomial, a hand-solved cubic spline,
//! and a second algorithm (one global system in monomial coefficients).

use super::*;
use crate::motion::plan::RestToRest;

fn derivs(p: &Piecewise, t: f64, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n + 1];
    p.eval(t, &mut out);
    out
}

#[test]
fn one_segment_is_the_rest_to_rest_polynomial() {
    for degree in (3..=21).step_by(2) {
        let p = Piecewise::new(&[0.0, 0.7], &[0.2, 1.3], degree, ViaKind::PassThrough).unwrap();
        let y = RestToRest::new(0.2, 1.3, 0.7, degree).unwrap();
        for &t in &[0.01, 0.2, 0.35, 0.5, 0.69] {
            let a = derivs(&p, t, degree);
            let mut b = vec![0.0; degree + 1];
            y.eval(t, &mut b);
            for k in 0..=degree {
                let peak = (0..=200)
                    .map(|i| y.derivative(0.7 * i as f64 / 200.0, k).abs())
                    .fold(1e-300, f64::max);
                assert!(
                    (a[k] - b[k]).abs() <= 1e-9 * peak,
                    "degree {degree} t {t} k {k}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

#[test]
fn cubic_spline_matches_the_hand_solution() {
    // Knots 0, 1, 2 with values 0, 1, 3 and zero end slopes: continuity of y'' at t = 1 gives
    // -6 + 4s = 12 - 4s, so the slope there is s = 9/4.
    let p = Piecewise::new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 3.0], 3, ViaKind::PassThrough).unwrap();
    let d = derivs(&p, 1.0, 2);
    assert!(
        (d[0] - 1.0).abs() < 1e-15 && (d[1] - 2.25).abs() < 1e-14,
        "{d:?}"
    );
    assert!((d[2] - (12.0 - 9.0)).abs() < 1e-13, "{d:?}");
    let before = derivs(&p, 1.0 - 1e-12, 2);
    assert!((before[2] - d[2]).abs() < 1e-9, "{before:?} {d:?}");
}

/// Second algorithm: every segment's monomial coefficients in seconds about its own start, from
/// one global system (values at both ends, rest at the ends, continuity of `1 ..= 2r` inside).
fn global_solve(knots: &[f64], values: &[f64], r: usize) -> Vec<Vec<f64>> {
    let segs = knots.len() - 1;
    let n = 2 * r + 2;
    let size = segs * n;
    let mut a = DMatrix::<f64>::zeros(size, size);
    let mut b = DVector::<f64>::zeros(size);
    let fall = |i: usize, k: usize| (i - k + 1..=i).map(|x| x as f64).product::<f64>();
    // Row of the k-th derivative of segment s at local time x.
    let deriv_row = |s: usize, x: f64, k: usize| {
        let mut row = vec![0.0; size];
        for i in k..n {
            row[s * n + i] = fall(i, k) * x.powi((i - k) as i32);
        }
        row
    };
    let mut rows = Vec::new();
    for s in 0..segs {
        let h = knots[s + 1] - knots[s];
        rows.push((deriv_row(s, 0.0, 0), values[s]));
        rows.push((deriv_row(s, h, 0), values[s + 1]));
        if s + 1 < segs {
            for k in 1..=2 * r {
                let mut row = deriv_row(s, h, k);
                for (x, y) in row.iter_mut().zip(deriv_row(s + 1, 0.0, k)) {
                    *x -= y;
                }
                rows.push((row, 0.0));
            }
        }
    }
    for k in 1..=r {
        rows.push((deriv_row(0, 0.0, k), 0.0));
        let h = knots[segs] - knots[segs - 1];
        rows.push((deriv_row(segs - 1, h, k), 0.0));
    }
    assert_eq!(rows.len(), size);
    for (i, (row, rhs)) in rows.into_iter().enumerate() {
        for (j, v) in row.into_iter().enumerate() {
            a[(i, j)] = v;
        }
        b[i] = rhs;
    }
    let x = a.lu().solve(&b).unwrap();
    (0..segs)
        .map(|s| x.as_slice()[s * n..(s + 1) * n].to_vec())
        .collect()
}

#[test]
fn pass_through_matches_a_global_monomial_solve() {
    let knots = [0.0, 0.3, 0.5, 1.1];
    let values = [0.0, 0.8, 0.6, 2.0];
    for r in 1..=4 {
        let p = Piecewise::new(&knots, &values, 2 * r + 1, ViaKind::PassThrough).unwrap();
        let coeffs = global_solve(&knots, &values, r);
        for (s, c) in coeffs.iter().enumerate() {
            for f in [0.1, 0.45, 0.9] {
                let t = knots[s] + f * (knots[s + 1] - knots[s]);
                let x = t - knots[s];
                let want = c.iter().rev().fold(0.0, |acc, v| acc * x + v);
                let got = derivs(&p, t, 0)[0];
                assert!(
                    (got - want).abs() < 1e-9,
                    "r {r} seg {s} t {t}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn pass_through_is_smooth_at_uneven_knots() {
    let knots = [0.0, 0.15, 0.5, 0.6, 1.2];
    let values = [0.0, 1.0, -0.5, 0.2, 3.0];
    for degree in [9, 11, 13, 17] {
        let r = (degree - 1) / 2;
        let p = Piecewise::new(&knots, &values, degree, ViaKind::PassThrough).unwrap();
        for k in 0..=2 * r {
            let peak = (0..=2400)
                .map(|i| derivs(&p, 1.2 * i as f64 / 2400.0, k)[k].abs())
                .fold(1e-300, f64::max);
            for (m, &t) in knots.iter().enumerate().skip(1).take(knots.len() - 2) {
                let eps = 1e-11;
                let a = derivs(&p, t - eps, k)[k];
                let b = derivs(&p, t, k)[k];
                // One derivative higher times eps is what the offset alone moves it.
                let slack = derivs(&p, t, k + 1)[k + 1].abs() * eps * 2.0;
                // The derivatives a law uses (up to r) join to 1e-8 of their peak; the highest
                // ones of a degree-17 spline with segments 6 times apart lose a few more digits.
                let tol = if k <= r { 1e-8 } else { 1e-5 };
                assert!(
                    (a - b).abs() <= tol * peak + slack,
                    "degree {degree} knot {m} k {k}: {a} vs {b} (peak {peak:e})"
                );
                if k == 0 {
                    assert!((b - values[m]).abs() < 1e-12);
                }
            }
        }
        // At rest at both ends: what is left a hair inside is the next derivative's share.
        let end = derivs(&p, 1.2 - 1e-12, r + 1);
        let start = derivs(&p, 1e-12, r + 1);
        for k in 1..r {
            let slack = 1e-12 * (end[k + 1].abs() + start[k + 1].abs()) * 2.0 + 1e-9;
            assert!(end[k].abs() < slack && start[k].abs() < slack, "k {k}");
        }
    }
}

#[test]
fn stop_and_go_is_consecutive_rest_to_rest_motions() {
    let knots = [0.0, 0.4, 1.0];
    let values = [0.0, 1.0, -1.0];
    let p = Piecewise::new(&knots, &values, 11, ViaKind::StopAndGo).unwrap();
    let first = RestToRest::new(0.0, 1.0, 0.4, 11).unwrap();
    let second = RestToRest::new(1.0, -1.0, 0.6, 11).unwrap();
    for i in 1..100 {
        let t = i as f64 / 100.0;
        let (want, dwant) = if t < 0.4 {
            (first.value(t), first.derivative(t, 3))
        } else {
            (second.value(t - 0.4), second.derivative(t - 0.4, 3))
        };
        let d = derivs(&p, t, 3);
        assert!((d[0] - want).abs() < 1e-12, "t {t}");
        assert!((d[3] - dwant).abs() < 1e-8 * dwant.abs().max(1.0), "t {t}");
    }
    assert_eq!(derivs(&p, 0.4, 5)[1..], [0.0; 5][..]);
}

#[test]
fn bad_knots_are_rejected() {
    let e = Piecewise::new(&[0.0, 0.5, 0.5, 1.0], &[0.0; 4], 9, ViaKind::PassThrough).unwrap_err();
    assert!(e.to_string().contains("increase strictly"), "{e}");
    assert!(Piecewise::new(&[0.0, 1.0], &[0.0, f64::NAN], 9, ViaKind::PassThrough).is_err());
    assert!(Piecewise::new(&[0.0, 1.0], &[0.0, 1.0], 8, ViaKind::PassThrough).is_err());
}
