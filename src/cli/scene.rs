//! `apf scene PROBLEM`: the scene graph a tabletop problem describes, with world poses and
//! validity; as DOT, JSON or symbolic PDDL on request.

use super::exit;
use super::input::{load, load_task_with, load_text};
use super::output::{errln, out, outln};
use apf::atomic_write::write_atomic;
use apf::geometry::GeometryDb;
use apf::pddl::{print_domain, print_problem};
use apf::report::{scene_dot, scene_tree, SceneReport};
use apf::scene::{
    read_scene, symbolic_domain, violations, write_problem, PoseFluents, Scene, SceneError,
    SupportRule, ValidityOptions, BUNDLED_DOMAIN,
};
use apf_pddl::SourceFile;
use clap::ValueEnum;
use std::path::PathBuf;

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

/// Reads a scene: the problem through the PDDL checker, then the axioms into a graph. Prints
/// what is wrong and returns the exit code on failure: 1 when the axioms describe no valid
/// graph, 31 for bad input.
pub fn load_scene(source: &SceneSource) -> Result<Loaded, u8> {
    let (database, domain_file) = resources(source).map_err(|message| {
        errln!("error: {message}");
        exit::INPUT_ERROR
    })?;
    let (domain, problem, text) = load_task_with(domain_file, &source.problem)?;
    match read_scene(&problem, &database) {
        Ok(scene) => Ok(Loaded {
            scene,
            domain,
            database,
        }),
        Err(SceneError::Invalid(found)) => {
            outln!("{}: invalid scene", text.name);
            for violation in &found {
                outln!("  - {violation}");
            }
            Err(exit::INVALID)
        }
        Err(error) => {
            report_error(&text, &error);
            Err(exit::INPUT_ERROR)
        }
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
    #[arg(long, value_enum, default_value_t = Rule::CentreOfMass)]
    support_rule: Rule,
    /// How far (metres) a centre or footprint may lie beyond its support.
    #[arg(long, default_value_t = ValidityOptions::default().support_tolerance, value_name = "METRES", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    support_tolerance: f64,
    /// How deep (metres) two objects may overlap.
    #[arg(long, default_value_t = ValidityOptions::default().penetration_tolerance, value_name = "METRES", value_parser = super::values::non_negative, allow_hyphen_values = true)]
    penetration_tolerance: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum Rule {
    /// The child's centre of mass over the support (static stability).
    CentreOfMass,
    /// The child's whole footprint within the support.
    Footprint,
}

/// Runs the subcommand: exit 0 valid scene, 1 invalid (each violation listed), 31 bad input.
pub fn run(request: &Request) -> u8 {
    let options = ValidityOptions {
        support_rule: match request.support_rule {
            Rule::CentreOfMass => SupportRule::CentreOfMass,
            Rule::Footprint => SupportRule::Footprint,
        },
        support_tolerance: request.support_tolerance,
        penetration_tolerance: request.penetration_tolerance,
    };
    if !(options.support_tolerance >= 0.0 && options.penetration_tolerance >= 0.0) {
        errln!("error: tolerances must be non-negative numbers of metres");
        return exit::USAGE;
    }
    let Loaded {
        scene,
        domain,
        database,
    } = match load_scene(&request.source) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let found = violations(&scene.graph, &database, &options);
    if let Some(path) = &request.dot {
        if let Err(error) = write_atomic(path, scene_dot(&scene.graph).as_bytes()) {
            errln!("error: cannot write {}: {error}", path.display());
            return exit::OUTPUT_ERROR;
        }
    }
    if let Some(path) = &request.symbolic_domain {
        let text = print_domain(&symbolic_domain(&domain));
        if let Err(error) = write_atomic(path, text.as_bytes()) {
            errln!("error: cannot write {}: {error}", path.display());
            return exit::OUTPUT_ERROR;
        }
    }
    let valid = found.is_empty();
    if request.symbolic {
        out!(
            "{}",
            print_problem(&write_problem(&scene, &database, PoseFluents::Omit))
        );
    } else if request.json {
        let report = SceneReport::new(&scene, &database, found);
        match serde_json::to_string_pretty(&report) {
            Ok(text) => outln!("{text}"),
            Err(error) => {
                errln!("error: cannot write JSON: {error}");
                return exit::INPUT_ERROR;
            }
        }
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
    if valid {
        exit::SUCCESS
    } else {
        exit::INVALID
    }
}

fn resources(request: &SceneSource) -> Result<(GeometryDb, super::input::Loaded), String> {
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
        Some(path) => GeometryDb::load(path).map_err(|error| error.to_string())?,
        None => GeometryDb::bundled(),
    };
    Ok((database, domain_file))
}

fn report_error(source: &SourceFile, error: &SceneError) {
    match error.span().filter(|span| span.end > span.start) {
        Some(span) => {
            let at = source.location(span.start);
            errln!("{}:{}:{}: error: {error}", source.name, at.line, at.column);
            errln!("  | {}", source.line_text(at.line).trim_end());
        }
        None => errln!("{}: error: {error}", source.name),
    }
}
