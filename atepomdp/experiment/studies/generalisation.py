"""Chapter 4's teams on many random layouts: do its rankings and findings generalise?

Layout i of a study is drawn from the study's seed and i alone (`layout_spec`): its rows
and columns, its object count and its generator seed (`atepomdp.layouts.generator`).
One task is one layout: its behaviours are learned, its ATE models solved once and shared
by every configuration on it (by the grid method seeded with the run-time beliefs unless
told: exact at every belief a robot meets, and two to three times faster than exact
incprune on the small models; no disk cache, so a task stands alone on any worker), and
every chapter-4 team runs ``episodes`` episodes in each order it supports at collision
cost 1. Each configuration's seed comes from the study's seed, the layout and the order
(`configuration_seed`), so every team on a layout meets the same start cells and
orders, as in chapter 4. The rows are the experiment's (`runner.RESULT_COLUMNS`) with the
layout's description in front.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any, ClassVar

import pandas as pd

from atepomdp.ate.bank import banks_on_demand
from atepomdp.ate.planning import STRATEGIES, solver_for
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import ExperimentError
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.experiment.runner import RESULT_COLUMNS, tidy
from atepomdp.experiment.studies.kinds import StudyKind, Task, register
from atepomdp.layouts.generator import random_layout
from atepomdp.simulation import teams
from atepomdp.simulation.loop import SimulationConfig, simulate
from atepomdp.simulation.world import ORDERS

#: the dissertation's teams (the registry's, without this project's full-model ones)
CHAPTER_4_TEAMS: tuple[str, ...] = tuple(t.name for t in teams.teams(lambda t: not t.full))
_STRINGS = {"layout", "order", "team", "belief", "teammate"}
LAYOUT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("task", "string"),
    ("index", "int64"),
    ("rows", "int64"),
    ("cols", "int64"),
    ("objects", "int64"),
    ("starts", "int64"),
    ("layout_seed", "int64"),
)


def layout_spec(
    seed: int, index: int, sizes: tuple[int, int], objects: tuple[int, int], starts: int
) -> dict[str, int]:
    """Layout ``index`` of a study: rows and columns in ``sizes``, objects in ``objects``
    (both inclusive ranges), the generator's seed; from SHA-256 of (seed, index) alone."""
    digest = hashlib.sha256(f"{seed}|{index}".encode()).digest()

    def pick(at: int, low: int, high: int) -> int:
        """An integer in [low, high] from two bytes of the digest."""
        return low + int.from_bytes(digest[at : at + 2], "big") % (high - low + 1)

    rows, cols = pick(0, *sizes), pick(2, *sizes)
    count = min(pick(4, *objects), rows * cols - starts)
    return {
        "index": index,
        "rows": rows,
        "cols": cols,
        "objects": count,
        "starts": starts,
        "layout_seed": int.from_bytes(digest[8:16], "big") >> 1,
    }


@register
@dataclass(frozen=True)
class GeneralisationStudy(StudyKind):
    """Chapter 4's teams on ``layouts`` random layouts, ``episodes`` episodes per team."""

    name: ClassVar[str] = "generalisation"
    columns: ClassVar[tuple[tuple[str, str], ...]] = LAYOUT_COLUMNS + tuple(
        (c, "string" if c in _STRINGS else "int64") for c in RESULT_COLUMNS
    )

    layouts: int = 1000
    episodes: int = 20
    seed: int = 0
    sizes: tuple[int, int] = (5, 7)  # rows and columns, each drawn in this range
    objects: tuple[int, int] = (4, 6)
    starts: int = 1
    teams: tuple[str, ...] = CHAPTER_4_TEAMS
    orders: tuple[str, ...] = ORDERS
    method: str = "grid"  # exact at every belief a robot meets, and the fastest

    def __post_init__(self) -> None:
        """Refuse parameters no layout or team fits."""
        for what, (low, high) in (("sizes", self.sizes), ("objects", self.objects)):
            if not 1 <= low <= high:
                raise ExperimentError(f"{what} must be a range 1 <= low <= high, not {low}..{high}")
        if self.layouts < 0 or self.episodes < 1 or self.starts < 1:
            raise ExperimentError("layouts >= 0, episodes >= 1 and starts >= 1 are needed")
        for team in self.teams:
            teams.get(team)
        unknown = [o for o in self.orders if o not in ORDERS]
        if unknown:
            raise ExperimentError(
                f"unknown order(s) {', '.join(unknown)} (orders: {', '.join(ORDERS)})"
            )
        if self.method not in STRATEGIES:
            raise ExperimentError(
                f"unknown method {self.method!r} (methods: {', '.join(STRATEGIES)})"
            )

    def parameters(self) -> dict[str, Any]:
        """Everything but the number of layouts (more layouts only add tasks)."""
        return {
            "episodes": self.episodes,
            "seed": self.seed,
            "sizes": list(self.sizes),
            "objects": list(self.objects),
            "starts": self.starts,
            "teams": list(self.teams),
            "orders": list(self.orders),
            "method": self.method,
        }

    def tasks(self) -> list[Task]:
        """One task per layout: `layout-000042`."""
        return [
            Task(
                f"layout-{i:06d}",
                layout_spec(self.seed, i, self.sizes, self.objects, self.starts),
            )
            for i in range(self.layouts)
        ]

    def configurations(self, layout: str) -> list[Configuration]:
        """The (order, team, belief) configurations run on one layout, in table order."""
        return [
            Configuration(layout, order, team, belief, 1)
            for order in self.orders
            for team, belief in teams.groups(order, self.teams)
        ]

    def run(self, task: Task) -> pd.DataFrame:
        """Every configuration on the task's layout: one row per episode and teammate."""
        spec = task.params
        layout = random_layout(
            spec["rows"], spec["cols"], spec["objects"], spec["starts"], seed=spec["layout_seed"]
        )
        behaviours = learn_behaviours(layout)
        solve = solver_for(self.method, cache=None)
        policies = banks_on_demand(behaviours, solve)

        frames = []
        for config in self.configurations(layout.name):
            run = SimulationConfig(
                team=config.team,
                belief=config.belief or None,
                order=config.order,
                episodes=self.episodes,
                seed=configuration_seed(self.seed, config),
                collision_cost=config.collision_cost,
            )
            frame = simulate(layout, run, behaviours=behaviours, policies=policies)
            frames.append(tidy(frame, config))
        out = pd.concat(frames, ignore_index=True)
        for i, (column, _) in enumerate(LAYOUT_COLUMNS):
            out.insert(i, column, task.key if column == "task" else spec[column])
        return out
