//! Depth files as sensors write them: 16-bit PNG (ROS `16UC1`), 32-bit float TIFF and `.npy`
//! (ROS `32FC1`), read into [`RawDepth`] (values in the file's own unit) and converted to a
//! [`DepthImage`] in metres once the unit is known: NaN, ±∞, 0 and depths outside the sensor's
//! range are "no reading" (REP 118's conventions for float depth).

use super::units::{detect, in_range_share, median, readings, DepthRange, DepthScale, Detection};
use super::{DepthError, DepthImage};
use std::path::Path;

/// A depth image in its file's unit.
#[derive(Clone, Debug, PartialEq)]
pub struct RawDepth {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Row-major values.
    pub values: RawValues,
}

/// The values of a [`RawDepth`], as stored.
#[derive(Clone, Debug, PartialEq)]
pub enum RawValues {
    /// Integers (16-bit PNG, `16UC1`): a unit of length, 0 = no reading.
    U16(Vec<u16>),
    /// Floats (TIFF, `.npy`, `32FC1`): NaN, ±∞ or 0 = no reading.
    F32(Vec<f32>),
}

/// How a unit was settled.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitSource {
    /// `--depth-scale`, or the encoding fixes it (ROS `16UC1` in mm, `32FC1` in m).
    Given,
    /// Detected from the values.
    Detected(Detection),
}

/// A depth image converted to metres, with what the conversion did.
#[derive(Clone, Debug)]
pub struct Converted {
    /// The image.
    pub image: DepthImage,
    /// The unit used.
    pub scale: DepthScale,
    /// How the unit was settled.
    pub source: UnitSource,
    /// Readings (nonzero, finite) before the range check.
    pub readings: usize,
    /// Of those, how many fell outside the range and were dropped.
    pub out_of_range: usize,
}

/// A unit with most readings outside the range is refused when given: this share must be in.
const GIVEN_UNIT_SHARE: f64 = 0.5;

impl RawDepth {
    /// Reads a depth file, the format found from its first bytes (PNG, TIFF, NPY).
    pub fn read(path: &Path) -> Result<RawDepth, DepthError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| DepthError::Io {
            path: shown.clone(),
            source,
        })?;
        let decode = |message: String| DepthError::Decode {
            path: shown.clone(),
            message,
        };
        let raw = if bytes.starts_with(b"\x89PNG") {
            read_png(&bytes, &shown)?
        } else if bytes.starts_with(b"II*\0") || bytes.starts_with(b"MM\0*") {
            read_tiff(&bytes).map_err(decode)?
        } else if bytes.starts_with(b"\x93NUMPY") {
            read_npy(&bytes).map_err(decode)?
        } else {
            return Err(DepthError::Format {
                path: shown,
                found: "neither PNG, TIFF nor NumPy .npy".into(),
            });
        };
        Ok(raw)
    }

    /// The values as floats (for detection and conversion).
    pub fn as_f64(&self) -> Vec<f64> {
        match &self.values {
            RawValues::U16(v) => v.iter().map(|x| *x as f64).collect(),
            RawValues::F32(v) => v.iter().map(|x| *x as f64).collect(),
        }
    }

    /// The units detection considers: lengths for integers, metres or millimetres for floats.
    pub fn candidates(&self) -> Vec<DepthScale> {
        let units: &[&str] = match self.values {
            RawValues::U16(_) => &["mm", "0.1mm", "tum"],
            RawValues::F32(_) => &["m", "mm"],
        };
        units
            .iter()
            .filter_map(|u| DepthScale::parse(u).ok())
            .collect()
    }

    /// In metres: with `scale` when given, else the detected unit. A given unit that puts
    /// most readings out of `range` is refused, as no unit making depths plausible is.
    pub fn to_metres(
        &self,
        scale: Option<DepthScale>,
        range: DepthRange,
        shown: &str,
    ) -> Result<Converted, DepthError> {
        let values = self.as_f64();
        let readings = readings(&values);
        if readings.is_empty() {
            return Err(DepthError::NoValidPixel {
                path: shown.to_string(),
            });
        }
        if let Some(index) = values.iter().position(|v| v.is_finite() && *v < 0.0) {
            return Err(DepthError::BadValue {
                u: (index % self.width as usize) as u32,
                v: (index / self.width as usize) as u32,
                value: values[index] as f32,
            });
        }
        let (scale, source) = match scale {
            Some(scale) => {
                let share = in_range_share(&readings, scale, range);
                if share < GIVEN_UNIT_SHARE {
                    let hint = detect(&values, &self.candidates(), range)
                        .map(|d| format!("; the values fit {}", d.scale))
                        .unwrap_or_default();
                    return Err(DepthError::Unit {
                        path: shown.to_string(),
                        message: format!(
                            "with --depth-scale {scale}, {:.0}% of the readings lie outside the sensor's range {}–{} m (median {:.2} m){hint}",
                            (1.0 - share) * 100.0,
                            range.min,
                            range.max,
                            median(&readings) * scale.metres_per_unit
                        ),
                    });
                }
                (scale, UnitSource::Given)
            }
            None => {
                let found = detect(&values, &self.candidates(), range).map_err(|message| {
                    DepthError::Unit {
                        path: shown.to_string(),
                        message,
                    }
                })?;
                (found.scale, UnitSource::Detected(found))
            }
        };
        let mut out_of_range = 0;
        let data: Vec<f32> = values
            .iter()
            .map(|v| {
                let metres = v * scale.metres_per_unit;
                if !(v.is_finite() && *v > 0.0) {
                    DepthImage::INVALID
                } else if range.contains(metres) {
                    metres as f32
                } else {
                    out_of_range += 1;
                    DepthImage::INVALID
                }
            })
            .collect();
        let image = DepthImage::from_metres(self.width, self.height, data)?;
        Ok(Converted {
            image,
            scale,
            source,
            readings: readings.len(),
            out_of_range,
        })
    }
}

fn read_png(bytes: &[u8], shown: &str) -> Result<RawDepth, DepthError> {
    let decoded =
        image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png)
            .decode()
            .map_err(|error| DepthError::Decode {
                path: shown.to_string(),
                message: error.to_string(),
            })?;
    let image::DynamicImage::ImageLuma16(buffer) = decoded else {
        return Err(DepthError::Format {
            path: shown.to_string(),
            found: super::depth::describe(decoded.color()),
        });
    };
    let (width, height) = buffer.dimensions();
    Ok(RawDepth {
        width,
        height,
        values: RawValues::U16(buffer.into_raw()),
    })
}

fn read_tiff(bytes: &[u8]) -> Result<RawDepth, String> {
    use tiff::decoder::{Decoder, DecodingResult};
    let mut decoder = Decoder::new(std::io::Cursor::new(bytes)).map_err(|e| e.to_string())?;
    let colour = decoder.colortype().map_err(|e| e.to_string())?;
    let (width, height) = decoder.dimensions().map_err(|e| e.to_string())?;
    if !matches!(colour, tiff::ColorType::Gray(_)) {
        return Err(format!(
            "a TIFF of {colour:?}: depth is one channel (32-bit float in metres, or 16-bit)"
        ));
    }
    let values = match decoder.read_image().map_err(|e| e.to_string())? {
        DecodingResult::F32(v) => RawValues::F32(v),
        DecodingResult::F64(v) => RawValues::F32(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::U16(v) => RawValues::U16(v),
        _ => {
            return Err(format!(
                "a TIFF of {colour:?}: depth is 32-bit float in metres, or 16-bit"
            ))
        }
    };
    Ok(RawDepth {
        width,
        height,
        values,
    })
}

fn read_npy(bytes: &[u8]) -> Result<RawDepth, String> {
    let file = npyz::NpyFile::new(bytes).map_err(|e| e.to_string())?;
    let shape = file.shape().to_vec();
    let (height, width) = match shape[..] {
        [h, w] | [h, w, 1] => (h, w),
        _ => {
            return Err(format!(
                "an array of shape {shape:?}: a depth image is rows × columns"
            ))
        }
    };
    let too_big = |n: u64| n == 0 || n > super::MAX_SIDE as u64;
    if too_big(height) || too_big(width) {
        return Err(format!(
            "an array of shape {shape:?}: each side must be 1 to {} pixels",
            super::MAX_SIDE
        ));
    }
    let (width, height) = (width as u32, height as u32);
    let fortran = file.order() == npyz::Order::Fortran;
    let dtype = match file.dtype() {
        npyz::DType::Plain(t) => t.to_string(),
        other => format!("{other:?}"),
    };
    let mut values = match &dtype[1..] {
        "f4" => RawValues::F32(file.into_vec::<f32>().map_err(|e| e.to_string())?),
        "f8" => RawValues::F32(
            file.into_vec::<f64>()
                .map_err(|e| e.to_string())?
                .into_iter()
                .map(|x| x as f32)
                .collect(),
        ),
        "u2" => RawValues::U16(file.into_vec::<u16>().map_err(|e| e.to_string())?),
        _ => {
            return Err(format!(
                "an array of dtype {dtype}: depth is float32/float64 (metres) or uint16"
            ))
        }
    };
    if fortran {
        values = match values {
            RawValues::F32(v) => RawValues::F32(transpose(&v, width, height)),
            RawValues::U16(v) => RawValues::U16(transpose(&v, width, height)),
        };
    }
    Ok(RawDepth {
        width,
        height,
        values,
    })
}

/// Column-major `values` of a `width` × `height` image, row-major.
fn transpose<T: Copy>(values: &[T], width: u32, height: u32) -> Vec<T> {
    let (w, h) = (width as usize, height as usize);
    (0..w * h).map(|i| values[(i % w) * h + i / w]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(header: &str, data: &[u8]) -> Vec<u8> {
        let mut header = header.to_string();
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(data);
        bytes
    }

    #[test]
    fn npy_in_both_orders_and_invalid_floats() {
        let values = [1.0f32, f32::NAN, 0.0, 2.0, 1.5, f32::INFINITY];
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let c = npy(
            "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
            &data,
        );
        let raw = read_npy(&c).expect("C order");
        let converted = raw
            .to_metres(None, DepthRange::default(), "c.npy")
            .expect("metres");
        assert_eq!(converted.image.data(), &[1.0, 0.0, 0.0, 2.0, 1.5, 0.0]);
        assert_eq!(converted.scale, DepthScale::METRES);
        let f = npy(
            "{'descr': '<f4', 'fortran_order': True, 'shape': (3, 2), }",
            &data,
        );
        let raw = read_npy(&f).expect("Fortran order");
        assert_eq!((raw.width, raw.height), (2, 3));
        let RawValues::F32(v) = raw.values else {
            panic!("floats")
        };
        assert_eq!(v[1].to_bits(), 2.0f32.to_bits());
        let bad = npy(
            "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 1), }",
            &[0; 8],
        );
        assert!(read_npy(&bad).expect_err("int64").contains("dtype <i8"));
    }

    #[test]
    fn float_tiff_in_metres_is_detected_as_metres() {
        let mut bytes = std::io::Cursor::new(Vec::new());
        let metres: Vec<f32> = (0..12).map(|i| 0.8 + 0.05 * i as f32).collect();
        let mut written = metres.clone();
        written[5] = f32::NAN;
        tiff::encoder::TiffEncoder::new(&mut bytes)
            .and_then(|mut e| {
                e.write_image::<tiff::encoder::colortype::Gray32Float>(4, 3, &written)
            })
            .expect("encoded");
        let raw = read_tiff(bytes.get_ref()).expect("a float TIFF");
        assert_eq!((raw.width, raw.height), (4, 3));
        let converted = raw
            .to_metres(None, DepthRange::default(), "d.tiff")
            .expect("metres");
        assert_eq!(converted.scale, DepthScale::METRES);
        assert_eq!(converted.image.get(1, 1), None);
        assert_eq!(converted.image.get(0, 2), Some(metres[8]));
    }

    #[test]
    fn a_given_unit_out_of_range_is_refused() {
        let raw = RawDepth {
            width: 2,
            height: 2,
            values: RawValues::U16(vec![13_000, 14_000, 0, 15_000]),
        };
        let error = raw
            .to_metres(
                Some(DepthScale::MILLIMETRES),
                DepthRange::default(),
                "x.png",
            )
            .expect_err("13 m");
        assert!(
            error.to_string().contains("outside the sensor's range"),
            "{error}"
        );
        let ok = raw
            .to_metres(
                DepthScale::parse("0.1mm").ok(),
                DepthRange::default(),
                "x.png",
            )
            .expect("1.3 m");
        assert_eq!(ok.readings, 3);
        assert!((ok.image.data()[0] - 1.3).abs() < 1e-6);
    }
}
