//! The several-input derivation (docs/method.md §8): the dynamics split jointly affine in the
//! inputs, `x' = f(x) + Σ_j g_j(x)·u_j`; for each output a chain
//!
//! ```text
//! Ψ_{i,1} = Φ_i,   Ψ_{i,k+1} = L_fΨ_{i,k} + ∂_tΨ_{i,k} + (α_{i,k}/2)Ψ_{i,k}   while L_{g_j}Ψ_{i,k} ≡ 0 ∀j
//! ```
//! whose length is R_i, decided exactly on the canonical DAG; the decoupling matrix
//! `D_ij = L_{g_j}Ψ_{i,R_i}` and drift `b_i = L_fΨ_{i,R_i} + ∂_tΨ_{i,R_i} + (α_{i,R_i}/2)Ψ_{i,R_i}`;
//! and `u = −adj(D)·b / det D`, a closed form whose determinant is also the singularity test.
//!
//! As in the chain design, the relative degrees and D are decided on the fully flattened DAG
//! (every cancellation made, and with the pure Lie derivatives L_f^kΦ_i: the rate terms do not
//! change L_gΨ_{i,k+1} once L_gΨ_{i,k} ≡ 0), and the law is built with shared sums.

use crate::ctxt::Ctxt;
use crate::dag::{Flattening, Graph, NodeId, SymbolId};
use crate::designs::{along_input, time_derivative};
use crate::diff::{at_zero_reference, Derivative, Substitution};
use crate::lower::{lower, Scope};
use crate::syntax::sub_expressions;
use crate::model::Model;
use crate::pretty::formula;

use super::MultiInput as Declaration;

/// One output's chain.
pub struct Output {
    /// Ψ_{i,1}, …, Ψ_{i,R_i}.
    pub psi: Vec<NodeId>,
    /// b_i = L_fΨ_{i,R_i} + ∂_tΨ_{i,R_i} + (α_{i,R_i}/2)Ψ_{i,R_i}.
    pub drift: NodeId,
    /// Row i of D: L_{g_j}Ψ_{i,R_i} for every input j.
    pub decoupling: Vec<NodeId>,
}

/// The law on one set of manifolds (at r = 0, or with the references).
pub struct MultiLaw {
    pub outputs: Vec<Output>,
    /// det D.
    pub determinant: NodeId,
    /// u_1..u_m.
    pub controls: Vec<NodeId>,
}

/// The regulation law (on Φ_i at r = 0) and, with references, the tracking law.
pub struct MultiLaws {
    /// Ω_i, the dynamics as written.
    pub omega: Vec<NodeId>,
    /// R_1..R_m.
    pub degrees: Vec<usize>,
    /// −α_{i,k}/2 for the P = ΣR_i rates, output 1's chain first: the diagonal of A.
    pub diagonal: Vec<NodeId>,
    pub regulation: MultiLaw,
    pub tracking: Option<MultiLaw>,
}

impl MultiLaws {
    /// K, the number of values of each reference `track` takes: r_{l,0..K−1}, where Φ_i using
    /// the references up to order o_i needs them up to o_i + R_i.
    pub fn reference_values(&self, model: &Model, declaration: &Declaration) -> usize {
        let uses: Vec<usize> = declaration
            .manifolds
            .iter()
            .zip(&self.degrees)
            .filter(|(phi, _)| model.references.iter().map(|r| &r.name).any(|r| mentions(phi, r)))
            .map(|(phi, &degree)| {
                let order = model.references.iter().map(|r| &r.name).map(|r| crate::syntax::reference_order(phi, r)).max().unwrap_or(0);
                order + degree
            })
            .collect();
        uses.into_iter().max().unwrap_or(0) + 1
    }
}

/// Whether `name` occurs in `expr`.
fn mentions(expr: &syn::Expr, name: &syn::Ident) -> bool {
    let mut found = Vec::new();
    crate::syntax::occurrences(expr, &name.to_string(), &mut found);
    !found.is_empty()
}

/// The dynamics split jointly affine in the inputs.
struct Split {
    drift: Vec<NodeId>,
    /// `fields[j]` = g_j.
    fields: Vec<Vec<NodeId>>,
}

/// Derives both laws; `None` when errors were recorded.
pub fn derive(cx: &mut Ctxt, g: &mut Graph, model: &Model, declaration: &Declaration, omega: Vec<NodeId>, phi: Vec<NodeId>) -> Option<MultiLaws> {
    g.set_flattening(Flattening::Full);
    let split = split(cx, g, model, &omega)?;
    let at_rest: Vec<NodeId> = phi.iter().map(|&p| at_zero_reference(g, &model.symbols, p)).collect();
    let degrees = relative_degrees(cx, g, model, declaration, &split, &at_rest, "")?;
    let tracked = !model.references.is_empty();
    let tracking_degrees = if tracked { Some(relative_degrees(cx, g, model, declaration, &split, &phi, " (with the references)")?) } else { None };
    if let Some(with_reference) = &tracking_degrees {
        if with_reference.iter().map(|(d, _)| d).ne(degrees.iter().map(|(d, _)| d)) {
            cx.error_spanned_by(
                &declaration.manifold_value,
                format!(
                    "the manifolds have relative degrees {} at r = 0 but {} with the references: the regulation and the tracking law need the same chains; choose Φ_i whose references do not change the relative degree",
                    tuple(degrees.iter().map(|(d, _)| *d)),
                    tuple(with_reference.iter().map(|(d, _)| *d))
                ),
            );
            return None;
        }
    }
    let orders: Vec<usize> = degrees.iter().map(|(d, _)| *d).collect();
    let total: usize = orders.iter().sum();
    if total != declaration.order && declaration.order != 0 {
        wrong_rate_count(cx, model, declaration, &orders);
        return None;
    }
    let rows: Vec<Vec<NodeId>> = degrees.into_iter().map(|(_, row)| row).collect();
    singular_everywhere(cx, g, model, declaration, &rows, "")?;
    let tracking_rows = tracking_degrees.map(|d| d.into_iter().map(|(_, row)| row).collect::<Vec<_>>());
    if let Some(rows) = &tracking_rows {
        singular_everywhere(cx, g, model, declaration, rows, " (with the references)")?;
    }

    // The law itself with shared sums: flattening would copy each Ψ_{i,k} into every
    // expression built on it.
    g.set_flattening(Flattening::Shared);
    let regulation = law_on(g, model, &split, &at_rest, &orders, rows);
    let tracking = tracking_rows.map(|rows| law_on(g, model, &split, &phi, &orders, rows));
    let diagonal = (0..total)
        .map(|k| {
            let a = g.symbol(model.symbols.gain(k));
            g.neg(a)
        })
        .collect();
    Some(MultiLaws { omega, degrees: orders, diagonal, regulation, tracking })
}

fn tuple(values: impl Iterator<Item = usize>) -> String {
    let values: Vec<String> = values.map(|v| v.to_string()).collect();
    format!("({})", values.join(", "))
}

/// f and g_1..g_m, or `None` after an error at each equation not jointly affine in the inputs,
/// and at each input no equation contains.
fn split(cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: &[NodeId]) -> Option<Split> {
    let symbols = &model.symbols;
    let inputs: Vec<SymbolId> = (0..model.inputs.len()).map(|j| symbols.input_at(j)).collect();
    let scope = Scope { symbols, allow_input: true, context: "the dynamics" };
    let names: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();
    let mut fields = vec![Vec::new(); inputs.len()];
    let mut drift = Vec::new();
    let mut ok = true;
    let mut zero_inputs = Substitution::default();
    let zero = g.constant(0.0);
    for &u in &inputs {
        zero_inputs.set(g, u, zero);
    }
    for (i, (&e, expr)) in omega.iter().zip(&model.dynamics).enumerate() {
        match coefficients(g, e, &inputs) {
            Some(row) => {
                for (j, c) in row.into_iter().enumerate() {
                    fields[j].push(c);
                }
                drift.push(zero_inputs.of(g, e));
            }
            None => {
                let message = format!(
                    "equation {} ({}') is not affine in the inputs {}: the several-input design needs x' = f(x) + g_1(x)·{} + …, with every g_j free of the inputs (no products or functions of inputs)",
                    i + 1,
                    model.states[i],
                    names.join(", "),
                    names[0]
                );
                let culprit = culprit(g, &scope, expr, &inputs).unwrap_or(expr);
                cx.error_spanned_by(culprit, message);
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    for (j, field) in fields.iter().enumerate() {
        if field.iter().all(|&c| g.as_const(c) == Some(0.0)) {
            cx.error_spanned_by(
                &model.inputs[j],
                format!(
                    "the input `{}` appears in no equation: g_{} ≡ 0, so it cannot act on the plant and D(x) has a zero column; remove it from `input`, or write the dynamics it drives",
                    names[j],
                    j + 1
                ),
            );
            ok = false;
        }
    }
    ok.then_some(Split { drift, fields })
}

/// ∂e/∂u_j for every input, if none of them depends on an input.
fn coefficients(g: &mut Graph, e: NodeId, inputs: &[SymbolId]) -> Option<Vec<NodeId>> {
    let mut row = Vec::new();
    for &u in inputs {
        let c = Derivative::partial(g, u).of(g, e);
        if inputs.iter().any(|&v| g.depends_on(c, v)) {
            return None;
        }
        row.push(c);
    }
    Some(row)
}

/// The smallest sub-expression of `expr` not jointly affine in the inputs while its parts are.
fn culprit<'e>(g: &mut Graph, scope: &Scope, expr: &'e syn::Expr, inputs: &[SymbolId]) -> Option<&'e syn::Expr> {
    let mut quiet = Ctxt::new();
    let node = lower(&mut quiet, g, scope, expr)?;
    coefficients(g, node, inputs).is_none().then(|| {
        sub_expressions(expr).into_iter().find_map(|sub| culprit(g, scope, sub, inputs)).unwrap_or(expr)
    })
}

/// For each output, R_i and row i of D (pure Lie derivatives, full flattening), or `None`
/// after an error at each output that no input reaches within n derivatives.
fn relative_degrees(
    cx: &mut Ctxt,
    g: &mut Graph,
    model: &Model,
    declaration: &Declaration,
    split: &Split,
    phi: &[NodeId],
    which: &str,
) -> Option<Vec<(usize, Vec<NodeId>)>> {
    let mut d_dt = time_derivative(g, model, &split.drift);
    let mut along: Vec<Derivative> = split.fields.iter().map(|field| along_input(model, field)).collect();
    let mut found = Vec::new();
    let mut ok = true;
    for (i, &phi_i) in phi.iter().enumerate() {
        let mut psi = phi_i;
        let mut degree = None;
        for k in 1..=model.n() {
            let row: Vec<NodeId> = along.iter_mut().map(|a| a.of(g, psi)).collect();
            if row.iter().any(|&d| g.as_const(d) != Some(0.0)) {
                degree = Some((k, row));
                break;
            }
            psi = d_dt.of(g, psi);
        }
        match degree {
            Some(d) => found.push(d),
            None => {
                let n = model.n();
                let names: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();
                cx.error_spanned_by(
                    &declaration.manifolds[i],
                    format!(
                        "no input reaches Φ_{}{which} within n = {n} derivatives: L_(g_j)L_f^kΦ_{} ≡ 0 for every input ({}) and k < {n}, so Φ_{} has no relative degree and no rates assign it; choose a Φ_{} that depends, through the dynamics, on states the inputs drive",
                        i + 1,
                        i + 1,
                        names.join(", "),
                        i + 1,
                        i + 1
                    ),
                );
                ok = false;
            }
        }
    }
    ok.then_some(found)
}

/// The rates field has the wrong length: name the relative degrees found.
fn wrong_rate_count(cx: &mut Ctxt, model: &Model, declaration: &Declaration, degrees: &[usize]) {
    let total: usize = degrees.iter().sum();
    let scalar = model.scalar.name();
    let sum: Vec<String> = degrees.iter().map(|d| d.to_string()).collect();
    let message = format!(
        "`{}` declares {} rates, but the manifolds have relative degrees {}: P = {} = {total} rates are needed, one per Ψ_(i,k), output 1's chain first; declare `{}: [{scalar}; {total}]`",
        declaration.rate,
        declaration.order,
        tuple(degrees.iter().copied()),
        sum.join(" + "),
        declaration.rate
    );
    match &declaration.rates_ty {
        Some(ty) => cx.error_spanned_by(ty, message),
        None => cx.error_spanned_by(&declaration.rate, message),
    }
}

/// det D as a DAG node (built with the current flattening), with its cofactors.
pub fn determinant(g: &mut Graph, d: &[Vec<NodeId>]) -> (NodeId, Vec<Vec<NodeId>>) {
    let m = d.len();
    let minor = |g: &mut Graph, a: NodeId, b: NodeId, c: NodeId, e: NodeId| {
        let ae = g.mul(a, e);
        let bc = g.mul(b, c);
        g.sub(ae, bc)
    };
    // cofactor[i][j] = (−1)^(i+j)·M_ij.
    let cofactor: Vec<Vec<NodeId>> = match m {
        1 => vec![vec![g.constant(1.0)]],
        2 => vec![vec![d[1][1], g.neg(d[1][0])], vec![g.neg(d[0][1]), d[0][0]]],
        _ => (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| {
                        let rows: Vec<usize> = (0..3).filter(|&r| r != i).collect();
                        let cols: Vec<usize> = (0..3).filter(|&c| c != j).collect();
                        let (r0, r1, c0, c1) = (rows[0], rows[1], cols[0], cols[1]);
                        let value = minor(g, d[r0][c0], d[r0][c1], d[r1][c0], d[r1][c1]);
                        if (i + j) % 2 == 0 {
                            value
                        } else {
                            g.neg(value)
                        }
                    })
                    .collect()
            })
            .collect(),
    };
    let terms: Vec<NodeId> = (0..m).map(|j| g.mul(d[0][j], cofactor[0][j])).collect();
    let parts: Vec<(f64, NodeId)> = terms.into_iter().map(|t| (1.0, t)).collect();
    (g.sum(&parts), cofactor)
}

/// `None` after the error that D is singular for every state (det D ≡ 0 in canonical form).
fn singular_everywhere(cx: &mut Ctxt, g: &mut Graph, model: &Model, declaration: &Declaration, rows: &[Vec<NodeId>], which: &str) -> Option<()> {
    let (det, _) = determinant(g, rows);
    if g.as_const(det) != Some(0.0) {
        return Some(());
    }
    let shown: Vec<String> = rows
        .iter()
        .map(|row| format!("[{}]", row.iter().map(|&e| formula(g, &model.symbols, e)).collect::<Vec<_>>().join(", ")))
        .collect();
    cx.error_spanned_by(
        &declaration.manifold_value,
        format!(
            "the decoupling matrix is singular for every state{which}: D(x) = [{}] (row i: output i, D_ij = L_(g_j)Ψ_(i,R_i); columns: the inputs {}) has det D ≡ 0, so the outputs see the inputs only through fewer combinations than there are inputs and no static law u(x) assigns every output; remedy: a dynamic extension, i.e. integrate one input (make it a state, u_j' = v_j with a new input v_j) and differentiate that output once more, or choose other manifolds",
            shown.join(", "),
            model.inputs.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
        ),
    );
    None
}

/// The chains with rates, b, and u = −adj(D)·b/det D.
fn law_on(g: &mut Graph, model: &Model, split: &Split, phi: &[NodeId], degrees: &[usize], rows: Vec<Vec<NodeId>>) -> MultiLaw {
    let mut d_dt = time_derivative(g, model, &split.drift);
    let mut offset = 0;
    let mut outputs = Vec::new();
    for ((&phi_i, &degree), row) in phi.iter().zip(degrees).zip(rows) {
        let mut psi = vec![phi_i];
        for k in 0..degree - 1 {
            let lie_f = d_dt.of(g, psi[k]);
            let a = g.symbol(model.symbols.gain(offset + k));
            let damping = g.mul(a, psi[k]);
            psi.push(g.add(lie_f, damping));
        }
        let last = psi[degree - 1];
        let lie_f = d_dt.of(g, last);
        let a = g.symbol(model.symbols.gain(offset + degree - 1));
        let damping = g.mul(a, last);
        let drift = g.add(lie_f, damping);
        outputs.push(Output { psi, drift, decoupling: row });
        offset += degree;
    }
    let d: Vec<Vec<NodeId>> = outputs.iter().map(|o| o.decoupling.clone()).collect();
    let (det, cofactor) = determinant(g, &d);
    let m = d.len();
    // u_j = −Σ_i C_ij b_i / det D (adj D = Cᵀ).
    let controls = (0..m)
        .map(|j| {
            let terms: Vec<NodeId> = (0..m).map(|i| g.mul(cofactor[i][j], outputs[i].drift)).collect();
            let parts: Vec<(f64, NodeId)> = terms.into_iter().map(|t| (-1.0, t)).collect();
            let numerator = g.sum(&parts);
            g.div(numerator, det)
        })
        .collect();
    MultiLaw { outputs, determinant: det, controls }
}
