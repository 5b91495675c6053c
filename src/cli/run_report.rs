//! The report `apf run|demo --out DIR` writes: summary.json and timeline.json for scripts; per
//! step the observation and the estimate as pictures; timeline.png; and index.html, one
//! self-contained page with all of it for people.

use super::error::CliError;
use apf::agent::StepRecord;
use apf::eval::agent::TrialResult;
use apf::geometry::GeometryDb;
use apf::render::Renderer;
use apf::report::{
    graph_label, height_figure, object_outlines, timeline_figure, write_picture, Block, Outline,
    Page, Picture, TimelineStep,
};
use apf::scene::{read_scene, Scene};
use apf::sensor::{Camera, DepthImage};
use std::path::Path;

/// One turn of the loop as the report shows it.
pub struct Step {
    /// What the agent believed, planned and did.
    pub record: StepRecord,
    /// What the camera saw (the filter's working resolution).
    pub observed: DepthImage,
    /// The MAP estimate rendered.
    pub estimate: DepthImage,
}

/// Everything the report is made of.
pub struct Report<'a> {
    /// Where it goes.
    pub dir: &'a Path,
    /// The task's scene (the initial ground truth).
    pub scene: &'a Scene,
    /// The geometry database.
    pub database: &'a GeometryDb,
    /// summary.json's content.
    pub summary: serde_json::Value,
    /// How the run went.
    pub result: &'a TrialResult,
    /// The steps.
    pub steps: &'a [Step],
    /// The camera at the filter's working resolution.
    pub camera: &'a Camera,
    /// The camera's own width in pixels: pictures are drawn at it.
    pub full_width: u32,
}

impl Report<'_> {
    /// Writes every file of the report.
    pub fn write(&self) -> Result<(), CliError> {
        let summary = &self.summary;
        self.write_text(
            "summary.json",
            serde_json::to_string_pretty(&summary).map_err(CliError::output)?,
        )?;
        let timeline =
            serde_json::json!({ "summary": summary, "steps": self.result.outcome.steps });
        self.write_text(
            "timeline.json",
            serde_json::to_string_pretty(&timeline).map_err(CliError::output)?,
        )?;
        let table = self
            .scene
            .graph
            .geometry_name(self.scene.graph.table())
            .unwrap_or("table-top");
        let renderer =
            Renderer::new(*self.camera, self.database, table).map_err(CliError::input)?;
        let outlines: Vec<Vec<Outline>> = self
            .steps
            .iter()
            .map(|step| self.outlines(&renderer, &step.record))
            .collect();
        let mut sections = Vec::new();
        for (step, outlines) in self.steps.iter().zip(&outlines) {
            sections.extend(self.step_section(step, outlines)?);
        }
        let timeline: Vec<TimelineStep> = self
            .steps
            .iter()
            .zip(&outlines)
            .map(|(step, outlines)| TimelineStep {
                step: step.record.step,
                action: step.record.action.as_deref(),
                probability: step.record.probability,
                observed: &step.observed,
                estimate: &step.estimate,
                outlines,
            })
            .collect();
        let mut blocks = vec![Block::Text(self.result.outcome.message.clone())];
        if !timeline.is_empty() {
            let title = format!(
                "{}: a column a step, observed (top) and estimated (bottom)",
                self.scene.name
            );
            let picture =
                timeline_figure(&timeline, self.camera, &title).map_err(CliError::output)?;
            let png = self.write_png("timeline.png", picture)?;
            blocks.push(Block::Heading {
                id: "timeline".into(),
                text: "Timeline".into(),
            });
            blocks.push(Block::Pictures(vec![Picture {
                png,
                caption: "Each column one step: the work area as the camera saw it (top) and as the agent estimated it (bottom), coloured by height above the table; the step's p(MAP) and action above it".into(),
            }]));
        }
        if !self.result.events.is_empty() {
            blocks.push(Block::Heading {
                id: "world".into(),
                text: "What happened in the world".into(),
            });
            blocks.push(Block::Table {
                class: "events".into(),
                header: vec!["event".into()],
                rows: self.result.events.iter().map(|e| vec![e.clone()]).collect(),
            });
        }
        blocks.extend(sections);
        let page = Page {
            title: format!("apf run: {}", self.scene.name),
            summary: format!(
                "goal in the ground truth: {}; {} actions ({} at least), {} replans, {:.2} s",
                if self.result.goal_in_truth {
                    "reached"
                } else {
                    "NOT reached"
                },
                self.result.outcome.actions,
                self.result
                    .fewest_actions
                    .map_or("?".into(), |n| n.to_string()),
                self.result.outcome.replans,
                self.result.seconds
            ),
            blocks,
        };
        self.write_text("index.html", page.to_html())
    }

    /// The estimated objects of a step, from the MAP state's axioms.
    fn outlines(&self, renderer: &Renderer, record: &StepRecord) -> Vec<Outline> {
        apf::pddl::parse_problem(&record.axioms)
            .ok()
            .and_then(|problem| read_scene(&problem, self.database).ok())
            .map(|estimate| object_outlines(renderer, &estimate.graph, self.database))
            .unwrap_or_default()
    }

    /// The step's pictures, written as files, and its part of the page.
    fn step_section(&self, step: &Step, outlines: &[Outline]) -> Result<Vec<Block>, CliError> {
        let record = &step.record;
        let n = record.step;
        let observed = height_figure(
            &step.observed,
            self.camera,
            self.full_width,
            &format!("Step {n}: observed, by height above the table"),
            &[],
        )
        .map_err(CliError::output)?;
        let estimate = height_figure(
            &step.estimate,
            self.camera,
            self.full_width,
            &format!("Step {n}: MAP estimate (p = {:.3})", record.probability),
            outlines,
        )
        .map_err(CliError::output)?;
        let observed = self.write_png(&format!("step-{n:02}-observed.png"), observed)?;
        let estimate = self.write_png(&format!("step-{n:02}-estimate.png"), estimate)?;
        // The alternatives are the posterior's head, the MAP graph first where it is there.
        let row = |class: &str, p: f64| {
            let mark = if class == record.estimate { "MAP" } else { "" };
            vec![
                graph_label(class).to_string(),
                format!("{p:.4}"),
                mark.into(),
            ]
        };
        let mut hypotheses: Vec<_> = record
            .alternatives
            .iter()
            .map(|(class, p, _)| row(class, *p))
            .collect();
        if !record
            .alternatives
            .iter()
            .any(|(c, ..)| *c == record.estimate)
        {
            hypotheses.insert(0, row(&record.estimate, record.probability));
        }
        let action = match (&record.action, record.action_succeeded) {
            (Some(action), Some(false)) => format!("action: {action} (failed)"),
            (Some(action), _) => format!("action: {action}"),
            (None, _) => "the goal holds in the estimate: no action".into(),
        };
        let mut blocks = vec![
            Block::Heading {
                id: format!("step-{n}"),
                text: format!("Step {n}"),
            },
            Block::Text(format!(
                "{} after {} iteration{} ({:.2} s){}. {action}",
                if record.converged {
                    "converged"
                } else {
                    "not converged"
                },
                record.iterations,
                if record.iterations == 1 { "" } else { "s" },
                record.estimation_seconds,
                if record.replanned {
                    "; the world departed from the plan: replanned"
                } else {
                    ""
                }
            )),
            Block::Pictures(vec![
                Picture {
                    png: observed,
                    caption: format!("step {n}: what the camera saw"),
                },
                Picture {
                    png: estimate,
                    caption: format!("step {n}: the MAP estimate, objects outlined and named"),
                },
            ]),
            Block::Table {
                class: "hypotheses".into(),
                header: vec![
                    "graph hypothesis".into(),
                    "probability".into(),
                    String::new(),
                ],
                rows: hypotheses,
            },
        ];
        if let Some(noticed) = &record.noticed {
            blocks.push(Block::Text(format!("noticed: {noticed}")));
        }
        for event in &record.events {
            blocks.push(Block::Text(format!("world: {event}")));
        }
        if !record.plan.is_empty() {
            blocks.push(Block::Table {
                class: "plan".into(),
                header: vec!["#".into(), "plan from here".into()],
                rows: record
                    .plan
                    .iter()
                    .enumerate()
                    .map(|(k, a)| vec![(k + 1).to_string(), a.clone()])
                    .collect(),
            });
        }
        Ok(blocks)
    }

    fn write_text(&self, name: &str, text: String) -> Result<(), CliError> {
        let path = self.dir.join(name);
        apf::atomic_write::write_atomic(&path, text.as_bytes())
            .map_err(|e| CliError::Output(format!("cannot write {}: {e}", path.display())))
    }

    /// Writes a picture and returns its PNG bytes, for the page.
    fn write_png(&self, name: &str, picture: image::RgbImage) -> Result<Vec<u8>, CliError> {
        let path = self.dir.join(name);
        write_picture(&path, picture).map_err(CliError::output)?;
        std::fs::read(&path)
            .map_err(|e| CliError::Output(format!("cannot read back {}: {e}", path.display())))
    }
}
