//! The `#[pi_system]` attribute. All the work happens in `pi-codegen`; this crate
//! only crosses the `proc_macro` boundary. Use it through `pi_runtime::pi_system`.

/// Derives the Passivity-and-Immersion (P&I) controller of a strict-feedback plant.
///
/// See the documentation of `pi_runtime::pi_system` for the syntax and the generated items.
#[proc_macro_attribute]
pub fn pi_system(attr: proc_macro::TokenStream, item: proc_macro::TokenStream) -> proc_macro::TokenStream {
    pi_codegen::expand(attr.into(), item.into()).into()
}
