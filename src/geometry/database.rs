//! The geometry database: a TOML file of named shapes (format in ARCHITECTURE.md and at the top
//! of `domains/tabletop.geometry.toml`).

use super::{Geometry, MeshError, TriangleMesh};
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The tabletop domain's own database, compiled in so `apf` works from any directory.
pub const BUNDLED_GEOMETRY: &str = include_str!("../../domains/tabletop.geometry.toml");

/// Mesh files the bundled database refers to, by their path relative to it.
const BUNDLED_MESHES: &[(&str, &str)] = &[(
    "meshes/can.obj",
    include_str!("../../domains/meshes/can.obj"),
)];

/// Why a geometry database could not be read.
#[derive(Debug, thiserror::Error)]
pub enum GeometryError {
    /// The file could not be read.
    #[error("cannot read geometry database {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The TOML is malformed or an entry has unknown, missing or mistyped keys.
    #[error("geometry database {path}: {message}")]
    Toml {
        /// The file.
        path: String,
        /// The TOML parser's message, with line and column.
        message: String,
    },
    /// An entry's values make no shape.
    #[error("geometry database {path}, entry `{name}`: {reason}")]
    Entry {
        /// The file.
        path: String,
        /// The entry.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A mesh entry's OBJ file could not be used.
    #[error("geometry database {path}, entry `{name}`: {source}")]
    Mesh {
        /// The file.
        path: String,
        /// The entry.
        name: String,
        /// What went wrong with the mesh.
        #[source]
        source: MeshError,
    },
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
enum Entry {
    Box {
        size: [f64; 3],
        description: Option<String>,
    },
    Container {
        size: [f64; 3],
        wall: f64,
        floor: Option<f64>,
        description: Option<String>,
    },
    Mesh {
        path: PathBuf,
        scale: Option<f64>,
        description: Option<String>,
    },
}

/// The known geometries by name.
///
/// ```
/// let database = apf::geometry::GeometryDb::bundled();
/// let block = database.get("block-6cm").expect("the bundled database has blocks");
/// assert_eq!(block.size.z, 0.06);
/// ```
#[derive(Clone, Debug)]
pub struct GeometryDb {
    geometries: BTreeMap<String, Geometry>,
}

impl GeometryDb {
    /// The database bundled with apf (`domains/tabletop.geometry.toml`).
    pub fn bundled() -> GeometryDb {
        // A unit test holds the bundled file to parsing, so this cannot fail at run time.
        GeometryDb::parse(
            BUNDLED_GEOMETRY,
            "tabletop.geometry.toml",
            &MeshSource::Bundled,
        )
        .unwrap_or_else(|error| panic!("the bundled geometry database is broken: {error}"))
    }

    /// Reads a database file; mesh paths are relative to the file's folder.
    pub fn load(path: &Path) -> Result<GeometryDb, GeometryError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| GeometryError::Io {
            path: shown.clone(),
            source,
        })?;
        let folder = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        GeometryDb::parse(&text, &shown, &MeshSource::Folder(folder))
    }

    /// Parses database text; `shown` names it in errors, mesh paths are relative to `folder`.
    pub fn from_toml(text: &str, shown: &str, folder: &Path) -> Result<GeometryDb, GeometryError> {
        GeometryDb::parse(text, shown, &MeshSource::Folder(folder.to_path_buf()))
    }

    fn parse(text: &str, shown: &str, meshes: &MeshSource) -> Result<GeometryDb, GeometryError> {
        let entries: BTreeMap<String, Entry> =
            toml::from_str(text).map_err(|error| GeometryError::Toml {
                path: shown.to_string(),
                message: error.to_string().trim_end().to_string(),
            })?;
        let mut geometries = BTreeMap::new();
        for (name, entry) in entries {
            let fail = |reason: String| GeometryError::Entry {
                path: shown.to_string(),
                name: name.clone(),
                reason,
            };
            if !is_pddl_name(&name) {
                return Err(fail(
                    "a name must be a lower-case PDDL name (a letter, then letters, digits, `-` or `_`)"
                        .into(),
                ));
            }
            let geometry = match entry {
                Entry::Box { size, description } => {
                    let size = positive_size(size).map_err(fail)?;
                    Geometry {
                        description,
                        ..Geometry::cuboid(&name, size)
                    }
                }
                Entry::Container {
                    size,
                    wall,
                    floor,
                    description,
                } => {
                    let size = positive_size(size).map_err(fail)?;
                    let floor = floor.unwrap_or(wall);
                    if !(wall > 0.0 && 2.0 * wall < size.x.min(size.y)) {
                        return Err(fail(format!(
                            "`wall = {wall}` must be positive and leave room inside ({} m across)",
                            size.x.min(size.y)
                        )));
                    }
                    if !(floor > 0.0 && floor < size.z) {
                        return Err(fail(format!(
                            "`floor = {floor}` must be positive and below the height {}",
                            size.z
                        )));
                    }
                    Geometry {
                        description,
                        ..Geometry::container(&name, size, wall, floor)
                    }
                }
                Entry::Mesh {
                    path,
                    scale,
                    description,
                } => {
                    let scale = scale.unwrap_or(1.0);
                    if !(scale.is_finite() && scale > 0.0) {
                        return Err(fail(format!("`scale = {scale}` must be positive")));
                    }
                    let mesh = meshes
                        .load(&path, scale)
                        .map_err(|source| GeometryError::Mesh {
                            path: shown.to_string(),
                            name: name.clone(),
                            source,
                        })?;
                    let mesh = within_budget(mesh).map_err(fail)?;
                    let geometry = Geometry::mesh(&name, mesh)
                        .ok_or_else(|| fail("the mesh is flat: it encloses no volume".into()))?;
                    Geometry {
                        description,
                        ..geometry
                    }
                }
            };
            geometries.insert(name, geometry);
        }
        Ok(GeometryDb { geometries })
    }

    /// A database with no geometry, to fill with [`GeometryDb::insert`].
    pub fn empty() -> GeometryDb {
        GeometryDb {
            geometries: BTreeMap::new(),
        }
    }

    /// The geometry called `name`.
    pub fn get(&self, name: &str) -> Option<&Geometry> {
        self.geometries.get(name)
    }

    /// Every geometry, by name.
    pub fn iter(&self) -> impl Iterator<Item = &Geometry> {
        self.geometries.values()
    }

    /// The names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.geometries.keys().map(String::as_str)
    }

    /// Adds or replaces a geometry.
    pub fn insert(&mut self, geometry: Geometry) {
        self.geometries.insert(geometry.name.clone(), geometry);
    }
}

enum MeshSource {
    Bundled,
    Folder(PathBuf),
}

impl MeshSource {
    fn load(&self, path: &Path, scale: f64) -> Result<TriangleMesh, MeshError> {
        match self {
            MeshSource::Folder(folder) => TriangleMesh::from_obj(&folder.join(path), scale),
            MeshSource::Bundled => {
                let shown = path.display().to_string();
                let text = BUNDLED_MESHES
                    .iter()
                    .find(|(name, _)| Path::new(name) == path)
                    .map(|(_, text)| *text)
                    .ok_or(MeshError::Obj {
                        path: shown.clone(),
                        source: tobj::LoadError::OpenFileFailed,
                    })?;
                TriangleMesh::from_obj_reader(&mut text.as_bytes(), &shown, scale)
            }
        }
    }
}

/// Meshes finer than this are simplified on loading: the particle filter renders every
/// hypothesis, each triangle of each object, hundreds of times per estimate, and a million-triangle
/// scan made one estimate take minutes, where the depth camera sees no detail below millimetres.
pub const SIMPLIFY_ABOVE_TRIANGLES: usize = 5_000;
/// The cell of that simplification: vertices 2 mm apart merge (each moves at most 3.5 mm, less
/// than a pixel of the Kinect at a metre).
pub const SIMPLIFY_CELL: f64 = 0.002;
/// The most triangles a mesh may keep after simplification; beyond, the entry is refused.
pub const MAX_MESH_TRIANGLES: usize = 50_000;

/// The mesh, simplified when it is finer than the renderer can use; refused when even then too
/// large to render hundreds of times.
fn within_budget(mesh: TriangleMesh) -> Result<TriangleMesh, String> {
    if mesh.triangles.len() <= SIMPLIFY_ABOVE_TRIANGLES {
        return Ok(mesh);
    }
    let original = mesh.triangles.len();
    let simplified = mesh.simplified(SIMPLIFY_CELL);
    if simplified.triangles.len() > MAX_MESH_TRIANGLES {
        return Err(format!(
            "the mesh has {original} triangles, still {} after merging vertices 2 mm apart; at most \
             {MAX_MESH_TRIANGLES} can be rendered for every hypothesis (simplify the mesh)",
            simplified.triangles.len()
        ));
    }
    Ok(simplified)
}

fn positive_size(size: [f64; 3]) -> Result<Vector3<f64>, String> {
    if size.iter().all(|s| s.is_finite() && *s > 0.0) {
        Ok(Vector3::from(size))
    } else {
        Err(format!(
            "`size = {size:?}` must be three positive lengths in metres"
        ))
    }
}

fn is_pddl_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_database_has_the_papers_objects() {
        let database = GeometryDb::bundled();
        for name in [
            "table-top",
            "block-6cm",
            "colgate-box",
            "bowl-16cm",
            "tray-30cm",
            "can-330ml",
        ] {
            assert!(database.get(name).is_some(), "missing {name}");
        }
        let can = database.get("can-330ml").expect("can");
        let top = can.top.expect("a can's lid is flat");
        assert!((top.z - 0.122).abs() < 1e-6);
        assert!(top.area.half.x > 0.02 && top.area.half.x <= 0.033 + 1e-9);
        let colgate = database.get("colgate-box").expect("colgate");
        assert_eq!(colgate.size, Vector3::new(0.19, 0.045, 0.04));
    }

    #[test]
    fn fine_meshes_are_simplified_and_huge_ones_refused() {
        // A sphere of 20,000 triangles: merged to about 6,000, still closed.
        let n = 100;
        let mut fine = TriangleMesh::default();
        for i in 0..=n {
            let theta = std::f64::consts::PI * i as f64 / n as f64;
            for j in 0..n {
                let phi = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
                fine.vertices.push(nalgebra::Point3::new(
                    0.03 * theta.sin() * phi.cos(),
                    0.03 * theta.sin() * phi.sin(),
                    0.03 * theta.cos(),
                ));
            }
        }
        for i in 0..n as u32 {
            for j in 0..n as u32 {
                let n = n as u32;
                let (a, b) = (i * n + j, i * n + (j + 1) % n);
                let (c, d) = ((i + 1) * n + j, (i + 1) * n + (j + 1) % n);
                fine.triangles.extend([[a, b, d], [a, d, c]]);
            }
        }
        let simplified = within_budget(fine).expect("simplified");
        assert!(
            simplified.triangles.len() < 10_000,
            "{}",
            simplified.triangles.len()
        );
        assert!(Geometry::mesh("sphere", simplified).is_some());
        // 60,000 triangles scattered over a metre: nothing merges, so it is refused.
        let mut scattered = TriangleMesh::default();
        for k in 0..180_000u32 {
            let x = f64::from(k % 60) * 0.017;
            let y = f64::from((k / 60) % 60) * 0.017;
            let z = f64::from(k / 3_600) * 0.017;
            scattered.vertices.push(nalgebra::Point3::new(x, y, z));
        }
        scattered.triangles = (0..60_000u32)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect();
        let error = within_budget(scattered).expect_err("too large");
        assert!(error.contains("60000 triangles"), "{error}");
    }

    #[test]
    fn bad_entries_say_what_is_wrong() {
        let cases = [
            (
                "[a]\nkind = \"box\"\nsize = [0.1, -0.1, 0.1]\n",
                "three positive lengths",
            ),
            (
                "[a]\nkind = \"box\"\nsize = [0.1, 0.1]\n",
                "expected an array of length 3",
            ),
            (
                "[a]\nkind = \"box\"\nsise = [0.1, 0.1, 0.1]\n",
                "unknown field `sise`",
            ),
            ("[a]\nkind = \"ball\"\n", "unknown variant `ball`"),
            (
                "[a]\nkind = \"container\"\nsize = [0.1, 0.1, 0.1]\nwall = 0.06\n",
                "leave room",
            ),
            (
                "[Big]\nkind = \"box\"\nsize = [0.1, 0.1, 0.1]\n",
                "lower-case PDDL name",
            ),
            (
                "[a]\nkind = \"mesh\"\npath = \"missing.obj\"\n",
                "missing.obj",
            ),
            ("[a\n", "geometry database test.toml"),
        ];
        for (text, expected) in cases {
            let error = GeometryDb::from_toml(text, "test.toml", Path::new("/nonexistent"))
                .expect_err(text)
                .to_string();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
    }
}
