//! Not part of the public API: generated code calls these.
//!
//! The few elementary functions generated code calls, so that it builds with and without `std`.
//!
//! With the `std` feature these are the platform's `f64` methods; without it, `libm`'s.

use crate::LANES;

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

/// Sine and cosine of `x` together: one argument reduction, a table and two short
/// polynomials, without branches for `|x| < 1e5` (the platform's `sin` and `cos` beyond, and for
/// NaN and infinities).
///
/// `x = k pi/32 + r` with `|r| <= pi/64` (Cody and Waite's reduction, `pi/32` in two parts so that
/// `k pi/32` is exact for `|k| < 2^20`); `sin x = S_k + (S_k (cos r - 1) + C_k sin r)` and `cos x =
/// C_k + (C_k (cos r - 1) - S_k sin r)` with `(S_k, C_k) = (sin, cos)(k pi/32)` from a table of 64
/// and Taylor polynomials of degree 7 and 8 in `r` (truncation below 5e-18). Absolute error
/// within 2.3e-16 of the platform's functions (see the tests).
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

/// [`symmetric_fill_into`] by value: the matrix is built where the caller keeps it (each entry
/// assigned to its place rather than through a borrow, so that the compiler can build the result
/// in the caller's memory).
#[inline]
pub fn symmetric_fill<const N: usize>(parts: &[[f64; N]; 6]) -> [[f64; N]; N] {
    let [diag, row1, px, py, vx, vy] = parts;
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..i {
            m[i][k] = row1[i] - px[k] * vx[i] - py[k] * vy[i];
        }
        m[i][i] = diag[i];
        for k in i + 1..N {
            m[i][k] = row1[k] - px[i] * vx[k] - py[i] * vy[k];
        }
    }
    m
}

/// Writes into `m` the symmetric matrix with `M_kk = diag[k]` and, for `i < k`, `M_ik = M_ki =
/// row1[k] - px[i] vx[k] - py[i] vy[k]`, `parts = [diag, row1, px, py, vx, vy]`: a planar arm's
/// mass matrix from its composite inertias (`row1` the first row, `p` the joint positions, `v`
/// the first moments of the distal links).
/// Every entry is written, row by row, each computed where it is stored, in the same operations
/// on both sides of the diagonal, so the result is exactly symmetric. (Indices stay below `N` by
/// the loops' bounds.)
#[inline]
pub fn symmetric_fill_into<const N: usize>(m: &mut [[f64; N]; N], parts: &[[f64; N]; 6]) {
    let [diag, row1, px, py, vx, vy] = parts;
    for (i, row) in m.iter_mut().enumerate() {
        for k in 0..i {
            row[k] = row1[i] - px[k] * vx[i] - py[k] * vy[i];
        }
        row[i] = diag[i];
        for k in i + 1..N {
            row[k] = row1[k] - px[i] * vx[k] - py[i] * vy[k];
        }
    }
}

/// `m` as an `N x N` row-major matrix, if it has exactly `N * N` entries: how the
/// [`crate::FlatRobot`] implementations of large arms write the mass matrix straight into the
/// caller's slice.
#[inline(always)]
pub fn square_mut<const N: usize>(m: &mut [f64]) -> Option<&mut [[f64; N]; N]> {
    let (rows, rest) = m.as_chunks_mut::<N>();
    if rest.is_empty() {
        rows.try_into().ok()
    } else {
        None
    }
}

/// Where [`kernel`] is accurate: `|x| < 1e5` (false for NaN).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    f64::from_bits(x.to_bits() & !(1 << 63)) < 1.0e5
}

/// `(sin, cos)(j pi/32)` for `j = 0..64`, each the nearest double to the exact value.
#[allow(clippy::approx_constant)]
const TABLE: [[f64; 2]; 64] = [
    [0.0, 1.0],
    [0.0980171403295606, 0.9951847266721969],
    [0.19509032201612828, 0.9807852804032304],
    [0.2902846772544624, 0.9569403357322088],
    [0.3826834323650898, 0.9238795325112867],
    [0.47139673682599764, 0.881921264348355],
    [0.5555702330196022, 0.8314696123025452],
    [0.6343932841636455, 0.773010453362737],
    [0.7071067811865476, 0.7071067811865476],
    [0.773010453362737, 0.6343932841636455],
    [0.8314696123025452, 0.5555702330196022],
    [0.881921264348355, 0.47139673682599764],
    [0.9238795325112867, 0.3826834323650898],
    [0.9569403357322088, 0.2902846772544624],
    [0.9807852804032304, 0.19509032201612828],
    [0.9951847266721969, 0.0980171403295606],
    [1.0, 0.0],
    [0.9951847266721969, -0.0980171403295606],
    [0.9807852804032304, -0.19509032201612828],
    [0.9569403357322088, -0.2902846772544624],
    [0.9238795325112867, -0.3826834323650898],
    [0.881921264348355, -0.47139673682599764],
    [0.8314696123025452, -0.5555702330196022],
    [0.773010453362737, -0.6343932841636455],
    [0.7071067811865476, -0.7071067811865476],
    [0.6343932841636455, -0.773010453362737],
    [0.5555702330196022, -0.8314696123025452],
    [0.47139673682599764, -0.881921264348355],
    [0.3826834323650898, -0.9238795325112867],
    [0.2902846772544624, -0.9569403357322088],
    [0.19509032201612828, -0.9807852804032304],
    [0.0980171403295606, -0.9951847266721969],
    [0.0, -1.0],
    [-0.0980171403295606, -0.9951847266721969],
    [-0.19509032201612828, -0.9807852804032304],
    [-0.2902846772544624, -0.9569403357322088],
    [-0.3826834323650898, -0.9238795325112867],
    [-0.47139673682599764, -0.881921264348355],
    [-0.5555702330196022, -0.8314696123025452],
    [-0.6343932841636455, -0.773010453362737],
    [-0.7071067811865476, -0.7071067811865476],
    [-0.773010453362737, -0.6343932841636455],
    [-0.8314696123025452, -0.5555702330196022],
    [-0.881921264348355, -0.47139673682599764],
    [-0.9238795325112867, -0.3826834323650898],
    [-0.9569403357322088, -0.2902846772544624],
    [-0.9807852804032304, -0.19509032201612828],
    [-0.9951847266721969, -0.0980171403295606],
    [-1.0, 0.0],
    [-0.9951847266721969, 0.0980171403295606],
    [-0.9807852804032304, 0.19509032201612828],
    [-0.9569403357322088, 0.2902846772544624],
    [-0.9238795325112867, 0.3826834323650898],
    [-0.881921264348355, 0.47139673682599764],
    [-0.8314696123025452, 0.5555702330196022],
    [-0.773010453362737, 0.6343932841636455],
    [-0.7071067811865476, 0.7071067811865476],
    [-0.6343932841636455, 0.773010453362737],
    [-0.5555702330196022, 0.8314696123025452],
    [-0.47139673682599764, 0.881921264348355],
    [-0.3826834323650898, 0.9238795325112867],
    [-0.2902846772544624, 0.9569403357322088],
    [-0.19509032201612828, 0.9807852804032304],
    [-0.0980171403295606, 0.9951847266721969],
];

/// `(sin x, cos x)` for `|x| < 1e5`, branch-free (garbage, never a panic, elsewhere).
#[inline(always)]
fn kernel(x: f64) -> (f64, f64) {
    /// `32 / pi`.
    const INV: f64 = 10.185916357881302;
    /// The first 33 bits of `pi/32`, and `pi/32` less them.
    const PI32_HI: f64 = 0.09817477042088285;
    const PI32_LO: f64 = 3.79818781656637e-12;
    /// Adding and subtracting 1.5 * 2^52 rounds to the nearest integer, whose low bits then sit
    /// in the low bits of the sum.
    const TOINT: f64 = 1.5 / f64::EPSILON;
    let t = x * INV + TOINT;
    let k = t - TOINT;
    let r = (x - k * PI32_HI) - k * PI32_LO;
    let z = r * r;
    let sin_r = r + r * z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0)));
    let cos_r_1 = z * (-0.5 + z * (1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0))));
    let [sk, ck] = match TABLE.get((t.to_bits() & 63) as usize) {
        Some(v) => *v,
        None => [0.0, 1.0],
    };
    (
        sk + (sk * cos_r_1 + ck * sin_r),
        ck + (ck * cos_r_1 - sk * sin_r),
    )
}

/// Evaluates `f` at each of the [`LANES`] points whose inputs are lane `l` of `z` (`z[d][l]`)
/// and of `proximal` (`proximal[k][o][l]`), each as the fixed-size array `f` takes (zero-filled
/// where the slices are short), into lane `l` of `tau` (as far as it reaches): the loop of
/// [`crate::FlatRobot::law_motor_torques_lanes`] around a generated law's torques.
#[inline(always)]
pub fn each_lane<const K: usize, const P: usize, const T: usize>(
    z: &[[f64; LANES]],
    proximal: &[[[f64; LANES]; 3]],
    tau: &mut [[f64; LANES]],
    f: impl Fn(&[f64; K], &[[f64; 3]; P]) -> [f64; T],
) {
    // Fixed sizes once, so that each lane reads without a check (a copy only of a short slice).
    let (z_short, p_short);
    let z: &[[f64; LANES]; K] = match z.first_chunk::<K>() {
        Some(head) => head,
        None => {
            z_short = core::array::from_fn(|d| z.get(d).copied().unwrap_or([0.0; LANES]));
            &z_short
        }
    };
    let p: &[[[f64; LANES]; 3]; P] = match proximal.first_chunk::<P>() {
        Some(head) => head,
        None => {
            p_short =
                core::array::from_fn(|k| proximal.get(k).copied().unwrap_or([[0.0; LANES]; 3]));
            &p_short
        }
    };
    let mut out = [[0.0; LANES]; T];
    for l in 0..LANES {
        let t = f(
            &core::array::from_fn(|d| z[d][l]),
            &core::array::from_fn(|k| core::array::from_fn(|o| p[k][o][l])),
        );
        for i in 0..T {
            out[i][l] = t[i];
        }
    }
    for (d, s) in tau.iter_mut().zip(&out) {
        *d = *s;
    }
}

/// Copies `src` into a fixed-size array, zero-filling what `src` lacks: the slice-to-array step of
/// the [`crate::FlatRobot`] implementations, which must not panic.
#[inline(always)]
pub fn array<const N: usize>(src: &[f64]) -> [f64; N] {
    // The usual case first, a copy of fixed size (no call of `memcpy` for a few numbers).
    match src.first_chunk::<N>() {
        Some(head) => *head,
        None => short_array(src),
    }
}

/// [`array`] of a short `src`: out of line, so that the compiler does not fold the two copies
/// into one `memcpy` call of variable length.
#[cold]
#[inline(never)]
fn short_array<const N: usize>(src: &[f64]) -> [f64; N] {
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
    // Inlined on an array `src`, its length is known: a copy of fixed size (the short case out
    // of line, else the two fold into one `memcpy` call of variable length).
    match dst.get_mut(..src.len()) {
        Some(d) => d.copy_from_slice(src),
        None => copy_short(dst, src),
    }
}

/// [`copy_into`] where `dst` is the shorter.
#[cold]
#[inline(never)]
fn copy_short(dst: &mut [f64], src: &[f64]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = *s;
    }
}

/// Copies rows of `[q, qd, qdd]` into a fixed-size array, zero-filling what `src` lacks.
#[inline(always)]
pub fn rows<const N: usize>(src: &[[f64; 3]]) -> [[f64; 3]; N] {
    match src.first_chunk::<N>() {
        Some(head) => *head,
        None => short_rows(src),
    }
}

/// [`rows`] of a short `src` (out of line, as [`short_array`]).
#[cold]
#[inline(never)]
fn short_rows<const N: usize>(src: &[[f64; 3]]) -> [[f64; 3]; N] {
    let mut out = [[0.0; 3]; N];
    for (o, s) in out.iter_mut().zip(src) {
        *o = *s;
    }
    out
}

/// Copies rows of `[q, qd, qdd]` into `dst` as far as both reach.
#[inline(always)]
pub fn copy_rows(dst: &mut [[f64; 3]], src: &[[f64; 3]]) {
    match dst.get_mut(..src.len()) {
        Some(d) => d.copy_from_slice(src),
        None => copy_rows_short(dst, src),
    }
}

/// [`copy_rows`] where `dst` is the shorter (out of line, as [`copy_short`]).
#[cold]
#[inline(never)]
fn copy_rows_short(dst: &mut [[f64; 3]], src: &[[f64; 3]]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = *s;
    }
}

/// Solves `m x = rhs` in place for a symmetric positive definite `m` (Cholesky, `m`'s lower
/// triangle overwritten by the factor); `false` when `m` is not positive definite (or not
/// finite), and then `rhs` is unspecified.
// The factorisation indexes rows and columns as the textbook does.
#[allow(clippy::needless_range_loop)]
pub fn cholesky_solve<const N: usize>(m: &mut [[f64; N]; N], rhs: &mut [f64; N]) -> bool {
    for j in 0..N {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = sqrt(d);
        m[j][j] = d;
        for i in j + 1..N {
            let mut v = m[i][j];
            for k in 0..j {
                v -= m[i][k] * m[j][k];
            }
            m[i][j] = v / d;
        }
    }
    for i in 0..N {
        let mut v = rhs[i];
        for k in 0..i {
            v -= m[i][k] * rhs[k];
        }
        rhs[i] = v / m[i][i];
    }
    for i in (0..N).rev() {
        let mut v = rhs[i];
        for k in i + 1..N {
            v -= m[k][i] * rhs[k];
        }
        rhs[i] = v / m[i][i];
    }
    true
}

/// The proximal flat outputs of a state: `[q_k, qd_k, qdd_k]` for joints `1 ..= K`, the
/// accelerations from the forward dynamics `M qdd = [tau; s] - b - g` (`s`: the passive joints'
/// spring and damper torques). What the generated `proximal_from_state` calls; NaN accelerations
/// where `m` is not positive definite.
#[allow(clippy::too_many_arguments)]
pub fn proximal_from_state<const N: usize, const P: usize, const M: usize, const K: usize>(
    mut m: [[f64; N]; N],
    b: &[f64; N],
    g: &[f64; N],
    s: &[f64; P],
    q: &[f64; N],
    qd: &[f64; N],
    tau: &[f64; M],
) -> [[f64; 3]; K] {
    let mut rhs = [0.0; N];
    for (i, r) in rhs.iter_mut().enumerate() {
        let applied = if i < M {
            tau[i]
        } else {
            s.get(i - M).copied().unwrap_or(0.0)
        };
        *r = applied - b[i] - g[i];
    }
    if !cholesky_solve(&mut m, &mut rhs) {
        rhs = [f64::NAN; N];
    }
    let mut out = [[0.0; 3]; K];
    for (k, o) in out.iter_mut().enumerate() {
        *o = [
            q.get(k).copied().unwrap_or(f64::NAN),
            qd.get(k).copied().unwrap_or(f64::NAN),
            rhs.get(k).copied().unwrap_or(f64::NAN),
        ];
    }
    out
}

/// The maximum of `f` on `[a, b]` by Brent's method (golden section with parabolic steps), to
/// `rel` of the interval in `t` (`1e-10` puts the value at rounding level): `(t, f(t))`. The
/// true extrema of the motor limits (`limits::extrema`) and of the online planner.
pub fn brent_max(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, rel: f64) -> (f64, f64) {
    let x = a + GOLDEN * (b - a);
    let fx = -f(x);
    let tol = rel * (b - a).abs().max(f64::MIN_POSITIVE);
    let (t, v) = brent_from(|t| -f(t), a, b, tol, [(x, fx); 3], 0.0, |_, _| false);
    (t, -v)
}

/// As [`brent_max`], where `f` is known at `a < x < b` and `f(x)` is the highest of the three
/// (a grid's local maximum): the first step is the vertex of the parabola through them, not a
/// golden section. On the online planner's peaks it makes a fifth fewer evaluations (counted
/// over the benchmark's states); it is not fewer on every function. `(t, f(t))`.
pub fn brent_max_seeded(
    mut f: impl FnMut(f64) -> f64,
    (a, fa): (f64, f64),
    (x, fx): (f64, f64),
    (b, fb): (f64, f64),
    rel: f64,
) -> (f64, f64) {
    // w and v are the bracket's ends; a step as long as the bracket lets the parabola in.
    let tol = rel * (b - a).abs().max(f64::MIN_POSITIVE);
    let seed = [(x, -fx), (a, -fa), (b, -fb)];
    let (t, v) = brent_from(|t| -f(t), a, b, tol, seed, b - a, |_, _| false);
    (t, -v)
}

/// The minimum of `f` on `[a, b]` by Brent's method, where `f` is known at `a < x < b` and
/// `f(x)` is the lowest of the three (as [`brent_max_seeded`]), to `tol` in `x`, or sooner
/// where `done(width, least)` says the bracket's width and the least value found are enough:
/// `(x, f(x))` of the least value found.
pub fn brent_min_seeded(
    f: impl FnMut(f64) -> f64,
    (a, fa): (f64, f64),
    (x, fx): (f64, f64),
    (b, fb): (f64, f64),
    tol: f64,
    done: impl FnMut(f64, f64) -> bool,
) -> (f64, f64) {
    brent_from(f, a, b, tol, [(x, fx), (a, fa), (b, fb)], b - a, done)
}

/// The golden section's share.
const GOLDEN: f64 = 0.381_966_011_250_105;

/// Brent's minimisation of `g` on `[a, b]` to `tol` from its best point `x`, second best `w`
/// and previous `v` (with their values) and the step before last `e`, stopping sooner where
/// `done(b - a, g(x))`.
fn brent_from(
    mut g: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    tol: f64,
    [(mut x, mut fx), (mut w, mut fw), (mut v, mut fv)]: [(f64, f64); 3],
    e0: f64,
    mut done: impl FnMut(f64, f64) -> bool,
) -> (f64, f64) {
    let (mut d, mut e): (f64, f64) = (e0, e0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) || done(b - a, fx) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            let mut p = (x - v) * q0 - (x - w) * r;
            let mut q = 2.0 * (q0 - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = g(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// `int_lo^hi f` by the composite Simpson rule on `n` (even) intervals: the tests' independent
/// quadrature.
#[cfg(test)]
pub(crate) fn simpson(lo: f64, hi: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (hi - lo) / n as f64;
    let sum: f64 = (0..=n)
        .map(|i| {
            let weight = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            weight * f(lo + i as f64 * h)
        })
        .sum();
    sum * h / 3.0
}

#[cfg(test)]
mod tests {
    use super::{brent_max, brent_max_seeded, brent_min_seeded, simpson, sin_cos, sin_cos_all};

    /// Simpson's rule is exact for cubics.
    #[test]
    fn simpson_is_exact_for_a_cubic() {
        let v = simpson(-1.0, 2.0, 6, |x| x * x * x - 2.0 * x + 1.0);
        // x^4/4 - x^2 + x from -1 to 2: (4 - 4 + 2) - (1/4 - 1 - 1) = 3.75.
        assert!((v - 3.75).abs() < 1e-12, "{v}");
    }

    /// Seeded by three grid points about a smooth maximum, Brent's method finds the maximum
    /// that calculus gives (`1 + 0.3 sin t` peaks at `t = pi / 2`), as the unseeded one does,
    /// at a search's tolerance and at the last check's, from a seed on either side.
    #[test]
    fn a_seeded_brent_finds_the_maximum_calculus_gives() {
        let f = |t: f64| 1.0 + 0.3 * t.sin();
        let half_pi = core::f64::consts::FRAC_PI_2;
        for (a, x, b) in [(1.3, 1.5, 1.7), (1.5, 1.6, 1.7), (1.45, 1.55, 1.65)] {
            for rel in [3e-3, 1e-8] {
                let (tp, vp) = brent_max(f, a, b, rel);
                let (ts, vs) = brent_max_seeded(f, (a, f(a)), (x, f(x)), (b, f(b)), rel);
                // The value is flat at the top: within rel^2 of the bracket.
                let tol_v = 0.3 * (rel * (b - a)).powi(2) * 16.0 + 1e-15;
                for (t, v) in [(tp, vp), (ts, vs)] {
                    // Where, to the tolerance or to what rounding lets a flat top show.
                    assert!(
                        (t - half_pi).abs() < 4.0 * rel * (b - a) + 3e-8,
                        "{t} at {rel}"
                    );
                    assert!((v - 1.3).abs() <= tol_v, "{v} at {rel}");
                }
            }
        }
    }

    /// The seeded minimiser finds the minimum calculus gives (`x^2 - ln x` is least at
    /// `x = 1/sqrt 2`), in fewer evaluations than golden sections need for the same width, and
    /// stops as soon as its `done` says.
    #[test]
    fn a_seeded_brent_finds_the_minimum_calculus_gives() {
        let f = |x: f64| x * x - x.ln();
        let best = core::f64::consts::FRAC_1_SQRT_2;
        let (a, x, b) = (0.2, 0.9, 2.0);
        let tol = 1e-6;
        let mut n = 0;
        let (t, v) = brent_min_seeded(
            |x| {
                n += 1;
                f(x)
            },
            (a, f(a)),
            (x, f(x)),
            (b, f(b)),
            tol,
            |_, _| false,
        );
        assert!((t - best).abs() < 4.0 * tol, "{t}");
        assert!((v - f(best)).abs() < 1e-10, "{v}");
        // Golden sections narrow 1.8 to 4e-6 in ln(4e-6 / 1.8) / ln(0.618) = 27 evaluations.
        assert!(n < 20, "{n} evaluations");
        // Told to stop once a value below 0.9 is found: the first that is.
        let mut seen = Vec::new();
        let (_, v) = brent_min_seeded(
            |x| {
                seen.push(f(x));
                f(x)
            },
            (a, f(a)),
            (x, f(x)),
            (b, f(b)),
            tol,
            |_, least| least < 0.9,
        );
        let first = seen
            .iter()
            .position(|&y| y < 0.9)
            .expect("a value below 0.9");
        assert_eq!((seen.len(), v), (first + 1, seen[first]));
    }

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
        for i in -100_000..=100_000 {
            check(i as f64 * 0.999_999_7);
        }
        for k in -2000..=2000 {
            let x = k as f64 * core::f64::consts::PI / 64.0;
            for d in [-1.0e-12, 0.0, 1.0e-12] {
                check(x + d);
            }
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
    fn symmetric_fill_is_the_formula_and_writes_every_entry() {
        let diag = [5.0, 4.0, 3.0];
        let row1 = [5.0, 2.0, 1.5];
        let (px, py) = ([0.0, 0.3, -0.7], [0.0, 0.2, 0.9]);
        let (vx, vy) = ([9.0, 1.25, -0.5], [9.0, 0.75, 2.0]);
        let mut m = [[f64::NAN; 3]; 3];
        let parts = [diag, row1, px, py, vx, vy];
        super::symmetric_fill_into(&mut m, &parts);
        assert_eq!(m, super::symmetric_fill(&parts));
        for i in 0..3 {
            assert_eq!(m[i][i], diag[i]);
            for k in i + 1..3 {
                let want = row1[k] - px[i] * vx[k] - py[i] * vy[k];
                assert_eq!(m[i][k].to_bits(), want.to_bits());
                assert_eq!(m[k][i].to_bits(), want.to_bits());
            }
        }
    }

    #[test]
    fn square_mut_takes_exactly_n_by_n() {
        let mut v: Vec<f64> = (0..9).map(f64::from).collect();
        let m = super::square_mut::<3>(&mut v).expect("9 entries");
        assert_eq!(m[1], [3.0, 4.0, 5.0]);
        m[2][0] = -1.0;
        assert_eq!(v[6], -1.0);
        assert!(super::square_mut::<3>(&mut v[..8]).is_none());
        assert!(super::square_mut::<2>(&mut v).is_none());
        let mut more = vec![0.0; 12];
        assert!(super::square_mut::<3>(&mut more).is_none());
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
