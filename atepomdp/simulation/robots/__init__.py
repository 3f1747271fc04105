"""The robots of the HRC simulation: `simple` (Random, Distance) and `ate` (the ATE-POMDP
robots: the dissertation's per-perspective one, the full-model one, and `factored`'s
robot of several people)."""

from __future__ import annotations

from atepomdp.simulation.robots.ate import AteRobot, BeliefRobot, FullAteRobot
from atepomdp.simulation.robots.factored import FactoredAteRobot
from atepomdp.simulation.robots.simple import DistanceRobot, RandomRobot

__all__ = [
    "AteRobot",
    "BeliefRobot",
    "DistanceRobot",
    "FactoredAteRobot",
    "FullAteRobot",
    "RandomRobot",
]
