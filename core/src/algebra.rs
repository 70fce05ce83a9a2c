//! The operations the tail's derivation needs, so that it is written once and run twice: on
//! numbers ([`Numeric`], the runtime) and on the generator's expression graph (whose results are
//! emitted as straight-line Rust).

/// A commutative ring with reciprocals of the values the derivation divides by (stiffnesses and
/// sums of positive inertias, which the parameter rules keep away from zero).
pub trait Algebra {
    /// A value: a number, or a handle to an expression.
    type E: Copy + PartialEq + core::fmt::Debug;

    /// The constant `x`.
    fn num(&mut self, x: f64) -> Self::E;
    /// `a + b`.
    fn add(&mut self, a: Self::E, b: Self::E) -> Self::E;
    /// `a * b`.
    fn mul(&mut self, a: Self::E, b: Self::E) -> Self::E;
    /// `1 / a`.
    fn recip(&mut self, a: Self::E) -> Self::E;
    /// Whether `a` is exactly zero (so that a product with it can be dropped).
    fn is_zero(&self, a: Self::E) -> bool;

    /// `-a`.
    fn neg(&mut self, a: Self::E) -> Self::E {
        let m1 = self.num(-1.0);
        self.mul(m1, a)
    }

    /// `a - b`.
    fn sub(&mut self, a: Self::E, b: Self::E) -> Self::E {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// `0`.
    fn zero(&mut self) -> Self::E {
        self.num(0.0)
    }

    /// `1`.
    fn one(&mut self) -> Self::E {
        self.num(1.0)
    }
}

/// Plain `f64` arithmetic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Numeric;

impl Algebra for Numeric {
    type E = f64;

    fn num(&mut self, x: f64) -> f64 {
        x
    }
    fn add(&mut self, a: f64, b: f64) -> f64 {
        a + b
    }
    fn mul(&mut self, a: f64, b: f64) -> f64 {
        a * b
    }
    fn recip(&mut self, a: f64) -> f64 {
        1.0 / a
    }
    fn is_zero(&self, a: f64) -> bool {
        a == 0.0
    }
}
