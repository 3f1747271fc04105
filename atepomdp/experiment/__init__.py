"""Chapter 4's experiments: the grid of configurations, running them, the cost sweep.

`grid` names every configuration and its seed (teams from the simulation's registry,
layouts from the layouts' registry), `runner` runs them through the HRC simulation (in
processes, resumable), `sweep` adds the collision-cost sweep and eq. 4.1, `solving`
prepares every policy the robots need before the simulations (by `atepomdp.ate.planning`),
`appendix_b` and `reproduction` the rest of the chapter.
"""

from __future__ import annotations

from atepomdp.experiment.grid import LAYOUTS, Configuration, configuration_seed, experiment_grid
from atepomdp.experiment.runner import run_configurations

__all__ = [
    "LAYOUTS",
    "Configuration",
    "configuration_seed",
    "experiment_grid",
    "run_configurations",
]
