"""The one place the experiment calls the HRC simulation (`atepomdp.simulation.simulate`).

A thin adapter: it maps a `Configuration` to a `SimulationConfig`, and hands the
simulation the policy bank its team names (`atepomdp.ate.bank.bank_for`) whose solve
function is the preparation stage's `Planner`, so every policy comes out of the solution
cache. Banks are kept per process and layout: a worker loads each policy once however many
configurations it runs. So are the episodes that had no collision, per configuration less
its cost: the cost never entered them, so the sweep takes them as they are at every other
cost and simulates only those that collided.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import Any

import pandas as pd

from atepomdp import layouts
from atepomdp.ate.bank import bank_for
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import Planner
from atepomdp.behaviours import learn_behaviours
from atepomdp.experiment.grid import Configuration
from atepomdp.layouts import Layout
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.simulation.loop import SimulationConfig, episode_rows, simulate

_BANKS: dict[tuple[str, str, str], PolicyBank[AteModel]] = {}
# (layout, planner fingerprint, configuration at cost 0) -> collision-free episodes' rows
_COLLISION_FREE: dict[tuple[str, str, SimulationConfig], dict[int, list[dict[str, Any]]]] = {}


@functools.lru_cache(maxsize=64)
def _layout(name: str) -> Layout:
    """A shipped layout, parsed once per process (a `Layout` is immutable)."""
    return layouts.load(name)


@dataclass(frozen=True)
class Simulation:
    """simulate(config, episodes, seed) with the ATE robots solving through `solver`;
    `rows` gives the same episodes as rows, before they become a frame."""

    solver: Planner = field(default_factory=Planner)

    def bank(self, layout: str, name: str) -> PolicyBank[AteModel]:
        """This process's policy bank for a layout and bank name (`D`, `S`, `D-full`,
        `S-full`), made on first use."""
        key = (layout, name, self.solver.fingerprint)
        if key not in _BANKS:
            behaviours = learn_behaviours(_layout(layout))
            _BANKS[key] = bank_for(behaviours, name, solve=self.solver.solve)
        return _BANKS[key]

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """Simulate `episodes` episodes of one configuration; one row per episode and mate."""
        layout, run, options = self._arguments(config, episodes, seed)
        return simulate(layout, run, **options)

    def rows(self, config: Configuration, episodes: int, seed: int) -> list[dict[str, Any]]:
        """The episodes of `__call__` as `episode_rows` gives them (no frame is built)."""
        layout, run, options = self._arguments(config, episodes, seed)
        return episode_rows(layout, run, **options)

    def _arguments(
        self, config: Configuration, episodes: int, seed: int
    ) -> tuple[Layout, SimulationConfig, dict[str, Any]]:
        """What `simulate` and `episode_rows` are given for one configuration: the layout,
        the simulation's configuration, this process's banks and collision-free episodes."""
        run = _run(config, episodes, seed)
        options = dict(
            policies=lambda name: self.bank(config.layout, name),
            collision_free=self.collision_free(config.layout, run),
        )
        return _layout(config.layout), run, options

    def collision_free(self, layout: str, run: SimulationConfig) -> dict[int, list[dict[str, Any]]]:
        """This process's collision-free episodes of a configuration at any cost (the
        ``collision_free`` of `simulate`), keyed by everything but the cost."""
        key = (layout, self.solver.fingerprint, replace(run, collision_cost=0))
        return _COLLISION_FREE.setdefault(key, {})


def _run(config: Configuration, episodes: int, seed: int) -> SimulationConfig:
    """The simulation's configuration of one experiment configuration."""
    return SimulationConfig(
        team=config.team,
        belief=config.belief or None,
        order=config.order,
        episodes=episodes,
        seed=seed,
        collision_cost=config.collision_cost,
    )


simulate_configuration = Simulation()
