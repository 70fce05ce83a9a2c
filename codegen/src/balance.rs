//! The two numbers per link that decide flatness (physics.md, "Two numbers per link") and the
//! balance check, with a counterweight that would fix each unbalanced link.

use crate::error::{Diagnostic, Error};
use crate::model::Robot;

/// Per-link mass properties of the chain (index 0 is link 1).
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    /// `D_k`: mass of everything beyond link k (links and counterweights), kg.
    pub distal_mass: Vec<f64>,
    /// `S_k = m_k a_Gk - m_ck a_ck + D_k a_k`: static moment about joint k of links k..n, kg m.
    pub static_moment: Vec<f64>,
    /// `J_k = I_Gk + m_k a_Gk^2 + m_ck a_ck^2 + D_k a_k^2`: inertia about joint k with the distal
    /// mass lumped at joint k+1, kg m^2.
    pub inertia: Vec<f64>,
    /// Mass of links k..n with their counterweights, kg.
    pub assembly_mass: Vec<f64>,
}

impl MassProperties {
    /// The mass properties of `robot`'s links.
    pub fn of(robot: &Robot) -> Self {
        let n = robot.dof();
        let mut distal = vec![0.0; n];
        for k in (0..n.saturating_sub(1)).rev() {
            let next = &robot.links[k + 1];
            distal[k] = distal[k + 1] + next.mass + next.counterweight_mass;
        }
        let mut s = vec![0.0; n];
        let mut j = vec![0.0; n];
        let mut total = vec![0.0; n];
        for (k, l) in robot.links.iter().enumerate() {
            s[k] = l.mass * l.com - l.counterweight_mass * l.counterweight_distance
                + distal[k] * l.length;
            j[k] = l.inertia
                + l.mass * l.com * l.com
                + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance
                + distal[k] * l.length * l.length;
            total[k] = l.mass + l.counterweight_mass + distal[k];
        }
        MassProperties {
            distal_mass: distal,
            static_moment: s,
            inertia: j,
            assembly_mass: total,
        }
    }

    /// Offset of the centre of mass of links k..n from joint k along link k, m.
    pub fn offset(&self, k: usize) -> f64 {
        self.static_moment[k] / self.assembly_mass[k]
    }
}

/// The outcome of the balance check for one link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkBalance {
    /// 0-based link index.
    pub link: usize,
    /// Whether flatness requires `S_k = 0` for this link.
    pub required: bool,
    /// `S_k`, kg m.
    pub static_moment: f64,
    /// Centre-of-mass offset of links k..n from joint k, m.
    pub offset: f64,
    /// Whether `|offset| <= tolerance`.
    pub balanced: bool,
}

/// Which links must be balanced: every link of the tail (the last motor's link and the links
/// carried by passive joints), except link 1, whose static moment never enters the mass matrix
/// (physics.md, "Two refinements").
pub fn required(robot: &Robot, k: usize) -> bool {
    let m0 = robot.motors() - 1; // 0-based index of the last motor's link
    k >= m0 && k >= 1
}

/// Balance of every link.
pub fn report(robot: &Robot, props: &MassProperties) -> Vec<LinkBalance> {
    (0..robot.dof())
        .map(|k| {
            let offset = props.offset(k);
            LinkBalance {
                link: k,
                required: required(robot, k),
                static_moment: props.static_moment[k],
                offset,
                balanced: offset.abs() <= robot.tolerance,
            }
        })
        .collect()
}

/// Checks the flatness conditions; an unbalanced design is an error that says, for each link,
/// how far its assembly's centre of mass is off the joint and what counterweight would balance it.
pub fn check(robot: &Robot) -> Result<MassProperties, Error> {
    let props = MassProperties::of(robot);
    let rows = report(robot, &props);
    let n = robot.dof();
    // Suggested counterweight masses, from the tip inward, each assuming the suggestions for the
    // links beyond it (changing a counterweight changes the distal mass of every link before it).
    let mut suggested: Vec<f64> = robot.links.iter().map(|l| l.counterweight_mass).collect();
    let mut changed_beyond = false;
    let mut diagnostics = Vec::new();
    for k in (0..n).rev() {
        let row = &rows[k];
        let l = &robot.links[k];
        let distal: f64 = robot.links[k + 1..]
            .iter()
            .zip(&suggested[k + 1..])
            .map(|(l, mc)| l.mass + mc)
            .sum();
        if !row.required {
            continue;
        }
        // Balanced as described, and still balanced once the links beyond take the suggested
        // counterweights? (A suggestion for link k+1 changes link k's distal mass.)
        let moment = l.mass * l.com + distal * l.length; // what the counterweight must cancel
        let s_after = moment - suggested[k] * l.counterweight_distance;
        let mass_after = l.mass + suggested[k] + distal;
        let balanced_after = (s_after / mass_after).abs() <= robot.tolerance;
        if row.balanced && (!changed_beyond || balanced_after) {
            continue;
        }
        let assumption = if changed_beyond {
            ", once the links beyond are balanced as suggested"
        } else {
            ""
        };
        let fix = if l.has_counterweight {
            let mc = moment / l.counterweight_distance;
            suggested[k] = mc;
            format!(
                "a counterweight of {} kg at its distance {} m would balance it (it has {} kg){assumption}",
                fmt_num(mc),
                fmt_num(l.counterweight_distance),
                fmt_num(l.counterweight_mass)
            )
        } else {
            let d = l.length / 4.0;
            suggested[k] = moment / d;
            format!(
                "add a counterweight with mass x distance = {} kg m, e.g. {} kg at {} m behind joint {}{assumption}",
                fmt_num(moment),
                fmt_num(moment / d),
                fmt_num(d),
                k + 1
            )
        };
        let (offset, s_now, state) = if row.balanced {
            (
                s_after / mass_after,
                s_after,
                "will not be balanced once the links beyond are fixed",
            )
        } else {
            (row.offset, row.static_moment, "not balanced")
        };
        changed_beyond = true;
        diagnostics.push(Diagnostic {
            field: format!("links[{k}]"),
            location: None,
            message: format!(
                "{state}: the centre of mass of links {}..{} is {} mm {} joint {} (S_{} = {} kg m; \
                 tolerance {} mm). Differential flatness needs it on the joint axis; {fix}",
                k + 1,
                n,
                fmt_num(offset.abs() * 1e3),
                if offset >= 0.0 { "ahead of" } else { "behind" },
                k + 1,
                k + 1,
                fmt_num(s_now),
                fmt_num(robot.tolerance * 1e3),
            ),
        });
    }
    if diagnostics.is_empty() {
        Ok(props)
    } else {
        diagnostics.reverse();
        Err(Error {
            file: robot.file.clone(),
            diagnostics,
        })
    }
}

/// Four significant digits, as a human reads a design value.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}
