//! The description of an arm that every flatarm model shares.
//!
//! Conventions (see `docs/physics.md`): `q[0]` is the angle of link 1 from the base x axis, `q[i]`
//! (i >= 1) the angle of link i+1 relative to link i; absolute angles `th_k = q_1 + ... + q_k`.
//! Joints `1..=n-p` carry motors, the last `p` joints are passive (spring `k`, viscous damper `c`).
//! SI units throughout: kg, m, kg m^2, rad, N m, N m/rad, N m s/rad.

/// Standard gravity, m/s^2: the default for an arm in a vertical plane.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Default balance tolerance, m: how far the centre of mass of a balanced assembly (links
/// `k ..= n` with their counterweights) may sit off joint `k`. 0.1 mm is about what a measured
/// (weighed and CAD-located) design can promise.
pub const DEFAULT_BALANCE_TOLERANCE: f64 = 1.0e-4;

/// The most links an arm may have.
pub const MAX_LINKS: usize = 64;

/// One rigid link of the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Mass of the link without its counterweight, kg.
    pub mass: f64,
    /// Barycentric moment of inertia of the link (without counterweight), kg m^2.
    pub inertia: f64,
    /// Length from this link's joint to the next joint (or to the tip), m.
    pub length: f64,
    /// Distance of the link's centre of mass from its joint, along the link, m.
    pub com: f64,
    /// Point counterweight mass, kg (0 when there is none).
    pub counterweight_mass: f64,
    /// Distance of the counterweight behind the joint (it sits at `-counterweight_distance`
    /// along the link), m; 0 when there is none.
    pub counterweight_distance: f64,
}

impl Link {
    /// Whether the link carries a counterweight arm (a counterweight distance > 0), so that a
    /// balance fix can name a mass at that distance.
    pub fn has_counterweight(&self) -> bool {
        self.counterweight_distance > 0.0
    }
}

/// A passive joint: torsional spring, viscous damper and, optionally, Coulomb friction: torque
/// `-k q - c qd - F sgn(qd)` while it slips; while it sticks (`qd = 0`) the friction holds it with
/// any torque up to the static level `F_s` (docs/friction.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassiveJoint {
    /// Stiffness `k`, N m/rad.
    pub stiffness: f64,
    /// Viscous damping `c`, N m s/rad.
    pub damping: f64,
    /// Kinetic Coulomb friction `F`, N m (0: none).
    pub coulomb: f64,
    /// Static friction `F_s >= F`, N m: the most the joint holds while it sticks (`coulomb` when
    /// the description gives none).
    pub stiction: f64,
}

impl PassiveJoint {
    /// A spring and a viscous damper, no Coulomb friction.
    pub const fn new(stiffness: f64, damping: f64) -> Self {
        PassiveJoint {
            stiffness,
            damping,
            coulomb: 0.0,
            stiction: 0.0,
        }
    }

    /// The same joint with kinetic Coulomb friction `coulomb` and static friction `stiction`.
    pub const fn with_friction(self, coulomb: f64, stiction: f64) -> Self {
        PassiveJoint {
            coulomb,
            stiction,
            ..self
        }
    }

    /// Whether the joint has dry friction (kinetic or static), so that it can stick.
    pub fn has_friction(&self) -> bool {
        self.coulomb > 0.0 || self.stiction > 0.0
    }

    /// The stick band `F / k`, rad: a joint at rest anywhere within it stays there (with the
    /// static level, `F_s / k`).
    pub fn stick_band(&self) -> f64 {
        self.coulomb / self.stiffness
    }
}

/// A motor's limits, as its datasheet gives them; `None` where the description gives none (no
/// limit). The motor of joint `j` drives the relative angle `q_j`, so `max_speed` bounds `|qd_j|`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotorLimit {
    /// Largest `|tau|` the motor may deliver, N m.
    pub max_torque: Option<f64>,
    /// Largest `|qd|` of its joint, rad/s.
    pub max_speed: Option<f64>,
}

impl MotorLimit {
    /// No limit.
    pub const NONE: MotorLimit = MotorLimit {
        max_torque: None,
        max_speed: None,
    };

    /// Whether the motor has at least one limit.
    pub fn is_limited(&self) -> bool {
        self.max_torque.is_some() || self.max_speed.is_some()
    }
}

/// How well a passive joint's spring and damper are known: relative half-widths of the band the
/// true values lie in (`0.1`: the true `k` is within `k (1 +- 0.1)`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Uncertainty {
    /// Relative half-width of the stiffness band, `0 <= . < 1` (the true `k` stays `> 0`).
    pub stiffness: f64,
    /// Relative half-width of the damping band, `0 <= . <= 1` (the true `c` stays `>= 0`).
    pub damping: f64,
}

impl Uncertainty {
    /// Exactly known.
    pub const NONE: Uncertainty = Uncertainty {
        stiffness: 0.0,
        damping: 0.0,
    };
}

/// What "settled" means after a motion: the largest deviation from rest allowed from `t_f` on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Settle {
    /// Every passive joint's `|q_j|`, rad.
    Passive(f64),
    /// The end effector's distance from its target, m.
    Tip(f64),
}

/// Everything physical about an arm: its links from the base out, its passive joints (the last
/// `passive.len()` joints of the chain), gravity, and how exactly its tail must be balanced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec<'a> {
    /// The robot's name, from its YAML file.
    pub name: &'a str,
    /// Links from the base outward; `links.len()` is the number of joints `n`.
    pub links: &'a [Link],
    /// The passive joints `n-p+1 ..= n`, in order.
    pub passive: &'a [PassiveJoint],
    /// Gravitational acceleration along -y, m/s^2 (0 for motion in a horizontal plane).
    pub gravity: f64,
    /// How far (m) the centre of mass of a balanced assembly may sit off its joint; the
    /// description's `balance_tolerance`, [`DEFAULT_BALANCE_TOLERANCE`] by default.
    pub balance_tolerance: f64,
}

impl Spec<'_> {
    /// Number of joints (and links), `n`.
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// Number of passive joints at the end of the chain, `p`.
    pub fn passive_count(&self) -> usize {
        self.passive.len()
    }

    /// Number of motors, `n - p`; the motors drive joints `1..=n-p`.
    pub fn motors(&self) -> usize {
        self.links.len().saturating_sub(self.passive.len())
    }
}
