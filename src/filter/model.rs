//! What the filter holds fixed: the known objects and their geometry, the renderer for the
//! working resolution, and the configuration.

use super::hypotheses::{KnownObject, Parent, Structure};
use super::likelihood::LikelihoodModel;
use crate::geometry::{collision, Geometry, GeometryDb, Rect2, SupportSurface};
use crate::render::{MeshId, Placed, Renderer, Workspace};
use crate::scene::placement::{rest_on, support_frame};
use crate::scene::{Pose2, ValidityOptions};
use crate::sensor::Camera;
use nalgebra::{Isometry3, Point2, Point3, Vector2};
use std::sync::Arc;

/// How particles start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Initialization {
    /// Uniform over the visible table and each parent's support surface (the paper's).
    Uniform,
    /// From the observed points above the table plane: each object starts under a reading at
    /// the height its top would have.
    DataDriven,
}

/// When the estimate counts as converged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// The MAP graph class's posterior mass at least this.
    pub map_mass: f64,
    /// Every object's position spread (standard deviation, metres) at most this.
    pub pose_std: f64,
}

/// The filter's settings; [`Default`] is the paper's (100 particles per graph, constant
/// orientation) with a data-driven start.
#[derive(Clone, Debug)]
pub struct FilterConfig {
    /// Particles per graph hypothesis: each graph's during burn-in; after it the posterior
    /// shares out this times the number of graphs (sampled graphs hold this at most).
    pub particles_per_graph: usize,
    /// The share of a graph's particles it keeps however unlikely it gets, so alternatives
    /// survive.
    pub floor_fraction: f64,
    /// Iterations at most.
    pub max_iterations: usize,
    /// How particles start.
    pub initialization: Initialization,
    /// Diffusion's standard deviation at the first iteration, metres.
    pub diffusion_start: f64,
    /// Diffusion never falls below this, metres.
    pub diffusion_min: f64,
    /// Diffusion shrinks by this factor each iteration.
    pub diffusion_decay: f64,
    /// The share of each graph's particles drawn afresh from the initialization at the first
    /// iteration, shrinking by `injection_decay` each iteration (none below 2%): it lets a
    /// graph's cloud escape a wrong local optimum, as sensor resetting does in localization.
    pub injection: f64,
    /// The injected share shrinks by this factor each iteration.
    pub injection_decay: f64,
    /// Log-likelihoods are divided by this, for the weights within a graph and for the graph
    /// posterior: the per-pixel model treats pixels as independent, but what the model gets
    /// wrong (mesh detail, pose steps, the median of downsampling) is spatially correlated.
    /// `None` (the default) measures it each iteration as the number of pixels that carry one
    /// independent pixel's evidence, from the autocorrelation of the best hypothesis's residual
    /// ([`super::Likelihood::correlation_factor`]); `Some(t)` fixes it.
    pub temperature: Option<f64>,
    /// Whether yaw is estimated (the default) for every object whose geometry changes with it
    /// ([`crate::geometry::Geometry::yaw_period`]); `false` keeps every yaw 0, as in the paper.
    pub estimate_yaw: bool,
    /// Past this many labelled graphs, graphs are sampled by MCMC instead of enumerated.
    pub enumeration_budget: usize,
    /// How many graph hypotheses MCMC keeps alive.
    pub sampled_graphs: usize,
    /// When to stop.
    pub convergence: Convergence,
    /// The measurement model.
    pub likelihood: LikelihoodModel,
    /// Working resolution: the camera's divided by this.
    pub downsample: u32,
    /// What a valid sample is.
    pub validity: ValidityOptions,
    /// The random seed.
    pub seed: u64,
    /// Wall-clock seconds a run may take (`None`: no limit). Past it the run stops iterating
    /// and searching and reports what it has: the estimate is then not converged, and
    /// [`super::Estimate::out_of_time`] says why. Setting up a belief (its first measurement)
    /// is not interrupted.
    pub time_limit: Option<f64>,
}

impl Default for FilterConfig {
    fn default() -> FilterConfig {
        FilterConfig {
            particles_per_graph: 100,
            floor_fraction: 0.1,
            max_iterations: 30,
            initialization: Initialization::DataDriven,
            diffusion_start: 0.01,
            diffusion_min: 0.001,
            diffusion_decay: 0.7,
            injection: 0.25,
            injection_decay: 0.7,
            temperature: None,
            estimate_yaw: true,
            enumeration_budget: 20_000,
            sampled_graphs: 32,
            convergence: Convergence {
                map_mass: 0.9,
                pose_std: 0.005,
            },
            likelihood: LikelihoodModel::robust(),
            downsample: 4,
            validity: ValidityOptions::default(),
            seed: 0,
            time_limit: None,
        }
    }
}

/// The known world: objects, their geometry and meshes, the table, the renderer.
#[derive(Clone, Debug)]
pub struct Model {
    /// The known objects, in index order.
    pub objects: Vec<KnownObject>,
    /// The robots (hands).
    pub robots: Vec<String>,
    /// Each object's geometry.
    pub geometries: Vec<Geometry>,
    /// Each object's mesh in the renderer.
    pub meshes: Vec<MeshId>,
    /// The table's geometry name.
    pub table_geometry: String,
    /// The table top (world frame, z = 0).
    pub table: Rect2,
    /// The working-resolution renderer.
    pub renderer: Renderer,
    /// The validity tolerances.
    pub validity: ValidityOptions,
    /// Where the objects may be seen: per pixel of the working image, whether an object's
    /// top may project there (a group's mask, [`super::groups`]); everywhere when `None`.
    pub region: Option<Arc<Vec<bool>>>,
    /// Objects held fixed around the modelled ones ([`Model::around`]), with their world
    /// poses: drawn in the renderer's background, obstacles to the modelled objects.
    pub fixed: Vec<(Geometry, Isometry3<f64>)>,
}

/// Why the filter could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// An object's geometry is not in the database.
    #[error("`{object}` has geometry `{geometry}`, which is not in the geometry database")]
    UnknownGeometry {
        /// The object.
        object: String,
        /// The geometry.
        geometry: String,
    },
    /// The table's geometry is not in the database.
    #[error("the table geometry `{0}` is not in the geometry database")]
    UnknownTable(String),
    /// A held object's robot is not known.
    #[error("`{object}` is held by `{robot}`, which is not one of the robots")]
    UnknownRobot {
        /// The object.
        object: String,
        /// The robot.
        robot: String,
    },
    /// No objects.
    #[error("no objects to estimate: name the objects on the table")]
    NoObjects,
    /// Two objects share a name.
    #[error("`{0}` is named twice")]
    DuplicateObject(String),
}

/// A pixel's rendered depth changes by at least this much (metres) where an object drawn
/// into a scene shows.
pub(super) const SHOWN_DEPTH: f32 = 0.001;

impl Model {
    /// The model of `objects` on table geometry `table` for a renderer at working resolution.
    pub fn new(
        objects: Vec<KnownObject>,
        robots: Vec<String>,
        database: &GeometryDb,
        table: &str,
        renderer: Renderer,
        validity: ValidityOptions,
    ) -> Result<Model, ModelError> {
        if objects.is_empty() {
            return Err(ModelError::NoObjects);
        }
        let table_geometry = database
            .get(table)
            .ok_or_else(|| ModelError::UnknownTable(table.to_string()))?;
        let mut geometries = Vec::new();
        let mut meshes = Vec::new();
        for (index, object) in objects.iter().enumerate() {
            if objects[..index].iter().any(|o| o.name == object.name) {
                return Err(ModelError::DuplicateObject(object.name.clone()));
            }
            let unknown = || ModelError::UnknownGeometry {
                object: object.name.clone(),
                geometry: object.geometry.clone(),
            };
            let geometry = database.get(&object.geometry).ok_or_else(unknown)?;
            geometries.push(geometry.clone());
            meshes.push(renderer.mesh_id(&object.geometry).ok_or_else(unknown)?);
            if let Some(robot) = &object.held_by {
                if !robots.contains(robot) {
                    return Err(ModelError::UnknownRobot {
                        object: object.name.clone(),
                        robot: robot.clone(),
                    });
                }
            }
        }
        Ok(Model {
            objects,
            robots,
            geometries,
            meshes,
            table_geometry: table.to_string(),
            // A fitted table's top need not be centred at the origin.
            table: table_geometry.top.map_or_else(
                || Rect2::new(Point2::origin(), table_geometry.size.xy() / 2.0),
                |top| top.area,
            ),
            renderer,
            validity,
            region: None,
            fixed: Vec::new(),
        })
    }

    /// The model of some of the objects (`members`, by index), seen only within `region`.
    /// Held objects' robots stay; objects that rest on one outside `members` do not exist here.
    pub fn restricted(&self, members: &[usize], region: Arc<Vec<bool>>) -> Model {
        Model {
            objects: members.iter().map(|i| self.objects[*i].clone()).collect(),
            robots: self.robots.clone(),
            geometries: members
                .iter()
                .map(|i| self.geometries[*i].clone())
                .collect(),
            meshes: members.iter().map(|i| self.meshes[*i]).collect(),
            table_geometry: self.table_geometry.clone(),
            table: self.table,
            renderer: self.renderer.clone(),
            validity: self.validity,
            region: Some(region),
            fixed: self.fixed.clone(),
        }
    }

    /// The model of the `moving` objects with every other placed object of `world` held fixed
    /// where it stands: drawn into the renderer's background (so it hides and is hidden as
    /// it does in the image) and an obstacle the moving objects may not enter — what a local
    /// re-estimate ([`super::local`]) searches.
    pub fn around(&self, moving: &[usize], world: &[Option<Isometry3<f64>>]) -> Model {
        let held: Vec<Option<Isometry3<f64>>> = world
            .iter()
            .enumerate()
            .map(|(i, pose)| pose.filter(|_| !moving.contains(&i)))
            .collect();
        let mut fixed = self.fixed.clone();
        fixed.extend(
            held.iter()
                .enumerate()
                .filter_map(|(i, pose)| pose.map(|p| (self.geometries[i].clone(), p))),
        );
        let background = self.render_world(&held).depth().clone();
        Model {
            objects: moving.iter().map(|i| self.objects[*i].clone()).collect(),
            geometries: moving.iter().map(|i| self.geometries[*i].clone()).collect(),
            meshes: moving.iter().map(|i| self.meshes[*i]).collect(),
            renderer: self.renderer.with_background(background),
            fixed,
            ..self.clone()
        }
    }

    /// The model of `objects` for `camera` at `config`'s working resolution (the camera's
    /// divided by `config.downsample`), on table geometry `table`.
    pub fn working(
        objects: Vec<KnownObject>,
        robots: Vec<String>,
        database: &GeometryDb,
        table: &str,
        camera: &Camera,
        config: &FilterConfig,
    ) -> Result<Model, ModelError> {
        let renderer = Renderer::new(camera.downsampled(config.downsample), database, table)
            .map_err(|_| ModelError::UnknownTable(table.to_string()))?;
        Model::new(objects, robots, database, table, renderer, config.validity)
    }

    /// The surface object `i`'s children rest on for a parent link, in the parent's frame.
    pub fn support(&self, parent: Parent) -> Option<SupportSurface> {
        match parent {
            Parent::Table => Some(SupportSurface::rect(self.table, 0.0)),
            Parent::On(p) => self.geometries[p].top,
            Parent::In(p) => self.geometries[p].cavity,
            _ => None,
        }
    }

    /// The objects `structure` stands on a support (the table, a top, a floor), parents
    /// first: those whose poses mean something (absent and held objects have none).
    pub fn placed(&self, structure: &Structure) -> Vec<usize> {
        structure
            .order()
            .into_iter()
            .filter(|i| self.support(structure.parents[*i]).is_some())
            .collect()
    }

    /// The world pose of every object of a structure under `poses` (`None` for absent and
    /// held objects): the chain of support frames, as [`crate::scene::SceneGraph::world_pose`]
    /// computes it.
    pub fn world_poses(
        &self,
        structure: &Structure,
        poses: &[Pose2],
        out: &mut Vec<Option<Isometry3<f64>>>,
    ) {
        out.clear();
        out.resize(self.objects.len(), None);
        for i in structure.order() {
            out[i] = self.rest(structure.parents[i], &poses[i], out);
        }
    }

    /// The world pose of an object at `pose` on `parent`, whose world pose is among those
    /// placed so far (`None` when it is not, or the parent gives no support).
    pub fn rest(
        &self,
        parent: Parent,
        pose: &Pose2,
        world: &[Option<Isometry3<f64>>],
    ) -> Option<Isometry3<f64>> {
        Some(rest_on(
            &parent_world(parent, world)?,
            &self.support(parent)?,
            pose,
        ))
    }

    /// The support frame a parent link gives, from the world poses placed so far.
    pub fn support_frame(
        &self,
        parent: Parent,
        world: &[Option<Isometry3<f64>>],
    ) -> Option<Isometry3<f64>> {
        Some(support_frame(
            &parent_world(parent, world)?,
            &self.support(parent)?,
        ))
    }

    /// The placements the renderer draws for world poses.
    pub fn placements(&self, world: &[Option<Isometry3<f64>>], out: &mut Vec<Placed>) {
        out.clear();
        out.extend((0..world.len()).filter_map(|i| self.placement(i, world)));
    }

    /// The placements of objects `which` alone, at world poses `world`.
    pub fn placements_of(
        &self,
        which: &[usize],
        world: &[Option<Isometry3<f64>>],
        out: &mut Vec<Placed>,
    ) {
        out.clear();
        out.extend(which.iter().filter_map(|&i| self.placement(i, world)));
    }

    fn placement(&self, i: usize, world: &[Option<Isometry3<f64>>]) -> Option<Placed> {
        world[i].map(|pose| Placed {
            mesh: self.meshes[i],
            pose: pose.cast::<f32>(),
        })
    }

    /// Renders the objects at world poses `world` (absent where `None`) into a fresh workspace.
    pub fn render_world(&self, world: &[Option<Isometry3<f64>>]) -> Workspace {
        let mut placements = Vec::new();
        self.placements(world, &mut placements);
        let mut workspace = self.renderer.workspace();
        self.renderer.render(&placements, &mut workspace);
        workspace
    }

    /// Renders a structure with its objects at `poses` into a fresh workspace.
    pub fn render_poses(&self, structure: &Structure, poses: &[Pose2]) -> Workspace {
        let mut world = Vec::new();
        self.world_poses(structure, poses, &mut world);
        self.render_world(&world)
    }

    /// Per object of world poses `world`, the pixels its removal changes in their rendering
    /// (`None`: not placed): how much of it the camera sees.
    pub fn shown_pixels(&self, world: &[Option<Isometry3<f64>>]) -> Vec<Option<usize>> {
        let whole = self.render_world(world);
        (0..self.objects.len())
            .map(|i| {
                world[i]?;
                let mut without = world.to_vec();
                without[i] = None;
                let changed = self
                    .render_world(&without)
                    .depth()
                    .data()
                    .iter()
                    .zip(whole.depth().data())
                    .filter(|(a, b)| (*a - *b).abs() >= SHOWN_DEPTH)
                    .count();
                Some(changed)
            })
            .collect()
    }

    /// Whether a sample may be a scene at all: no two objects interpenetrate, and every placed
    /// object stands where the camera looks (the user named objects on the table it sees; an
    /// object out of the image would explain nothing and cost nothing).
    pub fn admissible(&self, world: &[Option<Isometry3<f64>>]) -> bool {
        self.in_view(world) && !self.collides(world)
    }

    /// Whether the centre of every placed object's top projects into the image (and into
    /// the model's region, if it has one).
    pub fn in_view(&self, world: &[Option<Isometry3<f64>>]) -> bool {
        world
            .iter()
            .enumerate()
            .all(|(i, pose)| pose.is_none_or(|pose| self.top_in_view(i, &pose)))
    }

    /// Whether object `i`, placed in `world`, may stand there as far as the others placed so
    /// far and the fixed ones go: its top in view and none of them in its way. Placing objects
    /// one at a time and asking this of each asks [`Model::admissible`] of the whole.
    pub fn may_stand(&self, i: usize, world: &[Option<Isometry3<f64>>]) -> bool {
        let Some(pose) = &world[i] else { return true };
        let geometry = &self.geometries[i];
        let others = world
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .filter_map(|(j, other)| other.as_ref().map(|p| (p, &self.geometries[j])));
        self.top_in_view(i, pose)
            && !others
                .chain(self.fixed.iter().map(|(g, p)| (p, g)))
                .any(|(other, shape)| self.interpenetrate(pose, geometry, other, shape))
    }

    /// Whether the centre of object `i`'s top at world pose `pose` projects into the image
    /// (and into the model's region, if it has one).
    fn top_in_view(&self, i: usize, pose: &Isometry3<f64>) -> bool {
        let camera = self.renderer.camera();
        let (width, height) = (
            camera.intrinsics.width as f64,
            camera.intrinsics.height as f64,
        );
        camera
            .project(&self.top_centre(i, pose))
            .is_some_and(|(u, v, _)| {
                let inside = u >= 0.0 && v >= 0.0 && u < width && v < height;
                inside
                    && self
                        .region
                        .as_ref()
                        .is_none_or(|mask| mask[v as usize * width as usize + u as usize])
            })
    }

    /// Whether two placed objects interpenetrate beyond the tolerance, or one enters an object
    /// held fixed ([`Model::fixed`]).
    pub fn collides(&self, world: &[Option<Isometry3<f64>>]) -> bool {
        world.iter().enumerate().any(|(a, pose_a)| {
            let Some(pose_a) = pose_a else { return false };
            let geometry = &self.geometries[a];
            let placed = world.iter().enumerate().skip(a + 1);
            placed
                .filter_map(|(b, pose_b)| pose_b.as_ref().map(|p| (p, &self.geometries[b])))
                .chain(self.fixed.iter().map(|(g, p)| (p, g)))
                .any(|(pose_b, other)| self.interpenetrate(pose_a, geometry, pose_b, other))
        })
    }

    /// Whether two placed geometries interpenetrate beyond the tolerance.
    fn interpenetrate(
        &self,
        pose_a: &Isometry3<f64>,
        a: &Geometry,
        pose_b: &Isometry3<f64>,
        b: &Geometry,
    ) -> bool {
        let reach = (a.size.norm() + b.size.norm()) / 2.0;
        (pose_a.translation.vector - pose_b.translation.vector).norm() <= reach
            && collision::penetrates(pose_a, a, pose_b, b, self.validity.penetration_tolerance)
    }

    /// Keeps a pose on its support: the centre over the parent's surface (objects on the
    /// table: the footprint on the table; in a container: the footprint inside its walls).
    pub fn clamp(&self, i: usize, parent: Parent, pose: &mut Pose2) {
        let Some(surface) = self.support(parent) else {
            return;
        };
        let margin = match parent {
            Parent::On(_) => Vector2::zeros(),
            _ => self.geometries[i].outline.rotated_half(pose.yaw),
        };
        // Support-frame coordinates are centred on the surface.
        let half = (surface.area.half - margin).map(|h| h.max(0.0));
        pose.x = pose.x.clamp(-half.x, half.x);
        pose.y = pose.y.clamp(-half.y, half.y);
    }

    /// The world point at the centre of object `i`'s top for a world pose.
    pub fn top_centre(&self, i: usize, world: &Isometry3<f64>) -> Point3<f64> {
        world * Point3::new(0.0, 0.0, self.geometries[i].size.z)
    }
}

/// The world frame of a parent: the table's is the world's own (its top at z = 0), an
/// object's is its placement so far, a hand or absence gives none.
fn parent_world(parent: Parent, world: &[Option<Isometry3<f64>>]) -> Option<Isometry3<f64>> {
    match parent {
        Parent::Table => Some(Isometry3::identity()),
        Parent::On(p) | Parent::In(p) => world[p],
        _ => None,
    }
}
