//! The camera's pose as robotics users have it: TF's `x,y,z,qx,qy,qz,qw` (the optical frame in
//! the table frame), or a YAML holding a `geometry_msgs/TransformStamped` (as `ros2 run tf2_ros
//! tf2_echo` or `ros2 topic echo /tf_static` print it).

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;

/// A pose from a TF transform: where the camera's optical frame (x right, y down, z along the
/// view) is in the table frame (z up, the table top at z = 0).
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPose {
    /// Optical frame → table frame.
    pub pose: Isometry3<f64>,
    /// The child frame's name, when the source gave one.
    pub child_frame: Option<String>,
}

/// Why a pose was refused.
#[derive(Debug, thiserror::Error)]
pub enum PoseError {
    /// Not seven numbers.
    #[error("camera pose `{0}`: give x,y,z,qx,qy,qz,qw (metres and a unit quaternion)")]
    Syntax(String),
    /// The quaternion is not unit length.
    #[error("camera pose: the quaternion ({qx}, {qy}, {qz}, {qw}) has length {norm:.6}, not 1")]
    NotUnit {
        /// x.
        qx: f64,
        /// y.
        qy: f64,
        /// z.
        qz: f64,
        /// w.
        qw: f64,
        /// Its length.
        norm: f64,
    },
    /// A YAML that is no TransformStamped.
    #[error("camera pose file {path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

#[derive(Deserialize)]
struct Stamped {
    child_frame_id: Option<String>,
    transform: Transform,
}

#[derive(Deserialize)]
struct TfMessage {
    transforms: Vec<Stamped>,
}

#[derive(Deserialize)]
struct Transform {
    translation: Xyz,
    rotation: Xyzw,
}

#[derive(Deserialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Deserialize)]
struct Xyzw {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

/// How far from 1 a quaternion's length may be (four printed decimals are within 1e-4).
const UNIT_TOLERANCE: f64 = 1e-3;

impl CameraPose {
    /// Parses `x,y,z,qx,qy,qz,qw`.
    ///
    /// ```
    /// let pose = apf::sensor::pose::CameraPose::parse("0,-1,1.2,0,0,0,1").unwrap();
    /// assert_eq!(pose.pose.translation.vector.z, 1.2);
    /// assert!(apf::sensor::pose::CameraPose::parse("0,0,1,0,0,0,2").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<CameraPose, PoseError> {
        let numbers: Result<Vec<f64>, _> =
            text.split(',').map(|t| t.trim().parse::<f64>()).collect();
        match numbers.as_deref() {
            Ok(&[x, y, z, qx, qy, qz, qw]) if [x, y, z].iter().all(|c| c.is_finite()) => {
                Ok(CameraPose {
                    pose: isometry([x, y, z], [qx, qy, qz, qw])?,
                    child_frame: None,
                })
            }
            _ => Err(PoseError::Syntax(text.to_string())),
        }
    }

    /// Reads a YAML holding one `geometry_msgs/TransformStamped`, or a `tf2_msgs/TFMessage`
    /// whose `transforms` hold exactly one.
    pub fn from_yaml(text: &str, shown: &str) -> Result<CameraPose, PoseError> {
        let file = |message: String| PoseError::File {
            path: shown.to_string(),
            message,
        };
        let stamped = match serde_norway::from_str::<Stamped>(text) {
            Ok(stamped) => stamped,
            Err(first) => match serde_norway::from_str::<TfMessage>(text) {
                Ok(mut message) if message.transforms.len() == 1 => message.transforms.remove(0),
                Ok(message) => {
                    return Err(file(format!(
                        "`transforms` holds {} transforms; give the camera's alone",
                        message.transforms.len()
                    )))
                }
                Err(_) => {
                    return Err(file(format!(
                        "not a geometry_msgs/TransformStamped (`transform: {{translation: {{x, y, z}}, rotation: {{x, y, z, w}}}}`): {first}"
                    )))
                }
            },
        };
        let t = &stamped.transform.translation;
        let r = &stamped.transform.rotation;
        if ![t.x, t.y, t.z].iter().all(|c| c.is_finite()) {
            return Err(file("the translation must be finite".into()));
        }
        Ok(CameraPose {
            pose: isometry([t.x, t.y, t.z], [r.x, r.y, r.z, r.w])?,
            child_frame: stamped.child_frame_id,
        })
    }

    /// Reads `--camera-pose`'s value: a file (`.yaml`, `.yml`) or `x,y,z,qx,qy,qz,qw`.
    pub fn from_argument(text: &str) -> Result<CameraPose, PoseError> {
        let lower = text.to_ascii_lowercase();
        if lower.ends_with(".yaml") || lower.ends_with(".yml") {
            let read = std::fs::read_to_string(text).map_err(|e| PoseError::File {
                path: text.to_string(),
                message: format!("cannot read: {e}"),
            })?;
            CameraPose::from_yaml(&read, text)
        } else {
            CameraPose::parse(text)
        }
    }

    /// A caution when the child frame is not an optical one: ROS's `camera_link` frames are
    /// x forward, z up, not the optical frame's x right, y down, z forward.
    pub fn frame_warning(&self) -> Option<String> {
        let frame = self.child_frame.as_deref()?;
        (!frame.contains("optical")).then(|| {
            format!(
                "the camera pose's child frame `{frame}` is not an optical frame: the pose is taken as the optical frame's (x right, y down, z along the view); a ROS `camera_link` is x forward, z up"
            )
        })
    }
}

fn isometry(t: [f64; 3], [qx, qy, qz, qw]: [f64; 4]) -> Result<Isometry3<f64>, PoseError> {
    let q = Quaternion::new(qw, qx, qy, qz);
    let norm = q.norm();
    if !(norm.is_finite() && (norm - 1.0).abs() <= UNIT_TOLERANCE) {
        return Err(PoseError::NotUnit {
            qx,
            qy,
            qz,
            qw,
            norm,
        });
    }
    Ok(Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_stamped_and_tf_message() {
        let stamped = "header:\n  stamp: {sec: 0, nanosec: 0}\n  frame_id: table\nchild_frame_id: kinect_depth_optical_frame\ntransform:\n  translation: {x: 0.1, y: -1.0, z: 1.2}\n  rotation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}\n";
        let pose = CameraPose::from_yaml(stamped, "a.yaml").expect("stamped");
        assert_eq!(pose.pose.translation.vector.y, -1.0);
        assert!(pose.frame_warning().is_none());
        let message = format!(
            "transforms:\n- {}",
            stamped
                .replace("optical_frame", "link")
                .replace('\n', "\n  ")
        );
        let pose = CameraPose::from_yaml(&message, "b.yaml").expect("TFMessage");
        assert!(pose
            .frame_warning()
            .expect("camera_link")
            .contains("x forward"));
        let error = CameraPose::from_yaml("transform: {translation: {x: 1}}", "c.yaml")
            .expect_err("incomplete");
        assert!(error.to_string().contains("TransformStamped"), "{error}");
        let error = CameraPose::parse("0,0,1,0.5,0.5,0.5,0.6").expect_err("not unit");
        assert!(error.to_string().contains("not 1"), "{error}");
        assert!(CameraPose::parse("0,0,1").is_err());
    }
}
