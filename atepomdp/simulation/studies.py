"""Studies over the HRC simulation that `reproduce` and the scripts share.

`location_study` measures what location observations (the person's (move, cell) instead
of the move alone) do, per layout, to the ATE-POMDP (D) robot under ``b_partial`` and
``b_full`` and to the full-model robot ``ate-d-full``: its thinking time, how often its
indications name the person's true task (from the world's events: the task the person
was on when the robot indicated, see `true_task`), collisions, resets, total time, and
the sizes and solve times of the models its policy bank solved. `timing_study` compares
the robot timings (`atepomdp.simulation.robots.ate.TIMINGS`) on Sample's b_partial ATE
tables: thinking time, total time, the steps that are neither, and how often the robot
does half the tasks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from atepomdp import layouts
from atepomdp.ate.bank import bank_for
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import Cache, solver_for
from atepomdp.behaviours import learn_behaviours
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.simulation import teams
from atepomdp.simulation.loop import SimulationConfig, simulate
from atepomdp.simulation.robots import BeliefRobot
from atepomdp.simulation.robots.ate import TIMINGS
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.world import World
from atepomdp.solver.pomdpsolve import Solution

#: every shipped layout, in the dissertation's order
LAYOUTS: tuple[str, ...] = tuple(layouts.names())
#: (team, belief) pairs the location study compares
LOCATION_CONFIGURATIONS: tuple[tuple[str, str], ...] = (
    ("ate-d", "partial"),
    ("ate-d", "full"),
    ("ate-d-full", "partial"),
)
LOCATION_COLUMNS: tuple[str, ...] = (
    "layout",
    "team",
    "belief",
    "location_observations",
    "episodes",
    "indications",
    "correct",
    "wrong",
    "observations_per_indication",
    "thinking",
    "collisions",
    "resets",
    "total_time",
    "models",
    "states",
    "observations",
    "solve_s",
)


def true_task(world: World, who: str, t: int) -> str | None:
    """The task ``who`` was on when the robot indicated in step ``t``: its latest claim
    before ``t`` (the one it acted on, or is acting on, in step ``t``; a claim made in step
    ``t`` itself has shown the robot nothing yet), else its claim in step ``t``."""
    before = [
        what
        for when, name, kind, what in world.events
        if name == who and kind == "claim" and when < t
    ]
    if before:
        return before[-1]
    now = [
        what
        for when, name, kind, what in world.events
        if name == who and kind == "claim" and when == t
    ]
    return now[-1] if now else None


@dataclass
class IndicationTally:
    """The robot's indications over a simulation, each judged against the world's events."""

    person: str = "human"
    indications: int = 0
    correct: int = 0
    seen: int = 0  # observations the robot made before its indications, summed
    wrong_ones: list[tuple[int, int, str, str]] = field(default_factory=list)

    def __call__(self, episode: int, world: World, team: list[Teammate]) -> None:
        """`simulate`'s ``after_episode`` hook: judge every indication of its ATE robot."""
        for robot in team:
            if not isinstance(robot, BeliefRobot):
                continue
            for t, _task, inferred, _mass, seen in robot.indications:
                truth = true_task(world, self.person, t)
                self.indications += 1
                self.seen += seen
                if inferred == truth:
                    self.correct += 1
                else:
                    self.wrong_ones.append((episode, t, inferred, truth or "-"))


@dataclass
class SolveLog:
    """Every model a policy bank solved: its size and the solver's wall time (as first
    solved, also when the solution now comes from the cache)."""

    rows: list[tuple[int, int, float]] = field(default_factory=list)

    def __call__(self, model: AteModel, solution: Solution) -> None:
        """The ``record`` hook of `atepomdp.ate.planning.solver_for`."""
        pomdp = model.pomdp
        self.rows.append((pomdp.n_states, len(pomdp.observations), solution.wall_time))


def only_bank(bank: PolicyBank[AteModel]) -> Callable[[str], PolicyBank[AteModel]]:
    """The ``policies`` of `simulate` that answers every name with ``bank``."""
    return lambda _name: bank


def location_study(
    names: Iterable[str] = LAYOUTS,
    episodes: int = 20,
    seed: int = 0,
    order: str = "random",
    configurations: Iterable[tuple[str, str]] = LOCATION_CONFIGURATIONS,
    method: str = "auto",
    cache: Cache = True,
    binary: str | None = None,
) -> pd.DataFrame:
    """One row per layout, (team, belief) and location observations off / on.

    ``correct`` is the fraction of indications naming the person's true task (NaN when the
    robot never indicated), ``wrong`` their count; ``thinking``, ``collisions``,
    ``resets`` and ``total_time`` are means per episode. ``models`` is how many models the
    configuration's policy bank solved, ``states`` their states summed, ``observations``
    the largest |Z| among them, ``solve_s`` the solver's wall times summed. One bank per
    layout, team and option, shared by its beliefs (the sizes repeat on their rows).
    """
    rows = []
    configurations = list(configurations)
    for name in names:
        layout = layouts.load(name)
        behaviours = learn_behaviours(layout)
        for location in (False, True):
            banks: dict[str, tuple[PolicyBank[AteModel], SolveLog]] = {}
            for team, _belief in configurations:
                if team in banks:
                    continue
                log = SolveLog()
                solve = solver_for(method, cache=cache, binary=binary, record=log)
                name = teams.get(team).bank_name(location)
                banks[team] = (bank_for(behaviours, name, solve=solve), log)
            frames = {}
            tallies = {}
            for team, belief in configurations:
                bank = banks[team][0]
                tally = IndicationTally()
                config = SimulationConfig(
                    team=team,
                    belief=belief,
                    order=order,
                    episodes=episodes,
                    seed=seed,
                    location_observations=location,
                )
                frames[(team, belief)] = simulate(
                    layout,
                    config,
                    behaviours=behaviours,
                    policies=only_bank(bank),
                    after_episode=tally,
                )
                tallies[(team, belief)] = tally
            for team, belief in configurations:
                frame = frames[(team, belief)]
                tally = tallies[(team, belief)]
                robot = frame[frame["role"] == "robot"]
                log = banks[team][1]
                rows.append(
                    {
                        "layout": layout.name,
                        "team": team,
                        "belief": belief,
                        "location_observations": location,
                        "episodes": episodes,
                        "indications": tally.indications,
                        "correct": (
                            tally.correct / tally.indications if tally.indications else np.nan
                        ),
                        "wrong": tally.indications - tally.correct,
                        "observations_per_indication": (
                            tally.seen / tally.indications if tally.indications else np.nan
                        ),
                        "thinking": float(robot["thinking"].mean()),
                        "collisions": float(robot["collisions"].mean()),
                        "resets": float(robot["resets"].mean()),
                        "total_time": float(robot["total_time"].mean()),
                        "models": len(log.rows),
                        "states": sum(r[0] for r in log.rows),
                        "observations": max((r[1] for r in log.rows), default=0),
                        "solve_s": sum(r[2] for r in log.rows),
                    }
                )
    return pd.DataFrame(rows, columns=list(LOCATION_COLUMNS))


#: the (team, belief, order) runs of the timing study: Sample's b_partial ATE tables
TIMING_RUNS: tuple[tuple[str, str, str], ...] = (
    ("ate-d", "partial", "random"),
    ("ate-d", "partial", "arranged"),
    ("ate-s", "partial", "random"),
)
TIMING_COLUMNS: tuple[str, ...] = (
    "timing",
    "team",
    "belief",
    "order",
    "episodes",
    "thinking",
    "thinking_sd",
    "total",
    "total_sd",
    "extra",
    "even",
)


def timing_study(
    episodes: int = 400,
    seed: int = 0,
    layout: str = "sample",
    timings: Iterable[str] = TIMINGS,
    policies: Callable[[str], PolicyBank[AteModel]] | None = None,
) -> pd.DataFrame:
    """What each robot timing does to Sample's b_partial ATE teams: one row per timing
    and run of `TIMING_RUNS`.

    ``thinking`` and ``total`` are the robot's mean thinking time and the mean total time
    (with σ), ``extra`` the mean of total − robot thinking − robot acting (the steps the
    robot spends neither thinking nor acting: 1.0 in the dissertation's D columns), and
    ``even`` the share of episodes the robot and the person split 2/2 (all 40 in the
    dissertation's tables 4.1 and 4.2).
    """
    chosen = layouts.load(layout)
    behaviours = learn_behaviours(chosen)
    banks: dict[str, PolicyBank[AteModel]] = {}

    def bank(name: str) -> PolicyBank[AteModel]:
        """One bank per name for every timing (given, or solved through the cache)."""
        if name not in banks:
            banks[name] = policies(name) if policies is not None else bank_for(behaviours, name)
        return banks[name]

    rows = []
    for timing in timings:
        for team, belief, order in TIMING_RUNS:
            config = SimulationConfig(
                team=team, belief=belief, order=order, episodes=episodes, seed=seed, timing=timing
            )
            frame = simulate(chosen, config, behaviours=behaviours, policies=bank)
            robot = frame[frame["role"] == "robot"]
            extra = robot["total_time"] - robot["thinking"] - robot["acting"]
            rows.append(
                {
                    "timing": timing,
                    "team": team,
                    "belief": belief,
                    "order": order,
                    "episodes": episodes,
                    "thinking": float(robot["thinking"].mean()),
                    "thinking_sd": float(robot["thinking"].std(ddof=0)),
                    "total": float(robot["total_time"].mean()),
                    "total_sd": float(robot["total_time"].std(ddof=0)),
                    "extra": float(extra.mean()),
                    "even": float((robot["tasks"] * 2 == len(chosen.tasks)).mean()),
                }
            )
    return pd.DataFrame(rows, columns=list(TIMING_COLUMNS))
