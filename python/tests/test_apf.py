"""apf from Python: planning, validation, scenes and estimation through the bindings, and the
Unified Planning engine beside Fast Downward's. Run with `pytest python/tests` after
`pip install ./python`."""

import os
from pathlib import Path

import numpy
import pytest

import apf

REPO = Path(__file__).resolve().parents[2]
BENCHMARKS = Path(os.environ.get("APF_BENCHMARKS", REPO.parent / "shared" / "benchmarks"))
TOWER = REPO / "problems" / "cluttered-tower-of-colgate.pddl"


def benchmark(domain: str, problem: str) -> tuple[str, str]:
    folder = BENCHMARKS / domain
    if not folder.is_dir():
        pytest.skip(f"SKIPPED: no benchmarks at {BENCHMARKS} (set APF_BENCHMARKS)")
    return str(folder / "domain.pddl"), str(folder / problem)


def test_plan_and_validate_a_benchmark_task():
    domain, problem = benchmark("blocks", "probBLOCKS-4-0.pddl")
    result = apf.plan(domain, problem)
    assert result.outcome == "solved" and result.exit_code == 0
    assert result.heuristic == "lmcut" and result.cost == 6 and len(result.steps) == 6
    verdict = apf.validate(domain, problem, result.text)
    assert verdict.valid and verdict.cost == 6
    broken = apf.validate(domain, problem, "\n".join(result.steps[1:]))
    assert not broken and "step 1" in broken.fault


def test_satisficing_search_finds_a_valid_plan():
    domain, problem = benchmark("gripper", "prob01.pddl")
    result = apf.plan(domain, problem, search="lazy-gbfs", heuristic="ff")
    assert result.outcome == "solved"
    assert apf.validate(domain, problem, result.text).valid


def test_pddl_errors_carry_their_diagnostics():
    domain = """(define (domain d) (:predicates (p))
      (:action a :parameters () :precondition (q) :effect (p)))"""
    problem = "(define (problem x) (:domain d) (:init) (:goal (p)))"
    with pytest.raises(apf.PddlError) as raised:
        apf.plan(domain, problem)
    diagnostics = raised.value.diagnostics
    assert len(diagnostics) == 1
    assert "<domain>:2:" in diagnostics[0] and "undeclared predicate `q`" in diagnostics[0]
    with pytest.raises(apf.InputError):
        apf.plan("no/such/domain.pddl", problem)
    with pytest.raises(ValueError):
        apf.plan(domain, problem, search="dijkstra")


def test_a_scene_reads_and_writes_back():
    scene = apf.Scene.read(str(TOWER))
    assert set(scene.objects) == {"block1", "block2", "colgate"}
    assert scene.relations["block2"] == ("on", "block1")
    again = apf.Scene.read(scene.write())
    assert again.relations == scene.relations
    assert "(= (x" not in scene.write(poses=False)


def test_estimate_a_simulated_frame():
    scene = apf.Scene.read(str(TOWER))
    depth = numpy.array(scene.render_depth(seed=3), dtype=numpy.uint16)
    assert depth.shape == (480, 640)
    estimate = apf.estimate(depth, ["block1", "block2", "colgate"], seed=1)
    assert estimate.good_fit and estimate.probability > 0.5
    assert estimate.hypotheses[0] == (estimate.map_graph, estimate.probability)
    # The stack is seen: one block stands 6 cm up, on the other.
    heights = sorted(round(z, 2) for (_, _, z) in estimate.poses.values())
    assert heights == [0.0, 0.0, 0.06], estimate.poses
    assert "(on block" in estimate.pddl
    with pytest.raises(apf.InputError):
        apf.estimate(depth[:10], ["block1"])
    with pytest.raises(apf.InputError):
        apf.estimate(depth, ["teapot"])
