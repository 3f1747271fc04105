"""The one place the experiment calls the HRC simulation (`atepomdp.simulation`).

A thin adapter: it maps a `Configuration` to the simulation's arguments and nothing
else, so the simulation's own design (how it gets its policies, its teams) is reused.
"""

from __future__ import annotations

import pandas as pd

from atepomdp.experiment.grid import Configuration


def simulate_configuration(config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
    """Simulate `episodes` episodes of one configuration; one row per episode and teammate."""
    from atepomdp import simulation  # imported late: workers and tests may not need it

    return simulation.simulate(
        config.layout,
        team=config.team,
        belief=config.belief or None,
        order=config.order,
        episodes=episodes,
        seed=seed,
        collision_cost=config.collision_cost,
    )
