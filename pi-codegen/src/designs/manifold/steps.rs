//! The named steps of a manifold-design derivation, for the generated `derivation()` text.

use super::law::Laws;
use crate::derivation::{dynamics_steps, input_names, latex_text, law_step, reference_names, Step};
use crate::model::Model;
use crate::pretty::latex_identifier;

/// Dynamics, Φ and its gradient, the Lie derivatives, then u: in order of use; with a reference,
/// the tracking law on Φ(x, r) after them.
pub fn steps(model: &Model, rate: &str, laws: &Laws) -> Vec<Step> {
    let law = &laws.regulation;
    let name = model.item.ident.to_string();
    let mut steps = vec![Step::heading(
        format!("P&I on the manifold Φ(x) = 0 (docs/method.md §2) for {name}, with rate α = self.{rate}."),
        format!(
            "P\\&I on the manifold $\\Phi(x) = 0$ for \\texttt{{{}}}, with rate $\\alpha$ = \\texttt{{self.{}}}.",
            latex_text(&name),
            latex_text(rate)
        ),
    )];
    steps.extend(dynamics_steps(model, &law.omega));
    steps.push(Step::heading(
        "The manifold and its gradient ∇Φ = (Φ_x1, …), Φ_xi = ∂Φ/∂x_i:",
        "The manifold and its gradient $\\nabla\\Phi$, with $\\Phi_{x_i} = \\partial\\Phi/\\partial x_i$:",
    ));
    steps.push(Step::define("Φ", "\\Phi", law.phi));
    for (state, &d) in model.states.iter().zip(&law.gradient) {
        let state = state.to_string();
        steps.push(Step::define(format!("Φ_{state}"), format!("\\Phi_{{{}}}", latex_identifier(&state)), d));
    }
    let (u, u_latex) = input_names(model);
    steps.push(Step::heading(
        format!(
            "Lie derivatives along x' = f(x) + g(x)·{u}, L_fΦ = ∇Φ·f and L_gΦ = ∇Φ·g, and the law \
             {u} = −(L_fΦ + (α/2)·Φ)/L_gΦ:"
        ),
        format!(
            "Lie derivatives along $\\dot{{x}} = f(x) + g(x) {u_latex}$, $L_f\\Phi = \\nabla\\Phi \\cdot f$ and \
             $L_g\\Phi = \\nabla\\Phi \\cdot g$, and the law ${u_latex} = -(L_f\\Phi + \\frac{{\\alpha}}{{2}}\\Phi)/L_g\\Phi$:"
        ),
    ));
    steps.push(Step::define("L_fΦ", "L_{f}\\Phi", law.lie_f));
    steps.push(Step::define("L_gΦ", "L_{g}\\Phi", law.lie_g));
    steps.push(law_step(model, law.control));
    if let Some(tracking) = &laws.tracking {
        let (r, r_latex) = reference_names(model);
        steps.push(Step::heading(
            format!(
                "Tracking (docs/method.md §4) on Φ(x, {r}), with the reference's derivatives {r}', {r}'', … as \
                 inputs: ∂_tΦ = Σ_k (∂Φ/∂{r}_k)·{r}_(k+1), {u}ʳ = −(L_fΦʳ + ∂_tΦʳ + (α/2)·Φʳ)/L_gΦʳ is `track`:"
            ),
            format!(
                "Tracking on $\\Phi(x, {r_latex})$, with the reference's derivatives as inputs: \
                 ${u_latex}^{{r}} = -(L_f\\Phi^{{r}} + \\partial_t\\Phi^{{r}} + \\frac{{\\alpha}}{{2}}\\Phi^{{r}})\
                 /L_g\\Phi^{{r}}$ is \\texttt{{track}}:"
            ),
        ));
        steps.push(Step::define("Φʳ", "\\Phi^{r}", tracking.phi));
        steps.push(Step::define("L_fΦʳ", "L_{f}\\Phi^{r}", tracking.lie_f));
        steps.push(Step::define("∂_tΦʳ", "\\partial_{t}\\Phi^{r}", tracking.partial_t));
        steps.push(Step::define("L_gΦʳ", "L_{g}\\Phi^{r}", tracking.lie_g));
        steps.push(Step::define(format!("{u}ʳ"), format!("{u_latex}^{{r}}"), tracking.control));
    }
    steps
}
