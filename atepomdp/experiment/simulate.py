"""The one place the experiment calls the HRC simulation (`atepomdp.simulation.simulate`).

A thin adapter: it maps a `Configuration` to the simulation's arguments, and hands the
simulation the policy bank it names (`atepomdp.simulation.policies.bank_for`: an
`AtePolicies` for `D` / `S`, a `FullAtePolicies` for the full-model teams' `D-full` /
`S-full`) whose solve function is the preparation stage's `Solver`, so every policy comes
out of the solution cache. Banks are kept per process and layout: a worker loads each
policy once however many configurations it runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from atepomdp.experiment.grid import Configuration
from atepomdp.experiment.solving import Solver

_BANKS: dict[tuple[str, str, str], object] = {}


@dataclass(frozen=True)
class Simulation:
    """simulate(config, episodes, seed) with the ATE robots solving through `solver`."""

    solver: Solver = field(default_factory=Solver)

    def bank(self, layout: str, variant: str) -> object:
        """This process's policy bank for a layout and variant (`D`, `S`, `D-full`,
        `S-full`), made on first use."""
        from atepomdp import layouts
        from atepomdp.behaviours import learn_behaviours
        from atepomdp.simulation.policies import bank_for

        key = (layout, variant, self.solver.fingerprint)
        if key not in _BANKS:
            behaviours = learn_behaviours(layouts.load(layout))
            _BANKS[key] = bank_for(behaviours, variant, solve=self.solver.solve)
        return _BANKS[key]

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """Simulate `episodes` episodes of one configuration; one row per episode and mate."""
        from atepomdp.simulation import simulate

        return simulate(
            config.layout,
            team=config.team,
            belief=config.belief or None,
            order=config.order,
            episodes=episodes,
            seed=seed,
            collision_cost=config.collision_cost,
            policies=lambda variant: self.bank(config.layout, variant),
        )


simulate_configuration = Simulation()
