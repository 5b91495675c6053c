#!/usr/bin/env python3
"""Side-by-side planner comparison: apf, Fast Downward and pyperplan on the IPC benchmarks.

    pip install pyperplan up-fast-downward
    cargo build --release
    python3 benches/planners.py [--time-limit 60] [--per-domain N] [--domains a,b] [--planners ...] > results.jsonl
    python3 benches/planners.py --summarize results.jsonl
    python3 benches/planners.py --sizes [--domains a,b]    # FD translator's sizes beside apf's
    python3 benches/planners.py --problems depot/p03.pddl,gripper/prob04.pddl   # just these
    python3 benches/planners.py --suite hard [--time-limit 60] > hard.jsonl
        # per domain, the instances where FD's astar(lmcut()) needs 1-60 s of CPU: problems are
        # tried in size order with FD first, a domain ends at FD's first timeout, and every
        # planner runs on the instances kept

One run at a time. Configurations (FD's and pyperplan's names):
  apf-astar-lmcut   apf plan --search astar --heuristic lmcut (hmax where LM-cut refuses)
  fd-astar-lmcut    fast-downward.py --search "astar(lmcut())"
  pp-astar-lmcut    PYTHONHASHSEED=0 pyperplan -s astar -H lmcut
  apf-lazy-ff       apf plan --search lazy-gbfs --heuristic ff
  fd-lazy-ff        fast-downward.py --evaluator "h=ff()" --search "lazy_greedy([h], preferred=[h])"
  pp-gbf-hff        PYTHONHASHSEED=0 pyperplan -s gbf -H hff
  apf-lama-first    apf plan --alias lama-first
  fd-lama-first     fast-downward.py --alias lama-first
  apf-astar-lmcp-uniform  apf plan --search astar --heuristic lmcp-uniform
  apf-astar-lmcp-optimal  apf plan --search astar --heuristic lmcp-optimal
  fd-astar-lmcp-uniform   fast-downward.py --search "astar(landmark_cost_partitioning(lm_merged([lm_rhw(), lm_hm(m=1)])))"
  fd-astar-lmcp-uniform-rhw  fast-downward.py --search "astar(landmark_cost_partitioning(lm_rhw()))"
  (FD's optimal cost partitioning needs CPLEX or SoPlex, which the up-fast-downward build lacks.)
Each record: solved, plan cost, expansions, evaluations and search seconds (as the planner reports
them, for evaluations per second), CPU seconds (user + system of the child, translator included for
FD), wall seconds; for apf, whether `apf validate` accepts the plan. The time limit is
CPU time for every planner: FD's driver sets `RLIMIT_CPU`, apf is given `--clock cpu`.
"""

import argparse
import collections
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
APF = os.environ.get("APF_BINARY", os.path.join(ROOT, "target", "release", "apf"))


def fd_driver():
    import fast_downward.translate  # noqa: F401

    base = os.path.dirname(os.path.dirname(os.path.dirname(fast_downward.translate.__file__)))
    return os.path.join(base, "up_fast_downward", "downward", "fast-downward.py")


def command(config, domain, problem, limit, work):
    if config.startswith("apf-"):
        search = {"apf-astar-lmcut": ["--search", "astar"],
                  "apf-lazy-ff": ["--search", "lazy-gbfs", "--heuristic", "ff"],
                  "apf-lama-first": ["--alias", "lama-first"],
                  "apf-astar-lmcp-uniform": ["--search", "astar", "--heuristic", "lmcp-uniform"],
                  "apf-astar-lmcp-optimal": ["--search", "astar", "--heuristic", "lmcp-optimal"]}[config]
        return [APF, "plan", domain, problem, "--time-limit", str(limit), "--clock", "cpu",
                "--plan-file", os.path.join(work, "plan")] + search, {}
    if config.startswith("fd-"):
        search = {
            "fd-astar-lmcut": ["--search", "astar(lmcut())"],
            "fd-lazy-ff": ["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"],
            "fd-lama-first": ["--alias", "lama-first"],
            "fd-astar-lmcp-uniform": [
                "--search", "astar(landmark_cost_partitioning(lm_merged([lm_rhw(), lm_hm(m=1)])))"],
            "fd-astar-lmcp-uniform-rhw": ["--search", "astar(landmark_cost_partitioning(lm_rhw()))"],
        }[config]
        # The driver's options come before the files, the search's after them.
        alias = search[:2] if search[0] == "--alias" else []
        search = [] if alias else search
        return [sys.executable, fd_driver(), *alias, "--overall-time-limit", str(limit), "--plan-file",
                os.path.join(work, "plan"), domain, problem] + search, {}
    search = {"pp-astar-lmcut": ["-s", "astar", "-H", "lmcut"], "pp-gbf-hff": ["-s", "gbf", "-H", "hff"]}[config]
    return ["pyperplan"] + search + [domain, problem], {"PYTHONHASHSEED": "0"}


def expansions(config, text):
    patterns = {"apf": r"expanded (\d+),", "fd-": r"Expanded (\d+) state", "pp-": r"(\d+) Nodes expanded"}
    for prefix, pattern in patterns.items():
        if config.startswith(prefix):
            found = re.findall(pattern, text)
            return int(found[-1]) if found else None
    return None


def evaluations(config, text):
    """(states evaluated, search seconds) as the planner reports them."""
    patterns = {"apf": (r"evaluated (\d+),", r"search time ([0-9.]+) s"),
                "fd-": (r"Evaluated (\d+) state", r"Search time: ([0-9.]+)s")}
    for prefix, (count, seconds) in patterns.items():
        if config.startswith(prefix):
            found, took = re.findall(count, text), re.findall(seconds, text)
            if found and took:
                return int(found[-1]), float(took[-1])
    return None, None


def cost(config, text):
    for pattern in [r"; cost = (\d+)", r"Plan cost: (\d+)", r"Plan length: (\d+)"]:
        found = re.findall(pattern, text)
        if found:
            return int(found[-1])
    return None


def run(config, domain, problem, limit):
    with tempfile.TemporaryDirectory() as work:
        args, extra_env = command(config, domain, problem, limit, work)
        env = dict(os.environ, **extra_env)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        try:
            out = subprocess.run(args, cwd=work, env=env, capture_output=True, text=True, timeout=limit * 10 + 30)
            text, code = out.stdout + out.stderr, out.returncode
        except subprocess.TimeoutExpired as expired:
            text, code = (expired.stdout or b"").decode(errors="replace"), None
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if config.startswith("pp-") and os.path.exists(problem + ".soln"):
            with open(problem + ".soln") as f:
                text += "\nPlan length: %d\n" % sum(1 for line in f if line.startswith("("))
            os.unlink(problem + ".soln")
        solved = code == 0 and cost(config, text) is not None
        record = {"solved": solved, "cost": cost(config, text) if solved else None,
                  "expanded": expansions(config, text) if solved else None,
                  "cpu": round(cpu, 3), "wall": round(wall, 3), "exit": code}
        record["evaluated"], record["search_time"] = evaluations(config, text)
        if config.startswith("apf-") and solved:
            check = subprocess.run([APF, "validate", domain, problem, os.path.join(work, "plan")],
                                   capture_output=True, text=True)
            record["valid"] = check.returncode == 0
        return record


def sizes(benchmarks, wanted):
    """The first problem of each domain: FD's translator's sizes beside apf's grounded task."""
    print("| domain | problem | FD variables | apf variables | FD facts | apf values | apf STRIPS facts "
          "| FD operators | apf operators | FD axioms | apf axioms | apf ≤ FD (variables, values, operators) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|")
    fewer = total = 0
    for folder in sorted(os.listdir(benchmarks)):
        path = os.path.join(benchmarks, folder)
        if not os.path.isdir(path) or (wanted and folder not in wanted):
            continue
        problems = sorted((f for f in os.listdir(path) if f.endswith(".pddl") and "domain" not in f),
                          key=lambda name: (len(name), name))
        domain, problem = os.path.join(path, "domain.pddl"), os.path.join(path, problems[0])
        with tempfile.TemporaryDirectory() as work:
            out = subprocess.run([sys.executable, fd_driver(), "--translate", domain, problem],
                                 cwd=work, capture_output=True, text=True).stdout
        fd = {}
        for key in ["variables", "facts", "operators", "axioms"]:
            found = re.search(rf"Translator {key}: (\d+)", out)
            fd[key] = int(found.group(1)) if found else None
        # The grounded sizes are reported however the search ends; a short limit bounds it.
        with tempfile.TemporaryDirectory() as work:
            stats = os.path.join(work, "stats.json")
            subprocess.run([APF, "plan", domain, problem, "--search", "bfs", "--time-limit", "2",
                            "--stats-json", stats], capture_output=True, text=True)
            grounding = json.load(open(stats))["grounding"] if os.path.exists(stats) else {}
        mine = {key: grounding.get(key) for key in ["variables", "values", "facts", "operators", "axioms"]}
        pairs = [(mine["variables"], fd["variables"]), (mine["values"], fd["facts"]),
                 (mine["operators"], fd["operators"])]
        ok = all(None not in pair and pair[0] <= pair[1] for pair in pairs)
        fewer += ok
        total += 1
        print(f"| {folder} | {problems[0]} | {fd['variables']} | {mine['variables']} | {fd['facts']} | "
              f"{mine['values']} | {mine['facts']} | {fd['operators']} | {mine['operators']} | "
              f"{fd['axioms']} | {mine['axioms']} | {'yes' if ok else 'no'} |")
    print(f"\napf has as few variables, values and operators as FD's translator, or fewer, on {fewer} "
          f"of {total} domains")


def summarize(path):
    rows = [json.loads(line) for line in open(path)]
    configs = sorted({r["config"] for r in rows})
    coverage = collections.defaultdict(lambda: collections.Counter())
    for r in rows:
        coverage[r["domain"]][r["config"]] += r["solved"]
    print("| domain | " + " | ".join(configs) + " |")
    print("|---|" + "---:|" * len(configs))
    for domain in sorted(coverage):
        print(f"| {domain} | " + " | ".join(str(coverage[domain][c]) for c in configs) + " |")
    print("| **total** | " + " | ".join(str(sum(coverage[d][c] for d in coverage)) for c in configs) + " |")
    by_task = collections.defaultdict(dict)
    for r in rows:
        by_task[r["problem"]][r["config"]] = r
    for a, b in [("apf-astar-lmcut", "fd-astar-lmcut"), ("apf-lazy-ff", "fd-lazy-ff"),
                 ("apf-lama-first", "fd-lama-first"),
                 ("apf-astar-lmcp-uniform", "fd-astar-lmcp-uniform"),
                 ("apf-astar-lmcp-uniform", "fd-astar-lmcp-uniform-rhw"),
                 ("apf-astar-lmcp-optimal", "fd-astar-lmcp-uniform"),
                 ("apf-astar-lmcut", "pp-astar-lmcut"), ("apf-lazy-ff", "pp-gbf-hff")]:
        both = [t for t in by_task.values() if a in t and b in t and t[a]["solved"] and t[b]["solved"]]
        if not both:
            continue
        time_ratio = statistics.median(max(t[a]["cpu"], 0.001) / max(t[b]["cpu"], 0.001) for t in both)
        exp = [(t[a]["expanded"], t[b]["expanded"]) for t in both if t[a]["expanded"] and t[b]["expanded"]]
        exp_ratio = statistics.median(x / y for x, y in exp) if exp else float("nan")
        # Per CPU second: FD's search time is CPU time; apf's is wall-clock, so its whole
        # run's CPU time stands in (grounding included, which only lowers apf's rate).
        def rate(r):
            seconds = r["cpu"] if r["config"].startswith("apf-") else r.get("search_time")
            return r["evaluated"] / seconds if r.get("evaluated") and seconds and seconds >= 0.1 else None
        rates = [(rate(t[a]), rate(t[b])) for t in both if rate(t[a]) and rate(t[b])]
        rate = (f"; median evaluations/s {statistics.median(x for x, _ in rates):.0f} vs "
                f"{statistics.median(y for _, y in rates):.0f} per CPU second") if rates else ""
        print(f"{a} vs {b}: {len(both)} solved by both; median CPU ratio {time_ratio:.3f}; "
              f"median expansions ratio {exp_ratio:.3f}{rate}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--benchmarks", default=os.path.join(ROOT, "..", "shared", "benchmarks"))
    parser.add_argument("--time-limit", type=int, default=60)
    parser.add_argument("--per-domain", type=int, default=1000)
    parser.add_argument("--domains", default="")
    parser.add_argument("--planners", default="apf-astar-lmcut,fd-astar-lmcut,apf-lazy-ff,fd-lazy-ff,pp-astar-lmcut,pp-gbf-hff")
    parser.add_argument("--summarize")
    parser.add_argument("--sizes", action="store_true")
    parser.add_argument("--suite", choices=["all", "hard"], default="all")
    parser.add_argument("--problems", default="", help="only these, as folder/problem.pddl,...")
    args = parser.parse_args()
    if args.sizes:
        sizes(args.benchmarks, set(filter(None, args.domains.split(","))))
        return
    if args.summarize:
        summarize(args.summarize)
        return
    wanted = set(filter(None, args.domains.split(",")))
    chosen = set(filter(None, args.problems.split(",")))
    wanted |= {problem.split("/")[0] for problem in chosen}
    for folder in sorted(os.listdir(args.benchmarks)):
        path = os.path.join(args.benchmarks, folder)
        if not os.path.isdir(path) or (wanted and folder not in wanted):
            continue
        problems = sorted((f for f in os.listdir(path) if f.endswith(".pddl") and "domain" not in f),
                          key=lambda name: (len(name), name))[: args.per_domain]
        if chosen:
            problems = [p for p in problems if f"{folder}/{p}" in chosen]
        for problem in problems:
            domain, task = os.path.join(path, "domain.pddl"), os.path.join(path, problem)
            configs = args.planners.split(",")
            if args.suite == "hard":
                probe = run("fd-astar-lmcut", domain, task, args.time_limit)
                # FD's first timeout (its driver's exit 23 can come before 90% of the limit is
                # spent as CPU time, or the wall-clock guard stops it): larger problems are
                # harder still.
                timed_out = probe["exit"] in (23, None) or probe["cpu"] >= args.time_limit * 0.9
                if not probe["solved"] and probe["exit"] != 0 and timed_out:
                    break
                if not (probe["solved"] and 1 <= probe["cpu"] <= 60):
                    continue
                probe.update(config="fd-astar-lmcut", domain=folder, problem=f"{folder}/{problem}")
                print(json.dumps(probe), flush=True)
                configs = [c for c in configs if c != "fd-astar-lmcut"]
            for config in configs:
                record = run(config, domain, task, args.time_limit)
                record.update(config=config, domain=folder, problem=f"{folder}/{problem}")
                print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
