#!/usr/bin/env python3
"""Fast Downward's translator's mutex groups, as sets of atoms, for the invariant-synthesis test.

    pip install up-fast-downward
    python3 make_mutex_groups.py ../../../../../../shared/benchmarks

runs `fast-downward.py --translate DOMAIN PROBLEM` on each instance below and writes
`<domain>.json`: the command, and FD's groups as sorted lists of atoms in apf's spelling,
`(on a b)`: the atoms of every finite-domain variable with two or more of them, and every group of
the mutex section (which lists only the groups no variable expresses). Both are useful instances of
FD's monotonicity invariants (Helmert 2009); negated atoms and `<none of those>` are left out.
"""

import importlib.util
import json
import os
import subprocess
import sys
import tempfile

INSTANCES = {
    "blocks": "probBLOCKS-4-0.pddl",
    "gripper": "prob01.pddl",
    "logistics00": "probLOGISTICS-4-0.pddl",
    "depot": "p01.pddl",
}


def atom(text):
    # "Atom on(a, b)" -> "(on a b)"
    name, _, args = text[len("Atom "):].partition("(")
    args = [a.strip() for a in args.rstrip(")").split(",") if a.strip()]
    return "(" + " ".join([name] + args) + ")"


def groups(sas):
    lines = sas.splitlines()
    variables, mutexes, i = [], [], 0
    while i < len(lines):
        if lines[i] == "begin_variable":
            count = int(lines[i + 3])
            variables.append(lines[i + 4:i + 4 + count])
            i += 4 + count
        elif lines[i] == "begin_mutex_group":
            count = int(lines[i + 1])
            pairs = [tuple(map(int, line.split())) for line in lines[i + 2:i + 2 + count]]
            mutexes.append(sorted(atom(variables[v][d]) for v, d in pairs
                                  if variables[v][d].startswith("Atom ")))
            i += 2 + count
        else:
            i += 1
    for values in variables:
        atoms = [atom(value) for value in values if value.startswith("Atom ")]
        if len(atoms) >= 2:
            mutexes.append(sorted(atoms))
    return sorted(mutexes)


def main():
    benchmarks = sys.argv[1]
    spec = importlib.util.find_spec("up_fast_downward")
    driver = os.path.join(os.path.dirname(spec.origin), "downward", "fast-downward.py")
    here = os.path.dirname(os.path.abspath(__file__))
    for domain, problem in INSTANCES.items():
        with tempfile.TemporaryDirectory() as work:
            paths = [os.path.join(benchmarks, domain, f) for f in ("domain.pddl", problem)]
            subprocess.run([sys.executable, driver, "--translate"] + paths, cwd=work,
                           check=True, capture_output=True)
            sas = open(os.path.join(work, "output.sas")).read()
        record = {
            "command": f"fast-downward.py --translate {domain}/domain.pddl {domain}/{problem}",
            "fast_downward": "up-fast-downward (PyPI)",
            "problem": f"{domain}/{problem}",
            "groups": groups(sas),
        }
        with open(os.path.join(here, f"{domain}.json"), "w") as out:
            json.dump(record, out, indent=1)
            out.write("\n")


if __name__ == "__main__":
    main()
