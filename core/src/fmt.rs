//! Numbers as a person reads a design value, without an allocator: the one significant-digit
//! formatter of flatarm, for messages ([`Sig`]), generated docs and datasheets ([`Significant`]).

use core::fmt;

/// `x` to 4 significant digits, trailing zeros dropped (`0.0040725` -> `0.004073`, `2` -> `2`),
/// in Rust's `e` notation outside `1e-3 ..< 1e4` (`1.000e-5`): how messages and generated docs
/// print design values. The same as [`Significant::new`]`(x, 4)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

/// How [`Significant`] writes a number outside its plain band.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exponent {
    /// Rust's `e` notation with every digit (`1.000e-5`), outside `1e-3 ..< 1e4`: text that a
    /// program or a reader may parse back.
    E,
    /// A power of ten with superscripts and trailing zeros dropped (`2.6×10⁻⁵`), outside
    /// `1e-3 ..< 1e6`: typeset text (datasheets, figures).
    Superscript,
}

impl Exponent {
    /// The decimal exponents written without a power of ten.
    fn plain(self) -> core::ops::Range<i32> {
        match self {
            Exponent::E => -3..4,
            Exponent::Superscript => -3..6,
        }
    }
}

/// `value` to `digits` significant digits (at least 1), trailing zeros dropped, in plain
/// decimals inside a band of magnitudes and with a power of ten outside it, as `exponent` says.
/// The band is judged after rounding (`9.99995` to 4 digits is `10`). `NaN`, `∞` and `-∞` print
/// as such; `-0` as `0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Significant {
    /// The number.
    pub value: f64,
    /// Significant digits, at least 1.
    pub digits: usize,
    /// How a number outside the plain band is written.
    pub exponent: Exponent,
}

impl Significant {
    /// `value` to `digits` significant digits in [`Exponent::E`] notation.
    pub fn new(value: f64, digits: usize) -> Self {
        Significant {
            value,
            digits,
            exponent: Exponent::E,
        }
    }

    /// `value` to `digits` significant digits, powers of ten in superscript.
    pub fn superscript(value: f64, digits: usize) -> Self {
        Significant {
            value,
            digits,
            exponent: Exponent::Superscript,
        }
    }
}

/// A fixed buffer that formatted text is written into.
struct Buf {
    bytes: [u8; 64],
    len: usize,
}

impl Buf {
    fn new() -> Self {
        Buf {
            bytes: [0; 64],
            len: 0,
        }
    }

    fn as_str(&self) -> Result<&str, fmt::Error> {
        core::str::from_utf8(&self.bytes[..self.len]).map_err(|_| fmt::Error)
    }
}

impl fmt::Write for Buf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// `s` without the trailing zeros of its fraction (and without a bare point).
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Writes the exponent `e` in superscript digits.
fn write_superscript(f: &mut fmt::Formatter<'_>, e: i32) -> fmt::Result {
    use fmt::Write as _;
    let mut buf = Buf::new();
    write!(buf, "{e}")?;
    for c in buf.as_str()?.chars() {
        f.write_str(match c {
            '-' => "⁻",
            '0' => "⁰",
            '1' => "¹",
            '2' => "²",
            '3' => "³",
            '4' => "⁴",
            '5' => "⁵",
            '6' => "⁶",
            '7' => "⁷",
            '8' => "⁸",
            _ => "⁹",
        })?;
    }
    Ok(())
}

impl fmt::Display for Significant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write as _;
        let x = self.value;
        if x.is_nan() {
            return f.write_str("NaN");
        }
        if x.is_infinite() {
            return f.write_str(if x > 0.0 { "∞" } else { "-∞" });
        }
        if x == 0.0 {
            return f.write_str("0");
        }
        let digits = self.digits.max(1);
        // The decimal exponent after rounding to `digits`, from Rust's own `e` notation.
        let mut sci = Buf::new();
        write!(sci, "{:.*e}", digits - 1, x)?;
        let sci = sci.as_str()?;
        let (mantissa, exp) = sci.split_once('e').unwrap_or((sci, "0"));
        let exp: i32 = exp.parse().map_err(|_| fmt::Error)?;
        if self.exponent.plain().contains(&exp) {
            let decimals = usize::try_from(digits as i32 - 1 - exp).unwrap_or(0);
            let mut buf = Buf::new();
            write!(buf, "{x:.decimals$}")?;
            return f.write_str(trim_zeros(buf.as_str()?));
        }
        match self.exponent {
            Exponent::E => f.write_str(sci),
            Exponent::Superscript => {
                f.write_str(trim_zeros(mantissa))?;
                f.write_str("×10")?;
                write_superscript(f, exp)
            }
        }
    }
}

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&Significant::new(self.0, 4), f)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::{Sig, Significant};
    use std::format;

    #[test]
    fn four_significant_digits() {
        for (x, s) in [
            (0.0, "0"),
            (2.0, "2"),
            (0.0040726, "0.004073"),
            (123.456, "123.5"),
            (-1.5e-2, "-0.015"),
            (9999.4, "9999"),
            (1.0e-5, "1.000e-5"),
            (2.5e6, "2.500e6"),
            // Judged after rounding: 9999.6 is 1.000e4 to four digits.
            (9999.6, "1.000e4"),
            (0.00099996, "0.001"),
        ] {
            assert_eq!(format!("{}", Sig(x)), s, "{x}");
        }
    }

    /// The datasheet's style: powers of ten in superscript beyond `1e-3 ..< 1e6`.
    #[test]
    fn superscript_powers_of_ten() {
        for (v, want) in [
            (0.0, "0"),
            (-0.0, "0"),
            (1.0, "1"),
            (0.0026, "0.0026"),
            (0.15, "0.15"),
            (123.456, "123.5"),
            (-123.456, "-123.5"),
            (9.99995, "10"),
            (0.001, "0.001"),
            (0.000999999, "0.001"),
            (0.00099, "9.9×10⁻⁴"),
            (1.52e-4, "1.52×10⁻⁴"),
            (2.0e-18, "2×10⁻¹⁸"),
            (123456.0, "123456"),
            (1234567.0, "1.235×10⁶"),
            (99999.0, "99999"),
            (1.5e7, "1.5×10⁷"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-∞"),
        ] {
            assert_eq!(format!("{}", Significant::superscript(v, 4)), want, "{v}");
        }
        assert_eq!(
            format!("{}", Significant::superscript(8.796459, 6)),
            "8.79646"
        );
        assert_eq!(format!("{}", Significant::superscript(2.7, 0)), "3");
    }
}
