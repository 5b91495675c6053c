"""apf from Python: plan and validate PDDL tasks, estimate tabletop scenes from depth images.

``plan``, ``validate`` and ``Scene.read`` take PDDL text or a path (text is what starts with
``(`` or ``;``). Faults raise ``ApfError`` subclasses: ``PddlError`` (with ``.diagnostics``, one
``file:line:col: error: ...`` line per fault), ``InputError``, ``UnsupportedError``.
The Unified Planning engine is ``up_apf``: ``import up_apf`` registers ``OneshotPlanner(name="apf")``.
"""

from ._apf import (
    ApfError,
    Estimate,
    InputError,
    PddlError,
    PlanResult,
    Scene,
    UnsupportedError,
    Validation,
    estimate,
    plan,
    validate,
)

__all__ = [
    "ApfError",
    "Estimate",
    "InputError",
    "PddlError",
    "PlanResult",
    "Scene",
    "UnsupportedError",
    "Validation",
    "estimate",
    "plan",
    "validate",
]
