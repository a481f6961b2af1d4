//! The report's plot: error (linear-light colour RMS) against median time, log–log, one
//! point per method against the most accurate truth for its filter (see [`super::points`]),
//! one colour per input, each input's Pareto front as a line; the tolerance sweep as hollow
//! points, methods that are their own truth as squares at their verified bound.

use super::points::{pareto_front, points, Kind, Point};
use super::Row;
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
                "Dots: box methods against exact-scene (the scene truth), other filters against \
                 supersample:128:FILTER. Squares: verified bounds. Hollow: exact at tolerance \
                 T px against 1/1024 px. Lines: Pareto fronts.",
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
            let front: Vec<(f64, f64)> = pareto_front(pts)
                .into_iter()
                .map(|k| (pts[k].ms, pts[k].err))
                .collect();
            chart
                .draw_series(LineSeries::new(front, color.stroke_width(1)))
                .map_err(|e| plot_err(&e))?;
            chart
                .draw_series(pts.iter().map(|p| {
                    let mark: DynElement<_, _> = match p.kind {
                        Kind::Measured => Circle::new((0, 0), 6, color.filled()).into_dyn(),
                        Kind::Sweep => Circle::new((0, 0), 4, color.stroke_width(2)).into_dyn(),
                        Kind::Bound => {
                            Rectangle::new([(-5, -5), (5, 5)], color.filled()).into_dyn()
                        }
                    };
                    EmptyElement::at((p.ms, p.err))
                        + mark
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
