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

from atepomdp.simulation.hrc import ATE_TEAMS, BELIEFS, FULL_TEAMS, ORDERS, TEAMS

LAYOUTS: tuple[str, ...] = ("sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7")
ROBOT_TEAMS = frozenset({"random", "distance"}) | ATE_TEAMS
S_TEAMS = frozenset({"ate-s", "ate-s-full"})  # random order only (dissertation §4.1.2)

TEAM_LABELS: dict[str, str] = {
    "none": "None",
    "human": "Human",
    "random": "Random",
    "distance": "Distance",
    "ate-d": "ATE-POMDP (D)",
    "ate-s": "ATE-POMDP (S)",
    "ate-d-full": "ATE-POMDP full (D)",
    "ate-s-full": "ATE-POMDP full (S)",
}
BELIEF_LABELS: dict[str, str] = {"partial": "b_partial", "full": "b_full"}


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
        name = TEAM_LABELS[self.team]
        return f"{name} {BELIEF_LABELS[self.belief]}" if self.belief else name

    def at_cost(self, cost: int) -> Configuration:
        """The same experiment at another collision cost."""
        return Configuration(self.layout, self.order, self.team, self.belief, cost)


def team_groups(order: str, teams: Iterable[str] = TEAMS) -> list[tuple[str, str]]:
    """(team, belief) column groups of one order, in the dissertation's column order.

    Non-ATE teams first, then b_partial's ATE teams, then b_full's (the dissertation's
    columns), then the full-model teams as extra columns the same way; S only in random
    order.
    """
    chosen = [t for t in TEAMS if t in set(teams)]
    if order == "arranged":
        chosen = [t for t in chosen if t not in S_TEAMS]
    groups = [(t, "") for t in chosen if t not in ATE_TEAMS]
    for kind in (ATE_TEAMS - FULL_TEAMS, FULL_TEAMS):
        for belief in BELIEFS:
            groups += [(t, belief) for t in chosen if t in kind]
    return groups


def experiment_grid(
    layouts: Iterable[str] = LAYOUTS,
    orders: Iterable[str] = ORDERS,
    teams: Iterable[str] = TEAMS,
    collision_cost: int = 1,
) -> list[Configuration]:
    """Every configuration of chapter 4 for these layouts, orders and teams, in table order."""
    team_list = list(teams)
    return [
        Configuration(layout, order, team, belief, collision_cost)
        for layout in layouts
        for order in orders
        for team, belief in team_groups(order, team_list)
    ]


def configuration_seed(global_seed: int, config: Configuration) -> int:
    """A 63-bit seed for one configuration, from the global seed, its layout and its order."""
    name = f"{global_seed}|{config.layout}|{config.order}"
    digest = hashlib.sha256(name.encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1
