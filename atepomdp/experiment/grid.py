"""The experiment grid of chapter 4: layouts × orders × teams × beliefs, each with its seed.

A configuration's seed is derived from the global seed, its layout and its order alone
(not from its position in the grid, its team, nor the collision cost), so the same seed
gives the same episodes whatever subset is run, in whatever order, with any --jobs;
every team of a table meets the same start cells and arranged orders (common random
numbers: the teams' differences are not sampling noise of the orders); and the cost
sweep re-simulates the same episodes at every cost c.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass

from atepomdp import layouts
from atepomdp.simulation import teams
from atepomdp.simulation.teams import groups
from atepomdp.simulation.world import ORDERS

LAYOUTS: tuple[str, ...] = layouts.CHAPTER_4


@dataclass(frozen=True, order=True)
class Configuration:
    """One experiment: a team on a layout in an order (belief only for ATE teams) at cost c."""

    layout: str
    order: str
    team: str
    belief: str = ""
    collision_cost: int = 1

    @property
    def group(self) -> str:
        """The team with its belief, as a table column group: `ate-d-partial`, `random`."""
        return f"{self.team}-{self.belief}" if self.belief else self.team

    @property
    def key(self) -> str:
        """A file-system-safe name unique in the grid: `sample/random/ate-d-partial/c1`."""
        return f"{self.layout}/{self.order}/{self.group}/c{self.collision_cost}"

    @property
    def label(self) -> str:
        """The team as the dissertation's tables name it: `ATE-POMDP (D) b_partial`."""
        return teams.get(self.team).group_label(self.belief)

    def at_cost(self, cost: int) -> Configuration:
        """The same experiment at another collision cost."""
        return Configuration(self.layout, self.order, self.team, self.belief, cost)


def experiment_grid(
    layouts: Iterable[str] = LAYOUTS,
    orders: Iterable[str] = ORDERS,
    teams: Iterable[str] | None = None,
    collision_cost: int = 1,
) -> list[Configuration]:
    """Every configuration of chapter 4 for these layouts, orders and teams (default: every
    registered team), in table order."""
    team_list = None if teams is None else list(teams)
    return [
        Configuration(layout, order, team, belief, collision_cost)
        for layout in layouts
        for order in orders
        for team, belief in groups(order, team_list)
    ]


def configuration_seed(global_seed: int, config: Configuration) -> int:
    """A 63-bit seed for one configuration, from the global seed, its layout and its order."""
    name = f"{global_seed}|{config.layout}|{config.order}"
    digest = hashlib.sha256(name.encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1
