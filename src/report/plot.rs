//! The report's plot: error (linear-light colour RMS) against median time, log–log, one
//! point per method, one colour per input; the tolerance sweep as hollow points.

use super::{Row, EXACT_CHECK};
use crate::{Error, Result};
use plotters::prelude::*;

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A plotted point: time, error, label, whether it is a sweep point.
struct Point {
    ms: f64,
    err: f64,
    label: String,
    sweep: bool,
}

fn points(rows: &[Row], fixture: &str) -> Vec<Point> {
    let check = format!("exact vs {EXACT_CHECK}");
    rows.iter()
        .filter(|r| r.fixture == fixture)
        // `exact` against itself is 0: its point is the check against supersampling.
        .filter(|r| !(r.method == "exact" && r.truth == "exact"))
        .map(|r| {
            let sweep = r.method.starts_with("exact@");
            let label = if r.method == check {
                "exact (vs ss64)".to_string()
            } else if sweep {
                format!("tol {}", &r.method["exact@".len()..])
            } else {
                r.method.clone()
            };
            Point {
                ms: r.median_ms,
                err: r.color.rms,
                label,
                sweep,
            }
        })
        .filter(|p| p.ms.is_finite() && p.ms > 0.0 && p.err.is_finite() && p.err > 0.0)
        .collect()
}

/// The plot as SVG text.
pub fn svg(rows: &[Row]) -> Result<String> {
    let mut fixtures: Vec<&str> = Vec::new();
    for r in rows {
        if !fixtures.contains(&r.fixture.as_str()) {
            fixtures.push(&r.fixture);
        }
    }
    let series: Vec<(&str, Vec<Point>)> = fixtures.iter().map(|f| (*f, points(rows, f))).collect();
    let all = || series.iter().flat_map(|(_, p)| p.iter());
    let bounds = |f: fn(&Point) -> f64| {
        let (lo, hi) = all().map(f).fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo.is_finite() && hi > 0.0 {
            (lo / 2.0, hi * 2.0)
        } else {
            (1e-3, 1.0)
        }
    };
    let (x0, x1) = bounds(|p| p.ms);
    let (y0, y1) = bounds(|p| p.err);
    // Headroom for the legend.
    let y1 = y1 * 8.0;
    // Room for the labels right of the points.
    let x1 = x1 * 2.0;
    let plot_err = |e: &dyn std::fmt::Display| Error::Io(format!("report.svg: plotting: {e}"));

    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (960, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(&e))?;
        let (upper, lower) = root.split_vertically(650);
        lower
            .draw(&Text::new(
                "Filled: methods (box methods against exact; exact against supersample:64:box). \
                 Hollow: exact at tolerance T px against exact at 1/1024 px.",
                (16, 6),
                ("sans-serif", 13),
            ))
            .map_err(|e| plot_err(&e))?;
        let mut chart = ChartBuilder::on(&upper)
            .caption(
                "prefilter report: error against time (log–log)",
                ("sans-serif", 22),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| plot_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("median rasterise + composite time (ms)")
            .y_desc("RMS error, linear-light premultiplied RGBA")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v}"))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(|e| plot_err(&e))?;
        for (i, (name, pts)) in series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(pts.iter().map(|p| {
                    let style = if p.sweep {
                        color.stroke_width(2)
                    } else {
                        color.filled()
                    };
                    EmptyElement::at((p.ms, p.err))
                        + Circle::new((0, 0), if p.sweep { 4 } else { 6 }, style)
                        + Text::new(p.label.clone(), (8, -4), ("sans-serif", 12))
                }))
                .map_err(|e| plot_err(&e))?
                .label(*name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, color.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| plot_err(&e))?;
        root.present().map_err(|e| plot_err(&e))?;
    }
    Ok(out)
}
