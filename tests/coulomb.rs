//! The friction laws on the paper's 2-DOF with Coulomb friction (robots/2dof_coulomb.yaml) and
//! on the 4-DOF, judged by the stick-slip simulation (the figures are in
//! docs/results.md, "Coulomb friction at the passive joint").

use flatarm::FlatRobot;
use flatarm::experiments::job::{self, Job, Outcome};
use flatarm::model::newton_euler::ReferenceRobot;
use flatarm::motion::laws::{Law, Motion};
use flatarm::motion::simulate::{AfterEnd, SampledProfile};
use std::f64::consts::PI;

mod robots {
    flatarm::flat_robot!("robots/2dof_coulomb.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
}
use robots::{Paper2dofCoulomb, Paper4dof};

const F: f64 = 2e-4;

fn job(law: Law, tf: f64) -> Job {
    let mut j = Job::new(vec![0.0, 0.0], vec![PI, 0.0], tf, law);
    j.window = 3.0;
    j
}

/// `robot`'s arm with Coulomb friction `f` and stiction `fs` at its passive joint, as the
/// independent Newton-Euler model.
fn with_friction(robot: &dyn FlatRobot, f: f64, fs: f64) -> ReferenceRobot {
    let spec = robot.spec();
    let mut passive = spec.passive.to_vec();
    let last = passive.len() - 1;
    passive[last] = passive[last].with_friction(f, fs);
    ReferenceRobot::new(&flatarm::Spec {
        passive: &passive,
        ..spec
    })
    .unwrap()
}

/// (largest |q_n| after t_f, |q_n| at the end, |last motor joint - its target| at the end), deg.
fn figures(o: &Outcome) -> (f64, f64, f64) {
    let p = &o.metrics.passive[0];
    let motor = o.metrics.motor_final.last().unwrap();
    (
        p.max_deviation.to_degrees(),
        p.final_deflection.abs().to_degrees(),
        motor.abs().to_degrees(),
    )
}

#[test]
fn the_coulomb_law_meets_its_targets_on_the_2dof() {
    let spec = Paper2dofCoulomb.spec();
    let tails = flatarm::motion::laws::tail_link_inertias(&spec).unwrap();
    let share = (tails[0] + tails[1]) / tails[1] * F;
    for tf in [0.6, 1.0] {
        let exact = job::run(&Paper2dofCoulomb, &job(Law::Exact, tf)).unwrap();
        let equivalent = job::run(&Paper2dofCoulomb, &job(Law::EquivalentViscous, tf)).unwrap();
        let coulomb = job::run(&Paper2dofCoulomb, &job(Law::Coulomb, tf)).unwrap();
        let (ex, ex_final, _) = figures(&exact);
        let (eq, _, _) = figures(&equivalent);
        let (res, fin, motor) = figures(&coulomb);
        // The viscous exact law ignores F: degrees of residual, stuck off rest in the band.
        assert!(ex > 3.0 && ex_final > 1.0 && ex_final < (F / 2.6e-3).to_degrees());
        assert!(eq > 0.5, "tf {tf}: equivalent viscous {eq}");
        // <= 0.001 deg final deflection and no ringing, <= 1/100 of the equivalent damper's,
        // the motor joint within 0.01 deg of its target.
        assert!(res < 1e-6 && fin < 1e-6, "tf {tf}: {res} {fin}");
        assert!(coulomb.metrics.passive[0].peak_to_peak.to_degrees() < 1e-6);
        assert!(res < eq / 100.0);
        assert!(motor < 1e-6, "tf {tf}: motor joint {motor} deg off");
        // Peak torque within the exact law's plus the friction's share (I*_(n-1) / J_n) F.
        let (pc, pe) = (coulomb.metrics.peak_torque[0], exact.metrics.peak_torque[0]);
        assert!(pc <= pe + share, "tf {tf}: {pc} > {pe} + {share}");
        // The ledger closes with the friction's dissipation.
        let bal = coulomb.trajectory.energy_balance(&Paper2dofCoulomb);
        assert!(bal.relative() < 1e-8, "{bal:?}");
        assert!(
            coulomb
                .trajectory
                .samples
                .last()
                .unwrap()
                .friction_dissipation
                > 0.0
        );
    }
    // An independent prototype's figures for the viscous exact law at 1.0 s: 11.8 deg, stuck at 2.46 deg.
    let exact = job::run(&Paper2dofCoulomb, &job(Law::Exact, 1.0)).unwrap();
    let (ex, ex_final, _) = figures(&exact);
    assert!(
        (ex - 11.8).abs() < 0.05 && (ex_final - 2.46).abs() < 0.01,
        "{ex} {ex_final}"
    );
}

#[test]
fn a_stiction_margin_breaks_the_joint_away_on_plan() {
    let arm = with_friction(&Paper2dofCoulomb, F, 1.3 * F);
    for tf in [0.6, 1.0] {
        let mut off = job(Law::Coulomb, tf);
        off.coulomb.stiction_margin = None;
        let unplanned = job::run(&arm, &off).unwrap();
        let planned = job::run(&arm, &job(Law::Coulomb, tf)).unwrap();
        let (_, stuck, _) = figures(&unplanned);
        let (res, fin, motor) = figures(&planned);
        // Planned as if F_s = F, the joint sticks at the start until the torque reaches F_s and
        // ends off rest; with the margin it ends within 0.001 deg again.
        assert!(stuck > 5e-4, "tf {tf}: {stuck}");
        assert!(
            res < 1e-6 && fin < 1e-6 && motor < 1e-6,
            "tf {tf}: {res} {fin} {motor}"
        );
        // At no reversal could F_s hold the joint: the force that turns it is well above.
        let motion = job(Law::Coulomb, tf).motion(&arm).unwrap();
        let tail = motion.coulomb_tail().unwrap();
        assert_eq!(tail.reversals().len(), 2);
        assert!(tail.reversals().iter().all(|r| r.force > 3.0 * 1.3 * F));
    }
}

#[test]
fn the_4dof_paper_motion_with_the_same_friction() {
    let arm = with_friction(&Paper4dof, F, F);
    let d = |v: [f64; 4]| v.iter().map(|x| x.to_radians()).collect::<Vec<_>>();
    let mut j = Job::new(
        d([-20.0, -20.0, -20.0, 0.0]),
        d([185.0, 35.0, 20.0, 0.0]),
        0.5,
        Law::Coulomb,
    );
    j.window = 3.0;
    let (res, fin, motor) = figures(&job::run(&arm, &j).unwrap());
    assert!(
        res < 0.01 && fin < 0.01 && motor < 0.01,
        "{res} {fin} {motor}"
    );
}

#[test]
fn a_2khz_profile_with_its_steps_between_samples() {
    let rate = 2000.0;
    for tf in [0.6, 1.0] {
        let mut j = job(Law::Coulomb, tf);
        j.degree = Some(9);
        j.coulomb.sample_step = Some(1.0 / rate);
        let motion = j.motion(&Paper2dofCoulomb).unwrap();
        let tail = motion.coulomb_tail().unwrap();
        for r in tail.reversals() {
            let cells = r.t * rate;
            assert!((cells - cells.floor() - 0.5).abs() < 1e-9, "{}", r.t);
        }
        let profile = motion.sample(rate).unwrap();
        let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold).unwrap();
        let o = job::run_input(&Paper2dofCoulomb, &input, tf, &j).unwrap();
        let (res, fin, motor) = figures(&o);
        assert!(res < 1e-3 && fin < 1e-3, "tf {tf}: {res} {fin}");
        assert!(motor < 1e-3, "tf {tf}: motor joint {motor} deg off");
    }
}

/// The same 2 kHz replay with the steps where the plan puts them (not between samples), against
/// the steps between samples: the figures of docs/results.md (printed with `--nocapture`).
#[test]
fn steps_between_samples_bring_the_motor_joint_home() {
    let rate = 2000.0;
    for (tf, degree) in [(0.6, 7), (0.6, 9), (1.0, 7), (1.0, 9)] {
        let mut worst = Vec::new();
        for snapped in [false, true] {
            let mut j = job(Law::Coulomb, tf);
            j.degree = Some(degree);
            j.coulomb.sample_step = snapped.then_some(1.0 / rate);
            let motion = j.motion(&Paper2dofCoulomb).unwrap();
            let profile = motion.sample(rate).unwrap();
            let input =
                SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold).unwrap();
            let o = job::run_input(&Paper2dofCoulomb, &input, tf, &j).unwrap();
            let (res, fin, motor) = figures(&o);
            println!(
                "t_f {tf} s, degree {degree}, steps {}: residual {res:.2e} deg, final {fin:.2e} \
                 deg, motor joint {motor:.2e} deg from its target",
                if snapped {
                    "between samples"
                } else {
                    "where they fall"
                }
            );
            worst.push(motor);
        }
        if degree == 9 {
            assert!(worst[1] * 100.0 < worst[0], "t_f {tf}: {worst:?}");
        }
    }
}

#[test]
fn the_generated_coulomb_law_is_the_run_time_one() {
    assert!(Paper2dofCoulomb.emitted_laws().contains(&Law::Coulomb));
    let j = job(Law::Coulomb, 1.0);
    let generated = j.motion(&Paper2dofCoulomb).unwrap();
    assert!(generated.uses_generated_code());
    let numeric = Motion::coulomb(
        &Paper2dofCoulomb,
        generated.plan().clone(),
        j.coulomb,
        false,
    )
    .unwrap();
    assert!(!numeric.uses_generated_code());
    for i in 0..=1000 {
        let t = i as f64 * 1e-3;
        let (a, b) = (generated.torques(t)[0], numeric.torques(t)[0]);
        // Rounding only (the two sum the same terms in other orders); the peak is 0.0133 N m.
        assert!((a - b).abs() <= 1e-14, "t {t}: {a} vs {b}");
    }
}
