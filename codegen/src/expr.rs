//! The expression graph the derivation works on: hash-consed nodes (so equal subexpressions are
//! one node), constant folding and like-term collection on construction, and a compiled tape
//! that evaluates any set of outputs at run time.
//!
//! Nodes are stored in creation order, which is a topological order: a node's operands always
//! have smaller ids.

use std::collections::HashMap;

/// A node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub(crate) u32);

impl Id {
    /// Position of the node in the graph.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a node computes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A literal (stored as bits so nodes can be hashed; never NaN, never -0.0).
    Const(u64),
    /// A named constant of the robot (`J_1`, `H_1_2`, `K_4`, ...): index into the symbol table.
    Sym(u32),
    /// An input variable (`q2`, `qd1`, `y1_4`, ...): index into the variable table.
    Var(u32),
    /// Sum of at least two terms (at most one of them a `Const` when built by [`Graph::add`]).
    Add(Vec<Id>),
    /// Product of at least two factors, at most one of them a `Const`.
    Mul(Vec<Id>),
    /// `1 / x`.
    Recip(Id),
    /// `sin(x)`.
    Sin(Id),
    /// `cos(x)`.
    Cos(Id),
}

/// A named constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    /// Rust identifier (SCREAMING_SNAKE_CASE).
    pub name: String,
    /// Its value.
    pub value: f64,
    /// What it is, for doc comments and reports (formula and units).
    pub doc: String,
    /// What the constant stands for, so that a parametric robot can compute it at run time.
    pub role: Role,
}

/// The physical meaning of a named constant (0-based link and passive-joint indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `J_k`: inertia of link k about its joint with the distal mass lumped at its far joint.
    Inertia(usize),
    /// `h_ij = a_i S_j`.
    Coupling(usize, usize),
    /// `S_k`, the static moment of links k..n about joint k.
    StaticMoment(usize),
    /// `g S_k`.
    GravityMoment(usize),
    /// `a_k`.
    Length(usize),
    /// `k_j` of passive joint j.
    Stiffness(usize),
    /// `c_j` of passive joint j.
    Damping(usize),
    /// `F_j`, the kinetic Coulomb friction of passive joint j.
    Coulomb(usize),
    /// Anything else (tests).
    Other,
}

/// An input variable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Var {
    /// Rust identifier.
    pub name: String,
}

/// The graph: nodes, symbols and variables.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    /// Whether a node's value depends on no variable (foldable by the compiler).
    constant: Vec<bool>,
    symbols: Vec<Symbol>,
    vars: Vec<Var>,
    /// Preferred `let` names for some nodes (`tau2`, ...), used by the emitter.
    names: HashMap<Id, String>,
    /// Functions whose symmetric matrix result the emitter writes as one call of
    /// `::flatarm::math::symmetric_fill` (or `_into`) on per-column arrays (by function name).
    fills: Vec<(String, SymmetricFill)>,
    /// The first link of the balanced tail (0-based `m0`), whose sums `J_k + ... + J_n` the
    /// emitter names `I_STAR_k`.
    tail_start: Option<usize>,
}

/// A symmetric `n x n` matrix given by O(n) values, `M_kk = diag_k` and, for `i < k`,
/// `M_ik = M_ki = row1_k - px_i vx_k - py_i vy_k` (the mass matrix through composite inertias):
/// the emitter writes it as `::flatarm::math::symmetric_fill(diag, row1, px, py, vx, vy)`, one
/// loop over the entries instead of `n^2` straight-line expressions (which cost seconds of the
/// optimiser's time at n = 64). The function's outputs stay the entries, for the run-time tape.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SymmetricFill {
    /// `M_kk`.
    pub diag: Vec<Id>,
    /// `M_1k`.
    pub row1: Vec<Id>,
    /// `px_i`, `py_i`.
    pub px: Vec<Id>,
    /// See `px`.
    pub py: Vec<Id>,
    /// `vx_k`, `vy_k`.
    pub vx: Vec<Id>,
    /// See `vx`.
    pub vy: Vec<Id>,
}

impl SymmetricFill {
    /// Every node the call needs, in argument order.
    pub fn nodes(&self) -> Vec<Id> {
        [
            &self.diag, &self.row1, &self.px, &self.py, &self.vx, &self.vy,
        ]
        .into_iter()
        .flatten()
        .copied()
        .collect()
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// The node behind `id`.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Symbol table.
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// Variable table.
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// Asks the emitter to bind `id` under `name` (it is bound whenever it is used twice).
    pub fn name_hint(&mut self, id: Id, name: &str) {
        self.names.entry(id).or_insert_with(|| name.to_string());
    }

    /// Asks the emitter to write the result of the function `function` as `fill`.
    pub fn set_fill(&mut self, function: &str, fill: SymmetricFill) {
        self.fills.retain(|(f, _)| f != function);
        self.fills.push((function.to_string(), fill));
    }

    /// How the emitter writes the result of `function`, if it was told.
    pub fn fill(&self, function: &str) -> Option<&SymmetricFill> {
        self.fills
            .iter()
            .find(|(f, _)| f == function)
            .map(|(_, fill)| fill)
    }

    /// Tells the emitter that links `m0 ..` (0-based) are the balanced tail, whose inertia sums
    /// it prints as the paper's `I*_k`.
    pub fn set_tail_start(&mut self, m0: usize) {
        self.tail_start = Some(m0);
    }

    /// The first link of the balanced tail, if the derivation said.
    pub fn tail_start(&self) -> Option<usize> {
        self.tail_start
    }

    /// The tail link `k` (0-based, `m0 <= k < n - 1`) when `id` is the sum
    /// `J_k + J_(k+1) + ... + J_n` of the inertia constants, in that order: the paper's `I*_k`.
    pub fn tail_inertia_sum(&self, id: Id) -> Option<usize> {
        let m0 = self.tail_start?;
        let Node::Add(ts) = self.node(id) else {
            return None;
        };
        let links = self
            .symbols
            .iter()
            .filter(|s| matches!(s.role, Role::Inertia(_)))
            .count();
        let first = self.inertia_link(ts[0])?;
        let run = ts
            .iter()
            .enumerate()
            .all(|(i, &t)| self.inertia_link(t) == Some(first + i));
        (run && first >= m0 && first + ts.len() == links).then_some(first)
    }

    /// The link whose `J_k` the node is, if it is one.
    fn inertia_link(&self, id: Id) -> Option<usize> {
        match self.node(id) {
            Node::Sym(s) => match self.symbols[*s as usize].role {
                Role::Inertia(k) => Some(k),
                _ => None,
            },
            _ => None,
        }
    }

    /// The preferred `let` name of a node, if any.
    pub fn hint(&self, id: Id) -> Option<&str> {
        self.names.get(&id).map(String::as_str)
    }

    /// `a + b` kept as one two-term sum (not flattened into the sums that use it), so that a
    /// recursion such as `tau_k = row_k + tau_(k+1)` stays visible and each partial sum is
    /// computed once.
    pub fn chain(&mut self, a: Id, b: Id) -> Id {
        if self.const_value(a) == Some(0.0) {
            return b;
        }
        if self.const_value(b) == Some(0.0) {
            return a;
        }
        self.intern(Node::Add(vec![a, b]))
    }

    /// The sum of `terms` kept as written, zeros left out: not flattened into the sums that use
    /// it nor flattening its terms, so that a term bound once (`m1_5`) stays one term
    /// (`m1_5 - px2 * vx5 - py2 * vy5`).
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        let kept: Vec<Id> = terms
            .iter()
            .copied()
            .filter(|&t| self.const_value(t) != Some(0.0))
            .collect();
        match kept.len() {
            0 => self.zero(),
            1 => kept[0],
            _ => self.intern(Node::Add(kept)),
        }
    }

    /// Whether the node's value depends on no variable.
    pub fn is_constant(&self, id: Id) -> bool {
        self.constant[id.index()]
    }

    /// The literal value of a `Const` node.
    pub fn const_value(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(*b)),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let constant = match &node {
            Node::Const(_) | Node::Sym(_) => true,
            Node::Var(_) => false,
            Node::Add(xs) | Node::Mul(xs) => xs.iter().all(|x| self.constant[x.index()]),
            Node::Recip(x) | Node::Sin(x) | Node::Cos(x) => self.constant[x.index()],
        };
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.constant.push(constant);
        self.index.insert(node, id);
        id
    }

    /// A literal. `-0.0` becomes `0.0`; a non-finite value is a bug in the caller.
    pub fn num(&mut self, x: f64) -> Id {
        debug_assert!(x.is_finite(), "non-finite constant {x}");
        let x = if x == 0.0 { 0.0 } else { x };
        self.intern(Node::Const(x.to_bits()))
    }

    /// `0`.
    pub fn zero(&mut self) -> Id {
        self.num(0.0)
    }

    /// `1`.
    pub fn one(&mut self) -> Id {
        self.num(1.0)
    }

    /// A named constant with its value and meaning.
    pub fn symbol(&mut self, name: &str, value: f64, doc: &str, role: Role) -> Id {
        let i = self.symbols.len() as u32;
        self.symbols.push(Symbol {
            name: name.into(),
            value,
            doc: doc.into(),
            role,
        });
        self.intern(Node::Sym(i))
    }

    /// An input variable.
    pub fn var(&mut self, name: &str) -> Id {
        if let Some(i) = self.vars.iter().position(|v| v.name == name) {
            return self.intern(Node::Var(i as u32));
        }
        let i = self.vars.len() as u32;
        self.vars.push(Var { name: name.into() });
        self.intern(Node::Var(i))
    }

    /// Splits a term into its numeric coefficient and the rest (`None` when it is a pure number).
    fn split_coefficient(&mut self, id: Id) -> (f64, Option<Id>) {
        match self.node(id).clone() {
            Node::Const(b) => (f64::from_bits(b), None),
            Node::Mul(fs) => match self.const_value(fs[0]) {
                Some(c) => {
                    let rest: Vec<Id> = fs[1..].to_vec();
                    let base = if rest.len() == 1 {
                        rest[0]
                    } else {
                        self.intern(Node::Mul(rest))
                    };
                    (c, Some(base))
                }
                None => (1.0, Some(id)),
            },
            _ => (1.0, Some(id)),
        }
    }

    /// Sorting key that puts constant-valued operands first (so that the compiler folds them
    /// when the printed expression is evaluated left to right), then by creation order.
    fn key(&self, id: Id) -> (bool, bool, Id) {
        (
            !matches!(self.node(id), Node::Const(_)),
            !self.is_constant(id),
            id,
        )
    }

    /// A constant sum whose terms share factors, as their product with the sum of what is left
    /// (`J_2 C_2 / K_2 + J_1 C_2 / K_2` = `C_2 / K_2 (J_1 + J_2)`), so that the generated
    /// coefficients show their formula once and a later division by `J_1 + J_2` cancels; `None`
    /// when the terms share nothing. Only constant sums: the run-time expressions keep the shape
    /// of the physics' formulas.
    fn factor_out(&mut self, terms: &[Id]) -> Option<Id> {
        let mut split: Vec<(f64, Vec<Id>)> = Vec::with_capacity(terms.len());
        for &t in terms {
            let (c, base) = self.split_coefficient(t);
            let factors = match base.map(|b| (b, self.node(b).clone())) {
                None => return None, // a pure number shares nothing
                Some((_, Node::Mul(fs))) => fs,
                Some((b, _)) => vec![b],
            };
            split.push((c, factors));
        }
        let mut common: Vec<Id> = split[0].1.clone();
        for (_, fs) in &split[1..] {
            let mut left = fs.clone();
            common.retain(|f| match left.iter().position(|x| x == f) {
                Some(i) => {
                    left.swap_remove(i);
                    true
                }
                None => false,
            });
        }
        if common.is_empty() {
            return None;
        }
        let rest: Vec<Id> = split
            .into_iter()
            .map(|(c, mut fs)| {
                for f in &common {
                    if let Some(i) = fs.iter().position(|x| x == f) {
                        fs.remove(i);
                    }
                }
                let cn = self.num(c);
                fs.push(cn);
                self.mul(&fs)
            })
            .collect();
        let inner = self.add(&rest);
        common.push(inner);
        Some(self.mul(&common))
    }

    /// Sum of `terms`, flattened, with numbers folded and like terms collected.
    pub fn add(&mut self, terms: &[Id]) -> Id {
        let mut flat = Vec::new();
        for &t in terms {
            match self.node(t) {
                Node::Add(ts) => flat.extend(ts.iter().copied()),
                _ => flat.push(t),
            }
        }
        let mut number = 0.0;
        let mut bases: Vec<(Id, f64)> = Vec::new();
        for t in flat {
            let (c, base) = self.split_coefficient(t);
            match base {
                None => number += c,
                Some(b) => match bases.iter_mut().find(|(x, _)| *x == b) {
                    Some((_, acc)) => *acc += c,
                    None => bases.push((b, c)),
                },
            }
        }
        let mut out = Vec::new();
        if number != 0.0 {
            out.push(self.num(number));
        }
        for (b, c) in bases {
            if c != 0.0 {
                let t = if c == 1.0 {
                    b
                } else {
                    let cn = self.num(c);
                    self.mul(&[cn, b])
                };
                out.push(t);
            }
        }
        if out.len() >= 2
            && out.iter().all(|&t| self.is_constant(t))
            && let Some(factored) = self.factor_out(&out)
        {
            return factored;
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => {
                out.sort_by_key(|&x| self.key(x));
                self.intern(Node::Add(out))
            }
        }
    }

    /// Product of `factors`, flattened, with numbers folded; any zero factor gives zero.
    pub fn mul(&mut self, factors: &[Id]) -> Id {
        let mut flat = Vec::new();
        for &f in factors {
            match self.node(f) {
                Node::Mul(fs) => flat.extend(fs.iter().copied()),
                _ => flat.push(f),
            }
        }
        let mut number = 1.0;
        let mut rest = Vec::new();
        for f in flat {
            match self.const_value(f) {
                Some(c) => number *= c,
                None => rest.push(f),
            }
        }
        if number == 0.0 {
            return self.zero();
        }
        // x * (1 / x) = 1: the derivation divides only by validated nonzero quantities
        // (stiffnesses, sums of positive inertias), so the pair cancels.
        let mut i = 0;
        while i < rest.len() {
            let cancel = match self.node(rest[i]) {
                Node::Recip(x) => rest.iter().position(|f| f == x),
                _ => None,
            };
            match cancel {
                Some(j) => {
                    let (hi, lo) = (i.max(j), i.min(j));
                    rest.remove(hi);
                    rest.remove(lo);
                    i = 0;
                }
                None => i += 1,
            }
        }
        if rest.is_empty() {
            return self.num(number);
        }
        if number != 1.0 && rest.len() == 1 {
            // A number times a sum: distribute, so that like terms can meet (`x - (x + y)` = `-y`).
            if let Node::Add(ts) = self.node(rest[0]).clone() {
                let c = self.num(number);
                let scaled: Vec<Id> = ts.iter().map(|&t| self.mul(&[c, t])).collect();
                return self.add(&scaled);
            }
        }
        rest.sort_by_key(|&x| self.key(x));
        if number != 1.0 {
            rest.insert(0, self.num(number));
        }
        if rest.len() == 1 {
            rest[0]
        } else {
            self.intern(Node::Mul(rest))
        }
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        let m1 = self.num(-1.0);
        self.mul(&[m1, a])
    }

    /// `1 / a`. Callers guarantee that `a` cannot be zero (a validated positive parameter).
    pub fn recip(&mut self, a: Id) -> Id {
        if let Some(c) = self.const_value(a) {
            return self.num(1.0 / c);
        }
        match self.node(a).clone() {
            Node::Recip(x) => x,
            _ => self.intern(Node::Recip(a)),
        }
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let r = self.recip(b);
        self.mul(&[a, r])
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: Id) -> Id {
        match self.const_value(a) {
            Some(c) => self.num(c.sin()),
            None => self.intern(Node::Sin(a)),
        }
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: Id) -> Id {
        match self.const_value(a) {
            Some(c) => self.num(c.cos()),
            None => self.intern(Node::Cos(a)),
        }
    }

    /// The ids reachable from `roots`, in topological (creation) order.
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.operands(id));
        }
        (0..self.nodes.len())
            .filter(|&i| seen[i])
            .map(|i| Id(i as u32))
            .collect()
    }

    /// The operands of a node.
    pub fn operands(&self, id: Id) -> Vec<Id> {
        match self.node(id) {
            Node::Const(_) | Node::Sym(_) | Node::Var(_) => Vec::new(),
            Node::Add(xs) | Node::Mul(xs) => xs.clone(),
            Node::Recip(x) | Node::Sin(x) | Node::Cos(x) => vec![*x],
        }
    }

    /// Evaluates one node with the given variable values (symbols take their stored values).
    /// For repeated evaluation, compile a [`Tape`].
    pub fn eval(&self, id: Id, vars: &[f64]) -> f64 {
        Tape::compile(self, &[id]).eval_one(self, vars)
    }
}

#[derive(Clone, Debug)]
enum Op {
    Load(f64),
    Var(usize),
    Add(Vec<usize>),
    Mul(Vec<usize>),
    Recip(usize),
    Sin(usize),
    Cos(usize),
}

/// A compiled list of operations that evaluates chosen outputs of a [`Graph`]: the run-time twin
/// of the generated straight-line code.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<usize>,
}

impl Tape {
    /// Compiles the nodes that `outputs` need. Symbols are loaded with their current values.
    pub fn compile(graph: &Graph, outputs: &[Id]) -> Tape {
        let order = graph.reachable(outputs);
        let mut slot = HashMap::with_capacity(order.len());
        let mut ops = Vec::with_capacity(order.len());
        for id in order {
            let s = |x: &Id| slot[x];
            let op = match graph.node(id) {
                Node::Const(b) => Op::Load(f64::from_bits(*b)),
                Node::Sym(i) => Op::Load(graph.symbols[*i as usize].value),
                Node::Var(i) => Op::Var(*i as usize),
                Node::Add(xs) => Op::Add(xs.iter().map(s).collect()),
                Node::Mul(xs) => Op::Mul(xs.iter().map(s).collect()),
                Node::Recip(x) => Op::Recip(s(x)),
                Node::Sin(x) => Op::Sin(s(x)),
                Node::Cos(x) => Op::Cos(s(x)),
            };
            slot.insert(id, ops.len());
            ops.push(op);
        }
        let outputs = outputs.iter().map(|x| slot[x]).collect();
        Tape { ops, outputs }
    }

    /// Number of operations.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the tape is empty.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Evaluates the outputs into `out` (as many as fit), using `scratch` as working memory.
    /// Variables missing from `vars` read as 0.
    pub fn eval(&self, vars: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.reserve(self.ops.len());
        for op in &self.ops {
            let v = match op {
                Op::Load(c) => *c,
                Op::Var(i) => vars.get(*i).copied().unwrap_or(0.0),
                Op::Add(xs) => xs.iter().map(|&i| scratch[i]).sum(),
                Op::Mul(xs) => xs.iter().fold(1.0, |acc, &i| acc * scratch[i]),
                Op::Recip(x) => 1.0 / scratch[*x],
                Op::Sin(x) => scratch[*x].sin(),
                Op::Cos(x) => scratch[*x].cos(),
            };
            scratch.push(v);
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[s];
        }
    }

    fn eval_one(&self, _graph: &Graph, vars: &[f64]) -> f64 {
        let mut scratch = Vec::new();
        let mut out = [0.0];
        self.eval(vars, &mut scratch, &mut out);
        out[0]
    }
}

/// The graph as an algebra, so that `flatarm-core`'s derivations run on expressions: every
/// operation builds (or finds) a node, with the graph's folding and collection.
impl flatarm_core::algebra::Algebra for Graph {
    type E = Id;

    fn num(&mut self, x: f64) -> Id {
        Graph::num(self, x)
    }
    fn add(&mut self, a: Id, b: Id) -> Id {
        Graph::add(self, &[a, b])
    }
    fn mul(&mut self, a: Id, b: Id) -> Id {
        Graph::mul(self, &[a, b])
    }
    fn recip(&mut self, a: Id) -> Id {
        Graph::recip(self, a)
    }
    fn is_zero(&self, a: Id) -> bool {
        self.const_value(a) == Some(0.0)
    }
    fn neg(&mut self, a: Id) -> Id {
        Graph::neg(self, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_subexpressions_are_one_node() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let a = g.add(&[x, y]);
        let b = g.add(&[y, x]);
        assert_eq!(a, b);
        let sa = g.sin(a);
        let sb = g.sin(b);
        assert_eq!(sa, sb);
    }

    #[test]
    fn folding_and_like_terms() {
        let mut g = Graph::new();
        let x = g.var("x");
        let two = g.num(2.0);
        let three = g.num(3.0);
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.add(&[x, zero]), x);
        assert_eq!(g.mul(&[x, one]), x);
        assert_eq!(g.mul(&[x, zero]), zero);
        let x2 = g.mul(&[two, x]);
        let x3 = g.mul(&[three, x]);
        let sum = g.add(&[x2, x3, x]);
        let six = g.num(6.0);
        assert_eq!(sum, g.mul(&[six, x]));
        let nx = g.neg(x);
        assert_eq!(g.add(&[x, nx]), zero);
        let five = g.num(5.0);
        assert_eq!(g.add(&[two, three]), five);
    }

    /// The exact law's `(J_2 C_2 / K_2 + J_1 C_2 / K_2) / (J_1 + J_2)` is `C_2 / K_2`, node for
    /// node, and keeps its value; a sum of run-time terms keeps its shape.
    #[test]
    fn constant_sums_factor_and_cancel() {
        let mut g = Graph::new();
        let (j1v, j2v, cv, kv) = (8.6e-3, 5.2e-4, 1.87e-5, 2.6e-3);
        let j1 = g.symbol("J_1", j1v, "", Role::Other);
        let j2 = g.symbol("J_2", j2v, "", Role::Other);
        let c = g.symbol("C_2", cv, "", Role::Other);
        let k = g.symbol("K_2", kv, "", Role::Other);
        let rk = g.recip(k);
        let (a, b) = (g.mul(&[j2, c, rk]), g.mul(&[j1, c, rk]));
        let sum = g.add(&[a, b]);
        let total = g.add(&[j1, j2]);
        let rt = g.recip(total);
        let coefficient = g.mul(&[sum, rt]);
        assert_eq!(coefficient, g.mul(&[c, rk]));
        let direct = (j2v * cv / kv + j1v * cv / kv) / (j1v + j2v);
        let got = g.eval(coefficient, &[]);
        assert!(
            (got - direct).abs() <= 4.0 * f64::EPSILON * direct,
            "{got} vs {direct}"
        );
        // Two terms with a common factor and a coefficient: 2 J_1 C_2 + 3 J_2 C_2 = C_2 (2 J_1 + 3 J_2).
        let (two, three) = (g.num(2.0), g.num(3.0));
        let (p, q) = (g.mul(&[two, j1, c]), g.mul(&[three, j2, c]));
        let f = g.add(&[p, q]);
        let (p1, q1) = (g.mul(&[two, j1]), g.mul(&[three, j2]));
        let inner = g.add(&[p1, q1]);
        assert_eq!(f, g.mul(&[c, inner]));
        // x J_1 + x J_2 with a variable x stays a sum of two products.
        let x = g.var("x");
        let (u, v) = (g.mul(&[x, j1]), g.mul(&[x, j2]));
        let run_time = g.add(&[u, v]);
        assert!(matches!(g.node(run_time), Node::Add(ts) if ts.len() == 2));
    }

    #[test]
    fn tape_matches_direct_arithmetic() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let k = g.symbol("K", 2.5, "a constant", Role::Other);
        let s = g.sin(x);
        let c = g.cos(y);
        let p = g.mul(&[k, s, c]);
        let r = g.recip(y);
        let e = g.add(&[p, r, x]);
        let (xv, yv) = (0.3_f64, -1.7_f64);
        let want = 2.5 * xv.sin() * yv.cos() + 1.0 / yv + xv;
        let got = g.eval(e, &[xv, yv]);
        assert!(
            (got - want).abs() <= 1e-15 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }

    #[test]
    fn constant_operands_come_first() {
        let mut g = Graph::new();
        let x = g.var("x");
        let k = g.symbol("K", 2.0, "", Role::Other);
        let j = g.symbol("J", 3.0, "", Role::Other);
        let e = g.add(&[x, k, j]);
        match g.node(e) {
            Node::Add(ts) => {
                assert!(g.is_constant(ts[0]) && g.is_constant(ts[1]) && !g.is_constant(ts[2]));
            }
            other => panic!("expected a sum, got {other:?}"),
        }
    }
}
