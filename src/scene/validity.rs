//! Validity: whether a scene graph is physically possible and its axioms agree, with a typed
//! reason for every violation.

use crate::geometry::{collision, GeometryDb};
use crate::scene::{NodeId, Relation, SceneGraph};
use nalgebra::Rotation2;
use serde::Serialize;

/// What "resting on a surface" demands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum SupportRule {
    /// Static stability: the child's centre of mass lies over the parent's support surface.
    /// This is what physics asks, and it lets a 19 cm toothpaste box rest on a 6 cm block, as in
    /// the paper's Tower of Colgate.
    CentreOfMass,
    /// The child's whole footprint lies within the parent's support surface.
    Footprint,
}

/// Tolerances of the validity checks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ValidityOptions {
    /// What `on` demands of a child's position.
    pub support_rule: SupportRule,
    /// How far (metres) a centre or footprint may lie beyond a support surface or a container's
    /// floor and still count as on it.
    pub support_tolerance: f64,
    /// How deep (metres) two objects may overlap before they interpenetrate.
    pub penetration_tolerance: f64,
}

impl Default for ValidityOptions {
    fn default() -> ValidityOptions {
        ValidityOptions {
            support_rule: SupportRule::CentreOfMass,
            support_tolerance: 0.002,
            penetration_tolerance: 0.001,
        }
    }
}

/// One reason a scene is not valid.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "violation", rename_all = "kebab-case")]
pub enum Violation {
    /// The relations form a cycle, so no object in it rests on anything.
    #[error("the relations form a cycle: {}", cycle_text(objects))]
    Cycle {
        /// The objects around the cycle, each the child of the next.
        objects: Vec<String>,
    },
    /// An object is given more than one parent.
    #[error("`{object}` has {} parents: {}", parents.len(), parents.join(", "))]
    TwoParents {
        /// The object.
        object: String,
        /// Its parent facts, as `on table`, `in bowl`, `has pr2`.
        parents: Vec<String>,
    },
    /// An object is nowhere: no `on`, `in` or `has` fact names it as a child.
    #[error("`{object}` rests nowhere: no `on`, `in` or `has` fact places it")]
    NoParent {
        /// The object.
        object: String,
    },
    /// `(clear x)` is stated but something rests on or in `x`.
    #[error("`(clear {object})` is stated but `{child}` rests {relation} it")]
    ClearButSupporting {
        /// The supporting object.
        object: String,
        /// What rests on or in it.
        child: String,
        /// `on` or `in`.
        relation: Relation,
    },
    /// `(clear x)` is missing though nothing rests on or in `x`.
    #[error("`(clear {object})` is missing, yet nothing rests on or in `{object}`")]
    NotClearButFree {
        /// The object.
        object: String,
    },
    /// `(handempty r)` is stated but `r` holds something.
    #[error("`(handempty {robot})` is stated but `{robot}` holds `{object}`")]
    HandemptyButHolding {
        /// The robot.
        robot: String,
        /// What it holds.
        object: String,
    },
    /// `(handempty r)` is missing though `r` holds nothing.
    #[error("`(handempty {robot})` is missing, yet `{robot}` holds nothing")]
    NotHandemptyButFree {
        /// The robot.
        robot: String,
    },
    /// A hand holds more than one object.
    #[error("`{robot}` holds {} objects at once: {}", objects.len(), objects.join(", "))]
    HandOverfull {
        /// The robot.
        robot: String,
        /// What it holds.
        objects: Vec<String>,
    },
    /// A geometry name the database does not know.
    #[error("`{object}` has geometry `{geometry}`, which the geometry database does not have")]
    UnknownGeometry {
        /// The object.
        object: String,
        /// The name.
        geometry: String,
    },
    /// The parent has no surface for this relation: nothing rests on a container's rim or on
    /// a shape without a flat top, nothing is in a solid.
    #[error("`{object}` is `{relation}` `{parent}`, but `{parent}` has no {}", surface_text(*relation))]
    NoSupportSurface {
        /// The child.
        object: String,
        /// The relation.
        relation: Relation,
        /// The parent.
        parent: String,
    },
    /// The child's centre of mass is not over its parent's support surface.
    #[error("`{object}` is not supported by `{parent}`: its centre lies {} mm beyond the support surface", millimetres(*overshoot))]
    NotSupported {
        /// The child.
        object: String,
        /// The parent.
        parent: String,
        /// How far beyond the surface (metres).
        overshoot: f64,
    },
    /// Under [`SupportRule::Footprint`], the child's footprint reaches beyond the support.
    #[error("`{object}` overhangs `{parent}` by {} mm", millimetres(*overshoot))]
    Overhangs {
        /// The child.
        object: String,
        /// The parent.
        parent: String,
        /// How far its footprint reaches beyond the surface (metres).
        overshoot: f64,
    },
    /// A child of a container reaches through its walls.
    #[error("`{object}` does not fit inside `{container}`: it reaches {} mm beyond the inner floor", millimetres(*overshoot))]
    NotInside {
        /// The child.
        object: String,
        /// The container.
        container: String,
        /// How far beyond the inner floor its footprint reaches (metres).
        overshoot: f64,
    },
    /// Two objects overlap in space.
    #[error("`{first}` and `{second}` interpenetrate by {} mm", millimetres(*depth))]
    Interpenetration {
        /// One object (the earlier by name).
        first: String,
        /// The other.
        second: String,
        /// How deep (metres).
        depth: f64,
    },
}

fn cycle_text(objects: &[String]) -> String {
    let mut text = objects.join(" → ");
    if let Some(first) = objects.first() {
        text.push_str(" → ");
        text.push_str(first);
    }
    text
}

fn surface_text(relation: Relation) -> &'static str {
    match relation {
        Relation::In => "inner floor (it is not a container)",
        _ => "flat top to rest on",
    }
}

fn millimetres(metres: f64) -> String {
    format!("{:.1}", metres * 1000.0)
}

impl Violation {
    /// The objects the violation is about, for callers that group reasons by object.
    pub fn objects(&self) -> Vec<&str> {
        match self {
            Violation::Cycle { objects } => objects.iter().map(String::as_str).collect(),
            Violation::TwoParents { object, .. }
            | Violation::NoParent { object }
            | Violation::NotClearButFree { object }
            | Violation::UnknownGeometry { object, .. } => vec![object],
            Violation::ClearButSupporting { object, child, .. } => vec![object, child],
            Violation::HandemptyButHolding { robot, object } => vec![robot, object],
            Violation::NotHandemptyButFree { robot } => vec![robot],
            Violation::HandOverfull { robot, objects } => std::iter::once(robot.as_str())
                .chain(objects.iter().map(String::as_str))
                .collect(),
            Violation::NoSupportSurface { object, parent, .. }
            | Violation::NotSupported { object, parent, .. }
            | Violation::Overhangs { object, parent, .. } => vec![object, parent],
            Violation::NotInside {
                object, container, ..
            } => vec![object, container],
            Violation::Interpenetration { first, second, .. } => vec![first, second],
        }
    }
}

/// Every violation of a scene graph: unknown geometries, overfull hands, children off their
/// support or outside their container, interpenetrating objects. Empty means valid. (The
/// consistency of `clear` and `handempty` facts, cycles and parents are the reader's concern:
/// a `SceneGraph` is a tree and derives `clear` and `handempty` itself.)
pub fn violations(
    scene: &SceneGraph,
    database: &GeometryDb,
    options: &ValidityOptions,
) -> Vec<Violation> {
    let mut found = Vec::new();
    for robot in scene.robots() {
        let held = scene.children(robot);
        if held.len() > 1 {
            found.push(Violation::HandOverfull {
                robot: scene.name(robot).to_string(),
                objects: held
                    .iter()
                    .map(|(id, _)| scene.name(*id).to_string())
                    .collect(),
            });
        }
    }
    let mut known = true;
    for id in scene.nodes() {
        if let Some(geometry) = scene.geometry_name(id) {
            if database.get(geometry).is_none() {
                known = false;
                found.push(Violation::UnknownGeometry {
                    object: scene.name(id).to_string(),
                    geometry: geometry.to_string(),
                });
            }
        }
    }
    if !known {
        return found;
    }
    for id in scene.objects() {
        if let Some(violation) = support_violation(scene, database, options, id) {
            found.push(violation);
        }
    }
    found.extend(interpenetrations(scene, database, options));
    found
}

fn support_violation(
    scene: &SceneGraph,
    database: &GeometryDb,
    options: &ValidityOptions,
    id: NodeId,
) -> Option<Violation> {
    let (parent, relation) = scene.parent(id)?;
    if relation == Relation::Has {
        return None;
    }
    let (object, parent_name) = (scene.name(id).to_string(), scene.name(parent).to_string());
    let child = database.get(scene.geometry_name(id)?)?;
    let parent_geometry = database.get(scene.geometry_name(parent)?)?;
    let Some(surface) = parent_geometry.support(relation == Relation::In) else {
        return Some(Violation::NoSupportSurface {
            object,
            relation,
            parent: parent_name,
        });
    };
    let pose = scene.pose(id)?;
    // Both in the support frame, with the real outlines: a can's lid is a disc, not its
    // bounding square, and a can turned in a bowl stays a disc.
    let rotation = Rotation2::new(pose.yaw);
    let centre = pose.position() + rotation * child.footprint.centre.coords;
    let centre_overshoot = surface.outline.overshoot(&centre);
    let footprint_overshoot = surface
        .outline
        .overhang(&child.outline, pose.position(), pose.yaw);
    let tolerance = options.support_tolerance;
    match relation {
        Relation::In if footprint_overshoot > tolerance => Some(Violation::NotInside {
            object,
            container: parent_name,
            overshoot: footprint_overshoot,
        }),
        Relation::On if centre_overshoot > tolerance => Some(Violation::NotSupported {
            object,
            parent: parent_name,
            overshoot: centre_overshoot,
        }),
        Relation::On
            if options.support_rule == SupportRule::Footprint
                && footprint_overshoot > tolerance =>
        {
            Some(Violation::Overhangs {
                object,
                parent: parent_name,
                overshoot: footprint_overshoot,
            })
        }
        _ => None,
    }
}

fn interpenetrations(
    scene: &SceneGraph,
    database: &GeometryDb,
    options: &ValidityOptions,
) -> Vec<Violation> {
    // Held objects hang from the hand, away from the table: only what stands in the scene can
    // collide.
    let placed: Vec<_> = scene
        .objects()
        .filter(|id| !scene.is_held(*id))
        .filter_map(|id| {
            let geometry = database.get(scene.geometry_name(id)?)?;
            let pose = scene.world_pose(id, database)?;
            let centre = pose * nalgebra::Point3::new(0.0, 0.0, geometry.size.z / 2.0);
            let reach = (geometry.size / 2.0).norm();
            Some((id, geometry, pose, centre, reach))
        })
        .collect();
    let mut found = Vec::new();
    for (index, (a, geometry_a, pose_a, centre_a, reach_a)) in placed.iter().enumerate() {
        for (b, geometry_b, pose_b, centre_b, reach_b) in &placed[index + 1..] {
            if (centre_a - centre_b).norm() > reach_a + reach_b {
                continue;
            }
            let tolerance = options.penetration_tolerance;
            if collision::penetrates(pose_a, geometry_a, pose_b, geometry_b, tolerance) {
                found.push(Violation::Interpenetration {
                    first: scene.name(*a).to_string(),
                    second: scene.name(*b).to_string(),
                    depth: collision::penetration(pose_a, geometry_a, pose_b, geometry_b),
                });
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Pose2;

    fn stack() -> (SceneGraph, NodeId, NodeId) {
        let mut scene = SceneGraph::new("table", "table-top");
        let table = scene.table();
        let lower = scene
            .add_object("block2", "block-6cm", table, Relation::On, Pose2::default())
            .expect("fresh name");
        let upper = scene
            .add_object(
                "colgate",
                "colgate-box",
                lower,
                Relation::On,
                Pose2::new(0.02, 0.0, 0.0),
            )
            .expect("fresh name");
        (scene, lower, upper)
    }

    #[test]
    fn toothpaste_rests_on_a_block_by_its_centre_of_mass() {
        let database = GeometryDb::bundled();
        let (mut scene, _, upper) = stack();
        let options = ValidityOptions::default();
        assert_eq!(violations(&scene, &database, &options), vec![]);
        let strict = ValidityOptions {
            support_rule: SupportRule::Footprint,
            ..options
        };
        assert!(matches!(
            violations(&scene, &database, &strict).as_slice(),
            [Violation::Overhangs { .. }]
        ));
        scene
            .set_pose(upper, Pose2::new(0.04, 0.0, 0.0))
            .expect("an object");
        let found = violations(&scene, &database, &options);
        assert!(
            matches!(found.as_slice(), [Violation::NotSupported { overshoot, .. }] if (overshoot - 0.01).abs() < 1e-9),
            "{found:?}"
        );
    }
}
