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

/// Writes a 720 × 400 PNG: MAP probability (left axis) and the largest object spread in
/// millimetres (right axis) per iteration.
pub fn convergence_plot(
    path: &Path,
    probability: &[f64],
    spread_mm: &[f64],
) -> Result<(), PlotError> {
    register_font();
    let (width, height) = (720u32, 400u32);
    let mut buffer = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let iterations = probability.len().max(2) as f64 - 1.0;
        let max_spread = spread_mm.iter().copied().fold(1.0f64, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption("Convergence", ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(52)
            .right_y_label_area_size(52)
            .build_cartesian_2d(0f64..iterations, 0f64..1.05)
            .map_err(|e| draw(&e))?
            .set_secondary_coord(0f64..iterations, 0f64..max_spread);
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("MAP graph probability")
            .draw()
            .map_err(|e| draw(&e))?;
        chart
            .configure_secondary_axes()
            .y_desc("pose spread (mm)")
            .draw()
            .map_err(|e| draw(&e))?;
        chart
            .draw_series(LineSeries::new(
                probability.iter().enumerate().map(|(i, p)| (i as f64, *p)),
                BLUE.stroke_width(2),
            ))
            .map_err(|e| draw(&e))?
            .label("MAP probability")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
        chart
            .draw_secondary_series(LineSeries::new(
                spread_mm.iter().enumerate().map(|(i, s)| (i as f64, *s)),
                RED.stroke_width(2),
            ))
            .map_err(|e| draw(&e))?
            .label("pose spread")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    let image: image::RgbImage = image::ImageBuffer::from_raw(width, height, buffer)
        .ok_or_else(|| PlotError::Draw("buffer size".into()))?;
    crate::atomic_write::write_png(path, image).map_err(|e| PlotError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Writes the residual between an observed and a rendered depth image for people: black where
/// they agree, through red to white at 3 cm or more apart; blue where only one has a reading;
/// grey where neither has.
pub fn residual_png(
    path: &Path,
    observed: &crate::sensor::DepthImage,
    rendered: &crate::sensor::DepthImage,
) -> Result<(), PlotError> {
    let pixels: Vec<u8> = observed
        .data()
        .iter()
        .zip(rendered.data())
        .flat_map(|(o, r)| match (*o > 0.0, *r > 0.0) {
            (true, true) => {
                let t = ((o - r).abs() / 0.03).min(1.0);
                let red = (t * 2.0).min(1.0);
                let white = (t * 2.0 - 1.0).max(0.0);
                [
                    (red * 255.0) as u8,
                    (white * 255.0) as u8,
                    (white * 255.0) as u8,
                ]
            }
            (false, false) => [60, 60, 60],
            _ => [40, 80, 220],
        })
        .collect();
    let image: image::RgbImage =
        image::ImageBuffer::from_raw(observed.width(), observed.height(), pixels)
            .ok_or_else(|| PlotError::Draw("image sizes differ".into()))?;
    crate::atomic_write::write_png(path, image).map_err(|e| PlotError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// A picture of the work area for people: the part of a depth image that shows the middle of
/// the table, each pixel coloured by its height above the table (grey at the table top, blue
/// through yellow up to 20 cm, black without a reading), enlarged `scale` times.
pub fn height_picture(
    image: &crate::sensor::DepthImage,
    camera: &crate::sensor::Camera,
    scale: u32,
) -> image::RgbImage {
    let (width, height) = (image.width(), image.height());
    let mut u_range = (width as f64, 0.0f64);
    let mut v_range = (height as f64, 0.0f64);
    for x in [-0.3, 0.3] {
        for y in [-0.2, 0.25] {
            for z in [0.0, 0.25] {
                if let Some((u, v, _)) = camera.project(&nalgebra::Point3::new(x, y, z)) {
                    u_range = (u_range.0.min(u), u_range.1.max(u));
                    v_range = (v_range.0.min(v), v_range.1.max(v));
                }
            }
        }
    }
    let clamp = |value: f64, limit: u32| value.clamp(0.0, limit as f64) as u32;
    let (u0, u1) = (
        clamp(u_range.0.floor(), width),
        clamp(u_range.1.ceil(), width),
    );
    let (v0, v1) = (
        clamp(v_range.0.floor(), height),
        clamp(v_range.1.ceil(), height),
    );
    let (crop_w, crop_h) = (
        (u1.saturating_sub(u0)).max(1),
        (v1.saturating_sub(v0)).max(1),
    );
    let scale = scale.max(1);
    image::RgbImage::from_fn(crop_w * scale, crop_h * scale, |x, y| {
        let (u, v) = (u0 + x / scale, v0 + y / scale);
        let Some(depth) = image.get(u, v) else {
            return image::Rgb([0, 0, 0]);
        };
        let z = camera.back_project(u as f64, v as f64, depth as f64).z;
        if z < 0.005 {
            return image::Rgb([150, 150, 150]);
        }
        let t = (z / 0.2).clamp(0.0, 1.0) as f32;
        let stops = [
            [40.0, 40.0, 160.0],
            [30.0, 160.0, 200.0],
            [60.0, 190.0, 90.0],
            [250.0, 220.0, 40.0],
        ];
        let scaled = t * 3.0;
        let index = (scaled as usize).min(2);
        let f = scaled - index as f32;
        let mix = |c: usize| (stops[index][c] * (1.0 - f) + stops[index + 1][c] * f) as u8;
        image::Rgb([mix(0), mix(1), mix(2)])
    })
}
