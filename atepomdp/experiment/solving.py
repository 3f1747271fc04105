"""Solve every model the ATE robots need before any simulation runs.

The simulation owns how a robot gets its policies (which models, which solver method,
the cache); this stage only asks it to obtain them all up front, in this process, so
the parallel workers find every solution in the cache and only read it. It collects,
per model, the method, vector count and seconds, and the files for the report.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from atepomdp.experiment.grid import Configuration

SOLVER_COLUMNS: tuple[str, ...] = (
    "model",
    "layout",
    "variant",
    "perspective",
    "states",
    "method",
    "vectors",
    "seconds",
    "check",
)


@dataclass
class SolvedModels:
    """The solver table (one row per model) and the model files to copy into the report."""

    table: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=SOLVER_COLUMNS))
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def prepare_policies(configs: Sequence[Configuration], models_dir: Path) -> SolvedModels:
    """Have the simulation solve (through the cache) every model these configurations use."""
    from atepomdp import simulation

    prepare = getattr(simulation, "prepare_policies", None)
    if prepare is None:
        return SolvedModels(
            notes=[
                "The simulation offers no up-front solving step; models "
                "were solved on demand by the simulation workers."
            ]
        )
    rows: list[dict] = []
    files: list[Path] = []
    for config in configs:
        for record in prepare(
            config.layout, team=config.team, order=config.order, belief=config.belief
        ):
            rows.append(record)
    table = pd.DataFrame(rows)
    if not table.empty:
        table = table.drop_duplicates(subset=["model"]).reset_index(drop=True)
    return SolvedModels(table=table, files=files)
