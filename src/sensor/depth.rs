//! `DepthImage`: depth along the optical axis in metres, with explicit invalid pixels; 16-bit
//! PNG in millimetres (0 = no reading, ROS `16UC1`), downsampling, back-projection and a
//! colour-mapped picture for people.

use crate::sensor::Camera;
use image::{ImageBuffer, ImageReader, Luma, Rgb};
use nalgebra::Point3;
use std::path::Path;

/// A depth image: row-major, `INVALID` where the sensor gave no reading.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    width: u32,
    height: u32,
    data: Vec<f32>,
}

/// Why a depth image was refused.
#[derive(Debug, thiserror::Error)]
pub enum DepthError {
    /// The file could not be read.
    #[error("cannot read depth image {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// Not a decodable PNG (truncated, corrupt, another format).
    #[error("depth image {path} cannot be decoded: {message}")]
    Decode {
        /// The file.
        path: String,
        /// The decoder's message.
        message: String,
    },
    /// Not a depth format: a PNG but not 16-bit single-channel, or another file.
    #[error(
        "depth image {path} is {found}; expected a 16-bit grayscale PNG (ROS 16UC1), a 32-bit float TIFF or a NumPy .npy"
    )]
    Format {
        /// The file.
        path: String,
        /// What it is.
        found: String,
    },
    /// The size disagrees with the camera's.
    #[error("depth image {path} is {width} x {height} pixels, but the camera's images are {camera_width} x {camera_height}")]
    Size {
        /// The file.
        path: String,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The camera's width.
        camera_width: u32,
        /// The camera's height.
        camera_height: u32,
    },
    /// Every pixel is invalid.
    #[error("depth image {path} has no valid pixel (every value is 0)")]
    NoValidPixel {
        /// The file.
        path: String,
    },
    /// A float image with a NaN, infinite or negative value.
    #[error("depth value {value} at pixel ({u}, {v}) is not a depth: use 0 for no reading")]
    BadValue {
        /// Column.
        u: u32,
        /// Row.
        v: u32,
        /// The value.
        value: f32,
    },
    /// The buffer does not hold width × height values.
    #[error("{len} depth values cannot fill a {width} x {height} image")]
    BufferSize {
        /// Values given.
        len: usize,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// A depth beyond what 16-bit millimetres can hold.
    #[error("depth {value} m at pixel ({u}, {v}) exceeds the 65.535 m a 16-bit PNG in millimetres holds")]
    TooFar {
        /// Column.
        u: u32,
        /// Row.
        v: u32,
        /// The value.
        value: f32,
    },
    /// No unit makes the values depths, or the given one does not.
    #[error("depth image {path}: {message}")]
    Unit {
        /// The file.
        path: String,
        /// What the values say.
        message: String,
    },
    /// The file could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
}

impl DepthImage {
    /// The value of a pixel without a reading.
    pub const INVALID: f32 = 0.0;

    /// An image with every pixel invalid.
    pub fn invalid(width: u32, height: u32) -> DepthImage {
        DepthImage {
            width,
            height,
            data: vec![DepthImage::INVALID; width as usize * height as usize],
        }
    }

    /// An image from row-major metres; NaN, infinite or negative values are refused (0 marks
    /// no reading).
    pub fn from_metres(width: u32, height: u32, data: Vec<f32>) -> Result<DepthImage, DepthError> {
        if data.len() != width as usize * height as usize {
            return Err(DepthError::BufferSize {
                len: data.len(),
                width,
                height,
            });
        }
        if let Some(index) = data.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(DepthError::BadValue {
                u: (index % width as usize) as u32,
                v: (index / width as usize) as u32,
                value: data[index],
            });
        }
        Ok(DepthImage {
            width,
            height,
            data,
        })
    }

    /// Columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The row-major values (`INVALID` = no reading).
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The row-major values, for writing.
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// The depth at `(u, v)`, `None` when invalid or outside.
    pub fn get(&self, u: u32, v: u32) -> Option<f32> {
        (u < self.width && v < self.height)
            .then(|| self.data[v as usize * self.width as usize + u as usize])
            .filter(|d| *d > 0.0)
    }

    /// How many pixels hold a reading.
    pub fn valid_count(&self) -> usize {
        self.data.iter().filter(|d| **d > 0.0).count()
    }

    /// Reads a 16-bit grayscale PNG in millimetres (0 = no reading) taken by `camera`.
    pub fn read_png(path: &Path, camera: &Camera) -> Result<DepthImage, DepthError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| DepthError::Io {
            path: shown.clone(),
            source,
        })?;
        let decoded =
            ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png)
                .decode()
                .map_err(|error| DepthError::Decode {
                    path: shown.clone(),
                    message: error.to_string(),
                })?;
        let image::DynamicImage::ImageLuma16(buffer) = decoded else {
            return Err(DepthError::Format {
                path: shown,
                found: describe(decoded.color()),
            });
        };
        let (width, height) = buffer.dimensions();
        let expected = &camera.intrinsics;
        if (width, height) != (expected.width, expected.height) {
            return Err(DepthError::Size {
                path: shown,
                width,
                height,
                camera_width: expected.width,
                camera_height: expected.height,
            });
        }
        let data: Vec<f32> = buffer
            .into_raw()
            .into_iter()
            .map(|mm| mm as f32 / 1000.0)
            .collect();
        if data.iter().all(|d| *d == 0.0) {
            return Err(DepthError::NoValidPixel { path: shown });
        }
        Ok(DepthImage {
            width,
            height,
            data,
        })
    }

    /// Writes a 16-bit grayscale PNG in millimetres (rounded; 0 = no reading).
    pub fn write_png(&self, path: &Path) -> Result<(), DepthError> {
        let mut millimetres = Vec::with_capacity(self.data.len());
        for (index, depth) in self.data.iter().enumerate() {
            let mm = (depth * 1000.0).round();
            if mm > u16::MAX as f32 {
                return Err(DepthError::TooFar {
                    u: (index % self.width as usize) as u32,
                    v: (index / self.width as usize) as u32,
                    value: *depth,
                });
            }
            millimetres.push(mm as u16);
        }
        let buffer: ImageBuffer<Luma<u16>, Vec<u16>> =
            ImageBuffer::from_raw(self.width, self.height, millimetres).ok_or_else(|| {
                DepthError::Write {
                    path: path.display().to_string(),
                    message: "the buffer does not match the size".into(),
                }
            })?;
        crate::atomic_write::write_png(path, buffer).map_err(|error| DepthError::Write {
            path: path.display().to_string(),
            message: error.to_string(),
        })
    }

    /// Writes a picture for people: depth colour-mapped from near (yellow) to far (blue)
    /// between the image's own nearest and farthest reading, invalid pixels black.
    pub fn write_preview(&self, path: &Path) -> Result<(), DepthError> {
        crate::atomic_write::write_png(path, self.preview()).map_err(|error| DepthError::Write {
            path: path.display().to_string(),
            message: error.to_string(),
        })
    }

    /// The picture [`DepthImage::write_preview`] writes.
    pub fn preview(&self) -> ImageBuffer<Rgb<u8>, Vec<u8>> {
        let valid = self.data.iter().copied().filter(|d| *d > 0.0);
        let (near, far) = valid.fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
        let span = (far - near).max(1e-6);
        let pixels: Vec<u8> = self
            .data
            .iter()
            .flat_map(|d| {
                if *d > 0.0 {
                    colour_map(1.0 - (d - near) / span)
                } else {
                    [0, 0, 0]
                }
            })
            .collect();
        // Three bytes a pixel by construction, so the buffer fits.
        ImageBuffer::from_raw(self.width, self.height, pixels)
            .unwrap_or_else(|| ImageBuffer::new(self.width, self.height))
    }

    /// The image at `factor` times coarser resolution: each block of `factor` × `factor`
    /// pixels becomes the median of its valid readings, or invalid when fewer than half are
    /// valid (a median keeps depth edges sharp where a mean would invent surfaces between
    /// objects).
    pub fn downsampled(&self, factor: u32) -> DepthImage {
        let factor = factor.max(1);
        let (width, height) = ((self.width / factor).max(1), (self.height / factor).max(1));
        let mut out = DepthImage::invalid(width, height);
        let mut block = Vec::with_capacity((factor * factor) as usize);
        for v in 0..height {
            for u in 0..width {
                block.clear();
                for dv in 0..factor {
                    for du in 0..factor {
                        if let Some(d) = self.get(u * factor + du, v * factor + dv) {
                            block.push(d);
                        }
                    }
                }
                if 2 * block.len() >= (factor * factor) as usize && !block.is_empty() {
                    let middle = block.len() / 2;
                    let (_, median, _) = block.select_nth_unstable_by(middle, f32::total_cmp);
                    out.data[(v * width + u) as usize] = *median;
                }
            }
        }
        out
    }

    /// The world points of every valid pixel, as `camera` saw them.
    pub fn back_project(&self, camera: &Camera) -> Vec<Point3<f64>> {
        let mut points = Vec::with_capacity(self.valid_count());
        for v in 0..self.height {
            for u in 0..self.width {
                if let Some(d) = self.get(u, v) {
                    points.push(camera.back_project(u as f64, v as f64, d as f64));
                }
            }
        }
        points
    }
}

pub(super) fn describe(colour: image::ColorType) -> String {
    use image::ColorType::*;
    match colour {
        L8 => "8-bit grayscale".into(),
        La8 | La16 => "grayscale with alpha".into(),
        Rgb8 | Rgb16 | Rgba8 | Rgba16 => "a colour (RGB) image".into(),
        other => format!("{other:?}"),
    }
}

/// A perceptually ordered colour ramp (blue → cyan → green → yellow), `t` in 0..=1.
fn colour_map(t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        [40.0, 40.0, 160.0],
        [30.0, 160.0, 200.0],
        [60.0, 190.0, 90.0],
        [250.0, 220.0, 40.0],
    ];
    let scaled = t * (stops.len() - 1) as f32;
    let index = (scaled as usize).min(stops.len() - 2);
    let f = scaled - index as f32;
    let mix = |c: usize| (stops[index][c] * (1.0 - f) + stops[index + 1][c] * f) as u8;
    [mix(0), mix(1), mix(2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_takes_block_medians_and_keeps_holes() {
        let data = vec![
            1.0, 1.0, 2.0, 0.0, //
            1.0, 3.0, 0.0, 0.0, //
        ];
        let image = DepthImage::from_metres(4, 2, data).expect("valid");
        let coarse = image.downsampled(2);
        assert_eq!(coarse.data(), &[1.0, 0.0]);
        assert!(DepthImage::from_metres(2, 1, vec![1.0, f32::NAN]).is_err());
        assert!(DepthImage::from_metres(2, 1, vec![1.0]).is_err());
    }
}
