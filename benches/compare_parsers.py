#!/usr/bin/env python3
"""Parse the same IPC files with Fast Downward's translator parser and pyperplan's parser.

    pip install pyperplan up-fast-downward
    python3 benches/compare_parsers.py [BENCHMARKS_DIR]

Prints, per domain/problem pair, the median wall time of parsing both files (text to the
parser's task objects) over repeated runs, and the throughput in MB/s. The apf figures for the
same pairs come from `cargo bench -p apf-pddl --bench parse`.
"""

import os
import statistics
import sys
import time

# The pairs of pddl/benches/parse.rs.
PAIRS = [
    ("sokoban-opt08-strips", "p20.pddl"),
    ("miconic", "s30-4.pddl"),
    ("miconic-simpleadl", "s30-4.pddl"),
    ("transport-opt08-strips", "p19.pddl"),
    ("schedule", "probschedule-51-0.pddl"),
    ("assembly", "prob30.pddl"),
]


def fast_downward(domain, problem):
    from fast_downward.translate import pddl_parser

    return pddl_parser.open(domain_filename=domain, problem_filename=problem)


def pyperplan(domain, problem):
    import logging

    logging.disable(logging.CRITICAL)
    from pyperplan.pddl.parser import Parser

    parser = Parser(domain, problem)
    parsed_domain = parser.parse_domain()
    return parser.parse_problem(parsed_domain)


def median_seconds(parse, domain, problem, budget=3.0):
    times = []
    start = time.perf_counter()
    while len(times) < 5 or (time.perf_counter() - start < budget and len(times) < 200):
        begin = time.perf_counter()
        parse(domain, problem)
        times.append(time.perf_counter() - begin)
    return statistics.median(times)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "shared", "benchmarks")
    print(f"{'pair':45} {'KB':>6} {'FD ms':>9} {'FD MB/s':>8} {'pyperplan ms':>13} {'pp MB/s':>8}")
    for folder, problem_file in PAIRS:
        domain = os.path.join(root, folder, "domain.pddl")
        problem = os.path.join(root, folder, problem_file)
        size = os.path.getsize(domain) + os.path.getsize(problem)
        row = [f"{folder}/{problem_file}", f"{size / 1024:.1f}"]
        for parse in (fast_downward, pyperplan):
            try:
                seconds = median_seconds(parse, domain, problem)
                row += [f"{seconds * 1000:.2f}", f"{size / seconds / 1e6:.2f}"]
            except BaseException as error:  # pyperplan rejects ADL; FD may exit on errors
                row += ["n/a", type(error).__name__]
        print(f"{row[0]:45} {row[1]:>6} {row[2]:>9} {row[3]:>8} {row[4]:>13} {row[5]:>8}")


if __name__ == "__main__":
    main()
