//! Groups: the parts of an observation whose objects can interact, found from the image.
//!
//! Pixels that see something above the table (by more than four times the sensor's noise, and
//! at least 12 mm — or, for surfaces too low for one reading to tell, a tray's floor, by their
//! window's mean: [`HeightMap::low`]) are joined into 8-connected regions; each region's mask is the region grown
//! by 2.5 cm (at its depth), and regions whose masks overlap merge into one group. Objects
//! that touch, stack, or hide one another always see-or-hide through connected pixels, so they
//! fall into one group; objects of different groups cannot occlude each other, because their
//! pixels are disjoint. That is what makes the factored belief ([`super::factored`]) exact for
//! hypotheses whose objects render within their group's mask: the likelihood of the whole
//! image is then the sum over groups of each group's change against the empty table.

use super::heights::HeightMap;
use super::model::Model;
use crate::sensor::{DepthImage, KinectNoise};

/// How far a group's mask reaches beyond its pixels, metres at their depth.
const MARGIN: f64 = 0.025;

/// Regions of fewer pixels than this are noise, not objects.
const MIN_PIXELS: usize = 3;

/// One group: the pixels its objects can cover, and what the image shows there.
#[derive(Clone, Debug)]
pub struct Group {
    /// Per pixel of the working image, whether it belongs to the group.
    pub mask: Vec<bool>,
    /// Pixels that see something above the table.
    pub object_pixels: usize,
    /// The volume under the observed surface above the table (m³): a rough measure of how
    /// much object the group holds.
    pub volume: f64,
    /// The highest observed point above the table (m).
    pub height: f64,
}

impl Group {
    /// The observation as this group sees it: its own pixels as observed, every other pixel
    /// as the empty table would look (the background's ideal depth), so the group's objects
    /// cannot explain another group's pixels and pay for drawing over them.
    pub fn observation(&self, observation: &DepthImage, background: &DepthImage) -> DepthImage {
        let mut out = observation.clone();
        for ((pixel, inside), empty) in out
            .data_mut()
            .iter_mut()
            .zip(&self.mask)
            .zip(background.data())
        {
            if !inside {
                *pixel = *empty;
            }
        }
        out
    }
}

/// The groups of an observation (at the model's working resolution).
pub fn find_groups(observation: &DepthImage, model: &Model) -> Vec<Group> {
    let camera = model.renderer.camera();
    let kinect = KinectNoise::default();
    let (width, height) = (observation.width() as usize, observation.height() as usize);
    let heights = HeightMap::new(observation, camera, &model.table);
    // Each reading over the table: its height and depth, where it is above the table.
    let above: Vec<Option<(f64, f64)>> = (0..width * height)
        .map(|index| {
            let point = heights.point(index)?;
            let z = observation.data()[index] as f64;
            let threshold = (4.0 * kinect.sigma(z)).max(0.012);
            (point.z > threshold || heights.low(index)).then_some((point.z.max(0.0), z))
        })
        .collect();
    let regions = regions(&above, width, height);
    let mut groups: Vec<Group> = regions
        .into_iter()
        .filter(|pixels| pixels.len() >= MIN_PIXELS)
        .map(|pixels| {
            let mut mask = vec![false; width * height];
            let mut volume = 0.0;
            let mut top: f64 = 0.0;
            let mut depth_sum = 0.0;
            for &index in &pixels {
                let (h, z) = above[index].unwrap_or((0.0, 1.0));
                // A pixel's footprint on a surface at depth z, seen roughly from above.
                volume += h * (z / camera.intrinsics.fx) * (z / camera.intrinsics.fy);
                top = top.max(h);
                depth_sum += z;
            }
            let depth = depth_sum / pixels.len() as f64;
            let reach = (MARGIN * camera.intrinsics.fx / depth).ceil() as isize;
            for &index in &pixels {
                let (u, v) = ((index % width) as isize, (index / width) as isize);
                for dv in -reach..=reach {
                    for du in -reach..=reach {
                        let (x, y) = (u + du, v + dv);
                        if x >= 0 && y >= 0 && (x as usize) < width && (y as usize) < height {
                            mask[y as usize * width + x as usize] = true;
                        }
                    }
                }
            }
            Group {
                mask,
                object_pixels: pixels.len(),
                volume,
                height: top,
            }
        })
        .collect();
    // Merge groups whose masks overlap until none do.
    let mut merged = true;
    while merged {
        merged = false;
        'pairs: for a in 0..groups.len() {
            for b in a + 1..groups.len() {
                if groups[a]
                    .mask
                    .iter()
                    .zip(&groups[b].mask)
                    .any(|(x, y)| *x && *y)
                {
                    let other = groups.swap_remove(b);
                    let group = &mut groups[a];
                    for (m, o) in group.mask.iter_mut().zip(&other.mask) {
                        *m |= *o;
                    }
                    group.object_pixels += other.object_pixels;
                    group.volume += other.volume;
                    group.height = group.height.max(other.height);
                    merged = true;
                    break 'pairs;
                }
            }
        }
    }
    groups.sort_by(|a, b| b.volume.total_cmp(&a.volume));
    groups
}

/// The 8-connected regions of the marked pixels, as pixel indices.
pub(super) fn regions<T>(marked: &[Option<T>], width: usize, height: usize) -> Vec<Vec<usize>> {
    let mut seen = vec![false; marked.len()];
    let mut out = Vec::new();
    for start in 0..marked.len() {
        if marked[start].is_none() || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut region = Vec::new();
        while let Some(index) = stack.pop() {
            region.push(index);
            let (u, v) = ((index % width) as isize, (index / width) as isize);
            for dv in -1..=1 {
                for du in -1..=1 {
                    let (x, y) = (u + du, v + dv);
                    if x < 0 || y < 0 || x as usize >= width || y as usize >= height {
                        continue;
                    }
                    let next = y as usize * width + x as usize;
                    if marked[next].is_some() && !seen[next] {
                        seen[next] = true;
                        stack.push(next);
                    }
                }
            }
        }
        out.push(region);
    }
    out
}
