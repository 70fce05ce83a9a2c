//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// A small deterministic generator (splitmix64) so that "random" states are reproducible.
pub struct Rng(u64);

impl Rng {
    /// A generator with a fixed seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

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

    /// An array of values uniform in [lo, hi).
    pub fn array<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        std::array::from_fn(|_| self.range(lo, hi))
    }
}

/// Relative difference with a floor on the scale, so that values near zero compare absolutely
/// against `scale`.
pub fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(scale)
}

/// The workspace root.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A random balanced arm: n links, p passive joints at the end, the tail links balanced by
/// counterweights (or by a centred last link), parameters over a decade or two; the passive
/// joints' damping is `damping_scale` times a value in 1e-6..1e-4 N m s/rad.
pub fn random_arm(rng: &mut Rng, n: usize, p: usize, vertical: bool, damping_scale: f64) -> String {
    let m0 = n - p; // 1-based last motor joint
    let mut links = Vec::new();
    // Build from the tip so that each balancing counterweight knows the distal mass.
    let mut distal = 0.0;
    for k in (1..=n).rev() {
        let mass = 10f64.powf(rng.range(-2.5, -0.5));
        let length = rng.range(0.05, 0.4);
        let inertia = mass * length * length * rng.range(0.01, 0.2);
        let needs_balance = k >= m0 && k >= 2;
        let (com, cw) = if k == n && needs_balance {
            (0.0, None)
        } else {
            let com = length * rng.range(0.2, 0.6);
            if needs_balance {
                let d = length * rng.range(0.05, 0.3);
                (com, Some(((mass * com + distal * length) / d, d)))
            } else {
                (com, None)
            }
        };
        let cw_text = cw
            .map(|(m, d)| format!(", counterweight: {{ mass: {m:e}, distance: {d:e} }}"))
            .unwrap_or_default();
        links.push(format!("  - {{ mass: {mass:e}, inertia: {inertia:e}, length: {length:e}, com: {com:e}{cw_text} }}"));
        distal += mass + cw.map_or(0.0, |c| c.0);
    }
    links.reverse();
    let passive: Vec<String> = (m0 + 1..=n)
        .map(|j| {
            format!(
                "  - {{ joint: {j}, stiffness: {:e}, damping: {:e} }}",
                10f64.powf(rng.range(-3.0, -1.0)),
                damping_scale * 10f64.powf(rng.range(-6.0, -4.0))
            )
        })
        .collect();
    format!(
        "name: random_arm\nplane: {}\nlinks:\n{}\npassive_joints:\n{}\n",
        if vertical { "vertical" } else { "horizontal" },
        links.join("\n"),
        passive.join("\n")
    )
}
