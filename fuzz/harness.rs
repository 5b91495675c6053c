//! The fuzzing harness: mutated inputs through every reader apf has, in process.
//!
//! Shared by the bounded suite CI runs (`tests/fuzz.rs`, through proptest) and the long campaigns
//! (`examples/fuzz_campaign.rs`, `benches/fuzz.sh`). A case is a seed: from it a small generator
//! picks a corpus file and one to four mutations of it (bytes flipped, ranges deleted, duplicated
//! or spliced from another file, tokens inserted or repeated thousands of times, sections swapped,
//! parentheses nested deep, lines joined into one of 100,000 columns, the file truncated), and the
//! case runs the whole pipeline the CLI runs on it:
//!
//! - PDDL: domain and problem parsed (fast path, then the pest grammar), checked, every diagnostic
//!   rendered as the CLI renders it (the first 50 per file, through `src/cli/diagnostics.rs`), the
//!   plan read and validated.
//! - Perception: a camera TOML or ROS YAML, a geometry database TOML (with its OBJ meshes), a
//!   16-bit depth PNG (read back through a file, as the CLI reads it).
//!
//! Each case reports how long it took and how many bytes the CLI would have written to stderr, so
//! callers can hold every case to no panic, no hang and a bounded stderr.
//!
//! The file is included with `#[path]`; the including crate must also include the CLI's
//! `diagnostics.rs` as `crate::diagnostics`.

#![allow(dead_code)]

use apf_pddl::diagnostic::shorten;
use apf_pddl::plan::parse_plan;
use apf_pddl::validate::validate;
use apf_pddl::{check_domain, check_problem, parse, Diagnostic, PddlFile, SourceFile};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A small, fast, deterministic generator (SplitMix64): cases must replay from their seed alone.
pub struct Rng(u64);

impl Rng {
    /// The generator for case `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }

    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number below `n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    /// True with probability `percent` / 100.
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    /// One of `items`.
    pub fn pick<'t, T>(&mut self, items: &'t [T]) -> &'t T {
        &items[self.below(items.len())]
    }
}

/// A planning task of the corpus: a domain, a problem of it, and a plan for it when one is known.
pub struct Task {
    /// Where it came from, for reports.
    pub name: String,
    /// Domain text.
    pub domain: Vec<u8>,
    /// Problem text.
    pub problem: Vec<u8>,
    /// A plan (Fast Downward's, from the VAL verdicts), or an empty one.
    pub plan: Vec<u8>,
}

/// Everything the cases mutate.
pub struct Corpus {
    /// PDDL tasks.
    pub tasks: Vec<Task>,
    /// Camera files: (is YAML, text).
    pub cameras: Vec<(bool, Vec<u8>)>,
    /// Geometry databases, with the folder their meshes are relative to.
    pub geometries: Vec<(Vec<u8>, PathBuf)>,
    /// Depth PNGs.
    pub depth_pngs: Vec<Vec<u8>>,
    /// Where depth PNG cases write their file.
    pub scratch: PathBuf,
}

/// Bytes of PDDL tokens and shapes mutations insert.
const TOKENS: &[&[u8]] = &[
    b"(",
    b")",
    b"((",
    b"))",
    b" ",
    b"\n",
    b"\r\n",
    b"\t",
    b";",
    b"; comment\n",
    b"?x",
    b"?",
    b"-",
    b" - ",
    b"object",
    b"either",
    b"(either a b)",
    b":action",
    b":parameters",
    b":precondition",
    b":effect",
    b":predicates",
    b":types",
    b":constants",
    b":objects",
    b":init",
    b":goal",
    b":requirements",
    b":strips",
    b":typing",
    b":adl",
    b":derived",
    b":functions",
    b":metric",
    b"minimize",
    b"(total-cost)",
    b"(increase (total-cost) 1)",
    b"and",
    b"or",
    b"not",
    b"imply",
    b"forall",
    b"exists",
    b"when",
    b"=",
    b"(= ?x ?y)",
    b"(define",
    b"(domain d)",
    b"(problem p)",
    b"(:domain d)",
    b"0",
    b"-1",
    b"1e400",
    b"1.5",
    b"NaN",
    b"99999999999999999999999",
    b"\0",
    b"\xff",
    b"\xc3",
    b"\xe2\x80\xa6",
    b"\xf0\x9f\x98\x80",
    b"a",
    b"x",
    b"unknown-name",
    b"very-long-name-very-long-name-very-long-name-very-long-name",
    b"0.000: ",
    b" [1.000]",
    b"(pick-up a)",
    b"(stack a b c)",
    b"(noop)",
];

/// Bytes of camera and geometry tokens mutations insert.
const CONFIG_TOKENS: &[&[u8]] = &[
    b"[",
    b"]",
    b"{",
    b"}",
    b"=",
    b":",
    b"\n",
    b" ",
    b"\"",
    b"'",
    b"#",
    b"-",
    b",",
    b".",
    b"0",
    b"-1",
    b"1e309",
    b"nan",
    b"inf",
    b"-inf",
    b"1e-320",
    b"4294967296",
    b"99999999",
    b"[camera]",
    b"width",
    b"height",
    b"fx",
    b"fy",
    b"cx",
    b"cy",
    b"position",
    b"target",
    b"image_width:",
    b"image_height:",
    b"K:",
    b"camera_matrix:",
    b"data:",
    b"&a",
    b"*a",
    b"<<: *a",
    b"---",
    b"...",
    b"!!binary",
    b"kind",
    b"\"box\"",
    b"\"container\"",
    b"\"mesh\"",
    b"size",
    b"wall",
    b"floor",
    b"path",
    b"scale",
    b"\"meshes/can.obj\"",
    b"\"/dev/zero\"",
    b"\"../../../../etc/passwd\"",
    b"\0",
    b"\xff",
];

/// The longest file a mutation may produce: big enough for the 20 MB-line shapes, small enough
/// that a campaign keeps its pace.
const MAX_LEN: usize = 4 << 20;

fn clamp_range(rng: &mut Rng, len: usize, max: usize) -> (usize, usize) {
    let start = rng.below(len + 1);
    let span = rng.below(max.min(len - start) + 1);
    (start, start + span)
}

/// Applies one to four mutations to `bytes`; `other` is a second file to splice from.
pub fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>, other: &[u8], tokens: &[&[u8]]) {
    for _ in 0..=rng.below(4) {
        let len = bytes.len();
        match rng.below(14) {
            // A byte changed.
            0 if len > 0 => {
                let at = rng.below(len);
                bytes[at] = rng.next() as u8;
            }
            // A range deleted.
            1 => {
                let max = 1 + rng.below(200);
                let (a, b) = clamp_range(rng, len, max);
                bytes.drain(a..b);
            }
            // A range duplicated somewhere.
            2 => {
                let max = 1 + rng.below(400);
                let (a, b) = clamp_range(rng, len, max);
                let piece = bytes[a..b].to_vec();
                let at = rng.below(bytes.len() + 1);
                bytes.splice(at..at, piece);
            }
            // A token inserted.
            3 | 4 => {
                let token = rng.pick(tokens).to_vec();
                let at = rng.below(len + 1);
                bytes.splice(at..at, token);
            }
            // A token, or a small range, repeated many times.
            5 => {
                let piece = if rng.chance(50) {
                    rng.pick(tokens).to_vec()
                } else {
                    let (a, b) = clamp_range(rng, len, 12);
                    bytes[a..b].to_vec()
                };
                let most = if rng.chance(20) { 100_000 } else { 2_000 };
                let times = 1 + rng.below(most);
                let at = rng.below(len + 1);
                let repeated = piece.repeat(times.min(MAX_LEN / piece.len().max(1)));
                bytes.splice(at..at, repeated);
            }
            // Two ranges that start at `(` swapped (sections, actions, formulas).
            6 => {
                let opens: Vec<usize> = bytes
                    .iter()
                    .enumerate()
                    .filter(|(_, &b)| b == b'(' || b == b'[')
                    .map(|(i, _)| i)
                    .collect();
                if opens.len() >= 4 {
                    let mut picks = [0; 4].map(|_| *rng.pick(&opens));
                    picks.sort_unstable();
                    let [a, b, c, d] = picks;
                    let mut out = bytes[..a].to_vec();
                    out.extend_from_slice(&bytes[c..d]);
                    out.extend_from_slice(&bytes[b..c]);
                    out.extend_from_slice(&bytes[a..b]);
                    out.extend_from_slice(&bytes[d..]);
                    *bytes = out;
                }
            }
            // Truncated.
            7 => bytes.truncate(rng.below(len + 1)),
            // Nested deep around a point.
            8 => {
                let most = if rng.chance(10) { 100_000 } else { 400 };
                let depth = 1 + rng.below(most);
                let at = rng.below(len + 1);
                let close = at + rng.below(len - at + 1);
                let (open_token, close_token) = if rng.chance(70) {
                    (b'(', b')')
                } else {
                    (b'[', b']')
                };
                bytes.splice(close..close, std::iter::repeat_n(close_token, depth));
                bytes.splice(at..at, std::iter::repeat_n(open_token, depth));
            }
            // One line: the line breaks joined, often after a run of 70,000 columns.
            9 => {
                for byte in bytes.iter_mut() {
                    if *byte == b'\n' {
                        *byte = b' ';
                    }
                }
                if rng.chance(60) {
                    let at = rng.below(bytes.len() + 1);
                    let run = 60_000 + rng.below(40_000);
                    bytes.splice(at..at, std::iter::repeat_n(b' ', run));
                }
            }
            // A range replaced by a range of another file.
            10 if !other.is_empty() => {
                let (a, b) = clamp_range(rng, len, 300);
                let (c, d) = clamp_range(rng, other.len(), 300);
                bytes.splice(a..b, other[c..d].iter().copied());
            }
            // A name changed: a letter doubled.
            11 if len > 0 => {
                let at = rng.below(len);
                if bytes[at].is_ascii_alphabetic() {
                    bytes.insert(at, bytes[at]);
                }
            }
            // Case changed, as PDDL is case-insensitive.
            12 => {
                let (a, b) = clamp_range(rng, len, 500);
                bytes[a..b].make_ascii_uppercase();
            }
            // A long name or number.
            _ => {
                let at = rng.below(len + 1);
                let long = if rng.chance(50) {
                    vec![b'n'; 1 + rng.below(200_000)]
                } else {
                    vec![b'9'; 1 + rng.below(2_000)]
                };
                bytes.splice(at..at, long);
            }
        }
        bytes.truncate(MAX_LEN);
    }
}

/// What one case did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Wall-clock time of the case.
    pub elapsed: Duration,
    /// Bytes the CLI would have written to stderr and stdout (diagnostics, messages, verdict).
    pub output_bytes: usize,
    /// How far the pipeline went: "domain", "problem", "checked", "plan", "valid", "invalid";
    /// for perception, "read" or "refused".
    pub reached: &'static str,
    /// What the case was, in a few words, with the start of its error message if it had one.
    pub detail: String,
}

/// The diagnostics as `apf check` prints them: the first 50 rendered, then one counting line.
fn rendered_bytes(source: &SourceFile, diagnostics: &[Diagnostic]) -> usize {
    let shown = diagnostics.len().min(crate::diagnostics::MAX_PER_FILE);
    let mut bytes: usize = diagnostics[..shown]
        .iter()
        .map(|diagnostic| crate::diagnostics::render(diagnostic, source).len())
        .sum();
    if shown < diagnostics.len() {
        bytes += crate::diagnostics::more_line(source, &diagnostics[shown..]).len();
    }
    bytes
}

/// An error message as the CLI writes it to stderr: each line cut to 1,000 characters, as
/// `src/cli/output.rs` does.
pub fn message_bytes(message: &str) -> usize {
    message
        .split('\n')
        .map(|line| shorten(line, 1_000).len() + 1)
        .sum()
}

fn source_of(name: &str, bytes: Vec<u8>) -> (SourceFile, Result<PddlFile, Diagnostic>) {
    match SourceFile::from_bytes(name, bytes) {
        Ok(source) => {
            let parsed = parse(&source.text);
            (source, parsed)
        }
        Err((source, diagnostic)) => (source, Err(diagnostic)),
    }
}

/// One PDDL case: a task with its domain, problem or plan mutated, through parse, check, the
/// diagnostics, plan reading and validation.
pub fn pddl_case(corpus: &Corpus, seed: u64) -> Outcome {
    let (domain, problem, plan) = pddl_inputs(corpus, seed);
    let start = Instant::now();
    let mut outcome = Outcome {
        reached: "domain",
        detail: format!("PDDL, {} bytes", domain.len() + problem.len() + plan.len()),
        ..Outcome::default()
    };
    let (domain_source, domain_file) = source_of("domain.pddl", domain);
    let (problem_source, problem_file) = source_of("problem.pddl", problem);
    let domain = match domain_file {
        Ok(PddlFile::Domain(domain)) => {
            let diagnostics = check_domain(&domain);
            outcome.output_bytes += rendered_bytes(&domain_source, &diagnostics);
            (!diagnostics.iter().any(Diagnostic::is_error)).then_some(domain)
        }
        Ok(PddlFile::Problem(_)) => None,
        Err(diagnostic) => {
            outcome.output_bytes += rendered_bytes(&domain_source, &[diagnostic]);
            None
        }
    };
    let problem = match problem_file {
        Ok(PddlFile::Problem(problem)) => Some(problem),
        Ok(PddlFile::Domain(_)) => None,
        Err(diagnostic) => {
            outcome.output_bytes += rendered_bytes(&problem_source, &[diagnostic]);
            None
        }
    };
    if let (Some(domain), Some(problem)) = (domain, problem) {
        outcome.reached = "problem";
        let diagnostics = check_problem(&domain, &problem);
        outcome.output_bytes += rendered_bytes(&problem_source, &diagnostics);
        if !diagnostics.iter().any(Diagnostic::is_error) {
            outcome.reached = "checked";
            let (plan_source, plan_error) = match SourceFile::from_bytes("plan", plan) {
                Ok(source) => (source, None),
                Err((source, diagnostic)) => (source, Some(diagnostic)),
            };
            let parsed = match plan_error {
                Some(diagnostic) => Err(diagnostic),
                None => parse_plan(&plan_source.text),
            };
            match parsed {
                Ok(plan) => {
                    outcome.reached = "plan";
                    let verdict = validate(&domain, &problem, &plan);
                    outcome.output_bytes += verdict.to_string().len();
                    outcome.reached = if verdict.is_valid() {
                        "valid"
                    } else {
                        "invalid"
                    };
                }
                Err(diagnostic) => {
                    outcome.output_bytes += rendered_bytes(&plan_source, &[diagnostic]);
                }
            }
        }
    }
    outcome.elapsed = start.elapsed();
    outcome
}

/// The domain, problem and plan of PDDL case `seed`, one of them mutated.
pub fn pddl_inputs(corpus: &Corpus, seed: u64) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let mut rng = Rng::new(seed);
    let task = rng.pick(&corpus.tasks);
    let other = &rng.pick(&corpus.tasks).domain;
    let (mut domain, mut problem, mut plan) =
        (task.domain.clone(), task.problem.clone(), task.plan.clone());
    match rng.below(10) {
        0..=3 => mutate(&mut rng, &mut domain, other, TOKENS),
        4..=7 => mutate(&mut rng, &mut problem, other, TOKENS),
        _ => mutate(&mut rng, &mut plan, other, TOKENS),
    }
    (domain, problem, plan)
}

/// One perception case: a camera (TOML or YAML), a geometry database or a depth PNG, mutated,
/// through its reader.
pub fn perception_case(corpus: &Corpus, seed: u64) -> Outcome {
    let mut rng = Rng::new(seed);
    let start;
    let kind;
    let message = match rng.below(10) {
        0..=3 => {
            let (yaml, text) = rng.pick(&corpus.cameras);
            let other = &rng.pick(&corpus.cameras).1;
            let mut text = text.clone();
            mutate(&mut rng, &mut text, other, CONFIG_TOKENS);
            let text = String::from_utf8_lossy(&text);
            kind = if *yaml { "camera YAML" } else { "camera TOML" };
            start = Instant::now();
            if *yaml {
                apf::sensor::Camera::intrinsics_from_ros_yaml(&text, "camera.yaml")
                    .err()
                    .map(|e| e.to_string())
            } else {
                apf::sensor::Camera::from_toml(&text, "camera.toml")
                    .err()
                    .map(|e| e.to_string())
            }
        }
        4..=6 => {
            let (text, folder) = rng.pick(&corpus.geometries);
            let mut text = text.clone();
            mutate(&mut rng, &mut text, &corpus.cameras[0].1, CONFIG_TOKENS);
            let text = String::from_utf8_lossy(&text);
            kind = "geometry TOML";
            start = Instant::now();
            apf::geometry::GeometryDb::from_toml(&text, "geometry.toml", folder)
                .err()
                .map(|e| e.to_string())
        }
        _ => {
            let mut png = rng.pick(&corpus.depth_pngs).clone();
            if rng.chance(20) && png.len() > 24 {
                // The IHDR's width or height: decompression bombs and sizes the camera lacks.
                let at = 16 + 4 * rng.below(2);
                png[at..at + 4]
                    .copy_from_slice(&(rng.next() as u32 >> rng.below(32)).to_be_bytes());
            } else {
                mutate(&mut rng, &mut png, &[], &[b"\0", b"\xff", b"IDAT", b"IEND"]);
            }
            let path = corpus
                .scratch
                .join(format!("case-{}.png", std::process::id()));
            kind = "depth PNG";
            start = Instant::now();
            match std::fs::write(&path, &png) {
                Ok(()) => {
                    apf::sensor::DepthImage::read_png(&path, &apf::sensor::Camera::kinect_pr2())
                        .err()
                        .map(|e| e.to_string())
                }
                Err(error) => Some(error.to_string()),
            }
        }
    };
    Outcome {
        elapsed: start.elapsed(),
        output_bytes: message.as_deref().map_or(0, message_bytes),
        reached: if message.is_some() { "refused" } else { "read" },
        detail: format!(
            "{kind}: {}",
            shorten(message.as_deref().unwrap_or("read"), 120)
        ),
    }
}

/// Every `.pddl` file under `dir`, sorted.
fn pddl_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|e| e == "pddl"))
        .collect();
    files.sort();
    files
}

/// The corpus: each IPC domain of `benchmarks` with its smallest problems (and Fast Downward's
/// plans from the VAL verdicts where there are), the repository's domains, problems and
/// fixtures, its camera and geometry files, and a rendered depth image.
pub fn load_corpus(repo: &Path, benchmarks: Option<&Path>, scratch: &Path) -> Corpus {
    let read = |path: &Path| std::fs::read(path).unwrap_or_default();
    let mut tasks = Vec::new();
    let mut plans = std::collections::HashMap::new();
    if let Ok(text) = std::fs::read_to_string(repo.join("pddl/tests/data/val/verdicts.jsonl")) {
        for line in text.lines() {
            if let Ok(case) = serde_json::from_str::<serde_json::Value>(line) {
                if case["case"] == "original" {
                    let key = case["problem"].as_str().unwrap_or_default().to_string();
                    plans.insert(
                        key,
                        case["plan"]
                            .as_str()
                            .unwrap_or_default()
                            .as_bytes()
                            .to_vec(),
                    );
                }
            }
        }
    }
    if let Some(benchmarks) = benchmarks {
        let mut folders: Vec<PathBuf> = std::fs::read_dir(benchmarks)
            .into_iter()
            .flatten()
            .flatten()
            .map(|entry| entry.path())
            .filter(|path| path.is_dir())
            .collect();
        folders.sort();
        for folder in folders {
            let files = pddl_files(&folder);
            let shared_domain = folder.join("domain.pddl");
            let mut problems: Vec<(u64, PathBuf)> = files
                .iter()
                .filter(|path| {
                    !path
                        .file_name()
                        .is_some_and(|n| n.to_string_lossy().contains("domain"))
                })
                .map(|path| {
                    (
                        std::fs::metadata(path).map_or(u64::MAX, |m| m.len()),
                        path.clone(),
                    )
                })
                .collect();
            problems.sort();
            for (_, problem) in problems.into_iter().take(4) {
                let name = problem
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let domain = if shared_domain.is_file() {
                    shared_domain.clone()
                } else {
                    folder.join(format!("domain_{name}"))
                };
                let key = format!(
                    "{}/{name}",
                    folder
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                );
                tasks.push(Task {
                    name: key.clone(),
                    domain: read(&domain),
                    problem: read(&problem),
                    plan: plans.get(&key).cloned().unwrap_or_default(),
                });
            }
        }
    }
    let tabletop = read(&repo.join("domains/tabletop.pddl"));
    for problem in pddl_files(&repo.join("problems")) {
        tasks.push(Task {
            name: problem.display().to_string(),
            domain: tabletop.clone(),
            problem: read(&problem),
            plan: Vec::new(),
        });
    }
    let blocks = read(&repo.join("domains/blocks.pddl"));
    for problem in pddl_files(&repo.join("problems/blocks")) {
        tasks.push(Task {
            name: problem.display().to_string(),
            domain: blocks.clone(),
            problem: read(&problem),
            plan: read(&repo.join("tests/fixtures/plans/reverse.plan")),
        });
    }
    let mistakes = repo.join("tests/fixtures/mistakes");
    let two_blocks = read(&mistakes.join("two-blocks.pddl"));
    for file in pddl_files(&mistakes) {
        tasks.push(Task {
            name: file.display().to_string(),
            domain: read(&file),
            problem: two_blocks.clone(),
            plan: Vec::new(),
        });
    }
    tasks.retain(|task| !task.domain.is_empty() && !task.problem.is_empty());

    let calibration = b"image_width: 640\nimage_height: 480\ncamera_name: head_camera\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n".to_vec();
    let message = b"header: {frame_id: head}\nheight: 480\nwidth: 640\ndistortion_model: plumb_bob\nD: [0, 0, 0, 0, 0]\nK: [570.3, 0.0, 314.5, 0.0, 570.3, 235.5, 0.0, 0.0, 1.0]\n".to_vec();
    let cameras = vec![
        (false, read(&repo.join("domains/kinect-pr2.camera.toml"))),
        (true, calibration),
        (true, message),
    ];
    let geometries = vec![(
        read(&repo.join("domains/tabletop.geometry.toml")),
        repo.join("domains"),
    )];
    let camera = apf::sensor::Camera::kinect_pr2();
    let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
    let data: Vec<f32> = (0..w * h)
        .map(|i| {
            if i % 7 == 0 {
                0.0
            } else {
                0.8 + (i % w) as f32 * 1e-4
            }
        })
        .collect();
    std::fs::create_dir_all(scratch).ok();
    let seed_png = scratch.join("seed-depth.png");
    let mut depth_pngs = Vec::new();
    if let Ok(image) = apf::sensor::DepthImage::from_metres(w, h, data) {
        if image.write_png(&seed_png).is_ok() {
            depth_pngs.push(read(&seed_png));
        }
    }
    Corpus {
        tasks,
        cameras,
        geometries,
        depth_pngs,
        scratch: scratch.to_path_buf(),
    }
}
