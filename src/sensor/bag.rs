//! ROS 2 bags (MCAP, CDR-encoded messages): the depth frames of a `sensor_msgs/msg/Image` topic
//! (encodings `16UC1`, millimetres, and `32FC1`, metres, per REP 118) with the intrinsics of a
//! `sensor_msgs/msg/CameraInfo` topic, in the order they were logged.

use super::{Intrinsics, RawDepth, RawValues};
use serde::Deserialize;
use std::path::Path;

/// Why a bag could not be used.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The file could not be read.
    #[error("cannot read bag {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// Not a readable MCAP file.
    #[error("bag {path} is not a readable MCAP file: {message}")]
    Mcap {
        /// The file.
        path: String,
        /// The reader's message.
        message: String,
    },
    /// The topic is not in the bag, or carries another message type.
    #[error("bag {path}: {message}")]
    Topic {
        /// The file.
        path: String,
        /// What is wrong, with the topics the bag has.
        message: String,
    },
    /// A message that cannot be used.
    #[error("bag {path}, {topic} message {index}: {message}")]
    Message {
        /// The file.
        path: String,
        /// The topic.
        topic: String,
        /// Which message on the topic, from 0.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// No such frame.
    #[error("bag {path}: {message}")]
    Frame {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

#[derive(Deserialize)]
struct Time {
    _sec: i32,
    _nanosec: u32,
}

#[derive(Deserialize)]
struct Header {
    _stamp: Time,
    _frame_id: String,
}

/// `sensor_msgs/msg/Image`.
#[derive(Deserialize)]
struct Image {
    _header: Header,
    height: u32,
    width: u32,
    encoding: String,
    is_bigendian: u8,
    step: u32,
    data: Vec<u8>,
}

/// `sensor_msgs/msg/CameraInfo` up to the projection (the rest is not needed).
#[derive(Deserialize)]
struct CameraInfo {
    _header: Header,
    height: u32,
    width: u32,
    _distortion_model: String,
    _d: Vec<f64>,
    k: [f64; 9],
}

/// One depth frame of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct BagFrame {
    /// Which frame on the depth topic, from 0.
    pub index: usize,
    /// Seconds since the topic's first frame (log time).
    pub seconds: f64,
    /// The depth, in the encoding's unit.
    pub depth: RawDepth,
    /// The encoding (`16UC1` or `32FC1`).
    pub encoding: String,
    /// The intrinsics of the latest camera_info logged at or before the frame (else the first).
    pub intrinsics: Intrinsics,
}

/// The depth and camera_info messages of a bag, decoded frame by frame.
pub struct Bag {
    shown: String,
    depth_topic: String,
    info_topic: String,
    /// Log time and CDR bytes of each depth message.
    depth: Vec<(u64, Vec<u8>)>,
    /// Log time and intrinsics of each camera_info message.
    info: Vec<(u64, Intrinsics)>,
}

const IMAGE: &str = "sensor_msgs/msg/Image";
const CAMERA_INFO: &str = "sensor_msgs/msg/CameraInfo";

impl Bag {
    /// Reads the messages of `depth_topic` and `info_topic` from an MCAP file.
    pub fn open(path: &Path, depth_topic: &str, info_topic: &str) -> Result<Bag, BagError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| BagError::Io {
            path: shown.clone(),
            source,
        })?;
        let mcap_error = |e: mcap::McapError| BagError::Mcap {
            path: shown.clone(),
            message: e.to_string(),
        };
        let mut topics: Vec<(String, String)> = Vec::new();
        let mut depth = Vec::new();
        let mut info_raw = Vec::new();
        for message in mcap::MessageStream::new(&bytes).map_err(mcap_error)? {
            let message = message.map_err(mcap_error)?;
            let channel = &message.channel;
            let schema = channel
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default();
            if !topics.iter().any(|(t, _)| *t == channel.topic) {
                topics.push((channel.topic.clone(), schema.clone()));
            }
            let wanted = if channel.topic == depth_topic {
                Some((IMAGE, &mut depth))
            } else if channel.topic == info_topic {
                Some((CAMERA_INFO, &mut info_raw))
            } else {
                None
            };
            if let Some((expected, list)) = wanted {
                if schema != expected || channel.message_encoding != "cdr" {
                    return Err(BagError::Topic {
                        path: shown,
                        message: format!(
                            "topic {} carries {schema} in {} encoding; expected {expected} in cdr",
                            channel.topic, channel.message_encoding
                        ),
                    });
                }
                list.push((message.log_time, message.data.into_owned()));
            }
        }
        for (topic, list) in [(depth_topic, &depth), (info_topic, &info_raw)] {
            if list.is_empty() {
                let listed: Vec<String> =
                    topics.iter().map(|(t, s)| format!("{t} ({s})")).collect();
                return Err(BagError::Topic {
                    path: shown,
                    message: format!(
                        "no messages on topic {topic}; the bag's topics: {}",
                        if listed.is_empty() {
                            "none".to_string()
                        } else {
                            listed.join(", ")
                        }
                    ),
                });
            }
        }
        let mut info = Vec::new();
        for (index, (time, data)) in info_raw.iter().enumerate() {
            let error = |message: String| BagError::Message {
                path: shown.clone(),
                topic: info_topic.to_string(),
                index,
                message,
            };
            let message: CameraInfo = decode(data).map_err(&error)?;
            let [fx, _, cx, _, fy, cy, _, _, _] = message.k;
            let intrinsics = Intrinsics {
                width: message.width,
                height: message.height,
                fx,
                fy,
                cx,
                cy,
            };
            intrinsics.check().map_err(&error)?;
            info.push((*time, intrinsics));
        }
        Ok(Bag {
            shown,
            depth_topic: depth_topic.to_string(),
            info_topic: info_topic.to_string(),
            depth,
            info,
        })
    }

    /// How many depth frames the bag holds.
    pub fn len(&self) -> usize {
        self.depth.len()
    }

    /// Whether it holds none (never, once opened).
    pub fn is_empty(&self) -> bool {
        self.depth.is_empty()
    }

    /// The index of the frame logged nearest `seconds` after the first.
    pub fn frame_at(&self, seconds: f64) -> Result<usize, BagError> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(BagError::Frame {
                path: self.shown.clone(),
                message: format!("--time {seconds}: give seconds since the first frame, ≥ 0"),
            });
        }
        let start = self.depth[0].0;
        let target = start as f64 + seconds * 1e9;
        Ok((0..self.depth.len())
            .min_by(|a, b| {
                let off = |i: &usize| (self.depth[*i].0 as f64 - target).abs();
                off(a).total_cmp(&off(b))
            })
            .unwrap_or(0))
    }

    /// Decodes frame `index`.
    pub fn frame(&self, index: usize) -> Result<BagFrame, BagError> {
        let (time, data) = self.depth.get(index).ok_or_else(|| BagError::Frame {
            path: self.shown.clone(),
            message: format!(
                "--frame {index}, but topic {} holds {} frames (0 to {})",
                self.depth_topic,
                self.depth.len(),
                self.depth.len() - 1
            ),
        })?;
        let error = |message: String| BagError::Message {
            path: self.shown.clone(),
            topic: self.depth_topic.clone(),
            index,
            message,
        };
        let image: Image = decode(data).map_err(error)?;
        let depth = raw_depth(&image).map_err(error)?;
        let intrinsics = self
            .info
            .iter()
            .rev()
            .find(|(t, _)| t <= time)
            .unwrap_or(&self.info[0])
            .1;
        if (intrinsics.width, intrinsics.height) != (depth.width, depth.height) {
            return Err(error(format!(
                "the image is {} x {} pixels, but {}'s camera_info says {} x {}",
                depth.width, depth.height, self.info_topic, intrinsics.width, intrinsics.height
            )));
        }
        Ok(BagFrame {
            index,
            seconds: (*time - self.depth[0].0) as f64 / 1e9,
            depth,
            encoding: image.encoding,
            intrinsics,
        })
    }
}

fn decode<'de, T: Deserialize<'de>>(data: &[u8]) -> Result<T, String> {
    cdr::deserialize_from::<_, T, _>(data, cdr::size::Bounded(data.len() as u64))
        .map_err(|e| format!("not a valid CDR message: {e}"))
}

fn raw_depth(image: &Image) -> Result<RawDepth, String> {
    let bytes_per_pixel = match image.encoding.as_str() {
        "16UC1" | "mono16" => 2,
        "32FC1" => 4,
        other => {
            return Err(format!(
                "encoding `{other}`: a depth image is 16UC1 (millimetres) or 32FC1 (metres)"
            ))
        }
    };
    let (width, height) = (image.width, image.height);
    if width == 0 || height == 0 || width > super::MAX_SIDE || height > super::MAX_SIDE {
        return Err(format!(
            "the image size {width} x {height} makes no depth image"
        ));
    }
    let row = width as usize * bytes_per_pixel;
    if (image.step as usize) < row || image.data.len() < image.step as usize * height as usize {
        return Err(format!(
            "{} bytes with step {} cannot hold {width} x {height} {} pixels",
            image.data.len(),
            image.step,
            image.encoding
        ));
    }
    let big = image.is_bigendian != 0;
    let pixels = (0..height as usize).flat_map(|v| {
        let start = v * image.step as usize;
        image.data[start..start + row].chunks_exact(bytes_per_pixel)
    });
    let values = if bytes_per_pixel == 2 {
        RawValues::U16(
            pixels
                .map(|b| {
                    let b = [b[0], b[1]];
                    if big {
                        u16::from_be_bytes(b)
                    } else {
                        u16::from_le_bytes(b)
                    }
                })
                .collect(),
        )
    } else {
        RawValues::F32(
            pixels
                .map(|b| {
                    let b = [b[0], b[1], b[2], b[3]];
                    if big {
                        f32::from_be_bytes(b)
                    } else {
                        f32::from_le_bytes(b)
                    }
                })
                .collect(),
        )
    };
    Ok(RawDepth {
        width,
        height,
        values,
    })
}
