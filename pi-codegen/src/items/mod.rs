//! Phase 6b, emission of items: the methods and trait impls of each design, documented with the
//! derived laws so `cargo doc` shows users what their controller is.

mod manifold;
mod theorem1;

pub use manifold::manifold;
pub use theorem1::theorem1;

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The generated items of one system.
pub struct Emitted {
    pub tokens: TokenStream,
    /// Operations in the body of `control`.
    pub control_ops: usize,
}

fn body(statements: &[TokenStream], value: TokenStream) -> TokenStream {
    quote!({ #(#statements)* #value })
}

/// `try_control`'s first step: an error for the first non-finite state component.
fn state_checks(n: usize) -> TokenStream {
    let checks = (0..n).map(|i| {
        let i = Literal::usize_unsuffixed(i);
        quote! {
            if !x[#i].is_finite() {
                return ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteState { index: #i });
            }
        }
    });
    quote!(#(#checks)*)
}
