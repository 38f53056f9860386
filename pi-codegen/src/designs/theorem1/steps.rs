//! The named steps of a Theorem 1 derivation, for the generated `derivation()` text.

use super::law::Theorem1;
use super::structure::StrictFeedback;
use crate::derivation::{dynamics_steps, input_names, latex_text, law_step, Step};
use crate::model::Model;

/// Dynamics, strict-feedback structure, then per level the time derivative φ_{m−1}', b_m and φ_m,
/// then u: in order of use.
pub fn steps(model: &Model, gains: &str, sf: &StrictFeedback, t1: &Theorem1) -> Vec<Step> {
    let n = model.n();
    let name = model.item.ident.to_string();
    let mut steps = vec![Step::heading(
        format!(
            "Theorem 1 (P&I on a strict-feedback system, docs/method.md §1) for {name}, with gains \
             α_m = self.{gains}[m−1]; (α_m/2) is half the gain α_m."
        ),
        format!(
            "Theorem 1 (P\\&I on a strict-feedback system) for \\texttt{{{}}}, with gains $\\alpha_m$ = \
             \\texttt{{self.{}[m-1]}}.",
            latex_text(&name),
            latex_text(gains)
        ),
    )];
    steps.extend(dynamics_steps(model, &sf.omega));
    steps.push(Step::heading(
        "Strict-feedback form, x_i' = γ_i + ϑ_i·x_{i+1} for i < n, and x_n' = γ_n + λ·u:",
        "Strict-feedback form, $\\dot{x}_i = \\gamma_i + \\vartheta_i x_{i+1}$ for $i < n$, and \
         $\\dot{x}_n = \\gamma_n + \\lambda u$:",
    ));
    for i in 0..n {
        steps.push(Step::indexed("γ", "\\gamma", i + 1, sf.gamma[i]));
        if i + 1 < n {
            steps.push(Step::indexed("ϑ", "\\vartheta", i + 1, sf.theta[i]));
        }
    }
    steps.push(Step::define("λ", "\\lambda", sf.lambda));
    steps.push(Step::heading(
        "Recursion for m = 1..n, with φ_0 = 0 and φ_m' the time derivative of φ_m along the open loop:\n\
         b_m = (α_m/2)·(x_m − φ_{m−1}) − φ_{m−1}',  φ_m = −(γ_m + b_m)/ϑ_m:",
        "Recursion for $m = 1, \\dots, n$, with $\\varphi_0 = 0$ and $\\dot{\\varphi}_m$ the time derivative \
         of $\\varphi_m$ along the open loop: $b_m = \\frac{\\alpha_m}{2}(x_m - \\varphi_{m-1}) - \
         \\dot{\\varphi}_{m-1}$, $\\varphi_m = -(\\gamma_m + b_m)/\\vartheta_m$:",
    ));
    for m in 1..=n {
        if m > 1 {
            steps.push(Step::define(
                format!("φ_{}'", m - 1),
                format!("\\dot{{\\varphi}}_{{{}}}", m - 1),
                t1.phi_dot[m - 1],
            ));
        }
        steps.push(Step::indexed("b", "b", m, t1.b[m - 1]));
        if m < n {
            steps.push(Step::indexed("φ", "\\varphi", m, t1.virtual_controls[m]));
        }
    }
    let (u, u_latex) = input_names(model);
    steps.push(Step::heading(
        format!("Control law, {u} = −(γ_n + b_n)/λ:"),
        format!("Control law, ${u_latex} = -(\\gamma_n + b_n)/\\lambda$:"),
    ));
    steps.push(law_step(model, t1.control));
    steps
}
