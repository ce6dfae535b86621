//! Line charts in SVG with plotters: one figure = a title and a grid of panels, each with
//! its own axes (linear or logarithmic y), series and legend.

use std::path::Path;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Colours of the series, in order (colour-blind-safe "tab10" palette).
pub(super) const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Grey for reference lines.
pub(super) const GREY: RGBColor = RGBColor(120, 120, 120);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// A solid line.
    Line,
    /// A dashed line (references: straight path, zero, limits).
    Dashed,
    /// Filled circles at the points (start, goal, zero crossings).
    Markers,
}

/// One series of a panel.
#[derive(Debug, Clone)]
pub(super) struct Series {
    /// Legend entry; empty = not in the legend.
    pub(super) label: String,
    /// The points `(x, y)`.
    pub(super) points: Vec<(f64, f64)>,
    /// Colour.
    pub(super) colour: RGBColor,
    /// Line, dashed or markers.
    pub(super) kind: Kind,
}

impl Series {
    /// A solid line with the `k`-th colour.
    pub(super) fn line(label: impl Into<String>, k: usize, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            colour: COLOURS[k % COLOURS.len()],
            kind: Kind::Line,
        }
    }

    /// A grey dashed reference line.
    pub(super) fn reference(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            colour: GREY,
            kind: Kind::Dashed,
        }
    }

    /// Black markers.
    pub(super) fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            colour: BLACK,
            kind: Kind::Markers,
        }
    }
}

/// Where a panel's legend goes.
pub(super) use plotters::chart::SeriesLabelPosition as LegendAt;

/// One chart.
#[derive(Debug, Clone)]
pub(super) struct Panel {
    /// Caption above the chart.
    pub(super) caption: String,
    /// x-axis description with unit.
    pub(super) x_label: String,
    /// y-axis description with unit.
    pub(super) y_label: String,
    /// The series.
    pub(super) series: Vec<Series>,
    /// Logarithmic y axis (non-positive values are left out).
    pub(super) log_y: bool,
    /// Legend position.
    pub(super) legend: LegendAt,
}

impl Panel {
    /// A panel with a linear y axis and the legend at the upper right.
    pub(super) fn new(
        caption: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            caption: caption.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            log_y: false,
            legend: LegendAt::UpperRight,
        }
    }

    /// Add a series.
    pub(super) fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Logarithmic y axis.
    pub(super) fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    /// Legend position.
    pub(super) fn legend(mut self, at: LegendAt) -> Self {
        self.legend = at;
        self
    }

    /// Data range `(x_min, x_max, y_min, y_max)` with a 5 % pad (log: a factor).
    fn range(&self) -> Result<(f64, f64, f64, f64)> {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &self.series {
            for &(x, y) in &s.points {
                if !x.is_finite() || !y.is_finite() || (self.log_y && y <= 0.0) {
                    continue;
                }
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if !(x0 <= x1 && y0 <= y1) {
            return Err(anyhow!("panel `{}` has no finite data", self.caption));
        }
        let widen = |lo: f64, hi: f64| {
            let span = if hi > lo {
                hi - lo
            } else {
                lo.abs().max(1e-12)
            };
            (lo - 0.05 * span, hi + 0.05 * span)
        };
        let (x0, x1) = widen(x0, x1);
        let (y0, y1) = if self.log_y {
            let (lo, hi) = (y0.log10(), y1.log10());
            let pad = 0.05 * (hi - lo).max(0.5);
            (10f64.powf(lo - pad), 10f64.powf(hi + pad))
        } else {
            widen(y0, y1)
        };
        Ok((x0, x1, y0, y1))
    }
}

/// Tick labels: few significant digits, scientific for very small or large values;
/// `span` is the axis range, below 1e-9 of which a tick is zero (not `-5.6e-17`).
fn tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if a <= 1e-9 * span.abs() {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.into() }
    }
}

/// Draw the panels on a `rows × cols` grid under `title` and write the SVG to `path`.
pub(super) fn render(
    path: &Path,
    title: &str,
    panels: &[Panel],
    grid: (usize, usize),
    size: (u32, u32),
) -> Result<()> {
    let draw = || -> Result<()> {
        let root = SVGBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        let body = root.titled(title, ("sans-serif", 22))?;
        let areas = body.split_evenly(grid);
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        root.present()?;
        Ok(())
    };
    draw().with_context(|| format!("cannot draw {}", path.display()))
}

fn draw_panel(panel: &Panel, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<()> {
    let (x0, x1, y0, y1) = panel.range()?;
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.caption, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72);
    if panel.log_y {
        let mut chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|v| tick(*v, x1 - x0))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for s in &panel.series {
            let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|&(_, y)| y > 0.0).collect();
            draw_series(&mut chart, s, pts)?;
        }
        legend(&mut chart, panel)?;
    } else {
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|v| tick(*v, x1 - x0))
            .y_label_formatter(&|v| tick(*v, y1 - y0))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for s in &panel.series {
            draw_series(&mut chart, s, s.points.clone())?;
        }
        legend(&mut chart, panel)?;
    }
    Ok(())
}

fn draw_series<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    s: &Series,
    pts: Vec<(f64, f64)>,
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let colour = s.colour;
    // A legend entry is drawn for every series that has a legend function, so only the
    // labelled ones get one.
    let labelled = !s.label.is_empty();
    match s.kind {
        Kind::Line | Kind::Dashed => {
            let style = colour.stroke_width(if s.kind == Kind::Line { 2 } else { 1 });
            let anno = if s.kind == Kind::Line {
                chart.draw_series(LineSeries::new(pts, style))?
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 10, 5, style))?
            };
            if labelled {
                anno.label(&s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
        Kind::Markers => {
            let anno = chart.draw_series(
                pts.into_iter()
                    .map(move |p| Circle::new(p, 4, colour.filled())),
            )?;
            if labelled {
                anno.label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            }
        }
    }
    Ok(())
}

fn legend<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    panel: &Panel,
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    if panel.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 14))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.0, 1.0), "0");
        assert_eq!(tick(-5.6e-17, 0.6), "0");
        assert_eq!(tick(1.5, 1.0), "1.5");
        assert_eq!(tick(20.0, 20.0), "20");
        assert_eq!(tick(-0.00001, 1e-4), "-1.0e-5");
        assert_eq!(tick(0.1250, 1.0), "0.125");
    }

    #[test]
    fn a_panel_without_data_is_an_error() {
        let p = Panel::new("empty", "x", "y").log_y().with(Series::line(
            "negative only",
            0,
            vec![(0.0, -1.0)],
        ));
        assert!(p.range().is_err());
    }
}
