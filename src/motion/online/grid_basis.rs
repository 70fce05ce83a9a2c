//! The planned signals on the searches' grids, straight from their Hermite weights.
//!
//! Every segment is its basis weighted by the normalised start derivatives and the end value
//! (`y = e + (a_0 - e) A_0 + sum_(j >= 1) a_j A_j`, [`Segment::new`]), and a probe looks at it
//! at fixed shares of `t_f` only. So each basis function's derivatives at those shares are
//! tabulated once per planner, and a probe's derivatives on its grid are small sums of them,
//! computed for all the grid's times at once (loops over times, which the compiler vectorises),
//! where the polynomial tables ([`super::segment::Table`]) cost a Horner pass per time. The
//! tables remain for the times between the grid's, where the peaks are refined.
//!
//! The grid's times are kept in three sets, so that each set a probe asks for is contiguous:
//! every fourth time of [`GRID`] (the coarse look, a quarter of its intervals), the times
//! between those (with them, the search's grid) and the odd times (with both, the last check's).

use super::CAP;
use super::hermite::Basis;
use super::search::GRID;
use super::segment::Segment;

/// Most `(derivative order, basis function)` columns over the planned signal's and the
/// proximal outputs' bases; a planner whose law and degrees need more evaluates its grids by
/// the polynomial tables (the exact law at degree 11 needs 39).
const COLUMNS: usize = 48;

/// Most derivative orders of the planned signal tabulated.
pub(super) const ORDERS: usize = 6;

/// Most basis functions of one output tabulated (degree 15).
const JCAP: usize = 8;

/// Times in the largest set.
pub(super) const SET: usize = GRID / 2;

/// The sets of the grid's times: `Coarse` are `GRID` times `4m` (`m = 0 ..= GRID / 4`),
/// `Between` `4m + 2`, `Odd` `2m + 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Times {
    Coarse,
    Between,
    Odd,
}

impl Times {
    /// How many times the set holds.
    pub(super) fn len(self) -> usize {
        match self {
            Times::Coarse => GRID / 4 + 1,
            Times::Between => GRID / 4,
            Times::Odd => GRID / 2,
        }
    }

    /// The set's `m`-th time as an index of the grid of `n` intervals (`n` is [`GRID`], half
    /// or a quarter of it; `Odd` only on the first, `Between` not on the last).
    pub(super) fn row(self, m: usize, n: usize) -> usize {
        let on_full = match self {
            Times::Coarse => 4 * m,
            Times::Between => 4 * m + 2,
            Times::Odd => 2 * m + 1,
        };
        on_full * n / GRID
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Where one basis's columns start, and their shape.
#[derive(Clone, Copy, Debug)]
struct Block {
    first: usize,
    /// Derivative orders `0 .. orders`.
    orders: usize,
    /// Basis functions `0 ..= r`.
    r: usize,
}

impl Block {
    /// No block (no table).
    const NONE: Block = Block {
        first: 0,
        orders: 0,
        r: 0,
    };
}

/// The bases' derivatives at the grid's times.
#[derive(Clone, Copy, Debug)]
pub(super) struct GridBasis {
    /// The planned signal's block and the proximal outputs' (`None`: no table).
    blocks: Option<[Block; 2]>,
    /// `table[set][column][m]`.
    table: [[[f64; SET]; COLUMNS]; 3],
}

impl GridBasis {
    /// The table of the planned signal's `basis` for derivatives `0 .. orders` and of the
    /// proximal outputs' `proximal` for `0 ..= 2`; none where that is more than the table
    /// holds.
    pub(super) fn new(basis: &Basis, orders: usize, proximal: &Basis) -> Self {
        let main = Block {
            first: 0,
            orders,
            r: basis.r,
        };
        let prox = Block {
            first: orders * (basis.r + 1),
            orders: 3,
            r: proximal.r,
        };
        let mut g = GridBasis {
            blocks: None,
            table: [[[0.0; SET]; COLUMNS]; 3],
        };
        if orders > ORDERS
            || basis.r >= JCAP
            || proximal.r >= JCAP
            || prox.first + 3 * (proximal.r + 1) > COLUMNS
        {
            return g;
        }
        let mut d = [0.0; CAP];
        for (block, b) in [(main, basis), (prox, proximal)] {
            for j in 0..=b.r {
                let mut unit = [0.0; CAP];
                unit[j] = 1.0;
                let s = Segment::new(b, &unit[..=b.r], 0.0, 1.0);
                for set in [Times::Coarse, Times::Between, Times::Odd] {
                    for m in 0..set.len() {
                        s.eval(set.row(m, GRID) as f64 / GRID as f64, &mut d);
                        for o in 0..block.orders {
                            g.table[set.index()][block.first + o * (b.r + 1) + j][m] = d[o];
                        }
                    }
                }
            }
        }
        g.blocks = Some([main, prox]);
        g
    }

    /// Whether the grids can be evaluated from the table.
    pub(super) fn usable(&self) -> bool {
        self.blocks.is_some()
    }

    /// Output `k`'s weights for each derivative order into `out`, for the segment with
    /// normalised start derivatives `a` (`a[j] = y^(j)(0) t_f^j`) at rest at `e` from `tf`.
    /// In place: a probe sets one each time, and a copy of it costs about what filling it does.
    pub(super) fn scale_into(&self, k: usize, a: &[f64; CAP], e: f64, tf: f64, out: &mut Scaled) {
        let block = self.blocks.map_or(Block::NONE, |b| b[(k > 0) as usize]);
        let inv = 1.0 / tf;
        let mut scale = 1.0;
        for row in out.w.iter_mut().take(block.orders) {
            // y = e + (a_0 - e) A_0 + sum_(j >= 1) a_j A_j; derivative o in s: t_f^-o.
            for (j, wj) in row.iter_mut().enumerate().take(block.r + 1) {
                *wj = scale * if j == 0 { a[0] - e } else { a[j] };
            }
            scale *= inv;
        }
        out.e = e;
        out.block = block;
    }

    /// Derivatives `0 .. orders` of the segment `s` at the `C` times of `set` from `m0`
    /// into `out[o][q]`, time `m0 + q` (past the set's last, values to be ignored; the rows
    /// from `orders` on are left as they are, and orders beyond `out` are not computed).
    #[inline(always)]
    pub(super) fn chunk<const C: usize>(
        &self,
        s: &Scaled,
        set: Times,
        m0: usize,
        out: &mut [[f64; C]],
    ) {
        let b = s.block;
        let table = &self.table[set.index()];
        for o in 0..b.orders.min(out.len()) {
            let mut y = [if o == 0 { s.e } else { 0.0 }; C];
            let first = b.first + o * (b.r + 1);
            for (col, w) in table[first..=first + b.r].iter().zip(&s.w[o]) {
                let Ok(c) = <&[f64; C]>::try_from(&col[m0..m0 + C]) else {
                    continue;
                };
                for q in 0..C {
                    y[q] += w * c[q];
                }
            }
            out[o] = y;
        }
    }
}

/// One output's segment ready for [`GridBasis::chunk`]: its weights for each derivative order.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scaled {
    /// `w[o][j]`: basis function `j`'s weight in derivative `o`.
    w: [[f64; JCAP]; ORDERS],
    /// The end value.
    e: f64,
    block: Block,
}

impl Scaled {
    /// Zeros, to be set by [`GridBasis::scale_into`].
    pub(super) const ZERO: Scaled = Scaled {
        w: [[0.0; JCAP]; ORDERS],
        e: 0.0,
        block: Block::NONE,
    };
}

#[cfg(test)]
mod tests {
    use super::super::search::DECIDE_GRID;
    use super::*;

    /// The tabulated sums are the segment's own derivatives at the grid's times, for the
    /// planned signal's basis and the proximal one, in every set.
    #[test]
    fn a_segment_on_the_grid_is_its_basis_weighted() {
        let (basis, prox) = (Basis::new(5), Basis::new(2));
        let g = GridBasis::new(&basis, 5, &prox);
        assert!(g.usable());
        let tf = 0.7;
        for (k, b, phys) in [
            (0, &basis, &[0.3, -2.0, 15.0, 40.0, -300.0, 1000.0][..]),
            (1, &prox, &[-0.4, 1.5, -6.0][..]),
        ] {
            let mut a = [0.0; CAP];
            for (j, p) in phys.iter().enumerate() {
                a[j] = p * libm::pow(tf, j as f64);
            }
            let e = 1.1;
            let s = Segment::new(b, &a[..=b.r], e, tf);
            let orders = if k == 0 { 5 } else { 3 };
            let mut sc = Scaled::ZERO;
            g.scale_into(k, &a, e, tf, &mut sc);
            for set in [Times::Coarse, Times::Between, Times::Odd] {
                let mut out = [[0.0; SET]; ORDERS];
                for m0 in (0..set.len()).step_by(4) {
                    let mut c = [[0.0; 4]; ORDERS];
                    g.chunk::<4>(&sc, set, m0, &mut c);
                    for o in 0..orders {
                        for q in 0..4 {
                            if m0 + q < set.len() {
                                out[o][m0 + q] = c[o][q];
                            }
                        }
                    }
                }
                for m in 0..set.len() {
                    let t = tf * set.row(m, GRID) as f64 / GRID as f64;
                    let mut d = [0.0; CAP];
                    s.eval(t, &mut d);
                    for o in 0..orders {
                        let want = d[o];
                        let tol = 1e-12 * (1.0 + want.abs()) * libm::pow(1.0 / tf, o as f64);
                        assert!(
                            (out[o][m] - want).abs() <= tol,
                            "output {k}, order {o}, {set:?} {m}: {} against {want}",
                            out[o][m]
                        );
                    }
                }
            }
        }
        // The grid of half the intervals sees every other time.
        assert_eq!(Times::Between.row(3, DECIDE_GRID), 7);
        assert_eq!(Times::Coarse.row(4, DECIDE_GRID), 8);
    }

    /// A basis too large for the table leaves the grids to the polynomial tables.
    #[test]
    fn a_basis_beyond_the_table_is_not_tabulated() {
        let g = GridBasis::new(&Basis::new(11), 5, &Basis::new(2));
        assert!(!g.usable());
    }
}
