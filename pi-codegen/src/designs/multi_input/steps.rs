//! The named steps of a several-input derivation, for the generated `derivation()` text.

use super::MultiInput as Declaration;
use super::law::{MultiLaw, MultiLaws};
use crate::derivation::{dynamics_steps, latex_text, Step};
use crate::model::Model;
use crate::pretty::latex_identifier;

/// Dynamics, then per output Ψ_(i,1..R_i), row i of D and b_i, then det D and every u_j; with
/// references, the tracking chains after them (marked ʳ).
pub fn steps(model: &Model, declaration: &Declaration, laws: &MultiLaws) -> Vec<Step> {
    let name = model.item.ident.to_string();
    let rate = declaration.rate.to_string();
    let degrees: Vec<String> = laws.degrees.iter().map(ToString::to_string).collect();
    let mut steps = vec![Step::heading(
        format!(
            "Several-input P&I (docs/method.md §8) for {name}: vector relative degree ({}), rates α_(i,k) = \
             self.{rate}[…], output 1's chain first; (α_k/2) is half the k-th rate.",
            degrees.join(", ")
        ),
        format!(
            "Several-input P\\&I for \\texttt{{{}}}: vector relative degree $({})$, rates \\texttt{{self.{}}}.",
            latex_text(&name),
            degrees.join(", "),
            latex_text(&rate)
        ),
    )];
    steps.extend(dynamics_steps(model, &laws.omega));
    chain_steps(model, &mut steps, &laws.regulation, "", "");
    if let Some(tracking) = &laws.tracking {
        steps.push(Step::heading(
            "Tracking: the same chains on the manifolds with the references, where the time derivative also runs through them; ʳ marks its steps, and uʳ is `track`:",
            "Tracking: the same chains with the references; $u^{r}$ is \\texttt{track}:",
        ));
        chain_steps(model, &mut steps, tracking, "ʳ", "^{r}");
    }
    steps
}

fn chain_steps(model: &Model, steps: &mut Vec<Step>, law: &MultiLaw, mark: &str, latex_mark: &str) {
    steps.push(Step::heading(
        "Each output's chain, Ψ_(i,k+1) = L_fΨ_(i,k) + (α/2)·Ψ_(i,k), then row i of the decoupling matrix, D_ij = L_(g_j)Ψ_(i,R_i), and b_i = L_fΨ_(i,R_i) + (α/2)·Ψ_(i,R_i):",
        "Each output's chain, $\\Psi_{i,k+1} = L_f\\Psi_{i,k} + \\frac{\\alpha}{2}\\Psi_{i,k}$, the decoupling matrix $D_{ij} = L_{g_j}\\Psi_{i,R_i}$ and $b_i$:",
    ));
    for (i, output) in law.outputs.iter().enumerate() {
        for (k, &psi) in output.psi.iter().enumerate() {
            steps.push(Step::define(format!("Ψ{mark}_{},{}", i + 1, k + 1), format!("\\Psi{latex_mark}_{{{},{}}}", i + 1, k + 1), psi));
        }
        for (j, &d) in output.decoupling.iter().enumerate() {
            steps.push(Step::define(format!("D{mark}_{},{}", i + 1, j + 1), format!("D{latex_mark}_{{{},{}}}", i + 1, j + 1), d));
        }
        steps.push(Step::define(format!("b{mark}_{}", i + 1), format!("b{latex_mark}_{{{}}}", i + 1), output.drift));
    }
    steps.push(Step::heading(
        "The inputs solve D·u = −b in closed form, u = −adj(D)·b / det D:",
        "The inputs solve $D u = -b$ in closed form, $u = -\\operatorname{adj}(D)\\, b / \\det D$:",
    ));
    steps.push(Step::define(format!("det D{mark}"), format!("\\det D{latex_mark}"), law.determinant));
    for (j, &u) in law.controls.iter().enumerate() {
        let name = model.inputs[j].to_string();
        steps.push(Step::define(format!("{name}{mark}"), format!("{}{latex_mark}", latex_identifier(&name)), u));
    }
}
