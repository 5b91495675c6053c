//! `apf._apf`: the Python extension. Planning and validation of PDDL tasks, the axiomatic
//! particle filter on a depth image, and tabletop scenes, each a thin call into the library;
//! faults come back as Python exceptions that carry the diagnostics.

use apf::filter::{FactoredBelief, FilterConfig, KnownObject, Model};
use apf::geometry::GeometryDb;
use apf::render::Renderer;
use apf::scene::{read_scene, write_problem, PoseFluents};
use apf::sensor::{Camera, DepthImage};
use apf_pddl::heuristics::HeuristicKind;
use apf_pddl::plan::{parse_plan, write_plan, Cost};
use apf_pddl::planner::{solve, Options, PlannerError};
use apf_pddl::search::{Outcome, SearchKind};
use apf_pddl::validate::{validate as validate_plan, Verdict};
use apf_pddl::{
    check_domain, check_problem, parse, Diagnostic, Domain, PddlFile, Problem, SourceFile,
};
use pyo3::buffer::PyBuffer;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::time::Duration;

create_exception!(_apf, ApfError, PyException, "Anything apf refuses.");
create_exception!(
    _apf,
    PddlError,
    ApfError,
    "PDDL that does not parse or check; `.diagnostics` lists each fault as `file:line:col: error: ...`."
);
create_exception!(
    _apf,
    InputError,
    ApfError,
    "Unreadable files or bad data (an image, a camera, a scene)."
);
create_exception!(
    _apf,
    UnsupportedError,
    ApfError,
    "A construct the planner or the heuristic does not support."
);

/// A PDDL error carrying its diagnostics, one line each.
fn pddl_error(py: Python<'_>, source: &SourceFile, diagnostics: &[Diagnostic]) -> PyErr {
    let lines: Vec<String> = diagnostics.iter().map(|d| d.one_line(source)).collect();
    let error = PddlError::new_err(lines.first().cloned().unwrap_or_default());
    // Setting an attribute on a fresh exception instance cannot fail in practice; were it to,
    // the message still names the first fault.
    let _ = error.value(py).setattr("diagnostics", lines);
    error
}

/// PDDL text as given, or read from a path: text is what starts with `(` or `;`.
fn source(name: &str, text_or_path: &str) -> PyResult<SourceFile> {
    let trimmed = text_or_path.trim_start();
    if trimmed.is_empty() || trimmed.starts_with('(') || trimmed.starts_with(';') {
        return Ok(SourceFile::new(name, text_or_path));
    }
    let text = std::fs::read_to_string(text_or_path)
        .map_err(|e| InputError::new_err(format!("{text_or_path}: cannot read: {e}")))?;
    Ok(SourceFile::new(text_or_path, text))
}

fn load_task(py: Python<'_>, domain: &str, problem: &str) -> PyResult<(Domain, Problem)> {
    let domain_source = source("<domain>", domain)?;
    let problem_source = source("<problem>", problem)?;
    let domain = match parse(&domain_source.text) {
        Ok(PddlFile::Domain(domain)) => domain,
        Ok(PddlFile::Problem(_)) => {
            return Err(PddlError::new_err("the domain given is a problem"))
        }
        Err(diagnostic) => return Err(pddl_error(py, &domain_source, &[diagnostic])),
    };
    let problem = match parse(&problem_source.text) {
        Ok(PddlFile::Problem(problem)) => problem,
        Ok(PddlFile::Domain(_)) => return Err(PddlError::new_err("the problem given is a domain")),
        Err(diagnostic) => return Err(pddl_error(py, &problem_source, &[diagnostic])),
    };
    let errors = |found: Vec<Diagnostic>| -> Vec<Diagnostic> {
        found.into_iter().filter(Diagnostic::is_error).collect()
    };
    let domain_errors = errors(check_domain(&domain));
    if !domain_errors.is_empty() {
        return Err(pddl_error(py, &domain_source, &domain_errors));
    }
    let problem_errors = errors(check_problem(&domain, &problem));
    if !problem_errors.is_empty() {
        return Err(pddl_error(py, &problem_source, &problem_errors));
    }
    Ok((domain, problem))
}

fn cost_value(cost: Cost) -> f64 {
    match cost {
        Cost::Unit(steps) => steps as f64,
        Cost::General(cost) => cost,
    }
}

/// The outcome of planning.
#[pyclass(frozen, get_all, module = "apf")]
struct PlanResult {
    /// `solved`, `unsolvable`, `incomplete`, `out-of-time` or `out-of-memory`.
    outcome: String,
    /// Fast Downward's exit code for the outcome (0, 11, 12, 23, 22).
    exit_code: u8,
    /// The plan's steps, `(action arg ...)` each; empty unless solved.
    steps: Vec<String>,
    /// The plan's cost (the number of steps for unit-cost tasks).
    cost: f64,
    /// The heuristic used.
    heuristic: String,
    /// The search used.
    search: String,
    /// States expanded.
    expanded: u64,
    /// The plan in IPC format, cost line included.
    text: String,
}

#[pymethods]
impl PlanResult {
    fn __repr__(&self) -> String {
        format!(
            "PlanResult(outcome={:?}, steps={}, cost={})",
            self.outcome,
            self.steps.len(),
            self.cost
        )
    }
}

fn outcome_name(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Solved => "solved",
        Outcome::Unsolvable => "unsolvable",
        Outcome::Incomplete => "incomplete",
        Outcome::OutOfTime => "out-of-time",
        Outcome::OutOfMemory => "out-of-memory",
    }
}

/// Plans a PDDL task: `domain` and `problem` are PDDL text or paths.
#[pyfunction]
#[pyo3(signature = (domain, problem, search = "astar", heuristic = None, time_limit = None, weight = 5))]
fn plan(
    py: Python<'_>,
    domain: &str,
    problem: &str,
    search: &str,
    heuristic: Option<&str>,
    time_limit: Option<f64>,
    weight: u64,
) -> PyResult<PlanResult> {
    let search: SearchKind = search.parse().map_err(PyValueError::new_err)?;
    let heuristic: Option<HeuristicKind> = heuristic
        .map(str::parse)
        .transpose()
        .map_err(PyValueError::new_err)?;
    let time_limit = time_limit
        .map(|seconds| {
            Duration::try_from_secs_f64(seconds).map_err(|_| {
                PyValueError::new_err("time_limit must be a finite number of seconds, zero or more")
            })
        })
        .transpose()?;
    let (domain, problem) = load_task(py, domain, problem)?;
    let options = Options {
        search,
        heuristic,
        weight,
        time_limit,
        ..Options::default()
    };
    let solution = solve(&domain, &problem, &options).map_err(|error| match error {
        // A cost that is not a whole number is a construct apf lacks, as Fast Downward does.
        PlannerError::Ground(
            apf_pddl::ground::GroundError::Unsupported(_)
            | apf_pddl::ground::GroundError::BadCost { .. },
        )
        | PlannerError::Heuristic(_) => UnsupportedError::new_err(error.to_string()),
        PlannerError::Ground(_) => InputError::new_err(error.to_string()),
    })?;
    Ok(PlanResult {
        outcome: outcome_name(solution.outcome).into(),
        exit_code: solution.outcome.exit_code(),
        steps: solution
            .plan
            .steps
            .iter()
            .map(ToString::to_string)
            .collect(),
        cost: cost_value(solution.cost),
        heuristic: solution.heuristic.name().into(),
        search: search.name().into(),
        expanded: solution.statistics.expanded as u64,
        text: write_plan(&solution.plan, solution.cost),
    })
}

/// A plan's verdict.
#[pyclass(frozen, get_all, module = "apf")]
struct Validation {
    /// Whether every step applies and the goal holds at the end.
    valid: bool,
    /// The cost of a valid plan.
    cost: Option<f64>,
    /// Its number of steps.
    steps: Option<usize>,
    /// Why an invalid plan fails: the first failing step and exactly why.
    fault: Option<String>,
}

#[pymethods]
impl Validation {
    fn __bool__(&self) -> bool {
        self.valid
    }

    fn __repr__(&self) -> String {
        match &self.fault {
            None => format!(
                "Validation(valid=True, cost={})",
                self.cost.map_or("None".into(), |c| c.to_string())
            ),
            Some(fault) => format!("Validation(valid=False, fault={fault:?})"),
        }
    }
}

/// Validates a plan (IPC text or a path) on a task, as VAL does.
#[pyfunction]
fn validate(py: Python<'_>, domain: &str, problem: &str, plan: &str) -> PyResult<Validation> {
    let (domain, problem) = load_task(py, domain, problem)?;
    let plan_source = source("<plan>", plan)?;
    let steps = parse_plan(&plan_source.text).map_err(|d| pddl_error(py, &plan_source, &[d]))?;
    Ok(match validate_plan(&domain, &problem, &steps) {
        Verdict::Valid { cost, steps } => Validation {
            valid: true,
            cost: Some(cost_value(cost)),
            steps: Some(steps),
            fault: None,
        },
        Verdict::Invalid(fault) => Validation {
            valid: false,
            cost: None,
            steps: None,
            fault: Some(fault.to_string()),
        },
    })
}

/// The filter's answer for one depth image.
#[pyclass(frozen, get_all, module = "apf")]
struct Estimate {
    /// The MAP graph class.
    map_graph: String,
    /// Its posterior probability.
    probability: f64,
    /// Whether the filter converged.
    converged: bool,
    /// Whether the estimate explains the image (the fit is good).
    good_fit: bool,
    /// Graph hypotheses with their probabilities, the MAP first.
    hypotheses: Vec<(String, f64)>,
    /// Each object's world position (metres, centre of the base).
    poses: BTreeMap<String, (f64, f64, f64)>,
    /// Each object's position spread (standard deviation, metres).
    spreads: BTreeMap<String, f64>,
    /// The MAP state as a tabletop PDDL problem, ready for `plan`.
    pddl: String,
}

#[pymethods]
impl Estimate {
    fn __repr__(&self) -> String {
        format!(
            "Estimate(p={:.3}, map_graph={:?})",
            self.probability, self.map_graph
        )
    }
}

/// A depth image from a 2-D array: `uint16` in millimetres or `float32` in metres, 0 = none.
fn depth_image(py: Python<'_>, depth: &Bound<'_, PyAny>) -> PyResult<DepthImage> {
    let (shape, metres): (Vec<usize>, Vec<f32>) = if let Ok(buffer) = PyBuffer::<u16>::get(depth) {
        (
            buffer.shape().to_vec(),
            buffer
                .to_vec(py)?
                .into_iter()
                .map(|mm| mm as f32 / 1000.0)
                .collect(),
        )
    } else if let Ok(buffer) = PyBuffer::<f32>::get(depth) {
        (buffer.shape().to_vec(), buffer.to_vec(py)?)
    } else {
        return Err(InputError::new_err(
            "depth must be a 2-D array of uint16 millimetres or float32 metres",
        ));
    };
    let [height, width] = shape[..] else {
        return Err(InputError::new_err(format!(
            "depth must be 2-D (height, width); its shape is {shape:?}"
        )));
    };
    DepthImage::from_metres(width as u32, height as u32, metres)
        .map_err(|e| InputError::new_err(e.to_string()))
}

fn camera(path: Option<&str>) -> PyResult<Camera> {
    match path {
        Some(path) => {
            Camera::load(std::path::Path::new(path)).map_err(|e| InputError::new_err(e.to_string()))
        }
        None => Ok(Camera::kinect_pr2()),
    }
}

/// Estimates the scene graph from a depth image at the camera's resolution.
#[pyfunction]
#[pyo3(signature = (depth, objects, camera_file = None, optional = vec![], held = vec![], robot = "pr2", particles = 100, max_iterations = 30, seed = 0, downsample = 4))]
#[allow(clippy::too_many_arguments)]
fn estimate(
    py: Python<'_>,
    depth: &Bound<'_, PyAny>,
    objects: Vec<String>,
    camera_file: Option<&str>,
    optional: Vec<String>,
    held: Vec<String>,
    robot: &str,
    particles: usize,
    max_iterations: usize,
    seed: u64,
    downsample: u32,
) -> PyResult<Estimate> {
    if !(1..=64).contains(&downsample) || particles == 0 {
        return Err(PyValueError::new_err(
            "downsample must lie in 1..=64 and particles be at least 1",
        ));
    }
    let database = GeometryDb::bundled();
    let mut known = Vec::new();
    for (specs, is_optional, is_held) in [
        (&objects, false, false),
        (&optional, true, false),
        (&held, false, true),
    ] {
        for spec in specs {
            let object = KnownObject::from_spec(spec, &database).map_err(InputError::new_err)?;
            known.push(KnownObject {
                optional: is_optional,
                held_by: is_held.then(|| robot.to_string()),
                ..object
            });
        }
    }
    if known.is_empty() {
        return Err(InputError::new_err("no objects: name what is on the table"));
    }
    let camera = camera(camera_file)?;
    let image = depth_image(py, depth)?;
    if (image.width(), image.height()) != (camera.intrinsics.width, camera.intrinsics.height) {
        return Err(InputError::new_err(format!(
            "the depth image is {} x {}, the camera's {} x {}",
            image.width(),
            image.height(),
            camera.intrinsics.width,
            camera.intrinsics.height
        )));
    }
    let observed = image.downsampled(downsample);
    let table = "table-top";
    let renderer = Renderer::new(camera.downsampled(downsample), &database, table)
        .map_err(|e| InputError::new_err(e.to_string()))?;
    let config = FilterConfig {
        particles_per_graph: particles,
        max_iterations,
        seed,
        downsample,
        ..FilterConfig::default()
    };
    let model = Model::new(
        known,
        vec![robot.to_string()],
        &database,
        table,
        renderer,
        config.validity,
    )
    .map_err(|e| InputError::new_err(e.to_string()))?;
    let mut belief = FactoredBelief::new(model, config, observed)
        .map_err(|e| InputError::new_err(e.to_string()))?;
    let estimate = belief.run(|_| {});
    let scene = apf::scene::Scene {
        name: "estimate".into(),
        graph: estimate.scene_graph(belief.model()),
        goal: apf::pddl::ast::Formula::and(vec![]),
    };
    Ok(Estimate {
        map_graph: estimate.map_class().to_string(),
        probability: estimate.map_probability(),
        converged: estimate.converged,
        good_fit: estimate.fit.good,
        hypotheses: estimate
            .posterior
            .iter()
            .map(|g| (g.class.to_string(), g.probability))
            .collect(),
        poses: estimate
            .objects
            .iter()
            .map(|o| (o.name.clone(), (o.world[0], o.world[1], o.world[2])))
            .collect(),
        spreads: estimate
            .objects
            .iter()
            .map(|o| (o.name.clone(), o.spread))
            .collect(),
        pddl: apf::pddl::print_problem(&write_problem(
            &scene,
            &database,
            PoseFluents::PositionsOnly,
        )),
    })
}

/// A tabletop scene: objects, their relations (`on`, `in`, `has`) and poses.
#[pyclass(module = "apf")]
struct Scene {
    scene: apf::scene::Scene,
}

#[pymethods]
impl Scene {
    /// Reads a scene from a tabletop problem (PDDL text or a path).
    #[staticmethod]
    fn read(py: Python<'_>, problem: &str) -> PyResult<Scene> {
        let problem_source = source("<problem>", problem)?;
        let parsed = apf::pddl::parse_problem(&problem_source.text)
            .map_err(|d| pddl_error(py, &problem_source, &[d]))?;
        let scene = read_scene(&parsed, &GeometryDb::bundled())
            .map_err(|e| InputError::new_err(format!("{}: {e}", problem_source.name)))?;
        Ok(Scene { scene })
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> String {
        self.scene.name.clone()
    }

    /// The objects' names.
    #[getter]
    fn objects(&self) -> Vec<String> {
        let graph = &self.scene.graph;
        graph
            .objects()
            .map(|id| graph.name(id).to_string())
            .collect()
    }

    /// Each object's parent and relation: `{"block1": ("on", "block2"), ...}`.
    #[getter]
    fn relations(&self) -> BTreeMap<String, (String, String)> {
        let graph = &self.scene.graph;
        graph
            .objects()
            .filter_map(|id| {
                let (parent, relation) = graph.parent(id)?;
                Some((
                    graph.name(id).to_string(),
                    (relation.to_string(), graph.name(parent).to_string()),
                ))
            })
            .collect()
    }

    /// The scene as a tabletop PDDL problem; without poses for planners without numbers.
    #[pyo3(signature = (poses = true))]
    fn write(&self, poses: bool) -> String {
        let fluents = if poses {
            PoseFluents::Include
        } else {
            PoseFluents::Omit
        };
        apf::pddl::print_problem(&write_problem(&self.scene, &GeometryDb::bundled(), fluents))
    }

    /// The depth image the camera sees of the scene, in millimetres (0 = no reading), row by
    /// row; through the simulated Kinect unless `ideal`.
    #[pyo3(signature = (camera_file = None, ideal = false, seed = 0))]
    fn render_depth(
        &self,
        camera_file: Option<&str>,
        ideal: bool,
        seed: u64,
    ) -> PyResult<Vec<Vec<u16>>> {
        let database = GeometryDb::bundled();
        let camera = camera(camera_file)?;
        let graph = &self.scene.graph;
        let table = graph.geometry_name(graph.table()).unwrap_or("table-top");
        let renderer = Renderer::new(camera, &database, table)
            .map_err(|e| InputError::new_err(e.to_string()))?;
        let rendered = renderer.render_scene(graph, &database);
        let image = if ideal {
            rendered
        } else {
            apf::sensor::KinectNoise::default().apply(&rendered, &camera, seed)
        };
        let width = image.width() as usize;
        Ok(image
            .data()
            .chunks(width.max(1))
            .map(|row| {
                row.iter()
                    .map(|m| (m * 1000.0).round().clamp(0.0, 65535.0) as u16)
                    .collect()
            })
            .collect())
    }

    /// The scene as JSON (objects, relations, poses, world poses, validity).
    fn to_json(&self) -> PyResult<String> {
        let database = GeometryDb::bundled();
        let violations = apf::scene::violations(&self.scene.graph, &database, &Default::default());
        let report = apf::report::SceneReport::new(&self.scene, &database, violations);
        serde_json::to_string_pretty(&report).map_err(|e| ApfError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?}, objects={:?})", self.scene.name, self.objects())
    }
}

#[pymodule]
fn _apf(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add_function(wrap_pyfunction!(plan, module)?)?;
    module.add_function(wrap_pyfunction!(validate, module)?)?;
    module.add_function(wrap_pyfunction!(estimate, module)?)?;
    module.add_class::<PlanResult>()?;
    module.add_class::<Validation>()?;
    module.add_class::<Estimate>()?;
    module.add_class::<Scene>()?;
    module.add("ApfError", py.get_type::<ApfError>())?;
    module.add("PddlError", py.get_type::<PddlError>())?;
    module.add("InputError", py.get_type::<InputError>())?;
    module.add("UnsupportedError", py.get_type::<UnsupportedError>())?;
    Ok(())
}
