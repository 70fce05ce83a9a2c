//! The generated dynamics against the paper's own closed forms: the 4-DOF mass matrix and
//! Coriolis terms of its appendix (eqs. 37 to 43), the 2-DOF torque of eq. 27 and the natural
//! frequency of eq. 19 (measured: 1.4 Hz). Each formula is typed in here from the paper, in the
//! paper's parametrisation, not taken from the generator.

mod common;
use common::{Rng, rel};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/2dof_vertical.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
}
use robots::{Paper2dof, Paper4dof};

/// The appendix's parameters: link masses without counterweights, barycentric inertias,
/// lengths, centre-of-mass and counterweight distances. The counterweight masses m_c3, m_c4 do
/// not appear: the appendix eliminates them through the balance conditions.
struct Appendix {
    m: [f64; 4],
    i: [f64; 4],
    a: [f64; 4],
    ag: [f64; 4],
    ac3: f64,
    ac4: f64,
}

impl Appendix {
    /// The 7-term bracket shared by the cos(q2) terms of eqs. 37-38 and by eqs. 42-43, over
    /// `a_c3 a_c4`: it equals `a_1 S_2`.
    fn coupling(&self) -> f64 {
        let [_, m2, m3, m4] = self.m;
        let [a1, a2, a3, _] = self.a;
        let [_, ag2, ag3, ag4] = self.ag;
        let (ac3, ac4) = (self.ac3, self.ac4);
        (a1 * a2 * a3 * ac4 * m4
            + a1 * a2 * a3 * ag4 * m4
            + a1 * a2 * ac3 * ac4 * m3
            + a1 * a2 * ac3 * ac4 * m4
            + a1 * a2 * ac4 * ag3 * m3
            + a1 * a2 * ac3 * ag4 * m4
            + a1 * ac3 * ac4 * ag2 * m2)
            / (ac3 * ac4)
    }

    /// Eqs. 37 to 41 (eq. 40 with its misprint `(a_g3^2 m_3 + a_c3 a_g3) m_3` read as
    /// `(a_g3^2 + a_c3 a_g3) m_3`, which is what dimensional analysis and J_3 give).
    fn mass_matrix(&self, q2: f64) -> [[f64; 4]; 4] {
        let [m1, m2, m3, m4] = self.m;
        let [i1, i2, i3, i4] = self.i;
        let [a1, a2, a3, _] = self.a;
        let [ag1, ag2, ag3, ag4] = self.ag;
        let (ac3, ac4) = (self.ac3, self.ac4);
        let sq = |x: f64| x * x;
        let i11 = i1
            + i2
            + i3
            + i4
            + (sq(a1) * a3 / ac3
                + sq(a2) * a3 / ac3
                + sq(a1) * a3 * ag4 / (ac3 * ac4)
                + sq(a2) * a3 * ag4 / (ac3 * ac4)
                + sq(a1)
                + sq(a2)
                + sq(a3)
                + a3 * ac3
                + sq(a1) * ag4 / ac4
                + sq(a2) * ag4 / ac4
                + sq(a3) * ag4 / ac4
                + a3 * ac3 * ag4 / ac4
                + sq(ag4)
                + ac4 * ag4)
                * m4
            + (sq(a1)
                + sq(a2)
                + sq(a1) * ag3 / ac3
                + sq(a2) * ag3 / ac3
                + sq(ag3)
                + sq(ac3) * ag3 / ac3)
                * m3
            + (sq(a1) + sq(ag2)) * m2
            + sq(ag1) * m1
            + 2.0 * q2.cos() * self.coupling();
        let i22 = i2
            + i3
            + i4
            + (sq(a2)
                + sq(a3)
                + sq(ag4)
                + a3 * ac3
                + ac4 * ag4
                + sq(a2) * a3 / ac3
                + sq(a2) * ag4 / ac4
                + sq(a3) * ag4 / ac4
                + a3 * ac3 * ag4 / ac4
                + sq(a2) * a3 * ag4 / (ac3 * ac4))
                * m4
            + (sq(a2) + sq(ag3) + ac3 * ag3 + sq(a2) * ag3 / ac3) * m3
            + sq(ag2) * m2;
        let i12 = i22 + q2.cos() * self.coupling();
        let i3s = i3
            + i4
            + (sq(a3) + sq(a3) * ag4 / ac4 + sq(ag4) + ac4 * ag4 + a3 * ac3 + a3 * ac3 * ag4 / ac4)
                * m4
            + (sq(ag3) + ac3 * ag3) * m3;
        let i4s = sq(ag4) * m4 + ac4 * ag4 * m4 + i4;
        [
            [i11, i12, i3s, i4s],
            [i12, i22, i3s, i4s],
            [i3s, i3s, i3s, i4s],
            [i4s, i4s, i4s, i4s],
        ]
    }

    /// Eq. 42 as printed.
    fn b1(&self, q2: f64, qd1: f64, qd2: f64) -> f64 {
        -q2.sin() * (2.0 * qd1 + qd2) * qd2 * self.coupling()
    }

    /// Eq. 43 as printed.
    fn b2_printed(&self, q2: f64, qd1: f64) -> f64 {
        -q2.sin() * qd1 * qd1 * self.coupling()
    }

    /// The YAML of the same design, with the counterweights that the balance conditions give.
    fn yaml(&self) -> String {
        let [m1, m2, m3, m4] = self.m;
        let [i1, i2, i3, i4] = self.i;
        let [a1, a2, a3, a4] = self.a;
        let [ag1, ag2, ag3, ag4] = self.ag;
        let mc4 = m4 * ag4 / self.ac4;
        let mc3 = (m3 * ag3 + (m4 + mc4) * a3) / self.ac3;
        format!(
            "name: appendix\nplane: horizontal\nlinks:\n\
             - {{ mass: {m1:e}, inertia: {i1:e}, length: {a1:e}, com: {ag1:e} }}\n\
             - {{ mass: {m2:e}, inertia: {i2:e}, length: {a2:e}, com: {ag2:e} }}\n\
             - {{ mass: {m3:e}, inertia: {i3:e}, length: {a3:e}, com: {ag3:e}, counterweight: {{ mass: {mc3:e}, distance: {:e} }} }}\n\
             - {{ mass: {m4:e}, inertia: {i4:e}, length: {a4:e}, com: {ag4:e}, counterweight: {{ mass: {mc4:e}, distance: {:e} }} }}\n\
             passive_joints:\n- {{ joint: 4, stiffness: 2.6e-3, damping: 1.87e-5 }}\n",
            self.ac3, self.ac4
        )
    }
}

/// robots/4dof.yaml in the appendix's terms (link 4 balanced with a_G4 = 0, so m_c4 = 0 and the
/// value of a_c4 does not matter).
fn paper_4dof() -> Appendix {
    Appendix {
        m: [2.8e-2, 2.8e-2, 2.8e-2, 1.74e-2],
        i: [3.9e-5, 3.9e-5, 4.5e-5, 3.5e-5],
        a: [0.13, 0.13, 0.13, 0.08],
        ag: [7.1e-2, 7.1e-2, 7.1e-2, 0.0],
        ac3: 1e-2,
        ac4: 0.08,
    }
}

/// A design that exercises every term of the appendix: link 4's centre of mass off its joint,
/// balanced by its own counterweight.
fn offset_4dof() -> Appendix {
    Appendix {
        m: [3.1e-2, 2.2e-2, 2.6e-2, 8.7e-3],
        i: [3.9e-5, 3.3e-5, 4.5e-5, 2.1e-5],
        a: [0.14, 0.12, 0.11, 0.08],
        ag: [6.8e-2, 5.9e-2, 5.1e-2, 2.0e-2],
        ac3: 1.5e-2,
        ac4: 1.2e-2,
    }
}

#[test]
fn mass_matrix_of_robots_4dof_matches_appendix_eqs_37_to_41() {
    let paper = paper_4dof();
    let mut rng = Rng::new(11);
    for _ in 0..500 {
        let q: [f64; 4] = rng.array(-std::f64::consts::PI, std::f64::consts::PI);
        let got = Paper4dof::mass_matrix(&q);
        let want = paper.mass_matrix(q[1]);
        for r in 0..4 {
            for c in 0..4 {
                let e = rel(got[r][c], want[r][c], 1e-6);
                assert!(
                    e < 1e-12,
                    "M[{r}][{c}] at q = {q:?}: generated {} vs appendix {} ({e:e})",
                    got[r][c],
                    want[r][c]
                );
            }
        }
    }
}

#[test]
fn mass_matrix_of_an_offset_design_matches_every_appendix_term() {
    let paper = offset_4dof();
    let model = flatarm_codegen::from_yaml(&paper.yaml(), "appendix.yaml")
        .unwrap_or_else(|e| panic!("{e}"));
    let f = model.function("mass_matrix").expect("derived");
    let tape = flatarm_codegen::expr::Tape::compile(&model.graph, &f.outputs);
    let q_index: Vec<usize> = f.args[0]
        .vars
        .iter()
        .map(|v| match model.graph.node(*v) {
            flatarm_codegen::expr::Node::Var(i) => *i as usize,
            _ => unreachable!("arguments are variables"),
        })
        .collect();
    let mut rng = Rng::new(12);
    let mut scratch = Vec::new();
    for _ in 0..200 {
        let q: [f64; 4] = rng.array(-3.0, 3.0);
        let mut vars = vec![0.0; model.graph.vars().len()];
        for (k, &i) in q_index.iter().enumerate() {
            vars[i] = q[k];
        }
        let mut got = [0.0; 16];
        tape.eval(&vars, &mut scratch, &mut got);
        let want = paper.mass_matrix(q[1]);
        for r in 0..4 {
            for c in 0..4 {
                let e = rel(got[r * 4 + c], want[r][c], 1e-6);
                assert!(
                    e < 1e-12,
                    "M[{r}][{c}]: derived {} vs appendix {} ({e:e})",
                    got[r * 4 + c],
                    want[r][c]
                );
            }
        }
    }
}

#[test]
fn coriolis_matches_eq_42_and_eq_43_has_its_sign_misprinted() {
    // Eq. 42 is right as printed. Eq. 43 as printed has the wrong sign: the standard two-link
    // result (and the numeric Newton-Euler reference in tests/dynamics.rs) gives
    // b_2 = +a_1 S_2 sin(q_2) qd_1^2, the centrifugal push of link 1's rotation on link 2.
    let paper = paper_4dof();
    let mut rng = Rng::new(13);
    for _ in 0..500 {
        let q: [f64; 4] = rng.array(-3.0, 3.0);
        let qd: [f64; 4] = rng.array(-6.0, 6.0);
        let b = Paper4dof::coriolis(&q, &qd);
        let scale = 1e-4;
        assert!(
            rel(b[0], paper.b1(q[1], qd[0], qd[1]), scale) < 1e-12,
            "b1 vs eq. 42"
        );
        assert!(
            rel(b[1], -paper.b2_printed(q[1], qd[0]), scale) < 1e-12,
            "b2 vs minus eq. 43"
        );
        assert_eq!(b[2], 0.0, "the balanced tail has no Coriolis terms");
        assert_eq!(b[3], 0.0, "the balanced tail has no Coriolis terms");
    }
}

/// The paper's I*_1, I*_2 for the 2-DOF (section 4, below eq. 26), from Table I with link 2 the
/// balanced assembly of robots/2dof.yaml (m_2 = 17.4 g, a_G2 = 0, no separate counterweight).
fn paper_2dof_inertias() -> (f64, f64) {
    let (ig1, m1, ag1, a1) = (4.5e-5, 2.55e-2, 7.1e-2, 0.13);
    let (ig2, m2, ag2, mc2, ac2) = (3.5e-5, 1.74e-2, 0.0, 0.0, 0.0);
    let i2 = ig2 + m2 * ag2 * ag2 + mc2 * ac2 * ac2;
    let i1 = ig1 + m1 * ag1 * ag1 + (m2 + mc2) * a1 * a1 + i2;
    (i1, i2)
}

#[test]
fn two_dof_natural_frequency_is_the_measured_1_4_hz() {
    let (i1, i2) = paper_2dof_inertias();
    let k2 = 2.6e-3;
    let eq19 = (k2 * i1 / (i2 * (i1 - i2))).sqrt();
    assert!(rel(Paper2dof::NATURAL_FREQUENCY, eq19, 0.0) < 1e-14);
    let hz = Paper2dof::NATURAL_FREQUENCY / std::f64::consts::TAU;
    assert!(
        (1.38..1.46).contains(&hz),
        "2-DOF natural frequency {hz} Hz, measured 1.4 Hz"
    );
    assert_eq!(
        Paper2dof::TAIL_INERTIAS,
        [Paper2dof::J_1 + Paper2dof::J_2, Paper2dof::J_2]
    );
    assert!(
        rel(Paper2dof::TAIL_INERTIAS[0], i1, 0.0) < 1e-14
            && rel(Paper2dof::TAIL_INERTIAS[1], i2, 0.0) < 1e-14
    );
}

#[test]
fn two_dof_torques_are_eq_27_and_eq_28() {
    let (i1, i2) = paper_2dof_inertias();
    let (k2, c2) = (2.6e-3, 1.87e-5);
    let mut rng = Rng::new(14);
    for _ in 0..500 {
        let y: [f64; 6] = rng.array(-50.0, 50.0);
        let eq27 = i1 * y[2] + i2 * (i1 - i2) / k2 * y[4];
        let eq28 = eq27 - c2 * i2 * (i1 - i2) / (k2 * k2) * y[5];
        let t0 = Paper2dof::motor_torques_frictionless(&[y[0], y[1], y[2], y[3], y[4]], &[]);
        let t1 = Paper2dof::motor_torques_first_order(&y, &[]);
        assert!(
            rel(t0[0], eq27, 1e-6) < 1e-12,
            "eq. 27: {} vs {eq27}",
            t0[0]
        );
        assert!(
            rel(t1[0], eq28, 1e-6) < 1e-12,
            "eq. 28: {} vs {eq28}",
            t1[0]
        );
    }
}

#[test]
fn four_dof_motor_three_torques_are_eq_34_and_eq_35() {
    let (i3, i4) = (Paper4dof::TAIL_INERTIAS[0], Paper4dof::TAIL_INERTIAS[1]);
    let paper = paper_4dof();
    assert!(
        rel(i3, paper.mass_matrix(0.0)[2][2], 0.0) < 1e-14
            && rel(i4, paper.mass_matrix(0.0)[3][3], 0.0) < 1e-14
    );
    let (k4, c4) = (2.6e-3, 1.87e-5);
    let mut rng = Rng::new(15);
    for _ in 0..500 {
        let y: [f64; 6] = rng.array(-50.0, 50.0);
        let prox: [[f64; 3]; 2] = [rng.array(-3.0, 3.0), rng.array(-3.0, 3.0)];
        let tau3 = i3 * y[2] + i4 * (i3 - i4) / k4 * y[4];
        let tau3_damped = tau3 - c4 * i4 * (i3 - i4) / (k4 * k4) * y[5];
        let t = Paper4dof::motor_torques_frictionless(&[y[0], y[1], y[2], y[3], y[4]], &prox);
        let td = Paper4dof::motor_torques_first_order(&y, &prox);
        assert!(rel(t[2], tau3, 1e-6) < 1e-12);
        assert!(rel(td[2], tau3_damped, 1e-6) < 1e-12);
        // eq. 34's recursion for tau_2 and tau_1, with the appendix's I*_ij and the corrected b_2.
        let [q1, qd1, qdd1] = prox[0];
        let [q2, qd2, qdd2] = prox[1];
        let _ = q1;
        let m = paper.mass_matrix(q2);
        let b1 = paper.b1(q2, qd1, qd2);
        let b2 = -paper.b2_printed(q2, qd1);
        let tau2 = (m[1][0] - i3) * qdd1 + (m[1][1] - i3) * qdd2 + b2 + tau3;
        let tau1 = (m[0][0] - m[1][0]) * qdd1 + (m[0][1] - m[1][1]) * qdd2 + (b1 - b2) + tau2;
        assert!(
            rel(t[1], tau2, 1e-6) < 1e-11,
            "tau2 {} vs eq. 34 {tau2}",
            t[1]
        );
        assert!(
            rel(t[0], tau1, 1e-6) < 1e-11,
            "tau1 {} vs eq. 34 {tau1}",
            t[0]
        );
    }
}

#[test]
fn vertical_two_dof_adds_the_gravity_of_link_1() {
    // docs/physics.md, "Balance (flatness)": with one motor, link 1 need not be balanced; in a
    // vertical plane its static moment adds g S_1 cos(th_1) to eq. 27, with th_1 = y1 - q_2 and q_2
    // = -(I*_2 / k_2) y1''.
    use robots::Paper2dofVertical as V;
    let (i1, i2) = paper_2dof_inertias();
    let k2 = 2.6e-3;
    let s1 = 2.55e-2 * 7.1e-2 + 1.74e-2 * 0.13; // m_1 a_G1 + D_1 a_1
    let mut rng = Rng::new(16);
    for _ in 0..500 {
        let y: [f64; 5] = rng.array(-20.0, 20.0);
        let th1 = y[0] + i2 / k2 * y[2];
        let want = i1 * y[2] + i2 * (i1 - i2) / k2 * y[4] + 9.81 * s1 * th1.cos();
        let got = V::motor_torques_frictionless(&y, &[])[0];
        assert!(rel(got, want, 1e-3) < 1e-12, "{got} vs {want}");
        let q = V::joints_from_flat_frictionless(&y, &[]);
        assert!(rel(q[0][0], th1, 1.0) < 1e-13, "q1 = th_1");
    }
}
