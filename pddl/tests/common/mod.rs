//! Helpers shared by the integration tests: where the IPC benchmark files are.

#![allow(dead_code)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::path::{Path, PathBuf};

/// `../shared/benchmarks` from the repository root, or `$APF_BENCHMARKS`.
pub fn benchmarks_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("APF_BENCHMARKS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/benchmarks"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "\n!!!! SKIPPED: the IPC benchmark folder {} is absent; set APF_BENCHMARKS to run this test !!!!\n",
            dir.display()
        );
        None
    }
}

/// Every `.pddl` file under `dir`, sorted.
pub fn pddl_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).expect("benchmark folder is readable") {
            let path = entry.expect("benchmark entry is readable").path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|ext| ext == "pddl") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The domain file that goes with a problem file: `domain_<problem>`, `<problem>-domain`, or `domain.pddl`.
pub fn domain_for(problem: &Path) -> PathBuf {
    let folder = problem.parent().expect("problem files live in a folder");
    let stem = problem
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default();
    for candidate in [
        format!("domain_{stem}"),
        stem.replace(".pddl", "-domain.pddl"),
    ] {
        let path = folder.join(candidate);
        if path.is_file() {
            return path;
        }
    }
    folder.join("domain.pddl")
}

/// A sample of benchmark files, each with its parsed domain: every domain file and up to four
/// files of each folder.
pub fn corpus() -> Option<Vec<(String, Option<apf_pddl::Domain>)>> {
    let dir = benchmarks_dir()?;
    let mut texts = Vec::new();
    let mut per_folder = std::collections::HashMap::new();
    for path in pddl_files(&dir) {
        let count = per_folder
            .entry(path.parent().map(Path::to_path_buf))
            .or_insert(0);
        *count += 1;
        if *count > 4 {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("benchmark is readable");
        let domain = std::fs::read_to_string(domain_for(&path))
            .ok()
            .and_then(|text| apf_pddl::parse_domain(&text).ok());
        texts.push((text, domain));
    }
    Some(texts)
}

/// The seeded generator every mutation test draws from, so failures reproduce.
pub fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(0x5eed)
}

/// `text` with every comment byte replaced by a space, so offsets stay the same.
pub fn without_comments(text: &str) -> Vec<u8> {
    let mut in_comment = false;
    text.bytes()
        .map(|byte| {
            match byte {
                b';' => in_comment = true,
                b'\n' => in_comment = false,
                _ => {}
            }
            if in_comment && byte != b'\n' {
                b' '
            } else {
                byte
            }
        })
        .collect()
}

/// `count` random prefixes of `text`, each with the offset it was cut at.
pub fn truncations(text: &str, rng: &mut ChaCha8Rng, count: usize) -> Vec<(usize, String)> {
    (0..count)
        .map(|_| {
            let mut cut = rng.random_range(0..text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            (cut, text[..cut].to_string())
        })
        .collect()
}

/// Up to `count` copies of `text`, each with one to three bytes replaced, removed or inserted
/// (drawn from PDDL's own punctuation, so the damage is plausible); non-UTF-8 results are dropped.
pub fn byte_mutations(text: &str, rng: &mut ChaCha8Rng, count: usize) -> Vec<String> {
    const BYTES: &[u8] = b"()?-:; \nxyz09=\t";
    (0..count)
        .filter_map(|_| {
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..rng.random_range(1..4) {
                let at = rng.random_range(0..bytes.len());
                let replacement = BYTES[rng.random_range(0..BYTES.len())];
                match rng.random_range(0..3) {
                    0 => bytes[at] = replacement,
                    1 => {
                        bytes.remove(at);
                    }
                    _ => bytes.insert(at, replacement),
                }
            }
            String::from_utf8(bytes).ok()
        })
        .collect()
}

/// Byte ranges of the tokens of `text`: parentheses and runs of other non-blank characters.
fn token_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut index = 0;
    while index < bytes.len() {
        let byte = bytes[index];
        if byte.is_ascii_whitespace() {
            index += 1;
        } else if byte == b'(' || byte == b')' {
            spans.push((index, index + 1));
            index += 1;
        } else {
            let start = index;
            while index < bytes.len()
                && !bytes[index].is_ascii_whitespace()
                && !matches!(bytes[index], b'(' | b')')
            {
                index += 1;
            }
            spans.push((start, index));
        }
    }
    spans
}

/// Up to `count` copies of `text`, each with two of its tokens swapped.
pub fn token_shuffles(text: &str, rng: &mut ChaCha8Rng, count: usize) -> Vec<String> {
    let tokens = token_spans(text);
    if tokens.len() < 2 {
        return Vec::new();
    }
    (0..count)
        .filter_map(|_| {
            let a = tokens[rng.random_range(0..tokens.len())];
            let b = tokens[rng.random_range(0..tokens.len())];
            let (first, second) = if a.0 <= b.0 { (a, b) } else { (b, a) };
            (first.1 <= second.0).then(|| {
                format!(
                    "{}{}{}{}{}",
                    &text[..first.0],
                    &text[second.0..second.1],
                    &text[first.1..second.0],
                    &text[first.0..first.1],
                    &text[second.1..]
                )
            })
        })
        .collect()
}

/// The first `count` problem files (by name) of each domain folder under `dir`, with their
/// domain files, folder by folder.
pub fn first_problems(dir: &Path, count: usize) -> Vec<(PathBuf, PathBuf)> {
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("benchmarks are readable")
        .map(|entry| entry.expect("benchmark entry is readable").path())
        .filter(|path| path.is_dir())
        .collect();
    folders.sort();
    let mut problems = Vec::new();
    for folder in folders {
        let files = pddl_files(&folder)
            .into_iter()
            .filter(|path| !path.to_string_lossy().contains("domain"))
            .take(count);
        problems.extend(files.map(|problem| (domain_for(&problem), problem)));
    }
    problems
}

/// The grounded task of a benchmark domain and problem file.
pub fn ground_files(domain: &Path, problem: &Path) -> apf_pddl::task::Task {
    let read = |path: &Path| std::fs::read_to_string(path).expect("readable");
    let domain = apf_pddl::parse_domain(&read(domain)).expect("parses");
    let problem = apf_pddl::parse_problem(&read(problem)).expect("parses");
    apf_pddl::ground::ground(&domain, &problem)
        .expect("grounds")
        .task
}
