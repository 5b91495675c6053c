"""The Unified Planning engine: `OneshotPlanner(name="apf")` on a problem built in Python, on
benchmark tasks beside up-fast-downward (the same plan cost), and on the tabletop domain read by
UP's PDDL reader with the problems apf writes."""

import os
import warnings
from pathlib import Path

import numpy
import pytest

up = pytest.importorskip("unified_planning")

import up_apf  # noqa: E402,F401  (registers the engine)
from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.io import PDDLReader, PDDLWriter  # noqa: E402
from unified_planning.shortcuts import (  # noqa: E402
    BoolType,
    Fluent,
    InstantaneousAction,
    MinimizeActionCosts,
    Not,
    Object,
    OneshotPlanner,
    PlanValidator,
    Problem,
    UserType,
    get_environment,
)

import apf  # noqa: E402

get_environment().credits_stream = None
REPO = Path(__file__).resolve().parents[2]
BENCHMARKS = Path(os.environ.get("APF_BENCHMARKS", REPO.parent / "shared" / "benchmarks"))


def robot_problem() -> Problem:
    """A robot moves between connected rooms to the last one."""
    location = UserType("Location")
    at = Fluent("at", BoolType(), place=location)
    connected = Fluent("connected", BoolType(), a=location, b=location)
    move = InstantaneousAction("move", origin=location, target=location)
    origin, target = move.parameters
    move.add_precondition(at(origin))
    move.add_precondition(connected(origin, target))
    move.add_effect(at(origin), False)
    move.add_effect(at(target), True)
    problem = Problem("robot")
    problem.add_fluent(at, default_initial_value=False)
    problem.add_fluent(connected, default_initial_value=False)
    problem.add_action(move)
    rooms = [Object(f"room{k}", location) for k in range(5)]
    problem.add_objects(rooms)
    for a, b in zip(rooms, rooms[1:]):
        problem.set_initial_value(connected(a, b), True)
    problem.set_initial_value(connected(rooms[0], rooms[3]), True)
    problem.set_initial_value(at(rooms[0]), True)
    problem.add_goal(at(rooms[4]))
    problem.add_goal(Not(at(rooms[0])))
    return problem


def test_a_problem_built_in_python_is_solved_optimally():
    problem = robot_problem()
    with OneshotPlanner(name="apf") as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_OPTIMALLY
    assert [str(a) for a in result.plan.actions] == ["move(room0, room3)", "move(room3, room4)"]
    with PlanValidator(problem_kind=problem.kind) as validator:
        assert validator.validate(problem, result.plan)


def test_satisficing_params_say_satisficing():
    with OneshotPlanner(name="apf", params={"search": "lazy-gbfs", "heuristic": "ff"}) as planner:
        result = planner.solve(robot_problem())
    assert result.status == Status.SOLVED_SATISFICING


def test_an_unsolvable_problem_is_proven_so():
    problem = robot_problem()
    problem.clear_goals()
    location = problem.user_type("Location")
    problem.add_object(Object("island", location))
    problem.add_goal(problem.fluent("at")(problem.object("island")))
    with OneshotPlanner(name="apf") as planner:
        assert planner.solve(problem).status == Status.UNSOLVABLE_PROVEN


def test_a_cost_that_is_not_whole_is_unsupported():
    problem = robot_problem()
    problem.add_quality_metric(MinimizeActionCosts({problem.action("move"): 1.5}))
    with OneshotPlanner(name="apf") as planner:
        result = planner.solve(problem)
    assert result.status == Status.UNSUPPORTED_PROBLEM
    assert "non-negative integers" in result.log_messages[0].message


TASKS = [
    ("blocks", "probBLOCKS-5-0.pddl"),
    ("gripper", "prob01.pddl"),
    ("transport-opt08-strips", "p01.pddl"),
    ("miconic", "s2-0.pddl"),
    ("elevators-opt08-strips", "p01.pddl"),
]


@pytest.mark.parametrize("domain,task", TASKS)
def test_the_same_plan_cost_as_fast_downward(domain, task):
    folder = BENCHMARKS / domain
    if not folder.is_dir():
        pytest.skip(f"SKIPPED: no benchmarks at {BENCHMARKS} (set APF_BENCHMARKS)")
    problem = PDDLReader().parse_problem(str(folder / "domain.pddl"), str(folder / task))
    writer = PDDLWriter(problem)
    pddl = (writer.get_domain(), writer.get_problem())

    def cost(plan) -> float:
        verdict = apf.validate(*pddl, writer.get_plan(plan))
        assert verdict.valid, verdict.fault
        return verdict.cost

    with OneshotPlanner(name="apf") as planner:
        ours = planner.solve(problem, timeout=120)
    with OneshotPlanner(name="fast-downward-opt") as planner:
        theirs = planner.solve(problem, timeout=120)
    assert ours.status == Status.SOLVED_OPTIMALLY, ours.log_messages
    # up-fast-downward reports its optimal configuration's plans as SOLVED_SATISFICING.
    assert theirs.status in (Status.SOLVED_OPTIMALLY, Status.SOLVED_SATISFICING)
    assert cost(ours.plan) == cost(theirs.plan)


# The tabletop domain (docs/unified-planning.md): UP's reader takes it with the problems apf
# writes once it accepts the object `table` of type `table`.
TABLETOP = REPO / "domains" / "tabletop.pddl"
SCENES = sorted((REPO / "problems").glob("*.pddl"))
TOWER = REPO / "problems" / "cluttered-tower-of-colgate.pddl"


@pytest.fixture
def names_shared_with_types():
    """UP refuses an object named like a type unless `error_used_name` is off; it then warns."""
    environment = get_environment()
    before = environment.error_used_name
    environment.error_used_name = False
    yield
    environment.error_used_name = before


def read_tabletop(problem: str, path: Path):
    path.write_text(problem)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Name table already defined")
        return PDDLReader().parse_problem(str(TABLETOP), str(path))


def plan_text(plan) -> str:
    """The plan in apf's names (UP keeps the names it read)."""
    return "\n".join(
        f"({step.action.name} {' '.join(str(p) for p in step.actual_parameters)})"
        for step in plan.actions
    )


def solve_tabletop(problem_text: str, folder: Path) -> float:
    """Reads a tabletop problem with UP, solves it with apf's engine and up-fast-downward, checks
    both plans on apf's own files and returns the cost they share."""
    problem = read_tabletop(problem_text, folder / "problem.pddl")
    with OneshotPlanner(name="apf") as planner:
        ours = planner.solve(problem, timeout=120)
    assert ours.status == Status.SOLVED_OPTIMALLY, ours.log_messages
    if not problem.kind.has_undefined_initial_numeric():  # UP's validator needs every number
        with PlanValidator(problem_kind=problem.kind) as validator:
            assert validator.validate(problem, ours.plan)
    verdict = apf.validate(str(TABLETOP), problem_text, plan_text(ours.plan))
    assert verdict.valid, verdict.fault
    # Through UP or not, apf finds the same optimal cost.
    assert verdict.cost == apf.plan(str(TABLETOP), problem_text).cost
    # Fast Downward's translator takes no negative numbers in :init: it gets the symbolic task;
    # its LM-cut has no conditional effects (pick-from-container): A* with h_max is as optimal.
    symbolic = apf.Scene.read(problem_text).write(poses=False)
    optimal = {"fast_downward_search_config": "astar(hmax())"}
    with OneshotPlanner(name="fast-downward", params=optimal) as planner:
        theirs = planner.solve(read_tabletop(symbolic, folder / "symbolic.pddl"), timeout=120)
    assert theirs.status in (Status.SOLVED_OPTIMALLY, Status.SOLVED_SATISFICING), theirs.log_messages
    their_verdict = apf.validate(str(TABLETOP), problem_text, plan_text(theirs.plan))
    assert their_verdict.valid, their_verdict.fault
    assert their_verdict.cost == verdict.cost
    return verdict.cost


@pytest.mark.parametrize("scene", SCENES, ids=[s.stem for s in SCENES])
def test_up_reads_and_plans_the_scenes_apf_writes(scene, names_shared_with_types, tmp_path):
    written = apf.Scene.read(str(scene)).write()
    cost = solve_tabletop(written, tmp_path)
    assert cost == apf.plan(str(TABLETOP), str(scene)).cost


# UP's writer prints the estimated poses as decimals and says they are not exact: no action reads them.
@pytest.mark.filterwarnings("ignore:The PDDL printer cannot exactly represent")
def test_up_reads_and_plans_an_estimates_problem(names_shared_with_types, tmp_path):
    depth = numpy.array(apf.Scene.read(str(TOWER)).render_depth(seed=3), dtype=numpy.uint16)
    estimate = apf.estimate(depth, ["block1", "block2", "colgate"], seed=1)
    # The estimate's problem has no goal; give it the tower's.
    goal = "(:goal (and (on block1 table) (on colgate block1) (on block2 colgate)))"
    problem = estimate.pddl.replace("(:goal (and))", goal)
    assert goal in problem, estimate.pddl
    assert solve_tabletop(problem, tmp_path) == 6

