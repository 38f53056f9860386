//! The adaptive laws on the DAG (docs/method.md §9), with the estimates θ̂_k as symbols.
//!
//! Theorem 1 form, for m = 1..n (c_m = α_m/2, φ_0 = r_0 or 0, ϑ_0 z_0 := 0, ϑ_n := λ):
//!
//! ```text
//! z_m = x_m − φ_{m−1}        w̄_m = w_m − Σ_{j<m} (∂φ_{m−1}/∂x_j) w_j        τ_m = τ_{m−1} + w̄_m z_m
//! φ_m = ( −c_m z_m − ϑ_{m−1} z_{m−1} − γ_m − w̄_mᵀθ̂ + Σ_{j<m} (∂φ_{m−1}/∂x_j)(γ_j + ϑ_j x_{j+1})
//!         + Σ_k (∂φ_{m−1}/∂r_k) r_{k+1} + (∂φ_{m−1}/∂θ̂) Γ τ_m + Σ_{j=2}^{m−1} z_j (∂φ_{j−1}/∂θ̂) Γ w̄_m ) / ϑ_m
//! u = φ_n,   θ̂' = Γ τ_n
//! ```
//!
//! Three memoised derivatives serve every level and both laws: d/dt along the θ-free drift
//! `{x_j: γ_j + ϑ_j x_{j+1}, r_k: r_{k+1}}` (the two Σ over j and k together), the derivative
//! along each regressor field `{x_j: w_j[k]}` (the Σ in w̄_m), and ∂/∂θ̂_k.
//!
//! Manifold form (the n = 1 case): `u = −(L_{f₀}Φ + (∇Φ·W)θ̂ + ∂_tΦ + (α/2)Φ)/L_gΦ`,
//! `θ̂' = Γ(∇Φ·W)ᵀΦ`.

use super::structure::Structure;
use super::{Declaration, Symbolic};
use crate::dag::{Graph, NodeId};
use crate::designs::time_derivative;
use crate::diff::{at_zero_reference, Derivative};
use crate::items::law::Singular;
use crate::model::Model;

/// One adaptive law as DAG roots.
pub struct AdaptiveLaw {
    /// z_1..z_n (the manifold form: [Φ]).
    pub zeta: Vec<NodeId>,
    /// φ_0..φ_{n−1} (empty in the manifold form).
    pub virtual_controls: Vec<NodeId>,
    /// w̄_m[k] (the manifold form: [∇Φ·W]).
    pub regressors: Vec<Vec<NodeId>>,
    /// τ_m[k].
    pub tuning: Vec<Vec<NodeId>>,
    /// u(x, θ̂) (and r).
    pub control: NodeId,
    /// θ̂' = Γτ_n.
    pub adaptation: Vec<NodeId>,
    /// Σ c_m z_m², so V' = −dissipation along the loop.
    pub dissipation: NodeId,
    /// V = ½Σz_m² + ½Σ(θ_k − θ̂_k)²/γ_k, with the fields' (true) θ.
    pub storage: NodeId,
    /// The values the law divides by, in `try_adaptive_control`'s order.
    pub singular: Vec<(NodeId, Singular)>,
}

/// The regulation law, and with `reference = r` the tracking law.
pub struct Laws {
    pub regulation: AdaptiveLaw,
    pub tracking: Option<AdaptiveLaw>,
}

pub fn derive(g: &mut Graph, model: &Model, decl: &Declaration, sym: &Symbolic, structure: &Structure) -> Laws {
    match structure {
        Structure::StrictFeedback { gamma, w, theta, lambda, .. } => {
            let n = model.n();
            let symbols = &model.symbols;
            let p = decl.p();
            // x_n is never seeded: φ_{m−1} (m ≤ n) depends on x_1..x_{m−1} only.
            let drift: Vec<NodeId> = (0..n.saturating_sub(1))
                .map(|j| {
                    let x_next = g.symbol(symbols.state(j + 1));
                    let coupling = g.mul(theta[j], x_next);
                    g.add(gamma[j], coupling)
                })
                .collect();
            let mut derivatives = Derivatives {
                lie: time_derivative(g, model, &drift),
                along_w: (0..p)
                    .map(|k| Derivative::along((0..n.saturating_sub(1)).map(|j| (symbols.state(j), w[j][k]))))
                    .collect(),
                by_estimate: sym.estimates.iter().map(|&e| Derivative::partial(g, e)).collect(),
            };
            let parts = Parts { gamma, w, theta, lambda: *lambda };
            let zero = g.constant(0.0);
            let regulation = tuning_functions(g, model, decl, sym, &parts, &mut derivatives, zero);
            let tracking = symbols.reference(0).map(|r_0| {
                let r_0 = g.symbol(r_0);
                tuning_functions(g, model, decl, sym, &parts, &mut derivatives, r_0)
            });
            Laws { regulation, tracking }
        }
        Structure::Manifold { phi, drift, w, input_field, .. } => {
            let at_rest = at_zero_reference(g, &model.symbols, *phi);
            let plant = ManifoldPlant { drift, w, input_field };
            let regulation = on_manifold(g, model, decl, sym, at_rest, &plant);
            let tracking = model.symbols.reference(0).map(|_| on_manifold(g, model, decl, sym, *phi, &plant));
            Laws { regulation, tracking }
        }
    }
}

struct Derivatives {
    lie: Derivative,
    along_w: Vec<Derivative>,
    by_estimate: Vec<Derivative>,
}

struct Parts<'a> {
    gamma: &'a [NodeId],
    w: &'a [Vec<NodeId>],
    theta: &'a [NodeId],
    lambda: NodeId,
}

fn tuning_functions(g: &mut Graph, model: &Model, decl: &Declaration, sym: &Symbolic, parts: &Parts, d: &mut Derivatives, phi_0: NodeId) -> AdaptiveLaw {
    let n = model.n();
    let p = decl.p();
    let symbols = &model.symbols;
    let estimate: Vec<NodeId> = sym.estimates.iter().map(|&s| g.symbol(s)).collect();
    let adaptation_gain: Vec<NodeId> = sym.gains.iter().map(|&s| g.symbol(s)).collect();
    let zero = g.constant(0.0);
    let mut phi = phi_0;
    let mut virtual_controls = vec![phi_0];
    let mut zeta: Vec<NodeId> = Vec::with_capacity(n);
    // ∂φ_{m−1}/∂θ̂_k for each level m (1-based m at index m − 1).
    let mut by_estimate: Vec<Vec<NodeId>> = Vec::with_capacity(n);
    let mut regressors: Vec<Vec<NodeId>> = Vec::with_capacity(n);
    let mut tuning: Vec<Vec<NodeId>> = Vec::with_capacity(n);
    let mut tau = vec![zero; p];
    let mut control = zero;
    for m in 0..n {
        let x_m = g.symbol(symbols.state(m));
        let z_m = g.sub(x_m, phi);
        zeta.push(z_m);
        let dphi_dhat: Vec<NodeId> = (0..p).map(|k| d.by_estimate[k].of(g, phi)).collect();
        let wbar: Vec<NodeId> = (0..p)
            .map(|k| {
                let along = d.along_w[k].of(g, phi);
                g.sub(parts.w[m][k], along)
            })
            .collect();
        tau = (0..p)
            .map(|k| {
                let term = g.mul(wbar[k], z_m);
                g.add(tau[k], term)
            })
            .collect();
        let c_m = g.symbol(symbols.gain(m));
        let mut terms: Vec<(f64, NodeId)> = vec![(-1.0, g.mul(c_m, z_m)), (-1.0, parts.gamma[m])];
        if m > 0 {
            terms.push((-1.0, g.mul(parts.theta[m - 1], zeta[m - 1])));
        }
        for k in 0..p {
            terms.push((-1.0, g.mul(wbar[k], estimate[k])));
        }
        terms.push((1.0, d.lie.of(g, phi)));
        for k in 0..p {
            terms.push((1.0, g.product(&[(dphi_dhat[k], 1), (adaptation_gain[k], 1), (tau[k], 1)])));
        }
        // Σ_{j=2}^{m−1} z_j (∂φ_{j−1}/∂θ̂) Γ w̄_m, 1-based j: 0-based j = 1..m−1.
        for j in 1..m {
            for k in 0..p {
                terms.push((1.0, g.product(&[(zeta[j], 1), (by_estimate[j][k], 1), (adaptation_gain[k], 1), (wbar[k], 1)])));
            }
        }
        let numerator = g.sum(&terms);
        by_estimate.push(dphi_dhat);
        regressors.push(wbar);
        tuning.push(tau.clone());
        if m + 1 < n {
            phi = g.div(numerator, parts.theta[m]);
            virtual_controls.push(phi);
        } else {
            control = g.div(numerator, parts.lambda);
        }
    }
    let adaptation: Vec<NodeId> = (0..p).map(|k| g.mul(adaptation_gain[k], tau[k])).collect();
    let dissipation = {
        let terms: Vec<(f64, NodeId)> = zeta
            .iter()
            .enumerate()
            .map(|(m, &z)| {
                let c = g.symbol(symbols.gain(m));
                (1.0, g.product(&[(c, 1), (z, 2)]))
            })
            .collect();
        g.sum(&terms)
    };
    let storage = storage(g, decl, sym, &zeta);
    let mut singular: Vec<(NodeId, Singular)> =
        parts.theta.iter().enumerate().map(|(m, &t)| (t, Singular::Coupling(m + 1))).collect();
    singular.push((parts.lambda, Singular::InputGain));
    AdaptiveLaw { zeta, virtual_controls, regressors, tuning, control, adaptation, dissipation, storage, singular }
}

/// ½Σ z_m² + ½Σ (θ_k − θ̂_k)²/γ_k.
fn storage(g: &mut Graph, decl: &Declaration, sym: &Symbolic, zeta: &[NodeId]) -> NodeId {
    let mut terms: Vec<(f64, NodeId)> = zeta.iter().map(|&z| (0.5, g.powi(z, 2))).collect();
    for k in 0..decl.p() {
        let theta = g.symbol(sym.unknowns[k]);
        let estimate = g.symbol(sym.estimates[k]);
        let gain = g.symbol(sym.gains[k]);
        let error = g.sub(theta, estimate);
        terms.push((0.5, g.product(&[(error, 2), (gain, -1)])));
    }
    g.sum(&terms)
}

/// The plant as the manifold form splits it: f = f₀ + Wθ + g·u.
struct ManifoldPlant<'a> {
    /// f₀, the drift without the unknowns.
    drift: &'a [NodeId],
    /// W, row i the regressor of x_i'.
    w: &'a [Vec<NodeId>],
    /// g, the input field.
    input_field: &'a [NodeId],
}

fn on_manifold(g: &mut Graph, model: &Model, decl: &Declaration, sym: &Symbolic, phi: NodeId, plant: &ManifoldPlant) -> AdaptiveLaw {
    let ManifoldPlant { drift, w, input_field } = *plant;
    let symbols = &model.symbols;
    let n = model.n();
    let p = decl.p();
    let gradient: Vec<NodeId> = (0..n).map(|i| Derivative::partial(g, symbols.state(i)).of(g, phi)).collect();
    let dot = |g: &mut Graph, field: &[NodeId]| {
        let products: Vec<(f64, NodeId)> = gradient.iter().zip(field).map(|(&d, &f)| (1.0, g.mul(d, f))).collect();
        g.sum(&products)
    };
    let lie_f0 = dot(g, drift);
    let lie_g = dot(g, input_field);
    let regressor: Vec<NodeId> = (0..p)
        .map(|k| {
            let column: Vec<NodeId> = w.iter().map(|row| row[k]).collect();
            dot(g, &column)
        })
        .collect();
    let partial_t = Derivative::in_time(g, symbols, []).of(g, phi);
    let half_alpha = {
        let alpha = g.symbol(symbols.rate());
        g.scale(0.5, alpha)
    };
    let mut terms: Vec<(f64, NodeId)> = vec![(-1.0, lie_f0), (-1.0, partial_t), (-1.0, g.mul(half_alpha, phi))];
    for (&column, &estimate) in regressor.iter().zip(&sym.estimates) {
        let estimate = g.symbol(estimate);
        terms.push((-1.0, g.mul(column, estimate)));
    }
    let numerator = g.sum(&terms);
    let control = g.div(numerator, lie_g);
    let tau: Vec<NodeId> = regressor.iter().map(|&r| g.mul(r, phi)).collect();
    let adaptation: Vec<NodeId> = (0..p)
        .map(|k| {
            let gain = g.symbol(sym.gains[k]);
            g.mul(gain, tau[k])
        })
        .collect();
    let dissipation = g.product(&[(half_alpha, 1), (phi, 2)]);
    let storage = storage(g, decl, sym, &[phi]);
    AdaptiveLaw {
        zeta: vec![phi],
        virtual_controls: Vec::new(),
        regressors: vec![regressor],
        tuning: vec![tau],
        control,
        adaptation,
        dissipation,
        storage,
        singular: vec![(lie_g, Singular::ManifoldGain)],
    }
}
