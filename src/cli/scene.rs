//! `apf scene PROBLEM`: the scene graph a tabletop problem describes, with world poses and
//! validity; as DOT, JSON or symbolic PDDL on request.

use super::diagnostics::{render_fault, Fault};
use super::error::{code, CliError, CliResult};
use super::exit;
use super::input::{load, load_task_with, load_text};
use super::output::{out, outln};
use apf::atomic_write::write_atomic;
use apf::geometry::GeometryDb;
use apf::pddl::{print_domain, print_problem};
use apf::report::{scene_dot, scene_tree, SceneReport};
use apf::scene::{
    read_scene, symbolic_domain, violations, write_problem, PoseFluents, Scene, SceneError,
    SupportRule, ValidityOptions, BUNDLED_DOMAIN,
};
use apf_pddl::{Severity, SourceFile};
use std::path::{Path, PathBuf};

/// Where a scene comes from: a problem, its domain and geometry database.
#[derive(clap::Args)]
pub struct SceneSource {
    /// A problem of the tabletop domain.
    pub problem: PathBuf,
    /// The domain (default: the bundled `domains/tabletop.pddl`).
    #[arg(long, value_name = "FILE")]
    pub domain: Option<PathBuf>,
    /// The geometry database (default: `tabletop.geometry.toml` beside `--domain`, else the
    /// bundled one).
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
}

/// A scene read and checked.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Its domain.
    pub domain: apf::pddl::Domain,
    /// The geometry database.
    pub database: GeometryDb,
}

/// Reads a scene: the problem through the PDDL checker, then the axioms into a graph. Axioms
/// that describe no valid graph are a verdict (exit 1); anything else wrong is bad input.
pub fn load_scene(source: &SceneSource) -> Result<Loaded, CliError> {
    let (database, domain_file) = resources(source)?;
    let (domain, problem, text) = load_task_with(domain_file, &source.problem)?;
    let scene = read_scene(&problem, &database).map_err(|error| scene_error(&text, &error))?;
    Ok(Loaded {
        scene,
        domain,
        database,
    })
}

/// A scene error as users see it: violations listed as a verdict, a fault with a place drawn
/// by miette as PDDL diagnostics are, any other one line naming the file.
fn scene_error(source: &SourceFile, error: &SceneError) -> CliError {
    if let SceneError::Invalid(found) = error {
        let mut text = format!("{}: invalid scene\n", source.name);
        for violation in found {
            text.push_str(&format!("  - {violation}\n"));
        }
        return CliError::Verdict(text);
    }
    match error.span().filter(|span| span.end > span.start) {
        Some(span) => CliError::Diagnostics(render_fault(
            &Fault {
                severity: Severity::Error,
                headline: error.to_string(),
                span,
                label: "here".into(),
                help: None,
                related: Vec::new(),
            },
            source,
        )),
        None => CliError::Input(format!("{}: {error}", source.name)),
    }
}

/// What `apf scene` is asked.
#[derive(clap::Args)]
pub struct Request {
    #[command(flatten)]
    source: SceneSource,
    /// Write the scene graph as Graphviz DOT to FILE.
    #[arg(long, value_name = "FILE")]
    dot: Option<PathBuf>,
    /// Print the scene as JSON (objects, relations, poses, world poses, validity) instead of
    /// the tree.
    #[arg(long, conflicts_with = "symbolic")]
    json: bool,
    /// Print the problem without pose fluents, for planners without numbers (Fast Downward),
    /// instead of the tree.
    #[arg(long)]
    symbolic: bool,
    /// Write the domain without its pose functions to FILE: with `--symbolic`'s problem, a task
    /// for planners without numeric fluents.
    #[arg(long, value_name = "FILE")]
    symbolic_domain: Option<PathBuf>,
    /// What resting on a surface demands.
    #[arg(long, value_enum, default_value_t = SupportRule::CentreOfMass)]
    support_rule: SupportRule,
    /// How far (metres) a centre or footprint may lie beyond its support.
    #[arg(long, default_value_t = ValidityOptions::default().support_tolerance, value_name = "METRES", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    support_tolerance: f64,
    /// How deep (metres) two objects may overlap.
    #[arg(long, default_value_t = ValidityOptions::default().penetration_tolerance, value_name = "METRES", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    penetration_tolerance: f64,
}

/// Runs the subcommand: exit 0 valid scene, 1 invalid (each violation listed), 31 bad input.
pub fn run(request: &Request) -> CliResult {
    let options = ValidityOptions {
        support_rule: request.support_rule,
        support_tolerance: request.support_tolerance,
        penetration_tolerance: request.penetration_tolerance,
    };
    if !(options.support_tolerance >= 0.0 && options.penetration_tolerance >= 0.0) {
        return Err(CliError::Usage(
            "tolerances must be non-negative numbers of metres".into(),
        ));
    }
    let Loaded {
        scene,
        domain,
        database,
    } = load_scene(&request.source)?;
    let found = violations(&scene.graph, &database, &options);
    if let Some(path) = &request.dot {
        write_file(path, &scene_dot(&scene.graph))?;
    }
    if let Some(path) = &request.symbolic_domain {
        write_file(path, &print_domain(&symbolic_domain(&domain)))?;
    }
    let valid = found.is_empty();
    if request.symbolic {
        out!(
            "{}",
            print_problem(&write_problem(&scene, &database, PoseFluents::Omit))
        );
    } else if request.json {
        let report = SceneReport::new(&scene, &database, found);
        let text = serde_json::to_string_pretty(&report)
            .map_err(|error| CliError::Output(format!("cannot write JSON: {error}")))?;
        outln!("{text}");
    } else {
        out!("{}", scene_tree(&scene, &database));
        if valid {
            outln!("valid: every object supported, none interpenetrating, clear and handempty consistent");
        } else {
            outln!("invalid scene:");
            for violation in &found {
                outln!("  - {violation}");
            }
        }
    }
    code(if valid { exit::SUCCESS } else { exit::INVALID })
}

fn write_file(path: &Path, text: &str) -> Result<(), CliError> {
    write_atomic(path, text.as_bytes())
        .map_err(|error| CliError::Output(format!("cannot write {}: {error}", path.display())))
}

fn resources(request: &SceneSource) -> Result<(GeometryDb, super::input::Loaded), CliError> {
    let domain_file = match &request.domain {
        Some(path) => load(path)?,
        None => load_text("tabletop.pddl (bundled)", BUNDLED_DOMAIN),
    };
    let beside = request
        .domain
        .as_ref()
        .map(|domain| domain.with_file_name("tabletop.geometry.toml"))
        .filter(|path| path.is_file());
    let database = match request.geometry.as_ref().or(beside.as_ref()) {
        Some(path) => GeometryDb::load(path).map_err(CliError::input)?,
        None => GeometryDb::bundled(),
    };
    Ok((database, domain_file))
}
