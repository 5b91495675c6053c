//! A simulated Kinect v1: what its depth images do to the ideal depth of a scene.
//!
//! Axial noise grows with the square of the distance, σ(z) = 0.0012 + 0.0019·(z − 0.4)² m
//! (Nguyen, Izadi & Lovell 2012, measured on real Kinects, quantization included); depth comes
//! from disparity in 1/8 pixel steps, so it is quantized more coarsely far away; readings drop
//! out at depth discontinuities (the projector's shadow), at grazing angles, and outside the
//! 0.5–4.5 m working range. Seeded: an image is reproducible from its seed.

use crate::sensor::{Camera, DepthImage};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The noise model's parameters; [`Default`] is a Kinect v1.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KinectNoise {
    /// Projector–camera baseline, metres.
    pub baseline: f64,
    /// The IR camera's focal length at its native 640 × 480, pixels (disparity is measured
    /// there, whatever resolution the image is later used at).
    pub focal: f64,
    /// Disparity step, pixels.
    pub disparity_step: f64,
    /// Nearest reading, metres.
    pub min_range: f64,
    /// Farthest reading, metres.
    pub max_range: f64,
    /// Surfaces seen at more than this angle from their normal give no reading, degrees.
    pub grazing_limit_degrees: f64,
    /// A jump in depth to a neighbour beyond this (metres, plus 1% of the depth) is an edge:
    /// the farther side gives no reading.
    pub edge_jump: f64,
    /// Multiplies the axial noise (1 = a Kinect v1; 0 = quantization and dropouts only), for
    /// experiments on noisier or cleaner sensors.
    pub noise_scale: f64,
}

impl Default for KinectNoise {
    fn default() -> KinectNoise {
        KinectNoise {
            baseline: 0.075,
            focal: 580.0,
            disparity_step: 1.0 / 8.0,
            min_range: 0.5,
            max_range: 4.5,
            grazing_limit_degrees: 80.0,
            edge_jump: 0.02,
            noise_scale: 1.0,
        }
    }
}

impl KinectNoise {
    /// The axial standard deviation at depth `z` (metres), quantization included.
    ///
    /// ```
    /// let kinect = apf::sensor::KinectNoise::default();
    /// assert!((kinect.sigma(1.0) - 0.001884).abs() < 1e-9);
    /// ```
    pub fn sigma(&self, z: f64) -> f64 {
        0.0012 + 0.0019 * (z - 0.4).powi(2)
    }

    /// The depth step disparity quantization makes at depth `z`.
    pub fn quantization_step(&self, z: f64) -> f64 {
        z * z / (self.focal * self.baseline) * self.disparity_step
    }

    /// Depth after disparity quantization.
    fn quantize(&self, z: f64) -> f64 {
        let scale = self.focal * self.baseline;
        let disparity = (scale / z / self.disparity_step).round() * self.disparity_step;
        if disparity > 0.0 {
            scale / disparity
        } else {
            0.0
        }
    }

    /// What the Kinect reports for an ideal depth image seen by `camera`, drawn from `seed`.
    pub fn apply(&self, ideal: &DepthImage, camera: &Camera, seed: u64) -> DepthImage {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let (width, height) = (ideal.width(), ideal.height());
        let mut out = DepthImage::invalid(width, height);
        let cos_limit = self.grazing_limit_degrees.to_radians().cos();
        let intrinsics = &camera.intrinsics;
        // The point of the optical frame at a pixel, for surface normals.
        let point = |u: u32, v: u32| {
            ideal.get(u, v).map(|d| {
                let d = d as f64;
                nalgebra::Vector3::new(
                    (u as f64 - intrinsics.cx) / intrinsics.fx * d,
                    (v as f64 - intrinsics.cy) / intrinsics.fy * d,
                    d,
                )
            })
        };
        for v in 0..height {
            for u in 0..width {
                let Some(z) = ideal.get(u, v) else { continue };
                let z = z as f64;
                if z < self.min_range || z > self.max_range {
                    continue;
                }
                let neighbours = [
                    (u.wrapping_sub(1), v),
                    (u + 1, v),
                    (u, v.wrapping_sub(1)),
                    (u, v + 1),
                ];
                let at_edge = neighbours.iter().any(|&(nu, nv)| {
                    ideal
                        .get(nu, nv)
                        .is_some_and(|n| z - n as f64 > self.edge_jump + 0.01 * z)
                });
                if at_edge {
                    continue;
                }
                if let (Some(left), Some(right), Some(up), Some(down)) = (
                    point(u.wrapping_sub(1), v),
                    point(u + 1, v),
                    point(u, v.wrapping_sub(1)),
                    point(u, v + 1),
                ) {
                    let normal = (right - left).cross(&(down - up));
                    let here = point(u, v).unwrap_or_default();
                    let cos = normal.dot(&here).abs() / (normal.norm() * here.norm()).max(1e-12);
                    if cos < cos_limit {
                        continue;
                    }
                }
                let sigma = self.sigma(z) * self.noise_scale;
                let step = self.quantization_step(z);
                // Gaussian part so that, with the quantization's step²/12, the total variance
                // is the measured σ(z)².
                let gaussian = (sigma * sigma - step * step / 12.0).max(0.0).sqrt();
                let normal: f64 = StandardNormal.sample(&mut rng);
                let noisy = self.quantize(z + gaussian * normal);
                if noisy >= self.min_range && noisy <= self.max_range {
                    out.data_mut()[(v * width + u) as usize] = noisy as f32;
                }
            }
        }
        out
    }
}
