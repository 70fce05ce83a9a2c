//! Input shaping against the robust laws, on the full nonlinear model of the paper's 2-DOF
//! (the targets of docs/results.md), and the shaped rigid motions against the shapers' own theory.

use flatarm::experiments::compare::{self, Method, Row, Setup};
use flatarm::experiments::shaping::{RigidMotion, Shaper, ShaperKind};
use flatarm::experiments::sweep::{self, SweepOptions};
use flatarm::model::newton_euler::ReferenceRobot;
use flatarm::motion::laws::{self, Law, Mode};
use flatarm::motion::simulate::{SimOptions, simulate_prescribed};
use flatarm::{FlatRobot, PassiveJoint, Spec};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
}
use robots::Paper2dof;

fn setup(time: f64, mode: Mode) -> Setup {
    Setup {
        start: vec![0.0, 0.0],
        end: vec![std::f64::consts::PI, 0.0],
        time,
        mode,
        k_errors: vec![-0.1, 0.1],
        c_errors: vec![],
        rigid_degree: 7,
        options: SweepOptions {
            window: 1.5,
            ..SweepOptions::default()
        },
    }
}

fn run(time: f64, methods: &[Method]) -> Vec<Row> {
    let rows = compare::compare(
        &Paper2dof.spec(),
        &setup(time, Mode::Position),
        methods,
        &sweep::no_progress,
    )
    .unwrap();
    for r in &rows {
        eprintln!(
            "{time} s, {}: {} residual at +-10 % k {:.4} deg, peak thdd_m0 {:.1} rad/s^2",
            r.method,
            r.does_not_fit.as_deref().unwrap_or(""),
            compare::worst_within(&r.k_curve, 0.1).to_degrees(),
            r.peak
        );
    }
    rows
}

#[test]
fn robust_laws_against_zvd_in_one_second() {
    // Position mode, 1.0 s, +-10 % k: R = 2 leaves no more than ZVD at no more than 0.6 times
    // its peak acceleration; R = 3 at most 0.15 times ZVD's residual.
    let rows = run(
        1.0,
        &[
            Method::Shaped(ShaperKind::Zvd),
            Method::Law(Law::robust(2, Mode::Position).unwrap()),
            Method::Law(Law::robust(3, Mode::Position).unwrap()),
        ],
    );
    let worst = |r: &Row| compare::worst_within(&r.k_curve, 0.1);
    let (zvd, r2, r3) = (&rows[0], &rows[1], &rows[2]);
    assert!(
        worst(r2) <= worst(zvd),
        "R = 2 {} vs ZVD {}",
        worst(r2),
        worst(zvd)
    );
    assert!(
        r2.peak <= 0.6 * zvd.peak,
        "R = 2 {} vs ZVD {}",
        r2.peak,
        zvd.peak
    );
    assert!(
        worst(r3) <= 0.15 * worst(zvd),
        "R = 3 {} vs ZVD {}",
        worst(r3),
        worst(zvd)
    );
}

#[test]
fn robust_law_against_zv_where_zvd_cannot_fit() {
    // 0.6 s: ZVD's one damped period (0.73 s) does not fit; R = 2 leaves at most 1/8 of ZV.
    let rows = run(
        0.6,
        &[
            Method::Shaped(ShaperKind::Zv),
            Method::Shaped(ShaperKind::Zvd),
            Method::Law(Law::robust(2, Mode::Position).unwrap()),
        ],
    );
    let (zv, zvd, r2) = (&rows[0], &rows[1], &rows[2]);
    let fit = zvd.does_not_fit.as_deref().expect("ZVD does not fit");
    assert!(
        fit.contains("takes 0.7293 s") && fit.contains("0.6 s"),
        "{fit}"
    );
    assert!(zvd.peak.is_nan() && zvd.k_curve.residuals.is_empty());
    let worst = |r: &Row| compare::worst_within(&r.k_curve, 0.1);
    assert!(
        worst(r2) * 8.0 <= worst(zv),
        "R = 2 {} vs ZV {}",
        worst(r2),
        worst(zv)
    );
}

#[test]
fn shaped_motions_leave_what_the_shaper_theory_says() {
    // Position mode: the tail is the linear oscillator D_P driven by th_1(t), so a motion shaped
    // by a train leaves V(w_true, zeta_true) of what the unshaped rigid motion of the same
    // (shorter) duration leaves: the free oscillation's amplitude at the end of the shaped
    // motion over that at the end of the unshaped one, here on the full nonlinear model with
    // the stiffness off by up to 20 %.
    let spec = Paper2dof.spec();
    let mode = laws::modes(&spec, Mode::Position).unwrap()[0];
    let (start, end) = ([0.0], [std::f64::consts::PI]);
    for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
        let shaper = Shaper::new(kind, mode.natural, mode.damping_ratio).unwrap();
        let shaped = RigidMotion::new(&start, &end, 1.2, 7, Some(shaper.clone())).unwrap();
        let base = 1.2 - shaper.duration();
        let rigid = RigidMotion::new(&start, &end, base, 7, None).unwrap();
        for e in [-0.2f64, -0.1, 0.1, 0.2] {
            let passive = [PassiveJoint {
                stiffness: spec.passive[0].stiffness * (1.0 + e),
                ..spec.passive[0]
            }];
            let truth = ReferenceRobot::new(&Spec {
                passive: &passive,
                ..spec
            })
            .unwrap();
            let w = mode.natural * (1.0 + e).sqrt();
            let zeta = mode.damping_ratio / (1.0 + e).sqrt();
            let wd = w * (1.0 - zeta * zeta).sqrt();
            // The free oscillation's amplitude from the state at the end of the motion.
            let amplitude = |motion: &RigidMotion| {
                let t = motion.total();
                let o = SimOptions::default();
                let traj = simulate_prescribed(&truth, motion, &[0.0], &[0.0], t, &o).unwrap();
                let s = traj.samples.last().unwrap();
                assert_eq!(s.t, t);
                let (q, qd) = (s.q[1], s.qd[1]);
                q.hypot((qd + zeta * w * q) / wd)
            };
            let got = amplitude(&shaped) / amplitude(&rigid);
            let want = shaper.residual_ratio(w, zeta);
            eprintln!("{kind} at k {e:+}: simulated ratio {got:.5}, V = {want:.5}");
            assert!(
                (got / want - 1.0).abs() < 1e-5,
                "{kind} at {e}: {got} vs {want}"
            );
        }
    }
}
