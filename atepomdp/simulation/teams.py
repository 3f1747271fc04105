"""The team registry: every team the simulation can run, in one table (like Gymnasium's
``register`` / ``make``).

A `Team` says what the command line calls it (``name``), what tables, figures and
summaries call it (``label``; ``short`` in the findings' details), who is in it (the
people, and how its robot is made), the colour of each of its bars and lines, and for the
ATE teams the variant, whether the robot thinks with the full model, and which team is
its per-perspective twin; ``crowd`` teams also run with several people (`make` then
names them ``human``, ``person2``, ...; ATE-POMDP (D)'s robot is then the factored
one). The command line's ``--team`` choices, the experiment's grid, the report's tables,
figures and findings all read this table; `make` builds a team's teammates. The
dissertation's teams come first, in its column order; the full-model teams are this
project's addition.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from atepomdp.ate.bank import RobustAtePolicies, bank_for, bank_name
from atepomdp.ate.beliefs import BELIEF_LABELS, BELIEFS
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import solver_for
from atepomdp.behaviours import Behaviours, path_distribution
from atepomdp.errors import SimulationError
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.simulation.people import Person
from atepomdp.simulation.robots import (
    AteRobot,
    DistanceRobot,
    FactoredAteRobot,
    FullAteRobot,
    RandomRobot,
)
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.world import ORDERS

if TYPE_CHECKING:
    from atepomdp.simulation.loop import SimulationConfig

#: the banks an ATE team's robot may be given, by `bank_name` (default: made and solved here)
Banks = Callable[[str], PolicyBank[AteModel]]


@dataclass(frozen=True)
class Setup:
    """What a robot factory is given: its team, the configuration, the behaviours, the banks."""

    team: Team
    config: SimulationConfig
    behaviours: Behaviours
    policies: Banks | None


RobotFactory = Callable[[Setup], Teammate]


@dataclass(frozen=True)
class Team:
    """One team: its names, its members and how it looks."""

    name: str  # the command line's --team and the frames' `team` column: `ate-d-full`
    label: str  # tables, figures and summaries: `ATE-POMDP full (D)`
    short: str  # the findings' details: `D`
    colours: dict[str, str]  # per belief ("" for a team without one): its bars and lines
    people: tuple[str, ...] = ("human",)  # the observed person first
    robot: RobotFactory | None = None
    variant: str | None = None  # D or S for the ATE teams
    full: bool = False  # the robot thinks with the full model of every perspective
    twin: str | None = None  # a full team's per-perspective counterpart
    crowd: bool = False  # it runs with several people (`SimulationConfig.people`)

    @property
    def ate(self) -> bool:
        """Whether its robot thinks with ATE-POMDPs (and so has an initial belief)."""
        return self.variant is not None

    @property
    def beliefs(self) -> tuple[str, ...]:
        """The initial beliefs it runs with: b_partial and b_full, or none ("")."""
        return BELIEFS if self.ate else ("",)

    @property
    def orders(self) -> tuple[str, ...]:
        """The orders it runs in: S selects tasks by its own preference and cannot uphold
        an arranged order without certainty of the person's task (dissertation §4.1.2)."""
        return ("random",) if self.variant == "S" else ORDERS

    @property
    def has_robot(self) -> bool:
        """Whether a robot is in it (a team without one never collides)."""
        return self.robot is not None

    def bank_name(self, location_observations: bool = False) -> str:
        """The bank its robot asks ``policies`` for (`atepomdp.ate.bank.bank_name`)."""
        assert self.variant is not None
        return bank_name(self.variant, self.full, location_observations)

    def group_label(self, belief: str = "") -> str:
        """A column group's heading: `ATE-POMDP (D) b_partial`, `Random`."""
        return f"{self.label} {BELIEF_LABELS[belief]}" if belief else self.label


_REGISTRY: dict[str, Team] = {}


def register(team: Team) -> Team:
    """Add a team to the registry (its name must be new)."""
    if team.name in _REGISTRY:
        raise SimulationError(f"team {team.name!r} is registered already")
    _REGISTRY[team.name] = team
    return team


def names() -> tuple[str, ...]:
    """Every registered team's name, the dissertation's first, in its column order."""
    return tuple(_REGISTRY)


def get(name: str) -> Team:
    """The team called ``name``; SimulationError naming the teams when there is none."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise SimulationError(f"unknown team {name!r} (teams: {', '.join(_REGISTRY)})") from None


def teams(where: Callable[[Team], bool] = lambda team: True) -> list[Team]:
    """The registered teams (those ``where`` holds for), in registry order."""
    return [team for team in _REGISTRY.values() if where(team)]


def make(
    config: SimulationConfig,
    behaviours: Behaviours,
    policies: Banks | None = None,
    observed: Callable[[str], Teammate] | None = None,
) -> list[Teammate]:
    """The teammates of ``config.team``, the observed person first.

    Args:
        config: the simulation's configuration (team, belief, threshold, solve method,
            binary, location observations); checked first.
        behaviours: the layout's trajectories.
        policies: the banks the ATE robots think with, by `Team.bank_name` (default: a
            bank solving with ``config.method`` through the solution cache).
        observed: makes the observed person from its name (default a simulated
            `Person` of the configuration's person model; a `Participant` for a real one).

    Returns:
        The people, then the robot if the team has one.
    """
    config.check()
    team = get(config.team)
    names = list(team.people)
    if config.people > 1:  # the observed people, then the Human team's helper
        names = ["human", *(f"person{i}" for i in range(2, config.people + 1)), *names[1:]]
    model = config.person_model
    first = observed(names[0]) if observed is not None else Person(names[0], model)
    mates: list[Teammate] = [first, *(Person(name, model) for name in names[1:])]
    if team.robot is not None:
        mates.append(team.robot(Setup(team, config, behaviours, policies)))
    return mates


def groups(order: str, names: Iterable[str] | None = None) -> list[tuple[str, str]]:
    """(team, belief) column groups of one order, in the dissertation's column order.

    Teams without a model first, then the per-perspective ATE teams under b_partial, then
    under b_full (the dissertation's columns), then the full-model teams the same way;
    only the teams that run in ``order``.
    """
    wanted = set(_REGISTRY if names is None else names)
    chosen = [t for t in _REGISTRY.values() if t.name in wanted and order in t.orders]
    out = [(t.name, "") for t in chosen if not t.ate]
    for full in (False, True):
        for belief in BELIEFS:
            out += [(t.name, belief) for t in chosen if t.ate and t.full == full]
    return out


def _random(setup: Setup) -> Teammate:
    """A Random robot."""
    return RandomRobot("robot")


def _distance(setup: Setup) -> Teammate:
    """A Distance robot with the configuration's threshold."""
    return DistanceRobot("robot", setup.config.threshold)


def _ate(robot: type[AteRobot] | type[FullAteRobot]) -> RobotFactory:
    """A factory of an ATE robot thinking with the bank the team names."""

    def make_robot(setup: Setup) -> Teammate:
        """The robot, with the given bank or one solving with the configured method."""
        config = setup.config
        name = setup.team.bank_name(config.location_observations)
        name += "-robust" if config.robust else ""
        bank: PolicyBank[AteModel]
        if setup.policies is not None:
            bank = setup.policies(name)
        elif config.robust:
            solve = solver_for(config.method, binary=config.binary)
            model = config.person_model
            bank = RobustAtePolicies(
                setup.behaviours,
                setup.team.variant or "D",
                solve=solve,
                paths=path_distribution(setup.behaviours, model.any_shortest),
                pause=model.pause,
                noise=model.seen_wrong,
            )
        else:
            solve = solver_for(config.method, binary=config.binary)
            bank = bank_for(setup.behaviours, name, solve=solve)
        belief = config.belief or "partial"
        if config.people > 1:
            return FactoredAteRobot("robot", bank, belief)
        return robot("robot", bank, belief, config.location_observations, config.timing)

    return make_robot


for _team in (
    Team("none", "None", "None", {"": "#000000"}, crowd=True),
    Team("human", "Human", "Human", {"": "#7f7f7f"}, people=("human", "human2"), crowd=True),
    Team("random", "Random", "Random", {"": "#d62728"}, robot=_random, crowd=True),
    Team("distance", "Distance", "Distance", {"": "#ff7f0e"}, robot=_distance, crowd=True),
    Team(
        "ate-d",
        "ATE-POMDP (D)",
        "D",
        {"partial": "#1f77b4", "full": "#17becf"},
        robot=_ate(AteRobot),
        variant="D",
        crowd=True,
    ),
    Team(
        "ate-s",
        "ATE-POMDP (S)",
        "S",
        {"partial": "#2ca02c", "full": "#9467bd"},
        robot=_ate(AteRobot),
        variant="S",
    ),
    Team(
        "ate-d-full",
        "ATE-POMDP full (D)",
        "D full",
        {"partial": "#8c564b", "full": "#e377c2"},
        robot=_ate(FullAteRobot),
        variant="D",
        full=True,
        twin="ate-d",
    ),
    Team(
        "ate-s-full",
        "ATE-POMDP full (S)",
        "S full",
        {"partial": "#bcbd22", "full": "#393b79"},
        robot=_ate(FullAteRobot),
        variant="S",
        full=True,
        twin="ate-s",
    ),
):
    register(_team)
