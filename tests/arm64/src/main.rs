//! Evaluates the 64-link arm's generated functions on the states read from stdin and prints the
//! results, for tests/large_arm.rs to compare with `flatarm::model::newton_euler`.
//!
//! Input: whitespace-separated numbers, in groups of `3 n + 1`: `q` (n), `qd` (n), `qdd` (n) and
//! `tail_torque` (the proximal joints' `[q, qd, qdd]` are the first `n - 2` entries). Output: one
//! line per state, `M (n^2, row-major) b (n) g (n) tip (2) tau (n - 1)`, every number in Rust's
//! shortest round-trip form. Exits with 3 if `FlatRobot::mass_matrix` (into the caller's slice)
//! differs from `mass_matrix`.
use std::io::Read;

use flatarm::FlatRobot;

// Source-relative path (it starts with `../`): from tests/arm64/src/ to the workspace's benches/.
flatarm::flat_robot!("../../../benches/robots/64dof.yaml");

const N: usize = Bench64dof::DOF;
const M0: usize = Bench64dof::MOTORS - 1;

fn main() {
    let mut text = String::new();
    if std::io::stdin().read_to_string(&mut text).is_err() {
        std::process::exit(2);
    }
    let numbers: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    for state in numbers.chunks_exact(3 * N + 1) {
        let (q, rest) = state.split_at(N);
        let (qd, rest) = rest.split_at(N);
        let (qdd, tail) = rest.split_at(N);
        let q: [f64; N] = flatarm::math::array(q);
        let qd: [f64; N] = flatarm::math::array(qd);
        let proximal: [[f64; 3]; M0] = std::array::from_fn(|k| [q[k], qd[k], qdd[k]]);
        let m = Bench64dof::mass_matrix(&q);
        let b = Bench64dof::coriolis(&q, &qd);
        // Through the trait as well, so that its methods are compiled too.
        let robot: &dyn FlatRobot = &Bench64dof;
        let mut g = [0.0; N];
        robot.gravity(&q, &mut g);
        let tip = robot.tip(&q);
        // The trait writes M straight into an n x n slice (`mass_matrix_into`) and copies into
        // a slice of another length: both must give the same numbers as `mass_matrix`.
        let mut via_trait = vec![0.0; N * N];
        robot.mass_matrix(&q, &mut via_trait);
        let mut short = vec![0.0; N + 1];
        robot.mass_matrix(&q, &mut short);
        if via_trait[..] != m.as_flattened()[..] || short[..] != m.as_flattened()[..N + 1] {
            eprintln!("FlatRobot::mass_matrix differs from mass_matrix");
            std::process::exit(3);
        }
        let tau = Bench64dof::proximal_torques(&proximal, tail[0], 0.0);
        let mut line: Vec<String> = Vec::with_capacity(N * N + 3 * N + 2);
        line.extend(m.as_flattened().iter().map(|x| format!("{x:?}")));
        line.extend(
            b.iter()
                .chain(&g)
                .chain(&tip)
                .chain(&tau)
                .map(|x| format!("{x:?}")),
        );
        println!("{}", line.join(" "));
    }
    // The laws, so that they are compiled: rest-to-rest at y1 = 0.
    let y1 = [0.0; 6];
    let at_rest = Bench64dof::motor_torques_first_order(&y1, &[[0.0; 3]; M0]);
    let joints = Bench64dof::joints_from_flat_exact(&[0.0; 5], &[[0.0; 3]; M0]);
    eprintln!(
        "at rest: tau_1 = {:?}, q_64 = {:?}",
        at_rest[0],
        joints[N - 1][0]
    );
}
