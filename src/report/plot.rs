//! The convergence plot: the MAP graph's probability and the pose spread per iteration
//! (plotters, drawn into a buffer with a bundled font and saved through `image`).

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// DejaVu Sans (its licence beside it), so text draws without system font libraries.
const FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

pub(crate) fn register_font() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bundled font is valid TrueType; a failure would only mean unlabelled plots.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Why a plot could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Drawing failed.
    #[error("cannot draw the plot: {0}")]
    Draw(String),
    /// Saving failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
}

/// When the filter counts as converged, as the convergence plot draws it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// The MAP graph's probability at least this.
    pub probability: f64,
    /// Every object's pose spread at most this, millimetres.
    pub spread_mm: f64,
}

/// Writes a 720 × 400 PNG: MAP probability (left axis) and the largest object spread in
/// millimetres (right axis) per step of the filter's search, ticks at whole steps, each threshold of
/// convergence drawn dashed in its series' colour.
pub fn convergence_plot(
    path: &Path,
    probability: &[f64],
    spread_mm: &[f64],
    thresholds: Thresholds,
) -> Result<(), PlotError> {
    register_font();
    let (width, height) = (720u32, 400u32);
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let last = (probability.len().max(2) - 1) as i32;
        let max_spread = spread_mm
            .iter()
            .copied()
            .fold(thresholds.spread_mm, f64::max)
            .max(1.0)
            * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Convergence: MAP graph probability and pose spread per search step",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(52)
            .right_y_label_area_size(52)
            .build_cartesian_2d(0i32..last, 0f64..1.05)
            .map_err(|e| draw(&e))?
            .set_secondary_coord(0i32..last, 0f64..max_spread);
        chart
            .configure_mesh()
            .x_labels((last as usize + 1).min(16))
            .x_label_formatter(&|x| x.to_string())
            .x_desc(
                "search step (one assignment of objects to groups each, filtered to convergence)",
            )
            .y_desc("MAP graph probability")
            .draw()
            .map_err(|e| draw(&e))?;
        chart
            .configure_secondary_axes()
            .y_desc("largest pose spread (mm)")
            .draw()
            .map_err(|e| draw(&e))?;
        chart
            .draw_series(DashedLineSeries::new(
                [(0, thresholds.probability), (last, thresholds.probability)],
                8,
                5,
                BLUE.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| draw(&e))?
            .label(format!("converged: p ≥ {:.2}", thresholds.probability))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.mix(0.6)));
        chart
            .draw_secondary_series(DashedLineSeries::new(
                [(0, thresholds.spread_mm), (last, thresholds.spread_mm)],
                8,
                5,
                RED.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| draw(&e))?
            .label(format!(
                "converged: spread ≤ {:.0} mm",
                thresholds.spread_mm
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.mix(0.6)));
        chart
            .draw_series(LineSeries::new(
                probability.iter().enumerate().map(|(i, p)| (i as i32, *p)),
                BLUE.stroke_width(2),
            ))
            .map_err(|e| draw(&e))?
            .label("MAP probability")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
        chart
            .draw_secondary_series(LineSeries::new(
                spread_mm.iter().enumerate().map(|(i, s)| (i as i32, *s)),
                RED.stroke_width(2),
            ))
            .map_err(|e| draw(&e))?
            .label("pose spread")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::MiddleRight)
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    let image: image::RgbImage = image::ImageBuffer::from_raw(width, height, buffer)
        .ok_or_else(|| PlotError::Draw("buffer size".into()))?;
    write(path, image)
}

/// Saves a picture, atomically.
pub fn write(path: &Path, image: image::RgbImage) -> Result<(), PlotError> {
    crate::atomic_write::write_png(path, image).map_err(|e| PlotError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
