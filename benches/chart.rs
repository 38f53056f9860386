//! The SVG chart of BENCHMARKS.md: op count, instructions/call and ns/call against n for
//! pi-control, SymPy and run-time AD, on log scales.  Reads `benches/results/summary.tsv`
//! (written by benches/report.py) and writes `benches/results/chart.svg`.
//!
//!   cargo bench --bench chart [-- IN.tsv OUT.svg]
use plotters::prelude::*;

struct Row {
    imp: String,
    n: f64,
    vals: [Option<f64>; 3], // ops, ns/call, instructions/call
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let input = args.first().cloned().unwrap_or_else(|| "benches/results/summary.tsv".into());
    let output = args.get(1).cloned().unwrap_or_else(|| "benches/results/chart.svg".into());
    let text = match std::fs::read_to_string(&input) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("chart: no {input} ({e}); run benches/report.sh first");
            return;
        }
    };
    let rows: Vec<Row> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            let num = |i: usize| c.get(i).and_then(|s| s.parse::<f64>().ok()).filter(|v| *v > 0.0);
            Row { imp: c[0].to_string(), n: c[1].parse().unwrap(), vals: [num(2), num(3), num(4)] }
        })
        .collect();

    let root = SVGBackend::new(&output, (1500, 520)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let panels = root.split_evenly((1, 3));
    let titles = ["op count of control", "ns per call (criterion median)", "instructions per call (callgrind)"];
    let series = [("pi-control", RGBColor(0, 114, 178)), ("SymPy", RGBColor(213, 94, 0)), ("run-time AD", RGBColor(0, 158, 115))];
    for (k, area) in panels.iter().enumerate() {
        let vals: Vec<f64> = rows.iter().filter_map(|r| r.vals[k]).collect();
        if vals.is_empty() {
            continue;
        }
        let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().cloned().fold(0.0, f64::max);
        let (lo, hi) = (10f64.powf(lo.log10().floor()), 10f64.powf(hi.log10().ceil()));
        let mut chart = ChartBuilder::on(area)
            .caption(titles[k], ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5f64..12.5f64, (lo..hi).log_scale())
            .unwrap();
        chart
            .configure_mesh()
            .x_desc("n (chain-n)")
            .x_labels(12)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .unwrap();
        for (name, color) in series {
            let pts: Vec<(f64, f64)> =
                rows.iter().filter(|r| r.imp == name).filter_map(|r| r.vals[k].map(|v| (r.n, v))).collect();
            if pts.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .unwrap()
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled()))).unwrap();
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .unwrap();
    }
    root.present().unwrap();
    println!("wrote {output}");
}
