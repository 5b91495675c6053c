#!/usr/bin/env python3
"""Produce pddl/tests/data/fd/optimal_costs.jsonl: Fast Downward's optimal plan costs.

    pip install up-fast-downward
    python3 pddl/tests/data/fd/make_optimal_costs.py [BENCHMARKS_DIR] > pddl/tests/data/fd/optimal_costs.jsonl

Runs Fast Downward's `astar(lmcut())` with a 60 s search limit, one run at a time, on the first
problems of every benchmark domain (the ones small enough for a test's budget), and records each
solved instance's plan cost, expansions (until the last f-layer) and search time.
"""

import json
import os
import re
import subprocess
import sys
import tempfile

PER_DOMAIN = 6


def driver():
    import fast_downward.translate  # noqa: F401  (locates site-packages)

    base = os.path.dirname(os.path.dirname(os.path.dirname(fast_downward.translate.__file__)))
    return os.path.join(base, "up_fast_downward", "downward", "fast-downward.py")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "..", "..", "shared", "benchmarks")
    for folder in sorted(os.listdir(root)):
        path = os.path.join(root, folder)
        if not os.path.isdir(path):
            continue
        problems = sorted(f for f in os.listdir(path) if f.endswith(".pddl") and "domain" not in f)
        problems.sort(key=lambda name: (len(name), name))
        for problem in problems[:PER_DOMAIN]:
            with tempfile.TemporaryDirectory() as work:
                plan = os.path.join(work, "plan")
                out = subprocess.run(
                    [sys.executable, driver(), "--search-time-limit", "60", "--plan-file", plan,
                     os.path.join(path, "domain.pddl"), os.path.join(path, problem), "--search", "astar(lmcut())"],
                    cwd=work, capture_output=True, text=True)
                text = out.stdout
                cost = re.search(r"Plan cost: (\d+)", text)
                expanded = re.search(r"Expanded until last jump: (\d+) state", text)
                search_time = re.search(r"Search time: ([\d.]+)s", text)
                record = {"domain": f"{folder}/domain.pddl", "problem": f"{folder}/{problem}",
                          "solved": cost is not None}
                if "unsupported feature" in text:
                    # LM-cut refuses conditional effects.
                    record["unsupported"] = True
                if cost:
                    record.update(cost=int(cost.group(1)),
                                  expanded_until_last_jump=int(expanded.group(1)) if expanded else None,
                                  search_time=float(search_time.group(1)) if search_time else None)
                print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
