//! Derivation of P&I control laws: parse → model/validate → expression DAG → derivation → emission.
use proc_macro2::TokenStream;
/// Expands `#[pi_system(attr)] item`.
pub fn expand(_attr: TokenStream, item: TokenStream) -> TokenStream { item }
