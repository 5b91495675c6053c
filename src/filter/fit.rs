//! Fit quality: how much of the observation an estimate explains, and where it does not.
//!
//! A valid observed pixel is *explained* when the estimate's rendering lies within 3σ of it
//! (σ: the Kinect's axial noise at that depth and the model's own error, as the likelihood
//! uses). The unexplained pixels are grouped into 4-connected regions; the largest is reported
//! in pixels and in world coordinates, after an opening that drops slivers one or two pixels
//! wide along edges. A fit is *good* when at least [`GOOD_SHARE`] of the valid
//! pixels are explained and no unexplained region covers more than [`MAX_REGION_AREA`] of
//! surface — about half of a 6 cm block's top, so no object of the bundled database can be
//! missing, or sit where the image shows none, while the fit is called good.

use super::estimate::Estimate;
use super::model::Model;
use crate::sensor::{Camera, DepthImage, KinectNoise};
use serde::Serialize;

/// The share of valid pixels a good fit explains at least.
pub const GOOD_SHARE: f64 = 0.9;

/// The largest unexplained region a good fit may leave, m² of surface (20 cm²).
pub const MAX_REGION_AREA: f64 = 0.002;

/// Where the estimate fails to explain the image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Residual {
    /// Its pixels at the working resolution.
    pub pixels: usize,
    /// The surface it covers, m².
    pub area: f64,
    /// Its bounding box in the working image: u0, v0, u1, v1 (exclusive).
    pub bounds: [u32; 4],
    /// The mean world point of its observed readings (metres, table frame).
    pub world: [f64; 3],
    /// Whether the observation there is nearer than the estimate: something the estimate
    /// lacks (else the estimate puts something where the camera sees farther).
    pub missing_object: bool,
}

/// How well an estimate explains the observation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// Valid observed pixels.
    pub valid: usize,
    /// The share of them explained within 3σ.
    pub explained: f64,
    /// Valid pixels not explained.
    pub unexplained: usize,
    /// The largest region of unexplained pixels, if any.
    pub residual: Option<Residual>,
    /// Whether the fit is good (see the module's documentation).
    pub good: bool,
}

impl Fit {
    /// A fit with nothing to judge (no estimate yet).
    pub fn unknown() -> Fit {
        Fit {
            valid: 0,
            explained: 0.0,
            unexplained: 0,
            residual: None,
            good: false,
        }
    }

    /// The fit of an estimate's mean poses to `observed` (at the model's working resolution).
    pub fn of_estimate(
        model: &Model,
        estimate: &Estimate,
        observed: &DepthImage,
        model_sigma: f64,
    ) -> Fit {
        let poses: Vec<_> = estimate.objects.iter().map(|o| o.pose).collect();
        let workspace = model.render_poses(&estimate.structure, &poses);
        Fit::new(
            observed,
            workspace.depth(),
            model.renderer.camera(),
            model_sigma,
        )
    }

    /// The fit of `rendered` to `observed`, both at the resolution of `camera`.
    pub fn new(
        observed: &DepthImage,
        rendered: &DepthImage,
        camera: &Camera,
        model_sigma: f64,
    ) -> Fit {
        let (width, height) = (observed.width() as usize, observed.height() as usize);
        let (bad, valid, unexplained) = misfits(observed, rendered, model_sigma);
        let residual = largest_region(
            &opened(&bad, width, height),
            width,
            height,
            observed,
            camera,
        );
        let explained = if valid == 0 {
            0.0
        } else {
            1.0 - unexplained as f64 / valid as f64
        };
        let good = valid > 0
            && explained >= GOOD_SHARE
            && residual.as_ref().is_none_or(|r| r.area <= MAX_REGION_AREA);
        Fit {
            valid,
            explained,
            unexplained,
            residual,
            good,
        }
    }
}

/// Per pixel, whether `rendered` explains the valid reading of `observed` within 3σ (0), or
/// the reading is nearer (1: something missing) or farther (−1: something where the camera
/// sees past it); with the counts of valid and of unexplained pixels.
fn misfits(
    observed: &DepthImage,
    rendered: &DepthImage,
    model_sigma: f64,
) -> (Vec<i8>, usize, usize) {
    let kinect = KinectNoise::default();
    let mut bad = vec![0i8; observed.data().len()];
    let (mut valid, mut unexplained) = (0usize, 0usize);
    for (index, (z, r)) in observed.data().iter().zip(rendered.data()).enumerate() {
        if *z <= 0.0 {
            continue;
        }
        valid += 1;
        let sigma = if *r > 0.0 {
            (kinect.sigma(*r as f64).powi(2) + model_sigma * model_sigma).sqrt()
        } else {
            0.0
        };
        let difference = *z as f64 - *r as f64;
        if *r <= 0.0 || difference.abs() > 3.0 * sigma {
            unexplained += 1;
            bad[index] = if *r <= 0.0 || difference < 0.0 { 1 } else { -1 };
        }
    }
    (bad, valid, unexplained)
}

/// The pixels of `observed` that `rendered` does not explain, slivers along edges removed
/// (as [`Fit`] counts them): where a local re-estimate looks ([`super::local`]).
pub(super) fn residual_pixels(
    observed: &DepthImage,
    rendered: &DepthImage,
    model_sigma: f64,
) -> Vec<usize> {
    let (width, height) = (observed.width() as usize, observed.height() as usize);
    let (bad, _, _) = misfits(observed, rendered, model_sigma);
    opened(&bad, width, height)
        .iter()
        .enumerate()
        .filter(|(_, b)| **b != 0)
        .map(|(i, _)| i)
        .collect()
}

/// The valid readings at least [`ORPHAN_HEIGHT`] above the table that `rendered` does not
/// explain where it draws nothing over `background` (the bare table) within
/// [`ORPHAN_REACH`] pixels: what no object of the estimate is near. The opening the fit
/// applies keeps a patch, but drops a tray's walls, a pixel or two wide, as slivers; these
/// are no object's misplaced edge.
pub(super) fn orphan_pixels(
    observed: &DepthImage,
    rendered: &DepthImage,
    background: &DepthImage,
    camera: &Camera,
    model_sigma: f64,
) -> usize {
    let (width, height) = (observed.width() as usize, observed.height() as usize);
    let (bad, _, _) = misfits(observed, rendered, model_sigma);
    let drawn: Vec<bool> = rendered
        .data()
        .iter()
        .zip(background.data())
        .map(|(r, b)| (r - b).abs() > 1e-4)
        .collect();
    let reach = ORPHAN_REACH as isize;
    let near_drawn = |u: isize, v: isize| {
        (-reach..=reach).any(|dv| {
            (-reach..=reach).any(|du| {
                let (x, y) = (u + du, v + dv);
                x >= 0
                    && y >= 0
                    && (x as usize) < width
                    && (y as usize) < height
                    && drawn[y as usize * width + x as usize]
            })
        })
    };
    (0..bad.len())
        .filter(|&index| bad[index] == 1 && !drawn[index])
        .filter(|&index| {
            let (u, v) = (index % width, index / width);
            let z = observed.data()[index] as f64;
            camera.back_project(u as f64, v as f64, z).z >= ORPHAN_HEIGHT
                && !near_drawn(u as isize, v as isize)
        })
        .count()
}

/// See [`orphan_pixels`]: metres above the table (five of the Kinect's σ at a metre and a half).
const ORPHAN_HEIGHT: f64 = 0.015;

/// See [`orphan_pixels`]: pixels.
const ORPHAN_REACH: usize = 2;

/// The unexplained pixels that survive a morphological opening (3 × 3 erosion, then
/// dilation back within the unexplained pixels): slivers one or two pixels wide along an
/// object's edge — a pose a millimetre off — vanish, a missing object's patch stays whole.
fn opened(bad: &[i8], width: usize, height: usize) -> Vec<i8> {
    let at = |u: isize, v: isize| -> i8 {
        if u < 0 || v < 0 || u as usize >= width || v as usize >= height {
            0
        } else {
            bad[v as usize * width + u as usize]
        }
    };
    let mut core = vec![0i8; bad.len()];
    for v in 0..height as isize {
        for u in 0..width as isize {
            let sign = at(u, v);
            if sign != 0 && (-1..=1).all(|dv| (-1..=1).all(|du| at(u + du, v + dv) == sign)) {
                core[v as usize * width + u as usize] = sign;
            }
        }
    }
    let mut out = vec![0i8; bad.len()];
    for v in 0..height as isize {
        for u in 0..width as isize {
            let sign = at(u, v);
            let near_core = (-1..=1).any(|dv| {
                (-1..=1).any(|du| {
                    let (x, y) = (u + du, v + dv);
                    x >= 0
                        && y >= 0
                        && (x as usize) < width
                        && (y as usize) < height
                        && core[y as usize * width + x as usize] == sign
                })
            });
            if sign != 0 && near_core {
                out[v as usize * width + u as usize] = sign;
            }
        }
    }
    out
}

/// The largest 4-connected region of unexplained pixels of one sign (by surface area).
fn largest_region(
    bad: &[i8],
    width: usize,
    height: usize,
    observed: &DepthImage,
    camera: &Camera,
) -> Option<Residual> {
    let mut seen = vec![false; bad.len()];
    let mut best: Option<Residual> = None;
    let mut stack = Vec::new();
    let (fx, fy) = (camera.intrinsics.fx, camera.intrinsics.fy);
    for start in 0..bad.len() {
        if bad[start] == 0 || seen[start] {
            continue;
        }
        let sign = bad[start];
        seen[start] = true;
        stack.push(start);
        let (mut pixels, mut area) = (0usize, 0.0f64);
        let mut bounds = [u32::MAX, u32::MAX, 0, 0];
        let mut sum = [0.0f64; 3];
        while let Some(index) = stack.pop() {
            let (u, v) = (index % width, index / width);
            let z = observed.data()[index] as f64;
            pixels += 1;
            area += (z / fx) * (z / fy);
            let point = camera.back_project(u as f64, v as f64, z);
            sum[0] += point.x;
            sum[1] += point.y;
            sum[2] += point.z;
            bounds[0] = bounds[0].min(u as u32);
            bounds[1] = bounds[1].min(v as u32);
            bounds[2] = bounds[2].max(u as u32 + 1);
            bounds[3] = bounds[3].max(v as u32 + 1);
            let neighbours = [
                (u > 0).then(|| index - 1),
                (u + 1 < width).then(|| index + 1),
                (v > 0).then(|| index - width),
                (v + 1 < height).then(|| index + width),
            ];
            for next in neighbours.into_iter().flatten() {
                if bad[next] == sign && !seen[next] {
                    seen[next] = true;
                    stack.push(next);
                }
            }
        }
        if best.as_ref().is_none_or(|b| area > b.area) {
            let n = pixels as f64;
            best = Some(Residual {
                pixels,
                area,
                bounds,
                world: [sum[0] / n, sum[1] / n, sum[2] / n],
                missing_object: sign > 0,
            });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unexplained_patch_is_found_and_located() {
        let camera = Camera::kinect_pr2().downsampled(4);
        let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
        let rendered = DepthImage::from_metres(w, h, vec![1.5; (w * h) as usize]).expect("valid");
        let mut data = vec![1.5f32; (w * h) as usize];
        for v in 50..60 {
            for u in 70..80 {
                data[(v * w + u) as usize] = 1.4;
            }
        }
        let observed = DepthImage::from_metres(w, h, data).expect("valid");
        let fit = Fit::new(&observed, &rendered, &camera, 0.003);
        let residual = fit.residual.clone().expect("a residual");
        assert_eq!(residual.pixels, 100);
        assert_eq!(residual.bounds, [70, 50, 80, 60]);
        assert!(residual.missing_object);
        assert!(!fit.good, "{fit:?}");
        let clean = Fit::new(&rendered, &rendered, &camera, 0.003);
        assert!(clean.good && clean.residual.is_none() && clean.explained == 1.0);
    }

    #[test]
    fn thin_walls_no_object_is_near_are_orphans_and_an_edge_is_not() {
        let camera = Camera::kinect_pr2().downsampled(4);
        let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
        // Along a pixel's ray the height above the table is affine in depth: the depth at
        // which it reaches `z`.
        let depth_at = |u: u32, v: u32, z: f64| {
            let (a, b) = (
                camera.back_project(u as f64, v as f64, 1.0).z,
                camera.back_project(u as f64, v as f64, 2.0).z,
            );
            let depth = 1.0 + (z - a) / (b - a);
            // Rays that miss the table see nothing.
            if b < a && depth > 0.0 && depth < 5.0 {
                depth as f32
            } else {
                0.0
            }
        };
        let table: Vec<f32> = (0..w * h).map(|k| depth_at(k % w, k / w, 0.0)).collect();
        let table = DepthImage::from_metres(w, h, table).expect("valid");
        // Readings 3 cm above the table along a line one pixel wide: a tray's wall, as thin
        // as a sliver.
        let mut seen = table.data().to_vec();
        for u in 40..100 {
            seen[(60 * w + u) as usize] = depth_at(u, 60, 0.03);
        }
        let observed = DepthImage::from_metres(w, h, seen).expect("valid");
        let fit = Fit::new(&observed, &table, &camera, 0.003);
        assert!(fit.good, "the opening drops a line one pixel wide: {fit:?}");
        assert_eq!(orphan_pixels(&observed, &table, &table, &camera, 0.003), 60);
        // An object drawn along the line's side: its misplaced edge, not an orphan.
        let mut drawn = table.data().to_vec();
        for u in 30..110 {
            drawn[(61 * w + u) as usize] = depth_at(u, 61, 0.05);
        }
        let drawn = DepthImage::from_metres(w, h, drawn).expect("valid");
        assert_eq!(orphan_pixels(&observed, &drawn, &table, &camera, 0.003), 0);
    }
}
