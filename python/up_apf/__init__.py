"""apf as a Unified Planning engine.

``import up_apf`` registers the engine with Unified Planning's factory, then::

    from unified_planning.shortcuts import OneshotPlanner
    with OneshotPlanner(name="apf") as planner:          # optimal: A* with LM-cut
        result = planner.solve(problem)
    with OneshotPlanner(name="apf", params={"search": "lazy-gbfs", "heuristic": "ff"}) as planner:
        result = planner.solve(problem)                  # satisficing

The problem goes to apf as PDDL (Unified Planning's own writer), apf's plan comes back as
Unified Planning actions and is checked by apf's validator before it is returned. apf's outcomes
map to Unified Planning's statuses as Fast Downward's exit codes do.
"""

from __future__ import annotations

from typing import IO, Callable, Optional, Union

import unified_planning as up
from unified_planning.engines import (
    Credits,
    Engine,
    OptimalityGuarantee,
    PlanGenerationResult,
    PlanGenerationResultStatus,
)
from unified_planning.engines.mixins import OneshotPlannerMixin
from unified_planning.io import PDDLWriter
from unified_planning.model import ProblemKind
from unified_planning.plans import ActionInstance, SequentialPlan

import apf

__all__ = ["ApfPlanner", "status_of"]

# Heuristics that never overestimate: A* with one of them finds optimal plans.
ADMISSIBLE = {"lmcut", "lmcp-uniform", "lmcp-optimal", "hmax", "blind"}

_STATUS = {
    "unsolvable": PlanGenerationResultStatus.UNSOLVABLE_PROVEN,
    "incomplete": PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY,
    "out-of-time": PlanGenerationResultStatus.TIMEOUT,
    "out-of-memory": PlanGenerationResultStatus.MEMOUT,
}


def status_of(outcome: str, optimal: bool) -> PlanGenerationResultStatus:
    """Unified Planning's status for an apf outcome (`apf.PlanResult.outcome`)."""
    if outcome == "solved":
        if optimal:
            return PlanGenerationResultStatus.SOLVED_OPTIMALLY
        return PlanGenerationResultStatus.SOLVED_SATISFICING
    return _STATUS.get(outcome, PlanGenerationResultStatus.INTERNAL_ERROR)


class ApfPlanner(Engine, OneshotPlannerMixin):
    """apf's classical planner: A* with LM-cut by default (optimal), any of apf's searches and
    heuristics through ``params`` (``search``, ``heuristic``, ``weight``)."""

    def __init__(self, search: str = "astar", heuristic: Optional[str] = None, weight: int = 5):
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        self._search = search
        self._heuristic = heuristic
        self._weight = weight

    @property
    def name(self) -> str:
        return "apf"

    @staticmethod
    def get_credits(**kwargs) -> Optional[Credits]:
        return Credits(
            "apf",
            "the apf authors",
            "",
            "",
            "MIT OR Apache-2.0",
            "A classical planner (A*, greedy and lazy search; LM-cut, h_max, h_add, h_FF) from apf, the Axiomatic Particle Filter toolkit.",
            "apf's PDDL planner, reached through its Python bindings.",
        )

    @staticmethod
    def supported_kind() -> ProblemKind:
        kind = ProblemKind(version=2)
        kind.set_problem_class("ACTION_BASED")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_conditions_kind("NEGATIVE_CONDITIONS")
        kind.set_conditions_kind("DISJUNCTIVE_CONDITIONS")
        kind.set_conditions_kind("EXISTENTIAL_CONDITIONS")
        kind.set_conditions_kind("UNIVERSAL_CONDITIONS")
        kind.set_conditions_kind("EQUALITIES")
        kind.set_effects_kind("CONDITIONAL_EFFECTS")
        kind.set_effects_kind("FORALL_EFFECTS")
        kind.set_effects_kind("STATIC_FLUENTS_IN_BOOLEAN_ASSIGNMENTS")
        kind.set_effects_kind("FLUENTS_IN_BOOLEAN_ASSIGNMENTS")
        kind.set_quality_metrics("ACTIONS_COST")
        kind.set_actions_cost_kind("STATIC_FLUENTS_IN_ACTIONS_COST")
        kind.set_actions_cost_kind("INT_NUMBERS_IN_ACTIONS_COST")
        # Unified Planning reads every PDDL number as real (the IPC's integer costs included);
        # apf plans whole non-negative costs and reports others as UNSUPPORTED_PROBLEM.
        kind.set_actions_cost_kind("REAL_NUMBERS_IN_ACTIONS_COST")
        kind.set_quality_metrics("PLAN_LENGTH")
        # Numbers apf's planner never reads (an estimate's poses without yaw): an action cost
        # without a value is refused as unsupported.
        kind.set_initial_state("UNDEFINED_INITIAL_NUMERIC")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= ApfPlanner.supported_kind()

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        # The default, A* with LM-cut, is optimal; other params may not be, and say so in
        # their status.
        return True

    def _optimal(self, heuristic: str) -> bool:
        return self._search == "astar" and heuristic in ADMISSIBLE

    def _solve(
        self,
        problem: "up.model.AbstractProblem",
        heuristic: Optional[Callable[["up.model.state.State"], Optional[float]]] = None,
        timeout: Optional[float] = None,
        output_stream: Optional[Union["IO[str]", "up.engines.mixins.oneshot_planner.IO[str]"]] = None,
    ) -> PlanGenerationResult:
        writer = PDDLWriter(problem)
        domain, task = writer.get_domain(), writer.get_problem()
        logs = []
        try:
            result = apf.plan(
                domain,
                task,
                search=self._search,
                heuristic=self._heuristic,
                time_limit=timeout,
                weight=self._weight,
            )
        except apf.UnsupportedError as error:
            return self._result(PlanGenerationResultStatus.UNSUPPORTED_PROBLEM, None, [str(error)])
        except apf.ApfError as error:
            return self._result(PlanGenerationResultStatus.INTERNAL_ERROR, None, [str(error)])
        if result.outcome != "solved":
            return self._result(status_of(result.outcome, False), None, logs)
        verdict = apf.validate(domain, task, result.text)
        if not verdict.valid:
            return self._result(
                PlanGenerationResultStatus.INTERNAL_ERROR,
                None,
                [f"apf's plan does not validate: {verdict.fault}"],
            )
        plan = SequentialPlan(
            [self._action(writer, problem, step) for step in result.steps],
            problem.environment,
        )
        status = status_of(result.outcome, self._optimal(result.heuristic))
        return self._result(status, plan, logs)

    @staticmethod
    def _action(writer: PDDLWriter, problem, step: str) -> ActionInstance:
        name, *arguments = step.strip("()").split()
        action = _item(writer, name)
        objects = [problem.environment.expression_manager.ObjectExp(_item(writer, a)) for a in arguments]
        return ActionInstance(action, objects)

    def _result(self, status, plan, logs) -> PlanGenerationResult:
        messages = [up.engines.LogMessage(up.engines.LogLevel.INFO, line) for line in logs]
        return PlanGenerationResult(status, plan, self.name, log_messages=messages)


def _item(writer: PDDLWriter, name: str):
    """The Unified Planning item PDDL writes as `name` (apf prints names in lower case)."""
    try:
        return writer.get_item_named(name)
    except (KeyError, up.exceptions.UPException):
        for written, item in writer.nto_renamings.items():
            if written.lower() == name.lower():
                return item
        raise


up.environment.get_environment().factory.add_engine("apf", __name__, "ApfPlanner")
