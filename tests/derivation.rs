//! The generated `derivation()` text says what the law is: read back by an independent parser
//! and evaluated line by line, it must reproduce the generated `dynamics`, `virtual_controls`,
//! `manifold`, `manifold_gradient` and `control` at random states, and for E2 with α = 2 the
//! closed forms printed in the paper. `derivation_latex()` must be well-formed LaTeX (and
//! compile, where `pdflatex` is installed). Companion tests show each check failing on a wrong
//! text.
//!
//! Tolerance: the text prints every constant exactly (Rust's shortest round-trip decimal), so the
//! only difference is the order of floating-point operations: 1e-9 relative to 1 + |value|
//! leaves a margin of ~10⁵ over the rounding of these short formulas, while a wrong sign or
//! term is off by O(1).

use pi_control::gallery::derivation as derivation_example;

use std::collections::HashMap;

use pi_control::paper::{DcMotor, Exa2, MagLev, Slotine, Wheel, M1};
use pi_runtime::pi_system;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const TOLERANCE: f64 = 1e-9;

// ---- a small reader for the text: `name = formula` lines, continuation lines, evaluation ----

/// The `name = formula` lines, in order, continuation lines (`+ …`, `− …`) joined.
fn definitions(text: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        if !line.starts_with("  ") {
            continue; // a heading
        }
        let trimmed = line.trim_start();
        if trimmed.starts_with('+') || trimmed.starts_with('−') {
            let last = out.last_mut().expect("a continuation line follows a definition");
            last.1.push(' ');
            last.1.push_str(trimmed);
        } else {
            let (name, formula) = trimmed.split_once(" = ").expect("an indented line is `name = formula`");
            out.push((name.to_string(), formula.to_string()));
        }
    }
    out
}

/// Recursive-descent evaluation of one formula: `+ − · /`, superscript powers, `^`, calls.
struct Reader<'a> {
    chars: Vec<char>,
    at: usize,
    env: &'a HashMap<String, f64>,
}

impl Reader<'_> {
    fn peek(&mut self) -> Option<char> {
        while self.chars.get(self.at) == Some(&' ') {
            self.at += 1;
        }
        self.chars.get(self.at).copied()
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn sum(&mut self) -> Result<f64, String> {
        let mut v = self.product()?;
        loop {
            if self.eat('+') {
                v += self.product()?;
            } else if self.eat('−') || self.eat('-') {
                v -= self.product()?;
            } else {
                return Ok(v);
            }
        }
    }

    fn product(&mut self) -> Result<f64, String> {
        let mut v = self.unary()?;
        loop {
            if self.eat('·') {
                v *= self.unary()?;
            } else if self.eat('/') {
                v /= self.unary()?;
            } else {
                return Ok(v);
            }
        }
    }

    fn unary(&mut self) -> Result<f64, String> {
        if self.eat('−') || self.eat('-') {
            return Ok(-self.unary()?);
        }
        let base = self.atom()?;
        let mut v = base;
        if let Some(p) = self.superscript() {
            v = base.powi(p);
        }
        if self.eat('^') {
            let e = self.unary()?;
            v = v.powf(e);
        }
        Ok(v)
    }

    fn superscript(&mut self) -> Option<i32> {
        const DIGITS: &str = "⁰¹²³⁴⁵⁶⁷⁸⁹";
        let negative = self.chars.get(self.at) == Some(&'⁻');
        let start = self.at + usize::from(negative);
        let mut end = start;
        let mut p = 0i32;
        while let Some(d) = self.chars.get(end).and_then(|c| DIGITS.chars().position(|x| x == *c)) {
            p = p * 10 + d as i32;
            end += 1;
        }
        if end == start {
            return None;
        }
        self.at = end;
        Some(if negative { -p } else { p })
    }

    fn atom(&mut self) -> Result<f64, String> {
        match self.peek() {
            Some('(') => {
                self.at += 1;
                let v = self.sum()?;
                if !self.eat(')') {
                    return Err(format!("missing `)` at {}", self.at));
                }
                Ok(v)
            }
            Some(c) if c.is_ascii_digit() => {
                let start = self.at;
                while let Some(c) = self.chars.get(self.at) {
                    let exponent_sign = (*c == '-' || *c == '+') && self.chars.get(self.at - 1) == Some(&'e');
                    if c.is_ascii_digit() || *c == '.' || *c == 'e' || exponent_sign {
                        self.at += 1;
                    } else {
                        break;
                    }
                }
                let text: String = self.chars[start..self.at].iter().collect();
                text.parse().map_err(|e| format!("bad number {text}: {e}"))
            }
            Some(c) if c.is_alphabetic() || c == '_' => {
                let start = self.at;
                while let Some(c) = self.chars.get(self.at) {
                    // `#`: the intermediates w#1, w#2, …
                    if c.is_alphabetic() || c.is_ascii_digit() || *c == '_' || *c == '\'' || *c == '#' {
                        self.at += 1;
                    } else {
                        break;
                    }
                }
                let name: String = self.chars[start..self.at].iter().collect();
                if self.chars.get(self.at) == Some(&'(') {
                    let f: fn(f64) -> f64 = match name.as_str() {
                        "sin" => f64::sin,
                        "cos" => f64::cos,
                        "tan" => f64::tan,
                        "tanh" => f64::tanh,
                        "sinh" => f64::sinh,
                        "cosh" => f64::cosh,
                        "atan" => f64::atan,
                        "exp" => f64::exp,
                        "ln" => f64::ln,
                        "sqrt" => f64::sqrt,
                        _ => return Err(format!("unknown function {name}")),
                    };
                    return Ok(f(self.atom()?));
                }
                self.env.get(&name).copied().ok_or_else(|| format!("`{name}` is used before it is defined"))
            }
            other => Err(format!("unexpected {other:?} at {}", self.at)),
        }
    }
}

/// Whether `name` is an intermediate's: `w#` and digits.
fn is_intermediate(name: &str) -> bool {
    name.strip_prefix("w#").is_some_and(|k| !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()))
}

fn evaluate(formula: &str, env: &HashMap<String, f64>) -> Result<f64, String> {
    let mut reader = Reader { chars: formula.chars().collect(), at: 0, env };
    let v = reader.sum()?;
    match reader.peek() {
        None => Ok(v),
        Some(c) => Err(format!("unread `{c}` in {formula}")),
    }
}

/// Every line of `text` evaluated in order, starting from `known` (states, input, parameters,
/// gains); a name is redefined only by the law's line `u = …` (the input's symbol before it).
fn run(text: &str, known: &[(String, f64)]) -> Result<HashMap<String, f64>, String> {
    let mut env: HashMap<String, f64> = known.iter().cloned().collect();
    let defs = definitions(text);
    if !defs.iter().any(|(n, _)| n == "u") {
        return Err("no line `u = …`".into());
    }
    let mut seen = std::collections::HashSet::new();
    for (name, formula) in &defs {
        if !seen.insert(name.clone()) {
            return Err(format!("`{name}` is defined twice"));
        }
        let v = evaluate(formula, &env).map_err(|e| format!("{name} = {formula}: {e}"))?;
        env.insert(name.clone(), v);
    }
    Ok(env)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOLERANCE * (1.0 + b.abs())
}

/// `expected` (name, value) against what the text gives.
fn compare(env: &HashMap<String, f64>, expected: &[(String, f64)]) -> Result<(), String> {
    for (name, value) in expected {
        let got = env.get(name).ok_or_else(|| format!("the text defines no `{name}`"))?;
        if !close(*got, *value) {
            return Err(format!("{name}: the text gives {got}, expected {value}"));
        }
    }
    Ok(())
}

fn states(x: &[f64]) -> Vec<(String, f64)> {
    x.iter().enumerate().map(|(i, v)| (format!("x{}", i + 1), *v)).collect()
}

fn gains(alpha: &[f64]) -> Vec<(String, f64)> {
    alpha.iter().enumerate().map(|(i, a)| (format!("α_{}", i + 1), *a)).collect()
}

fn named(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect()
}

// ---- E2 (magnetic levitation) ----

fn maglev_check(text: &str, sys: &MagLev, x: [f64; 3], u_in: f64) -> Result<(), String> {
    // E2 also tracks r: its derivation ends with the tracking recursion, checked against `track`.
    let r = [0.4, -0.3, 0.2, -0.1];
    let mut known = states(&x);
    known.extend(references(&r));
    known.push(("u".into(), u_in));
    known.extend(gains(&sys.alpha));
    known.extend(named(&[("m_b", sys.m_b), ("g", sys.g), ("r_c", sys.r_c), ("c_c", sys.c_c)]));
    // The dynamics lines come before u is defined as the law: check them with the input.
    let dynamics_end = text.find("Strict-feedback").ok_or("no strict-feedback heading")?;
    let head = format!("{}  u = u\n", &text[..dynamics_end]);
    let env = run(&head, &known)?;
    let f = sys.dynamics(&x, u_in);
    compare(&env, &(0..3).map(|i| (format!("x{}'", i + 1), f[i])).collect::<Vec<_>>())?;
    let env = run(text, &known)?;
    let phi = sys.virtual_controls(&x);
    compare(
        &env,
        &[
            ("φ_1".into(), phi[1]),
            ("φ_2".into(), phi[2]),
            ("u".into(), sys.control(&x)),
            ("uʳ".into(), sys.track(&x, &r)),
        ],
    )
}

/// E2 at α = 2 in the paper's printed closed form (docs/examples.md: correct as printed).
fn maglev_paper(sys: &MagLev, x: [f64; 3]) -> Vec<(String, f64)> {
    let (m_b, g, r_c, c_c) = (sys.m_b, sys.g, sys.r_c, sys.c_c);
    let [x1, x2, x3] = x;
    let phi1 = -m_b * x1;
    let phi2 = 2.0 * c_c * m_b * g - 2.0 * c_c * x2 - 2.0 * c_c * (x2 + m_b * x1);
    let b3 = 2.0 * c_c * x2
        + 4.0 * c_c * (x3 / (2.0 * c_c) - m_b * g)
        + (x3 - 2.0 * c_c * m_b * g + 2.0 * c_c * x2 + 2.0 * c_c * (x2 + m_b * x1));
    let u = -(1.0 / (2.0 * x3.sqrt())) * (-(2.0 * r_c / c_c) * (1.0 - x1) * x3 + b3);
    named(&[("φ_1", phi1), ("φ_2", phi2), ("b_3", b3), ("u", u)])
}

fn random_maglev_state(rng: &mut StdRng) -> [f64; 3] {
    // x3 > 0: λ = 2√x3.
    [rng.random_range(-1.0..1.0), rng.random_range(-3.0..3.0), rng.random_range(1.0..200.0)]
}

#[test]
fn e2_text_reproduces_the_generated_law_and_the_paper() {
    let text = MagLev::derivation();
    let mut rng = StdRng::seed_from_u64(13);
    for alpha in [[2.0; 3], [1.0, 4.0, 9.0]] {
        let sys = MagLev { alpha, ..MagLev::paper() };
        for _ in 0..50 {
            let x = random_maglev_state(&mut rng);
            maglev_check(text, &sys, x, rng.random_range(-5.0..5.0)).unwrap();
        }
    }
    let sys = MagLev::paper();
    assert_eq!(sys.alpha, [2.0; 3]);
    let mut known = gains(&sys.alpha);
    known.extend(named(&[("m_b", sys.m_b), ("g", sys.g), ("r_c", sys.r_c), ("c_c", sys.c_c), ("u", 0.0)]));
    known.extend(references(&[0.0; 4]));
    for _ in 0..50 {
        let x = random_maglev_state(&mut rng);
        let mut with_x = known.clone();
        with_x.extend(states(&x));
        compare(&run(text, &with_x).unwrap(), &maglev_paper(&sys, x)).unwrap();
    }
    // The shape of the paper's φ_1 = −m_b·x1 at α = 2: φ_1 = −m_b·b_1 with b_1 = (α_1/2)·x1.
    let defs: HashMap<String, String> = definitions(text).into_iter().collect();
    assert_eq!(defs["φ_1"], "−m_b·b_1", "{text}");
    assert_eq!(defs["b_1"], "x1·(α_1/2)", "{text}");
    for name in ["γ_1", "ϑ_1", "γ_2", "ϑ_2", "γ_3", "λ", "b_1", "φ_1", "φ_1'", "b_2", "φ_2", "φ_2'", "b_3", "u"]
    {
        assert!(defs.contains_key(name), "no {name} in\n{text}");
    }
}

#[test]
fn a_wrong_e2_text_fails_the_check() {
    let text = MagLev::derivation();
    let sys = MagLev::paper();
    let x = [0.3, -0.5, 100.0];
    maglev_check(text, &sys, x, 1.0).unwrap();
    // A flipped sign in φ_1.
    let flipped = text.replace("φ_1 = −m_b·b_1", "φ_1 = m_b·b_1");
    assert_ne!(flipped, text);
    assert!(maglev_check(&flipped, &sys, x, 1.0).unwrap_err().contains("φ_1"));
    // A shared name whose definition is missing.
    let w1 = text.lines().find(|l| l.trim_start().starts_with("w#1 = ")).expect("E2 shares w#1");
    let missing = text.replace(&format!("{w1}\n"), "");
    assert!(maglev_check(&missing, &sys, x, 1.0).unwrap_err().contains("`w#1` is used before it is defined"));
    // The paper's closed form rejects a law with a wrong gain on b_3.
    let mut known = gains(&[2.0, 2.0, 3.0]);
    known.extend(named(&[("m_b", sys.m_b), ("g", sys.g), ("r_c", sys.r_c), ("c_c", sys.c_c), ("u", 0.0)]));
    known.extend(references(&[0.0; 4]));
    known.extend(states(&x));
    assert!(compare(&run(text, &known).unwrap(), &maglev_paper(&sys, x)).is_err());
}

// ---- the other Theorem 1 examples ----

#[test]
fn e1_and_e3_texts_reproduce_the_generated_virtual_laws_control_and_track() {
    let mut rng = StdRng::seed_from_u64(7);
    let exa2 = Exa2::paper();
    let motor = DcMotor::paper([2.0, 4.0, 8.0]);
    for _ in 0..50 {
        let x: [f64; 3] = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let r: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let mut known = states(&x);
        known.push(("u".into(), 0.0));
        known.extend(references(&r));
        known.extend(gains(&exa2.alpha));
        let env = run(Exa2::derivation(), &known).unwrap();
        let phi = exa2.virtual_controls(&x);
        let expected = [("φ_1", phi[1]), ("φ_2", phi[2]), ("u", exa2.control(&x)), ("uʳ", exa2.track(&x, &r))];
        compare(&env, &named(&expected)).unwrap();

        let mut known = states(&x);
        known.push(("u".into(), 0.0));
        known.extend(references(&r));
        known.extend(gains(&motor.alpha));
        let p = [
            ("theta_a", motor.theta_a),
            ("theta_b", motor.theta_b),
            ("theta_c", motor.theta_c),
            ("theta_d", motor.theta_d),
        ];
        known.extend(named(&p));
        let env = run(DcMotor::derivation(), &known).unwrap();
        let phi = motor.virtual_controls(&x);
        let expected = [("φ_1", phi[1]), ("φ_2", phi[2]), ("u", motor.control(&x)), ("uʳ", motor.track(&x, &r))];
        compare(&env, &named(&expected)).unwrap();
    }
}

#[test]
fn a_long_derivation_with_many_shared_names_evaluates_to_the_law() {
    // chain-7 through the library: dozens of `w_k`, wrapped sums; checked against the DAG.
    let n = 7;
    let (attr, item) = pi_codegen::chain_family(n);
    let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap();
    let text = d.derivation_text();
    assert!(definitions(text).iter().filter(|(name, _)| is_intermediate(name)).count() > 30, "{text}");
    let alpha: Vec<f64> = (1..=n).map(|m| m as f64).collect();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..20 {
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut known = states(&x);
        known.push(("u".into(), 0.0));
        known.extend(gains(&alpha));
        let env = run(text, &known).unwrap();
        let u = d.evaluate_control(&x, &|_| f64::NAN, &alpha);
        assert!(close(env["u"], u), "text {} vs law {u}", env["u"]);
    }
}

// ---- the manifold design ----

#[test]
fn manifold_texts_reproduce_phi_its_gradient_and_the_law() {
    let mut rng = StdRng::seed_from_u64(11);
    let m1 = M1 { theta_a: 0.7, alpha: 3.0 };
    let slotine = Slotine::paper();
    let wheel = Wheel { theta_m: 1.5, b: 0.4, k: 0.8, alpha: 2.0 };
    for _ in 0..50 {
        let x2: [f64; 2] = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let mut known = states(&x2);
        known.extend(named(&[("u", 0.0), ("theta_a", m1.theta_a), ("alpha", m1.alpha)]));
        let env = run(M1::derivation(), &known).unwrap();
        let grad = m1.manifold_gradient(&x2);
        let [x1, x2v] = x2;
        // docs/examples.md M1: u = −½(α−4)x1² − (α/2)x2 − 2θ_a x1⁴x2, correct as printed.
        let paper_u = -0.5 * (m1.alpha - 4.0) * x1 * x1 - m1.alpha / 2.0 * x2v - 2.0 * m1.theta_a * x1.powi(4) * x2v;
        let expected = named(&[("Φ", m1.manifold(&x2)), ("Φ_x1", grad[0]), ("Φ_x2", grad[1]), ("u", m1.control(&x2))]);
        compare(&env, &expected).unwrap();
        compare(&env, &named(&[("u", paper_u)])).unwrap();

        let x3: [f64; 3] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let mut known = states(&x3);
        let s = &slotine;
        let p = [
            ("u", 0.0),
            ("theta_a", s.theta_a),
            ("theta_b", s.theta_b),
            ("theta_c", s.theta_c),
            ("theta_d", s.theta_d),
        ];
        known.extend(named(&p));
        known.extend(named(&[("a1", s.a1), ("a2", s.a2), ("alpha", s.alpha)]));
        let env = run(Slotine::derivation(), &known).unwrap();
        compare(&env, &named(&[("Φ", s.manifold(&x3)), ("u", s.control(&x3))])).unwrap();

        let x4: [f64; 4] = [
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        let mut known = states(&x4);
        known.extend(named(&[
            ("u", 0.0),
            ("theta_m", wheel.theta_m),
            ("b", wheel.b),
            ("k", wheel.k),
            ("alpha", wheel.alpha),
        ]));
        let env = run(Wheel::derivation(), &known).unwrap();
        compare(&env, &named(&[("Φ", wheel.manifold(&x4)), ("u", wheel.control(&x4))])).unwrap();
    }
    for name in ["Φ", "Φ_x1", "Φ_x2", "L_fΦ", "L_gΦ", "u"] {
        assert!(definitions(M1::derivation()).iter().any(|(n, _)| n == name), "no {name} in\n{}", M1::derivation());
    }
}

#[pi_system(state = [x1, x2], input = u, gains = alpha, scalar = f32, dynamics = [x1.sin() + k * x2, u])]
pub struct SinglePrecision {
    pub k: f32,
    pub alpha: [f32; 2],
}

#[test]
fn f32_systems_have_the_derivation_too() {
    let text = SinglePrecision::derivation();
    let sys = SinglePrecision { k: 2.0, alpha: [3.0, 5.0] };
    let x = [0.4f32, -0.3];
    let mut known = states(&[0.4, -0.3]);
    known.extend(named(&[("u", 0.0), ("k", 2.0)]));
    known.extend(gains(&[3.0, 5.0]));
    let env = run(text, &known).unwrap();
    // f32 arithmetic: 1e-5 relative (a few dozen roundings of 6e-8 each, with margin).
    let u = f64::from(sys.control(&x));
    assert!((env["u"] - u).abs() <= 1e-5 * (1.0 + u.abs()), "text {} vs f32 law {u}", env["u"]);
    assert!(SinglePrecision::derivation_latex().to_string().contains("\\begin{align*}"));
}

// ---- LaTeX ----

/// Structural well-formedness: ASCII, balanced braces and `\left(`/`\right)` within each row,
/// one `&` per row, `align*` blocks paired and not ending in `\\`, known commands only.
fn latex_problems(latex: &str) -> Vec<String> {
    const KNOWN: [&str; 47] = [
        "frac", "cdot", "left", "right", "sin", "cos", "tan", "tanh", "sinh", "cosh", "arctan", "exp", "ln", "sqrt",
        "dot", "alpha", "gamma", "vartheta", "Psi", "theta", "lambda", "varphi", "Phi", "Omega", "nabla", "partial",
        "mathit", "mathrm", "texttt", "begin", "end", "quad", "dots", "infty", "beta", "mu", "omega", "psi", "delta",
        "sigma", "tau", "kappa", "rho", "eta", "pi", "zeta", "mathsf",
    ];
    let mut problems = Vec::new();
    if let Some(c) = latex.chars().find(|c| !c.is_ascii()) {
        problems.push(format!("non-ASCII character {c:?} (pdflatex needs ASCII)"));
    }
    let bytes: Vec<char> = latex.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == '\\' {
            let start = i + 1;
            let mut end = start;
            while end < bytes.len() && bytes[end].is_ascii_alphabetic() {
                end += 1;
            }
            let command: String = bytes[start..end].iter().collect();
            if command.is_empty() {
                let escaped = bytes.get(start).copied();
                if !matches!(escaped, Some('\\' | '&' | '_' | '{' | '}' | '%' | '$' | '#' | ',' | ';')) {
                    problems.push(format!("stray backslash before {escaped:?}"));
                }
                end = start + 1;
            } else if !KNOWN.contains(&command.as_str()) {
                problems.push(format!("unknown command \\{command}"));
            }
            i = end;
        } else {
            i += 1;
        }
    }
    let opens = latex.matches("\\begin{align*}").count();
    if opens != latex.matches("\\end{align*}").count() || opens == 0 {
        problems.push("unpaired or missing align* blocks".into());
    }
    for block in latex.split("\\begin{align*}").skip(1) {
        let Some((body, _)) = block.split_once("\\end{align*}") else { continue };
        if body.trim_end().ends_with("\\\\") {
            problems.push("a block ends with \\\\".into());
        }
        for row in body.split("\\\\\n") {
            let unescaped = row.replace("\\{", "").replace("\\}", "").replace("\\&", "");
            let mut depth = 0i32;
            for c in unescaped.chars() {
                depth += match c {
                    '{' => 1,
                    '}' => -1,
                    _ => 0,
                };
                if depth < 0 {
                    problems.push(format!("`}}` before its `{{` in {row}"));
                }
            }
            if depth != 0 {
                problems.push(format!("unbalanced braces in {row}"));
            }
            if row.matches("\\left").count() != row.matches("\\right").count() {
                problems.push(format!("unbalanced \\left/\\right in {row}"));
            }
            if unescaped.matches('&').count() != 1 {
                problems.push(format!("a row needs exactly one `&`: {row}"));
            }
        }
    }
    problems
}

#[test]
fn latex_is_well_formed_for_every_paper_system() {
    let all = [
        ("E1", Exa2::derivation_latex().to_string()),
        ("E2", MagLev::derivation_latex().to_string()),
        ("E3", DcMotor::derivation_latex().to_string()),
        ("M1", M1::derivation_latex().to_string()),
        ("M5", Slotine::derivation_latex().to_string()),
        ("M6", Wheel::derivation_latex().to_string()),
    ];
    for (name, latex) in all {
        let problems = latex_problems(&latex);
        assert!(problems.is_empty(), "{name}: {problems:?}\n{latex}");
    }
    let latex = MagLev::derivation_latex().to_string();
    for piece in ["\\varphi_{1} &= -m_{b} \\cdot b_{1}", "\\frac{x_{2}}{m_{b}}", "\\sqrt{x_{3}}", "u &= "] {
        assert!(latex.contains(piece), "no {piece} in\n{latex}");
    }
}

#[test]
fn the_latex_checks_catch_broken_latex() {
    let latex = MagLev::derivation_latex().to_string();
    assert!(latex_problems(&latex).is_empty());
    assert!(!latex_problems(&latex.replacen("\\frac{x_{2}}{m_{b}}", "\\frac{x_{2}{m_{b}}", 1)).is_empty());
    assert!(!latex_problems(&latex.replacen("\\sqrt", "\\squareroot", 1)).is_empty());
    assert!(!latex_problems(&latex.replacen("\\right)", "", 1)).is_empty());
    assert!(!latex_problems(&latex.replacen("\\end{align*}", "", 1)).is_empty());
    assert!(!latex_problems(&latex.replacen("m_{b}", "m_{β}", 1)).is_empty());
}

/// Runs pdflatex on the example's document; `None` when pdflatex is not installed.
fn pdflatex(name: &str, body: impl std::fmt::Display) -> Option<Result<(), String>> {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("derivation-latex");
    std::fs::create_dir_all(&dir).ok()?;
    let tex = dir.join(format!("{name}.tex"));
    std::fs::write(&tex, derivation_example::document(name, body)).ok()?;
    let output = std::process::Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error"])
        .arg(&tex)
        .current_dir(&dir)
        .output()
        .ok()?;
    let log = String::from_utf8_lossy(&output.stdout).to_string();
    Some(if output.status.success() && !log.contains("Undefined control sequence") {
        Ok(())
    } else {
        Err(log.lines().filter(|l| l.starts_with('!') || l.starts_with("l.")).collect::<Vec<_>>().join("\n"))
    })
}

#[test]
fn latex_compiles_with_pdflatex_where_installed() {
    let Some(result) = pdflatex("maglev", MagLev::derivation_latex()) else {
        // The structural checks above still run; CI installs texlive-latex-base.
        eprintln!("pdflatex not found: skipping the compile check (apt-get install texlive-latex-base)");
        return;
    };
    result.unwrap();
    pdflatex("wheel", Wheel::derivation_latex()).unwrap().unwrap();
    pdflatex("dcmotor", DcMotor::derivation_latex()).unwrap().unwrap();
    pdflatex("chain", ChainOfThree::derivation_latex()).unwrap().unwrap();
    pdflatex("forwarding", Forwarding::derivation_latex()).unwrap().unwrap();
    pdflatex("attitude", pi_control::multi_input::Attitude::derivation_latex()).unwrap().unwrap();
    pdflatex("motorload", pi_control::paper::MotorLoad::adaptive_derivation_latex()).unwrap().unwrap();
    pdflatex("slotineunknown", pi_control::paper::SlotineUnknown::adaptive_derivation_latex()).unwrap().unwrap();
    // And it fails on a broken document, so the check is real.
    let broken = MagLev::derivation_latex().to_string().replacen("\\sqrt", "\\squareroot", 1);
    assert!(pdflatex("broken", &broken).unwrap().is_err());
}

#[test]
fn the_gallery_example_writes_e2s_derivation() {
    let path = derivation_example::write_document().unwrap();
    assert_eq!(path, derivation_example::tex_path());
    let written = std::fs::read_to_string(path).unwrap();
    assert!(written.starts_with("\\documentclass{article}\n\\usepackage{amsmath}"));
    assert!(written.trim_end().ends_with("\\end{document}"));
    assert!(written.contains(&MagLev::derivation_latex().to_string()));
}

// ---- the relative-degree chain and the damping design ----

#[pi_system(state = [x1, x2, x3, z], input = u, manifold = x1, rate = alpha,
    dynamics = [x2 + x1 * z, x3 + x1 * x1, (1.0 + x1 * x1) * u + z.sin(), -z + x1 * x2])]
pub struct ChainOfThree {
    pub alpha: [f64; 3],
}

#[pi_system(state = [x1, x2], input = u,
    storage = 0.5 * x2 * x2 + 0.5 * (x1 + x2 + x2.powi(3) / 3.0).powi(2), nominal = -k * x2,
    dynamics = [x2 - x2 * x2 * u, u])]
pub struct Forwarding {
    pub k: f64,
}

#[test]
fn chain_and_damping_texts_reproduce_their_laws() {
    let mut rng = StdRng::seed_from_u64(5);
    let chain = ChainOfThree { alpha: [2.0, 6.0, 10.0] };
    let damped = Forwarding { k: 1.5 };
    for _ in 0..50 {
        let x: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let mut known = states(&x[..3]);
        known.extend(named(&[("z", x[3]), ("u", 0.0)]));
        known.extend(gains(&chain.alpha));
        let env = run(ChainOfThree::derivation(), &known).unwrap();
        let psi = chain.manifolds(&x);
        let expected = named(&[("Ψ_1", psi[0]), ("Ψ_2", psi[1]), ("Ψ_3", psi[2]), ("u", chain.control(&x))]);
        compare(&env, &expected).unwrap();

        let y: [f64; 2] = [x[0], x[1]];
        let mut known = states(&y);
        known.extend(named(&[("u", 0.0), ("k", damped.k)]));
        let env = run(Forwarding::derivation(), &known).unwrap();
        let expected = named(&[
            ("S", damped.storage(&y)),
            ("u0", -damped.k * y[1]),
            ("u", damped.control(&y)),
            ("S'", damped.storage_rate(&y)),
        ]);
        compare(&env, &expected).unwrap();
    }
    for latex in [ChainOfThree::derivation_latex().to_string(), Forwarding::derivation_latex().to_string()] {
        let problems = latex_problems(&latex);
        assert!(problems.is_empty(), "{problems:?}\n{latex}");
    }
}

// ---- tracking: the `track` law's steps ----

#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, reference = r,
    dynamics = [x1.sin() + (2.0 + x1.cos()) * x2, x3 - k * x2, (1.0 + x3 * x3) * u])]
pub struct TrackingChain {
    pub k: f64,
    pub alpha: [f64; 3],
}

#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 - r - r.dot(), rate = alpha, reference = r,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
pub struct TrackingRelativeDegree2 {
    pub alpha: [f64; 2],
}

#[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 - r, rate = alpha, reference = r,
    dynamics = [-x1 + x2, x1 * x1 + u])]
pub struct TrackingManifold {
    pub alpha: f64,
}

/// `r`, `r'`, `r''`, … as the text names them.
fn references(r: &[f64]) -> Vec<(String, f64)> {
    r.iter().enumerate().map(|(k, v)| (format!("r{}", "'".repeat(k)), *v)).collect()
}

#[test]
fn tracking_texts_reproduce_track() {
    let mut rng = StdRng::seed_from_u64(17);
    let t1 = TrackingChain { k: 0.7, alpha: [2.0, 4.0, 6.0] };
    let chain = TrackingRelativeDegree2 { alpha: [3.0, 5.0] };
    let manifold = TrackingManifold { alpha: 4.0 };
    for _ in 0..50 {
        let x: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let r: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));

        let mut known = states(&x);
        known.extend(named(&[("u", 0.0), ("k", t1.k)]));
        known.extend(gains(&t1.alpha));
        known.extend(references(&r));
        let env = run(TrackingChain::derivation(), &known).unwrap();
        let expected = named(&[("u", t1.control(&x)), ("uʳ", t1.track(&x, &r))]);
        compare(&env, &expected).unwrap();

        let mut known = states(&x);
        known.push(("u".into(), 0.0));
        known.extend(gains(&chain.alpha));
        known.extend(references(&r));
        let env = run(TrackingRelativeDegree2::derivation(), &known).unwrap();
        compare(&env, &named(&[("u", chain.control(&x)), ("uʳ", chain.track(&x, &r))])).unwrap();

        let y = [x[0], x[1]];
        let mut known = states(&y);
        known.extend(named(&[("u", 0.0), ("alpha", manifold.alpha)]));
        known.extend(references(&r[..2]));
        let env = run(TrackingManifold::derivation(), &known).unwrap();
        let rr = [r[0], r[1]];
        compare(&env, &named(&[("u", manifold.control(&y)), ("uʳ", manifold.track(&y, &rr))])).unwrap();
    }
    for latex in [
        TrackingChain::derivation_latex().to_string(),
        TrackingRelativeDegree2::derivation_latex().to_string(),
        TrackingManifold::derivation_latex().to_string(),
    ] {
        let problems = latex_problems(&latex);
        assert!(problems.is_empty(), "{problems:?}\n{latex}");
    }
    if let Some(result) = pdflatex("tracking", TrackingChain::derivation_latex()) {
        result.unwrap();
    }
}

// ---- names that cannot collide, sums without `+ −`, the summary of a long derivation ----

/// A state `w1` and a parameter `w_1`: the intermediates' names must differ from both.
#[pi_system(state = [w1, x2, x3], input = u, gains = alpha,
    dynamics = [w_1 * w1.sin() + (2.0 + w1.cos()) * x2, w1 * x2.tanh() + (1.0 + x2 * x2) * x3, x3.sin() + u])]
pub struct NamedLikeIntermediates {
    pub w_1: f64,
    pub alpha: [f64; 3],
}

#[test]
fn intermediates_cannot_be_spelled_by_the_systems_names() {
    let text = NamedLikeIntermediates::derivation();
    let defs = definitions(text);
    let intermediates: Vec<&String> = defs.iter().map(|(n, _)| n).filter(|n| is_intermediate(n)).collect();
    assert!(!intermediates.is_empty(), "{text}");
    for name in &intermediates {
        // Not a Rust identifier, so no state, parameter or gain is named so.
        assert!(syn::parse_str::<syn::Ident>(name).is_err(), "{name} parses as an identifier");
    }
    // And the text still reads back as the law, with the user's w1 and w_1 as values.
    let sys = NamedLikeIntermediates { w_1: 0.7, alpha: [3.0, 5.0, 4.0] };
    let mut rng = StdRng::seed_from_u64(29);
    for _ in 0..20 {
        let x: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let mut known = named(&[("w1", x[0]), ("x2", x[1]), ("x3", x[2]), ("w_1", sys.w_1), ("u", 0.0)]);
        known.extend(gains(&sys.alpha));
        let env = run(text, &known).unwrap();
        compare(&env, &named(&[("u", sys.control(&x))])).unwrap();
    }
    // In LaTeX the intermediates are sans-serif, which no name of the system renders as.
    let latex = NamedLikeIntermediates::derivation_latex().to_string();
    assert!(latex.contains("\\mathsf{w}_{1} &= "), "{latex}");
    assert!(latex_problems(&latex).is_empty(), "{:?}", latex_problems(&latex));
    // The companion: a reader that took `w#1` for the state w1 would get another law (`w#12`
    // and the like left alone, and w#1's own line dropped).
    let renamed: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("w#1 = "))
        .map(|l| {
            let mut out = String::new();
            let mut rest = l;
            while let Some(at) = rest.find("w#1") {
                let next = rest[at + 3..].chars().next();
                out.push_str(&rest[..at]);
                out.push_str(if next.is_some_and(|c| c.is_ascii_digit()) { "w#1" } else { "w1" });
                rest = &rest[at + 3..];
            }
            out + rest + "\n"
        })
        .collect();
    assert!(renamed != text && !renamed.contains("w#1 ") && !renamed.contains("w#1·"), "{renamed}");
    let x = [0.3, -0.2, 0.4];
    let mut known = named(&[("w1", x[0]), ("x2", x[1]), ("x3", x[2]), ("w_1", sys.w_1), ("u", 0.0)]);
    known.extend(gains(&sys.alpha));
    let u = sys.control(&x);
    let wrong = run(&renamed, &known).and_then(|env| compare(&env, &named(&[("u", u)])));
    assert!(wrong.is_err(), "w#1 read as w1 went unnoticed");
}

mod ten_state {
    include!("../benches/fixtures/ten_state.rs");
}
use ten_state::TenState;

/// The top-level terms of a formula (split at ` + ` and ` − ` outside brackets).
fn top_level_terms(formula: &str) -> Vec<String> {
    let mut terms = vec![String::new()];
    let mut depth = 0i32;
    let chars: Vec<char> = formula.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        depth += match c {
            '(' => 1,
            ')' => -1,
            _ => 0,
        };
        if depth == 0 && c == ' ' && matches!(chars.get(i + 1), Some('+' | '−')) && chars.get(i + 2) == Some(&' ') {
            terms.push(String::new());
            i += 3;
            continue;
        }
        terms.last_mut().unwrap().push(c);
        i += 1;
    }
    terms
}

#[test]
fn the_ten_state_derivation_reads_back_as_its_laws_and_starts_with_a_summary() {
    let text = TenState::derivation();
    let sys = TenState { k: 0.5, c: 0.3, alpha: [2.0, 3.0, 2.5, 4.0, 3.0, 2.0, 3.5, 2.0, 3.0, 4.0] };
    // The summary: sizes, the parts by line, the shared intermediates.
    let head: Vec<&str> = text.lines().take_while(|l| !l.is_empty()).collect();
    assert!(head[0].starts_with("Summary: ") && head[0].contains("intermediates w#1…w#"), "{}", head.join("\n"));
    assert!(head[0].contains(" of them are shared") && head[0].contains("The most used: w"), "{}", head[0]);
    let lines: Vec<&str> = text.lines().collect();
    for part in head.iter().filter(|l| l.starts_with("- line ")) {
        // Each part's line number points at its heading.
        let number: usize = part["- line ".len()..].split(':').next().unwrap().parse().unwrap();
        let after = part.split_once(": ").unwrap().1;
        let title = match after.rsplit_once(" (") {
            Some((title, count)) if count.ends_with(" definitions)") || count == "1 definition)" => title,
            _ => after,
        };
        assert!(!after.ends_with("(0 definitions)") && !after.ends_with("(1 definitions)"), "{part}");
        assert!(lines[number - 1].starts_with(title), "{part}: line {number} is {:?}", lines[number - 1]);
    }
    assert!(head.len() >= 6, "a part per heading: {}", head.join("\n"));
    // No `+ −`, and no term twice at the top level of a formula.
    for (name, formula) in definitions(text) {
        assert!(!formula.contains("+ −") && !formula.contains("− −"), "{name} = {formula}");
        let terms = top_level_terms(&formula);
        for (i, t) in terms.iter().enumerate() {
            let t = t.trim_start_matches('−');
            assert!(!terms[..i].iter().any(|u| u.trim_start_matches('−') == t), "{name} = {formula}: {t} twice");
        }
    }
    // Read back, the 3,000-odd lines give the generated control and track.
    let mut rng = StdRng::seed_from_u64(41);
    for _ in 0..10 {
        let x: [f64; 10] = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
        let r: [f64; 11] = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
        let mut known = states(&x);
        known.extend(references(&r));
        known.extend(named(&[("u", 0.0), ("k", sys.k), ("c", sys.c)]));
        known.extend(gains(&sys.alpha));
        let env = run(text, &known).unwrap();
        compare(&env, &named(&[("u", sys.control(&x)), ("uʳ", sys.track(&x, &r))])).unwrap();
    }
    let latex = TenState::derivation_latex().to_string();
    assert!(latex.starts_with("Summary: "), "{}", &latex[..200]);
    assert!(latex_problems(&latex).is_empty(), "{:?}", latex_problems(&latex));
    if let Some(result) = pdflatex("tenstate", &latex) {
        result.unwrap();
    }
}

#[test]
fn the_readability_checks_catch_a_repeated_term_and_a_plus_minus() {
    // The companion: the checks above must see what they look for.
    assert_eq!(top_level_terms("a·(b + c) − w#5 + w#5"), ["a·(b + c)", "w#5", "w#5"]);
    let formula = "x1 + −x2";
    assert!(formula.contains("+ −"));
    let terms = top_level_terms("w#5 + x1 − w#5");
    assert!(terms.iter().enumerate().any(|(i, t)| terms[..i].contains(t)));
}

// ---- derivation_latex(): rendered at run time from the text, against the macro's printer ----

/// A `#[pi_system]` declaration read from a source file: (struct name, attribute, struct).
type Declaration = (String, proc_macro2::TokenStream, proc_macro2::TokenStream);

/// `in_f64_and_f32! { #[pi_system(…)] /// doc pub struct Name / Name32 { pub p, pub alpha: [3], } }`
/// (src/paper.rs), read as the f64 struct that macro declares.
struct InF64AndF32(Declaration);

impl syn::parse::Parse for InF64AndF32 {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<Self> {
        let attrs = input.call(syn::Attribute::parse_outer)?;
        input.parse::<syn::Token![pub]>()?;
        input.parse::<syn::Token![struct]>()?;
        let name: syn::Ident = input.parse()?;
        input.parse::<syn::Token![/]>()?;
        input.parse::<syn::Ident>()?;
        let body;
        syn::braced!(body in input);
        let mut fields = Vec::new();
        while !body.is_empty() {
            body.call(syn::Attribute::parse_outer)?;
            body.parse::<syn::Token![pub]>()?;
            let field: syn::Ident = body.parse()?;
            if body.peek(syn::Token![:]) {
                body.parse::<syn::Token![:]>()?;
                let len;
                syn::bracketed!(len in body);
                let len: syn::LitInt = len.parse()?;
                fields.push(quote::quote!(pub #field: [f64; #len]));
            } else {
                fields.push(quote::quote!(pub #field: f64));
            }
            body.parse::<syn::Token![,]>()?;
        }
        let attr = pi_system_attribute(&attrs).ok_or_else(|| input.error("no #[pi_system]"))?;
        Ok(InF64AndF32((name.to_string(), attr, quote::quote!(pub struct #name { #(#fields),* }))))
    }
}

fn pi_system_attribute(attrs: &[syn::Attribute]) -> Option<proc_macro2::TokenStream> {
    attrs.iter().find(|a| a.path().is_ident("pi_system")).and_then(|a| match &a.meta {
        syn::Meta::List(list) => Some(list.tokens.clone()),
        _ => None,
    })
}

/// Every `#[pi_system]` declaration of a source file (structs, and `in_f64_and_f32!`).
fn declarations(source: &str) -> Vec<Declaration> {
    let file = syn::parse_file(source).expect("the source parses");
    let mut out = Vec::new();
    for item in file.items {
        match item {
            syn::Item::Struct(mut s) => {
                if let Some(attr) = pi_system_attribute(&s.attrs) {
                    s.attrs.retain(|a| !a.path().is_ident("pi_system"));
                    out.push((s.ident.to_string(), attr, quote::quote!(#s)));
                }
            }
            syn::Item::Macro(m) if m.mac.path.is_ident("in_f64_and_f32") => {
                out.push(m.mac.parse_body::<InF64AndF32>().expect("an in_f64_and_f32! declaration").0);
            }
            _ => {}
        }
    }
    out
}

/// The macro's own LaTeX of a declaration (its `derivation_latex`, or the adaptive one), after
/// checking that its text is the generated one (so the declaration is the system's).
fn reference_latex(declarations: &[Declaration], name: &str, text: &str, adaptive: bool) -> String {
    let (_, attr, item) = declarations.iter().find(|(n, ..)| n == name).unwrap_or_else(|| panic!("no declaration of {name}"));
    let d = pi_codegen::Derivation::from_tokens(attr.clone(), item.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (reference_text, latex) = if adaptive {
        (d.adaptive_derivation_text().unwrap(), d.adaptive_derivation_latex().unwrap())
    } else {
        (d.derivation_text(), d.derivation_latex())
    };
    assert_eq!(reference_text, text, "{name}: the declaration read is not the system's");
    latex.to_string()
}

/// `rendered` against `printed`, showing where they first differ.
fn same_latex(name: &str, rendered: &str, printed: &str) -> Result<(), String> {
    if rendered == printed {
        return Ok(());
    }
    let at = rendered.bytes().zip(printed.bytes()).take_while(|(a, b)| a == b).count();
    let context = |s: &str| s.char_indices().filter(|(i, _)| i + 120 >= at && *i <= at + 120).map(|(_, c)| c).collect::<String>();
    Err(format!("{name}: the rendered LaTeX differs at byte {at}:\n{}\n---- the macro printed ----\n{}", context(rendered), context(printed)))
}

/// What the runtime renders `text` into with the tables pi-codegen gives the generated code.
fn rendered(text: &str, d: &pi_codegen::Derivation) -> String {
    let leak = |s: &str| -> &'static str { Box::leak(s.to_string().into_boxed_str()) };
    let (names, prose) = d.derivation_latex_tables();
    let names: Vec<(&'static str, &'static str)> = names.iter().map(|(n, l)| (leak(n), leak(l))).collect();
    let prose: Vec<&'static str> = prose.iter().map(|p| leak(p)).collect();
    pi_runtime::derivation::Latex::new(leak(text), Box::leak(names.into_boxed_slice()), Box::leak(prose.into_boxed_slice()))
        .to_string()
}

#[test]
fn the_rendered_latex_is_the_macros_latex_for_every_system() {
    use pi_control::multi_input::{Attitude, Pmsm, Unicycle};
    use pi_control::paper::*;
    let paper = declarations(include_str!("../src/paper.rs"));
    let several = declarations(include_str!("../src/multi_input.rs"));
    let here = declarations(include_str!("derivation.rs"));
    let ten = declarations(include_str!("../benches/fixtures/ten_state.rs"));
    macro_rules! systems {
        ($($decls:ident: $($name:ident)*;)*) => {
            vec![$($((stringify!($name), &$decls, $name::derivation(), $name::derivation_latex().to_string(), false),)*)*]
        };
    }
    let mut all = systems! {
        paper: Exa2 MagLev DcMotor M1 M2 M3 M4 Slotine SlotineTracking Wheel M7 W2a W2b NormalForm Sepulchre
            Interlaced Chain7 LevLoad SlotineUnknown SlotineTrackingUnknown MotorLoad;
        several: Attitude Pmsm Unicycle;
        here: SinglePrecision ChainOfThree Forwarding TrackingChain TrackingRelativeDegree2 TrackingManifold
            NamedLikeIntermediates;
        ten: TenState;
    };
    macro_rules! adaptive {
        ($($name:ident)*) => {
            $(all.push((stringify!($name), &paper, $name::adaptive_derivation(), $name::adaptive_derivation_latex().to_string(), true));)*
        };
    }
    adaptive!(LevLoad SlotineUnknown SlotineTrackingUnknown MotorLoad);
    // Every system declared in this file and in src/paper.rs is compared.
    for (name, ..) in here.iter().chain(&paper) {
        assert!(all.iter().any(|(n, ..)| n == name), "{name} is not compared");
    }
    let mut failures = Vec::new();
    for (name, decls, text, latex, adaptive) in &all {
        if let Err(e) = same_latex(name, latex, &reference_latex(decls, name, text, *adaptive)) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    // And the chain family through pi-codegen, to chain-12's thousand intermediates.
    for n in 1..=12 {
        let (attr, item) = pi_codegen::chain_family(n);
        let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap();
        same_latex(&format!("chain-{n}"), &rendered(d.derivation_text(), &d), d.derivation_latex()).unwrap();
    }
}

#[test]
fn a_changed_operator_or_name_changes_the_rendered_latex() {
    // The companion: the comparison above sees a one-character change of the text.
    let d = pi_codegen::Derivation::from_tokens(
        "state = [x1, x2, x3], input = u, gains = alpha, dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, \
         -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u]"
            .parse()
            .unwrap(),
        "pub struct E2 { pub m_b: f64, pub g: f64, pub r_c: f64, pub c_c: f64, pub alpha: [f64; 3] }".parse().unwrap(),
    )
    .unwrap();
    let text = d.derivation_text();
    same_latex("E2", &rendered(text, &d), d.derivation_latex()).unwrap();
    for (from, to, piece) in [
        ("φ_1 = −m_b·b_1", "φ_1 = −m_b / b_1", "\\varphi_{1} &= -\\frac{m_{b}}{b_{1}}"),
        ("x1' = x2 / m_b", "x1' = x2·m_b", "\\dot{x}_{1} &= x_{2} \\cdot m_{b}"),
        ("x1' = x2 / m_b", "x1' = x2 / g", "\\dot{x}_{1} &= \\frac{x_{2}}{g}"),
    ] {
        let changed = text.replacen(from, to, 1);
        assert_ne!(changed, text, "no `{from}` in\n{text}");
        let latex = rendered(&changed, &d);
        assert!(same_latex("E2 changed", &latex, d.derivation_latex()).is_err(), "{from} → {to} went unnoticed");
        assert!(latex.contains(piece), "no {piece} in\n{latex}");
    }
}
