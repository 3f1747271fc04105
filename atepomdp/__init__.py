"""atepomdp: intention inference with Action Trajectory Encapsulated POMDPs.

The data flow, one module (or package) per arrow:
layouts -> behaviours -> ate (models) -> formats (.POMDP) -> solver -> pomdp (policy,
belief) -> simulation -> experiment -> report; `pomdp` is the generic toolkit under it.

The public API is importable from the top level (``import atepomdp as ap``;
``ap.PomdpSolve(horizon=4).solve(ap.read_pomdp("tiger.POMDP"))``). Names are loaded on
first use, so ``import atepomdp`` stays fast for the command line.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# public name -> the module that owns it
_PUBLIC: dict[str, str] = {
    "AtepomdpError": "atepomdp.errors",
    "LocatedError": "atepomdp.errors",
    "ModelError": "atepomdp.errors",
    "SolverError": "atepomdp.errors",
    "ImpossibleObservation": "atepomdp.errors",
    "TabularPOMDP": "atepomdp.pomdp.model",
    "read_pomdp": "atepomdp.formats.pomdp_read",
    "parse_pomdp": "atepomdp.formats.pomdp_read",
    "write_pomdp": "atepomdp.formats.pomdp_write",
    "format_pomdp": "atepomdp.formats.pomdp_write",
    "read_alpha": "atepomdp.formats.alpha",
    "write_alpha": "atepomdp.formats.alpha",
    "read_pg": "atepomdp.formats.pg",
    "PomdpSolve": "atepomdp.solver.pomdpsolve",
    "Solution": "atepomdp.solver.pomdpsolve",
    "SolutionCache": "atepomdp.solver.cache",
    "Stage": "atepomdp.solver.stages",
    "StagedSolution": "atepomdp.solver.stages",
    "solve_stages": "atepomdp.solver.stages",
    "AlphaVectors": "atepomdp.pomdp.policy",
    "AlphaVectorPolicy": "atepomdp.pomdp.policy",
    "PolicyGraph": "atepomdp.pomdp.policy",
    "PolicyTree": "atepomdp.pomdp.policy",
    "DiscreteUpdater": "atepomdp.pomdp.belief",
    "b_partial": "atepomdp.ate.beliefs",
    "b_full": "atepomdp.ate.beliefs",
    "stepthrough": "atepomdp.pomdp.stepthrough",
    "history": "atepomdp.pomdp.stepthrough",
    "learn_behaviours": "atepomdp.behaviours",
    "random_layout": "atepomdp.layouts.generator",
    "build_ate_model": "atepomdp.ate.build",
    "build_full_ate_model": "atepomdp.ate.build",
    "robust_ate_model": "atepomdp.ate.build",
    "path_distribution": "atepomdp.behaviours",
    "evaluate": "atepomdp.pomdp.evaluation",
    "evaluate_exact": "atepomdp.pomdp.evaluation",
    "regret": "atepomdp.pomdp.evaluation",
    "Evaluation": "atepomdp.pomdp.evaluation",
    "from_spec": "atepomdp.pomdp.spec",
    "read_model": "atepomdp.formats",
    "write_model": "atepomdp.formats",
    "sample_belief_space": "atepomdp.pomdp.belief_space",
    "estimate_belief_for_nodes": "atepomdp.pomdp.belief_space",
}
# public module -> where it lives
_MODULES: dict[str, str] = {"examples": "atepomdp.pomdp.examples", "layouts": "atepomdp.layouts"}

__all__ = [
    "AlphaVectorPolicy",
    "AlphaVectors",
    "AtepomdpError",
    "DiscreteUpdater",
    "Evaluation",
    "ImpossibleObservation",
    "LocatedError",
    "ModelError",
    "PolicyGraph",
    "PolicyTree",
    "PomdpSolve",
    "Solution",
    "SolutionCache",
    "SolverError",
    "Stage",
    "StagedSolution",
    "TabularPOMDP",
    "__version__",
    "b_full",
    "b_partial",
    "build_ate_model",
    "build_full_ate_model",
    "estimate_belief_for_nodes",
    "evaluate",
    "evaluate_exact",
    "examples",
    "format_pomdp",
    "from_spec",
    "history",
    "layouts",
    "learn_behaviours",
    "parse_pomdp",
    "path_distribution",
    "random_layout",
    "read_alpha",
    "read_model",
    "read_pg",
    "read_pomdp",
    "regret",
    "robust_ate_model",
    "sample_belief_space",
    "solve_stages",
    "stepthrough",
    "write_alpha",
    "write_model",
    "write_pomdp",
]

if TYPE_CHECKING:
    from atepomdp import layouts
    from atepomdp.ate.beliefs import b_full, b_partial
    from atepomdp.ate.build import build_ate_model, build_full_ate_model
    from atepomdp.behaviours import learn_behaviours
    from atepomdp.errors import (
        AtepomdpError,
        ImpossibleObservation,
        LocatedError,
        ModelError,
        SolverError,
    )
    from atepomdp.formats import read_model, write_model
    from atepomdp.formats.alpha import read_alpha, write_alpha
    from atepomdp.formats.pg import read_pg
    from atepomdp.formats.pomdp_read import parse_pomdp, read_pomdp
    from atepomdp.formats.pomdp_write import format_pomdp, write_pomdp
    from atepomdp.pomdp import examples
    from atepomdp.pomdp.belief import DiscreteUpdater
    from atepomdp.pomdp.belief_space import estimate_belief_for_nodes, sample_belief_space
    from atepomdp.pomdp.evaluation import Evaluation, evaluate, evaluate_exact, regret
    from atepomdp.pomdp.model import TabularPOMDP
    from atepomdp.pomdp.policy import AlphaVectorPolicy, AlphaVectors, PolicyGraph, PolicyTree
    from atepomdp.pomdp.spec import from_spec
    from atepomdp.pomdp.stepthrough import history, stepthrough
    from atepomdp.solver.cache import SolutionCache
    from atepomdp.solver.pomdpsolve import PomdpSolve, Solution
    from atepomdp.solver.stages import Stage, StagedSolution, solve_stages


def __getattr__(name: str) -> Any:
    """Load a public name from its owning module the first time it is asked for."""
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
    elif name in _MODULES:
        value = importlib.import_module(_MODULES[name])
    else:
        raise AttributeError(f"module 'atepomdp' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names, for tab completion."""
    return __all__
