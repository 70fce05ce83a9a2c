//! The description of an arm that every flatarm model shares, and the trait that generated robots
//! implement so that planning and simulation are written once for all of them.
//!
//! Conventions (see `docs/physics.md`): `q[0]` is the angle of link 1 from the base x axis, `q[i]`
//! (i >= 1) the angle of link i+1 relative to link i; absolute angles `th_k = q_1 + ... + q_k`.
//! Joints `1..=n-p` carry motors, the last `p` joints are passive (spring `k`, viscous damper `c`).
//! SI units throughout: kg, m, kg m^2, rad, N m, N m/rad, N m s/rad.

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
    /// along the link), m.
    pub counterweight_distance: f64,
}

/// A passive joint: torsional spring and viscous damper, torque `-k q - c qd`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassiveJoint {
    /// Stiffness `k`, N m/rad.
    pub stiffness: f64,
    /// Viscous damping `c`, N m s/rad.
    pub damping: f64,
}

/// Everything physical about an arm: its links from the base out, its passive joints (the last
/// `passive.len()` joints of the chain), and gravity.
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

/// A differentially flat arm whose dynamics flatarm can evaluate.
///
/// Generated robots (`flat_robot!`) implement it with straight-line code; the command line
/// implements it by evaluating the same derived model at run time. Slices have the lengths the
/// [`Spec`] implies (`n` joints, `n-p` motors, `n-p-1` proximal flat outputs); implementations copy
/// what fits and never panic on a wrong length, so callers must pass the right lengths.
pub trait FlatRobot {
    /// The arm's physical description.
    fn spec(&self) -> Spec<'_>;

    /// Mass matrix `M(q)` in relative joint angles (paper eq. 1), row-major `n x n` into `m`.
    fn mass_matrix(&self, q: &[f64], m: &mut [f64]);

    /// Coriolis and centrifugal vector `b(q, qd)` (paper eq. 1), length `n`.
    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]);

    /// Gravity vector `g(q)` (paper eq. 1), length `n`; zero in a horizontal plane.
    fn gravity(&self, q: &[f64], g: &mut [f64]);

    /// End-effector (tip of the last link) position `[x, y]` in the base frame, m.
    fn tip(&self, q: &[f64]) -> [f64; 2];

    /// Motor torques `tau_1 ..= tau_{n-p}` through the recursion from the tip (paper eqs. 6, 15).
    ///
    /// `proximal[i] = [q, qd, qdd]` of joint `i+1` for the joints `1..=n-p-1` (the flat outputs
    /// `y_2 ..= y_{n-p}` and their first two derivatives); `tail_torque` is the torque that the
    /// last motor (joint `n-p`) passes to the balanced tail, `J_{n-p} thdd_{n-p} + tau_{n-p+1}`,
    /// as a torque law computes it from `y1`; `tail_angle` is the absolute angle `th_{n-p}`
    /// (used only by the gravity term `g S_(n-p) cos(th_(n-p))` of an unbalanced link 1 when
    /// `n-p = 1`, which implementations add to every motor torque).
    fn motor_torques(
        &self,
        proximal: &[[f64; 3]],
        tail_torque: f64,
        tail_angle: f64,
        tau: &mut [f64],
    );
}

/// A parameter of a [`Spec`] that no physical arm has: not finite, or negative where only
/// values `>= 0` make sense.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BadParameter {
    /// 1-based number of the link (or, for `stiffness` and `damping`, of the joint).
    pub index: usize,
    /// The field: `mass`, `inertia`, `length`, `com`, `counterweight mass`, `counterweight
    /// distance`, `stiffness`, `damping`.
    pub field: &'static str,
    /// The value.
    pub value: f64,
    /// `true`: not finite; `false`: negative.
    pub not_finite: bool,
}

impl Spec<'_> {
    /// Checks that every parameter of links `first_link..` (0-based) and of every passive joint
    /// is finite, and that masses, inertias, lengths, counterweights, stiffnesses and dampings
    /// are not negative (`com` may have either sign). The one shared check behind the reference
    /// model, the torque laws and the simulator.
    pub fn check_parameters(&self, first_link: usize) -> Result<(), BadParameter> {
        let check = |index: usize, field: &'static str, value: f64, non_negative: bool| {
            if !value.is_finite() {
                Err(BadParameter {
                    index,
                    field,
                    value,
                    not_finite: true,
                })
            } else if non_negative && value < 0.0 {
                Err(BadParameter {
                    index,
                    field,
                    value,
                    not_finite: false,
                })
            } else {
                Ok(())
            }
        };
        for (i, l) in self.links.iter().enumerate().skip(first_link) {
            let k = i + 1;
            check(k, "mass", l.mass, true)?;
            check(k, "inertia", l.inertia, true)?;
            check(k, "length", l.length, true)?;
            check(k, "com", l.com, false)?;
            check(k, "counterweight mass", l.counterweight_mass, true)?;
            check(k, "counterweight distance", l.counterweight_distance, true)?;
        }
        let first_passive = self.motors();
        for (i, pj) in self.passive.iter().enumerate() {
            let j = first_passive + i + 1;
            check(j, "stiffness", pj.stiffness, true)?;
            check(j, "damping", pj.damping, true)?;
        }
        Ok(())
    }
}

impl BadParameter {
    /// `link 3 mass` or `joint 4 stiffness`, as error messages name it.
    #[cfg(feature = "std")]
    pub fn what(&self) -> String {
        let item = if matches!(self.field, "stiffness" | "damping") {
            "joint"
        } else {
            "link"
        };
        format!("{item} {} {}", self.index, self.field)
    }
}
