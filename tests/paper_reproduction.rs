//! The paper reproduced, as numbers: the open-loop torques of sections 4 and 5 applied to a
//! simulation of the full nonlinear model (generated dynamics + spring + damper). With
//! frictionless torques the passive joint rings after t_f at the natural frequency; with the
//! friction-compensating law the residual is at least 10 times smaller; the exact law smaller
//! still; the degree (9 vs 11) matters little.

use flatarm::experiments::job::{self, Job, Metrics};
use flatarm::motion::laws::Law;

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
}
use robots::{Paper2dof, Paper4dof};

fn deg(x: &[f64]) -> Vec<f64> {
    x.iter().map(|d| d.to_radians()).collect()
}

fn two_dof(law: Law, degree: usize) -> Metrics {
    let mut j = Job::new(deg(&[0.0, 0.0]), deg(&[180.0, 0.0]), 0.6, law);
    j.degree = Some(degree);
    j.window = 2.4;
    let out = job::run(&Paper2dof, &j).unwrap_or_else(|e| panic!("{law}: {e}"));
    eprintln!("2-DOF {law} degree {degree}: {:?}", out.metrics);
    out.metrics
}

fn four_dof(law: Law, degree: usize) -> Metrics {
    let mut j = Job::new(
        deg(&[-20.0, -20.0, -20.0, 0.0]),
        deg(&[185.0, 35.0, 20.0, 0.0]),
        0.5,
        law,
    );
    j.degree = Some(degree);
    j.window = 2.5;
    let out = job::run(&Paper4dof, &j).unwrap_or_else(|e| panic!("{law}: {e}"));
    eprintln!("4-DOF {law}: {:?}", out.metrics);
    out.metrics
}

#[test]
fn two_dof_section_4() {
    let f9 = two_dof(Law::Frictionless, 9);
    let f11 = two_dof(Law::Frictionless, 11);
    let c11 = two_dof(Law::FirstOrder, 11);
    let exact = two_dof(Law::Exact, 13);
    let amp = |m: &Metrics| m.passive[0].max_deviation;

    // Frictionless torques: the passive joint keeps ringing after t_f, at the natural frequency
    // of eq. 19 (the simulated tail has friction, so the measured frequency is the damped one,
    // within 0.1 % of it for this damping ratio).
    let fn_hz = Paper2dof::NATURAL_FREQUENCY / std::f64::consts::TAU;
    for m in [&f9, &f11] {
        assert!(
            amp(m) > 0.05,
            "frictionless torques leave a clear residual (got {} rad)",
            amp(m)
        );
        let f = m.passive[0].frequency_hz.expect("it oscillates");
        assert!(
            (f / fn_hz - 1.0).abs() < 2e-3,
            "residual at {f} Hz vs eq. 19 {fn_hz} Hz"
        );
        assert!(
            m.tip_residual_mm > 5.0,
            "the end effector overshoots and rings"
        );
    }
    // 9 vs 11: a small difference, as the paper reports.
    assert!(
        (amp(&f9) / amp(&f11) - 1.0).abs() < 0.3,
        "degree 9 {} vs 11 {}",
        amp(&f9),
        amp(&f11)
    );
    // Friction compensation: at least 10 times smaller; the exact law smaller still.
    assert!(
        amp(&c11) * 10.0 < amp(&f11),
        "first order {} vs frictionless {}",
        amp(&c11),
        amp(&f11)
    );
    assert!(
        amp(&exact) * 10.0 < amp(&c11),
        "exact {} vs first order {}",
        amp(&exact),
        amp(&c11)
    );
    assert!(c11.tip_residual_mm * 10.0 < f11.tip_residual_mm);
    assert!(
        exact.tip_residual_mm < 0.1,
        "exact: {} mm",
        exact.tip_residual_mm
    );
    // The links are (nearly) aligned at t_f with the compensation.
    assert!(
        c11.tip_error_mm * 5.0 < f11.tip_error_mm,
        "tip error at t_f {} vs {}",
        c11.tip_error_mm,
        f11.tip_error_mm
    );
    assert!(exact.tip_error_mm * 10.0 < c11.tip_error_mm);
}

#[test]
fn four_dof_section_5() {
    // The paper's y1 of degree 11 for both of its laws; the exact law at degree 13.
    let f = four_dof(Law::Frictionless, 11);
    let c = four_dof(Law::FirstOrder, 11);
    let e = four_dof(Law::Exact, 13);
    let amp = |m: &Metrics| m.passive[0].max_deviation;
    let fn_hz = Paper4dof::NATURAL_FREQUENCY / std::f64::consts::TAU;
    let fr = f.passive[0]
        .frequency_hz
        .expect("frictionless torques leave q4 ringing");
    assert!(
        (fr / fn_hz - 1.0).abs() < 2e-3,
        "q4 rings at {fr} Hz vs eq. 19 {fn_hz} Hz"
    );
    assert!(
        amp(&c) * 10.0 < amp(&f),
        "first order {} vs frictionless {}",
        amp(&c),
        amp(&f)
    );
    assert!(
        amp(&e) * 10.0 < amp(&c),
        "exact {} vs first order {}",
        amp(&e),
        amp(&c)
    );
    assert!(
        amp(&e) < 1e-9,
        "the exact law leaves no oscillation beyond the integrator's accuracy: {}",
        amp(&e)
    );
    assert!(
        c.tip_residual_mm * 10.0 < f.tip_residual_mm,
        "tip {} vs {}",
        c.tip_residual_mm,
        f.tip_residual_mm
    );
}
