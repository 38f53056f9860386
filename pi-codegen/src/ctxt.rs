//! Error collection: every phase reports into one [`Ctxt`] so the user sees all problems at once
//! (the `serde_derive` way), each spanned at the token it is about.

use std::fmt::Display;

use quote::ToTokens;

#[derive(Default)]
pub struct Ctxt {
    errors: Vec<syn::Error>,
}

impl Ctxt {
    pub fn new() -> Ctxt {
        Ctxt::default()
    }

    /// Records an error spanned at `tokens`.
    pub fn error_spanned_by<T: ToTokens, M: Display>(&mut self, tokens: T, message: M) {
        self.errors.push(syn::Error::new_spanned(tokens.into_token_stream(), message));
    }

    /// Records an error spanned at `tokens` together with a second one at `other`, the place it
    /// conflicts with (`other_message`: "`x` first given here").
    pub fn error_with_other<T: ToTokens, O: ToTokens, M: Display, N: Display>(&mut self, tokens: T, message: M, other: O, other_message: N) {
        let mut error = syn::Error::new_spanned(tokens, message);
        error.combine(syn::Error::new_spanned(other, other_message));
        self.errors.push(error);
    }

    pub fn error_at<M: Display>(&mut self, span: proc_macro2::Span, message: M) {
        self.errors.push(syn::Error::new(span, message));
    }

    /// All errors combined into one, or `Ok` if there were none.
    pub fn check(&mut self) -> syn::Result<()> {
        let mut errors = std::mem::take(&mut self.errors).into_iter();
        let Some(mut combined) = errors.next() else { return Ok(()) };
        for e in errors {
            combined.combine(e);
        }
        Err(combined)
    }
}

/// The closest of `candidates` to `name` by edit distance, if it is close enough to be a likely typo.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    // The allowance grows with the longer of the two names, so a short misspelling of a longer
    // name (`alfa` for `alpha`: two edits) is still caught.
    let limit = |len: usize| (len / 3).max(1) + usize::from(len > 4);
    let len = name.chars().count();
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        // A distance as long as the name itself (`k` vs `u`) is no typo.
        .filter(|(d, c)| *d <= limit(len.max(c.chars().count())) && *d < len)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// ` (did you mean `x`?)` or nothing.
pub fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    match closest(name, candidates) {
        Some(c) => format!(" (did you mean `{c}`?)"),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(closest("m_c", ["m_b", "g", "r_c"]), Some("m_b"));
        assert_eq!(closest("dynamic", ["state", "dynamics", "input"]), Some("dynamics"));
        assert_eq!(closest("zzz", ["state", "dynamics"]), None);
        assert_eq!(closest("k", ["u", "x1"]), None);
        assert_eq!(closest("alfa", ["m_b", "alpha"]), Some("alpha"));
        assert_eq!(closest("gain", ["alpha", "m_b"]), None);
    }
}
