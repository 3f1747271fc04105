"""The HRC simulation: a loop over steps, teammates behind one interface, metrics.

`simulate(layout, SimulationConfig(team=...))` returns the tidy episode frame;
`summary(frame)` the mean/σ table of the dissertation's tables 4.1–4.12. Modules: `world`
(the episode's state), `teammate` (the interface), `people` and `robots` (who thinks
how), `teams` (the registry of teams), `loop` (the episode and `simulate`), `metrics`
(frames and summaries), `whereabouts` (what the full-model robot knows of the person while
it does not watch), `studies` (measurements built on `simulate`, e.g. `location_study`).
"""

from __future__ import annotations

from atepomdp.simulation.loop import SimulationConfig, make_team, run_episode, simulate
from atepomdp.simulation.metrics import EPISODE_COLUMNS, format_summary, summary

__all__ = [
    "EPISODE_COLUMNS",
    "SimulationConfig",
    "format_summary",
    "make_team",
    "run_episode",
    "simulate",
    "summary",
]
