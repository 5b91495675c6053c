//! Rendering scenes: the static background (the table) drawn once, and each hypothesis's
//! objects drawn over it only within their region of interest, into a reusable workspace.

use super::rasterizer::{draw_mesh, PixelRect, Projection, Target};
use crate::geometry::GeometryDb;
use crate::scene::{NodeKind, SceneGraph};
use crate::sensor::{Camera, DepthImage};
use nalgebra::{Isometry3, Point3};
use std::collections::BTreeMap;

/// One geometry's triangles in single precision, with its bounding-box corners for regions
/// of interest.
#[derive(Clone, Debug)]
struct RenderMesh {
    vertices: Vec<Point3<f32>>,
    triangles: Vec<[u32; 3]>,
    corners: [Point3<f32>; 8],
}

/// An object to draw: which mesh, and where (object → world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    /// The mesh, as [`Renderer::mesh_id`] names it.
    pub mesh: MeshId,
    /// Object frame → world frame.
    pub pose: Isometry3<f32>,
}

/// A renderer's handle on one geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshId(usize);

/// What the renderer needs per thread: the depth buffer (equal to the background outside its
/// last region of interest) and scratch space. Reused from render to render.
#[derive(Clone, Debug)]
pub struct Workspace {
    depth: DepthImage,
    roi: PixelRect,
    scratch: Vec<Point3<f32>>,
}

impl Workspace {
    /// A copy of this rendering to draw more objects over ([`Renderer::render_over`]).
    pub fn layer(&self) -> Workspace {
        Workspace {
            roi: PixelRect::default(),
            ..self.clone()
        }
    }

    /// The rendered image (background outside [`Workspace::roi`]).
    pub fn depth(&self) -> &DepthImage {
        &self.depth
    }

    /// Where the last render may differ from the background.
    pub fn roi(&self) -> PixelRect {
        self.roi
    }
}

/// A depth renderer for one camera and geometry database.
///
/// ```
/// use apf::{geometry::GeometryDb, render::Renderer, sensor::Camera, scene::{Pose2, Relation, SceneGraph}};
/// let database = GeometryDb::bundled();
/// let renderer = Renderer::new(Camera::kinect_pr2().downsampled(4), &database, "table-top")?;
/// let mut scene = SceneGraph::new("table", "table-top");
/// let table = scene.table();
/// scene.add_object("block1", "block-6cm", table, Relation::On, Pose2::default())?;
/// let image = renderer.render_scene(&scene, &database);
/// // The block's top is nearer the camera than the table behind it.
/// let (centre, background) = (image.get(80, 58).unwrap(), renderer.background().get(80, 58).unwrap());
/// assert!(centre < background);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct Renderer {
    camera: Camera,
    camera_from_world: Isometry3<f32>,
    projection: Projection,
    meshes: Vec<RenderMesh>,
    by_name: BTreeMap<String, MeshId>,
    background: DepthImage,
}

/// Why a renderer could not be built.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The table's geometry is not in the database.
    #[error("the table geometry `{0}` is not in the geometry database")]
    UnknownTable(String),
}

/// Nothing nearer the camera than this is drawn, metres.
pub const NEAR: f32 = 0.05;
/// Nothing farther than this is drawn, metres.
pub const FAR: f32 = 20.0;

impl Renderer {
    /// A renderer for `camera`, with every geometry of `database` and the table (geometry
    /// `table`) pre-rendered as the background.
    pub fn new(
        camera: Camera,
        database: &GeometryDb,
        table: &str,
    ) -> Result<Renderer, RenderError> {
        let table_geometry = database
            .get(table)
            .ok_or_else(|| RenderError::UnknownTable(table.to_string()))?;
        let i = camera.intrinsics;
        let mut meshes = Vec::new();
        let mut by_name = BTreeMap::new();
        for geometry in database.iter() {
            let (low, high) = geometry.mesh.bounds();
            let corners = std::array::from_fn(|k| {
                Point3::new(
                    if k & 1 == 0 { low.x } else { high.x } as f32,
                    if k & 2 == 0 { low.y } else { high.y } as f32,
                    if k & 4 == 0 { low.z } else { high.z } as f32,
                )
            });
            by_name.insert(geometry.name.clone(), MeshId(meshes.len()));
            meshes.push(RenderMesh {
                vertices: geometry
                    .mesh
                    .vertices
                    .iter()
                    .map(|v| v.cast::<f32>())
                    .collect(),
                triangles: geometry.mesh.triangles.clone(),
                corners,
            });
        }
        let mut renderer = Renderer {
            camera,
            camera_from_world: camera.pose.inverse().cast::<f32>(),
            projection: Projection {
                fx: i.fx as f32,
                fy: i.fy as f32,
                cx: i.cx as f32,
                cy: i.cy as f32,
                near: NEAR,
                far: FAR,
            },
            meshes,
            by_name,
            background: DepthImage::invalid(i.width, i.height),
        };
        let table_pose = Isometry3::translation(0.0, 0.0, -table_geometry.size.z as f32);
        let table_mesh = renderer.by_name[table];
        let mut background = DepthImage::invalid(i.width, i.height);
        renderer.draw(
            &mut background,
            PixelRect::full(i.width, i.height),
            &Placed {
                mesh: table_mesh,
                pose: table_pose,
            },
            &mut Vec::new(),
        );
        renderer.background = background;
        Ok(renderer)
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The table alone, as the camera sees it.
    pub fn background(&self) -> &DepthImage {
        &self.background
    }

    /// This renderer with `background` (same size) in place of the table alone: what a local
    /// re-estimate draws its moving objects over, the objects it holds fixed drawn in.
    pub fn with_background(&self, background: DepthImage) -> Renderer {
        Renderer {
            background,
            ..self.clone()
        }
    }

    /// The mesh of a geometry.
    pub fn mesh_id(&self, geometry: &str) -> Option<MeshId> {
        self.by_name.get(geometry).copied()
    }

    /// A workspace for this renderer's images.
    pub fn workspace(&self) -> Workspace {
        Workspace {
            depth: self.background.clone(),
            roi: PixelRect::default(),
            scratch: Vec::with_capacity(64),
        }
    }

    /// The objects of a scene standing on the table, placed in the world (held objects hang
    /// from the hand, off the table, and are not drawn; unknown geometries are skipped).
    pub fn placements(&self, scene: &SceneGraph, database: &GeometryDb) -> Vec<Placed> {
        scene
            .objects()
            .filter(|id| !scene.is_held(*id))
            .filter_map(|id| {
                let NodeKind::Object { geometry, .. } = &scene.node(id).kind else {
                    return None;
                };
                Some(Placed {
                    mesh: self.mesh_id(geometry)?,
                    pose: scene.world_pose(id, database)?.cast::<f32>(),
                })
            })
            .collect()
    }

    /// The pixels the objects can cover: the union of their bounding boxes' projections, one
    /// pixel wider; the whole image when a box reaches behind the near plane.
    pub fn region_of_interest(&self, objects: &[Placed]) -> PixelRect {
        let (width, height) = (self.camera.intrinsics.width, self.camera.intrinsics.height);
        let mut roi = PixelRect::default();
        for object in objects {
            let camera_from_object = self.camera_from_world * object.pose;
            let (mut u_lo, mut v_lo, mut u_hi, mut v_hi) = (
                f32::INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::NEG_INFINITY,
            );
            for corner in &self.meshes[object.mesh.0].corners {
                let p = camera_from_object * corner;
                if p.z < self.projection.near {
                    return PixelRect::full(width, height);
                }
                let u = self.projection.fx * p.x / p.z + self.projection.cx;
                let v = self.projection.fy * p.y / p.z + self.projection.cy;
                u_lo = u_lo.min(u);
                u_hi = u_hi.max(u);
                v_lo = v_lo.min(v);
                v_hi = v_hi.max(v);
            }
            let clamp = |x: f32, limit: u32| x.clamp(0.0, limit as f32) as u32;
            let rect = PixelRect {
                u0: clamp(u_lo.floor() - 1.0, width),
                v0: clamp(v_lo.floor() - 1.0, height),
                u1: clamp(u_hi.ceil() + 2.0, width),
                v1: clamp(v_hi.ceil() + 2.0, height),
            };
            roi = roi.union(&rect);
        }
        roi
    }

    /// Renders objects over the background into `workspace`: restores the previous region of
    /// interest, then draws only within the new one. Allocates nothing once the workspace's
    /// scratch has grown to the largest mesh.
    pub fn render(&self, objects: &[Placed], workspace: &mut Workspace) {
        self.draw_over(&self.background, objects, workspace);
    }

    /// Renders `objects` over the scene already drawn in `base` (its objects stay where they
    /// are): `workspace` must start as a copy of `base`; the region the previous call drew is
    /// restored from `base`, and the new region of interest is only `objects`'. Pixel for
    /// pixel, the image is the one [`Renderer::render`] draws of `base`'s objects and
    /// `objects` together, at the cost of drawing `objects` alone.
    pub fn render_over(&self, base: &Workspace, objects: &[Placed], workspace: &mut Workspace) {
        self.draw_over(&base.depth, objects, workspace);
    }

    /// Restores the region `workspace` last drew from `under`, then draws `objects` within
    /// their own region of interest.
    fn draw_over(&self, under: &DepthImage, objects: &[Placed], workspace: &mut Workspace) {
        let width = self.camera.intrinsics.width as usize;
        let old = workspace.roi;
        if !old.is_empty() {
            let (from, depth) = (under.data(), workspace.depth.data_mut());
            for v in old.v0 as usize..old.v1 as usize {
                let span = v * width + old.u0 as usize..v * width + old.u1 as usize;
                depth[span.clone()].copy_from_slice(&from[span]);
            }
        }
        let roi = self.region_of_interest(objects);
        workspace.roi = roi;
        if roi.is_empty() {
            return;
        }
        let Workspace { depth, scratch, .. } = workspace;
        for object in objects {
            self.draw(depth, roi, object, scratch);
        }
    }

    fn draw(
        &self,
        image: &mut DepthImage,
        clip: PixelRect,
        object: &Placed,
        scratch: &mut Vec<Point3<f32>>,
    ) {
        let width = image.width() as usize;
        let mesh = &self.meshes[object.mesh.0];
        let mut target = Target {
            depth: image.data_mut(),
            width,
            clip,
        };
        draw_mesh(
            &mut target,
            &self.projection,
            &(self.camera_from_world * object.pose),
            &mesh.vertices,
            &mesh.triangles,
            scratch,
        );
    }

    /// The whole depth image of a scene (held objects not drawn).
    pub fn render_scene(&self, scene: &SceneGraph, database: &GeometryDb) -> DepthImage {
        let mut workspace = self.workspace();
        self.render(&self.placements(scene, database), &mut workspace);
        workspace.depth
    }
}
