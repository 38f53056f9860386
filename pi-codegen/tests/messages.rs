//! The fixes the compiler messages propose, for mistakes whose Rust reading differs from the
//! intent (`^`, `as`, the float type of a field, a misspelled field). The trybuild snapshots in
//! the root package's `tests/ui/` show the full rendered errors; these check the variants
//! (precedence, the other float type) quickly, on the codegen library.

use proc_macro2::TokenStream;

/// The messages of all errors for a two-state system with these dynamics and fields.
fn errors(dynamics: &str, extra_keys: &str, fields: &str) -> String {
    let attr: TokenStream =
        format!("state = [x1, x2], input = u, gains = alpha, {extra_keys} dynamics = [{dynamics}]").parse().unwrap();
    let item: TokenStream = format!("pub struct Plant {{ {fields} }}").parse().unwrap();
    let out = pi_codegen::expand(attr, item).to_string();
    assert!(out.contains("compile_error"), "expected an error for `{dynamics}`, got {out}");
    out
}

fn assert_says(message: &str, expected: &str) {
    assert!(message.contains(expected), "expected `{expected}` in:\n{message}");
}

const GAINS: &str = "pub alpha: [f64; 2],";

#[test]
fn xor_is_read_as_the_power_the_user_meant() {
    assert_says(&errors("x1^2, u", "", GAINS), "write `x1.powi(2)`");
    // `(x2 - x1) ^ 3` and `x1 ^ (2 + x2)` as parsed: the innermost operands are the intent.
    let sum_before = errors("x2 - x1^3, u", "", GAINS);
    assert_says(&sum_before, "write `x1.powi(3)`");
    assert_says(&sum_before, "binds looser");
    assert_says(&errors("x1^2 + x2, u", "", GAINS), "write `x1.powi(2)`");
    assert_says(&errors("x2, x1.sin()^2 + u", "", GAINS), "write `x1.sin().powi(2)`");
    assert_says(&errors("x1^k, u", "", "pub k: f64, pub alpha: [f64; 2],"), "write `x1.powf(k)`");
}

#[test]
fn a_field_of_the_other_float_type_names_the_scalar_key() {
    assert_says(&errors("x2, -k * x1 + u", "", "pub k: f32, pub alpha: [f64; 2],"), "add `scalar = f32`");
    assert_says(&errors("x2, u", "", "pub alpha: [f32; 2],"), "add `scalar = f32`");
    assert_says(&errors("x2, -k * x1 + u", "scalar = f32,", "pub k: f64, pub alpha: [f32; 2],"), "declare `k: f32`");
}

#[test]
fn integer_fields_and_casts_say_to_declare_a_float_field() {
    let fields = "pub n: usize, pub alpha: [f64; 2],";
    assert_says(&errors("x2, -n * x1 + u", "", fields), "declare `n` with the system's scalar type");
    assert_says(&errors("x2, -(n as f64) * x1 + u", "", fields), "declare the field as `n: f64`");
    assert_says(&errors("x2, x1 as f64 + u", "", GAINS), "write the expression without `as`");
}

#[test]
fn a_misspelled_gains_field_gets_a_suggestion() {
    let attr: TokenStream = "state = [x1, x2], input = u, gains = alfa, dynamics = [x2, u]".parse().unwrap();
    let item: TokenStream = "pub struct Plant { pub alpha: [f64; 2] }".parse().unwrap();
    assert_says(&pi_codegen::expand(attr, item).to_string(), "did you mean `alpha`?");
}
