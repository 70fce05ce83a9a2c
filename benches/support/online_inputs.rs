//! Random reachable states and targets for the online planner (`benches/online.rs`,
//! `examples/online_states.rs`): a random walk of the planner itself, so that every state is
//! one that a motion within the limits passes through, with a margin: the walk's motions are
//! planned within [`MARGIN`] of every motor limit and passive range (as Ruckig samples states
//! from which a motion within the limits exists, not states at them).

use flatarm::motion::online::{Online, State};

use flatarm::{FlatRobot, Law, MotorLimit};

/// The share of each limit the walk's motions stay within.
pub const MARGIN: f64 = 0.95;

/// `limits` times [`MARGIN`].
pub fn with_margin<const M: usize>(limits: &[MotorLimit; M]) -> [MotorLimit; M] {
    limits.map(|l| MotorLimit {
        max_torque: l.max_torque.map(|v| v * MARGIN),
        max_speed: l.max_speed.map(|v| v * MARGIN),
    })
}

/// The passive joints' ranges of a robot file (rad; `max_deflection`).
pub fn ranges(path: &str) -> Vec<Option<f64>> {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    flatarm_codegen::model::load(&file, path)
        .expect("the robot file loads")
        .max_deflection
}

/// splitmix64.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A random target: motor joints within half a turn either way, passive joints 0.
pub fn target<const N: usize, const M: usize>(rng: &mut Rng) -> [f64; N] {
    std::array::from_fn(|j| if j < M { rng.range(-3.2, 3.2) } else { 0.0 })
}

/// One input: a state, a target and a motion time for the fixed-time replan.
pub struct Input<const N: usize, const M: usize> {
    /// The state.
    pub state: State<N, M>,
    /// The target.
    pub target: [f64; N],
    /// The fixed time, s.
    pub tf: f64,
}

/// `count` inputs along a random walk: from each state a shortest replan to a random target
/// (every fourth step a shortest stop) within [`MARGIN`] of the limits and of the passive
/// `ranges`, the next state that plan at a random time. A step that fails, or a state with a
/// spring beyond one turn, restarts the walk at rest.
pub fn walk<R: FlatRobot, const N: usize, const M: usize>(
    robot: &R,
    limits: &[MotorLimit; M],
    ranges: &[Option<f64>],
    count: usize,
    seed: u64,
) -> Vec<Input<N, M>> {
    let mut rng = Rng(seed);
    let mut walker = Online::<_, N, M>::new(robot, Law::Exact, 11, 5).unwrap();
    let margined: Vec<Option<f64>> = ranges.iter().map(|r| r.map(|v| v * MARGIN)).collect();
    walker.set_max_deflection(&margined).unwrap();
    let limits = with_margin(limits);
    let mut state = State::<N, M>::rest([0.0; N], [0.0; M]);
    let mut out = Vec::with_capacity(count);
    let mut step = 0usize;
    while out.len() < count {
        step += 1;
        let ok = if step.is_multiple_of(4) {
            walker.stop(&state, &limits).is_ok()
        } else {
            walker
                .replan_min_time(&state, &target::<N, M>(&mut rng), &limits)
                .is_ok()
        };
        if !ok {
            state = State::rest([0.0; N], [0.0; M]);
            continue;
        }
        let t = rng.range(0.0, walker.duration());
        state = walker.sample(t).unwrap().state();
        // Without ranges a shortest motion can wind a spring beyond one turn: outside the
        // model, not a state to time.
        if state.q[M..]
            .iter()
            .any(|q| q.abs() > flatarm::motion::online::MAX_DEFLECTION)
        {
            state = State::rest([0.0; N], [0.0; M]);
            continue;
        }
        out.push(Input {
            state,
            target: target::<N, M>(&mut rng),
            tf: rng.range(0.3, 2.0),
        });
    }
    out
}
