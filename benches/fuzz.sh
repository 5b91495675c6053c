#!/usr/bin/env bash
# A long fuzz campaign over apf's readers (fuzz/harness.rs): PDDL parse+check+diagnostics, plan
# reading and validation; camera TOML/YAML, geometry TOML, depth PNG. Niced, so it can run beside
# other work. Every failure prints its seed; replay one with `--pddl 1 --seed S`.
#
#   benches/fuzz.sh [PDDL_CASES] [PERCEPTION_CASES] [FIRST_SEED]
#
# Defaults: 1,000,000 PDDL cases and 100,000 perception cases from seed 0, every 1,000th PDDL
# case also run through the real `apf check` and `apf validate`. Reads the IPC benchmarks from
# ../shared/benchmarks or $APF_BENCHMARKS. Exit 0 only when there was no panic, no hang (> 10 s)
# and no stderr above 1 MB.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin apf --example fuzz_campaign
target="${CARGO_TARGET_DIR:-target}"
exec nice -n 10 "$target/release/examples/fuzz_campaign" \
    --pddl "${1:-1000000}" --perception "${2:-100000}" --seed "${3:-0}" \
    --binary "$target/release/apf" --every 1000
