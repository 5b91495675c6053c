//! Command-line interface: argument parsing (clap) and one module per subcommand.

mod check;
mod diagnostics;
mod error;
mod estimate;
mod input;
pub mod memory;
mod output;
mod plan;
mod render;
mod replay;
mod run;
mod scene;
mod sensor;
mod validate;
mod values;

use clap::{Parser, Subcommand};
use error::{CliError, CliResult};
use output::{err, errln, out};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit codes shared by every subcommand (Fast Downward's driver conventions where they apply).
pub mod exit {
    /// Success.
    pub const SUCCESS: u8 = 0;
    /// A negative verdict (`validate`: the plan is invalid).
    pub const INVALID: u8 = 1;
    /// Bad command-line usage (clap uses this code too).
    pub const USAGE: u8 = 2;
    /// Unreadable file, PDDL syntax or semantic error.
    pub const INPUT_ERROR: u8 = 31;
    /// A construct the planner or the chosen heuristic does not support.
    pub const UNSUPPORTED: u8 = 34;
    /// Output failed: stdout, stderr or an output file could not be written (a full disk, a
    /// missing folder). `EX_IOERR` of `sysexits.h`; Fast Downward's driver has no such code.
    pub const OUTPUT_ERROR: u8 = 74;
}

/// apf: the Axiomatic Particle Filter and its PDDL toolkit.
#[derive(Parser)]
#[command(name = "apf", version, about, long_about = None)]
#[command(
    after_help = "Exit codes: 0 success, 1 negative verdict (invalid plan or scene), 2 usage error, 11 unsolvable, 12 no plan found, 22 out of memory, 23 out of time, 31 input error (unreadable file, PDDL syntax or semantic error, bad scene data), 34 unsupported, 74 output error (stdout, stderr or an output file could not be written)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and check PDDL domains and problems; diagnostics name file:line:col.
    ///
    /// Each problem is checked against the domain it names among those given (else the first one
    /// given); with no domain given, against `domain.pddl` (or `domain_<problem>`) beside it, as
    /// Fast Downward's driver finds it. Diagnostics go to stderr, one `FILE: ok` line per clean file
    /// to stdout.
    Check {
        /// Domain and problem files, the domain first.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Report warnings as errors (exit 31 when there is any).
        #[arg(long)]
        deny_warnings: bool,
    },
    /// Plan: ground the task, search, print an IPC plan on stdout and statistics on stderr.
    ///
    /// Exit codes as Fast Downward's driver: 0 solved, 11 unsolvable (space exhausted), 12 no
    /// plan and no proof, 22 out of memory, 23 out of time, 31 bad input, 34 unsupported.
    Plan(plan::Request),
    /// Show the scene a tabletop problem describes: the tree with world poses, and validity.
    ///
    /// Reads the problem through the PDDL checker, builds the scene graph, and checks it:
    /// one parent per object and no cycle, `clear` and `handempty` as the relations imply,
    /// children supported by or inside their parent, no two objects interpenetrating, at most
    /// one object per hand. Exit 0 valid, 1 invalid (each violation listed), 31 bad input.
    Scene(scene::Request),
    /// Render the depth image a camera sees of a scene; optionally through the simulated
    /// Kinect, optionally scored against an observed depth image.
    ///
    /// Exit 0 rendered, 1 the axioms describe no valid scene graph, 2 nothing asked for, 31
    /// bad input (scene, camera, observed image: wrong size, not 16-bit grayscale, truncated,
    /// no valid pixel).
    Render(render::Request),
    /// Estimate the scene from a depth image (a PNG, float TIFF or .npy file, or a frame of a
    /// ROS 2 bag): a belief over scene graphs (the axiomatic particle filter); prints the depth
    /// unit, the camera pose and the table used, the MAP graph, its probability, the runner-up
    /// hypotheses and poses; with --out, writes estimate.pddl (ready for `apf plan`),
    /// estimate.json, PNGs, a convergence plot, the MAP graph as DOT and a fitted table.toml.
    ///
    /// Exit 0 estimated (converged or not: the summary and JSON say which), 2 usage error, 31
    /// bad input (no objects, unknown geometry, an unreadable or wrong-sized image, no valid
    /// pixel, a bad camera; bad sensor input: no plausible depth unit, a pose quaternion not of
    /// unit length, a bag without the topic or with another encoding).
    Estimate(estimate::Request),
    /// Run the closed loop in the simulated world: observe, estimate, plan, act, replan,
    /// until the goal holds; then check the ground truth.
    ///
    /// The world is the problem's scene, seen through the simulated Kinect; its robot executes
    /// picks and places with placement noise, optional grasp failures and surprises. Exit 0 the
    /// goal holds in the ground truth, 1 it does not, 2 usage error, 31 bad input.
    Run(run::Request),
    /// The cluttered Tower of Colgate, end to end, with a report in `apf-demo/`.
    Demo(run::DemoRequest),
    /// Validate a plan: VAL-style verdict, the first failing step and exactly why.
    ///
    /// Executes the plan on the problem's initial state with full PDDL semantics (typing,
    /// negative and disjunctive preconditions, quantifiers, equality, conditional effects,
    /// action costs, derived predicates). Exit 0 valid, 1 invalid, 31 bad input.
    Validate {
        /// The domain file.
        domain: PathBuf,
        /// The problem file.
        problem: PathBuf,
        /// The plan, in IPC format: one `(action arg ...)` per line.
        plan: PathBuf,
        /// Print the facts each step adds and deletes.
        #[arg(long, short)]
        verbose: bool,
    },
}

/// Parses the command line and runs the subcommand; returns the process exit code.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            // A failed write of the usage message changes nothing: the exit code says it all.
            let _ = error.print();
            return ExitCode::from(if error.use_stderr() {
                exit::USAGE
            } else {
                exit::SUCCESS
            });
        }
    };
    let result = dispatch(cli.command);
    let code = match result {
        Ok(code) => code,
        Err(error) => {
            report(&error);
            ExitCode::from(error.exit_code())
        }
    };
    output::flush();
    code
}

fn dispatch(command: Command) -> CliResult {
    match command {
        Command::Check {
            files,
            deny_warnings,
        } => check::run(&files, deny_warnings),
        Command::Validate {
            domain,
            problem,
            plan,
            verbose,
        } => validate::run(&domain, &problem, &plan, verbose),
        Command::Plan(request) => plan::run(&request),
        Command::Scene(request) => scene::run(&request),
        Command::Render(request) => render::run(&request),
        Command::Estimate(request) => estimate::run(&request),
        Command::Run(request) => run::run(&request),
        Command::Demo(request) => run::demo(&request),
    }
}

/// Shows an error once: drawn diagnostics as they are, a verdict on stdout, the rest as one
/// `error:` line on stderr.
fn report(error: &CliError) {
    match error {
        CliError::Diagnostics(drawn) => err!("{drawn}"),
        CliError::Verdict(text) => out!("{text}"),
        other => errln!("error: {other}"),
    }
}
