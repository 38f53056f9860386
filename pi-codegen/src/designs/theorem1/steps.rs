//! The named steps of a Theorem 1 derivation, for the generated `derivation()` text.

use super::law::{Laws, Theorem1};
use super::structure::StrictFeedback;
use crate::derivation::{dynamics_steps, input_names, latex_text, law_step, reference_names, Step};
use crate::model::Model;

/// Dynamics, strict-feedback structure, then per level the time derivative φ_{m−1}', b_m and φ_m,
/// then u: in order of use; with a reference, the tracking law's recursion after them.
pub fn steps(model: &Model, gains: &str, sf: &StrictFeedback, laws: &Laws) -> Vec<Step> {
    let n = model.n();
    let t1 = &laws.regulation;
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
    steps.extend(recursion(n, t1, "", ""));
    let (u, u_latex) = input_names(model);
    steps.push(Step::heading(
        format!("Control law, {u} = −(γ_n + b_n)/λ:"),
        format!("Control law, ${u_latex} = -(\\gamma_n + b_n)/\\lambda$:"),
    ));
    steps.push(law_step(model, t1.control));
    if let Some(tracking) = &laws.tracking {
        let (r, r_latex) = reference_names(model);
        steps.push(Step::heading(
            format!(
                "Tracking (docs/method.md §4): the same recursion from φʳ_0 = {r}, the reference, whose time \
                 derivatives {r}', {r}'', … are inputs of the law; ʳ marks its steps, and {u}ʳ is `track`:"
            ),
            format!(
                "Tracking: the same recursion from $\\varphi^{{r}}_0 = {r_latex}$, the reference, whose time \
                 derivatives are inputs of the law; ${u_latex}^{{r}}$ is \\texttt{{track}}:"
            ),
        ));
        steps.extend(recursion(n, tracking, "ʳ", "^{r}"));
        steps.push(Step::define(format!("{u}ʳ"), format!("{u_latex}^{{r}}"), tracking.control));
    }
    steps
}

/// φ_{m−1}' (the first only when φ_0 is not zero), b_m and φ_m of one recursion, names marked
/// with `mark`.
fn recursion(n: usize, t1: &Theorem1, mark: &str, latex_mark: &str) -> Vec<Step> {
    let mut steps = Vec::new();
    for m in 1..=n {
        if m > 1 || !mark.is_empty() {
            steps.push(Step::define(
                format!("φ{mark}_{}'", m - 1),
                format!("\\dot{{\\varphi}}{latex_mark}_{{{}}}", m - 1),
                t1.phi_dot[m - 1],
            ));
        }
        steps.push(Step::define(format!("b{mark}_{m}"), format!("b{latex_mark}_{{{m}}}"), t1.b[m - 1]));
        if m < n {
            steps.push(Step::define(
                format!("φ{mark}_{m}"),
                format!("\\varphi{latex_mark}_{{{m}}}"),
                t1.virtual_controls[m],
            ));
        }
    }
    steps
}
