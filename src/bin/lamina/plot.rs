//! Time against error: one point per setting of a sweep, one panel per error measure (FLIP
//! mean and its 99th percentile against GPU time, and a knob's own measure where it has one:
//! a normal encoding's angle, a parallax setting's hit error), the settings on the Pareto
//! front in blue and joined in order of time, the default ringed in red. The plot carries its own font (DejaVu Sans, embedded), so it draws the
//! same on a machine without fonts.

use std::path::Path;

use lamina::Error;
use plotters::prelude::*;

/// One setting of a sweep.
pub(crate) struct Point {
    pub label: String,
    pub time_ms: f64,
    /// One value per panel: FLIP mean and 99th percentile, then the knob's own measures.
    pub errors: Vec<f64>,
    pub front: bool,
    pub default: bool,
}

fn register_font() -> Result<(), String> {
    static ONCE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the embedded font does not load".to_string())
    })
    .clone()
}

/// The axes of a plot: one name per panel (in the order of [`Point::errors`]), and what
/// the front was taken over, for its legend.
pub(crate) struct Axes<'a> {
    pub panels: &'a [&'a str],
    pub front_over: &'a str,
}

/// Writes the time-against-error plot of `points` as a PNG.
pub(crate) fn time_vs_error(path: &Path, title: &str, axes: &Axes, points: &[Point]) -> lamina::Result<()> {
    draw(path, title, axes, points).map_err(|e| Error::input(path, format!("cannot draw the plot: {e}")))
}

fn draw(path: &Path, title: &str, axes: &Axes, points: &[Point]) -> Result<(), Box<dyn std::error::Error>> {
    register_font()?;
    let n = axes.panels.len();
    let root = BitMapBackend::new(path, (600 * n as u32, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 20))?;
    let panels = body.split_evenly((1, n));
    for (k, area) in panels.iter().enumerate() {
        panel(area, axes.panels[k], axes.front_over, points, k)?;
    }
    root.present()?;
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    y_name: &str,
    front_over: &str,
    points: &[Point],
    k: usize,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let t_max = points.iter().map(|p| p.time_ms).fold(0.0, f64::max);
    let e_max = points.iter().map(|p| p.errors[k]).fold(0.0, f64::max);
    // Both axes from 0, so distances read as ratios; headroom for the labels.
    let (x1, y1) = (t_max.max(1e-6) * 1.25, e_max.max(1e-6) * 1.15);
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc("GPU time per frame, ms (median)")
        .y_desc(y_name)
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()?;
    let mut front: Vec<&Point> = points.iter().filter(|p| p.front).collect();
    front.sort_by(|a, b| a.time_ms.total_cmp(&b.time_ms));
    chart
        .draw_series(LineSeries::new(front.iter().map(|p| (p.time_ms, p.errors[k])), BLUE.stroke_width(2)))?
        .label(format!("Pareto front ({front_over})"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    let anchor = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Bottom,
    );
    // Labels are placed right of their points, moved down a line at a time while they would
    // overlap one already placed (settings that measure alike sit on top of each other).
    let mut placed: Vec<(i32, i32, i32)> = Vec::new();
    for p in points {
        let at = (p.time_ms, p.errors[k]);
        let colour = if p.front { BLUE } else { RGBColor(150, 150, 150) };
        chart.draw_series(std::iter::once(Circle::new(at, 5, colour.filled())))?;
        if p.default {
            chart.draw_series(std::iter::once(Circle::new(at, 10, RED.stroke_width(2))))?;
        }
        let label = if p.default { format!("{} (default)", p.label) } else { p.label.clone() };
        let (px, py) = chart.backend_coord(&at);
        let width = 7 * label.chars().count() as i32;
        let mut dy = -2;
        while placed.iter().any(|&(x, y, w)| px < x + w && x < px + width && (py + dy - y).abs() < 15) {
            dy += 15;
        }
        placed.push((px, py + dy, width));
        let style = ("sans-serif", 13).into_font().color(&BLACK).pos(anchor);
        chart.draw_series(std::iter::once(EmptyElement::at(at) + Text::new(label, (8, dy), style)))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
