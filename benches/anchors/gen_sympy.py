#!/usr/bin/env python3
"""SymPy anchor for the chain family chain-n (docs/method.md §3), n = 2..9 by default.

What a user without pi-control would do: build Theorem 1's recursion (docs/method.md §1) with SymPy's
`diff`, run `cse` on u(x), and print Rust.  SymPy's own `rust_code` drops the parentheses around
sums inside products with float factors, so this script prints with its own small, fully
parenthesised printer, then checks the printed code against SymPy's own evaluation:

  * every emitted expression is re-parsed by a tiny evaluator that follows the *printed text*
    (so a precedence bug in the printer changes the number) and compared with SymPy evaluating
    the cse'd form with 40-digit arithmetic; the reference values are written next to the code
    and `benches/support/checks.rs` (run by `cargo bench --bench compare -- --check`, and before
    every measurement) compares the compiled Rust against them;
  * for small n the cse'd form is also compared with the un-cse'd u(x) (checks `cse` itself).

Usage:  python3 benches/anchors/gen_sympy.py [NMAX=9] [--out benches/anchors]
Writes  sympy_chain.rs   (pub fn chain_2 .. chain_NMAX)
        sympy_ref.rs     (reference points and values, f64 literals with 17 significant digits)
        sympy_stats.json (per n: derivation time, cse time, print time, op counts)
"""
import json
import os
import re
import sys
import time

import sympy as sp

ALPHA = sp.Integer(2)  # all alpha_m = 2 for chain-n


def chain_law(n):
    """u(x) of Theorem 1 for chain-n, built with diff and no simplification."""
    x = sp.symbols(" ".join(f"x{i}" for i in range(1, n + 1)))
    if n == 1:
        x = (x,)
    x = list(x)
    gam = [-x[0] ** 3] + [x[i - 1] * sp.sin(x[i]) for i in range(1, n)]
    theta = [sp.Integer(1)] * (n - 1)
    lam = 2 + sp.cos(x[0])
    omega = [gam[i] + theta[i] * x[i + 1] for i in range(n - 1)]
    phi = sp.Integer(0)
    for m in range(1, n + 1):
        lie = sum((sp.diff(phi, x[j]) * omega[j] for j in range(m - 1)), sp.Integer(0))
        b = ALPHA / 2 * (x[m - 1] - phi) - lie
        if m < n:
            phi = -(gam[m - 1] + b) / theta[m - 1]
    u = -(gam[n - 1] + b) / lam
    return x, u


# ---------------------------------------------------------------------------------------------
# Fully parenthesised Rust printer (every compound subexpression is wrapped in parentheses).

def lit(v):
    """An f64 literal."""
    if isinstance(v, sp.Integer) or (isinstance(v, int)):
        return f"{int(v)}.0"
    if isinstance(v, sp.Rational):
        return f"({int(v.p)}.0 / {int(v.q)}.0)"
    f = float(v)
    return repr(f) if "e" in repr(f) or "." in repr(f) else repr(f) + ".0"


OPS = {"n_add": 0, "n_mul": 0, "n_div": 0, "n_neg": 0, "n_call": 0}


def pr(e, names):
    if e in names:
        return names[e]
    if isinstance(e, sp.Number):
        s = lit(e)
        return f"({s})" if s.startswith("-") else s
    if isinstance(e, sp.Symbol):
        return str(e)
    if isinstance(e, sp.Add):
        # negative terms are printed as subtractions, as a hand-writer (or SymPy) would
        pos, neg = [], []
        for a in e.args:
            c, rest = a.as_coeff_Mul()
            if c.is_Number and c < 0 and a not in names:
                neg.append(-a)
            else:
                pos.append(a)
        OPS["n_add"] += len(pos) + len(neg) - 1
        s = " + ".join(pr(a, names) for a in pos) if pos else None
        for a in neg:
            s = f"-{pr(a, names)}" if s is None else f"{s} - {pr(a, names)}"
        return "(" + s + ")"
    if isinstance(e, sp.Mul):
        num, den = [], []
        coef = sp.Integer(1)
        for a in e.args:
            if isinstance(a, sp.Number):
                coef *= a
            elif isinstance(a, sp.Pow) and a.exp.is_Integer and a.exp < 0:
                den.append(a.base ** (-a.exp))
            else:
                num.append(a)
        if isinstance(coef, sp.Rational) and not coef.is_Integer:
            if coef.p != 1 and coef.p != -1:
                num.insert(0, sp.Integer(abs(coef.p)))
            den.insert(0, sp.Integer(coef.q))
            sign = -1 if coef.p < 0 else 1
        elif coef == -1:
            sign = -1
        else:
            sign = 1
            if coef != 1:
                num.insert(0, coef)
        top = [pr(a, names) for a in num] or ["1.0"]
        OPS["n_mul"] += len(top) - 1
        s = "(" + " * ".join(top) + ")" if len(top) > 1 else top[0]
        if den:
            bot = [pr(a, names) for a in den]
            OPS["n_mul"] += len(bot) - 1
            OPS["n_div"] += 1
            b = "(" + " * ".join(bot) + ")" if len(bot) > 1 else bot[0]
            s = f"({s} / {b})"
        if sign < 0:
            OPS["n_neg"] += 1
            s = f"(-{s})"
        return s
    if isinstance(e, sp.Pow):
        b, p = e.base, e.exp
        if p.is_Integer:
            OPS["n_call"] += 1
            if p < 0:
                OPS["n_div"] += 1
                return f"(1.0 / {pr(b, names)}.powi({int(-p)}))"
            return f"{pr(b, names)}.powi({int(p)})"
        if p == sp.Rational(1, 2):
            OPS["n_call"] += 1
            return f"{pr(b, names)}.sqrt()"
        OPS["n_call"] += 1
        return f"{pr(b, names)}.powf({pr(p, names)})"
    if isinstance(e, (sp.sin, sp.cos)):
        OPS["n_call"] += 1
        return f"{pr(e.args[0], names)}.{type(e).__name__}()"
    raise TypeError(f"unsupported node {type(e)}: {e}")


# ---------------------------------------------------------------------------------------------
# A tiny evaluator of the *printed* Rust expression text (Python's mpmath at 40 digits), so the
# numeric check goes through exactly the characters the Rust compiler will see.

def eval_printed(lines, ret, env):
    import mpmath
    mpmath.mp.dps = 40

    def conv(s):
        s = re.sub(r"\.powi\((\d+)\)", r"**\1", s)
        s = re.sub(r"\.sqrt\(\)", r"**0.5", s)
        # method calls bind tighter than anything: `(expr).sin()` / `name.sin()`
        s = re.sub(r"\.(sin|cos)\(\)", r".__\1__()", s)
        return s

    class M:
        def __init__(self, v):
            self.v = mpmath.mpf(v) if not isinstance(v, mpmath.mpf) else v
        def __add__(a, b): return M(a.v + M.c(b))
        def __radd__(a, b): return M(M.c(b) + a.v)
        def __sub__(a, b): return M(a.v - M.c(b))
        def __rsub__(a, b): return M(M.c(b) - a.v)
        def __mul__(a, b): return M(a.v * M.c(b))
        def __rmul__(a, b): return M(M.c(b) * a.v)
        def __truediv__(a, b): return M(a.v / M.c(b))
        def __rtruediv__(a, b): return M(M.c(b) / a.v)
        def __neg__(a): return M(-a.v)
        def __pow__(a, p): return M(mpmath.sqrt(a.v)) if p == 0.5 else M(a.v ** int(p))
        def __sin__(a): return M(mpmath.sin(a.v))
        def __cos__(a): return M(mpmath.cos(a.v))
        @staticmethod
        def c(b): return b.v if isinstance(b, M) else mpmath.mpf(str(b))

    # Python's `-a ** 2` would be `-(a**2)`; the printer never emits a bare unary minus before a
    # power (negations are always parenthesised `(-x)` around a whole product), and Rust's
    # `-a.powi(2)` is `-(a.powi(2))` too, so the two languages agree on every emitted form.
    # Float literals are wrapped so they become M: replace `1.0` by `M('1.0')`.
    def lits(s):
        return re.sub(r"(?<![\w.])(\d+\.\d+(?:e-?\d+)?)", r"M('\1')", s)

    scope = {"M": M}
    scope.update({k: M(v) for k, v in env.items()})
    for name, text in lines:
        scope[name] = eval(lits(conv(text)), scope)
    return eval(lits(conv(ret)), scope).v


def gen(n, check_uncse):
    t0 = time.perf_counter()
    x, u = chain_law(n)
    t1 = time.perf_counter()
    reps, red = sp.cse(u, symbols=sp.numbered_symbols("t"), optimizations=None)
    t2 = time.perf_counter()
    (ret_expr,) = red
    ops_count_ops = sum(sp.count_ops(e) for _, e in reps) + sp.count_ops(ret_expr)
    for k in OPS:
        OPS[k] = 0
    lines = [(str(s), pr(e, {})) for s, e in reps]
    ret = pr(ret_expr, {})
    printed_ops = dict(OPS)
    t3 = time.perf_counter()
    body = [f"    let [{', '.join(str(v) for v in x)}] = *x;"]
    body += [f"    let {s} = {t};" for s, t in lines]
    body += [f"    {ret}"]
    src = (
        f"/// chain-{n}: u(x) of Theorem 1 (all α = 2), SymPy `diff` + `cse`, "
        f"{len(reps)} temporaries.\n"
        f"#[allow(clippy::all, unused_parens)]\n#[inline(never)]\n"
        f"pub fn chain_{n}(x: &[f64; {n}]) -> f64 {{\n" + "\n".join(body) + "\n}\n"
    )

    # reference points: deterministic, moderate magnitudes (chain laws grow fast with |x|)
    pts = []
    for k in range(4):
        pts.append([sp.Rational(((7 * k + 3 * i) % 11) - 5, 10) + sp.Rational(1, 7) * (k - 1)
                    for i in range(n)])
    refs = []
    for p in pts:
        env = dict(zip(x, p))
        # SymPy's own evaluation of the cse'd form (40 digits), replacement by replacement
        vals = {}
        for s, e in reps:
            vals[s] = sp.N(e.xreplace(env).xreplace(vals), 40)
        ref = sp.N(ret_expr.xreplace(env).xreplace(vals), 40)
        printed = eval_printed(lines, ret, {str(k): sp.N(v, 40) for k, v in env.items()})
        rel = abs(float(printed) - float(ref)) / max(1.0, abs(float(ref)))
        assert rel < 1e-25, f"printer mismatch at n={n}: {printed} vs {ref}"
        if check_uncse:
            full = sp.N(u.xreplace(env), 40)
            assert abs(float(full - ref)) <= 1e-25 * max(1.0, abs(float(ref))), (n, full, ref)
        refs.append(([float(v) for v in p], float(ref)))
    stats = {
        "n": n,
        "derive_s": t1 - t0,
        "cse_s": t2 - t1,
        "print_s": t3 - t2,
        "sympy_total_s": t2 - t0,
        "temporaries": len(reps),
        "count_ops": int(ops_count_ops),
        "printed_ops": printed_ops,
        "printed_ops_total": sum(printed_ops.values()),
    }
    return src, refs, stats


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    nmax = int(args[0]) if args else 9
    out = os.path.dirname(os.path.abspath(__file__))
    if "--out" in sys.argv:
        out = sys.argv[sys.argv.index("--out") + 1]
    srcs, allrefs, allstats = [], [], []
    for n in range(2, nmax + 1):
        src, refs, stats = gen(n, check_uncse=(n <= 5))
        srcs.append(src)
        allrefs.append((n, refs))
        allstats.append(stats)
        print(json.dumps(stats), flush=True)
    head = (
        "// @generated by benches/anchors/gen_sympy.py (SymPy "
        f"{sp.__version__}); do not edit.\n"
        "// Theorem 1 for chain-n (docs/method.md §3), all α = 2: SymPy `diff` + `cse`,\n"
        "// printed with a fully parenthesised printer and checked against SymPy's evaluation.\n\n"
    )
    with open(os.path.join(out, "sympy_chain.rs"), "w") as f:
        f.write(head + "\n".join(srcs))
    with open(os.path.join(out, "sympy_ref.rs"), "w") as f:
        f.write("// @generated by benches/anchors/gen_sympy.py; do not edit.\n")
        f.write("// (n, [(x, u(x))]) with u evaluated by SymPy at 40 digits, rounded to f64.\n")
        f.write("/// One reference value: (x, u(x)).\npub type Ref = (&'static [f64], f64);\n")
        f.write("pub const REFS: &[(usize, &[Ref])] = &[\n")
        for n, refs in allrefs:
            f.write(f"    ({n}, &[\n")
            for p, v in refs:
                f.write(f"        (&[{', '.join(repr(c) for c in p)}], {v!r}),\n")
            f.write("    ]),\n")
        f.write("];\n")
    with open(os.path.join(out, "sympy_stats.json"), "w") as f:
        json.dump({"sympy": sp.__version__, "python": sys.version.split()[0],
                   "stats": allstats}, f, indent=1)


if __name__ == "__main__":
    main()
