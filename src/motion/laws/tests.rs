//! The laws against independent truths: the paper's equations written by hand, the tail chain
//! evaluated at real `s` without any polynomial algebra, the characteristic equation of the
//! undamped tail, and Newton-Euler inverse dynamics of the full arm at the planned joint states.

use super::*;
use crate::model::newton_euler::{self, ReferenceRobot};
use crate::motion::plan::Plan;
use crate::{FlatRobot, Link, PassiveJoint, Spec};
use flatarm_core::poly::apply;

const K2: f64 = 0.0026;
const C2: f64 = 1.87e-5;

fn link(mass: f64, inertia: f64, length: f64, com: f64, cm: f64, cd: f64) -> Link {
    Link {
        mass,
        inertia,
        length,
        com,
        counterweight_mass: cm,
        counterweight_distance: cd,
    }
}

/// The paper's 2-DOF with link 2 balanced (its mass includes the counterweight, centre of mass
/// on joint 2).
fn two_dof_links() -> [Link; 2] {
    [
        link(0.0255, 4.5e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
    ]
}

fn spec<'a>(links: &'a [Link], passive: &'a [PassiveJoint]) -> Spec<'a> {
    Spec {
        name: "test",
        links,
        passive,
        gravity: 0.0,
        balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
    }
}

/// A 3-DOF arm with two passive joints; links 2 and 3 balanced.
fn three_dof_links() -> [Link; 3] {
    // S_2 = 0.02 * 0.05 + 0.01 * 0.1 - m_c * 0.02 = 0 with m_c = 0.1.
    [
        link(0.03, 4e-5, 0.12, 0.06, 0.0, 0.0),
        link(0.02, 3e-5, 0.1, 0.05, 0.1, 0.02),
        link(0.01, 2e-5, 0.08, 0.0, 0.0, 0.0),
    ]
}

fn pj(stiffness: f64, damping: f64) -> PassiveJoint {
    PassiveJoint::new(stiffness, damping)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn inertias_of_the_paper_2dof() {
    let links = two_dof_links();
    let passive = [pj(K2, C2)];
    let j = tail_link_inertias(&spec(&links, &passive)).unwrap();
    let j1 = 4.5e-5 + 0.0255 * 0.071 * 0.071 + 0.0174 * 0.13 * 0.13;
    assert!(rel(j[0], j1) < 1e-15 && j[1] == 3.5e-5, "{j:?}");
}

#[test]
fn natural_frequency_matches_eq_19_and_1_4_hz() {
    let links = two_dof_links();
    let passive = [pj(K2, C2)];
    let s = spec(&links, &passive);
    let w = tail_natural_frequencies(&s).unwrap();
    let j = tail_link_inertias(&s).unwrap();
    let (i_n, i_n1) = (j[1], j[0] + j[1]);
    let eq19 = (K2 * i_n1 / (i_n * (i_n1 - i_n))).sqrt();
    assert_eq!(w.len(), 1);
    assert!(rel(w[0], eq19) < 1e-12, "{} vs {eq19}", w[0]);
    let hz = w[0] / (2.0 * std::f64::consts::PI);
    assert!((hz - 1.42).abs() < 0.01, "{hz} Hz");
    // The 4-DOF's balanced tail (robots/4dof.yaml): link 3 with its 0.425 kg counterweight.
    let four = [
        link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.028, 4.5e-5, 0.13, 0.071, 0.425, 0.01),
        link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
    ];
    let w = tail_natural_frequencies(&spec(&four, &passive)).unwrap();
    let hz = w[0] / (2.0 * std::f64::consts::PI);
    assert!((hz - 1.417).abs() < 1e-3, "{hz} Hz");
}

/// The damped modes of one passive joint in closed form: `D_T = J1 J2 s^2 + (J1 + J2)(k + c s)`
/// and `D_P = J2 s^2 + c s + k` (docs/physics.md, "Actuation modes").
#[test]
fn damped_modes_of_one_passive_joint() {
    let links = two_dof_links();
    let c = 2.0e-4; // heavier than the paper's, so the damping ratios are well above rounding
    let passive = [pj(K2, c)];
    let s = spec(&links, &passive);
    let j = tail_link_inertias(&s).unwrap();
    let (j1, j2) = (j[0], j[1]);
    let torque = modes(&s, Mode::Torque).unwrap();
    let wt = (K2 * (j1 + j2) / (j1 * j2)).sqrt();
    let zt = c * (j1 + j2) / (2.0 * (K2 * (j1 + j2) * j1 * j2).sqrt());
    assert_eq!(torque.len(), 1);
    assert!(rel(torque[0].natural, wt) < 1e-12, "{torque:?}");
    assert!(
        rel(torque[0].damping_ratio, zt) < 1e-10,
        "{torque:?} vs {zt}"
    );
    let position = modes(&s, Mode::Position).unwrap();
    let wp = (K2 / j2).sqrt();
    let zp = c / (2.0 * (K2 * j2).sqrt());
    assert!(rel(position[0].natural, wp) < 1e-12, "{position:?}");
    assert!(
        rel(position[0].damping_ratio, zp) < 1e-10,
        "{position:?} vs {zp}"
    );
    // Overdamped: two real roots still make one mode, with zeta > 1.
    let heavy = [pj(K2, 0.05)];
    let m = modes(&spec(&links, &heavy), Mode::Position).unwrap();
    let zh = 0.05 / (2.0 * (K2 * j2).sqrt());
    assert!(
        m.len() == 1 && rel(m[0].damping_ratio, zh) < 1e-9,
        "{m:?} vs {zh}"
    );
}

#[test]
fn natural_frequencies_p2_solve_the_characteristic_equation() {
    let links = three_dof_links();
    let passive = [pj(0.01, 0.0), pj(0.003, 0.0)];
    let s = spec(&links, &passive);
    let w = tail_natural_frequencies(&s).unwrap();
    let j = tail_link_inertias(&s).unwrap();
    assert_eq!(w.len(), 2);
    let (ka, kb) = (0.01, 0.003);
    for wi in &w {
        let l = wi * wi;
        // det(K - l J) of the 3x3 chain.
        let m = [
            [ka - l * j[0], -ka, 0.0],
            [-ka, ka + kb - l * j[1], -kb],
            [0.0, -kb, kb - l * j[2]],
        ];
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]);
        let scale = (ka + kb).powi(3);
        assert!(det.abs() / scale < 1e-10, "w {wi}: det {det:e}");
    }
    assert!(w[0] < w[1]);
}

#[test]
fn p1_polynomials_match_eqs_5_and_14() {
    let links = two_dof_links();
    let passive = [pj(K2, C2)];
    let s = spec(&links, &passive);
    let j = tail_link_inertias(&s).unwrap();
    let (i_n, i_n1) = (j[1], j[0] + j[1]);
    let a4 = i_n * (i_n1 - i_n) / K2;
    let a5 = -C2 * i_n * (i_n1 - i_n) / (K2 * K2);
    let f = tail_law(&s, Law::Frictionless).unwrap();
    assert_eq!(f.torque.len(), 5);
    for (d, want) in [(0, 0.0), (1, 0.0), (2, i_n1), (3, 0.0), (4, a4)] {
        assert!((f.torque[d] - want).abs() <= 1e-15 * want.abs(), "d {d}");
    }
    // th_n = y1 and th_(n-1) = y1 + (I*_n / k) y1'': q_n = -(I*_n / k) y1''.
    assert_eq!(f.angles[1], vec![1.0]);
    assert!(
        f.angles[0][0] == 1.0 && f.angles[0][1] == 0.0 && rel(f.angles[0][2], i_n / K2) < 1e-15
    );
    assert_eq!(f.derivatives, 4);
    let g = tail_law(&s, Law::FirstOrder).unwrap();
    assert_eq!(g.torque.len(), 6);
    assert!(rel(g.torque[2], i_n1) < 1e-15);
    assert!(rel(g.torque[4], a4) < 1e-15);
    assert!(rel(g.torque[5], a5) < 1e-14, "{} vs {a5}", g.torque[5]);
    assert_eq!(tail_law(&s, Law::Order(0)).unwrap(), f);
    assert_eq!(tail_law(&s, Law::Order(1)).unwrap().torque, g.torque);
    // Order M: a_(4+m) = a4 (-c/k)^m.
    let h = tail_law(&s, Law::Order(4)).unwrap();
    for m in 0..=4 {
        let want = a4 * (-C2 / K2).powi(m as i32);
        assert!(rel(h.torque[4 + m], want) < 1e-13, "m {m}");
    }
}

/// The tail chain of docs/physics.md ("The tail and the torque laws") evaluated at one real `s`
/// with the damping scaled by `eps`, division by division: `(torque, theta) / Y1`.
fn chain_at(j: &[f64], k: &[f64], c: &[f64], s: f64, eps: f64) -> (f64, Vec<f64>) {
    let p = k.len();
    let mut th = vec![0.0; p + 1];
    th[p] = 1.0;
    let mut torque = j[p] * s * s;
    for t in (1..=p).rev() {
        let q = -torque / (k[t - 1] + eps * c[t - 1] * s);
        th[t - 1] = th[t] - q;
        torque += j[t - 1] * s * s * th[t - 1];
    }
    (torque, th)
}

fn poly_at(a: &[f64], s: f64) -> f64 {
    a.iter().rev().fold(0.0, |acc, v| acc * s + v)
}

#[test]
fn p2_polynomials_follow_the_chain() {
    let links = three_dof_links();
    let (k, c) = ([0.01, 0.003], [3e-5, 1e-5]);
    let passive = [pj(k[0], c[0]), pj(k[1], c[1])];
    let s = spec(&links, &passive);
    let j = tail_link_inertias(&s).unwrap();
    // Frictionless: exactly the chain with c = 0, a polynomial of degree 2p+2 = 6.
    let f = tail_law(&s, Law::Frictionless).unwrap();
    assert_eq!(f.torque.len(), 7);
    for sv in [0.3, 1.0, 2.5, 7.0] {
        let (t, th) = chain_at(&j, &k, &c, sv, 0.0);
        assert!(rel(poly_at(&f.torque, sv), t) < 1e-13);
        for (a, want) in f.angles.iter().zip(&th) {
            assert!(rel(poly_at(a, sv), *want) < 1e-13);
        }
    }
    // Exact: the chain with full damping, times TH_n / z = P(s) / P(0).
    let e = tail_law(&s, Law::Exact).unwrap();
    for sv in [0.3, 1.0, 2.5, 7.0, 40.0] {
        let (t, th) = chain_at(&j, &k, &c, sv, 1.0);
        let p = (k[0] + c[0] * sv) * (k[1] + c[1] * sv) / (k[0] * k[1]);
        assert!(rel(poly_at(&e.torque, sv), t * p) < 1e-12, "s {sv}");
        for (a, want) in e.angles.iter().zip(&th) {
            assert!(rel(poly_at(a, sv), want * p) < 1e-12, "s {sv}");
        }
    }
    assert_eq!(e.derivatives, 6);
    assert_eq!(Law::Frictionless.min_degree(2), 13);
    // Order M: the truncation error of the eps-expansion is O(eps^(M+1)).
    for m in 0..=3 {
        let law = Law::Order(m);
        let o = tail_law(&s, law).unwrap();
        assert_eq!(o.torque.len() - 1, law.derivatives(2), "M {m}");
        let sv = 40.0;
        let err = |eps: f64| {
            let passive = [pj(k[0], c[0] * eps), pj(k[1], c[1] * eps)];
            let o = tail_law(&spec(&links, &passive), law).unwrap();
            (poly_at(&o.torque, sv) - chain_at(&j, &k, &c, sv, eps).0).abs()
        };
        let ratio = err(1.0) / err(0.5);
        let expect = 2f64.powi(m as i32 + 1);
        assert!(
            (ratio / expect - 1.0).abs() < 0.1,
            "M {m}: error ratio {ratio} (expected about {expect})"
        );
    }
}

#[test]
fn spec_errors() {
    let links = two_dof_links();
    assert!(matches!(
        tail_link_inertias(&spec(&links, &[])),
        Err(LawError::Param(ParamError::NoPassiveJoint))
    ));
    let passive = [pj(K2, C2), pj(K2, C2)];
    assert!(matches!(
        tail_link_inertias(&spec(&links, &passive)),
        Err(LawError::Param(ParamError::NoMotor { .. }))
    ));
    for (k, c, text) in [
        (0.0, C2, "joint 2 stiffness: must be > 0 N m/rad (got 0)"),
        (K2, -1.0, "joint 2 damping: must be >= 0 N m s/rad (got -1)"),
        (
            K2,
            f64::NAN,
            "joint 2 damping: must be a finite number >= 0 N m s/rad (got NaN)",
        ),
    ] {
        let e = tail_link_inertias(&spec(&links, &[pj(k, c)])).unwrap_err();
        assert_eq!(e.to_string(), text);
    }
    // The paper's literal table: link 2 has m 8.7 g with a_G = 0 and a counterweight of 8.7 g
    // at 0.08 m, which moves its centre of mass off joint 2; the message is the generator's.
    let literal = [links[0], link(8.7e-3, 3.5e-5, 0.08, 0.0, 8.7e-3, 0.08)];
    let passive = [pj(K2, C2)];
    let e = tail_link_inertias(&spec(&literal, &passive)).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(
            "link 2: not balanced: the centre of mass of links 2..2 is 40 mm behind joint 2"
        ) && msg.contains("a counterweight of 0 kg at its distance 0.08 m would balance it"),
        "{msg}"
    );
    // Within the tolerance is accepted (and treated as balanced); the spec's tolerance holds.
    let near = [links[0], link(0.0174, 3.5e-5, 0.08, 0.5e-4, 0.0, 0.0)];
    assert!(tail_link_inertias(&spec(&near, &passive)).is_ok());
    let off = [links[0], link(0.0174, 3.5e-5, 0.08, 2e-3, 0.0, 0.0)];
    let e = tail_link_inertias(&spec(&off, &passive)).unwrap_err();
    assert!(e.to_string().contains("tolerance 0.1 mm"), "{e}");
    let loose = Spec {
        balance_tolerance: 5e-3,
        ..spec(&off, &passive)
    };
    assert!(tail_link_inertias(&loose).is_ok());
    // A massless last link is refused.
    let massless = [links[0], link(1e-3, 0.0, 0.08, 0.0, 0.0, 0.0)];
    assert!(matches!(
        tail_link_inertias(&spec(&massless, &passive)),
        Err(LawError::Param(ParamError::NoTailInertia { link: 2 }))
    ));
}

/// A robot whose motor torques record the tail torque and the proximal inputs.
struct Mock<'a> {
    spec: Spec<'a>,
}

impl FlatRobot for Mock<'_> {
    fn spec(&self) -> Spec<'_> {
        self.spec
    }
    fn mass_matrix(&self, _q: &[f64], _m: &mut [f64]) {}
    fn coriolis(&self, _q: &[f64], _qd: &[f64], _b: &mut [f64]) {}
    fn gravity(&self, _q: &[f64], _g: &mut [f64]) {}
    fn tip(&self, _q: &[f64]) -> [f64; 2] {
        [0.0, 0.0]
    }
    fn motor_torques(&self, proximal: &[[f64; 3]], tail: f64, angle: f64, tau: &mut [f64]) {
        let m = tau.len();
        tau[m - 1] = tail;
        for i in (0..m - 1).rev() {
            tau[i] = tau[i + 1] + proximal[i][2] + 1000.0 * angle;
        }
    }
}

fn two_dof_plan(degree: usize) -> Plan {
    Plan::new(&[0.0, 0.0], &[std::f64::consts::PI, 0.0], 1, 0.6, degree).unwrap()
}

#[test]
fn motion_wiring_and_errors() {
    let links = two_dof_links();
    let passive = [pj(K2, C2)];
    let robot = Mock {
        spec: spec(&links, &passive),
    };
    let e = Motion::new(&robot, two_dof_plan(9), Law::FirstOrder).unwrap_err();
    assert_eq!(
        e,
        LawError::DegreeTooLow {
            law: Law::FirstOrder,
            degree: 9,
            minimum: 11
        }
    );
    assert!(e.to_string().contains("needs degree 11 or more"), "{e}");
    let wrong = Plan::new(&[0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], 1, 0.6, 11).unwrap();
    assert!(matches!(
        Motion::new(&robot, wrong, Law::FirstOrder),
        Err(LawError::PlanMismatch { .. })
    ));
    for law in [Law::FirstOrder, Law::Exact] {
        let motion = Motion::new(&robot, two_dof_plan(11), law).unwrap();
        assert!(!motion.uses_generated_code());
        assert_eq!(motion.end_time(), 0.6);
        let tail = motion.tail_law().clone();
        for &t in &[0.0, 0.1, 0.3, 0.6, 0.7] {
            let mut tau = [0.0];
            motion.motor_torques(t, &mut tau).unwrap();
            let want = apply(&tail.torque, &motion.plan().y1_at(t, tail.derivatives), 0);
            assert_eq!(tau[0], want);
            // The joint angles add up to th_n, the law's last tail angle.
            let js = motion.joint_state(t);
            let th_n = motion.tail_state(t).theta[1][0];
            assert!((js.q[0] + js.q[1] - th_n).abs() < 1e-15);
        }
        // Rest at both ends: no torque, passive joint at 0.
        assert_eq!(motion.torques(0.0), vec![0.0]);
        assert!(motion.torques(0.6)[0].abs() < 1e-12);
        assert!(motion.joint_state(0.6).q[1].abs() < 1e-12);
    }
    let motion = Motion::new(&robot, two_dof_plan(11), Law::FirstOrder).unwrap();
    assert!(motion.torques(f64::NAN)[0].is_nan());
    assert!(matches!(
        motion.motor_torques(0.1, &mut [0.0, 0.0]),
        Err(LawError::WrongLength(flatarm_core::WrongLength {
            expected: 1,
            found: 2,
            ..
        }))
    ));
    assert!(matches!(
        motion.motor_torques(f64::INFINITY, &mut [0.0]),
        Err(LawError::BadTime { .. })
    ));
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(motion.sample(rate), Err(LawError::BadRate { .. })));
    }
    assert!(matches!(
        motion.sample(1e12),
        Err(LawError::TooManySamples { .. })
    ));
    let profile = motion.sample(1000.0).unwrap();
    assert_eq!(profile.t.len(), 601);
    assert!((profile.t[600] - 0.6).abs() < 1e-12 && profile.dt == 1e-3);
    assert!(profile.tau[0][0] == 0.0 && profile.tau[600][0].abs() < 1e-12);
    // Robust orders: R = 0 is no law, R = 1 the exact one.
    assert!(Law::robust(0, Mode::Torque).is_err());
    let r2 = Law::robust(2, Mode::Torque).unwrap();
    assert!(matches!(
        Motion::new(&robot, two_dof_plan(11), r2),
        Err(LawError::DegreeTooLow { minimum: 13, .. })
    ));
    assert!(matches!(
        Motion::new(
            &robot,
            two_dof_plan(13),
            Law::Robust {
                order: 9,
                mode: Mode::Torque
            }
        ),
        Err(LawError::Choice(_))
    ));
}

#[test]
fn motion_wiring_3dof() {
    let mut links = [
        link(0.03, 4e-5, 0.12, 0.06, 0.0, 0.0),
        two_dof_links()[0],
        two_dof_links()[1],
    ];
    // Link 2 balanced: forward 0.0255*0.071 + 0.0174*0.13, counterweight at 0.01.
    links[1].counterweight_mass = (0.0255 * 0.071 + 0.0174 * 0.13) / 0.01;
    let passive = [pj(K2, C2)];
    let robot = Mock {
        spec: spec(&links, &passive),
    };
    let plan = Plan::new(&[0.2, 0.4, 0.0], &[1.0, -0.5, 0.0], 1, 0.5, 11).unwrap();
    let motion = Motion::new(&robot, plan, Law::FirstOrder).unwrap();
    let t = 0.2;
    let tail = motion.tail_state(t);
    let prox = motion.plan().proximal_at(t);
    let tau = motion.torques(t);
    assert_eq!(tau[1], tail.torque);
    assert_eq!(tau[0], tail.torque + prox[0][2] + 1000.0 * tail.theta[0][0]);
    let js = motion.joint_state(t);
    assert_eq!(js.q[0], prox[0][0]);
    assert!((js.q.iter().sum::<f64>() - motion.plan().y1().value(t)).abs() < 1e-14);
    assert!((js.q[0] + js.q[1] - tail.theta[0][0]).abs() < 1e-15);
    assert!((js.qdd[0] + js.qdd[1] - tail.theta[0][2]).abs() < 1e-12);
    assert_eq!(js.q[2], tail.passive[0][0]);
}

/// The motion is dynamically consistent: the Newton-Euler inverse dynamics of the full arm at
/// the planned joint state gives the motor torques, and at the passive joints the spring and
/// damper torque (to rounding for the laws on the damped flat output; for the truncated laws up
/// to the truncation). Checked on the paper's 4-DOF (p = 1) and on a 3-DOF with p = 2.
#[test]
fn laws_are_consistent_with_inverse_dynamics() {
    let mut four = [
        link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.028, 4.5e-5, 0.13, 0.071, 0.0, 0.01),
        link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
    ];
    four[2].counterweight_mass = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01;
    let p1 = [pj(K2, C2)];
    let three = three_dof_links();
    let p2 = [pj(0.01, 3e-5), pj(0.003, 1e-5)];
    let d = std::f64::consts::PI / 180.0;
    /// Links, passive joints, start and end angles (rad), motion time (s).
    type Case<'a> = (&'a [Link], &'a [PassiveJoint], Vec<f64>, Vec<f64>, f64);
    let cases: [Case; 2] = [
        (
            &four,
            &p1,
            vec![-20.0 * d, -20.0 * d, -20.0 * d, 0.0],
            vec![185.0 * d, 35.0 * d, 20.0 * d, 0.0],
            0.5,
        ),
        (&three, &p2, vec![-0.5, 0.0, 0.0], vec![1.2, 0.0, 0.0], 0.8),
    ];
    for (links, passive, from, to, tf) in cases {
        let s = spec(links, passive);
        let robot = ReferenceRobot::new(&s).unwrap();
        let p = passive.len();
        let n = links.len();
        let m = n - p;
        let laws = [
            Law::Exact,
            Law::robust(2, Mode::Torque).unwrap(),
            Law::robust(2, Mode::Position).unwrap(),
            Law::FirstOrder,
            Law::Frictionless,
        ];
        let mut residuals = Vec::new();
        for law in laws {
            let degree = law.min_degree(p) + 2;
            let plan = Plan::new(&from, &to, p, tf, degree).unwrap();
            let motion = Motion::new(&robot, plan, law).unwrap();
            let (mut worst_motor, mut worst_passive, mut peak_motor, mut peak_passive) =
                (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for i in 0..=60 {
                let t = tf * i as f64 / 60.0;
                let js = motion.joint_state(t);
                let mut full = vec![0.0; n];
                newton_euler::inverse_dynamics(&s, &js.q, &js.qd, &js.qdd, &mut full);
                let tau = motion.torques(t);
                for j in 0..m {
                    worst_motor = worst_motor.max((full[j] - tau[j]).abs());
                    peak_motor = peak_motor.max(tau[j].abs());
                }
                for (i, pj) in passive.iter().enumerate() {
                    let j = m + i;
                    let spring = -pj.stiffness * js.q[j] - pj.damping * js.qd[j];
                    worst_passive = worst_passive.max((full[j] - spring).abs());
                    peak_passive = peak_passive.max(full[j].abs());
                }
            }
            let (rm, rp) = (worst_motor / peak_motor, worst_passive / peak_passive);
            assert!(rm < 1e-9, "p = {p}, {law}: motor {rm:e}");
            residuals.push(rp);
        }
        for (law, r) in laws.iter().zip(&residuals).take(3) {
            assert!(*r < 1e-9, "p = {p}, {law}: passive-row residual {r:e}");
        }
        assert!(residuals[3] < residuals[4] / 3.0, "p = {p}: {residuals:?}");
        assert!(
            residuals[3] > 1e-7,
            "p = {p}: the truncation shows: {residuals:?}"
        );
    }
}

/// The paper's 2-DOF scenarios simulated with the full model: residual oscillation of the
/// passive joint after t_f; the exact law's motion is the planned one.
#[test]
fn paper_2dof_residual_vibration() {
    use crate::experiments::metrics;
    use crate::motion::simulate::{SimOptions, simulate};
    let links = two_dof_links();
    let passive = [pj(K2, C2)];
    let s = spec(&links, &passive);
    let robot = ReferenceRobot::new(&s).unwrap();
    let t_end = 2.6;
    let mut results = Vec::new();
    for (law, degree) in [
        (Law::Frictionless, 9),
        (Law::Frictionless, 11),
        (Law::FirstOrder, 11),
        (Law::Exact, 9),
    ] {
        let motion = Motion::new(&robot, two_dof_plan(degree), law).unwrap();
        let traj = simulate(
            &robot,
            &motion,
            &[0.0, 0.0],
            &[0.0, 0.0],
            t_end,
            &SimOptions::default(),
        )
        .unwrap();
        let t: Vec<f64> = traj.samples.iter().map(|x| x.t).collect();
        let q2: Vec<f64> = traj.samples.iter().map(|x| x.q[1]).collect();
        let r = metrics::residual_vibration(&t, &q2, 0.0, 0.6, t_end).unwrap();
        let (tw, qw) = metrics::window(&t, &q2, 0.6, t_end).unwrap();
        let f = metrics::dominant_frequency(tw, qw).unwrap();
        let planned_gap = traj
            .samples
            .iter()
            .map(|x| (x.q[1] - motion.joint_state(x.t).q[1]).abs())
            .fold(0.0, f64::max);
        results.push((r, f, planned_gap));
    }
    for (r, f, _) in &results[..2] {
        assert!(r.max_deviation > 1e-3, "{r:?}");
        assert!((f.unwrap() - 1.42).abs() < 0.03, "{f:?}");
    }
    assert!(results[2].0.max_deviation < results[1].0.max_deviation / 10.0);
    // Exact at degree 9: the arm follows the plan to the integrator's accuracy and stops dead.
    assert!(results[3].0.max_deviation < 1e-8, "{:?}", results[3]);
    assert!(results[3].2 < 1e-8, "{:?}", results[3]);
}

#[test]
fn robust_laws_cut_the_residual_of_a_stiffness_error() {
    use crate::experiments::metrics;
    use crate::motion::simulate::{SimOptions, simulate};
    let links = two_dof_links();
    let nominal = [pj(K2, C2)];
    let planned = ReferenceRobot::new(&spec(&links, &nominal)).unwrap();
    let mut worst = Vec::new();
    for r in 1..=3 {
        let law = Law::robust(r, Mode::Torque).unwrap();
        let plan = two_dof_plan(law.min_degree(1));
        let motion = Motion::new(&planned, plan, law).unwrap();
        let profile = motion.clone();
        let mut w = 0.0f64;
        for err in [-0.1, 0.1] {
            let true_k = [pj(K2 * (1.0 + err), C2)];
            let truth = ReferenceRobot::new(&spec(&links, &true_k)).unwrap();
            let traj = simulate(
                &truth,
                &profile,
                &[0.0, 0.0],
                &[0.0, 0.0],
                3.0,
                &SimOptions::default(),
            )
            .unwrap();
            let t: Vec<f64> = traj.samples.iter().map(|x| x.t).collect();
            let q2: Vec<f64> = traj.samples.iter().map(|x| x.q[1]).collect();
            let res = metrics::residual_vibration(&t, &q2, 0.0, 0.6, 3.0).unwrap();
            w = w.max(res.max_deviation.to_degrees());
        }
        worst.push(w);
    }
    // At the minimum degrees about 13, 1.4 and 0.15 deg (docs/physics.md, "Robustness orders": of
    // order d^R; docs/results.md, "Sensitivity", has the figures at two degrees more).
    assert!(worst[0] > 10.0, "{worst:?}");
    assert!(worst[1] < 1.6, "{worst:?}");
    assert!(worst[2] < 0.2, "{worst:?}");
}
