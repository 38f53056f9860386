//! Size and build cost of the derivation: for chain-n, the op count of the emitted `control`
//! (`pi_codegen::Derivation::control_op_count`), the DAG size, and the time the codegen library
//! takes to derive it (`Derivation::from_tokens`) and to expand the whole attribute
//! (`pi_codegen::expand`, i.e. everything the proc-macro does), n = 1.. until one derivation
//! takes more than a few seconds.
//!
//!   cargo bench --bench derive                       # table on stdout
//!   cargo bench --bench derive -- --write FILE.tsv   # also write the table (benches/report.sh)
//!   cargo bench --bench derive -- --smoke            # n = 1..12, one run each (CI)
//!   cargo bench --bench derive -- --max N            # stop at n = N
//!   cargo bench --bench derive -- --expansion [--write FILE.tsv] [--sources DIR]
//!       # the 10-state system and chain-12: expanded bytes, `let`s, `expand` time, and per
//!       # generated method its share with --detail (benches/expansion.sh); --sources writes each
//!       # declaration as the lib.rs of a crate, for the clean-build measurement; --dump writes
//!       # the derivation text, LaTeX and expanded code
use std::time::{Duration, Instant};

struct Row {
    n: usize,
    ops: usize,
    dag: usize,
    derive_min: Duration,
    derive_median: Duration,
    expand_min: Duration,
    reps: usize,
    depth: usize,
    lets: usize,
}

/// (deepest nesting of delimited groups, number of `let` statements) in the emitted straight
/// line of `control`.
fn control_shape(ts: &proc_macro2::TokenStream) -> (usize, usize) {
    use proc_macro2::TokenTree;
    fn depth(ts: &proc_macro2::TokenStream) -> usize {
        ts.clone().into_iter().map(|t| match t {
            TokenTree::Group(g) => 1 + depth(&g.stream()),
            _ => 0,
        }).max().unwrap_or(0)
    }
    fn lets(ts: &proc_macro2::TokenStream) -> usize {
        ts.clone().into_iter().map(|t| match t {
            TokenTree::Group(g) => lets(&g.stream()),
            TokenTree::Ident(i) if i == "let" => 1,
            _ => 0,
        }).sum()
    }
    // find `fn <name>` and the body group that follows it
    fn find(ts: &proc_macro2::TokenStream, name: &str) -> Option<proc_macro2::TokenStream> {
        let toks: Vec<TokenTree> = ts.clone().into_iter().collect();
        for (i, t) in toks.iter().enumerate() {
            if let TokenTree::Ident(id) = t {
                if id == name && i > 0 && matches!(&toks[i - 1], TokenTree::Ident(f) if f == "fn") {
                    return toks[i + 1..].iter().find_map(|t| match t {
                        TokenTree::Group(g) if g.delimiter() == proc_macro2::Delimiter::Brace => Some(g.stream()),
                        _ => None,
                    });
                }
            }
            if let TokenTree::Group(g) = t {
                if let Some(b) = find(&g.stream(), name) {
                    return Some(b);
                }
            }
        }
        None
    }
    // `control`'s straight line is the regulation law's shared method, where there is one: the
    // plant's own, or the staged law's per-call one that the plant's `control` calls.
    match find(ts, "__pi_regulation").or_else(|| find(ts, "__pi_control")).or_else(|| find(ts, "control")) {
        Some(body) => (depth(&body), lets(&body)),
        None => (0, 0),
    }
}

fn measure(n: usize, smoke: bool) -> Row {
    let (attr, item) = pi_codegen::chain_family(n);
    let mut times = Vec::new();
    let mut first = None;
    let start = Instant::now();
    loop {
        let (a, i) = (attr.clone(), item.clone());
        let t = Instant::now();
        let d = pi_codegen::Derivation::from_tokens(a, i)
            .unwrap_or_else(|e| panic!("chain-{n}: derivation failed: {e}"));
        times.push(t.elapsed());
        first.get_or_insert(d);
        let spent = start.elapsed();
        if smoke || times.len() >= 21 || (times.len() >= 3 && spent > Duration::from_millis(700)) || spent > Duration::from_secs(4) {
            break;
        }
    }
    let d = first.unwrap();
    assert_eq!(d.state_dim(), n);
    let (depth, lets) = control_shape(&d.to_tokens());
    let mut expand_min = Duration::MAX;
    for _ in 0..if smoke { 1 } else { times.len().min(5) } {
        let (a, i) = (attr.clone(), item.clone());
        let t = Instant::now();
        let ts = pi_codegen::expand(a, i);
        expand_min = expand_min.min(t.elapsed());
        assert!(!ts.to_string().contains("compile_error"), "chain-{n}: expand reported an error");
    }
    times.sort();
    Row {
        n,
        ops: d.control_op_count(),
        dag: d.dag_size(),
        derive_min: times[0],
        derive_median: times[times.len() / 2],
        expand_min,
        reps: times.len(),
        depth,
        lets,
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// E1–E3 (pi_control::paper) as attribute and item tokens.
fn paper_tokens() -> Vec<(&'static str, proc_macro2::TokenStream, proc_macro2::TokenStream)> {
    let parse = |s: &str| -> proc_macro2::TokenStream { s.parse().unwrap() };
    vec![
        ("E1", parse("state = [x1, x2, x3], input = u, gains = alpha, dynamics = [-x1.powi(3) + x2, x3, u]"), parse("pub struct E1 { pub alpha: [f64; 3] }")),
        (
            "E2",
            parse("state = [x1, x2, x3], input = u, gains = alpha, dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u]"),
            parse("pub struct E2 { pub m_b: f64, pub g: f64, pub r_c: f64, pub c_c: f64, pub alpha: [f64; 3] }"),
        ),
        (
            "E3",
            parse("state = [x1, x2, x3], input = u, gains = alpha, dynamics = [x2, x3 - theta_a * x1.sin() - theta_b * x2, -theta_c * x2 - theta_d * x3 + u]"),
            parse("pub struct E3 { pub theta_a: f64, pub theta_b: f64, pub theta_c: f64, pub theta_d: f64, pub alpha: [f64; 3] }"),
        ),
    ]
}

/// `--staged`: per-call operations of `control` unstaged and after each staging level, for
/// E1–E3 and chain-1..12, and the time of the whole expansion (which now includes staging).
fn staged_table(write: Option<String>) {
    let mut cases = paper_tokens();
    for n in 1..=12 {
        let (a, i) = pi_codegen::chain_family(n);
        cases.push((Box::leak(format!("chain-{n}").into_boxed_str()), a, i));
    }
    let mut tsv = String::from("system\tunstaged\tsplit\tcancel\tcollect\tstaged\texpand_ms\n");
    println!("{:<9} {:>9} {:>7} {:>7} {:>8} {:>7} {:>10}", "system", "unstaged", "split", "cancel", "collect", "staged", "expand ms");
    for (name, attr, item) in cases {
        let d = pi_codegen::Derivation::from_tokens(attr.clone(), item.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let [split, cancel, collect] = d.staged_op_counts();
        let mut best = Duration::MAX;
        for _ in 0..5 {
            let t = Instant::now();
            let ts = pi_codegen::expand(attr.clone(), item.clone());
            best = best.min(t.elapsed());
            assert!(!ts.to_string().contains("compile_error"), "{name}: expand reported an error");
        }
        let (unstaged, staged) = (d.control_op_count(), d.staged_op_count());
        println!("{name:<9} {unstaged:>9} {split:>7} {cancel:>7} {collect:>8} {staged:>7} {:>10.2}", ms(best));
        tsv += &format!("{name}\t{unstaged}\t{split}\t{cancel}\t{collect}\t{staged}\t{:.2}\n", ms(best));
    }
    if let Some(path) = write {
        std::fs::write(&path, tsv).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("wrote {path}");
    }
}

/// The declaration of `benches/fixtures/ten_state.rs` as `(attr, item)` tokens: the struct that
/// carries `#[pi_system(…)]`, the attribute's arguments split off.
fn ten_state_tokens() -> (proc_macro2::TokenStream, proc_macro2::TokenStream) {
    let file: syn::File = syn::parse_str(include_str!("fixtures/ten_state.rs")).expect("ten_state.rs parses");
    for item in file.items {
        if let syn::Item::Struct(mut s) = item {
            if let Some(at) = s.attrs.iter().position(|a| a.path().is_ident("pi_system")) {
                let attr = s.attrs.remove(at);
                let syn::Meta::List(list) = attr.meta else { panic!("#[pi_system(…)] takes a list") };
                return (list.tokens, quote::ToTokens::to_token_stream(&s));
            }
        }
    }
    panic!("no #[pi_system] struct in ten_state.rs")
}

/// CPU time (user + system) this thread has run, from /proc/thread-self/stat (Linux, in clock
/// ticks of 10 ms), so a timing is not inflated by other jobs on a shared machine. `None` where
/// the file is missing.
fn thread_cpu() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // The fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    Some(Duration::from_millis(ticks * 10))
}

/// Σ `leaf(t)` over the leaf tokens `t` (identifiers, punctuation, literals) anywhere in `ts`.
fn sum_over_leaves(ts: &proc_macro2::TokenStream, leaf: &dyn Fn(&proc_macro2::TokenTree) -> usize) -> usize {
    use proc_macro2::TokenTree;
    ts.clone()
        .into_iter()
        .map(|t| match t {
            TokenTree::Group(g) => sum_over_leaves(&g.stream(), leaf),
            t => leaf(&t),
        })
        .sum()
}

/// `let`s anywhere in `ts`.
fn count_lets(ts: &proc_macro2::TokenStream) -> usize {
    sum_over_leaves(ts, &|t| matches!(t, proc_macro2::TokenTree::Ident(i) if i == "let") as usize)
}

/// Leaf tokens (identifiers, punctuation, literals) anywhere in `ts`: a string literal, however
/// long, is one.
fn count_tokens(ts: &proc_macro2::TokenStream) -> usize {
    sum_over_leaves(ts, &|_| 1)
}

/// Bytes of the string literals in `ts` (doc comments, the derivation text and LaTeX), as
/// `to_string` prints them.
fn string_bytes(ts: &proc_macro2::TokenStream) -> usize {
    sum_over_leaves(ts, &|t| match t {
        proc_macro2::TokenTree::Literal(l) => {
            let text = l.to_string();
            if text.starts_with('"') || text.starts_with("r\"") || text.starts_with("r#") { text.len() } else { 0 }
        }
        _ => 0,
    })
}

/// Each `fn` in `ts` (at any depth, innermost items counted in their own right and in the
/// item around them) with the bytes and `let`s of its body: `(name, bytes, lets)`.
fn functions(ts: &proc_macro2::TokenStream, owner: &str, out: &mut Vec<(String, usize, usize)>) {
    use proc_macro2::TokenTree;
    let toks: Vec<TokenTree> = ts.clone().into_iter().collect();
    let mut owner = owner.to_string();
    for (i, t) in toks.iter().enumerate() {
        if let TokenTree::Ident(id) = t {
            if (id == "impl" || id == "struct") && i + 1 < toks.len() {
                // `impl Trait<…> for Name` / `impl Name`: the owner is the last identifier before the body.
                let body = toks[i + 1..].iter().position(|t| matches!(t, TokenTree::Group(g) if g.delimiter() == proc_macro2::Delimiter::Brace));
                if let Some(b) = body {
                    let head: Vec<String> = toks[i + 1..i + 1 + b].iter().filter_map(|t| match t {
                        TokenTree::Ident(x) => Some(x.to_string()),
                        _ => None,
                    }).collect();
                    let is_trait = head.iter().any(|h| h == "for");
                    let name = head.last().cloned().unwrap_or_default();
                    let tr = head.iter().rev().skip_while(|h| *h != "for").nth(1).cloned();
                    owner = match (is_trait, tr) {
                        (true, Some(tr)) => format!("{name} as {tr}"),
                        _ => name,
                    };
                }
            }
            if id == "fn" {
                if let Some(TokenTree::Ident(name)) = toks.get(i + 1) {
                    let body = toks[i + 2..].iter().find_map(|t| match t {
                        TokenTree::Group(g) if g.delimiter() == proc_macro2::Delimiter::Brace => Some(g.stream()),
                        _ => None,
                    });
                    if let Some(body) = body {
                        out.push((format!("{owner}::{name}"), body.to_string().len(), count_lets(&body)));
                    }
                }
            }
        }
        if let TokenTree::Group(g) = t {
            functions(&g.stream(), &owner, out);
        }
    }
}

/// `--expansion`: the 10-state system (benches/fixtures/ten_state.rs) and chain-12.
fn expansion(write: Option<String>, sources: Option<String>, dump: Option<String>, detail: bool) {
    let cases = [("ten-state", ten_state_tokens()), ("chain-12", pi_codegen::chain_family(12))];
    let mut tsv = String::from("system\tbytes\tcode_bytes\ttokens\tlets\texpand_min_ms\texpand_median_ms\texpand_cpu_ms\treps\tcontrol_ops\tstaged_ops\ttrack_ops\tstaged_track_ops\tderivation_lines\n");
    println!("{:<10} {:>10} {:>10} {:>8} {:>14} {:>14} {:>14} {:>5}", "system", "bytes", "code bytes", "lets", "expand min ms", "expand med ms", "expand CPU ms", "reps");
    for (name, (attr, item)) in cases {
        let mut times = Vec::new();
        let mut cpu = Vec::new();
        let start = Instant::now();
        let mut out = None;
        while times.len() < 3 || (times.len() < 11 && start.elapsed() < Duration::from_secs(20)) {
            let (t, c) = (Instant::now(), thread_cpu());
            let ts = pi_codegen::expand(attr.clone(), item.clone());
            times.push(t.elapsed());
            if let (Some(c0), Some(c1)) = (c, thread_cpu()) {
                cpu.push(c1 - c0);
            }
            out.get_or_insert(ts);
        }
        times.sort();
        // Per expansion: the total over the runs (ticks are coarse), divided by their number.
        let cpu_mean = if cpu.is_empty() { f64::NAN } else { ms(cpu.iter().sum::<Duration>()) / cpu.len() as f64 };
        let ts = out.unwrap();
        let text = ts.to_string();
        assert!(!text.contains("compile_error"), "{name}: expand reported an error");
        let lets = count_lets(&ts);
        let (min, median) = (ms(times[0]), ms(times[times.len() / 2]));
        println!("{name:<10} {:>10} {:>10} {lets:>8} {min:>14.1} {median:>14.1} {cpu_mean:>14.1} {:>5}", text.len(), text.len() - string_bytes(&ts), times.len());
        let d = pi_codegen::Derivation::from_tokens(attr.clone(), item.clone()).unwrap();
        let opt = |v: Option<usize>| v.map_or("-".to_string(), |v| v.to_string());
        tsv += &format!(
            "{name}\t{}\t{}\t{}\t{lets}\t{min:.2}\t{median:.2}\t{cpu_mean:.2}\t{}\t{}\t{}\t{}\t{}\t{}\n",
            text.len(),
            text.len() - string_bytes(&ts),
            count_tokens(&ts),
            times.len(),
            d.control_op_count(),
            d.staged_op_count(),
            opt(d.track_op_count()),
            opt(d.staged_track_op_count()),
            d.derivation_text().lines().count()
        );
        if detail {
            let mut fns = Vec::new();
            functions(&ts, "", &mut fns);
            fns.sort_by_key(|f| std::cmp::Reverse(f.1));
            for (f, bytes, lets) in fns.iter().filter(|f| f.1 > 2000) {
                println!("    {f:<48} {bytes:>9} bytes {lets:>6} lets");
            }
        }
        if let Some(dir) = &dump {
            std::fs::write(format!("{dir}/{name}.txt"), d.derivation_text()).unwrap();
            std::fs::write(format!("{dir}/{name}.tex"), d.derivation_latex()).unwrap();
            std::fs::write(format!("{dir}/{name}.expanded.rs"), ts.to_string()).unwrap();
        }
        if let Some(dir) = &sources {
            let source = format!("#[::pi_runtime::pi_system({attr})]\n{item}\n");
            let path = format!("{dir}/{name}.rs");
            std::fs::write(&path, source).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        }
    }
    if let Some(path) = write {
        std::fs::write(&path, tsv).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("wrote {path}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let smoke = args.iter().any(|a| a == "--smoke");
    let opt = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let write = opt("--write");
    if args.iter().any(|a| a == "--staged") {
        return staged_table(write);
    }
    if args.iter().any(|a| a == "--expansion") {
        return expansion(write, opt("--sources"), opt("--dump"), args.iter().any(|a| a == "--detail"));
    }
    let max: usize = opt("--max").map(|s| s.parse().expect("--max N")).unwrap_or(if smoke { 12 } else { 40 });
    let limit = Duration::from_secs(3); // stop once one derivation takes longer than this

    println!("{:>3} {:>9} {:>9} {:>8} {:>14} {:>14} {:>13} {:>5} {:>6} {:>6}", "n", "ops", "ratio", "dag", "derive min ms", "derive med ms", "expand min ms", "reps", "depth", "lets");
    let mut rows: Vec<Row> = Vec::new();
    for n in 1..=max {
        let r = measure(n, smoke);
        let ratio = rows.last().map(|p| r.ops as f64 / p.ops as f64).unwrap_or(f64::NAN);
        println!(
            "{:>3} {:>9} {:>9.2} {:>8} {:>14.3} {:>14.3} {:>13.3} {:>5} {:>6} {:>6}",
            r.n, r.ops, ratio, r.dag, ms(r.derive_min), ms(r.derive_median), ms(r.expand_min), r.reps, r.depth, r.lets
        );
        let stop = r.derive_min > limit;
        rows.push(r);
        if stop {
            break;
        }
    }
    if let (Some(r6), Some(r12)) = (rows.iter().find(|r| r.n == 6), rows.iter().find(|r| r.n == 12)) {
        println!(
            "targets: ops(chain-12) = {} (≤ 8000: {}), ops(12)/ops(6) = {:.2} (≤ 25: {}), derive(chain-12) = {:.1} ms (< 1000 ms: {})",
            r12.ops, r12.ops <= 8000,
            r12.ops as f64 / r6.ops as f64, r12.ops as f64 / r6.ops as f64 <= 25.0,
            ms(r12.derive_min), r12.derive_min < Duration::from_secs(1)
        );
    }
    if let Some(path) = write {
        let mut s = String::from("n\tops\tdag\tderive_min_ms\tderive_median_ms\texpand_min_ms\treps\tcontrol_depth\tcontrol_lets\n");
        for r in &rows {
            s += &format!(
                "{}\t{}\t{}\t{:.4}\t{:.4}\t{:.4}\t{}\t{}\t{}\n",
                r.n, r.ops, r.dag, ms(r.derive_min), ms(r.derive_median), ms(r.expand_min), r.reps, r.depth, r.lets
            );
        }
        std::fs::write(&path, s).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("wrote {path}");
    }
}
