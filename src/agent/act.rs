//! From a plan step to an action: which object (by where the estimate puts it), where to put it
//! down (a free spot on the table, the top of another object, the inside of a container), and
//! the same action in the filter's terms, for its prediction.

use crate::agent::{PlaceTarget, RobotAction};
use crate::filter::{Action, Destination, Estimate, Model, Parent};
use crate::pddl::plan::PlanStep;
use nalgebra::Point3;

/// Why a plan step could not become an action.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActError {
    /// Not an action of the tabletop domain.
    #[error("`{0}` is not a tabletop action")]
    UnknownAction(String),
    /// An argument that is not a known object or robot.
    #[error("`{0}` is not a known object or robot")]
    UnknownObject(String),
    /// The estimate does not place the object.
    #[error("the estimate does not place `{0}`")]
    Unplaced(String),
}

/// The robot action and the filter action of a plan step, given the current estimate.
pub fn translate(
    step: &PlanStep,
    estimate: &Estimate,
    model: &Model,
) -> Result<(RobotAction, Action), ActError> {
    let args: Vec<&str> = step.args.iter().map(|a| a.as_str()).collect();
    let object = |name: &str| {
        model
            .objects
            .iter()
            .position(|o| o.name == name)
            .ok_or_else(|| ActError::UnknownObject(name.to_string()))
    };
    let robot = |name: &str| {
        model
            .robots
            .iter()
            .position(|r| r == name)
            .ok_or_else(|| ActError::UnknownObject(name.to_string()))
    };
    let base = |i: usize| -> Result<Point3<f64>, ActError> {
        match estimate.structure.parents[i] {
            Parent::Table | Parent::On(_) | Parent::In(_) => {
                Ok(Point3::from(estimate.objects[i].world))
            }
            _ => Err(ActError::Unplaced(model.objects[i].name.clone())),
        }
    };
    let name = step.action.as_str();
    let (Some(robot_name), Some(object_name)) = (args.first(), args.get(1)) else {
        return Err(ActError::UnknownAction(name.to_string()));
    };
    let (r, i) = (robot(robot_name)?, object(object_name)?);
    match name {
        "pick-from-table" | "pick-from-object" | "pick-from-container" => Ok((
            RobotAction::Pick {
                at: base(i)?,
                geometry: model.objects[i].geometry.clone(),
            },
            Action::Pick {
                robot: r,
                object: i,
            },
        )),
        "place-on-table" => {
            let (x, y) = free_spot(estimate, model, i);
            Ok((
                RobotAction::Place {
                    target: PlaceTarget::Table { x, y },
                },
                Action::Place {
                    robot: r,
                    object: i,
                    destination: Destination::Table { x, y },
                },
            ))
        }
        "place-on" | "place-in" => {
            let target_name = args
                .get(2)
                .ok_or_else(|| ActError::UnknownAction(name.to_string()))?;
            let j = object(target_name)?;
            let at = base(j)?;
            let geometry = model.objects[j].geometry.clone();
            let (target, destination) = if name == "place-on" {
                let top = Point3::new(at.x, at.y, at.z + model.geometries[j].size.z);
                (PlaceTarget::On { at: top, geometry }, Destination::On(j))
            } else {
                (PlaceTarget::In { at, geometry }, Destination::In(j))
            };
            Ok((
                RobotAction::Place { target },
                Action::Place {
                    robot: r,
                    object: i,
                    destination,
                },
            ))
        }
        other => Err(ActError::UnknownAction(other.to_string())),
    }
}

/// A free spot on the table for object `i`: the point of a 1 cm grid over the work area (where
/// the camera sees well) farthest from every standing object, ties going to the area's centre.
pub fn free_spot(estimate: &Estimate, model: &Model, i: usize) -> (f64, f64) {
    let radius = model.geometries[i].footprint.half.norm();
    let others: Vec<(f64, f64, f64)> = (0..model.objects.len())
        .filter(|k| {
            *k != i
                && matches!(
                    estimate.structure.parents[*k],
                    Parent::Table | Parent::On(_) | Parent::In(_)
                )
        })
        .map(|k| {
            (
                estimate.objects[k].world[0],
                estimate.objects[k].world[1],
                model.geometries[k].footprint.half.norm(),
            )
        })
        .collect();
    let mut best = (0.0, 0.02, f64::NEG_INFINITY);
    for gx in -25..=25 {
        for gy in -15..=20 {
            let (x, y) = (gx as f64 * 0.01, gy as f64 * 0.01);
            let clearance = others
                .iter()
                .map(|(ox, oy, r)| ((x - ox).powi(2) + (y - oy).powi(2)).sqrt() - r - radius)
                .fold(f64::INFINITY, f64::min);
            // Enough room is enough: beyond 5 cm, prefer the centre of the work area.
            let score = clearance.min(0.05) - 0.01 * ((x * x + (y - 0.02).powi(2)).sqrt());
            if score > best.2 {
                best = (x, y, score);
            }
        }
    }
    (best.0, best.1)
}
