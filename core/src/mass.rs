//! The two numbers per link that decide flatness, and the inertias the tail laws use
//! (docs/physics.md, "The equations flatarm derives"). The one copy of these formulas in flatarm.

use crate::rules::{Derived, ParamError};
use crate::spec::Link;

/// Mass properties of link `k` with everything beyond it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkMass {
    /// `D_k = sum over l > k of (m_l + m_cl)`: mass beyond link k, kg.
    pub distal_mass: f64,
    /// `S_k = m_k a_Gk - m_ck a_ck + D_k a_k`: static moment about joint k of links k..n along
    /// link k, kg m. The centre of mass of links k..n is on joint k exactly when `S_k = 0`.
    pub static_moment: f64,
    /// `J_k = I_Gk + m_k a_Gk^2 + m_ck a_ck^2 + D_k a_k^2`: inertia of link k about joint k with
    /// the distal mass lumped at joint k+1, kg m^2.
    pub inertia: f64,
    /// `m_k + m_ck + D_k`: mass of links k..n with their counterweights, kg.
    pub assembly_mass: f64,
}

impl LinkMass {
    /// Link `l`'s properties given the mass beyond it.
    pub fn of(l: &Link, distal_mass: f64) -> Self {
        LinkMass {
            distal_mass,
            static_moment: l.mass * l.com - l.counterweight_mass * l.counterweight_distance
                + distal_mass * l.length,
            inertia: l.inertia
                + l.mass * l.com * l.com
                + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance
                + distal_mass * l.length * l.length,
            assembly_mass: l.mass + l.counterweight_mass + distal_mass,
        }
    }

    /// `S_k / (m_k + m_ck + D_k)`: how far the centre of mass of links k..n sits ahead of joint
    /// k along link k (negative: behind it), m.
    pub fn offset(&self) -> f64 {
        self.static_moment / self.assembly_mass
    }

    /// The static moment of the link's own mass and everything beyond, without its
    /// counterweight: what a counterweight must cancel, kg m.
    pub fn forward_moment(&self, l: &Link) -> f64 {
        l.mass * l.com + self.distal_mass * l.length
    }

    /// Whether the centre of mass of links k..n is within `tolerance` (m) of joint k: the
    /// balance predicate of flatness (docs/physics.md, "Balance (flatness)").
    pub fn is_balanced(&self, tolerance: f64) -> bool {
        self.offset().abs() <= tolerance
    }

    /// Whether `S_k` is zero up to the rounding of its three terms (a few ulps of the largest):
    /// a counterweight computed to cancel the link exactly leaves such a residue, like
    /// `-4.3e-19 kg m` for the paper's 4-DOF, which is no physical offset.
    pub fn static_moment_is_rounding(&self, l: &Link) -> bool {
        let terms =
            self.forward_moment(l).abs() + (l.counterweight_mass * l.counterweight_distance).abs();
        self.static_moment.abs() <= 4.0 * f64::EPSILON * terms
    }
}

/// The mass properties of every link, from the tip inward, into `out` (`out[k]` is link k+1;
/// entries beyond `links.len()` are left alone).
pub fn mass_properties(links: &[Link], out: &mut [LinkMass]) {
    let mut distal = 0.0;
    for (l, o) in links.iter().zip(out.iter_mut()).rev() {
        *o = LinkMass::of(l, distal);
        distal += l.mass + l.counterweight_mass;
    }
}

/// [`mass_properties`] of a fixed-size chain, for no_std callers without an allocator.
pub fn mass_properties_of<const N: usize>(links: &[Link; N]) -> [LinkMass; N] {
    let mut out = [LinkMass::default(); N];
    mass_properties(links, &mut out);
    out
}

/// The derived-quantity rules: `D_k`, `S_k`, `J_k` finite for every link, and the last link's
/// inertia about its joint `J_n > 0` (else its passive joint has no dynamics). Values that are
/// valid one by one can still overflow (`com: 1e200`) or underflow when combined.
pub fn check_derived(links: &[Link]) -> Result<(), ParamError> {
    let mut distal = 0.0;
    for (i, l) in links.iter().enumerate().rev() {
        let p = LinkMass::of(l, distal);
        for (quantity, value) in [
            (Derived::DistalMass, p.distal_mass),
            (Derived::StaticMoment, p.static_moment),
            (Derived::Inertia, p.inertia),
        ] {
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    quantity,
                    link: i + 1,
                    value,
                });
            }
        }
        if i + 1 == links.len() && p.inertia <= 0.0 {
            return Err(ParamError::NoTailInertia { link: i + 1 });
        }
        distal += l.mass + l.counterweight_mass;
    }
    Ok(())
}

/// The tail inertia `I*_k = J_k + ... + J_n` (paper eq. 2) of the `i`-th of the links whose
/// inertias `tail_j` lists, from the tip inward: `tail_j` is `J_m0 ..= J_n` (1-based `m0 = n - p`,
/// the last motor's link) or any run of links ending at the tip; 0 past its end.
pub fn tail_inertia(tail_j: &[f64], i: usize) -> f64 {
    tail_j.get(i..).map_or(0.0, |tail| tail.iter().sum())
}

/// The tail inertias `I*_k = J_k + ... + J_n` of the last `out.len()` links into `out`
/// (`out[0]` is link `n - out.len() + 1`; for one passive joint, `out = [I*_(n-1), I*_n]`), from
/// every link's mass properties. Entries beyond the links are 0.
pub fn tail_inertias(props: &[LinkMass], out: &mut [f64]) {
    let first = props.len().saturating_sub(out.len());
    for (k, o) in out.iter_mut().enumerate() {
        *o = props
            .get(first + k..)
            .map_or(0.0, |tail| tail.iter().map(|p| p.inertia).sum());
    }
}

/// [`tail_inertias`] of a fixed-size chain (`P1` = p + 1 tail links), for no_std callers
/// without an allocator: a parametric robot's `new`.
pub fn tail_inertias_of<const N: usize, const P1: usize>(props: &[LinkMass; N]) -> [f64; P1] {
    let mut out = [0.0; P1];
    tail_inertias(props, &mut out);
    out
}

/// The square of the tail's natural frequency with the last motor's torque zero, paper eq. 19:
/// `w_n^2 = k_n I*_(n-1) / (I*_n (I*_(n-1) - I*_n))`, (rad/s)^2, for one passive joint of
/// stiffness `k_n` and tail inertias `[I*_(n-1), I*_n]`. (The square root is the caller's: this
/// crate has no `libm`.)
pub fn natural_frequency_squared(stiffness: f64, tail_inertias: [f64; 2]) -> f64 {
    let [i1, i2] = tail_inertias;
    stiffness * i1 / (i2 * (i1 - i2))
}

#[cfg(test)]
mod tests {
    use super::{LinkMass, natural_frequency_squared, tail_inertia, tail_inertias_of};
    use crate::spec::Link;

    /// `I*_k` by hand for three links, and eq. 19 against its two-body form
    /// `w^2 = k (J_m0 + J_n) / (J_m0 J_n)` (docs/physics.md, "Actuation modes").
    #[test]
    fn tail_inertias_are_suffix_sums_and_eq_19_is_the_two_body_mode() {
        let props = [1.0, 0.5, 0.25].map(|inertia| LinkMass {
            inertia,
            ..LinkMass::default()
        });
        assert_eq!(tail_inertias_of::<3, 2>(&props), [0.75, 0.25]);
        assert_eq!(tail_inertias_of::<3, 3>(&props), [1.75, 0.75, 0.25]);
        assert_eq!(tail_inertia(&[0.5, 0.25], 0), 0.75);
        assert_eq!(tail_inertia(&[0.5, 0.25], 1), 0.25);
        assert_eq!(tail_inertia(&[0.5, 0.25], 3), 0.0);
        let (k, j_m0, j_n) = (2.6e-3, 5.22708e-4, 3.5e-5);
        let w2 = natural_frequency_squared(k, [j_m0 + j_n, j_n]);
        let two_body = k * (j_m0 + j_n) / (j_m0 * j_n);
        assert!((w2 - two_body).abs() <= 1e-12 * two_body, "{w2} {two_body}");
    }

    /// The paper's 4-DOF link 3 with the counterweight that cancels it (0.425 kg at 0.01 m):
    /// zero in exact arithmetic, a residue of rounding in floating point.
    #[test]
    fn a_cancelled_static_moment_is_rounding_and_a_real_one_is_not() {
        let link = |cw: f64| Link {
            mass: 0.028,
            inertia: 3.9e-5,
            length: 0.13,
            com: 0.071,
            counterweight_mass: cw,
            counterweight_distance: 0.01,
        };
        let exact = LinkMass::of(&link(0.425), 0.0174);
        assert!(exact.static_moment.abs() < 1e-17, "{}", exact.static_moment);
        assert!(exact.static_moment_is_rounding(&link(0.425)));
        // One milligram more is a real offset of 1e-8 kg m.
        let off = LinkMass::of(&link(0.425001), 0.0174);
        assert!(
            !off.static_moment_is_rounding(&link(0.425001)),
            "{}",
            off.static_moment
        );
    }
}
