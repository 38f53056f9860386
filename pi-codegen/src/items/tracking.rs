//! The items every tracking design shares (docs/method.md §4): `REFERENCE_ORDER`, `track`,
//! `try_track` and the `pi_runtime::Tracker` impl; each design adds its own (ζ, Φ, …).

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use crate::model::Model;

/// Bodies and docs of `track` and `try_track`, built by the design.
pub struct Track {
    pub track_doc: String,
    pub track_body: TokenStream,
    pub try_track_doc: &'static str,
    pub try_track_body: TokenStream,
}

/// `(methods for the inherent impl, the Tracker impl at the system's scalar)`.
pub fn track_items(model: &Model, values: usize, track: Track) -> (TokenStream, TokenStream) {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let k = Literal::usize_unsuffixed(values);
    let order = Literal::usize_unsuffixed(values - 1);
    let Track { track_doc, track_body, try_track_doc, try_track_body } = track;
    let methods = quote! {
        /// The highest derivative of the reference the tracking law uses: `track` takes
        /// `r = [r, r', …, r^(REFERENCE_ORDER)]`, `REFERENCE_ORDER + 1` values.
        pub const REFERENCE_ORDER: usize = #order;

        #[doc = #track_doc]
        #[inline]
        pub fn track(&self, x: &[#s; #n], r: &[#s; #k]) -> #s #track_body

        #[doc = #try_track_doc]
        #[inline]
        pub fn try_track(&self, x: &[#s; #n], r: &[#s; #k]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_track_body
    };
    (methods, tracker_impl(model, name, &k))
}

/// The `Tracker` impl of `ty` (the plant or its staged law) with `k` reference values, at the
/// system's scalar, forwarding to its inherent `track` and `try_track`.
pub fn tracker_impl(model: &Model, ty: &Ident, k: &Literal) -> TokenStream {
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Tracker<#n, #k, #s> for #ty {
            #[inline]
            fn track(&self, x: &[#s; #n], r: &[#s; #k]) -> #s { #ty::track(self, x, r) }
            #[inline]
            fn try_track(&self, x: &[#s; #n], r: &[#s; #k]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> { #ty::try_track(self, x, r) }
        }
    }
}
