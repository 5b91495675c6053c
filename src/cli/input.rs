//! Reading the files a command is given: PDDL domains and problems, plans and cameras. Faults
//! come back as [`CliError`]s, located ones already drawn for people.

use super::diagnostics::{more_line, render, MAX_PER_FILE};
use super::error::CliError;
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

/// A file's bytes; a file that cannot be read is an input error.
fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path)
        .map_err(|error| CliError::Input(format!("{}: cannot read: {error}", path.display())))
}

/// Reads a file as text; bytes that are not UTF-8 are a drawn diagnostic.
pub fn read_text(path: &Path) -> Result<SourceFile, CliError> {
    SourceFile::from_bytes(path.display().to_string(), read_bytes(path)?)
        .map_err(|(source, diagnostic)| drawn(&source, &[diagnostic]))
}

/// Reads and parses a PDDL file; text that is not UTF-8 is a parse failure, for `apf check` to
/// report beside the other files.
pub fn load(path: &Path) -> Result<Loaded, CliError> {
    Ok(
        match SourceFile::from_bytes(path.display().to_string(), read_bytes(path)?) {
            Ok(source) => {
                let parsed = parse(&source.text);
                Loaded { source, parsed }
            }
            Err((source, diagnostic)) => Loaded {
                source,
                parsed: Err(diagnostic),
            },
        },
    )
}

/// Diagnostics as miette draws them: the first [`MAX_PER_FILE`], then one line counting the
/// rest (a bad file can hold a hundred thousand faults; nobody reads past the first).
pub fn draw_diagnostics(source: &SourceFile, diagnostics: &[Diagnostic]) -> String {
    let shown = diagnostics.len().min(MAX_PER_FILE);
    let mut text: String = diagnostics[..shown]
        .iter()
        .map(|diagnostic| render(diagnostic, source))
        .collect();
    if shown < diagnostics.len() {
        text.push_str(&more_line(source, &diagnostics[shown..]));
    }
    text
}

/// The diagnostics of a file as an input error.
pub fn drawn(source: &SourceFile, diagnostics: &[Diagnostic]) -> CliError {
    CliError::Diagnostics(draw_diagnostics(source, diagnostics))
}

/// Reads, parses and checks a domain and a problem; warnings are left to `apf check`.
pub fn load_task(domain_path: &Path, problem_path: &Path) -> Result<(Domain, Problem), CliError> {
    let domain_file = load(domain_path)?;
    load_task_with(domain_file, problem_path).map(|(domain, problem, _)| (domain, problem))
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
) -> Result<(Domain, Problem, SourceFile), CliError> {
    let problem_file = load(problem_path)?;
    let domain = match domain_file.parsed {
        Ok(PddlFile::Domain(domain)) => domain,
        Ok(PddlFile::Problem(_)) => {
            return Err(CliError::Input(format!(
                "{}: is a problem, not a domain",
                domain_file.source.name
            )))
        }
        Err(diagnostic) => return Err(drawn(&domain_file.source, &[diagnostic])),
    };
    let problem = match problem_file.parsed {
        Ok(PddlFile::Problem(problem)) => problem,
        Ok(PddlFile::Domain(_)) => {
            return Err(CliError::Input(format!(
                "{}: is a domain, not a problem",
                problem_file.source.name
            )))
        }
        Err(diagnostic) => return Err(drawn(&problem_file.source, &[diagnostic])),
    };
    let errors = |diagnostics: Vec<Diagnostic>| -> Vec<Diagnostic> {
        diagnostics
            .into_iter()
            .filter(Diagnostic::is_error)
            .collect()
    };
    let domain_errors = errors(check_domain(&domain));
    let problem_errors = errors(check_problem(&domain, &problem));
    if domain_errors.is_empty() && problem_errors.is_empty() {
        Ok((domain, problem, problem_file.source))
    } else {
        Err(CliError::Diagnostics(
            draw_diagnostics(&domain_file.source, &domain_errors)
                + &draw_diagnostics(&problem_file.source, &problem_errors),
        ))
    }
}

/// The camera of a file (TOML, or a ROS camera_info YAML), or the bundled Kinect when none is
/// given.
pub fn load_camera(path: Option<&Path>) -> Result<apf::sensor::Camera, CliError> {
    match path {
        Some(path) => apf::sensor::Camera::load(path).map_err(CliError::input),
        None => Ok(apf::sensor::Camera::kinect_pr2()),
    }
}
