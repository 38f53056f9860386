//! The generated doc comments cite the method as `docs/method.md §N`, the repository's own
//! method document, never a bare `method.md` a user cannot find.

fn docs_of(attr: &str, item: &str) -> Vec<String> {
    let expanded = pi_codegen::expand(attr.parse().unwrap(), item.parse().unwrap());
    let file: syn::File = syn::parse2(expanded).expect("an accepted system expands to valid Rust");
    let mut docs = Vec::new();
    let mut collect = |attrs: &[syn::Attribute]| {
        for a in attrs.iter().filter(|a| a.path().is_ident("doc")) {
            if let syn::Meta::NameValue(syn::MetaNameValue { value: syn::Expr::Lit(lit), .. }) = &a.meta {
                if let syn::Lit::Str(s) = &lit.lit {
                    docs.push(s.value());
                }
            }
        }
    };
    for item in &file.items {
        if let syn::Item::Impl(block) = item {
            for member in &block.items {
                match member {
                    syn::ImplItem::Fn(f) => collect(&f.attrs),
                    syn::ImplItem::Const(c) => collect(&c.attrs),
                    _ => {}
                }
            }
        }
    }
    docs
}

/// Every `method.md` in `docs` is `docs/method.md §…`; returns how many citations there are.
fn citations(docs: &[String]) -> usize {
    let mut count = 0;
    for doc in docs {
        for (at, _) in doc.match_indices("method.md") {
            assert!(doc[..at].ends_with("docs/"), "bare citation in generated doc: {doc}");
            assert!(doc[at + "method.md".len()..].starts_with(" §"), "citation without a section: {doc}");
            count += 1;
        }
    }
    count
}

#[test]
fn every_design_cites_docs_method_md() {
    let systems = [
        ("state = [x1, x2], input = u, gains = alpha, reference = r, dynamics = [x2, u]", "pub struct T { pub alpha: [f64; 2] }", "§4"),
        ("state = [x1, x2], input = u, manifold = x2 + x1 - r, rate = alpha, reference = r, dynamics = [x2, u]", "pub struct M { pub alpha: f64 }", "§2"),
        ("state = [x1, x2, x3], input = u, manifold = x1 + x2 - r, rate = alpha, reference = r, dynamics = [x2, x3, u]", "pub struct C { pub alpha: [f64; 2] }", "§5"),
        ("state = [x1, x2], input = u, storage = 0.5 * x2 * x2, nominal = -x2, dynamics = [x2, u]", "pub struct D {}", "§6"),
    ];
    for (attr, item, section) in systems {
        let docs = docs_of(attr, item);
        assert!(citations(&docs) > 0, "{item}: no citation in {docs:?}");
        assert!(docs.iter().any(|d| d.contains(&format!("docs/method.md {section}"))), "{item}: no {section}");
    }
}

#[test]
fn the_check_sees_a_bare_citation() {
    let bare = vec!["The law (method.md §1).".to_string()];
    assert!(std::panic::catch_unwind(|| citations(&bare)).is_err());
    assert_eq!(citations(&["The law (docs/method.md §1).".to_string()]), 1);
}
