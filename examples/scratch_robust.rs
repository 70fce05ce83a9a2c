use flatarm::FlatRobot;
use flatarm::laws::{Law, Motion};
use flatarm::plan::Plan;
use flatarm::reference::ReferenceRobot;
use flatarm::simulate::{AfterEnd, IntegratorOptions, SampledProfile, SimOptions, simulate};
use std::time::Instant;

flatarm::flat_robot!("robots/2dof.yaml");

fn main() {
    let pi = std::f64::consts::PI;
    let mut spec_passive = Paper2dof.spec().passive.to_vec();
    spec_passive[0].stiffness *= 1.1;
    let s = flatarm::Spec {
        passive: &spec_passive,
        ..Paper2dof.spec()
    };
    let truth = ReferenceRobot::new(&s).unwrap();
    let nominal = ReferenceRobot::new(&Paper2dof.spec()).unwrap();
    let plan = Plan::new(&[0.0, 0.0], &[pi, 0.0], 1, 0.6, 11).unwrap();
    let mref = Motion::new(&nominal, plan.clone(), Law::Exact).unwrap();
    let mgen = Motion::new(&Paper2dof, plan, Law::Exact).unwrap();
    let p = mgen.sample(2000.0).unwrap();
    let sampled = SampledProfile::from_samples(p.dt, &p.tau, AfterEnd::Zero).unwrap();
    for rtol in [1e-10, 1e-8, 1e-7] {
        for out in [1e-3, 1e-2] {
            let o = SimOptions {
                integrator: IntegratorOptions {
                    rtol,
                    atol: rtol * 1e-2,
                    ..Default::default()
                },
                output_dt: out,
            };
            let t = Instant::now();
            let a = simulate(&truth, &mref, &[0.0; 2], &[0.0; 2], 1.6, &o).unwrap();
            let ta = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let b = simulate(&truth, &mgen, &[0.0; 2], &[0.0; 2], 1.6, &o).unwrap();
            let tb = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let c = simulate(&Paper2dof, &mgen, &[0.0; 2], &[0.0; 2], 1.6, &o).unwrap();
            let tc = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let d = simulate(&truth, &sampled, &[0.0; 2], &[0.0; 2], 1.6, &o).unwrap();
            let td = t.elapsed().as_secs_f64() * 1e3;
            let mx = |tr: &flatarm::simulate::Trajectory| {
                tr.samples
                    .iter()
                    .filter(|s| s.t >= 0.6)
                    .map(|s| s.q[1].abs())
                    .fold(0.0, f64::max)
                    .to_degrees()
            };
            eprintln!(
                "rtol {rtol:e} out {out}: ref/ref {ta:.2} ms ({:?}) {:.6}; ref/gen {tb:.2} ms {:.6}; gen/gen {tc:.2} ms; sampled {td:.2} ms ({:?}) {:.6}",
                a.stats,
                mx(&a),
                mx(&b),
                d.stats,
                mx(&d)
            );
            let _ = c;
        }
    }
}
