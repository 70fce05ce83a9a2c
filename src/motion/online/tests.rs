//! Unit tests of the stop's families that set what the public interface does not: the
//! planner's first guess, and the rule that ends a free-derivative family early.

use super::{Online, STOP, State};
use crate::{FlatRobot, Law};

crate::flat_robot!("robots/2dof.yaml");
crate::flat_robot!("robots/4dof.yaml");

/// `a`'s stop from `state` with the first guess `guess` (the previous stop's time, as the walk
/// left the planner): the time, the probes it took, and the plan on 201 samples.
fn stop_from<R: FlatRobot, const N: usize, const M: usize>(
    mut a: Online<'_, R, N, M>,
    state: &State<N, M>,
    guess: f64,
) -> (f64, usize, Vec<[f64; M]>) {
    let limits: [_; M] = core::array::from_fn(|i| a.robot().motor_limits()[i]);
    a.guess[STOP] = guess;
    let t = a.stop(state, &limits).unwrap();
    let usage = a.usage(&limits).unwrap();
    assert!(usage.ratio <= 1.0, "{usage:?}");
    let plan = (0..=200)
        .map(|j| a.sample(t * j as f64 / 200.0).unwrap().tau)
        .collect();
    (t, a.last_probes(), plan)
}

/// The same stop with the rule of `SAME_FAILURE` and with every member of every family tried:
/// the same time and torques to the bit, in fewer probes.
fn same_stop_in_fewer_probes<R: FlatRobot, const N: usize, const M: usize>(
    a: Online<'_, R, N, M>,
    state: &State<N, M>,
    guess: f64,
) {
    let mut every = a.clone();
    every.same_failure = 0.0;
    let (t, probes, plan) = stop_from(a, state, guess);
    let (t_every, probes_every, plan_every) = stop_from(every, state, guess);
    eprintln!("stop in {t} s: {probes} probes, {probes_every} trying every member");
    assert_eq!(t.to_bits(), t_every.to_bits(), "{t} against {t_every}");
    assert_eq!(plan, plan_every);
    assert!(probes < probes_every, "{probes} against {probes_every}");
}

/// Two states of the benchmark's walks (along shortest motions within 95 % of each arm's limits
/// and springs' ranges) from which every local search of the first pass fails, the free
/// derivative's families among them: their members end their searches at the ratio the stop
/// from the state's own torque ended at, as the free derivative does not reach the peak that
/// binds. Ending a family after two such members finds the same stop as trying them all (the
/// second pass's scans find it), in 55 and 73 fewer probes.
#[test]
fn a_free_family_that_fails_as_its_base_did_ends_without_changing_the_stop() {
    let mut four = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    four.set_max_deflection(&[Some(120f64.to_radians())])
        .unwrap();
    let state = State {
        q: [
            1.9857668913904805,
            2.1900630751770542,
            0.8773021953037361,
            0.20802519045969395,
        ],
        qd: [
            9.29220430043545,
            9.808908891669079,
            27.317222872366877,
            -56.105224719868005,
        ],
        tau: [-1.8303552891837132, 0.5033074987734711, 0.0695777796665038],
    };
    same_stop_in_fewer_probes(four, &state, 0.15969016885129633);
    let mut two = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    two.set_max_deflection(&[Some(90f64.to_radians())]).unwrap();
    let state = State {
        q: [-3.91343974359703, -0.2848728449056491],
        qd: [-11.26909831924398, 23.096514989450434],
        tau: [-0.04682167945796505],
    };
    same_stop_in_fewer_probes(two, &state, 0.04038012923016081);
}
