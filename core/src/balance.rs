//! The balance check (differential flatness) and the counterweight that would fix each
//! unbalanced link: the one copy of the rule, for the generator, the parametric robots and the
//! runtime.
//!
//! Flatness needs the centre of mass of links `k..n` on joint `k`'s axis for every link of the
//! tail (the last motor's link and the links carried by passive joints), except link 1, whose
//! static moment never enters the mass matrix (docs/physics.md, "Balance (flatness)").

use core::fmt;

use crate::fmt::Sig;
use crate::mass::LinkMass;
use crate::spec::{Link, MAX_LINKS, Spec};

/// Whether flatness requires link `k` (0-based) of an arm with `motors` motors to be balanced.
pub fn must_balance(motors: usize, k: usize) -> bool {
    k + 1 >= motors && k >= 1
}

/// What would balance a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fix {
    /// The link has a counterweight arm: this mass at its distance.
    AtItsDistance {
        /// Counterweight mass that balances the link, kg.
        mass: f64,
        /// The link's counterweight distance, m.
        distance: f64,
        /// The counterweight mass it has now, kg.
        current: f64,
    },
    /// The link has none: a counterweight of this moment, e.g. this mass at a quarter of the
    /// link's length behind the joint.
    Add {
        /// Needed counterweight mass times distance, kg m.
        moment: f64,
        /// The example mass, kg.
        mass: f64,
        /// The example distance, m.
        distance: f64,
    },
}

impl Fix {
    /// The counterweight mass the fix puts on the link, kg.
    pub fn mass(&self) -> f64 {
        match *self {
            Fix::AtItsDistance { mass, .. } | Fix::Add { mass, .. } => mass,
        }
    }
}

/// A link that flatness needs balanced and is not (or will not be once the links beyond take
/// their suggested counterweights).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unbalanced {
    /// The link, 1-based.
    pub link: usize,
    /// Number of links `n`.
    pub links: usize,
    /// Offset of the centre of mass of links `link..n` ahead of joint `link` (negative: behind),
    /// m.
    pub offset: f64,
    /// `S_link`, kg m.
    pub static_moment: f64,
    /// The allowed offset, m.
    pub tolerance: f64,
    /// What would balance it.
    pub fix: Fix,
    /// `false`: unbalanced as described; `true`: balanced as described, but not once the links
    /// beyond are fixed as suggested (their counterweights change its distal mass).
    pub after_fixes_beyond: bool,
    /// Whether the fix assumes the suggestions for the links beyond.
    pub assumes_fixes_beyond: bool,
}

impl fmt::Display for Unbalanced {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (k, n) = (self.link, self.links);
        let state = if self.after_fixes_beyond {
            "will not be balanced once the links beyond are fixed"
        } else {
            "not balanced"
        };
        write!(
            f,
            "{state}: the centre of mass of links {k}..{n} is {} mm {} joint {k} (S_{k} = {} kg m; \
             tolerance {} mm). Differential flatness needs it on the joint axis; ",
            Sig(self.offset.abs() * 1e3),
            if self.offset >= 0.0 {
                "ahead of"
            } else {
                "behind"
            },
            Sig(self.static_moment),
            Sig(self.tolerance * 1e3),
        )?;
        match self.fix {
            Fix::AtItsDistance {
                mass,
                distance,
                current,
            } => write!(
                f,
                "a counterweight of {} kg at its distance {} m would balance it (it has {} kg)",
                Sig(mass),
                Sig(distance),
                Sig(current)
            )?,
            Fix::Add {
                moment,
                mass,
                distance,
            } => write!(
                f,
                "add a counterweight with mass x distance = {} kg m, e.g. {} kg at {} m behind joint {k}",
                Sig(moment),
                Sig(mass),
                Sig(distance)
            )?,
        }
        if self.assumes_fixes_beyond {
            f.write_str(", once the links beyond are balanced as suggested")?;
        }
        Ok(())
    }
}

/// The unbalanced links of `spec`, from the tip inward, each with the counterweight that would
/// balance it given the counterweights suggested for the links beyond (a counterweight changes
/// the distal mass of every link before it). Empty for a flat design, and for a chain longer than
/// [`MAX_LINKS`] (which the structural rules reject).
pub fn imbalances<'a>(spec: &'a Spec<'a>) -> Imbalances<'a> {
    let links = if spec.links.len() > MAX_LINKS {
        &[][..]
    } else {
        spec.links
    };
    let mut suggested = [0.0; MAX_LINKS];
    for (s, l) in suggested.iter_mut().zip(links) {
        *s = l.counterweight_mass;
    }
    Imbalances {
        links,
        motors: spec.motors(),
        tolerance: spec.balance_tolerance,
        suggested,
        next: links.len(),
        changed_beyond: false,
    }
}

/// The iterator of [`imbalances`].
#[derive(Clone, Debug)]
pub struct Imbalances<'a> {
    links: &'a [Link],
    motors: usize,
    tolerance: f64,
    /// Counterweight masses so far: as given, then as suggested from the tip inward.
    suggested: [f64; MAX_LINKS],
    /// One past the next link to examine (0-based), counting down.
    next: usize,
    changed_beyond: bool,
}

impl Imbalances<'_> {
    /// Masses beyond link `k` as given, and with the suggested counterweights.
    fn distal(&self, k: usize) -> (f64, f64) {
        self.links[k + 1..]
            .iter()
            .zip(&self.suggested[k + 1..])
            .fold((0.0, 0.0), |(given, fixed), (l, mc)| {
                (given + l.mass + l.counterweight_mass, fixed + l.mass + mc)
            })
    }

    /// Link `k` examined with the fixes beyond it; `Some` if it needs a fix.
    fn examine(&mut self, k: usize) -> Option<Unbalanced> {
        let l = self.links[k];
        let (given, fixed) = self.distal(k);
        let as_given = LinkMass::of(&l, given);
        let balanced_as_given = as_given.is_balanced(self.tolerance);
        // The link with its suggested counterweight, once the links beyond are fixed.
        let after = LinkMass::of(
            &Link {
                counterweight_mass: self.suggested[k],
                ..l
            },
            fixed,
        );
        // What a counterweight must cancel.
        let moment = after.forward_moment(&l);
        if balanced_as_given && (!self.changed_beyond || after.is_balanced(self.tolerance)) {
            return None;
        }
        let fix = if l.has_counterweight() {
            Fix::AtItsDistance {
                mass: moment / l.counterweight_distance,
                distance: l.counterweight_distance,
                current: l.counterweight_mass,
            }
        } else {
            let distance = l.length / 4.0;
            Fix::Add {
                moment,
                mass: moment / distance,
                distance,
            }
        };
        let (offset, static_moment) = if balanced_as_given {
            (after.offset(), after.static_moment)
        } else {
            (as_given.offset(), as_given.static_moment)
        };
        let out = Unbalanced {
            link: k + 1,
            links: self.links.len(),
            offset,
            static_moment,
            tolerance: self.tolerance,
            fix,
            after_fixes_beyond: balanced_as_given,
            assumes_fixes_beyond: self.changed_beyond,
        };
        self.suggested[k] = fix.mass();
        self.changed_beyond = true;
        Some(out)
    }
}

impl Iterator for Imbalances<'_> {
    type Item = Unbalanced;

    fn next(&mut self) -> Option<Unbalanced> {
        while self.next > 0 {
            self.next -= 1;
            let k = self.next;
            if !must_balance(self.motors, k) {
                continue;
            }
            if let Some(u) = self.examine(k) {
                return Some(u);
            }
        }
        None
    }
}

/// The outcome of the balance check for one link, as reports show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkBalance {
    /// 0-based link index.
    pub link: usize,
    /// Whether flatness requires `S_k = 0` for this link ([`must_balance`]).
    pub required: bool,
    /// `S_k`, kg m.
    pub static_moment: f64,
    /// Centre-of-mass offset of links k..n from joint k, m ([`LinkMass::offset`]).
    pub offset: f64,
    /// Whether `|offset| <= tolerance` ([`LinkMass::is_balanced`]).
    pub balanced: bool,
}

/// The balance of every link of an arm with `motors` motors, from its mass properties
/// (`props[k]` is link k+1) and the balance tolerance, m.
pub fn link_balances<'a>(
    motors: usize,
    props: &'a [LinkMass],
    tolerance: f64,
) -> impl Iterator<Item = LinkBalance> + 'a {
    props.iter().enumerate().map(move |(k, p)| LinkBalance {
        link: k,
        required: must_balance(motors, k),
        static_moment: p.static_moment,
        offset: p.offset(),
        balanced: p.is_balanced(tolerance),
    })
}

/// The static moment the models use for link `k` (0-based): exactly 0 for a link that flatness
/// requires balanced and that passed the check (the paper's ideal design), else `S_k` as given.
pub fn model_static_moment(motors: usize, k: usize, props: &LinkMass) -> f64 {
    if must_balance(motors, k) {
        0.0
    } else {
        props.static_moment
    }
}
