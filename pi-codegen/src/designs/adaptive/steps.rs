//! The named steps of the adaptive derivation, for the generated `adaptive_derivation()`.

use super::law::{AdaptiveLaw, Laws};
use super::structure::Structure;
use super::Declaration;
use crate::dag::Graph;
use crate::derivation::{dynamics_steps, input_names, latex_text, Step};
use crate::model::Model;
use crate::pretty::latex_identifier;

pub fn steps(_g: &Graph, model: &Model, decl: &Declaration, structure: &Structure, laws: &Laws) -> Vec<Step> {
    let name = model.item.ident.to_string();
    let unknowns: Vec<String> = decl.unknowns.iter().map(|u| u.to_string()).collect();
    let gamma = decl.adaptation.to_string();
    let mut steps = vec![Step::heading(
        format!(
            "Adaptive design (docs/method.md §9) for {name}: unknowns θ = ({}), estimate θ̂, Γ = diag(self.{gamma}).",
            unknowns.join(", ")
        ),
        format!(
            "Adaptive design for \\texttt{{{}}}: unknowns $\\theta = ({})$, estimate $\\hat\\theta$, $\\Gamma = \\mathrm{{diag}}$(\\texttt{{self.{}}}).",
            latex_text(&name),
            unknowns.iter().map(|u| latex_identifier(u)).collect::<Vec<_>>().join(", "),
            latex_text(&gamma)
        ),
    )];
    match structure {
        Structure::StrictFeedback { omega, gamma, w, .. } => {
            steps.extend(dynamics_steps(model, omega));
            steps.push(Step::heading(
                "Split x_i' = γ_i + w_iᵀθ + ϑ_i·x_(i+1), the regressors w_i[k] = ∂x_i'/∂θ_k:",
                "Split $\\dot{x}_i = \\gamma_i + w_i^\\top\\theta + \\vartheta_i x_{i+1}$, the regressors $w_{i,k} = \\partial \\dot{x}_i/\\partial\\theta_k$:",
            ));
            for i in 0..model.n() {
                steps.push(Step::indexed("γ", "\\gamma", i + 1, gamma[i]));
                for (k, u) in unknowns.iter().enumerate() {
                    steps.push(Step::define(format!("w_{}[{u}]", i + 1), format!("w_{{{},{}}}", i + 1, latex_identifier(u)), w[i][k]));
                }
            }
        }
        Structure::Manifold { omega, phi, drift, w, .. } => {
            steps.extend(dynamics_steps(model, omega));
            steps.push(Step::heading(
                "Split x' = f₀ + Wθ + g·u on the manifold Φ, W[i][k] = ∂f_i/∂θ_k:",
                "Split $\\dot{x} = f_0 + W\\theta + g u$ on the manifold $\\Phi$, $W_{i,k} = \\partial f_i/\\partial\\theta_k$:",
            ));
            steps.push(Step::define("Φ", "\\Phi", *phi));
            for i in 0..model.n() {
                steps.push(Step::define(format!("f₀_{}", i + 1), format!("f_{{0,{}}}", i + 1), drift[i]));
                for (k, u) in unknowns.iter().enumerate() {
                    steps.push(Step::define(format!("W_{}[{u}]", i + 1), format!("W_{{{},{}}}", i + 1, latex_identifier(u)), w[i][k]));
                }
            }
        }
    }
    let manifold = matches!(structure, Structure::Manifold { .. });
    law_steps(&mut steps, model, &unknowns, &laws.regulation, "", manifold);
    if let Some(tracking) = &laws.tracking {
        steps.push(Step::heading(
            "Tracking: the same recursion from φ_0 = r (ʳ marks the tracking law's steps):",
            "Tracking: the same recursion from $\\varphi_0 = r$ (a superscript $r$ marks the tracking law's steps):",
        ));
        law_steps(&mut steps, model, &unknowns, tracking, "ʳ", manifold);
    }
    steps
}

fn law_steps(steps: &mut Vec<Step>, model: &Model, unknowns: &[String], law: &AdaptiveLaw, mark: &str, manifold: bool) {
    let latex_mark = if mark.is_empty() { String::new() } else { "^{r}".to_string() };
    let (u, u_latex) = input_names(model);
    if manifold {
        steps.push(Step::heading(
            format!("The regressor ∇Φ·W, the law {u} = −(L_f₀Φ + (∇Φ·W)θ̂ + ∂_tΦ + (α/2)Φ)/L_gΦ and θ̂' = Γ(∇Φ·W)ᵀΦ:"),
            format!("The regressor $\\nabla\\Phi\\cdot W$, the law ${u_latex}$ and $\\dot{{\\hat\\theta}} = \\Gamma(\\nabla\\Phi\\cdot W)^\\top\\Phi$:"),
        ));
        steps.push(Step::define(format!("z{mark}"), format!("z{latex_mark}"), law.zeta[0]));
        for (k, name) in unknowns.iter().enumerate() {
            steps.push(Step::define(format!("∇Φ·W[{name}]{mark}"), format!("(\\nabla\\Phi\\cdot W)_{{{}}}{latex_mark}", latex_identifier(name)), law.regressors[0][k]));
        }
    } else {
        steps.push(Step::heading(
            "Each level m: z_m = x_m − φ_(m−1), w̄_m = w_m − Σ_j (∂φ_(m−1)/∂x_j)·w_j, τ_m = τ_(m−1) + w̄_m·z_m, and the virtual law φ_m:",
            "Each level $m$: $z_m = x_m - \\varphi_{m-1}$, $\\bar w_m = w_m - \\sum_j \\frac{\\partial\\varphi_{m-1}}{\\partial x_j} w_j$, $\\tau_m = \\tau_{m-1} + \\bar w_m z_m$, and the virtual law $\\varphi_m$:",
        ));
        for m in 0..model.n() {
            steps.push(Step::define(format!("z_{}{mark}", m + 1), format!("z_{{{}}}{latex_mark}", m + 1), law.zeta[m]));
            for (k, name) in unknowns.iter().enumerate() {
                let l = latex_identifier(name);
                steps.push(Step::define(format!("w̄_{}[{name}]{mark}", m + 1), format!("\\bar w_{{{},{l}}}{latex_mark}", m + 1), law.regressors[m][k]));
                steps.push(Step::define(format!("τ_{}[{name}]{mark}", m + 1), format!("\\tau_{{{},{l}}}{latex_mark}", m + 1), law.tuning[m][k]));
            }
            if m + 1 < model.n() {
                steps.push(Step::define(format!("φ_{}{mark}", m + 1), format!("\\varphi_{{{}}}{latex_mark}", m + 1), law.virtual_controls[m + 1]));
            }
        }
    }
    steps.push(Step::define(format!("{u}{mark}"), format!("{u_latex}{latex_mark}"), law.control));
    for (k, name) in unknowns.iter().enumerate() {
        steps.push(Step::define(format!("{name}̂'{mark}"), format!("\\dot{{\\hat{{{}}}}}{latex_mark}", latex_identifier(name)), law.adaptation[k]));
    }
}
