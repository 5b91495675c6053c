//! The depth sensor: the camera ([`Camera`]: intrinsics and pose), depth images
//! ([`DepthImage`]: metres with explicit invalid pixels, 16-bit PNG in millimetres) and a
//! simulated Kinect v1 ([`KinectNoise`]).

mod camera;
mod depth;
mod kinect;

pub use camera::{Camera, CameraError, Intrinsics, BUNDLED_CAMERA, MAX_SIDE};
pub use depth::{DepthError, DepthImage};
pub use kinect::KinectNoise;
