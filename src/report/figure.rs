//! Pictures of depth images for people: one colouring everywhere (height above the table), at
//! the camera's full resolution, each with a title, a colour bar in millimetres and the
//! estimated objects outlined and named; the residual between two images diverging around zero;
//! the run's timeline with its steps, actions and probabilities labelled.
//!
//! Pictures are composed as `image` buffers; text is drawn with plotters' bitmap backend over
//! them, with the bundled font, so nothing depends on system font libraries.

use super::plot::register_font;
use crate::geometry::GeometryDb;
use crate::render::{Placed, Renderer};
use crate::scene::SceneGraph;
use crate::sensor::{Camera, DepthImage};
use image::{imageops, Rgb, RgbImage};
use plotters::prelude::*;

/// The heights above the table the colour scale spans, metres: 0 to 20 cm.
pub const HEIGHT_RANGE: f64 = 0.2;
/// Readings this close to the table top (metres) are coloured as the table.
const TABLE_BAND: f64 = 0.005;
/// The residual's scale, metres either side of zero.
pub const RESIDUAL_RANGE: f64 = 0.03;

/// Grey: the table top.
pub const TABLE_COLOUR: Rgb<u8> = Rgb([150, 150, 150]);
/// Black: no reading.
pub const NO_READING: Rgb<u8> = Rgb([0, 0, 0]);

const TITLE_HEIGHT: u32 = 36;
const BAR_WIDTH: u32 = 130;
const WHITE_PIXEL: Rgb<u8> = Rgb([255, 255, 255]);

/// Where an estimated object shows in an image: its visible pixels, and its name.
#[derive(Clone, Debug)]
pub struct Outline {
    /// The object's name.
    pub name: String,
    /// Visible pixels, row by row, at the image's resolution.
    pub mask: Vec<bool>,
    /// The image's width.
    pub width: u32,
}

/// The visible pixels of each object of `scene` that the renderer draws: where the object's
/// own surface is the nearest one in the whole rendering.
pub fn object_outlines(
    renderer: &Renderer,
    scene: &SceneGraph,
    database: &GeometryDb,
) -> Vec<Outline> {
    let full = renderer.render_scene(scene, database);
    let background = renderer.background().data();
    let mut workspace = renderer.workspace();
    let mut outlines = Vec::new();
    for id in scene.objects().filter(|id| !scene.is_held(*id)) {
        let Some(geometry) = scene.geometry_name(id) else {
            continue;
        };
        let (Some(mesh), Some(pose)) = (renderer.mesh_id(geometry), scene.world_pose(id, database))
        else {
            continue;
        };
        let placed = Placed {
            mesh,
            pose: pose.cast::<f32>(),
        };
        renderer.render(&[placed], &mut workspace);
        let alone = workspace.depth().data();
        let mask = alone
            .iter()
            .zip(background)
            .zip(full.data())
            .map(|((a, b), f)| *a > 0.0 && a != b && (a - f).abs() < 0.002)
            .collect();
        outlines.push(Outline {
            name: scene.name(id).to_string(),
            mask,
            width: full.width(),
        });
    }
    outlines
}

/// The colour of a height above the table (metres): grey at the table top, then dark blue
/// through cyan and green to yellow at [`HEIGHT_RANGE`] and above.
pub fn height_colour(height: f64) -> Rgb<u8> {
    if height < TABLE_BAND {
        return TABLE_COLOUR;
    }
    ramp(
        &[
            [40.0, 40.0, 160.0],
            [30.0, 160.0, 200.0],
            [60.0, 190.0, 90.0],
            [250.0, 220.0, 40.0],
        ],
        height / HEIGHT_RANGE,
    )
}

/// The colour of a residual (observed minus estimated depth, metres): white at zero, red where
/// the camera sees nearer than the estimate (something the estimate lacks), blue where it sees
/// farther (the estimate puts something where nothing is), full at ±[`RESIDUAL_RANGE`].
pub fn residual_colour(residual: f64) -> Rgb<u8> {
    ramp(
        &[
            [40.0, 70.0, 200.0],
            [255.0, 255.0, 255.0],
            [200.0, 30.0, 30.0],
        ],
        0.5 - residual / (2.0 * RESIDUAL_RANGE),
    )
}

/// Linear interpolation between evenly spaced colour stops, `t` clamped to 0..1.
fn ramp(stops: &[[f32; 3]], t: f64) -> Rgb<u8> {
    let scaled = t.clamp(0.0, 1.0) as f32 * (stops.len() - 1) as f32;
    let index = (scaled as usize).min(stops.len() - 2);
    let f = scaled - index as f32;
    let mix = |c: usize| (stops[index][c] * (1.0 - f) + stops[index + 1][c] * f).round() as u8;
    Rgb([mix(0), mix(1), mix(2)])
}

/// Each pixel of a depth image coloured by its height above the table, black without a
/// reading; `camera` is the one the image was taken (or rendered) with.
pub fn height_raster(image: &DepthImage, camera: &Camera) -> RgbImage {
    RgbImage::from_fn(image.width(), image.height(), |u, v| {
        match image.get(u, v) {
            Some(depth) => height_colour(camera.back_project(u as f64, v as f64, depth as f64).z),
            None => NO_READING,
        }
    })
}

/// The residual of two depth images of one camera, pixel by pixel: [`residual_colour`] where
/// both have a reading, black where only one has, grey where neither has.
pub fn residual_raster(observed: &DepthImage, estimated: &DepthImage) -> RgbImage {
    RgbImage::from_fn(observed.width(), observed.height(), |u, v| {
        match (observed.get(u, v), estimated.get(u, v)) {
            (Some(o), Some(e)) => residual_colour((o - e) as f64),
            (None, None) => TABLE_COLOUR,
            _ => NO_READING,
        }
    })
}

/// Scales a picture up `factor` times, each pixel a block.
fn enlarge(picture: &RgbImage, factor: u32) -> RgbImage {
    let factor = factor.max(1);
    RgbImage::from_fn(
        picture.width() * factor,
        picture.height() * factor,
        |x, y| *picture.get_pixel(x / factor, y / factor),
    )
}

/// Why a picture could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the picture: {0}")]
pub struct DrawError(String);

fn draw_error(error: impl std::fmt::Display) -> DrawError {
    DrawError(error.to_string())
}

/// A colour bar's scale: the colour at each point, its caption and its ticks.
struct Scale {
    caption: [&'static str; 2],
    colour: fn(f64) -> Rgb<u8>,
    /// The value at the bar's bottom and top.
    range: (f64, f64),
    ticks: Vec<f64>,
    /// Colours the bar does not show, with what they mean.
    swatches: Vec<(Rgb<u8>, &'static str)>,
}

fn height_scale() -> Scale {
    Scale {
        caption: ["height above", "the table (mm)"],
        colour: |mm| height_colour((mm / 1000.0).max(TABLE_BAND)),
        range: (0.0, HEIGHT_RANGE * 1000.0),
        ticks: vec![0.0, 50.0, 100.0, 150.0, 200.0],
        swatches: vec![(TABLE_COLOUR, "table"), (NO_READING, "no reading")],
    }
}

fn residual_scale() -> Scale {
    Scale {
        caption: ["observed minus", "estimate (mm)"],
        colour: |mm| residual_colour(mm / 1000.0),
        range: (-RESIDUAL_RANGE * 1000.0, RESIDUAL_RANGE * 1000.0),
        ticks: vec![-30.0, -15.0, 0.0, 15.0, 30.0],
        swatches: vec![(NO_READING, "one reading"), (TABLE_COLOUR, "no reading")],
    }
}

/// The figure around a picture: the title above it, the colour bar to its right, names over
/// the outlines (already painted), on white.
fn compose(
    picture: &RgbImage,
    title: &str,
    scale: &Scale,
    names: &[(String, (i32, i32))],
) -> Result<RgbImage, DrawError> {
    register_font();
    let (width, height) = (picture.width() + BAR_WIDTH, picture.height() + TITLE_HEIGHT);
    let mut canvas = RgbImage::from_pixel(width, height, WHITE_PIXEL);
    imageops::replace(&mut canvas, picture, 0, TITLE_HEIGHT as i64);
    let bar = (picture.width() + 16, TITLE_HEIGHT + 44);
    let bar_height = picture.height().saturating_sub(44 + 60).max(40);
    for y in 0..bar_height {
        let t = 1.0 - y as f64 / (bar_height - 1).max(1) as f64;
        let value = scale.range.0 + t * (scale.range.1 - scale.range.0);
        for x in 0..18 {
            canvas.put_pixel(bar.0 + x, bar.1 + y, (scale.colour)(value));
        }
    }
    for (k, (colour, _)) in scale.swatches.iter().enumerate() {
        let y0 = bar.1 + bar_height + 12 + 20 * k as u32;
        for y in y0..(y0 + 14).min(height) {
            for x in 0..18 {
                canvas.put_pixel(bar.0 + x, y, *colour);
            }
        }
    }
    let mut buffer = canvas.into_raw();
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let font = |size: u32| ("sans-serif", size).into_font().color(&BLACK);
        root.draw_text(title, &font(18), (8, 9))
            .map_err(draw_error)?;
        for (k, line) in scale.caption.iter().enumerate() {
            root.draw_text(
                line,
                &font(13),
                (bar.0 as i32 - 6, TITLE_HEIGHT as i32 + 4 + 16 * k as i32),
            )
            .map_err(draw_error)?;
        }
        for tick in &scale.ticks {
            let t = (tick - scale.range.0) / (scale.range.1 - scale.range.0);
            let y = bar.1 as i32 + ((1.0 - t) * (bar_height - 1) as f64) as i32;
            root.draw(&PathElement::new(
                vec![(bar.0 as i32 + 18, y), (bar.0 as i32 + 23, y)],
                BLACK,
            ))
            .map_err(draw_error)?;
            let label = if scale.range.0 < 0.0 && *tick > 0.0 {
                format!("+{tick:.0}")
            } else {
                format!("{tick:.0}")
            };
            root.draw_text(&label, &font(12), (bar.0 as i32 + 26, y - 6))
                .map_err(draw_error)?;
        }
        for (k, (_, meaning)) in scale.swatches.iter().enumerate() {
            let y = (bar.1 + bar_height + 12 + 20 * k as u32) as i32;
            root.draw_text(meaning, &font(12), (bar.0 as i32 + 24, y))
                .map_err(draw_error)?;
        }
        let names: Vec<_> = names
            .iter()
            .map(|(name, (x, y))| (name.clone(), (*x, y + TITLE_HEIGHT as i32)))
            .collect();
        draw_names(
            &root,
            &names,
            14,
            (TITLE_HEIGHT as i32, picture.width() as i32),
        )?;
        root.present().map_err(draw_error)?;
    }
    RgbImage::from_raw(width, height, buffer).ok_or_else(|| DrawError("buffer size".into()))
}

/// Draws each name on a light box centred above its point, moved up (or, at the top, down)
/// past the names already drawn so none hides another; `bounds` are the top and the width of
/// where names may go.
fn draw_names(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    names: &[(String, (i32, i32))],
    size: u32,
    bounds: (i32, i32),
) -> Result<(), DrawError> {
    let style = ("sans-serif", size).into_font().color(&BLACK);
    let mut taken: Vec<(i32, i32, i32, i32)> = Vec::new();
    let overlaps = |a: &(i32, i32, i32, i32), b: &(i32, i32, i32, i32)| {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    };
    for (name, (x, y)) in names {
        let (w, h) = root.estimate_text_size(name, &style).map_err(draw_error)?;
        let (w, h) = (w as i32, h as i32);
        let x = (x - w / 2).clamp(0, (bounds.1 - w).max(0));
        let mut top = (y - h - 6).max(bounds.0);
        let mut step = -(h + 6);
        for _ in 0..8 {
            let rect = (x - 3, top - 2, x + w + 3, top + h + 2);
            if !taken.iter().any(|other| overlaps(&rect, other)) {
                break;
            }
            if top + step < bounds.0 {
                step = h + 6;
            }
            top += step;
        }
        let rect = (x - 3, top - 2, x + w + 3, top + h + 2);
        taken.push(rect);
        if top != (y - h - 6).max(bounds.0) {
            // Moved off its object: a leader line points back to it.
            let from = (x + w / 2, if top < *y { rect.3 } else { rect.1 });
            root.draw(&PathElement::new(
                vec![from, (x + w / 2, *y)],
                BLACK.mix(0.7),
            ))
            .map_err(draw_error)?;
        }
        root.draw(&Rectangle::new(
            [(rect.0, rect.1), (rect.2, rect.3)],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(draw_error)?;
        root.draw_text(name, &style, (x, top)).map_err(draw_error)?;
    }
    Ok(())
}

/// Paints each outline's border, enlarged `factor` times, in white over a dark rim; returns
/// where each name goes (above the object's topmost visible pixels).
fn paint_outlines(
    picture: &mut RgbImage,
    outlines: &[Outline],
    factor: u32,
) -> Vec<(String, (i32, i32))> {
    let mut names = Vec::new();
    for outline in outlines {
        let width = outline.width as usize;
        if width == 0 {
            continue;
        }
        let height = outline.mask.len() / width;
        let inside = |u: isize, v: isize| {
            u >= 0
                && v >= 0
                && (u as usize) < width
                && (v as usize) < height
                && outline.mask[v as usize * width + u as usize]
        };
        let mut top: Option<(usize, Vec<usize>)> = None;
        for v in 0..height {
            for u in 0..width {
                if !inside(u as isize, v as isize) {
                    continue;
                }
                match &mut top {
                    None => top = Some((v, vec![u])),
                    Some((row, us)) if *row == v => us.push(u),
                    _ => {}
                }
                let (ui, vi) = (u as isize, v as isize);
                let sides = [
                    (!inside(ui - 1, vi), 0),
                    (!inside(ui + 1, vi), 1),
                    (!inside(ui, vi - 1), 2),
                    (!inside(ui, vi + 1), 3),
                ];
                for (open, side) in sides {
                    if open {
                        paint_edge(picture, u as u32, v as u32, factor, side);
                    }
                }
            }
        }
        if let Some((row, us)) = top {
            let u = us.iter().sum::<usize>() / us.len();
            names.push((
                outline.name.clone(),
                (
                    (u as u32 * factor + factor / 2) as i32,
                    (row as u32 * factor) as i32,
                ),
            ));
        }
    }
    names
}

/// One side of an enlarged pixel's block: 2 px of white, inside it.
fn paint_edge(picture: &mut RgbImage, u: u32, v: u32, factor: u32, side: u8) {
    let thickness = 2.min(factor);
    let (x0, y0) = (u * factor, v * factor);
    for a in 0..factor {
        for b in 0..thickness {
            let (x, y) = match side {
                0 => (x0 + b, y0 + a),
                1 => (x0 + factor - 1 - b, y0 + a),
                2 => (x0 + a, y0 + b),
                _ => (x0 + a, y0 + factor - 1 - b),
            };
            if x < picture.width() && y < picture.height() {
                picture.put_pixel(x, y, WHITE_PIXEL);
            }
        }
    }
}

/// A depth image as a figure: coloured by height above the table, enlarged to `full_width`
/// (the camera's own resolution), titled, with its colour bar and the outlines named.
pub fn height_figure(
    image: &DepthImage,
    camera: &Camera,
    full_width: u32,
    title: &str,
    outlines: &[Outline],
) -> Result<RgbImage, DrawError> {
    let factor = (full_width / image.width().max(1)).max(1);
    let mut picture = enlarge(&height_raster(image, camera), factor);
    let names = paint_outlines(&mut picture, outlines, factor);
    compose(&picture, title, &height_scale(), &names)
}

/// The residual of two depth images as a figure: diverging around zero with a mm colour bar,
/// enlarged to `full_width`, titled, with the outlines named.
pub fn residual_figure(
    observed: &DepthImage,
    estimated: &DepthImage,
    full_width: u32,
    title: &str,
    outlines: &[Outline],
) -> Result<RgbImage, DrawError> {
    let factor = (full_width / observed.width().max(1)).max(1);
    let mut picture = enlarge(&residual_raster(observed, estimated), factor);
    let names = paint_outlines(&mut picture, outlines, factor);
    compose(&picture, title, &residual_scale(), &names)
}

/// One step of a run, as the timeline shows it.
pub struct TimelineStep<'a> {
    /// The step's number.
    pub step: usize,
    /// The action taken after it, or `None` at the goal.
    pub action: Option<&'a str>,
    /// The MAP graph's probability.
    pub probability: f64,
    /// What the camera saw.
    pub observed: &'a DepthImage,
    /// What the agent estimated.
    pub estimate: &'a DepthImage,
    /// The estimated objects, in the estimate's image.
    pub outlines: &'a [Outline],
}

const HEADER_HEIGHT: u32 = 64;
const ROW_LABEL_WIDTH: u32 = 28;

/// The run in one picture: a column a step, the work area as the camera saw it above what the
/// agent estimated (outlined and named), coloured by height; each column headed with its step,
/// p(MAP) and the action taken; the rows labelled; the colour bar at the right.
pub fn timeline_figure(
    steps: &[TimelineStep<'_>],
    camera: &Camera,
    title: &str,
) -> Result<RgbImage, DrawError> {
    let Some(first) = steps.first() else {
        return Err(DrawError("no steps".into()));
    };
    let factor = 3;
    let crop = work_area(first.observed, camera);
    let tile = |image: &DepthImage, outlines: &[Outline]| {
        let mut picture = enlarge(&height_raster(image, camera), factor);
        let names = paint_outlines(&mut picture, outlines, factor);
        let (x, y, w, h) = (
            crop.0 * factor,
            crop.1 * factor,
            crop.2 * factor,
            crop.3 * factor,
        );
        let names: Vec<_> = names
            .into_iter()
            .map(|(name, (nx, ny))| (name, (nx - x as i32, ny - y as i32)))
            .collect();
        (imageops::crop_imm(&picture, x, y, w, h).to_image(), names)
    };
    let (w, h) = (crop.2 * factor, crop.3 * factor);
    let column = w.max(150);
    let gap = 6;
    let n = steps.len() as u32;
    let picture_width = ROW_LABEL_WIDTH + n * column + (n - 1) * gap;
    let picture_height = HEADER_HEIGHT + 2 * h + gap;
    let mut strip = RgbImage::from_pixel(picture_width, picture_height, WHITE_PIXEL);
    let mut labels = Vec::new();
    for (k, step) in steps.iter().enumerate() {
        let x = ROW_LABEL_WIDTH + k as u32 * (column + gap) + (column - w) / 2;
        let (observed, _) = tile(step.observed, &[]);
        let (estimate, names) = tile(step.estimate, step.outlines);
        imageops::replace(&mut strip, &observed, x as i64, HEADER_HEIGHT as i64);
        imageops::replace(
            &mut strip,
            &estimate,
            x as i64,
            (HEADER_HEIGHT + h + gap) as i64,
        );
        for (name, (nx, ny)) in names {
            if nx >= 0 && ny >= 0 && (nx as u32) < w && (ny as u32) < h {
                labels.push((name, (x as i32 + nx, (HEADER_HEIGHT + h + gap) as i32 + ny)));
            }
        }
    }
    let mut buffer = strip.into_raw();
    {
        register_font();
        let root = BitMapBackend::with_buffer(&mut buffer, (picture_width, picture_height))
            .into_drawing_area();
        let font = |size: u32| ("sans-serif", size).into_font().color(&BLACK);
        for (k, step) in steps.iter().enumerate() {
            let x = (ROW_LABEL_WIDTH + k as u32 * (column + gap)) as i32 + 2;
            root.draw_text(
                &format!("step {}   p(MAP) {:.2}", step.step, step.probability),
                &font(13),
                (x, 4),
            )
            .map_err(draw_error)?;
            let (verb, arguments) = match step.action {
                Some(action) => {
                    let action = action.trim_matches(|c| c == '(' || c == ')');
                    action.split_once(' ').unwrap_or((action, ""))
                }
                None => ("the goal holds", ""),
            };
            root.draw_text(&format!("→ {verb}"), &font(12), (x, 22))
                .map_err(draw_error)?;
            root.draw_text(arguments, &font(12), (x, 38))
                .map_err(draw_error)?;
        }
        let rows = [
            ("observed", HEADER_HEIGHT),
            ("estimate", HEADER_HEIGHT + h + gap),
        ];
        for (label, y) in rows {
            let style = font(13).transform(FontTransform::Rotate270);
            root.draw_text(label, &style, (6, (y + h / 2 + 28) as i32))
                .map_err(draw_error)?;
        }
        draw_names(
            &root,
            &labels,
            12,
            (HEADER_HEIGHT as i32, picture_width as i32),
        )?;
        root.present().map_err(draw_error)?;
    }
    let strip = RgbImage::from_raw(picture_width, picture_height, buffer)
        .ok_or_else(|| DrawError("buffer size".into()))?;
    compose(&strip, title, &height_scale(), &[])
}

/// The pixel box (u, v, width, height) that shows the middle of the table and what stands on
/// it up to 25 cm, in a camera's image.
fn work_area(image: &DepthImage, camera: &Camera) -> (u32, u32, u32, u32) {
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
    (
        u0,
        v0,
        u1.saturating_sub(u0).max(1),
        v1.saturating_sub(v0).max(1),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_residual_diverges_around_zero() {
        assert_eq!(residual_colour(0.0), Rgb([255, 255, 255]));
        let nearer = residual_colour(-RESIDUAL_RANGE);
        let farther = residual_colour(RESIDUAL_RANGE);
        assert!(nearer[0] > nearer[2], "observed nearer is red: {nearer:?}");
        assert!(
            farther[2] > farther[0],
            "observed farther is blue: {farther:?}"
        );
    }

    #[test]
    fn heights_climb_from_blue_to_yellow() {
        assert_eq!(height_colour(0.0), TABLE_COLOUR);
        let low = height_colour(0.01);
        let high = height_colour(HEIGHT_RANGE);
        assert!(low[2] > low[0] && high[0] > high[2], "{low:?} {high:?}");
    }
}
