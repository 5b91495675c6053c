//! Reading the files a command is given: PDDL domains and problems, and plans, with their
//! diagnostics printed for people.

use super::diagnostics::{more_line, render, MAX_PER_FILE};
use super::exit;
use super::output::{err, errln};
use apf_pddl::{
    check_domain, check_problem, parse, Diagnostic, Domain, PddlFile, Problem, SourceFile,
};
use std::path::Path;

/// A file read and parsed, or the reason it could not be.
pub struct Loaded {
    /// The text, for showing diagnostics.
    pub source: SourceFile,
    /// The parse result.
    pub parsed: Result<PddlFile, Diagnostic>,
}

/// Reads a file as text; bytes that are not UTF-8 come back as a located diagnostic.
pub fn read_source(path: &Path) -> Result<Result<SourceFile, (SourceFile, Diagnostic)>, String> {
    let bytes =
        std::fs::read(path).map_err(|error| format!("{}: cannot read: {error}", path.display()))?;
    Ok(SourceFile::from_bytes(path.display().to_string(), bytes))
}

/// Reads and parses a PDDL file.
pub fn load(path: &Path) -> Result<Loaded, String> {
    Ok(match read_source(path)? {
        Ok(source) => {
            let parsed = parse(&source.text);
            Loaded { source, parsed }
        }
        Err((source, diagnostic)) => Loaded {
            source,
            parsed: Err(diagnostic),
        },
    })
}

/// Prints diagnostics on stderr, as miette draws them: the first [`MAX_PER_FILE`], then one line
/// counting the rest (a bad file can hold a hundred thousand faults; nobody reads past the first).
pub fn print_diagnostics(source: &SourceFile, diagnostics: &[Diagnostic]) {
    let shown = diagnostics.len().min(MAX_PER_FILE);
    for diagnostic in &diagnostics[..shown] {
        err!("{}", render(diagnostic, source));
    }
    if shown < diagnostics.len() {
        err!("{}", more_line(source, &diagnostics[shown..]));
    }
}

/// Reads, parses and checks a domain and a problem. On any error prints it and returns the exit
/// code to end with; warnings are left to `apf check`.
pub fn load_task(domain_path: &Path, problem_path: &Path) -> Result<(Domain, Problem), u8> {
    let domain_file = load(domain_path).map_err(fail)?;
    load_task_with(domain_file, problem_path).map(|(domain, problem, _)| (domain, problem))
}

fn fail(message: String) -> u8 {
    errln!("error: {message}");
    exit::INPUT_ERROR
}

/// A domain given as text (a bundled one), loaded as [`load`] would a file.
pub fn load_text(name: &str, text: &str) -> Loaded {
    let source = SourceFile::new(name, text);
    let parsed = parse(&source.text);
    Loaded { source, parsed }
}

/// As [`load_task`], with the domain already read; also returns the problem's source, for
/// pointing at places in it.
pub fn load_task_with(
    domain_file: Loaded,
    problem_path: &Path,
) -> Result<(Domain, Problem, SourceFile), u8> {
    let problem_file = load(problem_path).map_err(fail)?;
    let domain = match domain_file.parsed {
        Ok(PddlFile::Domain(domain)) => domain,
        Ok(PddlFile::Problem(_)) => {
            return Err(fail(format!(
                "{}: is a problem, not a domain",
                domain_file.source.name
            )))
        }
        Err(diagnostic) => {
            print_diagnostics(&domain_file.source, &[diagnostic]);
            return Err(exit::INPUT_ERROR);
        }
    };
    let problem = match problem_file.parsed {
        Ok(PddlFile::Problem(problem)) => problem,
        Ok(PddlFile::Domain(_)) => {
            return Err(fail(format!(
                "{}: is a domain, not a problem",
                problem_file.source.name
            )))
        }
        Err(diagnostic) => {
            print_diagnostics(&problem_file.source, &[diagnostic]);
            return Err(exit::INPUT_ERROR);
        }
    };
    let errors = |diagnostics: Vec<Diagnostic>| -> Vec<Diagnostic> {
        diagnostics
            .into_iter()
            .filter(Diagnostic::is_error)
            .collect()
    };
    let domain_errors = errors(check_domain(&domain));
    let problem_errors = errors(check_problem(&domain, &problem));
    print_diagnostics(&domain_file.source, &domain_errors);
    print_diagnostics(&problem_file.source, &problem_errors);
    if domain_errors.is_empty() && problem_errors.is_empty() {
        Ok((domain, problem, problem_file.source))
    } else {
        Err(exit::INPUT_ERROR)
    }
}

/// The camera of a file (TOML, or a ROS camera_info YAML), or the bundled Kinect when none is
/// given; an unusable file is printed and ends the command with exit 31.
pub fn load_camera(path: Option<&Path>) -> Result<apf::sensor::Camera, u8> {
    match path {
        Some(path) => apf::sensor::Camera::load(path).map_err(|error| {
            errln!("error: {error}");
            exit::INPUT_ERROR
        }),
        None => Ok(apf::sensor::Camera::kinect_pr2()),
    }
}
