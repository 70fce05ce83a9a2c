//! Tests of [`super::Plan`].

use super::*;

#[test]
fn plan_outputs() {
    let d = core::f64::consts::PI / 180.0;
    let start = [-20.0 * d, -20.0 * d, -20.0 * d, 0.0];
    let end = [185.0 * d, 35.0 * d, 20.0 * d, 0.0];
    let plan = Plan::new(&start, &end, 1, 0.5, 11).unwrap();
    assert_eq!((plan.dof(), plan.passive_count(), plan.motors()), (4, 1, 3));
    assert_eq!(plan.y1().degree(), 11);
    assert_eq!(plan.proximal().len(), 2);
    assert!(plan.proximal().iter().all(|p| p.degree() == 5));
    let y = plan.y1_at(0.0, 3);
    assert!((y[0] - (-60.0 * d)).abs() < 1e-15 && y[1] == 0.0);
    let y = plan.y1_at(0.5, 3);
    assert!((y[0] - 240.0 * d).abs() < 1e-14);
    let prox = plan.proximal_at(0.5);
    assert!((prox[0][0] - 185.0 * d).abs() < 1e-14 && (prox[1][0] - 35.0 * d).abs() < 1e-14);
    let mid = plan.proximal_at(0.25);
    assert!((mid[1][0] - 7.5 * d).abs() < 1e-14);
    assert!(mid[0][1] > 0.0);
    // 2-DOF: no proximal outputs.
    let plan = Plan::with_degrees(&[0.0, 0.0], &[3.0, 0.0], 1, 0.6, 9, 7).unwrap();
    assert!(plan.proximal_at(0.3).is_empty());
}

#[test]
fn plan_errors() {
    let e = Plan::new(&[0.0, 0.1], &[1.0, 0.0], 1, 1.0, 9).unwrap_err();
    assert_eq!(
        e,
        PlanError::PassiveNotAtRest {
            end: End::Start,
            joint: 2,
            angle: 0.1
        }
    );
    assert!(
        e.to_string()
            .contains("must be at rest (q = 0, spring unloaded)")
    );
    let e = Plan::new(&[0.0, 0.0, 0.0], &[1.0, 0.0, 1e-9], 2, 1.0, 9).unwrap_err();
    assert!(matches!(
        e,
        PlanError::PassiveNotAtRest {
            end: End::End,
            joint: 3,
            ..
        }
    ));
    assert!(Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, 1.0, 9).is_ok());
    assert!(Plan::new(&[0.0, 1e-13], &[1.0, 0.0], 1, 1.0, 9).is_ok());
    assert!(matches!(
        Plan::new(&[0.0, 0.0], &[1.0, 0.0, 0.0], 1, 1.0, 9),
        Err(PlanError::WrongLength { found: 3, .. })
    ));
    assert!(matches!(
        Plan::new(&[0.0, 0.0], &[1.0, 0.0], 2, 1.0, 9),
        Err(PlanError::NoMotor { .. })
    ));
    assert!(matches!(
        Plan::new(&[], &[], 0, 1.0, 9),
        Err(PlanError::NoMotor { .. })
    ));
    assert!(matches!(
        Plan::new(&[f64::NAN, 0.0], &[1.0, 0.0], 1, 1.0, 9),
        Err(PlanError::NonFinite { .. })
    ));
    assert!(matches!(
        Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, -1.0, 9),
        Err(PlanError::BadDuration { .. })
    ));
    let e = Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, 1.0, 8).unwrap_err();
    assert_eq!(
        e,
        PlanError::BadDegree {
            what: "y1",
            degree: 8
        }
    );
    let e = Plan::with_degrees(&[0.0, 0.0, 0.0], &[1.0, 1.0, 0.0], 1, 1.0, 9, 4).unwrap_err();
    assert!(e.to_string().contains("proximal output"));
}

#[test]
fn absurd_requests_are_rejected() {
    // The CLI's `--to 1e306,0` in degrees, and a 180 deg move in 1 ns.
    let e = Plan::new(&[0.0, 0.0], &[1e306f64.to_radians(), 0.0], 1, 0.6, 11).unwrap_err();
    assert!(matches!(e, PlanError::AngleTooLarge { .. }), "{e}");
    assert!(e.to_string().contains("end angle of joint 1"), "{e}");
    assert!(e.to_string().contains("100 turns"), "{e}");
    let pi = core::f64::consts::PI;
    let e = Plan::new(&[0.0, 0.0], &[pi, 0.0], 1, 1e-9, 11).unwrap_err();
    assert_eq!(e, PlanError::TooShort { tf: 1e-9 });
    assert!(e.to_string().contains("at least 0.001 s"), "{e}");
    // And at most 1000 s (1e6 s is 11 days: a unit error).
    let e = Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, 1e6, 11).unwrap_err();
    assert_eq!(e, PlanError::TooLong { tf: 1e6 });
    assert!(e.to_string().contains("at most 1000 s"), "{e}");
    assert!(Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, MAX_DURATION, 11).is_ok());
    // The bounds themselves are accepted.
    assert!(Plan::new(&[0.0, 0.0], &[MAX_ANGLE, 0.0], 1, MIN_DURATION, 11).is_ok());
    assert!(Plan::new(&[-MAX_ANGLE * 1.0001, 0.0], &[0.0, 0.0], 1, 1.0, 11).is_err());
}

fn via(angles: &[f64], time: f64) -> Waypoint {
    Waypoint {
        angles: angles.to_vec(),
        time,
    }
}

#[test]
fn via_points_are_passed_at_their_times() {
    let d = core::f64::consts::PI / 180.0;
    let start = [-20.0 * d, -20.0 * d, -20.0 * d, 0.0];
    let mid = [60.0 * d, 10.0 * d, 0.0, 0.0];
    let end = [185.0 * d, 35.0 * d, 20.0 * d, 0.0];
    for kind in [ViaKind::PassThrough, ViaKind::StopAndGo] {
        let plan = Plan::through(&start, &[via(&mid, 0.3)], &end, kind, 1, 0.8, (11, 5)).unwrap();
        assert_eq!(plan.waypoints().len(), 1);
        assert_eq!(plan.via_kind(), kind);
        assert_eq!(plan.y1().interior_knots(), &[0.3]);
        let y = plan.y1_at(0.3, 2);
        assert!((y[0] - 70.0 * d).abs() < 1e-14, "{kind:?}");
        let prox = plan.proximal_at(0.3);
        assert!((prox[0][0] - 60.0 * d).abs() < 1e-14 && (prox[1][0] - 10.0 * d).abs() < 1e-14);
        // Stop-and-go stops there; pass-through keeps moving (y1 and q1 both increase).
        match kind {
            ViaKind::StopAndGo => assert!(y[1] == 0.0 && prox[0][1] == 0.0),
            ViaKind::PassThrough => assert!(y[1] > 0.1 && prox[0][1] > 0.1, "{y:?}"),
        }
        let y = plan.y1_at(0.8, 3);
        assert!((y[0] - 240.0 * d).abs() < 1e-14 && y[1] == 0.0);
    }
}

#[test]
fn bad_via_points_are_rejected() {
    let s = [0.0, 0.0];
    let e = [1.0, 0.0];
    let pt = ViaKind::PassThrough;
    let err = |v: &[Waypoint]| Plan::through(&s, v, &e, pt, 1, 1.0, (11, 5)).unwrap_err();
    let msg = err(&[via(&[0.5, 0.1], 0.5)]).to_string();
    assert!(
        msg.contains("via point 1") && msg.contains("passive joint 2"),
        "{msg}"
    );
    let msg = err(&[via(&[0.5], 0.5)]).to_string();
    assert!(msg.contains("1 joint angles, but the arm has 2"), "{msg}");
    for t in [0.0, 1.0, 1.5, -0.2, f64::NAN, 0.9999] {
        let msg = err(&[via(&[0.5, 0.0], t)]).to_string();
        assert!(
            msg.contains("must lie after 0 s and before 1 s"),
            "{t}: {msg}"
        );
    }
    let msg = err(&[via(&[0.5, 0.0], 0.6), via(&[0.7, 0.0], 0.4)]).to_string();
    assert!(msg.contains("before 0.4 s"), "{msg}");
    let many: Vec<Waypoint> = (1..=MAX_WAYPOINTS + 1)
        .map(|i| via(&[0.0, 0.0], i as f64 / 100.0))
        .collect();
    assert!(matches!(err(&many), PlanError::TooManyWaypoints { .. }));
}
