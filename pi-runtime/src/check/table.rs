//! The table printer of the certificates: number formats that pad without allocating, and
//! the sections every certificate shares (matched eigenvalues, residual dynamics, sweep,
//! verdict line).

use core::fmt;

use super::identity::{Decision, IdentityResidual, MIN_RESOLVED, RESOLVED};
use super::equilibrium::EquilibriumError;
use super::linalg::{LyapunovCertificate, MatchedEigenvalue};
use super::linearisation::{ResidualStability, SplitLinearisation};
use super::sweep::SweepReport;
use super::{CheckError, Failures, Item};

/// A value printed with 6 decimals, without a sign when it rounds to zero (an exact −0 or a
/// −1e-16 of rounding is printed 0.000000).
pub(crate) struct Fixed(pub f64);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if libm::fabs(self.0) < 5e-7 { 0.0 } else { self.0 };
        match f.width() {
            Some(w) => write!(f, "{v:>w$.6}"),
            None => write!(f, "{v:.6}"),
        }
    }
}

/// A value printed in scientific notation, 0 for an exact −0 or |v| < 1e-300.
pub(crate) struct Sci(pub f64, pub usize);

impl fmt::Display for Sci {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if libm::fabs(self.0) < 1e-300 { 0.0 } else { self.0 };
        write!(f, "{v:.*e}", self.1)
    }
}

pub(crate) struct Vector<'a, const N: usize>(pub &'a [f64; N]);

impl<const N: usize> fmt::Display for Vector<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(")?;
        for (i, v) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}", Fixed(*v))?;
        }
        write!(f, ")")
    }
}

/// Width of the label column of the printed certificates.
pub(crate) const LABEL: usize = 34;

/// The matched-eigenvalue table (shared by the certificates).
pub(crate) fn write_matched(f: &mut fmt::Formatter<'_>, matched: &[MatchedEigenvalue], label: &str) -> fmt::Result {
    writeln!(
        f,
        "  {:>4}  {:>12}  {:>26}  {:>10}  {:>10}  {:>9}",
        "m", label, "matched eigenvalue", "|error|", "tolerance", "condition"
    )?;
    for (m, e) in matched.iter().enumerate() {
        let note = match e.decision() {
            Decision::Pass => "",
            Decision::Fail => "  <- off",
            Decision::Inconclusive => "  <- inconclusive",
        };
        let condition = if e.multiplicity > 1 { ShortStr::of(format_args!("{}-fold", e.multiplicity)) } else { ShortStr::of(Sci(e.condition, 1)) };
        writeln!(
            f,
            "  {:>4}  {:>12}  {:>12} {:>+12.6}i  {:>10}  {:>10}  {:>9}{}",
            m + 1,
            Fixed(e.assigned),
            Fixed(e.computed.re),
            e.computed.im + 0.0,
            Pad(Sci(e.error, 2)),
            Pad(Sci(e.tolerance, 2)),
            condition,
            note
        )?;
    }
    Ok(())
}

/// "assigned eigenvalues (m = 3: -40.4 off by 4.0e-1 > 1.2e-6; m = 1: tolerance 2.0 not below |λ|/10)".
pub(crate) fn write_assigned_failure(f: &mut fmt::Formatter<'_>, matched: &[MatchedEigenvalue]) -> fmt::Result {
    write!(f, "assigned eigenvalues (")?;
    let mut first = true;
    for (m, e) in matched.iter().enumerate() {
        let d = e.decision();
        if d == Decision::Pass {
            continue;
        }
        if !first {
            write!(f, "; ")?;
        }
        first = false;
        match d {
            Decision::Fail => write!(
                f,
                "m = {}: {} vs {}, off by {} > tolerance {}",
                m + 1,
                Fixed(e.computed.re),
                Fixed(e.assigned),
                Sci(e.error, 1),
                Sci(e.tolerance, 1)
            )?,
            _ => write!(f, "m = {}: inconclusive, tolerance {} not clearly below |{}|", m + 1, Sci(e.tolerance, 1), Fixed(e.assigned))?,
        }
    }
    write!(f, ")")
}

/// The sweep section (shared by the certificates).
pub(crate) fn write_sweep<const N: usize>(f: &mut fmt::Formatter<'_>, s: &SweepReport<N>) -> fmt::Result {
    let w = LABEL;
    writeln!(f, "sweep over {} .. {}:", Vector(&s.lower), Vector(&s.upper))?;
    let how = match (s.duration_from_rates, s.duration_capped) {
        (true, false) => " (from the slowest rate)",
        (true, true) => " (from the slowest rate, capped)",
        _ => "",
    };
    match s.grid {
        Some(k) => writeln!(f, "{:<w$}{k}^{N} = {} runs of {:.4} time units{how}", "  grid", s.runs, s.duration)?,
        None => writeln!(
            f,
            "{:<w$}{} Halton states + {} corners = {} runs of {:.4} time units{how}",
            "  starts",
            s.runs - s.corners,
            s.corners,
            s.runs,
            s.duration
        )?,
    }
    writeln!(
        f,
        "{:<w$}{}/{} ({:.1} %); {} not settled yet, {} settled elsewhere, {} diverged, {} left the domain",
        "  converged",
        s.converged,
        s.runs,
        100.0 * s.fraction_converged(),
        s.not_settled,
        s.settled_elsewhere,
        s.diverged,
        s.left_domain
    )?;
    if s.extended > 0 {
        writeln!(f, "{:<w$}{} runs not settled at that duration, run again for 2x, 4x, ... (up to the cap)", "  extended", s.extended)?;
    }
    writeln!(f, "{:<w$}{}", "  settling radius |x - x*|", Sci(s.radius, 3))?;
    writeln!(f, "  {:>4}  {:<40} {:<16} {:>11} {:>11} {:>10}", "run", "x0", "verdict", "|x0 - x*|", "final dist", "settled at")?;
    for (k, r) in s.listed_runs().iter().enumerate() {
        let settled = match r.settling_time {
            Some(t) => Fixed(t).to_short(),
            None => ShortStr::dash(),
        };
        writeln!(
            f,
            "  {:>4}  {:<40} {:<16} {:>11} {:>11} {:>10}",
            k + 1,
            Pad(Vector(&r.x0)),
            r.verdict.label(),
            Pad(Sci(r.start_distance, 3)),
            Pad(Sci(r.final_distance, 3)),
            settled
        )?;
    }
    if s.runs > s.listed {
        writeln!(f, "  ... {} more runs (counted above)", s.runs - s.listed)?;
    }
    match s.worst_settling {
        Some((t, x0)) => writeln!(f, "{:<w$}{t:.4} from {}", "  worst settling time", Vector(&x0))?,
        None => writeln!(f, "{:<w$}-", "  worst settling time")?,
    }
    writeln!(f, "{:<w$}{} from {}", "  worst final distance", Sci(s.worst_final_distance.0, 3), Vector(&s.worst_final_distance.1))?;
    writeln!(f, "{:<w$}{} from {}", "  peak |u|", Sci(s.peak_abs_u.0, 4), Vector(&s.peak_abs_u.1))?;
    if let Some(e) = &s.first_error {
        writeln!(f, "{:<w$}{e}", "  first error")?;
    }
    Ok(())
}

/// Formats a value into a fixed stack buffer so it can be padded like a string (no allocation).
pub(crate) struct ShortStr {
    buf: [u8; 96],
    len: usize,
}

impl ShortStr {
    fn dash() -> Self {
        let mut s = ShortStr { buf: [0; 96], len: 1 };
        s.buf[0] = b'-';
        s
    }
    pub(super) fn of(v: impl fmt::Display) -> Self {
        use fmt::Write;
        let mut s = ShortStr { buf: [0; 96], len: 0 };
        let _ = write!(s, "{v}");
        s
    }
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("?")
    }
}

impl fmt::Write for ShortStr {
    fn write_str(&mut self, text: &str) -> fmt::Result {
        // Truncates at a character boundary rather than failing.
        for ch in text.chars() {
            let mut tmp = [0u8; 4];
            let bytes = ch.encode_utf8(&mut tmp).as_bytes();
            if self.len + bytes.len() > self.buf.len() {
                return Ok(());
            }
            self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
            self.len += bytes.len();
        }
        Ok(())
    }
}

impl fmt::Display for ShortStr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.as_str())
    }
}

impl Fixed {
    fn to_short(&self) -> ShortStr {
        ShortStr::of(Fixed(self.0))
    }
}

/// Pads a Display value (written through [`ShortStr`]).
pub(crate) struct Pad<D>(pub D);

impl<D: fmt::Display> fmt::Display for Pad<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        ShortStr::of(&self.0).fmt(f)
    }
}

/// The verdict line (shared by the certificates).
pub(crate) fn write_verdict(f: &mut fmt::Formatter<'_>, failures: &Failures, details: impl fmt::Display) -> fmt::Result {
    writeln!(f, "{:-<78}", "")?;
    if failures.is_empty() {
        writeln!(f, "verdict: CERTIFIED")
    } else {
        writeln!(f, "verdict: NOT certified: {details}")
    }
}

/// "sweep (converged 3/9: 2 not settled yet, …)".
pub(crate) fn write_sweep_failure<const N: usize>(f: &mut fmt::Formatter<'_>, s: &SweepReport<N>) -> fmt::Result {
    write!(
        f,
        "sweep (converged {}/{}: {} not settled yet, {} settled elsewhere, {} diverged, {} left the domain)",
        s.converged, s.runs, s.not_settled, s.settled_elsewhere, s.diverged, s.left_domain
    )
}

pub(super) fn write_equilibrium<const N: usize>(
    f: &mut fmt::Formatter<'_>,
    x: &Result<[f64; N], EquilibriumError>,
) -> fmt::Result {
    let w = LABEL;
    match x {
        Ok(x) => writeln!(f, "{:<w$}{} (Newton)", "equilibrium x*", Vector(x)),
        Err(e) => writeln!(f, "{:<w$}not found: {e}", "equilibrium x*"),
    }
}

/// The lines of the manifold-form certificates (one or several inputs) between the equilibrium
/// and the linearisation: the first rate that is not > 0, if any, each identity, and the decay
/// rate of V = ΨᵀPΨ.
pub(super) fn write_rate_identities_lyapunov<const N: usize, const P: usize>(
    f: &mut fmt::Formatter<'_>,
    nonpositive_rate: Option<(usize, f64)>,
    identities: &[(&str, &IdentityResidual<N>)],
    lyapunov: &Result<LyapunovCertificate<P>, CheckError>,
) -> fmt::Result {
    let w = LABEL;
    if let Some((k, r)) = nonpositive_rate {
        writeln!(f, "{:<w$}rate alpha[{k}] = {r} is not > 0", "rates")?;
    }
    for (label, identity) in identities {
        write_identity(f, label, identity)?;
    }
    match lyapunov {
        Ok(l) => writeln!(f, "{:<w$}{:.6}", "decay rate of V = Psi^T P Psi", l.decay_rate),
        Err(e) => writeln!(f, "Lyapunov: {e}"),
    }
}

pub(super) fn write_identity<const N: usize>(f: &mut fmt::Formatter<'_>, label: &str, r: &IdentityResidual<N>) -> fmt::Result {
    let w = LABEL;
    writeln!(f, "{label:<w$}max relative residual {}", Sci(r.max, 3))?;
    writeln!(
        f,
        "{:<w$}worst |residual|/tolerance {} ({} / {}) at {}",
        "",
        Sci(r.worst_ratio, 2),
        Sci(r.residual_at, 2),
        Sci(r.tolerance_at, 2),
        Vector(&r.at)
    )?;
    writeln!(
        f,
        "{:<w$}{} states, {} resolved (tolerance <= {} of the terms), {} skipped; resolves {} of the terms",
        "",
        r.samples,
        r.resolved,
        Sci(RESOLVED, 0),
        r.skipped,
        Sci(r.resolution, 1)
    )
}

/// "zeta' = A(x) zeta (residual 6.2e-3 > tolerance 1.1e-10 at (…))", or why it is inconclusive.
pub(super) fn write_identity_failure<const N: usize>(f: &mut fmt::Formatter<'_>, label: &str, r: &IdentityResidual<N>) -> fmt::Result {
    match r.decision() {
        Decision::Fail => write!(
            f,
            "{label} (residual {} > tolerance {} at {})",
            Sci(r.residual_at, 2),
            Sci(r.tolerance_at, 2),
            Vector(&r.at)
        ),
        _ => write!(
            f,
            "{label} inconclusive ({} of {} states resolved, {} needed)",
            r.resolved, r.samples, MIN_RESOLVED
        ),
    }
}

pub(super) fn write_residual<const N: usize, const R: usize>(
    f: &mut fmt::Formatter<'_>,
    l: &SplitLinearisation<N, R>,
) -> fmt::Result {
    let w = LABEL;
    let verdict = match l.stability {
        ResidualStability::None => "none (R = n)",
        ResidualStability::Stable => "stable",
        ResidualStability::Marginal => "marginal (linearisation decides nothing)",
        ResidualStability::Unstable if l.defective => "UNSTABLE (defective eigenvalue on the axis: polynomial drift)",
        ResidualStability::Unstable => "UNSTABLE",
        ResidualStability::Unknown => "unknown (eigenvalues failed)",
    };
    writeln!(
        f,
        "{:<w$}{} ({} of them; |Re| <= {} decides nothing; |J error|_F <= {})",
        "residual dynamics",
        verdict,
        N.saturating_sub(R),
        Sci(l.band, 2),
        Sci(l.perturbation, 2)
    )?;
    for e in l.residual_eigenvalues() {
        writeln!(f, "  {:>12} {:>+12.6}i", Fixed(e.re), e.im + 0.0)?;
    }
    Ok(())
}

/// "residual eigenvalues (UNSTABLE: 0.000012 defective on the axis)" with the rightmost value.
pub(super) fn write_residual_failure<const N: usize, const R: usize>(f: &mut fmt::Formatter<'_>, l: &SplitLinearisation<N, R>) -> fmt::Result {
    let right = l.residual_eigenvalues().iter().fold(f64::NEG_INFINITY, |m, e| m.max(e.re));
    let what = match l.stability {
        ResidualStability::Unstable if l.defective => "unstable: defective on the imaginary axis",
        ResidualStability::Unstable => "unstable",
        ResidualStability::Marginal => "inconclusive: on the imaginary axis",
        ResidualStability::Unknown => "eigenvalues failed",
        _ => "stable",
    };
    write!(f, "residual eigenvalues ({what}, max Re {} within band {})", Sci(right, 2), Sci(l.band, 2))
}

/// The failure line of an item every split-linearisation certificate words alike (the rates, the
/// assigned and residual eigenvalues, the sweep), and the item's name for any other.
pub(super) fn write_split_failure<const N: usize, const R: usize>(
    f: &mut fmt::Formatter<'_>,
    item: Item,
    nonpositive_rate: Option<(usize, f64)>,
    linearisation: Option<&SplitLinearisation<N, R>>,
    sweep: &SweepReport<N>,
) -> fmt::Result {
    match (item, linearisation) {
        (Item::Gains, _) => match nonpositive_rate {
            Some((k, r)) => write!(f, "rates (alpha[{k}] = {r} is not > 0)"),
            None => write!(f, "rates"),
        },
        (Item::AssignedEigenvalues, Some(l)) => write_assigned_failure(f, &l.assigned),
        (Item::AssignedEigenvalues, None) => write!(f, "assigned eigenvalues (no equilibrium)"),
        (Item::ResidualEigenvalues, Some(l)) => write_residual_failure(f, l),
        (Item::ResidualEigenvalues, None) => write!(f, "residual eigenvalues (no equilibrium)"),
        (Item::Sweep, _) => write_sweep_failure(f, sweep),
        (other, _) => write!(f, "{}", other.name()),
    }
}

pub(super) struct Details<'a, F: Fn(&mut fmt::Formatter<'_>, Item) -> fmt::Result>(pub Failures, pub &'a F);

impl<F: Fn(&mut fmt::Formatter<'_>, Item) -> fmt::Result> fmt::Display for Details<'_, F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, item) in self.0.iter().enumerate() {
            if k > 0 {
                write!(f, "; ")?;
            }
            (self.1)(f, item)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "std")]
    #[test]
    fn printed_zeros_are_clean() {
        use std::format;
        assert_eq!(format!("{}", Fixed(-0.0)), "0.000000");
        assert_eq!(format!("{}", Fixed(-1.3e-16)), "0.000000");
        assert_eq!(format!("{}", Fixed(-2.5)), "-2.500000");
        assert_eq!(format!("{}", Sci(-0.0, 2)), "0.00e0");
        assert_eq!(format!("{}", Sci(-1e-310, 2)), "0.00e0");
        assert_eq!(format!("{}", Sci(-1.3e-16, 2)), "-1.30e-16");
    }
}
