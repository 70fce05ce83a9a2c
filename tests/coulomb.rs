//! The friction laws on the paper's 2-DOF with Coulomb friction, judged by the stick-slip
//! simulation (issue 21; the figures are in docs/results.md, "Coulomb friction").

use flatarm::job::{self, Job};
use flatarm::laws::Law;

mod robots {
    flatarm::flat_robot!("robots/2dof_coulomb.yaml");
}
use robots::Paper2dofCoulomb;

fn job(law: Law, tf: f64) -> Job {
    let mut j = Job::new(vec![0.0, 0.0], vec![std::f64::consts::PI, 0.0], tf, law);
    j.window = 3.0;
    j
}

#[test]
#[ignore]
fn explore() {
    for tf in [0.6, 1.0] {
        for law in [Law::Exact, Law::EquivalentViscous, Law::Coulomb] {
            let o = job::run(&Paper2dofCoulomb, &job(law, tf)).unwrap();
            let last = o.trajectory.samples.last().unwrap();
            println!(
                "tf {tf} {law}: residual {:.4e} deg, final q2 {:.4e} deg, q1 final err {:.4e} deg, peak {:.5} N m, steps {:?}",
                o.metrics.passive[0].max_deviation.to_degrees(),
                last.q[1].to_degrees(),
                (last.q[0] - std::f64::consts::PI).to_degrees(),
                o.metrics.peak_torque[0],
                o.trajectory.stats
            );
        }
    }
}

mod paper4 {
    flatarm::flat_robot!("robots/4dof.yaml");
}

/// `robot`'s spec with Coulomb friction `f` and stiction `fs` at its last passive joint, as the
/// independent Newton-Euler model.
fn with_friction(
    robot: &dyn flatarm::FlatRobot,
    f: f64,
    fs: f64,
) -> flatarm::reference::ReferenceRobot {
    let spec = robot.spec();
    let mut passive = spec.passive.to_vec();
    let last = passive.len() - 1;
    passive[last] = passive[last].with_friction(f, fs);
    flatarm::reference::ReferenceRobot::new(&flatarm::Spec {
        passive: &passive,
        ..spec
    })
    .unwrap()
}

#[test]
#[ignore]
fn explore_stiction_and_4dof() {
    let pi = std::f64::consts::PI;
    for tf in [0.6, 1.0] {
        let arm = with_friction(&Paper2dofCoulomb, 2e-4, 2.6e-4);
        for (margin, law) in [
            (None, Law::Exact),
            (None, Law::EquivalentViscous),
            (None, Law::Coulomb),
            (Some(0.0), Law::Coulomb),
            (Some(0.1), Law::Coulomb),
        ] {
            {
                let mut j = job(law, tf);
                j.coulomb.stiction_margin = margin;
                let o = job::run(&arm, &j).unwrap();
                let last = o.trajectory.samples.last().unwrap();
                let stuck = o
                    .trajectory
                    .samples
                    .iter()
                    .filter(|s| s.t > 0.0 && s.t < tf && s.qd[1] == 0.0)
                    .count();
                println!(
                    "Fs=1.3F tf {tf} margin {margin:?} {law}: residual {:.4e} deg, final q2 {:.4e} deg, q1 err {:.4e} deg, peak {:.5}, stuck samples in motion {stuck}",
                    o.metrics.passive[0].max_deviation.to_degrees(),
                    last.q[1].to_degrees(),
                    (last.q[0] - pi).to_degrees(),
                    o.metrics.peak_torque[0],
                );
            }
        }
    }
    let arm4 = with_friction(&paper4::Paper4dof, 2e-4, 2e-4);
    let d = |v: [f64; 4]| v.iter().map(|x: &f64| x.to_radians()).collect::<Vec<_>>();
    for tf in [0.5, 0.8] {
        for law in [Law::Exact, Law::EquivalentViscous, Law::Coulomb] {
            let mut j = Job::new(
                d([-20.0, -20.0, -20.0, 0.0]),
                d([185.0, 35.0, 20.0, 0.0]),
                tf,
                law,
            );
            j.window = 3.0;
            let o = job::run(&arm4, &j).unwrap();
            let last = o.trajectory.samples.last().unwrap();
            println!(
                "4dof tf {tf} {law}: residual {:.4e} deg, final q4 {:.4e} deg, q3 err {:.4e} deg, peak {:?}",
                o.metrics.passive[0].max_deviation.to_degrees(),
                last.q[3].to_degrees(),
                (last.q[2] - 20f64.to_radians()).to_degrees(),
                o.metrics.peak_torque,
            );
        }
    }
}

#[test]
#[ignore]
fn explore_sampling() {
    use flatarm::simulate::{AfterEnd, SampledProfile};
    let pi = std::f64::consts::PI;
    for tf in [0.6, 1.0] {
        for (rate, snap) in [
            (2000.0, false),
            (10000.0, false),
            (2000.0, true),
            (10000.0, true),
        ] {
            for degree in [7, 9] {
                let mut j = job(Law::Coulomb, tf);
                j.degree = Some(degree);
                if snap {
                    j.coulomb.sample_step = Some(1.0 / rate);
                }
                let motion = match j.motion(&Paper2dofCoulomb) {
                    Ok(m) => m,
                    Err(e) => {
                        println!("tf {tf} rate {rate} snap {snap} degree {degree}: {e}");
                        continue;
                    }
                };
                let prof = motion.sample(rate).unwrap();
                let sp = SampledProfile::from_samples(prof.dt, &prof.tau, AfterEnd::Hold).unwrap();
                let o =
                    job::run_input(&Paper2dofCoulomb, &sp, prof.t[prof.t.len() - 1], &j).unwrap();
                let last = o.trajectory.samples.last().unwrap();
                println!(
                    "tf {tf} rate {rate} snap {snap} degree {degree} (deg {}): residual {:.4e} deg, final q2 {:.4e} deg, q1 err {:.4e} deg",
                    motion.coulomb_tail().unwrap().degree(),
                    o.metrics.passive[0].max_deviation.to_degrees(),
                    last.q[1].to_degrees(),
                    (last.q[0] - pi).to_degrees(),
                );
            }
        }
    }
}

#[test]
fn the_generated_coulomb_law_is_the_run_time_one() {
    use flatarm::FlatRobot;
    use flatarm::laws::Motion;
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
