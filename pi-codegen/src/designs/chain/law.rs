//! The chain's derivation (docs/method.md §5): the relative degree of Ψ_1, decided exactly on the
//! canonical DAG (L_gΨ_k identically zero), then
//!
//! ```text
//! Ψ_{k+1} = L_fΨ_k + ∂_tΨ_k + (α_k/2)Ψ_k  (k < R)      u = −(L_fΨ_R + ∂_tΨ_R + (α_R/2)Ψ_R)/L_gΨ_R
//! ```
//! with one memoised time derivative (`designs::time_derivative`, which carries the reference's
//! ∂_t, docs/method.md §4) for every step, so Ψ_{k+1} reuses the derivatives already taken for Ψ_k.

use quote::ToTokens;

use super::Chain;
use crate::ctxt::Ctxt;
use crate::dag::{Flattening, Graph, NodeId};
use crate::designs::{along_input, time_derivative};
use crate::diff::{at_zero_reference, Derivative};
use crate::model::Model;
use crate::structure::{input_affine, InputAffine};

/// The chain design as DAG roots.
pub struct ChainLaw {
    /// Ω_i, the dynamics as written.
    pub omega: Vec<NodeId>,
    /// Ψ_1, …, Ψ_R.
    pub psi: Vec<NodeId>,
    /// ∇Ψ_R (∇_x when tracking).
    pub gradient: Vec<NodeId>,
    /// L_fΨ_R + ∂_tΨ_R (∂_tΨ_R = 0 without a reference).
    pub lie_f: NodeId,
    /// L_gΨ_R, the gain of u (not identically zero).
    pub lie_g: NodeId,
    /// u.
    pub control: NodeId,
    /// ½Ψ_R².
    pub storage: NodeId,
    /// −α_k/2, the diagonal of A in Ψ' = AΨ.
    pub diagonal: Vec<NodeId>,
}

/// The regulation chain on Ψ_1 at r = 0, and with `reference = r` the tracking chain on
/// Ψ_1(x, r).
pub struct ChainLaws {
    pub regulation: ChainLaw,
    pub tracking: Option<ChainLaw>,
}

/// Checks the relative degree against the declared R and derives; `None` when errors were
/// recorded.
pub fn derive(cx: &mut Ctxt, g: &mut Graph, model: &Model, chain: &Chain, omega: Vec<NodeId>, psi_1: NodeId) -> Option<ChainLaws> {
    let InputAffine { drift, input_field } = input_affine(cx, g, model, &omega, "the manifold design")?;
    let at_rest = at_zero_reference(g, &model.symbols, psi_1);
    let split = Split { omega: &omega, drift: &drift, input_field: &input_field };
    let regulation = chain_on(cx, g, model, chain, &split, at_rest, "")?;
    let tracking = match model.symbols.reference(0) {
        Some(_) => Some(chain_on(cx, g, model, chain, &split, psi_1, " (with the reference)")?),
        None => None,
    };
    Some(ChainLaws { regulation, tracking })
}

struct Split<'a> {
    omega: &'a [NodeId],
    drift: &'a [NodeId],
    input_field: &'a [NodeId],
}

/// The chain from one Ψ_1; `which` tells the two chains of a tracker apart in errors.
fn chain_on(cx: &mut Ctxt, g: &mut Graph, model: &Model, chain: &Chain, split: &Split, psi_1: NodeId, which: &str) -> Option<ChainLaw> {
    let symbols = &model.symbols;
    let half_alpha = |g: &mut Graph, k: usize| g.symbol(symbols.gain(k));
    // The relative degree rests on L_gΨ_k being found identically zero, which needs every
    // cancellation made: this part runs on the fully flattened DAG.
    g.set_flattening(Flattening::Full);
    let mut d_dt = time_derivative(g, model, split.drift);
    let mut along_g = along_input(model, split.input_field);

    // Ψ_1, Ψ_2, … until the input appears, at most n steps. Past the declared R there are no
    // rates; the α_kΨ_k term does not change L_gΨ_{k+1} once L_gΨ_k ≡ 0, so L_f alone decides
    // the true degree there.
    let mut psi = vec![psi_1];
    let mut found = None;
    for k in 0..model.n() {
        let lie_g = along_g.of(g, psi[k]);
        if g.as_const(lie_g) != Some(0.0) {
            found = Some(lie_g);
            break;
        }
        let lie_f = d_dt.of(g, psi[k]);
        let next = if k < chain.order {
            let a = half_alpha(g, k);
            let damping = g.mul(a, psi[k]);
            g.add(lie_f, damping)
        } else {
            lie_f
        };
        psi.push(next);
    }
    let Some(lie_g) = found else {
        never_reaches(cx, model, chain, which);
        return None;
    };
    let degree = psi.len();
    if degree != chain.order {
        wrong_order(cx, model, chain, degree, which);
        return None;
    }

    // The law itself is built with shared sums (as Theorem 1's recursion is): flattening would
    // copy each Ψ_k into every expression built on it. Ψ_1 and the found L_gΨ_R stay as they are.
    g.set_flattening(Flattening::Shared);
    let mut d_dt = time_derivative(g, model, split.drift);
    for k in 0..degree - 1 {
        let lie_f = d_dt.of(g, psi[k]);
        let a = half_alpha(g, k);
        let damping = g.mul(a, psi[k]);
        psi[k + 1] = g.add(lie_f, damping);
    }
    let last = degree - 1;
    let psi_r = psi[last];
    let lie_f = d_dt.of(g, psi_r);
    let a = half_alpha(g, last);
    let damping = g.mul(a, psi_r);
    let numerator = g.sum(&[(-1.0, lie_f), (-1.0, damping)]);
    let control = g.div(numerator, lie_g);
    let gradient: Vec<NodeId> = (0..model.n()).map(|i| Derivative::partial(g, symbols.state(i)).of(g, psi_r)).collect();
    let square = g.powi(psi_r, 2);
    let storage = g.scale(0.5, square);
    let diagonal = (0..degree)
        .map(|k| {
            let a = half_alpha(g, k);
            g.neg(a)
        })
        .collect();
    Some(ChainLaw { omega: split.omega.to_vec(), psi, gradient, lie_f, lie_g, control, storage, diagonal })
}

/// The declared R is not Ψ_1's relative degree: say which it is and what to write.
fn wrong_order(cx: &mut Ctxt, model: &Model, chain: &Chain, degree: usize, which: &str) {
    let rate = &chain.rate;
    let scalar = model.scalar.name();
    let declared = chain.rates_ty.to_token_stream().to_string().replace(" ;", ";");
    let why = if degree == 1 {
        "L_gΨ_1 ≢ 0, the input acts on Ψ_1 directly".to_string()
    } else {
        let zeros: Vec<String> = (1..degree).map(|k| format!("L_gΨ_{k}")).collect();
        format!("{} ≡ 0 and L_gΨ_{degree} ≢ 0", zeros.join(" ≡ "))
    };
    let fix = if degree == 1 {
        format!("declare `{rate}: [{scalar}; 1]` (or `{rate}: {scalar}`, the same law)")
    } else {
        format!("declare `{rate}: [{scalar}; {degree}]`, one rate α_k per manifold Ψ_1..Ψ_{degree}")
    };
    cx.error_spanned_by(
        &chain.rates_ty,
        format!(
            "`{rate}: {declared}` declares relative degree {}, but Ψ_1{which} has relative degree {degree} for these dynamics: {why}; {fix}",
            chain.order
        ),
    );
}

/// L_gΨ_k ≡ 0 for every k ≤ n: no chain of rates makes the input assign Ψ.
fn never_reaches(cx: &mut Ctxt, model: &Model, chain: &Chain, which: &str) {
    let n = model.n();
    let u = model.input();
    let zeros = if n == 1 { "L_gΨ_1".to_string() } else { format!("L_gΨ_1 ≡ … ≡ L_gΨ_{n}") };
    cx.error_spanned_by(
        &chain.manifold,
        format!(
            "the input `{u}` never reaches Ψ_1{which} within n = {n} steps: {zeros} ≡ 0 for these dynamics, so no rates assign Ψ'; choose a Ψ_1 that depends, through the dynamics, on a state `{u}` drives"
        ),
    );
}
