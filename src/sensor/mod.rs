//! The depth sensor: the camera ([`Camera`]: intrinsics and pose, [`pose`]), depth images
//! ([`DepthImage`]: metres with explicit invalid pixels), depth files in any unit ([`RawDepth`],
//! [`units`]), the table plane found in an image ([`table`]), ROS 2 bags ([`bag`]) and a
//! simulated Kinect v1 ([`KinectNoise`]).

pub mod bag;
mod camera;
mod depth;
mod kinect;
pub mod plane;
pub mod pose;
mod reading;
pub mod table;
pub mod units;

pub use camera::{Camera, CameraError, Intrinsics, BUNDLED_CAMERA, MAX_SIDE};
pub use depth::{DepthError, DepthImage};
pub use kinect::KinectNoise;
pub use reading::{Converted, RawDepth, RawValues, UnitSource};
pub use units::{DepthRange, DepthScale};
