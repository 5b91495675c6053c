//! The fuzzing harness (`fuzz/harness.rs`), bounded for CI: mutants of the IPC benchmarks and of
//! the repository's PDDL, plans, cameras, geometry databases and depth images go through every
//! reader; each must end, within 10 s, in a verdict or a diagnostic, without a panic and with
//! less than 1 MB of output. Long campaigns: `benches/fuzz.sh`. A failing seed replays with
//! `cargo run --example fuzz_campaign -- --pddl 1 --seed S --dump DIR`.

#[path = "../src/cli/diagnostics.rs"]
mod diagnostics;
#[path = "../fuzz/harness.rs"]
mod harness;

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

const HANG: Duration = Duration::from_secs(10);
const FLOOD: usize = 1 << 20;

fn corpus() -> &'static harness::Corpus {
    static CORPUS: OnceLock<harness::Corpus> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
        let benchmarks = std::env::var_os("APF_BENCHMARKS")
            .map(PathBuf::from)
            .unwrap_or_else(|| repo.join("../shared/benchmarks"));
        if !benchmarks.is_dir() {
            eprintln!(
                "\n!!!! PARTLY SKIPPED: the IPC benchmark folder {} is absent; fuzzing the repository's PDDL only !!!!\n",
                benchmarks.display()
            );
        }
        let scratch = std::env::temp_dir().join(format!("apf-fuzz-test-{}", std::process::id()));
        harness::load_corpus(
            repo,
            benchmarks.is_dir().then_some(benchmarks.as_path()),
            &scratch,
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4_000, ..ProptestConfig::default() })]

    #[test]
    fn pddl_mutants_end_in_a_verdict_or_a_diagnostic(seed in any::<u64>()) {
        let outcome = harness::pddl_case(corpus(), seed);
        prop_assert!(outcome.elapsed < HANG, "seed {seed} took {:?}", outcome.elapsed);
        prop_assert!(outcome.output_bytes <= FLOOD, "seed {seed} wrote {} bytes", outcome.output_bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1_500, ..ProptestConfig::default() })]

    #[test]
    fn perception_mutants_are_read_or_refused(seed in any::<u64>()) {
        let outcome = harness::perception_case(corpus(), seed);
        prop_assert!(outcome.elapsed < HANG, "seed {seed} took {:?}", outcome.elapsed);
        prop_assert!(outcome.output_bytes <= FLOOD, "seed {seed} wrote {} bytes", outcome.output_bytes);
    }
}

#[test]
fn the_corpus_holds_every_benchmark_domain_and_the_repositorys_data() {
    let corpus = corpus();
    assert!(corpus.tasks.len() >= 20, "{} tasks", corpus.tasks.len());
    assert!(corpus.tasks.iter().any(|task| !task.plan.is_empty()));
    assert_eq!(corpus.cameras.len(), 3);
    assert_eq!(corpus.depth_pngs.len(), 1);
}
