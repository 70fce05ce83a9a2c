//! Not part of the public API: generated code calls these.
//!
//! The few elementary functions generated code calls, so that it builds with and without `std`.
//!
//! With the `std` feature these are the platform's `f64` methods; without it, `libm`'s.

/// Sine of `x` (radians).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sin()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sin(x)
    }
}

/// Cosine of `x` (radians).
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::cos(x)
    }
}

/// Square root of `x`.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// Sine and cosine of `x` together: one argument reduction and two short polynomials, without
/// branches for `|x| < 1e5` (the platform's `sin` and `cos` beyond, and for NaN and infinities).
///
/// The reduction is Cody and Waite's, `r = x - k pi/2` with `pi/2` in two parts (exact products
/// for `|k| < 2^17`); the polynomials are fdlibm's kernels on `|r| <= pi/4`; the quadrant `k mod
/// 4` swaps and negates the results through their bits. Absolute error below 2.3e-16 (see the
/// tests), against about 1.1e-16 for the platform's functions.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if in_fast_range(x) {
        kernel(x)
    } else {
        (sin(x), cos(x))
    }
}

/// `[sin, cos]` of every angle: [`sin_cos`] for arrays, written so that the compiler evaluates
/// several angles at once (SIMD), with the out-of-range angles redone by `sin` and `cos`.
#[inline]
pub fn sin_cos_all<const N: usize>(x: [f64; N]) -> [[f64; 2]; N] {
    let mut out = [[0.0; 2]; N];
    let mut all_fast = true;
    for (o, &xi) in out.iter_mut().zip(&x) {
        let (s, c) = kernel(xi);
        *o = [s, c];
        all_fast &= in_fast_range(xi);
    }
    if !all_fast {
        for (o, &xi) in out.iter_mut().zip(&x) {
            if !in_fast_range(xi) {
                *o = [sin(xi), cos(xi)];
            }
        }
    }
    out
}

/// Where [`kernel`] is accurate: `|x| < 1e5` (false for NaN).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    f64::from_bits(x.to_bits() & !(1 << 63)) < 1.0e5
}

/// `(sin x, cos x)` for `|x| < 1e5`, branch-free (garbage, never a panic, elsewhere).
#[inline(always)]
#[allow(clippy::excessive_precision)]
fn kernel(x: f64) -> (f64, f64) {
    // fdlibm (k_sin.c, k_cos.c, e_rem_pio2.c), Copyright (C) 1993 by Sun Microsystems, Inc.:
    // "Permission to use, copy, modify, and distribute this software is freely granted, provided
    // that this notice is preserved."
    const S1: f64 = -1.66666666666666324348e-01;
    const S2: f64 = 8.33333333332248946124e-03;
    const S3: f64 = -1.98412698298579493134e-04;
    const S4: f64 = 2.75573137070700676789e-06;
    const S5: f64 = -2.50507602534068634195e-08;
    const S6: f64 = 1.58969099521155010221e-10;
    const C1: f64 = 4.16666666666666019037e-02;
    const C2: f64 = -1.38888888888741095749e-03;
    const C3: f64 = 2.48015872894767294178e-05;
    const C4: f64 = -2.75573143513906633035e-07;
    const C5: f64 = 2.08757232129817482790e-09;
    const C6: f64 = -1.13596475577881948265e-11;
    /// The first 33 bits of pi/2, and pi/2 - PIO2_1.
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_1T: f64 = 6.07710050650619224932e-11;
    const INVPIO2: f64 = 6.36619772367581382433e-01;
    /// Adding and subtracting 1.5 * 2^52 rounds to the nearest integer, whose low bits then
    /// sit in the low bits of the sum.
    const TOINT: f64 = 1.5 / f64::EPSILON;
    let t = x * INVPIO2 + TOINT;
    let k = t - TOINT;
    let quadrant = t.to_bits();
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let s = r + z * r * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let w = z * z;
    let rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_hz = 1.0 - hz;
    let c = one_hz + (((1.0 - one_hz) - hz) + z * rc);
    // Quadrant k mod 4: (s, c), (c, -s), (-s, -c), (-c, s).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = ((sb & !swap) | (cb & swap)) ^ ((quadrant & 2) << 62);
    let cos_bits = ((cb & !swap) | (sb & swap)) ^ ((quadrant.wrapping_add(1) & 2) << 62);
    (f64::from_bits(sin_bits), f64::from_bits(cos_bits))
}

/// Copies `src` into a fixed-size array, zero-filling what `src` lacks: the slice-to-array step of
/// the [`crate::FlatRobot`] implementations, which must not panic.
#[inline(always)]
pub fn array<const N: usize>(src: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, s) in out.iter_mut().zip(src) {
        *o = *s;
    }
    out
}

/// Copies `src` into `dst` as far as both reach: the array-to-slice step of the
/// [`crate::FlatRobot`] implementations.
#[inline(always)]
pub fn copy_into(dst: &mut [f64], src: &[f64]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = *s;
    }
}

/// Copies rows of `[q, qd, qdd]` into a fixed-size array, zero-filling what `src` lacks.
#[inline(always)]
pub fn rows<const N: usize>(src: &[[f64; 3]]) -> [[f64; 3]; N] {
    let mut out = [[0.0; 3]; N];
    for (o, s) in out.iter_mut().zip(src) {
        *o = *s;
    }
    out
}

/// Copies rows of `[q, qd, qdd]` into `dst` as far as both reach.
#[inline(always)]
pub fn copy_rows(dst: &mut [[f64; 3]], src: &[[f64; 3]]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = *s;
    }
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos_all};

    /// Against the platform's functions over the fast range, near multiples of pi/4 (where the
    /// quadrant changes), at its edge and beyond it.
    #[test]
    fn sin_cos_is_accurate() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let e = (s - x.sin()).abs().max((c - x.cos()).abs());
            assert!(e <= 2.3e-16, "sin_cos({x:e}) off by {e:e}");
            worst = worst.max(e);
        };
        for i in -200_000..=200_000 {
            check(i as f64 * 1.0e-3 * core::f64::consts::E);
        }
        for k in -4000..=4000 {
            let x = k as f64 * core::f64::consts::FRAC_PI_4;
            for d in [-1.0e-9, -1.0e-16, 0.0, 1.0e-16, 1.0e-9] {
                check(x + d);
            }
        }
        for x in [
            0.0, -0.0, 1.0e-300, 5e-324, 99_999.9, -99_999.9, 1.0e5, 3.0e5, -7.0e8, 1.0e300,
        ] {
            check(x);
        }
        assert!(worst > 0.0);
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn sin_cos_all_is_sin_cos() {
        let x = [0.3, -2.0e5, 7.5, f64::NAN, -1.0e-3, 1.0e5, 42.0];
        let all = sin_cos_all(x);
        for (xi, [s, c]) in x.iter().zip(all) {
            let (s0, c0) = sin_cos(*xi);
            assert!(
                s.to_bits() == s0.to_bits() && c.to_bits() == c0.to_bits(),
                "{xi}"
            );
        }
    }
}
