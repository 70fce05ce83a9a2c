//! Numbers as a datasheet writes them: significant digits, powers of ten with superscripts.

use flatarm::fmt::Significant;

/// `value` to `digits` significant digits, as the datasheet writes numbers: plain decimals for
/// magnitudes from 0.001 to below 1e6, otherwise a power of ten in superscript (`2.6×10⁻⁵`);
/// core's [`Significant`] formats it.
pub fn fmt_sig(value: f64, digits: usize) -> String {
    Significant::superscript(value, digits).to_string()
}
