//! The items every tracking design shares (method.md §4): `REFERENCE_ORDER`, `track`,
//! `try_track` and the `pi_runtime::Tracker` impl; each design adds its own (ζ, Φ, …).

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::model::{Model, Scalar};

/// Bodies and docs of `track` and `try_track`, built by the design.
pub struct Track {
    pub track_doc: String,
    pub track_body: TokenStream,
    pub try_track_doc: &'static str,
    pub try_track_body: TokenStream,
}

/// `(methods for the inherent impl, the Tracker impl)`; the impl is empty for f32, since the
/// runtime traits are f64.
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
    let tracker = match model.scalar {
        Scalar::F32 => quote!(),
        Scalar::F64 => quote! {
            #[automatically_derived]
            impl ::pi_runtime::Tracker<#n, #k> for #name {
                #[inline]
                fn track(&self, x: &[f64; #n], r: &[f64; #k]) -> f64 { #name::track(self, x, r) }
                #[inline]
                fn try_track(&self, x: &[f64; #n], r: &[f64; #k]) -> ::core::result::Result<f64, ::pi_runtime::ControlError> { #name::try_track(self, x, r) }
            }
        },
    };
    (methods, tracker)
}
