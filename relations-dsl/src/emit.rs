//! Rust code for a compiled form: one `impl RelationForm<M>` of straight-line `f64` code.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::ast::Cmp;
use crate::compiled::{Compiled, Roots};
use crate::ir::{Bound, Measure};
use crate::program::{Input, Op, Reg};
use crate::spec::{Feature, Motion, OpCounts, Sense, Side};

fn float(v: f64) -> TokenStream {
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    // A parameter's bound or default that is a whole or half turn reads as one (and clippy
    // would flag its digits as an approximate constant in every generated impl).
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    for (value, name) in [(TAU, "TAU"), (PI, "PI"), (FRAC_PI_2, "FRAC_PI_2")] {
        if v.abs() == value {
            let name = Ident::new(name, Span::call_site());
            let c = quote!(::core::f64::consts::#name);
            return if v < 0.0 { quote!((-#c)) } else { c };
        }
    }
    let lit = Literal::f64_suffixed(v.abs());
    if v < 0.0 {
        quote!((-#lit))
    } else {
        quote!(#lit)
    }
}

fn reg(r: Reg) -> Ident {
    format_ident!("t{}", r)
}

struct Body {
    statements: TokenStream,
    results: Vec<TokenStream>,
}

fn body(c: &Compiled, roots: &[Reg]) -> Body {
    let p = &c.program;
    let live = p.reachable(roots);
    let mut uses_subject = false;
    let mut uses_reference = false;
    let mut uses_branch = false;
    let operand = |r: Reg| -> TokenStream {
        match p.as_constant(r) {
            Some(v) => float(v),
            None => {
                let id = reg(r);
                quote!(#id)
            }
        }
    };
    let mut stmts = Vec::new();
    for &r in &live {
        let value = match p.ops[r as usize] {
            Op::Const(_) => continue,
            Op::Input(input) => match input {
                Input::Subject(k) => {
                    uses_subject = true;
                    quote!(sc[#k])
                }
                Input::Reference(k) => {
                    uses_reference = true;
                    quote!(rc[#k])
                }
                Input::Param(k) => quote!(p[#k]),
                Input::Branch => {
                    uses_branch = true;
                    quote!(zb)
                }
                Input::TwistSubject(k) => quote!(vs[#k]),
                Input::TwistReference(k) => quote!(vr[#k]),
            },
            Op::Add(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a + #b)
            }
            Op::Sub(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a - #b)
            }
            Op::Mul(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a * #b)
            }
            Op::Neg(a) => {
                let a = operand(a);
                quote!(-#a)
            }
            Op::Recip(a) => {
                let a = operand(a);
                quote!(1.0 / #a)
            }
            Op::Sqrt(a) => {
                let a = operand(a);
                quote!(#a.sqrt())
            }
            Op::Atan2(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(::relations::atan2(#a, #b))
            }
            Op::Sin(a) => {
                let a = operand(a);
                quote!(#a.sin())
            }
            Op::Cos(a) => {
                let a = operand(a);
                quote!(#a.cos())
            }
            Op::Wrap(a) => {
                let a = operand(a);
                quote!(::relations::wrap_angle(#a))
            }
        };
        let id = reg(r);
        stmts.push(quote!(let #id: f64 = #value;));
    }
    let mut prelude = TokenStream::new();
    if uses_subject {
        prelude.extend(quote!(let sc = s.coefficients();));
    }
    if uses_reference {
        prelude.extend(quote!(let rc = r.coefficients();));
    }
    if uses_branch {
        prelude.extend(quote!(let zb: f64 = z.value();));
    }
    Body {
        statements: quote!(#prelude #(#stmts)*),
        results: roots.iter().map(|&r| operand(r)).collect(),
    }
}

fn matrix(results: &[TokenStream], m: usize) -> TokenStream {
    // nalgebra's array constructor takes columns.
    let columns = (0..6).map(|k| {
        let col = (0..m).map(|i| &results[i * 6 + k]);
        quote!([#(#col),*])
    });
    quote!(::relations::nalgebra::SMatrix::<f64, #m, 6>::from([#(#columns),*]))
}

fn counts(c: OpCounts) -> TokenStream {
    let OpCounts {
        add,
        mul,
        div_sqrt,
        trig,
    } = c;
    quote!(::relations::OpCounts { add: #add, mul: #mul, div_sqrt: #div_sqrt, trig: #trig })
}

fn sense(s: Sense) -> TokenStream {
    match s {
        Sense::Equality => quote!(::relations::Sense::Equality),
        Sense::Inequality => quote!(::relations::Sense::Inequality),
    }
}

fn kind(k: crate::kind::Kind) -> (TokenStream, TokenStream) {
    let id = Ident::new(k.name(), Span::call_site());
    (
        quote!(::relations::primitive::#id),
        quote!(::relations::Kind::#id),
    )
}

fn completion(c: &Compiled, s: Sense) -> TokenStream {
    let Some(pred) = c.ir.completions.iter().find(|p| p.sense == s) else {
        return quote!(None);
    };
    let atoms = pred.atoms.iter().map(|a| {
        let lhs = match a.measure {
            Measure::Norm(lo, hi) => {
                let squares = (lo..hi).map(|i| quote!(x[#i] * x[#i]));
                quote!((0.0 #(+ #squares)*).sqrt())
            }
            Measure::Component(i) => quote!(x[#i]),
        };
        let rhs = match a.bound {
            Bound::Const(v) => float(v),
            Bound::Param(k) => quote!(p[#k]),
        };
        match a.cmp {
            Cmp::Lt => quote!(#lhs < #rhs),
            Cmp::Le => quote!(#lhs <= #rhs),
            Cmp::Gt => quote!(#lhs > #rhs),
            Cmp::Ge => quote!(#lhs >= #rhs),
        }
    });
    quote!(Some(true #(&& #atoms)*))
}

fn params_of(params: &[crate::ir::Param]) -> TokenStream {
    let params = params.iter().map(|p| {
        let (n, q) = (&p.name, p.dimension.name());
        let default = match p.default {
            Some(v) => {
                let v = float(v);
                quote!(Some(#v))
            }
            None => quote!(None),
        };
        let limit = match p.limit {
            Some(v) => {
                let v = float(v);
                quote!(Some(#v))
            }
            None => quote!(None),
        };
        quote!(::relations::ParamSpec { name: #n, quantity: #q, default: #default, limit: #limit })
    });
    quote!(&[#(#params),*])
}

fn relation_type(t: crate::vocabulary::RelationType) -> TokenStream {
    let variant = Ident::new(&format!("{t:?}"), Span::call_site());
    quote!(::relations::vocabulary::RelationType::#variant)
}

fn option_str(v: Option<&str>) -> TokenStream {
    match v {
        Some(s) => quote!(Some(#s)),
        None => quote!(None),
    }
}

/// A completion predicate as data, clause by clause, for reports.
fn predicate(p: &crate::ir::Completion) -> TokenStream {
    let s = sense(p.sense);
    let text = &p.text;
    let clauses = p.atoms.iter().map(|a| {
        let (start, end, signed) = a.measure.components();
        let cmp = Ident::new(&format!("{:?}", a.cmp), Span::call_site());
        let bound = match a.bound {
            Bound::Const(v) => {
                let v = float(v);
                quote!(::relations::BoundSpec::Const(#v))
            }
            Bound::Param(k) => quote!(::relations::BoundSpec::Param(#k)),
        };
        let quantity = a.dimension.name();
        let text = &a.text;
        quote!(::relations::ClauseSpec {
            start: #start,
            end: #end,
            signed: #signed,
            cmp: ::relations::Cmp::#cmp,
            bound: #bound,
            quantity: #quantity,
            text: #text,
        })
    });
    quote!(::relations::PredicateSpec {
        sense: #s,
        text: #text,
        clauses: &[#(#clauses),*],
    })
}

fn behaviour(b: &crate::spec::Behaviour) -> TokenStream {
    let drives = b.drives;
    let capture = Ident::new(&format!("{:?}", b.capture), Span::call_site());
    let progress = match b.progress {
        Some(i) => quote!(Some(#i)),
        None => quote!(None),
    };
    let progress_to = match b.progress_to {
        Some(i) => quote!(Some(#i)),
        None => quote!(None),
    };
    quote!(::relations::Behaviour {
        drives: #drives,
        capture: ::relations::Capture::#capture,
        progress: #progress,
        progress_to: #progress_to,
    })
}

fn registrations(c: &Compiled) -> TokenStream {
    let rows = c.ir.registrations.iter().map(|r| {
        let relation = relation_type(r.relation);
        let mode = option_str(r.mode.as_deref());
        let params = params_of(&r.params);
        quote!(::relations::RegistrationSpec { relation: #relation, mode: #mode, params: #params })
    });
    quote!(&[#(#rows),*])
}

/// The registry rows of one form, each `(relation type, row)`, for the folder expansion:
/// each row reads its signature from the form's own `REGISTRATIONS` (`ty` implements
/// `RelationForm<m>`), so the two cannot drift apart; `handle` is the form's dynamic handle.
pub fn registry_rows(
    c: &Compiled,
    ty: &Ident,
    handle: &Ident,
) -> Vec<(crate::vocabulary::RelationType, TokenStream)> {
    let m = c.ir.dim();
    let (_, subject) = kind(c.ir.subject.1);
    let (_, reference) = kind(c.ir.reference.1);
    c.ir.registrations
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let spec = quote!(<#ty as ::relations::RelationForm<#m>>::REGISTRATIONS[#k]);
            let row = quote!(::relations::registry::Registration {
                relation: #spec.relation,
                subject: #subject,
                reference: #reference,
                mode: #spec.mode,
                form: &#handle,
                sense: #spec.relation.spec().sense,
                params: #spec.params,
            });
            (r.relation, row)
        })
        .collect()
}

/// The `impl RelationForm<M> for #name` block of a compiled form. With `base`, the type of
/// the form a derived form takes its map from, the map's functions call the base's instead of
/// repeating its code.
pub fn emit(c: &Compiled, name: &Ident, include_path: &str, base: Option<&Ident>) -> TokenStream {
    let ir = &c.ir;
    let m = ir.dim();
    let nw = ir.windings();
    // The parameters, then each `unwrap` site's state.
    let np = ir.params.len() + nw;
    let (subject_ty, subject_kind) = kind(ir.subject.1);
    let (reference_ty, reference_kind) = kind(ir.reference.1);
    let form_name = &ir.name;
    let doc = ir.docs.join("\n");
    let rank = ir.rank.0;
    let senses = ir.senses.iter().map(|&s| sense(s));
    let branch = match &ir.branch {
        Some(b) => quote!(Some(#b)),
        None => quote!(None),
    };
    let params = params_of(&ir.params);
    let preserved = ir.preserves.iter().map(|g| {
        let motion = match g.motion {
            Motion::Translate => quote!(Translate),
            Motion::Rotate => quote!(Rotate),
        };
        let feature = match g.feature {
            Feature::All => quote!(All),
            Feature::Axis => quote!(Axis),
            Feature::Plane => quote!(Plane),
        };
        let side = match g.operand {
            Side::Subject => quote!(Subject),
            Side::Reference => quote!(Reference),
        };
        let text = &g.text;
        quote!(::relations::GeneratorSpec {
            motion: ::relations::Motion::#motion,
            feature: ::relations::Feature::#feature,
            operand: ::relations::Side::#side,
            text: #text,
        })
    });
    let labels = ir.output.iter().map(|c| &c.label);
    let predicates = ir.completions.iter().map(predicate);
    let roots = &c.roots;
    let js = Roots::flat(&roots.jac_subject);
    let jr = Roots::flat(&roots.jac_reference);
    let mut jac = js.clone();
    jac.extend(&jr);
    let ops_eval = counts(c.program.counts(&roots.value));
    let ops_jac = counts(c.program.counts(&jac));
    let ops_curv = counts(c.program.counts(&roots.curvature));
    let ops_all = counts(c.program.counts(&roots.all()));
    let complete_eq = completion(c, Sense::Equality);
    let complete_in = completion(c, Sense::Inequality);
    let sig = quote!(s: &Self::Subject, r: &Self::Reference, z: ::relations::Sign, p: &[f64; #np]);
    let twists = quote!(vs: &::relations::Twist, vr: &::relations::Twist);
    let base_name = option_str(ir.base.as_deref());
    let behaviour = behaviour(&ir.behaviour);
    let registered = registrations(c);
    let [subject_features, reference_features] = ir.features();
    let functions = match base {
        Some(base) => delegated(base, m, &sig, &twists),
        None => generated(c, &sig, &twists),
    };
    // Forms without `unwrap` keep the trait's defaults (no state, nothing to continue).
    let windings = match (nw, base) {
        (0, _) => TokenStream::new(),
        (_, Some(base)) => {
            let form = quote!(<#base as ::relations::RelationForm<#m>>);
            quote! {
                const WINDINGS: usize = #nw;

                #[inline]
                fn wind(s: &Self::Subject, r: &Self::Reference, z: ::relations::Sign, p: &mut [f64; #np]) {
                    #form::wind(s, r, z, p)
                }
            }
        }
        (_, None) => {
            let wind = body(c, &c.roots.windings);
            let (stmts, results) = (&wind.statements, &wind.results);
            let first = ir.params.len();
            let slots = (first..first + nw).map(|k| quote!(p[#k]));
            quote! {
                const WINDINGS: usize = #nw;

                #[inline]
                fn wind(s: &Self::Subject, r: &Self::Reference, z: ::relations::Sign, p: &mut [f64; #np]) {
                    let _ = (s, r, z);
                    let next = {
                        let p: &[f64; #np] = p;
                        #stmts
                        [#(#results),*]
                    };
                    [#(#slots),*] = next;
                }
            }
        }
    };
    quote! {
        impl ::relations::RelationForm<#m> for #name {
            type Subject = #subject_ty;
            type Reference = #reference_ty;
            type Params = [f64; #np];
            const NAME: &'static str = #form_name;
            const DOC: &'static str = #doc;
            const RANK: usize = #rank;
            const SUBJECT_KIND: ::relations::Kind = #subject_kind;
            const REFERENCE_KIND: ::relations::Kind = #reference_kind;
            const SENSES: &'static [::relations::Sense] = &[#(#senses),*];
            const BRANCH: Option<&'static str> = #branch;
            const PARAMS: &'static [::relations::ParamSpec] = #params;
            const PRESERVED: &'static [::relations::GeneratorSpec] = &[#(#preserved),*];
            const LABELS: [&'static str; #m] = [#(#labels),*];
            const PREDICATES: &'static [::relations::PredicateSpec] = &[#(#predicates),*];
            const SOURCE: &'static str = include_str!(#include_path);
            const BASE: Option<&'static str> = #base_name;
            const BEHAVIOUR: ::relations::Behaviour = #behaviour;
            const REGISTRATIONS: &'static [::relations::RegistrationSpec] = #registered;
            const FEATURES: [&'static [&'static str]; 2] = [&[#(#subject_features),*], &[#(#reference_features),*]];
            const OPS: ::relations::FormOps = ::relations::FormOps {
                eval: #ops_eval,
                jacobians: #ops_jac,
                curvature: #ops_curv,
                evaluate: #ops_all,
            };

            #functions

            #windings

            fn complete(x: &::relations::nalgebra::SVector<f64, #m>, p: &[f64; #np], sense: ::relations::Sense) -> Option<bool> {
                let _ = (x, p);
                match sense {
                    ::relations::Sense::Equality => #complete_eq,
                    ::relations::Sense::Inequality => #complete_in,
                }
            }
        }
    }
}

/// The map's functions as straight-line code.
fn generated(c: &Compiled, sig: &TokenStream, twists: &TokenStream) -> TokenStream {
    let m = c.ir.dim();
    let roots = &c.roots;
    let js = Roots::flat(&roots.jac_subject);
    let jr = Roots::flat(&roots.jac_reference);
    let eval = body(c, &roots.value);
    let (eval_stmts, eval_res) = (&eval.statements, &eval.results);
    let jsb = body(c, &js);
    let (js_stmts, js_mat) = (&jsb.statements, matrix(&jsb.results, m));
    let jrb = body(c, &jr);
    let (jr_stmts, jr_mat) = (&jrb.statements, matrix(&jrb.results, m));
    let curv = body(c, &roots.curvature);
    let (curv_stmts, curv_res) = (&curv.statements, &curv.results);
    let all = body(c, &roots.all());
    let all_stmts = &all.statements;
    let all_value = &all.results[..m];
    let all_js = matrix(&all.results[m..m + 6 * m], m);
    let all_jr = matrix(&all.results[m + 6 * m..m + 12 * m], m);
    let all_curv = &all.results[m + 12 * m..];
    quote! {
        #[inline]
        fn eval(#sig) -> ::relations::nalgebra::SVector<f64, #m> {
            let _ = (s, r, z, p);
            #eval_stmts
            ::relations::nalgebra::SVector::<f64, #m>::from([#(#eval_res),*])
        }

        #[inline]
        fn jac_subject(#sig) -> ::relations::nalgebra::SMatrix<f64, #m, 6> {
            let _ = (s, r, z, p);
            #js_stmts
            #js_mat
        }

        #[inline]
        fn jac_reference(#sig) -> ::relations::nalgebra::SMatrix<f64, #m, 6> {
            let _ = (s, r, z, p);
            #jr_stmts
            #jr_mat
        }

        #[inline]
        fn curvature(#sig, #twists) -> ::relations::nalgebra::SVector<f64, #m> {
            let _ = (s, r, z, p, vs, vr);
            #curv_stmts
            ::relations::nalgebra::SVector::<f64, #m>::from([#(#curv_res),*])
        }

        #[inline]
        fn evaluate(#sig, #twists) -> ::relations::Evaluation<#m> {
            let _ = (s, r, z, p, vs, vr);
            #all_stmts
            ::relations::Evaluation {
                value: ::relations::nalgebra::SVector::<f64, #m>::from([#(#all_value),*]),
                jac_subject: #all_js,
                jac_reference: #all_jr,
                curvature: ::relations::nalgebra::SVector::<f64, #m>::from([#(#all_curv),*]),
            }
        }
    }
}

fn delegated(base: &Ident, m: usize, sig: &TokenStream, twists: &TokenStream) -> TokenStream {
    let form = quote!(<#base as ::relations::RelationForm<#m>>);
    quote! {
        #[inline]
        fn eval(#sig) -> ::relations::nalgebra::SVector<f64, #m> {
            #form::eval(s, r, z, p)
        }

        #[inline]
        fn jac_subject(#sig) -> ::relations::nalgebra::SMatrix<f64, #m, 6> {
            #form::jac_subject(s, r, z, p)
        }

        #[inline]
        fn jac_reference(#sig) -> ::relations::nalgebra::SMatrix<f64, #m, 6> {
            #form::jac_reference(s, r, z, p)
        }

        #[inline]
        fn curvature(#sig, #twists) -> ::relations::nalgebra::SVector<f64, #m> {
            #form::curvature(s, r, z, p, vs, vr)
        }

        #[inline]
        fn evaluate(#sig, #twists) -> ::relations::Evaluation<#m> {
            #form::evaluate(s, r, z, p, vs, vr)
        }
    }
}

/// Everything a folder of forms expands to: per file, a unit struct named from the file with
/// its `impl RelationForm` and a static dynamic handle; then `forms()`, `visit_forms` and the
/// registry, `REGISTRY`, ordered by relation type (Table I), then file, then registration.
/// `include(entry)` is the absolute path `include_str!` reads, which keeps Cargo watching it.
/// The library must be [`Library::is_ok`](crate::Library::is_ok).
pub fn emit_library(
    lib: &crate::Library,
    include: &dyn Fn(&crate::library::Entry) -> String,
) -> TokenStream {
    let mut items = TokenStream::new();
    let mut handles = Vec::new();
    let mut visits = Vec::new();
    let mut rows = Vec::new();
    for (index, entry) in lib.entries.iter().enumerate() {
        let Ok(c) = &entry.result else { continue };
        let ty = Ident::new(&crate::library::type_name(&c.ir.name), Span::call_site());
        let handle = Ident::new(&crate::library::handle_name(&c.ir.name), Span::call_site());
        let base =
            c.ir.base
                .as_ref()
                .map(|b| Ident::new(&crate::library::type_name(b), Span::call_site()));
        let docs = &c.ir.docs;
        let m = c.ir.dim();
        let implementation = emit(c, &ty, &include(entry), base.as_ref());
        let handle_doc = format!("The dynamic handle of [`{ty}`].");
        items.extend(quote! {
            #(#[doc = #docs])*
            #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
            pub struct #ty;
            #implementation
            #[doc = #handle_doc]
            pub static #handle: ::relations::dynamic::Registered<#ty, #m> = ::relations::dynamic::Registered::new();
        });
        handles.push(handle.clone());
        visits.push(quote!(visitor.visit::<#ty, #m>();));
        for (order, (relation, row)) in registry_rows(c, &ty, &handle).into_iter().enumerate() {
            rows.push(((relation, index, order), row));
        }
    }
    rows.sort_by_key(|(key, _)| *key);
    let n = handles.len();
    let k = rows.len();
    let rows = rows.into_iter().map(|(_, row)| row);
    quote! {
        #items

        /// Every form of the folder, in file-name order.
        pub fn forms() -> [&'static dyn ::relations::dynamic::DynForm; #n] {
            [#(&#handles),*]
        }

        /// Calls `visitor.visit::<F, M>()` for every form, in `forms()` order.
        pub fn visit_forms(visitor: &mut impl ::relations::registry::FormVisitor) {
            #(#visits)*
        }

        /// Every registered signature, as the forms' `register` items declare them.
        pub static REGISTRY: [::relations::registry::Registration; #k] = [#(#rows),*];
    }
}
