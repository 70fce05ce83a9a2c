//! Emission: the derived model as Rust items. `printer` turns expressions into token trees,
//! `function` makes each derived function a `fn`, and this module assembles the
//! robot's type, its constants and its `FlatRobot` impl, for a fixed robot (every parameter an
//! associated constant) or a parametric one (run-time parameters checked by `new`).

mod function;
mod printer;

pub use printer::float_lit;

use crate::derive::{Ingredients, Law, Mode, Model};
use flatarm_core::balance::model_static_moment;
use flatarm_core::fmt::Sig;
use printer::{doc_attrs, ident, int, tail_inertia_name};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// What the fixed and the parametric robot share.
struct Parts {
    ty: proc_macro2::Ident,
    /// `n`, `p` and `p + 1` as literals (array lengths).
    n: proc_macro2::Literal,
    p: proc_macro2::Literal,
    p1: proc_macro2::Literal,
    links: Vec<TokenStream>,
    passive: Vec<TokenStream>,
    /// `DOF`, `MOTORS`, `PASSIVE`, `GRAVITY`, `BALANCE_TOLERANCE`, `MOTOR_LIMITS`, `LAWS` and
    /// the laws' derivative counts.
    consts: TokenStream,
    fns: Vec<TokenStream>,
}

fn plural(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("{n} {one}")
    } else {
        format!("{n} {many}")
    }
}

/// `::flatarm::Law::...` for a law.
fn law_path(law: Law) -> TokenStream {
    match law.normalized() {
        Law::Frictionless => quote!(::flatarm::Law::Frictionless),
        Law::FirstOrder => quote!(::flatarm::Law::FirstOrder),
        Law::Order(m) => {
            let m = int(m);
            quote!(::flatarm::Law::Order(#m))
        }
        Law::Exact => quote!(::flatarm::Law::Exact),
        Law::Robust { order, mode } => {
            let order = int(order);
            let mode = match mode {
                Mode::Torque => quote!(::flatarm::Mode::Torque),
                Mode::Position => quote!(::flatarm::Mode::Position),
            };
            quote!(::flatarm::Law::Robust { order: #order, mode: #mode })
        }
        Law::Coulomb => quote!(::flatarm::Law::Coulomb),
        Law::EquivalentViscous => quote!(::flatarm::Law::EquivalentViscous),
    }
}

/// Every law the robot emits, the `coulomb` law (on the planned deflection) last.
fn all_laws(model: &Model) -> impl Iterator<Item = Law> + '_ {
    model.laws().chain(model.coulomb.then_some(Law::Coulomb))
}

/// The description's links and passive joints as `::flatarm::Link` and
/// `::flatarm::PassiveJoint` literals.
fn description(r: &crate::model::Robot) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let links = r
        .links
        .iter()
        .map(|l| {
            let (m, i, len, com, cm, cd) = (
                float_lit(l.mass),
                float_lit(l.inertia),
                float_lit(l.length),
                float_lit(l.com),
                float_lit(l.counterweight_mass),
                float_lit(l.counterweight_distance),
            );
            quote!(::flatarm::Link { mass: #m, inertia: #i, length: #len, com: #com, counterweight_mass: #cm, counterweight_distance: #cd })
        })
        .collect();
    let passive = r
        .passive
        .iter()
        .map(|pj| {
            let (k, c) = (float_lit(pj.stiffness), float_lit(pj.damping));
            let (f, fs) = (float_lit(pj.coulomb), float_lit(pj.stiction));
            quote!(::flatarm::PassiveJoint { stiffness: #k, damping: #c, coulomb: #f, stiction: #fs })
        })
        .collect();
    (links, passive)
}

/// The description's motor limits as `::flatarm::MotorLimit` literals.
fn motor_limits(r: &crate::model::Robot) -> impl Iterator<Item = TokenStream> + '_ {
    let limit = |v: Option<f64>| match v {
        Some(x) => {
            let x = float_lit(x);
            quote!(::core::option::Option::Some(#x))
        }
        None => quote!(::core::option::Option::None),
    };
    r.motor_limits.iter().map(move |l| {
        let (t, s) = (limit(l.max_torque), limit(l.max_speed));
        quote!(::flatarm::MotorLimit { max_torque: #t, max_speed: #s })
    })
}

/// `LAWS` and each law's `<LAW>_DERIVATIVES`.
fn law_consts(model: &Model) -> TokenStream {
    let laws: Vec<TokenStream> = all_laws(model).map(law_path).collect();
    let law_count = int(laws.len());
    let law_derivs = model.tail.iter().map(|t| {
        let c = format_ident!("{}_DERIVATIVES", t.law.suffix().to_string().to_uppercase());
        let d = int(t.derivatives);
        let doc = doc_attrs(&format!(
            "Highest derivative of the planned flat output that the law `{}` needs.",
            t.law
        ));
        quote!(#doc pub const #c: usize = #d;)
    });
    quote! {
        /// The torque laws emitted as straight-line code (`motor_torques_<law>` and
        /// `joints_from_flat_<law>`); others are evaluated by the runtime.
        pub const LAWS: [::flatarm::Law; #law_count] = [#(#laws),*];
        #(#law_derivs)*
    }
}

fn parts(model: &Model) -> Parts {
    let r = &model.robot;
    let (n, p, motors) = (r.dof(), r.passive_count(), r.motors());
    let (links, passive) = description(r);
    let (n_lit, p_lit, motors_lit) = (int(n), int(p), int(motors));
    let grav = float_lit(r.gravity);
    let tol = float_lit(r.tolerance);
    let motor_limits = motor_limits(r);
    let laws = law_consts(model);
    let consts = quote! {
        /// Number of joints `n`.
        pub const DOF: usize = #n_lit;
        /// Number of motors `n - p` (joints `1..=n-p`).
        pub const MOTORS: usize = #motors_lit;
        /// Number of passive joints `p` at the end of the chain.
        pub const PASSIVE: usize = #p_lit;
        /// Gravity along -y, m/s^2 (fixed by the plane of the description).
        pub const GRAVITY: f64 = #grav;
        /// How far (m) a balanced assembly's centre of mass may sit off its joint.
        pub const BALANCE_TOLERANCE: f64 = #tol;
        /// The limits of the motors of joints `1..=n-p` (the description's `motors`; `None`: no
        /// limit): `max_torque` N m, `max_speed` rad/s of the joint.
        pub const MOTOR_LIMITS: [::flatarm::MotorLimit; #motors_lit] = [#(#motor_limits),*];
        #laws
    };
    let g = &model.graph;
    let fns = model
        .functions
        .iter()
        .map(|f| function::function(g, f, n, r.parametric))
        .collect();
    Parts {
        ty: ident(&r.type_name),
        n: int(n),
        p: int(p),
        p1: int(p + 1),
        links,
        passive,
        consts,
        fns,
    }
}

/// How the emitted items call an emitted function: `self.f` in a parametric robot, `Self::f` in
/// a fixed one.
#[derive(Clone, Copy)]
struct Caller {
    parametric: bool,
}

impl Caller {
    fn of(model: &Model) -> Self {
        Caller {
            parametric: model.robot.parametric,
        }
    }

    /// The callee `f` (`self.f` or `Self::f`).
    fn path(self, f: &str) -> TokenStream {
        let f = ident(f);
        if self.parametric {
            quote!(self.#f)
        } else {
            quote!(Self::#f)
        }
    }

    /// `f` called on the receiver `r` of a table closure (`r.f` or `Self::f`).
    fn on(self, f: &str) -> TokenStream {
        let f = ident(f);
        if self.parametric {
            quote!(r.#f)
        } else {
            quote!(Self::#f)
        }
    }

    /// The receiver pattern of a table closure.
    fn receiver(self) -> TokenStream {
        if self.parametric {
            quote!(r)
        } else {
            quote!(_)
        }
    }
}

/// One row of the law table: the law's motor torques, joint states (`None` for the `coulomb`
/// law, on the planned deflection) and flat outputs from a state (`None` for the paper's
/// truncated laws), each on slices.
fn law_row(model: &Model, law: Law, c: Caller) -> TokenStream {
    let path = law_path(law);
    let suffix = law.suffix();
    let r = c.receiver();
    let torques = c.on(&format!("motor_torques_{suffix}"));
    // The same function at each lane in turn, inlined: one call through the table for all.
    let lanes = quote!(|#r, z, p, tau| each_lane(z, p, tau, |z, p| #torques(z, p)));
    let torques = quote!(|#r, z, p, tau| copy_into(tau, &#torques(&array(z), p)));
    let joints = if law == Law::Coulomb {
        quote!(None)
    } else {
        let f = c.on(&format!("joints_from_flat_{suffix}"));
        quote!(Some(|#r, z, p, joints| copy_rows(joints, &#f(&array(z), p))))
    };
    let name = format!("flat_from_state_{suffix}");
    let from_state = match model.function(&name) {
        None => quote!(None),
        Some(func) => {
            let f = c.on(&name);
            if func.args.len() > 3 {
                quote!(Some(|#r, q, qd, tau, free, z| copy_into(z, &#f(q, qd, tau, &array(free)))))
            } else {
                quote!(Some(|#r, q, qd, tau, _, z| copy_into(z, &#f(q, qd, tau))))
            }
        }
    };
    quote!(#path => Some((#torques, #lanes, #joints, #from_state)),)
}

/// The law table, `law_fns`: every emitted law's functions on slices, one row per law, which
/// the `FlatRobot` methods look a law up in (so that a law is one row, whatever the method).
fn law_table(model: &Model, ty: &proc_macro2::Ident) -> TokenStream {
    let r = &model.robot;
    let c = Caller::of(model);
    let rows = all_laws(model).map(|law| law_row(model, law, c));
    let (n, motors, m0) = (int(r.dof()), int(r.motors()), int(r.motors() - 1));
    let doc = doc_attrs(
        "The emitted laws' functions on slices, one row per law of [`Self::LAWS`]: the motor \
         torques (`z`, the proximal outputs `p`, into `tau`), the same at `::flatarm::LANES` \
         points at once (lane `l` of each array the `l`-th point's), the joint states (into `joints`; \
         `None` for a law on the planned deflection) and the flat outputs from a state (`q`, `qd`, \
         `tau`, the free derivatives, into `z`; `None` for the paper's truncated laws). `None` \
         for a law not emitted, which the runtime derives instead.",
    );
    quote! {
        #[allow(dead_code, clippy::all, clippy::pedantic, clippy::nursery)]
        impl #ty {
            #doc
            fn law_fns(
                law: ::flatarm::Law,
            ) -> ::core::option::Option<(
                fn(&Self, &[f64], &[[f64; 3]; #m0], &mut [f64]),
                fn(
                    &Self,
                    &[[f64; ::flatarm::LANES]],
                    &[[[f64; ::flatarm::LANES]; 3]],
                    &mut [[f64; ::flatarm::LANES]],
                ),
                ::core::option::Option<fn(&Self, &[f64], &[[f64; 3]; #m0], &mut [[f64; 3]])>,
                ::core::option::Option<
                    fn(&Self, &[f64; #n], &[f64; #n], &[f64; #motors], &[f64], &mut [f64]),
                >,
            )> {
                use ::core::option::Option::{None, Some};
                use ::flatarm::math::{array, copy_into, copy_rows, each_lane};
                match law.normalized() {
                    #(#rows)*
                    _ => None,
                }
            }
        }
    }
}

/// The body of `FlatRobot::mass_matrix`: a large arm's mass matrix is written straight into the
/// caller's slice (no copy of a returned n x n array).
fn mass_matrix_body(model: &Model, c: Caller) -> TokenStream {
    let mass_matrix = c.path("mass_matrix");
    let copy = quote!(::flatarm::math::copy_into(m, #mass_matrix(&::flatarm::math::array(q)).as_flattened()));
    if model.graph.fill("mass_matrix").is_none() {
        return quote!(#copy;);
    }
    let n = int(model.robot.dof());
    let into = c.path("mass_matrix_into");
    quote! {
        match ::flatarm::math::square_mut::<#n>(m) {
            Some(m) => #into(&::flatarm::math::array(q), m),
            None => #copy,
        }
    }
}

/// The `FlatRobot` methods of the emitted laws: each looks the law up in the law table.
fn law_methods() -> TokenStream {
    quote! {
        fn emitted_laws(&self) -> &[::flatarm::Law] {
            &Self::LAWS
        }
        fn law_motor_torques(&self, law: ::flatarm::Law, z: &[f64], proximal: &[[f64; 3]], tau: &mut [f64]) -> bool {
            let Some((torques, _, _, _)) = Self::law_fns(law) else {
                return false;
            };
            torques(self, z, &::flatarm::math::rows(proximal), tau);
            true
        }
        fn law_motor_torques_lanes(&self, law: ::flatarm::Law, z: &[[f64; ::flatarm::LANES]], proximal: &[[[f64; ::flatarm::LANES]; 3]], tau: &mut [[f64; ::flatarm::LANES]]) -> bool {
            let Some((_, lanes, _, _)) = Self::law_fns(law) else {
                return false;
            };
            lanes(self, z, proximal, tau);
            true
        }
        fn law_joints(&self, law: ::flatarm::Law, z: &[f64], proximal: &[[f64; 3]], joints: &mut [[f64; 3]]) -> bool {
            let Some((_, _, Some(joints_of), _)) = Self::law_fns(law) else {
                return false;
            };
            joints_of(self, z, &::flatarm::math::rows(proximal), joints);
            true
        }
        fn law_flat_from_state(&self, law: ::flatarm::Law, q: &[f64], qd: &[f64], tau: &[f64], free: &[f64], z: &mut [f64]) -> bool {
            let Some((_, _, _, Some(from_state))) = Self::law_fns(law) else {
                return false;
            };
            use ::flatarm::math::array;
            from_state(self, &array(q), &array(qd), &array(tau), free, z);
            true
        }
    }
}

/// The `FlatRobot` impl: every method forwards to the generated functions (slices in, arrays
/// out), the emitted laws through the law table ([`law_table`]).
fn flat_robot_impl(model: &Model, ty: &proc_macro2::Ident) -> TokenStream {
    let r = &model.robot;
    let name = &r.name;
    let c = Caller::of(model);
    let (links, passive) = if c.parametric {
        (quote!(&self.links), quote!(&self.passive_joints))
    } else {
        (quote!(&Self::LINKS), quote!(&Self::PASSIVE_JOINTS))
    };
    let (coriolis, gravity, tip, proximal) = (
        c.path("coriolis"),
        c.path("gravity"),
        c.path("tip"),
        c.path("proximal_torques"),
    );
    let proximal_from_state = c.path("proximal_from_state");
    let mass_matrix_body = mass_matrix_body(model, c);
    let table = law_table(model, ty);
    let laws = law_methods();
    quote! {
        #table

        impl ::flatarm::FlatRobot for #ty {
            fn spec(&self) -> ::flatarm::Spec<'_> {
                ::flatarm::Spec { name: #name, links: #links, passive: #passive, gravity: Self::GRAVITY, balance_tolerance: Self::BALANCE_TOLERANCE }
            }
            fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
                #mass_matrix_body
            }
            fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
                ::flatarm::math::copy_into(b, &#coriolis(&::flatarm::math::array(q), &::flatarm::math::array(qd)));
            }
            fn gravity(&self, q: &[f64], g: &mut [f64]) {
                ::flatarm::math::copy_into(g, &#gravity(&::flatarm::math::array(q)));
            }
            fn tip(&self, q: &[f64]) -> [f64; 2] {
                #tip(&::flatarm::math::array(q))
            }
            fn motor_torques(&self, proximal: &[[f64; 3]], tail_torque: f64, tail_angle: f64, tau: &mut [f64]) {
                ::flatarm::math::copy_into(tau, &#proximal(&::flatarm::math::rows(proximal), tail_torque, tail_angle));
            }
            fn motor_limits(&self) -> &[::flatarm::MotorLimit] {
                &Self::MOTOR_LIMITS
            }
            #laws
            fn proximal_from_state(&self, q: &[f64], qd: &[f64], tau: &[f64], proximal: &mut [[f64; 3]]) -> bool {
                use ::flatarm::math::array;
                ::flatarm::math::copy_rows(proximal, &#proximal_from_state(&array(q), &array(qd), &array(tau)));
                true
            }
        }
    }
}

/// The type's doc comment.
fn type_doc(model: &Model) -> String {
    let r = &model.robot;
    let plane = match r.plane {
        crate::model::Plane::Horizontal => "a horizontal plane".to_string(),
        crate::model::Plane::Vertical => {
            format!("a vertical plane (g = {} m/s^2)", Sig(r.gravity))
        }
    };
    let what = if r.parametric {
        format!(
            "`{}`, parametric: the geometry, masses, stiffnesses and damping are run-time values \
             (the description's are [`Self::nominal`]); the balance conditions are checked by [`Self::new`].",
            r.name
        )
    } else {
        format!(
            "`{}`: a planar arm of {} with {} and {}, moving in {plane}.",
            r.name,
            plural(r.dof(), "link", "links"),
            plural(r.motors(), "motor", "motors"),
            plural(r.passive_count(), "passive joint", "passive joints"),
        )
    };
    let mut doc = format!(
        "{what}\n\nGenerated by flatarm from `{}`; every number below comes from that file.",
        r.file
    );
    if !r.description.is_empty() {
        doc = format!("{}\n\n{doc}", r.description.trim());
    }
    doc
}

/// The paper's `I*_k = J_k + ... + J_n` of the tail as named constants `I_STAR_k` (the tip's
/// `I*_n` is `J_n` itself), and the entries of `TAIL_INERTIAS` that name them.
fn tail_inertia_consts(r: &crate::model::Robot) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let (n, m0) = (r.dof(), r.motors() - 1);
    let j = |l: usize| ident(&format!("J_{}", l + 1));
    let consts = (m0..n - 1)
        .map(|k| {
            let name = ident(&tail_inertia_name(k));
            let terms = (k..n).map(j);
            let doc = doc_attrs(&format!(
                "`I*_{0} = J_{0} + ... + J_{n}`: inertia of links {0}..={n} about joint {0} with \
                 the joints beyond locked, the same in every configuration of the balanced tail \
                 (paper eq. 2), kg m^2.",
                k + 1
            ));
            quote!(#doc pub const #name: f64 = #(Self::#terms)+*;)
        })
        .collect();
    let entries = (m0..n)
        .map(|k| {
            let name = if k + 1 == n {
                j(k)
            } else {
                ident(&tail_inertia_name(k))
            };
            quote!(Self::#name)
        })
        .collect();
    (consts, entries)
}

/// The items of a robot with every parameter an associated constant.
fn fixed(model: &Model, parts: Parts) -> TokenStream {
    let r = &model.robot;
    let g = &model.graph;
    let Parts {
        ty,
        n: n_lit,
        p: p_lit,
        p1: np1,
        links,
        passive,
        consts,
        fns,
    } = parts;
    let motors = r.motors();
    let s_vals = model
        .props
        .iter()
        .enumerate()
        .map(|(k, p)| float_lit(model_static_moment(motors, k, p)));
    let (i_star, tail_inertias) = tail_inertia_consts(r);
    let symbols = g.symbols().iter().map(|s| {
        let nm = ident(&s.name);
        let v = float_lit(s.value);
        let doc = doc_attrs(&s.doc);
        quote!(#doc pub const #nm: f64 = #v;)
    });
    let freq = model.natural_frequency.map(|w| {
        let v = float_lit(w);
        let doc = doc_attrs(&format!(
            "Natural frequency of the tail with the last motor's torque zero (paper eq. 19), rad/s: \
             `w_n = sqrt(k_n I*_(n-1) / (I*_n (I*_(n-1) - I*_n)))` = {} Hz.",
            Sig(w / std::f64::consts::TAU)
        ));
        quote!(#doc pub const NATURAL_FREQUENCY: f64 = #v;)
    });
    let doc = doc_attrs(&type_doc(model));
    let flat = flat_robot_impl(model, &ty);
    quote! {
        #doc
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #[allow(dead_code, clippy::all, clippy::pedantic, clippy::nursery)]
        impl #ty {
            #consts
            /// The links as described, from the base out.
            pub const LINKS: [::flatarm::Link; #n_lit] = [#(#links),*];
            /// The passive joints `n-p+1 ..= n`.
            pub const PASSIVE_JOINTS: [::flatarm::PassiveJoint; #p_lit] = [#(#passive),*];
            /// Static moments `S_k = m_k a_Gk - m_ck a_ck + D_k a_k`, kg m, as the model uses them:
            /// as described for the links flatness leaves free, exactly 0 for the balanced tail
            /// (its links are within the balance tolerance).
            pub const STATIC_MOMENTS: [f64; #n_lit] = [#(#s_vals),*];
            /// Tail inertias `I*_k = J_k + ... + J_n` for the last p+1 links (paper eq. 2:
            /// `I*_(n-1)`, `I*_n = J_n` for one passive joint), kg m^2.
            pub const TAIL_INERTIAS: [f64; #np1] = [#(#tail_inertias),*];
            #freq
            #(#symbols)*
            #(#i_star)*
            #(#fns)*
        }

        #flat
    }
}

/// A parametric robot's run-time parameters in its `new` (`links`, `passive_joints` and their
/// mass properties `props`): the named constants' formulas ([`crate::expr::Role::value`]) as code.
struct RunTime;

impl Ingredients for RunTime {
    type V = TokenStream;
    fn inertia(&mut self, k: usize) -> TokenStream {
        let k = int(k);
        quote!(props[#k].inertia)
    }
    fn static_moment(&mut self, k: usize) -> TokenStream {
        let k = int(k);
        quote!(props[#k].static_moment)
    }
    fn length(&mut self, k: usize) -> TokenStream {
        let k = int(k);
        quote!(links[#k].length)
    }
    fn gravity(&mut self) -> TokenStream {
        quote!(Self::GRAVITY)
    }
    fn stiffness(&mut self, i: usize) -> TokenStream {
        let i = int(i);
        quote!(passive_joints[#i].stiffness)
    }
    fn damping(&mut self, i: usize) -> TokenStream {
        let i = int(i);
        quote!(passive_joints[#i].damping)
    }
    fn coulomb(&mut self, i: usize) -> TokenStream {
        let i = int(i);
        quote!(passive_joints[#i].coulomb)
    }
    fn zero(&mut self) -> TokenStream {
        quote!(0.0)
    }
    fn mul(&mut self, a: TokenStream, b: TokenStream) -> TokenStream {
        quote!(#a * #b)
    }
}

/// A parametric robot's constructor: `new` checks the parameters by `flatarm::check` and computes
/// every named constant from them (by its [`Role`]).
fn parametric_new(model: &Model) -> TokenStream {
    let r = &model.robot;
    let g = &model.graph;
    let (n, p) = (r.dof(), r.passive_count());
    let (n_lit, p_lit) = (int(n), int(p));
    let name = &r.name;
    let fields = g.symbols().iter().map(|s| ident(&s.name.to_lowercase()));
    let values = g.symbols().iter().map(|s| s.role.value(&mut RunTime));
    quote! {
        /// The robot with the description's parameters.
        pub fn nominal() -> ::core::result::Result<Self, ::flatarm::ParamError> {
            Self::new(Self::NOMINAL_LINKS, Self::NOMINAL_PASSIVE_JOINTS)
        }

        /// A robot with these parameters, if they are physical and keep the arm
        /// differentially flat (the tail balanced within [`Self::BALANCE_TOLERANCE`]): the
        /// rules of `flatarm::check`. Balanced static moments are taken as exactly zero, as
        /// in the paper.
        pub fn new(
            links: [::flatarm::Link; #n_lit],
            passive_joints: [::flatarm::PassiveJoint; #p_lit],
        ) -> ::core::result::Result<Self, ::flatarm::ParamError> {
            ::flatarm::check(&::flatarm::Spec {
                name: #name,
                links: &links,
                passive: &passive_joints,
                gravity: Self::GRAVITY,
                balance_tolerance: Self::BALANCE_TOLERANCE,
            })?;
            let props = ::flatarm::mass::mass_properties_of(&links);
            Ok(Self {
                static_moments: ::core::array::from_fn(|k| props[k].static_moment),
                tail_inertias: ::flatarm::mass::tail_inertias_of(&props),
                #(#fields: #values,)*
                links,
                passive_joints,
            })
        }
    }
}

/// The items of a parametric robot: the parameters are fields, checked by `new`.
fn parametric(model: &Model, parts: Parts) -> TokenStream {
    let r = &model.robot;
    let g = &model.graph;
    let Parts {
        ty,
        n: n_lit,
        p: p_lit,
        p1: np1,
        links,
        passive,
        consts,
        fns,
    } = parts;
    let fields = g.symbols().iter().map(|s| ident(&s.name.to_lowercase()));
    let field_docs = g.symbols().iter().map(|s| doc_attrs(&s.doc));
    let freq = (r.passive_count() == 1).then(|| {
        quote! {
            /// Natural frequency of the tail with the last motor's torque zero (paper eq. 19),
            /// rad/s: `w_n = sqrt(k_n I*_(n-1) / (I*_n (I*_(n-1) - I*_n)))`.
            #[must_use]
            pub fn natural_frequency(&self) -> f64 {
                ::flatarm::math::sqrt(::flatarm::mass::natural_frequency_squared(
                    self.passive_joints[0].stiffness,
                    self.tail_inertias,
                ))
            }
        }
    });
    let doc = doc_attrs(&type_doc(model));
    let new = parametric_new(model);
    let flat = flat_robot_impl(model, &ty);
    quote! {
        #doc
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct #ty {
            links: [::flatarm::Link; #n_lit],
            passive_joints: [::flatarm::PassiveJoint; #p_lit],
            static_moments: [f64; #n_lit],
            tail_inertias: [f64; #np1],
            #(#field_docs #fields: f64,)*
        }

        #[allow(dead_code, clippy::all, clippy::pedantic, clippy::nursery)]
        impl #ty {
            #consts
            /// The links of the description.
            pub const NOMINAL_LINKS: [::flatarm::Link; #n_lit] = [#(#links),*];
            /// The passive joints of the description.
            pub const NOMINAL_PASSIVE_JOINTS: [::flatarm::PassiveJoint; #p_lit] = [#(#passive),*];

            #new

            /// The links.
            pub fn links(&self) -> &[::flatarm::Link; #n_lit] {
                &self.links
            }

            /// The passive joints.
            pub fn passive_joints(&self) -> &[::flatarm::PassiveJoint; #p_lit] {
                &self.passive_joints
            }

            /// Static moments `S_k`, kg m, as given (the tail's are within tolerance).
            pub fn static_moments(&self) -> &[f64; #n_lit] {
                &self.static_moments
            }

            /// Tail inertias `I*_k = J_k + ... + J_n` for the last p+1 links, kg m^2.
            pub fn tail_inertias(&self) -> &[f64; #np1] {
                &self.tail_inertias
            }

            #freq
            #(#fns)*
        }

        #flat
    }
}

/// The items for one robot: the type, its constants and functions, and its `FlatRobot` impl.
pub fn items(model: &Model) -> TokenStream {
    let parts = parts(model);
    if model.robot.parametric {
        parametric(model, parts)
    } else {
        fixed(model, parts)
    }
}

#[cfg(test)]
mod tests {
    /// The paper's 4-DOF from `robots/`.
    fn four_dof() -> String {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/4dof.yaml");
        let model = crate::load(std::path::Path::new(path), "robots/4dof.yaml").unwrap();
        super::items(&model).to_string()
    }

    /// `J_3 + J_4` is written once, as `I_STAR_3`, which every formula then names; the tip's
    /// `I*_4` is `J_4` itself.
    #[test]
    fn tail_inertia_sums_are_named_once() {
        let code = four_dof();
        assert!(
            code.contains("pub const I_STAR_3 : f64 = Self :: J_3 + Self :: J_4 ;"),
            "{code}"
        );
        assert!(!code.contains("I_STAR_4"));
        assert_eq!(code.matches("Self :: J_3 + Self :: J_4").count(), 1 + 2);
        assert_eq!(
            code.matches("Self :: J_2 + Self :: J_3 + Self :: J_4")
                .count(),
            2
        );
        assert!(code.contains("TAIL_INERTIAS : [f64 ; 2] = [Self :: I_STAR_3 , Self :: J_4]"));
    }

    /// Each robust law's pre-filter is one function, called by its tail torque and its joint
    /// states, and its coefficients one constant.
    #[test]
    fn each_prefilter_is_emitted_once() {
        let code = four_dof();
        for law in [
            "robust2_torque",
            "robust2_position",
            "robust3_torque",
            "robust3_position",
        ] {
            let constant = format!("PREFILTER_{}", law.to_uppercase());
            assert_eq!(code.matches(&format!("const {constant} :")).count(), 1);
            assert_eq!(code.matches(&format!("fn prefilter_{law} (")).count(), 1);
            assert_eq!(
                code.matches(&format!("Self :: prefilter_{law} (z)"))
                    .count(),
                2
            );
        }
    }

    /// The `FlatRobot` methods look every law up in one table: each law is one row.
    #[test]
    fn each_law_is_one_row_of_the_law_table() {
        let code = four_dof();
        assert_eq!(code.matches("fn law_fns (").count(), 1);
        assert_eq!(code.matches("Self :: law_fns (law)").count(), 4);
        for f in [
            "motor_torques_exact",
            "joints_from_flat_exact",
            "flat_from_state_exact",
        ] {
            // The row's call, and the function itself (the exact law's also in the robust ones).
            assert!(code.contains(&format!("Self :: {f} (")), "{f}");
        }
        assert_eq!(code.matches(":: flatarm :: Law :: Exact =>").count(), 1);
    }
}
