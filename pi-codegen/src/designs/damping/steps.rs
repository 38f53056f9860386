//! The named steps of a damping-design derivation, for the generated `derivation()` text.

use super::law::DampingLaw;
use crate::derivation::{dynamics_steps, input_names, latex_text, law_step, Step};
use crate::model::Model;

/// Dynamics, S and u_0, the Lie derivatives of S, u, then S' along the closed loop.
pub fn steps(model: &Model, law: &DampingLaw) -> Vec<Step> {
    let name = model.item.ident.to_string();
    let (u, u_latex) = input_names(model);
    let mut steps = vec![Step::heading(
        format!("Damping (forwarding) design (docs/method.md §6) for {name}: {u} = u0 − L_gS."),
        format!("Damping (forwarding) design for \\texttt{{{}}}: ${u_latex} = u_0 - L_g S$.", latex_text(&name)),
    )];
    steps.extend(dynamics_steps(model, &law.omega));
    steps.push(Step::heading(
        "The storage function S, the nominal input u0, and L_fS = ∇S·f, L_gS = ∇S·g:",
        "The storage function $S$, the nominal input $u_0$, and $L_f S = \\nabla S \\cdot f$, \
         $L_g S = \\nabla S \\cdot g$:",
    ));
    steps.push(Step::define("S", "S", law.storage));
    steps.push(Step::define("u0", "u_{0}", law.nominal));
    steps.push(Step::define("L_fS", "L_{f}S", law.lie_f));
    steps.push(Step::define("L_gS", "L_{g}S", law.lie_g));
    steps.push(Step::heading(format!("The law, {u} = u0 − L_gS:"), format!("The law, ${u_latex} = u_0 - L_g S$:")));
    steps.push(law_step(model, law.control));
    steps.push(Step::heading(
        "Along the closed loop, S' = L_fS + L_gS·u0 − (L_gS)²:",
        "Along the closed loop, $\\dot{S} = L_f S + L_g S \\, u_0 - (L_g S)^2$:",
    ));
    steps.push(Step::define("S'", "\\dot{S}", law.storage_rate));
    steps
}
