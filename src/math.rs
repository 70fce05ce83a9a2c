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

/// Sine and cosine of `x` together.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    (sin(x), cos(x))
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
