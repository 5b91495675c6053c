//! `apf run PROBLEM --bag FILE.mcap`: the agent on a recorded world. The problem names the
//! objects and the goal; each look takes the bag's next depth frame; actions are logged, not
//! executed. There is no ground truth, so the verdict is the estimate's: 0 when the goal holds
//! in it at the end.

use super::error::{code, CliError, CliResult};
use super::exit;
use super::output::outln;
use super::sensor::{open_bag, sense, BagOptions, DepthSource, SensorOptions};
use apf::agent::{AgentConfig, ReplayWorld, Task};
use apf::filter::known_objects;
use apf::geometry::GeometryDb;
use apf::scene::Scene;
use apf::sensor::DepthRange;
use std::path::Path;

/// Replays `path`'s frames to the agent working towards `scene`'s goal.
pub fn replay(
    scene: &Scene,
    domain: &apf::pddl::Domain,
    database: &GeometryDb,
    path: &Path,
    bag: &BagOptions,
    sensor: &SensorOptions,
    agent: &AgentConfig,
) -> CliResult {
    let opened = open_bag(bag, path)?;
    let mut database = database.clone();
    let mut frames = Vec::with_capacity(opened.len());
    let mut settled = None;
    for index in 0..opened.len() {
        let frame = opened.frame(index).map_err(CliError::input)?;
        match &settled {
            // The first frame settles the unit, the camera and the table for all.
            None => {
                let source = DepthSource::Bag { path, frame };
                let sensed = sense(source, sensor, agent.filter.downsample, &mut database)?;
                for line in &sensed.lines {
                    outln!("{line}");
                }
                frames.push(sensed.image.clone());
                settled = Some(sensed);
            }
            Some(first) => {
                let shown = format!("{} frame {index}", path.display());
                let converted = frame
                    .depth
                    .to_metres(Some(first.scale), DepthRange::default(), &shown)
                    .map_err(CliError::input)?;
                frames.push(converted.image);
            }
        }
    }
    let no_frames = || CliError::Input(format!("{}: no depth frames", path.display()));
    let first = settled.ok_or_else(no_frames)?;
    let mut world = ReplayWorld::new(first.camera, frames).ok_or_else(no_frames)?;
    let task = Task {
        domain: domain.clone(),
        goal: scene.goal.clone(),
        objects: known_objects(&scene.graph),
        robots: scene
            .graph
            .robots()
            .map(|r| scene.graph.name(r).to_string())
            .collect(),
        table: first.table.clone(),
    };
    // At least one look a step: no more actions than frames after the first (a look past the
    // last frame sees the last again).
    let config = AgentConfig {
        max_actions: agent.max_actions.min(opened.len().saturating_sub(1)),
        ..agent.clone()
    };
    outln!(
        "replaying {} frames of {}: actions are logged, not executed",
        opened.len(),
        path.display()
    );
    let outcome = apf::agent::run(
        &mut world,
        &task,
        &database,
        &config,
        &mut |record, _, _| {
            outln!(
                "frame {}: estimate p = {:.3}{} → {}",
                record.step,
                record.probability,
                if record.converged {
                    ""
                } else {
                    ", not converged"
                },
                record.action.as_deref().unwrap_or("(goal holds)")
            );
        },
    );
    let outcome = outcome.map_err(CliError::input)?;
    outln!("{}", outcome.message);
    outln!(
        "goal in the estimate: {}; {} actions logged ({} frames unused); no ground truth in a replay",
        if outcome.goal_reached { "holds" } else { "does NOT hold" },
        world.actions().len(),
        world.frames_left()
    );
    code(if outcome.goal_reached {
        exit::SUCCESS
    } else {
        exit::INVALID
    })
}
