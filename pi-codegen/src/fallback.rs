//! What is emitted when the attribute is rejected: the user's item unchanged plus the errors, so
//! uses of the struct elsewhere do not add a cascade of unrelated errors.

use proc_macro2::TokenStream;

pub fn with_errors(item: TokenStream, error: syn::Error) -> TokenStream {
    let errors = error.to_compile_error();
    quote::quote!(#item #errors)
}
