"""ATE-POMDPs: the model of the tasks a person could be doing, built, started, solved.

`model` (one `AteModel` for the dissertation's per-perspective models and the full ones;
`RobustAteModel` for weighted paths, pauses and a noisy sensor), `build` (from the
person's behaviours: arrays and file header; `robust_ate_model` from any paths),
`beliefs` (b_partial, b_full and the run-time beliefs), `planning` (how a model is
solved: exact within a budget, else the grid), `bank` (the solved models a robot thinks
with), `factored` (one belief per person).
"""

from __future__ import annotations

from atepomdp.ate.build import (
    ate_model_from_trajectories,
    build_ate_model,
    build_full_ate_model,
    robust_ate_model,
)
from atepomdp.ate.model import FULL, VARIANTS, AteModel, AteRewards, RobustAteModel

__all__ = [
    "FULL",
    "VARIANTS",
    "AteModel",
    "AteRewards",
    "RobustAteModel",
    "ate_model_from_trajectories",
    "build_ate_model",
    "build_full_ate_model",
    "robust_ate_model",
]
