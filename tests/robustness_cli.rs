//! No input or output makes `apf` panic, hang, flood stderr or leave half a file: one test per
//! failure kind of issue 18, each run through the real binary with a deadline.

mod common;

use common::temp;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a run of `apf` left.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

/// Runs `apf ARGS` from the repository root with stdout to `stdout` (a pipe when `None`),
/// killing it after `deadline`; fails the test on a timeout or a panic (exit 101).
fn apf_within(args: &[&str], stdout: Option<File>, deadline: Duration) -> Run {
    let stderr_path = temp(&format!("stderr-{}", args.join("-").replace('/', "_")));
    let stdout_path = stderr_path.with_extension("stdout");
    let mut command = Command::new(env!("CARGO_BIN_EXE_apf"));
    command
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stderr(File::create(&stderr_path).expect("a scratch file"))
        .stdout(match stdout {
            Some(file) => Stdio::from(file),
            None => Stdio::from(File::create(&stdout_path).expect("a scratch file")),
        });
    let start = Instant::now();
    let mut child = command.spawn().expect("apf runs");
    let status = loop {
        if let Some(status) = child.try_wait().expect("apf can be waited for") {
            break status;
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("apf {args:?} ran past {deadline:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let read = |path: &Path| {
        let mut text = String::new();
        if let Ok(mut file) = File::open(path) {
            let _ = file.read_to_string(&mut text);
        }
        text
    };
    let run = Run {
        code: status.code(),
        stdout: read(&stdout_path),
        stderr: read(&stderr_path),
        elapsed: start.elapsed(),
    };
    assert_ne!(
        run.code,
        Some(101),
        "apf {args:?} panicked:\n{}",
        run.stderr
    );
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run
}

fn apf(args: &[&str]) -> Run {
    apf_within(args, None, Duration::from_secs(60))
}

/// A file of the test's scratch folder holding `text`.
fn file(name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let path = temp(name);
    std::fs::write(&path, text).expect("scratch files can be written");
    path
}

fn s(path: &Path) -> &str {
    path.to_str().expect("scratch paths are UTF-8")
}

const SMALL_DOMAIN: &str = "(define (domain d) (:requirements :strips :typing) (:types t)
  (:predicates (p ?x - t) (q ?x - t))
  (:action a :parameters (?x - t) :precondition (p ?x) :effect (and (q ?x) (not (p ?x)))))\n";

/// A one-line domain whose fault lies past column `column`.
fn far_right_domain(column: usize) -> String {
    format!(
        "(define (domain d){}(:predicates (p ?x)) (:action a :parameters (?x) :precondition (p ?x) :effect (undeclared ?x)))",
        " ".repeat(column)
    )
}

// ---- Panics: miette's "Formatting argument out of range" past column ~65,535 ----

#[test]
fn check_a_fault_past_column_70000_is_a_diagnostic_not_a_panic() {
    let domain = file("far-right.pddl", far_right_domain(80_000));
    let run = apf(&["check", s(&domain)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(
        run.stderr.contains("undeclared predicate `undeclared`"),
        "{}",
        run.stderr
    );
    // The line is shown as a window around the fault, with its real column.
    assert!(run.stderr.contains(":1:80"), "{}", run.stderr);
    assert!(run.stderr.contains('…'), "{}", run.stderr);
    assert!(run.stderr.len() < 4_000, "{} bytes", run.stderr.len());
}

#[test]
fn plan_a_fault_past_column_70000_is_a_diagnostic_not_a_panic() {
    let domain = file("far-right-plan.pddl", far_right_domain(80_000));
    let problem = file(
        "far-right-problem.pddl",
        "(define (problem q) (:domain d) (:objects o) (:init (p o)) (:goal (p o)))",
    );
    let run = apf(&["plan", s(&domain), s(&problem)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(
        run.stderr.contains("undeclared predicate"),
        "{}",
        run.stderr
    );
}

#[test]
fn validate_a_plan_fault_past_column_70000_is_a_diagnostic_not_a_panic() {
    let domain = file("far-right-validate-domain.pddl", SMALL_DOMAIN);
    let problem = file(
        "far-right-validate-problem.pddl",
        "(define (problem q) (:domain d) (:objects o - t) (:init (p o)) (:goal (q o)))",
    );
    let plan = file("far-right.plan", format!("{}(a o))", " ".repeat(80_000)));
    let run = apf(&["validate", s(&domain), s(&problem), s(&plan)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(run.stderr.contains("syntax error"), "{}", run.stderr);
    assert!(run.stderr.contains(":1:80006]"), "{}", run.stderr);
}

// ---- Panics: limits that are no durations ----

#[test]
fn a_negative_time_limit_is_a_usage_error() {
    let run = apf(&[
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--time-limit",
        "-1",
    ]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("non-negative"), "{}", run.stderr);
}

#[test]
fn a_nan_or_infinite_time_limit_is_a_usage_error() {
    for bad in ["nan", "inf", "1e400", "-0.5s", "10 minutes"] {
        let run = apf(&[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
            "--time-limit",
            bad,
        ]);
        assert_eq!(run.code, Some(2), "{bad}: {}", run.stderr);
    }
}

#[test]
fn limits_take_fast_downwards_suffixes() {
    let run = apf(&[
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--time-limit",
        "30m",
        "--memory-limit",
        "4G",
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stdout.contains("; cost = 4"), "{}", run.stdout);
    let run = apf(&[
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--memory-limit",
        "4T",
    ]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
}

// ---- Panics: stdout on a full disk ----

#[cfg(target_os = "linux")]
fn dev_full() -> File {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full exists on Linux")
}

#[cfg(target_os = "linux")]
#[test]
fn plan_to_a_full_disk_ends_with_one_line_and_exit_74() {
    let run = apf_within(
        &[
            "plan",
            "domains/blocks.pddl",
            "problems/blocks/reverse-stack.pddl",
        ],
        Some(dev_full()),
        Duration::from_secs(60),
    );
    assert_eq!(run.code, Some(74), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("error: cannot write to stdout: No space left on device"),
        "{}",
        run.stderr
    );
}

#[cfg(target_os = "linux")]
#[test]
fn estimate_to_a_full_disk_ends_with_exit_74() {
    let depth = temp("full-disk-observed.png");
    let run = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--out",
        s(&depth),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let run = apf_within(
        &[
            "estimate",
            "--depth",
            s(&depth),
            "--objects",
            "block1,block2",
        ],
        Some(dev_full()),
        Duration::from_secs(60),
    );
    assert_eq!(run.code, Some(74), "{}", run.stderr);
    assert!(
        run.stderr.contains("cannot write to stdout"),
        "{}",
        run.stderr
    );
}

#[cfg(target_os = "linux")]
#[test]
fn scene_json_to_a_full_disk_ends_with_exit_74() {
    let run = apf_within(
        &["scene", "problems/two-blocks-stacked.pddl", "--json"],
        Some(dev_full()),
        Duration::from_secs(60),
    );
    assert_eq!(run.code, Some(74), "{}", run.stderr);
    assert!(
        run.stderr.contains("cannot write to stdout"),
        "{}",
        run.stderr
    );
}

#[cfg(target_os = "linux")]
#[test]
fn check_to_a_full_disk_ends_with_exit_74() {
    let run = apf_within(
        &["check", "domains/blocks.pddl"],
        Some(dev_full()),
        Duration::from_secs(60),
    );
    assert_eq!(run.code, Some(74), "{}", run.stderr);
}

// ---- Hangs ----

#[test]
fn check_a_20_mb_init_on_one_line_in_seconds() {
    // A minified problem: one 20 MB line, with a fault every thousand facts. Each diagnostic used
    // to show (and scan) the whole line.
    let objects: Vec<String> = (0..1_000_000).map(|i| format!("o{i}")).collect();
    let init: String = (0..1_000_000)
        .map(|i| {
            if i % 1_000 == 999 {
                format!("(p x{i}) ")
            } else {
                format!("(p o{i}) ")
            }
        })
        .collect();
    let problem = file(
        "big-init.pddl",
        format!(
            "(define (problem q) (:domain d) (:objects {} - t) (:init {init}) (:goal (p o0)))",
            objects.join(" ")
        ),
    );
    assert!(std::fs::metadata(&problem).expect("written").len() > 19_000_000);
    let domain = file("big-init-domain.pddl", SMALL_DOMAIN);
    let run = apf(&["check", s(&domain), s(&problem)]);
    assert_eq!(
        run.code,
        Some(31),
        "{}",
        &run.stderr[..run.stderr.len().min(2_000)]
    );
    assert!(
        run.stderr.contains("950 more diagnostics not shown"),
        "{}",
        run.stderr.len()
    );
    assert!(run.stderr.len() < 200_000, "{} bytes", run.stderr.len());
    assert!(run.elapsed < Duration::from_secs(30), "{:?}", run.elapsed);
}

#[test]
fn check_100000_undeclared_objects_among_100000_declared_ends_with_capped_diagnostics() {
    let declared: Vec<String> = (0..100_000).map(|i| format!("obj{i}")).collect();
    let init: String = (0..100_000).map(|i| format!("(p obx{i}) ")).collect();
    let problem = file(
        "undeclared.pddl",
        format!(
            "(define (problem q) (:domain d) (:objects {} - t) (:init {init}) (:goal (p obj0)))",
            declared.join(" ")
        ),
    );
    let domain = file("undeclared-domain.pddl", SMALL_DOMAIN);
    let run = apf(&["check", s(&domain), s(&problem)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("99950 more diagnostics not shown (99950 errors, 0 warnings)"),
        "{}",
        &run.stderr[run.stderr.len().saturating_sub(500)..]
    );
    assert!(run.stderr.len() < 1 << 20, "{} bytes", run.stderr.len());
    assert!(run.elapsed < Duration::from_secs(30), "{:?}", run.elapsed);
}

#[test]
fn check_a_type_chain_100000_deep() {
    let types: String = (1..100_000)
        .map(|i| format!("t{i} - t{} ", i - 1))
        .collect();
    let domain = file(
        "type-chain.pddl",
        format!(
            "(define (domain d) (:requirements :strips :typing) (:types t0 - object {types})
               (:predicates (p ?x - t0)) (:action a :parameters (?x - t99999) :precondition (p ?x) :effect (not (p ?x))))"
        ),
    );
    let problem = file(
        "type-chain-problem.pddl",
        "(define (problem q) (:domain d) (:objects o - t99999) (:init (p o)) (:goal (not (p o))))",
    );
    let run = apf(&["check", s(&domain), s(&problem)]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.elapsed < Duration::from_secs(30), "{:?}", run.elapsed);
}

#[test]
fn check_one_token_repeated_a_million_times() {
    // A 3 MB undeclared name beside a 3 MB declared one: did-you-mean compared them in full.
    let problem = file(
        "repeated.pddl",
        format!(
            "(define (problem q) (:domain d) (:objects {} - t) (:init (p {})) (:goal (p o)))",
            "y".repeat(3_000_000),
            "x".repeat(3_000_000)
        ),
    );
    let domain = file("repeated-domain.pddl", SMALL_DOMAIN);
    let run = apf(&["check", s(&domain), s(&problem)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(run.stderr.len() < 10_000, "{} bytes", run.stderr.len());
    assert!(run.elapsed < Duration::from_secs(30), "{:?}", run.elapsed);
    for token in ["(", ")", ":init ", "?x ", "(define "] {
        let text = file("repeated-token.pddl", token.repeat(200_000));
        let run = apf(&["check", s(&text)]);
        assert_eq!(run.code, Some(31), "{token}: {}", run.stderr);
        assert!(
            run.elapsed < Duration::from_secs(30),
            "{token}: {:?}",
            run.elapsed
        );
    }
}

#[test]
fn plan_a_domain_with_two_sections_swapped() {
    let domain = file(
        "swapped.pddl",
        "(define (domain d) (:predicates (p ?x) (q ?x)) (:requirements :strips)
           (:action a :parameters (?x) :precondition (p ?x) :effect (and (q ?x) (not (p ?x)))))",
    );
    let problem = file(
        "swapped-problem.pddl",
        "(define (problem q) (:domain d) (:objects o) (:init (p o)) (:goal (q o)))",
    );
    let run = apf(&["plan", s(&domain), s(&problem), "--time-limit", "20s"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stdout.starts_with("(a o)\n"), "{}", run.stdout);
}

#[test]
fn a_camera_yaml_nested_50000_deep_is_refused_at_once() {
    let camera = file(
        "deep.yaml",
        "{a: ".repeat(50_000) + "1" + &"}".repeat(50_000),
    );
    let out = temp("deep-camera.png");
    let run = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--camera",
        s(&camera),
        "--out",
        s(&out),
    ]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(run.stderr.contains("nested 50000 deep"), "{}", run.stderr);
    assert!(run.elapsed < Duration::from_secs(5), "{:?}", run.elapsed);
}

/// An OBJ sphere of `n` x `n` quads, 6 cm across.
fn sphere_obj(n: usize) -> String {
    let mut text = String::new();
    for i in 0..=n {
        let theta = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..n {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
            text += &format!(
                "v {:.5} {:.5} {:.5}\n",
                0.03 * theta.sin() * phi.cos(),
                0.03 * theta.sin() * phi.sin(),
                0.03 + 0.03 * theta.cos()
            );
        }
    }
    for i in 0..n {
        for j in 0..n {
            let (a, b) = (i * n + j + 1, i * n + (j + 1) % n + 1);
            let (c, d) = ((i + 1) * n + j + 1, (i + 1) * n + (j + 1) % n + 1);
            text += &format!("f {a} {b} {d}\nf {a} {d} {c}\n");
        }
    }
    text
}

#[test]
fn estimate_with_a_huge_mesh_ends_in_seconds() {
    // 180,000 triangles: rendered for every hypothesis, it made one estimate take minutes.
    let folder = temp("huge-mesh");
    std::fs::create_dir_all(&folder).expect("scratch folder");
    std::fs::write(folder.join("sphere.obj"), sphere_obj(300)).expect("scratch file");
    let geometry = folder.join("geometry.toml");
    let bundled = std::fs::read_to_string("domains/tabletop.geometry.toml").expect("bundled");
    std::fs::write(
        &geometry,
        bundled.replace(
            "meshes/can.obj",
            &format!("{}/domains/meshes/can.obj", env!("CARGO_MANIFEST_DIR")),
        ) + "\n[huge-sphere]\nkind = \"mesh\"\npath = \"sphere.obj\"\n",
    )
    .expect("scratch file");
    let depth = temp("huge-mesh-observed.png");
    let run = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--out",
        s(&depth),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let run = apf_within(
        &[
            "estimate",
            "--depth",
            s(&depth),
            "--objects",
            "block1:huge-sphere,block2",
            "--geometry",
            s(&geometry),
        ],
        None,
        Duration::from_secs(120),
    );
    // A sphere where a block stands may not explain the image: exit 1 is that verdict.
    assert!(
        matches!(run.code, Some(0 | 1)),
        "{:?}: {}",
        run.code,
        run.stderr
    );
    assert!(run.elapsed < Duration::from_secs(60), "{:?}", run.elapsed);
}

// ---- Floods ----

#[test]
fn a_thousand_faults_on_one_long_line_stay_under_a_megabyte() {
    let body: String = (0..1_000).map(|i| format!("(undeclared{i} ?x) ")).collect();
    let domain = file(
        "flood.pddl",
        format!(
            "(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (and (p ?x) {}{body}) :effect (not (p ?x))))",
            " ".repeat(70_000)
        ),
    );
    let run = apf(&["check", s(&domain)]);
    assert_eq!(run.code, Some(31), "{}", run.stderr);
    assert!(
        run.stderr.contains("950 more diagnostics not shown"),
        "{}",
        run.stderr.len()
    );
    assert!(run.stderr.len() < 100_000, "{} bytes", run.stderr.len());
}

// ---- Half-written files ----

/// Opens `path` before a run: a reader that still reads the old bytes whole afterwards proves
/// the file was replaced by a rename, not rewritten in place (where a kill leaves half of it).
fn hold(path: &Path, old: &str) -> File {
    std::fs::write(path, old).expect("scratch file");
    File::open(path).expect("scratch file")
}

fn still_reads(mut held: File, old: &str) {
    let mut bytes = Vec::new();
    held.read_to_end(&mut bytes).expect("readable");
    assert_eq!(bytes, old.as_bytes(), "the old file was rewritten in place");
}

#[test]
fn plan_file_and_stats_json_are_replaced_whole() {
    let plan = temp("atomic.plan");
    let stats = temp("atomic-stats.json");
    let held_plan = hold(&plan, "(old plan)\n");
    let held_stats = hold(&stats, "{\"old\": true}\n");
    let run = apf(&[
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--plan-file",
        s(&plan),
        "--stats-json",
        s(&stats),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    still_reads(held_plan, "(old plan)\n");
    still_reads(held_stats, "{\"old\": true}\n");
    assert!(std::fs::read_to_string(&plan)
        .expect("written")
        .ends_with("; cost = 4 (unit cost)\n"));
    assert!(std::fs::read_to_string(&stats)
        .expect("written")
        .contains("\"plan_length\": 4"));
    let leftovers: Vec<_> = std::fs::read_dir(plan.parent().expect("a folder"))
        .expect("readable")
        .flatten()
        .filter(|entry| entry.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_plan_file_that_cannot_be_written_is_an_output_error() {
    let run = apf(&[
        "plan",
        "domains/blocks.pddl",
        "problems/blocks/reverse-stack.pddl",
        "--plan-file",
        "/no/such/folder/plan",
    ]);
    assert_eq!(run.code, Some(74), "{}", run.stderr);
}

#[test]
fn estimate_reports_are_replaced_whole() {
    let depth = temp("atomic-observed.png");
    let run = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--out",
        s(&depth),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let out = temp("atomic-report");
    std::fs::create_dir_all(&out).expect("scratch folder");
    let held_json = hold(&out.join("estimate.json"), "{\"old\": 1}");
    let held_png = hold(&out.join("map.png"), "old picture");
    let run = apf(&[
        "estimate",
        "--depth",
        s(&depth),
        "--objects",
        "block1,block2",
        "--out",
        s(&out),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    still_reads(held_json, "{\"old\": 1}");
    still_reads(held_png, "old picture");
}

#[test]
fn render_pictures_are_replaced_whole() {
    let out = temp("atomic-render.png");
    let held = hold(&out, "old picture");
    let run = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--out",
        s(&out),
    ]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    still_reads(held, "old picture");
}
