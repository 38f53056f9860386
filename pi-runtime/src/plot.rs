//! Report-ready SVG figures of closed-loop runs: stacked panels sharing a time axis, axis labels
//! with units, a log-scale panel for errors, phase portraits, and legends kept off the data.
//!
//! Behind the `plot` feature (needs `std`). [plotters] lays out the frame: axes, ticks, tick
//! labels and titles, all emitted as SVG `<text>` (no font file is read; text size is plotters'
//! built-in estimate). The curves, start markers and legends are written by this module with
//! sub-pixel coordinates, because plotters' backends round every point to a whole pixel, which
//! turns a smooth curve into a staircase as soon as the picture is zoomed. Every sample is
//! used: the only points left out are those within [`Figure::tolerance`] pixels of the line
//! through their neighbours (Ramer–Douglas–Peucker), so the drawn line passes within that
//! distance of every sample. Curves are clipped exactly at the frame of their panel, so a
//! diverging run is seen leaving the frame instead of squashing the others.
//!
//! Colours follow the curve labels: the first label seen gets the first colour, and a label
//! that appears again (the same run in another panel) gets the same colour, so one legend
//! serves every panel.
//!
//! # Example
//!
//! ```
//! use pi_runtime::plot::{Axis, Curve, Figure, Panel};
//! use pi_runtime::simulate::Sample;
//!
//! // Two "runs" of x' = −a x, sampled every 10 ms.
//! let run = |a: f64| -> Vec<Sample<1>> {
//!     let x = |t: f64| (-a * t).exp();
//!     (0..=500).map(|k| 0.01 * k as f64).map(|t| Sample { t, x: [x(t)], u: -a * x(t), r: [], xi: [] }).collect()
//! };
//! let (slow, fast) = (run(1.0), run(4.0));
//! let mut state = Panel::new(Axis::new("x: position", "m"));
//! let mut error = Panel::log(Axis::new("|x|", "m"));
//! for (label, samples) in [("a = 1", &slow), ("a = 4", &fast)] {
//!     state = state.curve(Curve::from_samples(label, samples, |s| s.x[0]));
//!     error = error.curve(Curve::from_samples(label, samples, |s| s.x[0].abs()));
//! }
//! let figure = Figure::new("x' = -a x").panel(state).panel(error);
//! let path = std::env::temp_dir().join(format!("pi-runtime-plot-doc-{}.svg", std::process::id()));
//! figure.write_svg(&path)?;
//! let svg = std::fs::read_to_string(&path)?;
//! assert!(svg.contains("<text") && svg.contains("x: position (m)") && svg.contains("time (s)"));
//! assert!(svg.matches("<polyline").count() >= 4); // two curves in each of two panels
//! # std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt::Write as _;
use std::string::String;
use std::vec::Vec;
use std::{format, vec};

use plotters::prelude::*;

use crate::simulate::Sample;
use crate::Scalar;

/// The curve colours, in the order labels are first seen (matplotlib's "tab10").
pub(crate) const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (23, 190, 207),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
];

const FONT: &str = "sans-serif";
const TICK_FONT_PX: u32 = 15;
const LEGEND_FONT_PX: u32 = 13;
const TITLE_FONT_PX: u32 = 24;
const LEGEND_LINE_PX: f64 = 19.0;
const HEADING_PX: f64 = 14.0;
const LEGEND_SWATCH_PX: f64 = 26.0;

/// What can go wrong when drawing a figure.
#[derive(Debug)]
pub enum PlotError {
    /// The figure has no panel and no phase portrait.
    Empty,
    /// A legend was asked for in a panel the figure does not have.
    NoSuchPanel(usize),
    /// plotters could not lay out the frame.
    Draw(String),
    /// The file could not be written.
    Io(std::io::Error),
}

impl core::fmt::Display for PlotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlotError::Empty => write!(f, "the figure has nothing to draw: add a panel or a phase portrait"),
            PlotError::NoSuchPanel(i) => write!(f, "the legend is placed in panel {i}, which the figure does not have"),
            PlotError::Draw(e) => write!(f, "plotters: {e}"),
            PlotError::Io(e) => write!(f, "writing the SVG: {e}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl From<std::io::Error> for PlotError {
    fn from(e: std::io::Error) -> Self {
        PlotError::Io(e)
    }
}

fn draw_err<E: core::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// An axis: what is measured and its unit, shown as `name (unit)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// What the axis measures, e.g. `x1: position`.
    pub name: String,
    /// Its unit, e.g. `m`; empty for a dimensionless quantity (then no parentheses are shown).
    pub unit: String,
}

impl Axis {
    /// `name (unit)`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Axis {
        Axis {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The time axis of every figure unless [`Figure::time_axis`] says otherwise: `time (s)`.
    pub(crate) fn time() -> Axis {
        Axis::new("time", "s")
    }

    /// The text on the axis.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }
}

/// One curve: `(x, y)` points in drawing order (for a time panel x is the time). Non-finite
/// points break the curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend text; curves with the same label share a colour and one legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Palette index; `None`: by label, in the order labels are first seen.
    pub color: Option<usize>,
    /// Dashed (for reference curves such as a designed decay).
    pub dashed: bool,
    /// A dot at the first point (where a phase-portrait orbit starts).
    pub mark_start: bool,
}

impl Curve {
    /// A solid curve through `points`.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Curve {
        Curve {
            label: label.into(),
            points,
            color: None,
            dashed: false,
            mark_start: false,
        }
    }

    /// `value(sample)` against the sample's time (widened to f64), for every sample of a run of
    /// any law and scalar.
    pub fn from_samples<const N: usize, S: Scalar, U, R, X>(
        label: impl Into<String>,
        samples: &[Sample<N, S, U, R, X>],
        value: impl Fn(&Sample<N, S, U, R, X>) -> f64,
    ) -> Curve {
        Curve::new(label, samples.iter().map(|s| (s.t.widen(), value(s))).collect())
    }

    /// `x(sample)` against `y(sample)`, for every sample: one orbit of a phase portrait.
    pub fn phase<const N: usize, S, U, R, X>(
        label: impl Into<String>,
        samples: &[Sample<N, S, U, R, X>],
        x: impl Fn(&Sample<N, S, U, R, X>) -> f64,
        y: impl Fn(&Sample<N, S, U, R, X>) -> f64,
    ) -> Curve {
        Curve::new(label, samples.iter().map(|s| (x(s), y(s))).collect()).mark_start()
    }

    /// Draws it dashed.
    pub fn dashed(mut self) -> Curve {
        self.dashed = true;
        self
    }

    /// Uses palette colour `i` (modulo the palette's length) instead of the label's.
    pub fn color(mut self, i: usize) -> Curve {
        self.color = Some(i);
        self
    }

    /// Marks the first point with a dot.
    pub fn mark_start(mut self) -> Curve {
        self.mark_start = true;
        self
    }
}

/// How a panel's y axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (for errors and residuals). Values at or below the lower end of the
    /// range, zero included, are drawn on the lower edge: that edge is the resolution floor.
    Log,
}

/// One panel of time curves; the panels of a figure share its time axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The y axis.
    pub axis: Axis,
    /// Linear or logarithmic.
    pub scale: Scale,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Fixed y range (for [`Scale::Log`], in values, not exponents); `None`: fit the data.
    pub range: Option<(f64, f64)>,
    /// Fixed lower end of a fitted range (the resolution floor of a log panel); ignored with
    /// [`Panel::range`].
    pub floor: Option<f64>,
}

impl Panel {
    /// A linear panel.
    pub fn new(axis: Axis) -> Panel {
        Panel {
            axis,
            scale: Scale::Linear,
            curves: Vec::new(),
            range: None,
            floor: None,
        }
    }

    /// A log-scale panel. Fitted to the data it spans at most 18 decades below the largest
    /// value (the rounding floor of f64 errors); [`Panel::range`] overrides that.
    pub fn log(axis: Axis) -> Panel {
        Panel {
            scale: Scale::Log,
            ..Panel::new(axis)
        }
    }

    /// Adds a curve.
    pub fn curve(mut self, curve: Curve) -> Panel {
        self.curves.push(curve);
        self
    }

    /// Fixes the y range; curves are clipped at it.
    pub fn range(mut self, lo: f64, hi: f64) -> Panel {
        self.range = Some((lo, hi));
        self
    }

    /// Fixes the lower end of the y range and fits the upper one to the data.
    pub fn floor(mut self, lo: f64) -> Panel {
        self.floor = Some(lo);
        self
    }
}

/// A phase portrait (one variable against another) drawn above the time panels.
#[derive(Clone, Debug, PartialEq)]
pub struct PhasePortrait {
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The orbits (see [`Curve::phase`]).
    pub curves: Vec<Curve>,
    /// Height in pixels.
    pub height: u32,
}

impl PhasePortrait {
    /// An empty portrait, 480 pixels high.
    pub fn new(x: Axis, y: Axis) -> PhasePortrait {
        PhasePortrait {
            x,
            y,
            curves: Vec::new(),
            height: 480,
        }
    }

    /// Adds an orbit.
    pub fn curve(mut self, curve: Curve) -> PhasePortrait {
        self.curves.push(curve);
        self
    }
}

/// A corner of a panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

const CORNERS: [Corner; 4] = [
    Corner::UpperRight,
    Corner::UpperLeft,
    Corner::LowerRight,
    Corner::LowerLeft,
];

/// Where the legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// In a column right of the panels, outside every plot area (the default: it can cover
    /// nothing).
    Right,
    /// Inside time panel `panel` (0 is the top one), in `corner`, or, for `None`, in the
    /// corner whose box covers the fewest curve points.
    Inside {
        /// Index of the time panel.
        panel: usize,
        /// The corner; `None`: the freest one.
        corner: Option<Corner>,
    },
    /// No legend.
    Hidden,
}

/// A figure: an optional phase portrait on top, then time panels sharing one time axis (tick
/// labels on every panel, the axis label on the bottom one), one legend for all.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title, above everything.
    pub title: String,
    /// The shared time axis.
    pub time: Axis,
    /// Shown time interval; `None`: from the first to the last time of any curve.
    pub time_range: Option<(f64, f64)>,
    /// Drawn above the time panels, if any.
    pub phase: Option<PhasePortrait>,
    /// The time panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Legend placement.
    pub legend: Legend,
    /// Width of the panels in pixels (a legend on the right widens the figure beyond it).
    pub width: u32,
    /// Height of each time panel in pixels.
    pub panel_height: u32,
    /// Largest distance, in pixels, between a sample and the drawn line (0: keep every point).
    pub tolerance: f64,
}

impl Figure {
    /// An empty figure with 860-pixel-wide, 190-pixel-high panels, time in seconds, legend on the
    /// right, lines within 0.02 pixel of every sample.
    pub fn new(title: impl Into<String>) -> Figure {
        Figure {
            title: title.into(),
            time: Axis::time(),
            time_range: None,
            phase: None,
            panels: Vec::new(),
            legend: Legend::Right,
            width: 860,
            panel_height: 190,
            tolerance: 0.02,
        }
    }

    /// Adds a time panel below the others.
    pub fn panel(mut self, panel: Panel) -> Figure {
        self.panels.push(panel);
        self
    }

    /// Puts a phase portrait above the time panels.
    pub fn phase_portrait(mut self, phase: PhasePortrait) -> Figure {
        self.phase = Some(phase);
        self
    }

    /// Replaces the time axis (for a model whose time is not in seconds).
    pub fn time_axis(mut self, axis: Axis) -> Figure {
        self.time = axis;
        self
    }

    /// Shows `t0..=t1` only (curves are clipped there).
    pub fn time_range(mut self, t0: f64, t1: f64) -> Figure {
        self.time_range = Some((t0, t1));
        self
    }

    /// Places the legend.
    pub fn legend(mut self, legend: Legend) -> Figure {
        self.legend = legend;
        self
    }

    /// Sets the width and the height of each time panel, in pixels.
    pub fn size(mut self, width: u32, panel_height: u32) -> Figure {
        self.width = width;
        self.panel_height = panel_height;
        self
    }

    /// Sets [`Figure::tolerance`].
    pub fn tolerance(mut self, pixels: f64) -> Figure {
        self.tolerance = pixels.max(0.0);
        self
    }

    /// The SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        render(self)
    }

    /// Writes the SVG document to `path`.
    pub fn write_svg(&self, path: impl AsRef<std::path::Path>) -> Result<(), PlotError> {
        let svg = self.to_svg()?;
        std::fs::write(path, svg)?;
        Ok(())
    }
}

/// Where one plot area landed on the page and which values its edges stand for.
#[derive(Clone, Copy, Debug)]
struct Frame {
    /// Pixel edges: left, right, top, bottom.
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    /// Values at the left/right and bottom/top edges (exponents for a log panel).
    x: (f64, f64),
    y: (f64, f64),
    log: bool,
}

impl Frame {
    fn pixel(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let y = if self.log { log_floor(y, self.y.0) } else { y };
        (
            self.left + (x - self.x.0) / (self.x.1 - self.x.0) * (self.right - self.left),
            self.bottom + (y - self.y.0) / (self.y.1 - self.y.0) * (self.top - self.bottom),
        )
    }
}

/// log10 of `v`, with everything at or below 10^floor (zero and negatives included) at floor.
fn log_floor(v: f64, floor: f64) -> f64 {
    if v.is_nan() {
        return f64::NAN;
    }
    let l = v.abs().log10();
    if l.is_nan() || l < floor {
        floor
    } else {
        l
    }
}

/// Finite `(lo, hi)` of `values` padded by 5 % (a unit interval around a constant).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * (1.0 + lo.abs())
    };
    (lo - pad, hi + pad)
}

/// y range of a panel in plot coordinates (exponents for a log panel).
fn y_range(panel: &Panel) -> (f64, f64) {
    match (panel.scale, panel.range) {
        (Scale::Linear, Some(r)) => r,
        (Scale::Linear, None) => {
            let (lo, hi) = padded_range(panel.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
            match panel.floor {
                Some(f) if f < hi => (f, hi),
                _ => (lo, hi),
            }
        }
        (Scale::Log, Some((lo, hi))) => (lo.log10(), hi.log10()),
        (Scale::Log, None) => {
            let top = panel
                .curves
                .iter()
                .flat_map(|c| c.points.iter().map(|p| p.1.abs().log10()))
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            let bottom = panel
                .curves
                .iter()
                .flat_map(|c| c.points.iter().map(|p| p.1.abs().log10()))
                .filter(|v| v.is_finite())
                .fold(f64::INFINITY, f64::min);
            if !top.is_finite() {
                return (-1.0, 1.0);
            }
            let hi = (top + 0.25).ceil();
            let lo = match panel.floor {
                Some(f) if f > 0.0 => f.log10(),
                _ => bottom.max(top - 18.0).floor(),
            };
            (lo.min(hi - 1.0), hi)
        }
    }
}

/// `10^e` as a tick label: `1e-6` at integer exponents.
fn power_label(e: f64) -> String {
    if (e - e.round()).abs() < 1e-9 {
        format!("1e{}", e.round() as i64)
    } else {
        format!("{:.1e}", 10f64.powf(e))
    }
}

/// Linear tick labels without float noise (`0.30000000000000004` → `0.3`).
fn linear_label(v: f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { v };
    let s = format!("{}", (v * 1e9).round() / 1e9);
    if s.len() > 9 {
        format!("{v:.3e}")
    } else {
        s
    }
}

/// The legend entries: each distinct label once, with its colour and dash.
struct Entry {
    label: String,
    color: usize,
    dashed: bool,
}

/// Colour of each curve (phase curves first, then panels in order) and the legend entries.
fn assign_colors(fig: &Figure) -> (Vec<usize>, Vec<Entry>) {
    let mut entries: Vec<Entry> = Vec::new();
    let mut colors = Vec::new();
    let phase = fig.phase.iter().flat_map(|p| p.curves.iter());
    for c in phase.chain(fig.panels.iter().flat_map(|p| p.curves.iter())) {
        let color = match entries.iter().find(|e| e.label == c.label) {
            Some(e) => c.color.unwrap_or(e.color),
            None => {
                let color = c.color.unwrap_or(entries.len());
                entries.push(Entry {
                    label: c.label.clone(),
                    color,
                    dashed: c.dashed,
                });
                color
            }
        };
        colors.push(color);
    }
    (colors, entries)
}

/// Width of `text` at `px` pixels, generously estimated (DejaVu Sans, the usual fallback, averages ~0.55 em).
fn text_width(text: &str, px: u32) -> f64 {
    text.chars().count() as f64 * 0.57 * px as f64 + 10.0
}

fn render(fig: &Figure) -> Result<String, PlotError> {
    if fig.panels.is_empty() && fig.phase.is_none() {
        return Err(PlotError::Empty);
    }
    if let Legend::Inside { panel, .. } = fig.legend {
        if panel >= fig.panels.len() {
            return Err(PlotError::NoSuchPanel(panel));
        }
    }
    let (colors, entries) = assign_colors(fig);
    let legend_width = match fig.legend {
        Legend::Right if !entries.is_empty() => {
            let longest = entries
                .iter()
                .map(|e| text_width(&e.label, LEGEND_FONT_PX))
                .fold(0.0, f64::max);
            (longest + LEGEND_SWATCH_PX + 30.0).ceil() as u32
        }
        _ => 0,
    };
    let title_height = 44u32;
    let bottom_extra = 20u32; // the time axis label under the last panel
    let phase_height = fig.phase.as_ref().map_or(0, |p| p.height);
    let panels_height = fig.panel_height * fig.panels.len() as u32;
    let legend_height = (LEGEND_LINE_PX * entries.len() as f64 + 30.0) as u32;
    let height = (title_height + phase_height + panels_height + bottom_extra).max(title_height + legend_height);
    let width = fig.width.max(300) + legend_width;

    let mut frames: Vec<Frame> = Vec::new(); // the phase portrait's first, then the panels'
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(&fig.title, (FONT, TITLE_FONT_PX)).map_err(draw_err)?;
        let (main, _) = root.split_horizontally(width - legend_width);
        let (phase_area, panel_area) = main.split_vertically(phase_height);
        if let Some(phase) = &fig.phase {
            let x = padded_range(phase.curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
            let y = padded_range(phase.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
            frames.push(draw_frame(&phase_area, x, y, &phase.x.label(), 48, false)?);
        }
        let t = fig.time_range.unwrap_or_else(|| {
            let (lo, hi) = fig
                .panels
                .iter()
                .flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            if lo < hi {
                (lo, hi)
            } else {
                (0.0, 1.0)
            }
        });
        let last = fig.panels.len().saturating_sub(1);
        let mut heights: Vec<i32> = (0..fig.panels.len()).map(|_| fig.panel_height as i32).collect();
        if let Some(h) = heights.last_mut() {
            *h += bottom_extra as i32; // room for the time label below the last one
        }
        let mut breaks = Vec::new();
        let mut acc = 0;
        for h in &heights[..heights.len().saturating_sub(1)] {
            acc += h;
            breaks.push(acc);
        }
        let areas = panel_area.split_by_breakpoints::<i32, i32, _, _>(Vec::<i32>::new(), breaks);
        for (k, (panel, area)) in fig.panels.iter().zip(areas.iter()).enumerate() {
            let time_label = if k == last { fig.time.label() } else { String::new() };
            let x_area = if k == last { 48 } else { 26 };
            let y = y_range(panel);
            frames.push(draw_frame(area, t, y, &time_label, x_area, panel.scale == Scale::Log)?);
        }
        root.present().map_err(draw_err)?;
    }

    // Headings, curves, markers and legends, with sub-pixel coordinates, before the closing
    // tag. The y axis's label is a heading over its panel rather than rotated text beside it,
    // so a long label with its unit never runs into the next panel.
    let mut body = String::new();
    let y_labels = fig
        .phase
        .iter()
        .map(|p| p.y.label())
        .chain(fig.panels.iter().map(|p| p.axis.label()));
    for (frame, label) in frames.iter().zip(y_labels) {
        let _ = writeln!(
            body,
            r#"<text x="{:.1}" y="{:.1}" font-family="{FONT}" font-size="{HEADING_PX}">{}</text>"#,
            frame.left - 40.0,
            frame.top - 10.0,
            escape(&label)
        );
    }
    let mut color_of = colors.into_iter();
    let mut drawn: Vec<Vec<Vec<(f64, f64)>>> = Vec::new(); // per frame: the pixel runs drawn
    let phase_curves = fig.phase.iter().map(|p| p.curves.as_slice());
    let groups: Vec<&[Curve]> = phase_curves
        .chain(fig.panels.iter().map(|p| p.curves.as_slice()))
        .collect();
    for (frame, curves) in frames.iter().zip(groups) {
        let mut runs_here = Vec::new();
        for c in curves {
            let color = color_of.next().unwrap_or(0);
            let pixels: Vec<(f64, f64)> = c.points.iter().map(|&p| frame.pixel(p)).collect();
            for run in clip_to_frame(&pixels, frame) {
                let run = simplify(&run, fig.tolerance);
                polyline(&mut body, &run, color, c.dashed);
                runs_here.push(run);
            }
            if c.mark_start {
                if let Some(&p) = pixels.first().filter(|p| inside(**p, frame)) {
                    let _ = writeln!(
                        body,
                        r#"<circle cx="{:.2}" cy="{:.2}" r="4" fill="{}"/>"#,
                        p.0,
                        p.1,
                        hex(color)
                    );
                }
            }
        }
        drawn.push(runs_here);
    }
    if !entries.is_empty() {
        match fig.legend {
            Legend::Right => {
                let x = (width - legend_width) as f64 + 8.0;
                let top = frames.first().map_or(title_height as f64, |f| f.top);
                legend_box(&mut body, &entries, x, top, legend_width as f64 - 14.0);
            }
            Legend::Inside { panel, corner } => {
                let k = panel + usize::from(fig.phase.is_some());
                let frame = frames[k];
                let (w, h) = legend_size(&entries);
                let corner = corner.unwrap_or_else(|| freest_corner(&frame, &drawn[k], w, h));
                let (x, y) = corner_origin(&frame, corner, w, h);
                legend_box(&mut body, &entries, x, y, w);
            }
            Legend::Hidden => {}
        }
    }
    let end = svg
        .rfind("</svg>")
        .ok_or_else(|| PlotError::Draw("plotters wrote no closing </svg>".into()))?;
    svg.insert_str(end, &body);
    Ok(svg)
}

/// Axes, ticks, tick labels and the x-axis label of one plot area (no curves, and the y axis's
/// label goes above it as a heading: see `render`); returns where the plot area is.
fn draw_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x: (f64, f64),
    y: (f64, f64),
    x_label: &str,
    x_label_area: u32,
    log_y: bool,
) -> Result<Frame, PlotError> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(HEADING_PX as u32 + 14)
        .margin_right(16)
        .margin_left(8)
        .margin_bottom(4)
        .x_label_area_size(x_label_area)
        .y_label_area_size(64)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(draw_err)?;
    let x_fmt = |v: &f64| linear_label(*v);
    let y_fmt = |v: &f64| if log_y { power_label(*v) } else { linear_label(*v) };
    let mut mesh = chart.configure_mesh();
    mesh.label_style((FONT, TICK_FONT_PX))
        .axis_desc_style((FONT, TICK_FONT_PX + 1))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(BLACK.mix(0.08))
        .light_line_style(WHITE.mix(0.0))
        .x_labels(10)
        .y_labels(if log_y { 10 } else { 6 });
    if !x_label.is_empty() {
        mesh.x_desc(x_label);
    }
    mesh.draw().map_err(draw_err)?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    Ok(Frame {
        left: px.start as f64,
        right: px.end as f64,
        top: py.start as f64,
        bottom: py.end as f64,
        x,
        y,
        log: log_y,
    })
}

fn inside((x, y): (f64, f64), f: &Frame) -> bool {
    x >= f.left && x <= f.right && y >= f.top && y <= f.bottom
}

/// The parts of the polyline `pixels` inside the frame (Liang–Barsky on each segment);
/// non-finite points end a part.
fn clip_to_frame(pixels: &[(f64, f64)], f: &Frame) -> Vec<Vec<(f64, f64)>> {
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let finish = |current: &mut Vec<(f64, f64)>, parts: &mut Vec<Vec<(f64, f64)>>| {
        if !current.is_empty() {
            parts.push(core::mem::take(current));
        }
    };
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    if pixels.len() == 1 && finite(&pixels[0]) && inside(pixels[0], f) {
        parts.push(vec![pixels[0]]);
    }
    for w in pixels.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !finite(&a) || !finite(&b) {
            finish(&mut current, &mut parts);
            continue;
        }
        match clip_segment(a, b, f) {
            Some((p, q, entered_inside, leaves)) => {
                if !entered_inside || current.is_empty() {
                    finish(&mut current, &mut parts);
                    current.push(p);
                }
                current.push(q);
                if leaves {
                    finish(&mut current, &mut parts);
                }
            }
            None => finish(&mut current, &mut parts),
        }
    }
    finish(&mut current, &mut parts);
    parts
}

/// The part of a segment inside a frame: its ends, whether it starts at the segment's start
/// (which is inside) and whether it is cut before the segment's end (which is outside).
type Clipped = ((f64, f64), (f64, f64), bool, bool);

/// The part of segment a→b inside the frame.
fn clip_segment(a: (f64, f64), b: (f64, f64), f: &Frame) -> Option<Clipped> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - f.left),
        (dx, f.right - a.0),
        (-dy, a.1 - f.top),
        (dy, f.bottom - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((at(t0), at(t1), t0 == 0.0, t1 < 1.0))
}

/// Distance from `p` to the segment a–b.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// Ramer–Douglas–Peucker: the points of `run` to keep so that every point of `run` lies within
/// `tolerance` of the kept polyline. The ends are always kept.
fn simplify(run: &[(f64, f64)], tolerance: f64) -> Vec<(f64, f64)> {
    if run.len() <= 2 || tolerance <= 0.0 {
        return run.to_vec();
    }
    let mut keep = vec![false; run.len()];
    keep[0] = true;
    keep[run.len() - 1] = true;
    let mut stack = vec![(0usize, run.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        let (mut worst, mut at) = (0.0, 0);
        for k in i + 1..j {
            let d = segment_distance(run[k], run[i], run[j]);
            if d > worst {
                worst = d;
                at = k;
            }
        }
        if worst > tolerance {
            keep[at] = true;
            stack.push((i, at));
            stack.push((at, j));
        }
    }
    run.iter().zip(keep).filter(|(_, k)| *k).map(|(p, _)| *p).collect()
}

fn hex(color: usize) -> String {
    let (r, g, b) = PALETTE[color % PALETTE.len()];
    format!("#{r:02X}{g:02X}{b:02X}")
}

fn polyline(out: &mut String, run: &[(f64, f64)], color: usize, dashed: bool) {
    let dash = if dashed { r#" stroke-dasharray="7 4""# } else { "" };
    let _ = write!(
        out,
        r#"<polyline fill="none" stroke="{}" stroke-width="1.6" stroke-linejoin="round" stroke-linecap="round"{dash} points=""#,
        hex(color)
    );
    for (k, p) in run.iter().enumerate() {
        let sep = if k == 0 { "" } else { " " };
        let _ = write!(out, "{sep}{:.2},{:.2}", p.0, p.1);
    }
    out.push_str("\"/>\n");
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn legend_size(entries: &[Entry]) -> (f64, f64) {
    let longest = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_FONT_PX))
        .fold(0.0, f64::max);
    (
        longest + LEGEND_SWATCH_PX + 22.0,
        LEGEND_LINE_PX * entries.len() as f64 + 10.0,
    )
}

/// A boxed legend with its top-left corner at (x, y).
fn legend_box(out: &mut String, entries: &[Entry], x: f64, y: f64, width: f64) {
    let (_, height) = legend_size(entries);
    let _ = writeln!(
        out,
        r##"<rect x="{x:.1}" y="{y:.1}" width="{width:.1}" height="{height:.1}" fill="#FFFFFF" fill-opacity="0.9" stroke="#999999" stroke-width="1"/>"##
    );
    for (k, e) in entries.iter().enumerate() {
        let cy = y + 5.0 + LEGEND_LINE_PX * (k as f64 + 0.5);
        polyline(
            out,
            &[(x + 8.0, cy), (x + 8.0 + LEGEND_SWATCH_PX - 6.0, cy)],
            e.color,
            e.dashed,
        );
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-family="{FONT}" font-size="{LEGEND_FONT_PX}" dominant-baseline="middle">{}</text>"#,
            x + 8.0 + LEGEND_SWATCH_PX,
            cy,
            escape(&e.label)
        );
    }
}

/// Top-left corner of a `w`×`h` box in `corner` of the frame, 6 pixels in.
fn corner_origin(f: &Frame, corner: Corner, w: f64, h: f64) -> (f64, f64) {
    let left = matches!(corner, Corner::UpperLeft | Corner::LowerLeft);
    let upper = matches!(corner, Corner::UpperLeft | Corner::UpperRight);
    (
        if left { f.left + 6.0 } else { f.right - 6.0 - w },
        if upper { f.top + 6.0 } else { f.bottom - 6.0 - h },
    )
}

/// The corner whose `w`×`h` box covers the fewest drawn points (ties: the order of `CORNERS`).
fn freest_corner(f: &Frame, runs: &[Vec<(f64, f64)>], w: f64, h: f64) -> Corner {
    let covered = |c: Corner| {
        let (x, y) = corner_origin(f, c, w, h);
        // Densify each run so that long straight segments count where they pass.
        let mut n = 0usize;
        for run in runs {
            for s in run.windows(2) {
                let steps = ((s[1].0 - s[0].0).abs().max((s[1].1 - s[0].1).abs()) / 2.0)
                    .ceil()
                    .max(1.0) as usize;
                for k in 0..steps {
                    let t = k as f64 / steps as f64;
                    let p = (s[0].0 + t * (s[1].0 - s[0].0), s[0].1 + t * (s[1].1 - s[0].1));
                    if p.0 >= x - 4.0 && p.0 <= x + w + 4.0 && p.1 >= y - 4.0 && p.1 <= y + h + 4.0 {
                        n += 1;
                    }
                }
            }
        }
        n
    };
    let mut best = CORNERS[0];
    let mut fewest = usize::MAX;
    for c in CORNERS {
        let n = covered(c);
        if n < fewest {
            fewest = n;
            best = c;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn curves_take_samples_of_any_scalar_and_law() {
        // f32 samples of a tracking run (r present): times widen exactly, values as given.
        let samples: Vec<Sample<1, f32, f32, [f32; 2]>> =
            (0..3).map(|k| Sample { t: 0.1 * k as f32, x: [k as f32], u: 0.0, r: [0.5, 0.0], xi: [] }).collect();
        let c = Curve::from_samples("e", &samples, |s| s.error() as f64);
        assert_eq!(c.points, vec![(0.0, -0.5), (0.1f32 as f64, 0.5), (0.2f32 as f64, 1.5)]);
        let p = Curve::phase("x-r", &samples, |s| s.x[0] as f64, |s| s.r[0] as f64);
        assert_eq!(p.points[2], (2.0, 0.5));
    }

    fn frame() -> Frame {
        Frame {
            left: 100.0,
            right: 500.0,
            top: 50.0,
            bottom: 250.0,
            x: (0.0, 10.0),
            y: (-1.0, 1.0),
            log: false,
        }
    }

    #[test]
    fn axis_labels_carry_units() {
        assert_eq!(Axis::new("x1: angle", "rad").label(), "x1: angle (rad)");
        assert_eq!(Axis::new("ratio", "").label(), "ratio");
        assert_eq!(Axis::time().label(), "time (s)");
    }

    #[test]
    fn values_map_to_the_frame_edges() {
        let f = frame();
        assert_eq!(f.pixel((0.0, -1.0)), (100.0, 250.0));
        assert_eq!(f.pixel((10.0, 1.0)), (500.0, 50.0));
        assert_eq!(f.pixel((5.0, 0.0)), (300.0, 150.0));
        // log: exponents, everything at or below the floor on the bottom edge
        let log = Frame {
            y: (-6.0, 0.0),
            log: true,
            ..f
        };
        assert!((log.pixel((0.0, 1e-3)).1 - 150.0).abs() < 1e-9);
        assert_eq!(log.pixel((0.0, 0.0)).1, 250.0);
        assert_eq!(log.pixel((0.0, -1e-9)).1, 250.0);
    }

    #[test]
    fn simplified_lines_pass_within_the_tolerance_of_every_sample() {
        // A sine over 20 000 samples spanning 400 pixels: far more points than pixels.
        let run: Vec<(f64, f64)> = (0..20_000)
            .map(|k| (100.0 + 0.02 * k as f64, 150.0 + 80.0 * (k as f64 * 1e-3).sin()))
            .collect();
        for tol in [0.02, 0.2] {
            let kept = simplify(&run, tol);
            assert!(kept.len() < run.len() / 4, "{} of {}", kept.len(), run.len());
            assert_eq!((kept[0], *kept.last().unwrap()), (run[0], *run.last().unwrap()));
            let worst = run
                .iter()
                .map(|&p| {
                    kept.windows(2)
                        .map(|s| segment_distance(p, s[0], s[1]))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            assert!(worst <= tol, "tolerance {tol}: a sample {worst} px off the line");
        }
        // Companion: a coarse decimation (every 500th sample, a staircase) misses samples.
        let stair: Vec<(f64, f64)> = run.iter().step_by(500).copied().collect();
        let worst = run
            .iter()
            .map(|&p| {
                stair
                    .windows(2)
                    .map(|s| segment_distance(p, s[0], s[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        assert!(worst > 0.2);
    }

    #[test]
    fn clipping_cuts_exactly_at_the_frame() {
        let f = frame();
        // In, out through the top edge at x = 300, back in, and a NaN gap.
        let pts = [
            (200.0, 150.0),
            (400.0, -50.0),
            (450.0, 150.0),
            (f64::NAN, 0.0),
            (120.0, 100.0),
            (130.0, 110.0),
        ];
        let parts = clip_to_frame(&pts, &f);
        assert_eq!(parts.len(), 3, "{parts:?}");
        assert_eq!(parts[0], vec![(200.0, 150.0), (300.0, 50.0)]);
        assert!((parts[1][0].1 - 50.0).abs() < 1e-12 && parts[1][1] == (450.0, 150.0));
        assert_eq!(parts[2], vec![(120.0, 100.0), (130.0, 110.0)]);
        // entirely outside: nothing
        assert!(clip_to_frame(&[(0.0, 0.0), (50.0, 10.0)], &f).is_empty());
    }

    #[test]
    fn the_free_corner_is_chosen_for_an_inside_legend() {
        let f = frame();
        // A drop from the upper left to a level near the bottom: only the upper-right corner is
        // free.
        let run: Vec<(f64, f64)> = (0..=400)
            .map(|k| (100.0 + k as f64, 220.0 - 170.0 * (-(k as f64) / 40.0).exp()))
            .collect();
        assert_eq!(
            freest_corner(&f, core::slice::from_ref(&run), 120.0, 50.0),
            Corner::UpperRight
        );
        // and its mirror image, a rise to a level near the top, leaves the lower right free
        let rise: Vec<(f64, f64)> = run.iter().map(|&(x, y)| (x, 300.0 - y)).collect();
        assert_eq!(freest_corner(&f, &[rise], 120.0, 50.0), Corner::LowerRight);
    }

    fn two_runs() -> Figure {
        let curve = |label: &str, a: f64| {
            Curve::new(
                label,
                (0..=1000)
                    .map(|k| (k as f64 * 0.01, (-a * k as f64 * 0.01).exp()))
                    .collect(),
            )
        };
        Figure::new("a & b <test>")
            .panel(
                Panel::new(Axis::new("x", "m"))
                    .curve(curve("slow", 1.0))
                    .curve(curve("fast", 3.0)),
            )
            .panel(
                Panel::log(Axis::new("|x|", "m"))
                    .curve(curve("slow", 1.0))
                    .curve(curve("fast", 3.0)),
            )
    }

    #[test]
    fn the_svg_has_its_text_as_text_one_polyline_per_curve_and_one_legend() {
        let svg = two_runs().to_svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("a &amp; b &lt;test&gt;"), "the title, escaped");
        for text in ["x (m)", "|x| (m)", "time (s)", ">slow<", ">fast<"] {
            assert!(svg.contains(text), "{text} missing");
        }
        // 2 curves × 2 panels + 2 legend swatches
        assert_eq!(svg.matches(r##"<polyline fill="none" stroke="#"##).count(), 6);
        assert_eq!(svg.matches(">slow</text>").count(), 1, "one legend for both panels");
        // the same run has the same colour in both panels
        assert_eq!(svg.matches(&format!("stroke=\"{}\"", hex(0))).count(), 3);
        // no coordinate is rounded to whole pixels
        assert!(svg.contains(".") && svg.split("points=\"").skip(1).any(|p| p.contains('.')));
        std::fs::write("/tmp/two_runs.svg", &svg).unwrap();
    }

    #[test]
    fn legend_on_the_right_is_outside_every_plot_area() {
        let fig = two_runs();
        let svg = fig.to_svg().unwrap();
        let rect = svg.split("<rect x=\"").last().unwrap();
        let x: f64 = rect.split('"').next().unwrap().parse().unwrap();
        // the panels are fig.width wide; the legend column starts after them
        assert!(x >= fig.width as f64, "{x}");
        // every data curve lies left of the legend box
        let data = svg
            .lines()
            .filter(|l| l.starts_with(r##"<polyline fill="none" stroke="#"##) && !l.contains("stroke-dasharray"));
        let xs: Vec<f64> = data
            .flat_map(|l| {
                l.split("points=\"")
                    .nth(1)
                    .unwrap()
                    .trim_end_matches("\"/>")
                    .split(' ')
                    .map(|p| p.split(',').next().unwrap().parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect();
        let swatches = xs.iter().filter(|&&v| v >= x).count();
        assert_eq!(
            swatches, 4,
            "only the two legend swatches (two points each) are right of it"
        );
    }

    /// Approximate boxes (left, top, right, bottom) of the SVG's `<text>` elements, from their
    /// position, anchor, vertical offset and font size (0.6 em per character).
    fn text_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
        let attr = |tag: &str, name: &str| -> Option<String> {
            let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
            Some(tag[at..].split('"').next()?.to_string())
        };
        let mut out = Vec::new();
        for chunk in svg.split("<text").skip(1) {
            let (tag, rest) = chunk.split_once('>').unwrap();
            let text = rest.split("</text>").next().unwrap().trim().to_string();
            let num = |name: &str| attr(tag, name).map_or(0.0, |v| v.parse::<f64>().unwrap());
            let (x, y, size) = (num("x"), num("y"), num("font-size"));
            let width = 0.6 * size * text.chars().count() as f64;
            let left = match attr(tag, "text-anchor").as_deref() {
                Some("middle") => x - width / 2.0,
                Some("end") => x - width,
                _ => x,
            };
            let top = match (attr(tag, "dy").as_deref(), attr(tag, "dominant-baseline").as_deref()) {
                (Some("0.76em"), _) => y,
                (Some("0.5ex"), _) | (_, Some("middle")) => y - 0.5 * size,
                (Some("-0.5ex"), _) => y - size,
                _ => y - 0.8 * size, // baseline
            };
            assert!(attr(tag, "transform").is_none(), "rotated text: {text}");
            out.push((text, [left, top, left + width, top + size]));
        }
        out
    }

    fn overlapping(svg: &str) -> Vec<(String, String)> {
        let boxes = text_boxes(svg);
        let mut bad = Vec::new();
        for (i, (a, p)) in boxes.iter().enumerate() {
            for (b, q) in &boxes[i + 1..] {
                if p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3] {
                    bad.push((a.clone(), b.clone()));
                }
            }
        }
        bad
    }

    #[test]
    fn no_two_labels_collide_in_a_phase_portrait_over_short_panels() {
        // Shaped like the inertia-wheel figure: long axis names with units, short panels.
        let orbit: Vec<(f64, f64)> = (0..2000)
            .map(|k| ((k as f64 * 0.01).cos() * 1.5, -(k as f64 * 0.01).sin() * 1.3))
            .collect();
        let series = |i: usize| {
            Curve::new(
                "hanging (pi,0,0,0)",
                orbit
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (k as f64 * 0.04, if i == 0 { p.0 } else { p.1 }))
                    .collect(),
            )
        };
        let fig = Figure::new("a phase portrait over two time panels")
            .phase_portrait(
                PhasePortrait::new(
                    Axis::new("x1: pendulum angle from upright", "rad"),
                    Axis::new("x3: pendulum angular velocity", "rad/s"),
                )
                .curve(Curve::new("hanging (pi,0,0,0)", orbit.clone()).mark_start()),
            )
            .panel(Panel::new(Axis::new("x1: pendulum angle from upright", "rad")).curve(series(0)))
            .panel(Panel::new(Axis::new("x3: pendulum angular velocity", "rad/s")).curve(series(1)))
            .size(860, 120);
        let svg = fig.to_svg().unwrap();
        assert!(text_boxes(&svg).len() > 30);
        assert_eq!(overlapping(&svg), vec![]);
        // Companion: the check does see a collision (two labels at one spot).
        let two =
            r#"<text x="100" y="100" font-size="13">collides</text><text x="104" y="102" font-size="13">too</text>"#;
        let doubled = svg.replacen("<text", &format!("{two}<text"), 1);
        assert_eq!(overlapping(&doubled).len(), 1);
    }

    #[test]
    fn bad_figures_are_errors() {
        assert!(matches!(Figure::new("empty").to_svg(), Err(PlotError::Empty)));
        let fig = two_runs().legend(Legend::Inside { panel: 5, corner: None });
        assert!(matches!(fig.to_svg(), Err(PlotError::NoSuchPanel(5))));
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        assert_eq!(power_label(-6.0), "1e-6");
        assert_eq!(power_label(0.5), "3.2e0");
        assert_eq!(linear_label(0.1 + 0.2), "0.3");
        assert_eq!(
            y_range(&Panel::log(Axis::new("e", "")).curve(Curve::new("a", vec![(0.0, 1e-3), (1.0, 0.0), (2.0, 2e-9)]))),
            (-9.0, -2.0)
        );
    }
}
