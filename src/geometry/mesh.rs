//! Triangle meshes: what the renderer draws and what the other derived shapes start from.

use nalgebra::{Isometry3, Point3, Vector3};
use std::path::Path;

/// An indexed triangle mesh in an object's frame (metres), faces wound counter-clockwise seen
/// from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// The vertices.
    pub vertices: Vec<Point3<f64>>,
    /// Each triangle as three indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Why an OBJ file could not be turned into a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read or parsed as OBJ.
    #[error("cannot read OBJ file {path}: {source}")]
    Obj {
        /// The file.
        path: String,
        /// What tobj reported.
        #[source]
        source: tobj::LoadError,
    },
    /// The file parsed but holds no triangle.
    #[error("OBJ file {path} holds no triangle")]
    Empty {
        /// The file.
        path: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("OBJ file {path} has a non-finite vertex coordinate")]
    NonFinite {
        /// The file.
        path: String,
    },
}

impl TriangleMesh {
    /// The closed surface of an axis-aligned box of full `size`, centred at `centre`.
    ///
    /// ```
    /// use apf::geometry::TriangleMesh;
    /// use nalgebra::{Point3, Vector3};
    /// let cube = TriangleMesh::cuboid(Point3::origin(), Vector3::new(1.0, 1.0, 1.0));
    /// assert_eq!((cube.vertices.len(), cube.triangles.len()), (8, 12));
    /// ```
    pub fn cuboid(centre: Point3<f64>, size: Vector3<f64>) -> TriangleMesh {
        let half = size / 2.0;
        let vertices = (0..8)
            .map(|corner| {
                let sign = |bit: u32| if corner & bit == 0 { -1.0 } else { 1.0 };
                centre + Vector3::new(sign(1) * half.x, sign(2) * half.y, sign(4) * half.z)
            })
            .collect();
        // Corner index bits: 1 = +x, 2 = +y, 4 = +z.
        let triangles = vec![
            [0, 2, 3],
            [0, 3, 1], // bottom (-z)
            [4, 5, 7],
            [4, 7, 6], // top (+z)
            [0, 1, 5],
            [0, 5, 4], // -y
            [2, 6, 7],
            [2, 7, 3], // +y
            [0, 4, 6],
            [0, 6, 2], // -x
            [1, 3, 7],
            [1, 7, 5], // +x
        ];
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// Reads every model of an OBJ file into one mesh (polygons triangulated), scaled.
    pub fn from_obj(path: &Path, scale: f64) -> Result<TriangleMesh, MeshError> {
        let shown = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|_| MeshError::Obj {
            path: shown.clone(),
            source: tobj::LoadError::OpenFileFailed,
        })?;
        TriangleMesh::from_obj_reader(&mut std::io::BufReader::new(file), &shown, scale)
    }

    /// Reads OBJ text (materials ignored) into one mesh, scaled; `shown` names it in errors.
    pub fn from_obj_reader(
        reader: &mut impl std::io::BufRead,
        shown: &str,
        scale: f64,
    ) -> Result<TriangleMesh, MeshError> {
        let options = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _materials) =
            tobj::load_obj_buf(reader, &options, |_| Ok((Vec::new(), Default::default())))
                .map_err(|source| MeshError::Obj {
                    path: shown.to_string(),
                    source,
                })?;
        let mut mesh = TriangleMesh::default();
        for model in models {
            let offset = mesh.vertices.len() as u32;
            for xyz in model.mesh.positions.chunks_exact(3) {
                let point = Point3::new(xyz[0] as f64, xyz[1] as f64, xyz[2] as f64) * scale;
                if !point.iter().all(|c| c.is_finite()) {
                    return Err(MeshError::NonFinite {
                        path: shown.to_string(),
                    });
                }
                mesh.vertices.push(point);
            }
            mesh.triangles.extend(
                model
                    .mesh
                    .indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
            );
        }
        if mesh.triangles.is_empty() {
            return Err(MeshError::Empty {
                path: shown.to_string(),
            });
        }
        Ok(mesh)
    }

    /// The mesh simplified by vertex clustering: vertices in the same `cell`-sized cube merge
    /// into their mean, and triangles that collapse or repeat are dropped. No vertex moves by
    /// more than the cube's diagonal; one pass, linear in the mesh.
    ///
    /// ```
    /// use apf::geometry::TriangleMesh;
    /// use nalgebra::{Point3, Vector3};
    /// let mut fine = TriangleMesh::cuboid(Point3::origin(), Vector3::new(0.1, 0.1, 0.1));
    /// // A second copy 0.1 mm away: it merges with the first.
    /// let mut copy = fine.clone();
    /// copy.translate(Vector3::new(1e-4, 0.0, 0.0));
    /// fine.append(&copy);
    /// assert_eq!(fine.simplified(0.002).triangles.len(), 12);
    /// ```
    pub fn simplified(&self, cell: f64) -> TriangleMesh {
        let mut cluster_of: std::collections::HashMap<[i64; 3], u32> = Default::default();
        let mut sums: Vec<(Vector3<f64>, f64)> = Vec::new();
        let remap: Vec<u32> = self
            .vertices
            .iter()
            .map(|v| {
                let key = [v.x, v.y, v.z].map(|c| (c / cell).floor() as i64);
                let id = *cluster_of.entry(key).or_insert_with(|| {
                    sums.push((Vector3::zeros(), 0.0));
                    (sums.len() - 1) as u32
                });
                sums[id as usize].0 += v.coords;
                sums[id as usize].1 += 1.0;
                id
            })
            .collect();
        let vertices = sums
            .into_iter()
            .map(|(sum, count)| Point3::from(sum / count))
            .collect();
        let mut seen = std::collections::HashSet::new();
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .filter(|&[a, b, c]| a != b && b != c && a != c)
            .filter(|t| {
                // The same face twice (in either winding's rotation) is drawn once.
                let mut key = *t;
                let first = (0..3).min_by_key(|&i| key[i]).unwrap_or(0);
                key.rotate_left(first);
                seen.insert(key)
            })
            .collect();
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// Appends another mesh.
    pub fn append(&mut self, other: &TriangleMesh) {
        let offset = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }

    /// Moves every vertex by `offset`.
    pub fn translate(&mut self, offset: Vector3<f64>) {
        for vertex in &mut self.vertices {
            *vertex += offset;
        }
    }

    /// The vertices of triangle `index`, placed by `pose`.
    pub fn triangle(&self, index: usize, pose: &Isometry3<f64>) -> [Point3<f64>; 3] {
        self.triangles[index].map(|v| pose * self.vertices[v as usize])
    }

    /// The smallest and largest coordinate along each axis.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut low = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut high = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for vertex in &self.vertices {
            low = low.inf(vertex);
            high = high.sup(vertex);
        }
        (low, high)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_faces_point_outwards() {
        let cube = TriangleMesh::cuboid(Point3::new(1.0, 2.0, 3.0), Vector3::new(2.0, 4.0, 6.0));
        let centre = Point3::new(1.0, 2.0, 3.0);
        for index in 0..cube.triangles.len() {
            let [a, b, c] = cube.triangle(index, &Isometry3::identity());
            let normal = (b - a).cross(&(c - a));
            let outward = ((a.coords + b.coords + c.coords) / 3.0) - centre.coords;
            assert!(normal.dot(&outward) > 0.0, "triangle {index} faces inwards");
        }
        assert_eq!(
            cube.bounds(),
            (Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 4.0, 6.0))
        );
    }
}
