//! What the several-input examples (`arm2`, `pmsm`, `attitude`, `unicycle`) share: a recorded run
//! with its stacked references, and where their figures go.

use std::prelude::rust_2021::*;

use pi_runtime::plot::{Figure, PlotError};
use pi_runtime::simulate::{Sample, SimError, Simulation};


/// A recorded run: its label and every sample (t, x, u, the stacked references r).
pub struct Run<const N: usize, const M: usize, const KL: usize> {
    pub label: String,
    pub samples: Vec<Sample<N, f64, [f64; M], [f64; KL]>>,
    /// Whether a saturation was ever active (the run's own, or a per-input one of
    /// [`Saturated`]).
    pub saturated: bool,
}

impl<const N: usize, const M: usize, const KL: usize> Run<N, M, KL> {
    /// max over t ≥ `after` of |x_i − r_(i,0)| for the outputs' states `states` and the
    /// references' positions `refs` (stacked index of each r_(l,0)).
    pub fn max_error(&self, after: f64, pairs: &[(usize, usize)]) -> f64 {
        self.samples
            .iter()
            .filter(|s| s.t >= after)
            .flat_map(|s| pairs.iter().map(move |&(i, l)| (s.x[i] - s.r[l]).abs()))
            .fold(0.0, f64::max)
    }
    /// max |u_j| over the run.
    pub fn peak_input(&self, j: usize) -> f64 {
        self.samples.iter().map(|s| s.u[j].abs()).fold(0.0, f64::max)
    }
}

/// Runs `law` on `plant` from `x0` and records every `every`-th sample.
pub(crate) fn record<const N: usize, const M: usize, const KL: usize, P, L>(
    label: &str,
    simulation: Simulation,
    plant: &P,
    law: &L,
    x0: [f64; N],
    every: usize,
) -> Result<Run<N, M, KL>, SimError<N>>
where
    P: pi_runtime::Plant<N, f64, [f64; M]>,
    L: pi_runtime::law::Law<N, f64, [f64; M], Reference = [f64; KL], State = [f64; 0]>,
{
    let mut samples = Vec::new();
    let mut k = 0usize;
    let out = simulation.run(plant, law, x0, |s| {
        if k % every == 0 {
            samples.push(*s);
        }
        k += 1;
    })?;
    samples.push(out.last);
    Ok(Run { label: label.to_string(), samples, saturated: out.saturated })
}

/// Where the gallery writes its figures: `target/plots/NAME.svg`.
pub fn write(figure: &Figure, name: &str) -> Result<std::path::PathBuf, PlotError> {
    let manifest_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest_dir.ancestors().find(|d| d.join("Cargo.lock").is_file()).unwrap_or(manifest_dir);
    let dir = root.join("target").join("plots");
    std::fs::create_dir_all(&dir).map_err(PlotError::Io)?;
    let path = dir.join(format!("{name}.svg"));
    figure.write_svg(&path)?;
    Ok(path)
}
