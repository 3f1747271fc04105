"""The one place the experiment calls the HRC simulation (`atepomdp.simulation.simulate`).

A thin adapter: it maps a `Configuration` to a `SimulationConfig`, and hands the
simulation the policy bank its team names (`atepomdp.ate.bank.bank_for`) whose solve
function is the preparation stage's `Planner`, so every policy comes out of the solution
cache. Banks are kept per process and layout: a worker loads each policy once however many
configurations it runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from atepomdp import layouts
from atepomdp.ate.bank import bank_for
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import Planner
from atepomdp.behaviours import learn_behaviours
from atepomdp.experiment.grid import Configuration
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.simulation.loop import SimulationConfig, simulate

_BANKS: dict[tuple[str, str, str], PolicyBank[AteModel]] = {}


@dataclass(frozen=True)
class Simulation:
    """simulate(config, episodes, seed) with the ATE robots solving through `solver`."""

    solver: Planner = field(default_factory=Planner)

    def bank(self, layout: str, name: str) -> PolicyBank[AteModel]:
        """This process's policy bank for a layout and bank name (`D`, `S`, `D-full`,
        `S-full`), made on first use."""
        key = (layout, name, self.solver.fingerprint)
        if key not in _BANKS:
            behaviours = learn_behaviours(layouts.load(layout))
            _BANKS[key] = bank_for(behaviours, name, solve=self.solver.solve)
        return _BANKS[key]

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """Simulate `episodes` episodes of one configuration; one row per episode and mate."""
        run = SimulationConfig(
            team=config.team,
            belief=config.belief or None,
            order=config.order,
            episodes=episodes,
            seed=seed,
            collision_cost=config.collision_cost,
        )
        return simulate(config.layout, run, policies=lambda name: self.bank(config.layout, name))


simulate_configuration = Simulation()
