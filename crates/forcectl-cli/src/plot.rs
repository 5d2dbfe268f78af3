//! SVG plots: the root locus (Nemec & Zlajpah 1994 Fig. 2) and time series (Fig. 5, 6).

use plotters::prelude::*;

use crate::error::CliError;
use crate::locus::Locus;

/// Plot size in pixels.
const LOCUS_SIZE: (u32, u32) = (760, 760);
const SERIES_SIZE: (u32, u32) = (900, 520);

fn plot_error(what: &str) -> impl Fn(String) -> CliError + '_ {
    move |message| CliError::Plot { what: what.to_string(), message }
}

/// The root locus in the z-plane: unit circle, the constant-ζ contour of the
/// design, the branches, open-loop poles (×) and zeros (○), and the
/// closed-loop poles at the critical gain (red) and the design gain (blue).
pub(crate) fn root_locus_svg(locus: &Locus, title: &str, zeta: f64) -> Result<String, CliError> {
    let err = plot_error("the root locus");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, LOCUS_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let r = locus.extent().clamp(1.2, 3.0) * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("Re z")
            .y_desc("Im z")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let circle = (0..=360).map(|d| {
            let a = (d as f64).to_radians();
            (a.cos(), a.sin())
        });
        chart
            .draw_series(LineSeries::new(circle, BLACK.stroke_width(1)))
            .map_err(|e| err(e.to_string()))?
            .label("unit circle")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
        // Constant damping ζ: z = exp(−ζ/√(1−ζ²) θ + jθ), θ in [−π, π].
        let slope = zeta / (1.0 - zeta * zeta).sqrt();
        let contour = (-180..=180).map(|d| {
            let th = (d as f64).to_radians();
            let m = (-slope * th.abs()).exp();
            (m * th.cos(), m * th.sin())
        });
        chart
            .draw_series(LineSeries::new(contour, RGBColor(150, 150, 150).stroke_width(1)))
            .map_err(|e| err(e.to_string()))?
            .label(format!("ζ = {zeta}"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RGBColor(150, 150, 150)));
        let inside = |z: &forcectl_sim::design::C64| z.re.abs() <= r && z.im.abs() <= r;
        for (b, branch) in locus.branches.iter().enumerate() {
            let colour = Palette99::pick(b + 1).to_rgba();
            // Break the line where it leaves the view.
            let mut segment: Vec<(f64, f64)> = Vec::new();
            let mut segments = Vec::new();
            for z in branch {
                if inside(z) {
                    segment.push((z.re, z.im));
                } else if !segment.is_empty() {
                    segments.push(std::mem::take(&mut segment));
                }
            }
            segments.push(segment);
            for s in segments.into_iter().filter(|s| s.len() > 1) {
                chart.draw_series(LineSeries::new(s, colour.stroke_width(2))).map_err(|e| err(e.to_string()))?;
            }
        }
        let cross = |z: &forcectl_sim::design::C64| Cross::new((z.re, z.im), 6, BLACK.stroke_width(2));
        chart
            .draw_series(locus.open_poles.iter().filter(|z| inside(z)).map(cross))
            .map_err(|e| err(e.to_string()))?
            .label("open-loop poles")
            .legend(|(x, y)| Cross::new((x + 8, y), 5, BLACK.stroke_width(2)));
        chart
            .draw_series(locus.zeros.iter().filter(|z| inside(z)).map(|z| Circle::new((z.re, z.im), 6, BLACK)))
            .map_err(|e| err(e.to_string()))?
            .label("open-loop zeros")
            .legend(|(x, y)| Circle::new((x + 8, y), 5, BLACK));
        for (marked, colour, name) in [(&locus.critical, RED, "critical"), (&locus.design, BLUE, "design")] {
            chart
                .draw_series(
                    marked.poles.iter().filter(|z| inside(z)).map(|z| Circle::new((z.re, z.im), 5, colour.filled())),
                )
                .map_err(|e| err(e.to_string()))?
                .label(format!("{name} K_f = {:.4e} rad/N", marked.gain))
                .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}

/// One line of a time-series panel.
pub(crate) struct Series {
    /// Legend text.
    pub(crate) name: String,
    /// Colour.
    pub(crate) colour: RGBColor,
    /// `(t, y)` points; non-finite ones are skipped.
    pub(crate) points: Vec<(f64, f64)>,
}

/// One panel of a time-series plot.
pub(crate) struct Panel {
    /// Y axis label (with units).
    pub(crate) y_label: String,
    /// The lines.
    pub(crate) series: Vec<Series>,
    /// Times marked with a vertical dashed line (e.g. a stiffness change).
    pub(crate) marks: Vec<f64>,
    /// Y range; `None` fits the data.
    pub(crate) y_range: Option<(f64, f64)>,
}

/// Colours of the time-series plots.
pub(crate) const FIXED: RGBColor = RGBColor(200, 40, 40);
pub(crate) const ADAPTIVE: RGBColor = RGBColor(30, 90, 200);
pub(crate) const REFERENCE: RGBColor = RGBColor(0, 0, 0);
pub(crate) const TRUTH: RGBColor = RGBColor(120, 120, 120);

/// Panels stacked over one time axis (s).
pub(crate) fn time_series_svg(title: &str, panels: &[Panel]) -> Result<String, CliError> {
    let err = plot_error(title);
    let mut svg = String::new();
    {
        let size = (SERIES_SIZE.0, SERIES_SIZE.1 * panels.len().max(1) as u32 * 3 / 4 + 60);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let root = root.titled(title, ("sans-serif", 18)).map_err(|e| err(e.to_string()))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            let finite =
                || panel.series.iter().flat_map(|s| s.points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite());
            let (t0, t1) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
            let (y0, y1) = panel.y_range.unwrap_or_else(|| {
                let (lo, hi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
                let pad = 0.05 * (hi - lo).max(1e-12);
                (lo - pad, hi + pad)
            });
            if !(t0.is_finite() && t1 > t0 && y0.is_finite() && y1 > y0) {
                continue;
            }
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(70)
                .build_cartesian_2d(t0..t1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(panel.y_label.as_str())
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for &m in &panel.marks {
                let dashes = (0..40).map(|k| {
                    let a = y0 + (y1 - y0) * k as f64 / 40.0;
                    PathElement::new(vec![(m, a), (m, a + 0.5 * (y1 - y0) / 40.0)], TRUTH)
                });
                chart.draw_series(dashes).map_err(|e| err(e.to_string()))?;
            }
            for s in &panel.series {
                let colour = s.colour;
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|(t, y)| (t, y.clamp(y0, y1)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}
