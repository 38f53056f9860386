//! Phase 1, parse: the attribute's `key = value` list and the annotated item, as syn nodes.

use syn::parse::{Parse, ParseStream};
use syn::{Expr, Ident, Token};

/// `key = value, …` exactly as written.
pub struct AttrArgs {
    pub entries: Vec<Entry>,
}

pub struct Entry {
    pub key: Ident,
    pub value: Expr,
}

impl Parse for AttrArgs {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut entries = Vec::new();
        while !input.is_empty() {
            let key: Ident = input.call(syn::ext::IdentExt::parse_any).map_err(|e| {
                syn::Error::new(e.span(), "expected `key = value`, e.g. `state = [x1, x2]`")
            })?;
            if !input.peek(Token![=]) {
                return Err(syn::Error::new(
                    input.span(),
                    format!("expected `=` after `{key}`: the attribute takes `key = value` pairs"),
                ));
            }
            input.parse::<Token![=]>()?;
            let value: Expr = input.parse()?;
            entries.push(Entry { key, value });
            if input.is_empty() {
                break;
            }
            input.parse::<Token![,]>().map_err(|e| {
                syn::Error::new(e.span(), "expected `,` between `key = value` pairs")
            })?;
        }
        Ok(AttrArgs { entries })
    }
}

/// Parses the attribute arguments.
pub fn attr_args(attr: proc_macro2::TokenStream) -> syn::Result<AttrArgs> {
    syn::parse2(attr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    #[test]
    fn parses_key_value_pairs_with_trailing_comma() {
        let args = attr_args(quote!(state = [x1, x2], input = u, dynamics = [x2, u],)).unwrap();
        let keys: Vec<String> = args.entries.iter().map(|e| e.key.to_string()).collect();
        assert_eq!(keys, ["state", "input", "dynamics"]);
    }

    #[test]
    fn rejects_colon_syntax_with_a_hint() {
        let err = attr_args(quote!(state: [x1])).err().unwrap();
        assert!(err.to_string().contains("expected `=`"));
    }
}
