//! `apf check FILE...`: parse and check domains and problems, print `ok` or the diagnostics.

use super::error::{code, CliError, CliResult};
use super::exit;
use super::input::{draw_diagnostics, load, Loaded};
use super::output::{err, errln, outln};
use apf_pddl::{check_domain, check_problem, Diagnostic, Domain, PddlFile, SourceFile};
use std::path::{Path, PathBuf};

/// The domain file Fast Downward's driver would pair with `problem`.
fn sibling_domain(problem: &Path) -> Option<PathBuf> {
    let folder = problem.parent().unwrap_or(Path::new("."));
    let file_name = problem.file_name()?.to_str()?;
    [
        format!("domain_{file_name}"),
        file_name.replace(".pddl", "-domain.pddl"),
        "domain.pddl".to_string(),
    ]
    .into_iter()
    .map(|candidate| folder.join(candidate))
    .find(|candidate| candidate.is_file() && candidate != problem)
}

/// Prints each diagnostic; returns how many errors and warnings there were.
fn report(source: &SourceFile, diagnostics: &[Diagnostic], deny_warnings: bool) -> (usize, usize) {
    err!("{}", draw_diagnostics(source, diagnostics));
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = diagnostics.len() - errors;
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    if errors > 0 || (deny_warnings && warnings > 0) {
        outln!(
            "{}: {errors} error{}, {warnings} warning{}",
            source.name,
            plural(errors),
            plural(warnings)
        );
    } else if warnings > 0 {
        outln!(
            "{}: ok ({warnings} warning{})",
            source.name,
            plural(warnings)
        );
    } else {
        outln!("{}: ok", source.name);
    }
    (errors, warnings)
}

/// Runs the subcommand: 0 every file clean, 31 any fault (each file's diagnostics are the
/// command's report, printed as it goes, so a bad file does not hide the next one's).
pub fn run(files: &[PathBuf], deny_warnings: bool) -> CliResult {
    let mut failed = false;
    let mut loaded = Vec::new();
    for path in files {
        match load(path) {
            Ok(file) => loaded.push(file),
            Err(error) => {
                errln!("error: {error}");
                failed = true;
            }
        }
    }
    // Domains first, so problems given before their domain still find it.
    let (domain_files, problems): (Vec<Loaded>, Vec<Loaded>) = loaded
        .into_iter()
        .partition(|file| !matches!(file.parsed, Ok(PddlFile::Problem(_))));
    // Each domain that was given, with whether it checked clean.
    let mut domains: Vec<(&Domain, &str, bool)> = Vec::new();
    for file in &domain_files {
        let diagnostics = match &file.parsed {
            Ok(PddlFile::Domain(domain)) => check_domain(domain),
            Ok(PddlFile::Problem(_)) => Vec::new(),
            Err(diagnostic) => vec![diagnostic.clone()],
        };
        let (errors, warnings) = report(&file.source, &diagnostics, deny_warnings);
        failed |= errors > 0 || (deny_warnings && warnings > 0);
        if let Ok(PddlFile::Domain(domain)) = &file.parsed {
            domains.push((domain, &file.source.name, errors == 0));
        }
    }
    let parse_failed = domain_files.iter().any(|file| file.parsed.is_err());
    for file in &problems {
        let Ok(PddlFile::Problem(problem)) = &file.parsed else {
            continue;
        };
        // The domain the problem names, else the first one given, else the one beside it.
        let given = domains
            .iter()
            .find(|(domain, _, _)| domain.name == problem.domain)
            .or(domains.first());
        let sibling;
        let domain = match given {
            Some((domain, _, true)) => Ok(*domain),
            Some((_, name, false)) => Err(format!("its domain {name} has errors")),
            None if parse_failed => Err("the domain given does not parse".to_string()),
            None => {
                sibling = find_sibling_domain(Path::new(&file.source.name));
                sibling.as_ref().map_err(Clone::clone)
            }
        };
        let domain = match domain {
            Ok(domain) => domain,
            Err(message) => {
                errln!("error: {}: not checked: {message}", file.source.name);
                outln!("{}: not checked", file.source.name);
                failed = true;
                continue;
            }
        };
        let (errors, warnings) =
            report(&file.source, &check_problem(domain, problem), deny_warnings);
        failed |= errors > 0 || (deny_warnings && warnings > 0);
    }
    code(if failed {
        exit::INPUT_ERROR
    } else {
        exit::SUCCESS
    })
}

/// Loads the domain beside a problem given without one; it must parse and check clean.
fn find_sibling_domain(problem: &Path) -> Result<Domain, String> {
    let path = sibling_domain(problem)
        .ok_or("no domain given, and no domain.pddl beside the problem to check it against")?;
    let file = load(&path).map_err(|error: CliError| error.to_string())?;
    match file.parsed {
        Ok(PddlFile::Domain(domain)) if !check_domain(&domain).iter().any(Diagnostic::is_error) => {
            Ok(domain)
        }
        Ok(PddlFile::Domain(_)) | Err(_) => Err(format!(
            "its domain {} has errors (run `apf check {}`)",
            path.display(),
            path.display()
        )),
        Ok(PddlFile::Problem(_)) => Err(format!("{} is a problem, not a domain", path.display())),
    }
}
