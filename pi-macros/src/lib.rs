//! The `#[pi_system]` attribute. All the work happens in `pi-codegen`; this crate
//! only crosses the `proc_macro` boundary. Use it through `pi_runtime::pi_system`.

// No doc comment here on purpose: users meet this attribute as `pi_runtime::pi_system`, whose
// documentation covers every key, and rustdoc appends this item's own docs to that page.
#[proc_macro_attribute]
pub fn pi_system(attr: proc_macro::TokenStream, item: proc_macro::TokenStream) -> proc_macro::TokenStream {
    pi_codegen::expand(attr.into(), item.into()).into()
}
