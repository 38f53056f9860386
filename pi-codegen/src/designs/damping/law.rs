//! The damping design's derivation: L_fS and L_gS on the DAG, u = u_0 − L_gS and
//! S' = L_fS + L_gS·u_0 − (L_gS)².

use super::Damping;
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::designs::{along_input, time_derivative};
use crate::model::Model;
use crate::structure::{input_affine, InputAffine};

/// The damping design as DAG roots.
pub struct DampingLaw {
    /// Ω_i, the dynamics as written.
    pub omega: Vec<NodeId>,
    /// S(x).
    pub storage: NodeId,
    /// u_0(x).
    pub nominal: NodeId,
    /// L_fS.
    pub lie_f: NodeId,
    /// L_gS (not identically zero).
    pub lie_g: NodeId,
    /// u = u_0 − L_gS.
    pub control: NodeId,
    /// S' along the closed loop.
    pub storage_rate: NodeId,
}

/// Checks and derives; `None` when errors were recorded.
pub fn derive(
    cx: &mut Ctxt,
    g: &mut Graph,
    model: &Model,
    damping: &Damping,
    omega: Vec<NodeId>,
    storage: NodeId,
    nominal: NodeId,
) -> Option<DampingLaw> {
    let InputAffine { drift, input_field } = input_affine(cx, g, model, &omega, "the damping design")?;
    let lie_f = time_derivative(g, model, &drift).of(g, storage);
    let lie_g = along_input(model, &input_field).of(g, storage);
    if g.as_const(lie_g) == Some(0.0) {
        let u = model.input();
        cx.error_spanned_by(
            &damping.storage,
            format!(
                "the input does not act on S: L_gS = ∇S·g ≡ 0 for these dynamics, so the damping term −L_gS is zero and u would be u0 alone; choose S with ∇S·g ≠ 0 (S must involve a state that `{u}` drives)"
            ),
        );
        return None;
    }
    let control = g.sub(nominal, lie_g);
    let cross = g.mul(lie_g, nominal);
    let square = g.powi(lie_g, 2);
    let storage_rate = g.sum(&[(1.0, lie_f), (1.0, cross), (-1.0, square)]);
    Some(DampingLaw { omega, storage, nominal, lie_f, lie_g, control, storage_rate })
}
