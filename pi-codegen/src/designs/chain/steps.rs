//! The named steps of a relative-degree chain derivation, for the generated `derivation()` text.

use super::law::ChainLaws;
use crate::derivation::{dynamics_steps, input_names, latex_text, law_step, reference_names, Step};
use crate::model::Model;

/// Dynamics, Ψ_1 … Ψ_R, the Lie derivatives of Ψ_R, then u: in order of use; with a reference,
/// the tracking chain on Ψ_1(x, r) after them.
pub fn steps(model: &Model, rate: &str, laws: &ChainLaws) -> Vec<Step> {
    let law = &laws.regulation;
    let name = model.item.ident.to_string();
    let r = law.psi.len();
    let (u, u_latex) = input_names(model);
    let mut steps = vec![Step::heading(
        format!(
            "Recursive P&I on the manifold Ψ_1(x) = 0 of relative degree R = {r} (docs/method.md §5) for {name}, \
             with rates α_k = self.{rate}[k−1]; (α_k/2) is half the rate α_k."
        ),
        format!(
            "Recursive P\\&I on the manifold $\\Psi_1(x) = 0$ of relative degree $R = {r}$ for \\texttt{{{}}}, with \
             rates $\\alpha_k$ = \\texttt{{self.{}[k-1]}}.",
            latex_text(&name),
            latex_text(rate)
        ),
    )];
    steps.extend(dynamics_steps(model, &law.omega));
    steps.push(Step::heading(
        "The chain, Ψ_(k+1) = L_fΨ_k + (α_k/2)·Ψ_k for k < R, with L_f the time derivative along f:",
        "The chain, $\\Psi_{k+1} = L_f\\Psi_k + \\frac{\\alpha_k}{2}\\Psi_k$ for $k < R$, with $L_f$ the time \
         derivative along $f$:",
    ));
    for (k, &psi) in law.psi.iter().enumerate() {
        steps.push(Step::indexed("Ψ", "\\Psi", k + 1, psi));
    }
    steps.push(Step::heading(
        format!("The input assigns the last step, {u} = −(L_fΨ_{r} + (α_{r}/2)·Ψ_{r})/L_gΨ_{r}:"),
        format!(
            "The input assigns the last step, ${u_latex} = -(L_f\\Psi_{{{r}}} + \\frac{{\\alpha_{{{r}}}}}{{2}}\\Psi_{{{r}}})\
             /L_g\\Psi_{{{r}}}$:"
        ),
    ));
    steps.push(Step::define(format!("L_fΨ_{r}"), format!("L_{{f}}\\Psi_{{{r}}}"), law.lie_f));
    steps.push(Step::define(format!("L_gΨ_{r}"), format!("L_{{g}}\\Psi_{{{r}}}"), law.lie_g));
    steps.push(law_step(model, law.control));
    if let Some(tracking) = &laws.tracking {
        let (r, r_latex) = reference_names(model);
        steps.push(Step::heading(
            format!(
                "Tracking (docs/method.md §4): the same chain on Ψ_1(x, {r}), where L_f also differentiates \
                 through the reference ({r}_k' = {r}_(k+1)); ʳ marks its steps, and {u}ʳ is `track`:"
            ),
            format!(
                "Tracking: the same chain on $\\Psi_1(x, {r_latex})$, where $L_f$ also differentiates through the \
                 reference; ${u_latex}^{{r}}$ is \\texttt{{track}}:"
            ),
        ));
        for (k, &psi) in tracking.psi.iter().enumerate() {
            steps.push(Step::define(format!("Ψʳ_{}", k + 1), format!("\\Psi^{{r}}_{{{}}}", k + 1), psi));
        }
        steps.push(Step::define(
            format!("L_fΨʳ_{}", tracking.psi.len()),
            format!("L_{{f}}\\Psi^{{r}}_{{{}}}", tracking.psi.len()),
            tracking.lie_f,
        ));
        steps.push(Step::define(
            format!("L_gΨʳ_{}", tracking.psi.len()),
            format!("L_{{g}}\\Psi^{{r}}_{{{}}}", tracking.psi.len()),
            tracking.lie_g,
        ));
        steps.push(Step::define(format!("{u}ʳ"), format!("{u_latex}^{{r}}"), tracking.control));
    }
    steps
}
