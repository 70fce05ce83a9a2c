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
