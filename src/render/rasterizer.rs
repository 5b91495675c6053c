//! The triangle rasterizer: a z-buffer over a region of interest, perspective-correct depth,
//! back-face culling, near-plane clipping and a far limit.
//!
//! Depth is the distance along the optical axis, as depth cameras report it. Screen-space
//! barycentric interpolation of 1/z is exact for a perspective projection, so each pixel's depth
//! is that of the true surface point on its ray, not an affine approximation.

use nalgebra::{Isometry3, Point3};

/// A rectangle of pixels: columns `u0..u1`, rows `v0..v1` (ends exclusive).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelRect {
    /// First column.
    pub u0: u32,
    /// First row.
    pub v0: u32,
    /// One past the last column.
    pub u1: u32,
    /// One past the last row.
    pub v1: u32,
}

impl PixelRect {
    /// The whole image.
    pub fn full(width: u32, height: u32) -> PixelRect {
        PixelRect {
            u0: 0,
            v0: 0,
            u1: width,
            v1: height,
        }
    }

    /// Whether it holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.u0 >= self.u1 || self.v0 >= self.v1
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: &PixelRect) -> PixelRect {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        PixelRect {
            u0: self.u0.min(other.u0),
            v0: self.v0.min(other.v0),
            u1: self.u1.max(other.u1),
            v1: self.v1.max(other.v1),
        }
    }

    /// How many pixels it holds.
    pub fn area(&self) -> usize {
        if self.is_empty() {
            0
        } else {
            (self.u1 - self.u0) as usize * (self.v1 - self.v0) as usize
        }
    }
}

/// The projection in single precision, as the inner loops use it.
#[derive(Clone, Copy, Debug)]
pub struct Projection {
    /// Focal lengths and principal point.
    pub fx: f32,
    /// Vertical focal length.
    pub fy: f32,
    /// Principal point, column.
    pub cx: f32,
    /// Principal point, row.
    pub cy: f32,
    /// Nothing nearer than this is drawn (triangles are clipped here).
    pub near: f32,
    /// Nothing farther than this is drawn.
    pub far: f32,
}

/// A depth buffer being drawn into: row-major, 0 = nothing drawn yet.
pub struct Target<'a> {
    /// The values.
    pub depth: &'a mut [f32],
    /// Its width.
    pub width: usize,
    /// Where drawing is allowed.
    pub clip: PixelRect,
}

/// Draws every front-facing triangle of a mesh placed by `camera_from_object`, keeping the
/// nearest depth per pixel. `scratch` holds the transformed vertices (reused, so the hot loop
/// allocates nothing once it has grown).
pub fn draw_mesh(
    target: &mut Target<'_>,
    projection: &Projection,
    camera_from_object: &Isometry3<f32>,
    vertices: &[Point3<f32>],
    triangles: &[[u32; 3]],
    scratch: &mut Vec<Point3<f32>>,
) {
    scratch.clear();
    scratch.extend(vertices.iter().map(|v| camera_from_object * v));
    for triangle in triangles {
        let [a, b, c] = triangle.map(|i| scratch[i as usize]);
        // Back-facing: the outward normal points away from the camera at the origin.
        let normal = (b - a).cross(&(c - a));
        if normal.dot(&a.coords) >= 0.0 {
            continue;
        }
        let behind = [a, b, c].iter().filter(|p| p.z < projection.near).count();
        match behind {
            0 => draw_triangle(target, projection, [a, b, c]),
            3 => {}
            _ => {
                let mut polygon = [Point3::origin(); 4];
                let count = clip_near([a, b, c], projection.near, &mut polygon);
                for k in 1..count.saturating_sub(1) {
                    draw_triangle(target, projection, [polygon[0], polygon[k], polygon[k + 1]]);
                }
            }
        }
    }
}

/// Clips a triangle to `z >= near` (Sutherland–Hodgman on one plane): at most 4 vertices.
fn clip_near(triangle: [Point3<f32>; 3], near: f32, out: &mut [Point3<f32>; 4]) -> usize {
    let mut count = 0;
    for i in 0..3 {
        let (p, q) = (triangle[i], triangle[(i + 1) % 3]);
        let (p_in, q_in) = (p.z >= near, q.z >= near);
        if p_in {
            out[count] = p;
            count += 1;
        }
        if p_in != q_in {
            let t = (near - p.z) / (q.z - p.z);
            out[count] = p + (q - p) * t;
            count += 1;
        }
    }
    count
}

fn draw_triangle(target: &mut Target<'_>, projection: &Projection, triangle: [Point3<f32>; 3]) {
    let screen = triangle.map(|p| {
        let inverse = 1.0 / p.z;
        (
            projection.fx * p.x * inverse + projection.cx,
            projection.fy * p.y * inverse + projection.cy,
            inverse,
        )
    });
    let [(ax, ay, az), (mut bx, mut by, mut bz), (mut cx, mut cy, mut cz)] = screen;
    let mut area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    if area < 0.0 {
        std::mem::swap(&mut bx, &mut cx);
        std::mem::swap(&mut by, &mut cy);
        std::mem::swap(&mut bz, &mut cz);
        area = -area;
    }
    let clip = target.clip;
    let u_min = ax.min(bx).min(cx).ceil().max(clip.u0 as f32);
    let u_max = ax.max(bx).max(cx).floor().min(clip.u1 as f32 - 1.0);
    let v_min = ay.min(by).min(cy).ceil().max(clip.v0 as f32);
    let v_max = ay.max(by).max(cy).floor().min(clip.v1 as f32 - 1.0);
    if u_min > u_max || v_min > v_max {
        return;
    }
    let inverse_area = 1.0 / area;
    // Edge functions: weight of a is the signed area of (b, c, p), and so on; each grows by a
    // constant step per column and per row.
    let edge = |x0: f32, y0: f32, x1: f32, y1: f32, px: f32, py: f32| {
        (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)
    };
    let (u0, v0) = (u_min as usize, v_min as usize);
    let (u1, v1) = (u_max as usize, v_max as usize);
    let (px, py) = (u_min, v_min);
    let mut row_a = edge(bx, by, cx, cy, px, py);
    let mut row_b = edge(cx, cy, ax, ay, px, py);
    let mut row_c = edge(ax, ay, bx, by, px, py);
    let (step_a_u, step_a_v) = (-(cy - by), cx - bx);
    let (step_b_u, step_b_v) = (-(ay - cy), ax - cx);
    let (step_c_u, step_c_v) = (-(by - ay), bx - ax);
    let (far_inverse, width) = (1.0 / projection.far, target.width);
    for v in v0..=v1 {
        let (mut wa, mut wb, mut wc) = (row_a, row_b, row_c);
        let row = &mut target.depth[v * width..(v + 1) * width];
        for cell in &mut row[u0..=u1] {
            if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
                let inverse_depth = (wa * az + wb * bz + wc * cz) * inverse_area;
                if inverse_depth > far_inverse {
                    let depth = 1.0 / inverse_depth;
                    if *cell == 0.0 || depth < *cell {
                        *cell = depth;
                    }
                }
            }
            wa += step_a_u;
            wb += step_b_u;
            wc += step_c_u;
        }
        row_a += step_a_v;
        row_b += step_b_v;
        row_c += step_c_v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `side` × `side` depth buffer with a mesh drawn into it at the identity pose.
    fn draw_square_image(
        side: usize,
        projection: &Projection,
        vertices: &[Point3<f32>],
        triangles: &[[u32; 3]],
    ) -> Vec<f32> {
        let mut depth = vec![0.0; side * side];
        let mut target = Target {
            depth: &mut depth,
            width: side,
            clip: PixelRect::full(side as u32, side as u32),
        };
        draw_mesh(
            &mut target,
            projection,
            &Isometry3::identity(),
            vertices,
            triangles,
            &mut Vec::new(),
        );
        depth
    }

    #[test]
    fn a_fronto_parallel_square_fills_its_pixels_at_its_depth() {
        let projection = Projection {
            fx: 100.0,
            fy: 100.0,
            cx: 9.5,
            cy: 9.5,
            near: 0.1,
            far: 10.0,
        };
        // A square 1 m across at 2 m: 50 px across, larger than the 20 px image.
        let vertices = [
            Point3::new(-0.5, -0.5, 2.0),
            Point3::new(0.5, -0.5, 2.0),
            Point3::new(0.5, 0.5, 2.0),
            Point3::new(-0.5, 0.5, 2.0),
        ];
        // Wound so the normal faces the camera (−z).
        let triangles = [[0, 2, 1], [0, 3, 2]];
        let depth = draw_square_image(20, &projection, &vertices, &triangles);
        assert!(depth.iter().all(|d| (d - 2.0).abs() < 1e-6), "{depth:?}");
        // Seen from behind, it is culled.
        let depth = draw_square_image(20, &projection, &vertices, &[[0, 1, 2], [0, 2, 3]]);
        assert!(depth.iter().all(|d| *d == 0.0));
    }

    #[test]
    fn a_triangle_crossing_the_near_plane_is_clipped() {
        let projection = Projection {
            fx: 10.0,
            fy: 10.0,
            cx: 4.5,
            cy: 4.5,
            near: 1.0,
            far: 10.0,
        };
        // A floor-like quad from z = 0.5 (behind the near plane) to z = 3.
        let vertices = [
            Point3::new(-1.0, 0.5, 0.5),
            Point3::new(1.0, 0.5, 0.5),
            Point3::new(1.0, 0.5, 3.0),
            Point3::new(-1.0, 0.5, 3.0),
        ];
        let depth = draw_square_image(
            10,
            &projection,
            &vertices,
            &[[0, 1, 2], [0, 2, 3], [0, 2, 1], [0, 3, 2]],
        );
        let drawn: Vec<f32> = depth.iter().copied().filter(|d| *d > 0.0).collect();
        assert!(!drawn.is_empty());
        assert!(
            drawn.iter().all(|d| *d >= 1.0 - 1e-5 && *d <= 3.0 + 1e-5),
            "{drawn:?}"
        );
    }
}
