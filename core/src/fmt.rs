//! Numbers as a person reads a design value, without an allocator.

use core::fmt;

/// `x` to 4 significant digits, trailing zeros dropped (`0.0040725` -> `0.004073`, `2` -> `2`),
/// in scientific notation outside `1e-3 ..= 1e4`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

/// A fixed buffer that formatted text is written into.
struct Buf {
    bytes: [u8; 64],
    len: usize,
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

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write as _;
        let x = self.0;
        if x == 0.0 {
            return f.write_str("0");
        }
        let a = x.abs();
        if !(1e-3..1e4).contains(&a) {
            return write!(f, "{x:.3e}");
        }
        // Digits after the point for 4 significant ones: 3 - floor(log10 |x|), from the
        // magnitude band (no libm needed).
        let digits = match a {
            a if a >= 1e3 => 0,
            a if a >= 1e2 => 1,
            a if a >= 1e1 => 2,
            a if a >= 1.0 => 3,
            a if a >= 1e-1 => 4,
            a if a >= 1e-2 => 5,
            _ => 6,
        };
        let mut buf = Buf {
            bytes: [0; 64],
            len: 0,
        };
        write!(buf, "{x:.digits$}")?;
        let mut s = core::str::from_utf8(&buf.bytes[..buf.len]).map_err(|_| fmt::Error)?;
        if s.contains('.') {
            s = s.trim_end_matches('0').trim_end_matches('.');
        }
        f.write_str(s)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::Sig;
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
        ] {
            assert_eq!(format!("{}", Sig(x)), s, "{x}");
        }
    }
}
