"""Two studies of the people: how robust the robot is to realistic people, and teams of
several people.

`RobustnessStudy`: the ATE-POMDP (D) robot (b_partial, random order) with a person who
pauses (p), detours (ε) or is seen through a noisy sensor (q), at each value, thinking
with the dissertation's single-trajectory models or with the robust ones (pauses as
dwell states, detours and noise as the observation matrix), on the same episodes. Per
episode: its indications and how many named the person's true task, its uncertain ones,
collisions, resets, thinking and total time. One task is one (layout, factor, value).

`PeopleStudy`: the teams of several people (people only, + Random, + Distance, +
ATE-POMDP (D) factored) with 1, 2, ... people; one row per episode and teammate. One
task is one (layout, number of people).

Both solve on their own (no disk cache), so a task stands alone on any worker; the
robots of one task share their solved models.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import pandas as pd

from atepomdp import layouts
from atepomdp.ate.bank import RobustAtePolicies, bank_for, banks_on_demand
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import STRATEGIES, solver_for
from atepomdp.behaviours import learn_behaviours, path_distribution
from atepomdp.errors import ExperimentError
from atepomdp.experiment.studies.kinds import StudyKind, Task, register
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.simulation import teams
from atepomdp.simulation.loop import SimulationConfig, simulate
from atepomdp.simulation.people import PersonModel
from atepomdp.simulation.robots import BeliefRobot
from atepomdp.simulation.studies import only_bank, true_task
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.world import World

#: the person models the robustness study varies, by the name of their parameter
FACTORS: tuple[str, ...] = ("pauses", "detours", "noisy-sensor")
#: the robot's models: the dissertation's, and the robust ones
MODEL_SETS: tuple[str, ...] = ("single", "robust")


def _check(method: str, layout_names: tuple[str, ...], episodes: int) -> None:
    """Refuse a method, layout or episode count no study can run."""
    if method not in STRATEGIES:
        raise ExperimentError(f"unknown method {method!r} (methods: {', '.join(STRATEGIES)})")
    for name in layout_names:
        layouts.load(name)
    if episodes < 1:
        raise ExperimentError(f"episodes must be at least 1, not {episodes}")


class _Tally:
    """`simulate`'s ``after_episode`` hook: per episode, the robot's indications, how many
    named the person's true task, and how many it made before certainty."""

    def __init__(self) -> None:
        self.rows: list[tuple[int, int, int]] = []

    def __call__(self, episode: int, world: World, mates: list[Teammate]) -> None:
        """Judge the episode's indications against the world's events."""
        robot = next(m for m in mates if isinstance(m, BeliefRobot))
        right = sum(
            inferred == true_task(world, "human", t)
            for t, _task, inferred, _mass, _seen in robot.indications
        )
        self.rows.append((len(robot.indications), right, robot.uncertain))


@register
@dataclass(frozen=True)
class RobustnessStudy(StudyKind):
    """The D robot against pauses, detours and a noisy sensor, single or robust models."""

    name: ClassVar[str] = "robustness"
    columns: ClassVar[tuple[tuple[str, str], ...]] = (
        ("task", "string"),
        ("layout", "string"),
        ("factor", "string"),
        ("value", "float64"),
        ("models", "string"),
        ("episode", "int64"),
        ("indications", "int64"),
        ("correct", "int64"),
        ("uncertain", "int64"),
        ("collisions", "int64"),
        ("resets", "int64"),
        ("thinking", "int64"),
        ("total_time", "int64"),
    )

    layouts: tuple[str, ...] = ("sample",)
    factors: tuple[str, ...] = FACTORS
    values: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3)
    episodes: int = 20
    seed: int = 0
    method: str = "auto"

    def __post_init__(self) -> None:
        """Refuse factors, values or options the study cannot run."""
        _check(self.method, self.layouts, self.episodes)
        unknown = [f for f in self.factors if f not in FACTORS]
        if unknown:
            raise ExperimentError(f"unknown factor(s) {', '.join(unknown)} (factors: {FACTORS})")
        if any(not 0.0 <= v < 1.0 for v in self.values):
            raise ExperimentError("every value must be a probability in [0, 1)")

    def parameters(self) -> dict[str, Any]:
        """Everything but the layouts, factors and values (they only add tasks)."""
        return {"episodes": self.episodes, "seed": self.seed, "method": self.method}

    def tasks(self) -> list[Task]:
        """One task per layout, factor and value: `sample-pauses-0.1`."""
        return [
            Task(
                f"{layout}-{factor}-{value:g}", {"layout": layout, "factor": factor, "value": value}
            )
            for layout in self.layouts
            for factor in self.factors
            for value in self.values
        ]

    def run(self, task: Task) -> pd.DataFrame:
        """Both model sets on the same episodes of one person model."""
        layout = layouts.load(task.params["layout"])
        behaviours = learn_behaviours(layout)
        person = f"{task.params['factor']}:{task.params['value']}"
        model = PersonModel.parse(person)
        solve = solver_for(self.method, cache=None)
        rows: list[dict[str, Any]] = []
        for models in MODEL_SETS:
            bank: PolicyBank[AteModel]
            if models == "robust":
                bank = RobustAtePolicies(
                    behaviours,
                    "D",
                    solve=solve,
                    paths=path_distribution(behaviours),
                    pause=model.pause,
                    noise=model.seen_wrong,
                )
            else:
                bank = bank_for(behaviours, "D", solve=solve)
            tally = _Tally()

            config = SimulationConfig(
                team="ate-d", episodes=self.episodes, seed=self.seed, person=person
            )
            frame = simulate(
                layout,
                config,
                behaviours=behaviours,
                policies=only_bank(bank),
                after_episode=tally,
                robust=models == "robust",
            )
            robot = frame[frame["role"] == "robot"].reset_index(drop=True)
            for row, (indications, correct, uncertain) in zip(
                robot.itertuples(), tally.rows, strict=True
            ):
                rows.append(
                    {
                        "task": task.key,
                        "layout": layout.name,
                        "factor": task.params["factor"],
                        "value": float(task.params["value"]),
                        "models": models,
                        "episode": int(row.episode),
                        "indications": indications,
                        "correct": correct,
                        "uncertain": uncertain,
                        "collisions": int(row.collisions),
                        "resets": int(row.resets),
                        "thinking": int(row.thinking),
                        "total_time": int(row.total_time),
                    }
                )
        return pd.DataFrame(rows, columns=self.column_names())


#: the teams of several people the people study runs, in the registry's order
PEOPLE_TEAMS: tuple[str, ...] = tuple(
    t.name for t in teams.teams(lambda t: t.crowd) if t.name != "human"
)


@register
@dataclass(frozen=True)
class PeopleStudy(StudyKind):
    """The teams of several people, with 1, 2, ... people."""

    name: ClassVar[str] = "people"
    columns: ClassVar[tuple[tuple[str, str], ...]] = (
        ("task", "string"),
        ("layout", "string"),
        ("people", "int64"),
        ("team", "string"),
        ("episode", "int64"),
        ("teammate", "string"),
        ("role", "string"),
        ("tasks", "int64"),
        ("thinking", "int64"),
        ("acting", "int64"),
        ("total_time", "int64"),
        ("collisions", "int64"),
        ("resets", "int64"),
    )

    layouts: tuple[str, ...] = ("sample", "7x7")
    people: tuple[int, ...] = (1, 2)
    teams: tuple[str, ...] = PEOPLE_TEAMS
    episodes: int = 20
    seed: int = 0
    method: str = "auto"

    def __post_init__(self) -> None:
        """Refuse teams, counts or options the study cannot run."""
        _check(self.method, self.layouts, self.episodes)
        for name in self.teams:
            if not teams.get(name).crowd:
                raise ExperimentError(f"team {name!r} does not run with several people")
        if any(n < 1 for n in self.people):
            raise ExperimentError("every number of people must be at least 1")

    def parameters(self) -> dict[str, Any]:
        """Everything but the layouts and the numbers of people (they only add tasks)."""
        return {
            "teams": list(self.teams),
            "episodes": self.episodes,
            "seed": self.seed,
            "method": self.method,
        }

    def tasks(self) -> list[Task]:
        """One task per layout and number of people: `7x7-people-2`."""
        return [
            Task(f"{layout}-people-{n}", {"layout": layout, "people": n})
            for layout in self.layouts
            for n in self.people
        ]

    def run(self, task: Task) -> pd.DataFrame:
        """Every team with that many people, on the same episodes."""
        layout = layouts.load(task.params["layout"])
        behaviours = learn_behaviours(layout)
        solve = solver_for(self.method, cache=None)
        policies = banks_on_demand(behaviours, solve)

        frames = []
        for team in self.teams:
            config = SimulationConfig(
                team=team, episodes=self.episodes, seed=self.seed, people=task.params["people"]
            )
            frame = simulate(layout, config, behaviours=behaviours, policies=policies)
            frame["task"] = task.key
            frame["people"] = task.params["people"]
            frames.append(frame)
        out = pd.concat(frames, ignore_index=True)
        return out[self.column_names()].astype({"people": "int64"})
