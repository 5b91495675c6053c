//! Depth rendering: the CPU counterpart of the paper's OpenGL z-buffer.
//!
//! [`Renderer`] draws a scene's objects as triangles into a z-buffer for a camera
//! ([`rasterizer`]: perspective-correct depth, culling, near clipping). The table is drawn once
//! as a static background; each hypothesis then costs only the pixels its objects can cover
//! (its region of interest), drawn into a reusable [`Workspace`], so rendering thousands of
//! hypotheses a second, in parallel with one workspace per thread, allocates nothing.

pub mod rasterizer;
mod renderer;

pub use rasterizer::PixelRect;
pub use renderer::{MeshId, Placed, RenderError, Renderer, Workspace, FAR, NEAR};
