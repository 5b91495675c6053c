//! The reliability diagram: how often estimates reported with a probability were right, per
//! bin of that probability, against the diagonal a calibrated estimator follows.

use super::plot::{register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// Writes a 640 × 560 PNG of the reliability diagram: for each of the ten probability bins
/// `(estimates, right, mean reported probability)`, a bar at its accuracy with the estimate
/// count above it, a dot at its mean reported probability, and the diagonal.
pub fn reliability_diagram(path: &Path, bins: &[(usize, usize, f64)]) -> Result<(), PlotError> {
    register_font();
    let (width, height) = (640u32, 560u32);
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    let draw = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Reliability of the reported MAP graph probability",
                ("sans-serif", 20),
            )
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0f64..1f64, 0f64..1.08f64)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .x_desc("reported probability of the MAP graph")
            .y_desc("share of estimates that were right")
            .x_labels(11)
            .y_labels(11)
            .draw()
            .map_err(|e| draw(&e))?;
        let n = bins.len().max(1) as f64;
        for (bin, (count, right, _)) in bins.iter().enumerate() {
            if *count == 0 {
                continue;
            }
            let (x0, x1) = (bin as f64 / n, (bin + 1) as f64 / n);
            let accuracy = *right as f64 / *count as f64;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0 + 0.008, 0.0), (x1 - 0.008, accuracy)],
                    RGBColor(90, 140, 210).filled(),
                )))
                .map_err(|e| draw(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{count}"),
                    ((x0 + x1) / 2.0 - 0.02, (accuracy + 0.05).min(1.07)),
                    ("sans-serif", 13),
                )))
                .map_err(|e| draw(&e))?;
        }
        chart
            .draw_series(LineSeries::new(
                [(0.0, 0.0), (1.0, 1.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(|e| draw(&e))?
            .label("calibrated")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
        chart
            .draw_series(bins.iter().filter(|b| b.0 > 0).map(|(count, right, mean)| {
                Circle::new((*mean, *right as f64 / *count as f64), 4, RED.filled())
            }))
            .map_err(|e| draw(&e))?
            .label("accuracy at the bin's mean reported probability")
            .legend(|(x, y)| Circle::new((x + 9, y), 4, RED.filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    let image: image::RgbImage = image::ImageBuffer::from_raw(width, height, buffer)
        .ok_or_else(|| PlotError::Draw("buffer size".into()))?;
    image.save(path).map_err(|e| PlotError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
