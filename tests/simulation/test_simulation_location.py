"""Location observations in the online phase (the dissertation's Appendix B): the ATE
robots observe the person's (move, cell after the move). Sample and Two-Starts only, solved
by the default methods (auto: incprune up to 25 states, else grid) into a cache folder the
module's tests share. (The commands' --location-observations are checked in
cli/test_cli_location_observations.py.)"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import shipped_behaviours as behaviours

from atepomdp import layouts
from atepomdp.ate.bank import AtePolicies, FullAtePolicies, bank_for, bank_name
from atepomdp.ate.planning import solver_for
from atepomdp.errors import AteError, SimulationError
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.people import Person
from atepomdp.simulation.robots import AteRobot, FullAteRobot
from atepomdp.simulation.studies import location_study, true_task
from atepomdp.simulation.whereabouts import Whereabouts
from atepomdp.simulation.world import World

TEAMS = [
    ("ate-d", "partial"),
    ("ate-d", "full"),
    ("ate-s", "partial"),
    ("ate-s", "full"),
    ("ate-d-full", "partial"),
    ("ate-d-full", "full"),
    ("ate-s-full", "partial"),
]


@pytest.fixture(scope="module")
def solve(solver_binary, tmp_path_factory):
    """The default solve function, through a cache shared by the module's tests."""
    where = tmp_path_factory.mktemp("location-solutions")
    return solver_for("auto", cache=where, binary=str(solver_binary))


@pytest.fixture(scope="module")
def banks(solve):
    """banks(layout, name): one policy bank per layout and `bank_name`, made on first use."""
    made: dict[tuple[str, str], object] = {}

    def get(layout: str, name: str) -> object:
        """The bank of ``name`` (e.g. ``D-full-loc``) on ``layout``."""
        if (layout, name) not in made:
            made[(layout, name)] = bank_for(behaviours(layout), name, solve=solve)
        return made[(layout, name)]

    return get


def _simulate(banks, layout, team, belief, location=True, episodes=8, seed=0, **kw):
    """Simulate a team on a shipped layout with the module's banks."""
    return simulate(
        layout,
        team=team,
        belief=belief,
        episodes=episodes,
        seed=seed,
        behaviours=behaviours(layout),
        policies=lambda name: banks(layout, name),
        location_observations=location,
        **kw,
    )


def _judge(world: World, indications: list) -> list[tuple[int, str, bool]]:
    """Each indication (t, inferred task, right?): right when the person claimed that task
    before step t and completed it in step t - 1 or later (the robot may indicate in the
    step after seeing the person's `collect`)."""
    claimed = {task: t for t, who, kind, task in world.events if who == "human" and kind == "claim"}
    done = {task: t for t, who, kind, task in world.events if who == "human" and kind == "complete"}
    out = []
    for t, _task, inferred, _mass, _seen in indications:
        right = claimed.get(inferred, t) < t and done.get(inferred, -1) >= t - 1
        out.append((t, inferred, right))
    return out


@pytest.mark.parametrize("layout", ["sample", "two-starts"])
@pytest.mark.parametrize("team,belief", TEAMS)
def test_every_task_completed_exactly_once(banks, layout, team, belief) -> None:
    """With location observations every episode ends with each task done once."""
    frame = _simulate(banks, layout, team, belief)
    tasks = sorted(layouts.load(layout).tasks)
    assert bool(frame["location_observations"].all())
    for _, rows in frame.groupby("episode"):
        done = [t for cell in rows["completed"] for t in cell.split(",") if t]
        assert sorted(done) == tasks


@pytest.mark.parametrize("layout", ["sample", "two-starts"])
@pytest.mark.parametrize("team", ["ate-d", "ate-d-full"])
def test_d_partial_indicates_only_when_certain_and_is_never_wrong(banks, layout, team) -> None:
    """D under b_partial with (move, cell) observations: every human_X holds all the
    belief on X's trajectories and names the task the person was on (from the events)."""
    seen: list[tuple[World, list]] = []  # the robot is reused: copy its indications
    _simulate(
        banks,
        layout,
        team,
        "partial",
        episodes=12,
        after_episode=lambda e, world, mates: seen.append((world, list(mates[1].indications))),
    )
    judged = 0
    for world, indications in seen:
        for _t, task, _person, mass, _seen in indications:
            assert mass == pytest.approx(1.0), f"{task} indicated at mass {mass}"
        verdicts = _judge(world, indications)
        assert all(right for _, _, right in verdicts), verdicts
        judged += len(verdicts)
    assert judged > 0


class _Recording(AteRobot):
    """An ATE robot that records every observation it feeds to its belief."""

    def begin(self, world, body, rng) -> None:
        """Start with an empty record."""
        super().begin(world, body, rng)
        self.record: list[str] = []

    def _update(self, observation: str) -> np.ndarray:
        """Record, then update."""
        self.record.append(observation)
        return super()._update(observation)


class _Wait:
    """A policy that always waits (index 0), so the robot only watches."""

    def action(self, b: np.ndarray) -> int:
        """Wait."""
        return 0


class _WatchingBank:
    """A bank of real models with the always-wait policy."""

    variant = "D"

    def __init__(self, location: bool) -> None:
        self.bank = AtePolicies(
            behaviours("sample"),
            "D",
            solve=lambda m: _Wait(),
            location_observations=location,
        )

    def get(self, perspective: str, tasks=None):
        """The real model, the waiting policy."""
        return self.bank.get(perspective, tasks)


@pytest.mark.parametrize(
    "location,expected",
    [
        # Sample: H at (2, 2), A at (0, 0): two steps left along row 2, two up column 0
        (True, ["left_r2c1", "left_r2c0", "up_r1c0", "up_r0c0", "collect_r0c0"]),
        (False, ["left", "left", "up", "up", "collect"]),
    ],
)
def test_sample_h_to_a_observations(location, expected) -> None:
    """The person does A first from H; the watching robot observes exactly this sequence."""
    layout = layouts.load("sample")
    world = World(layout, behaviours("sample"), ["A", "B", "C", "D"], arranged=True)
    robot = _Recording("robot", _WatchingBank(location), "partial", location)
    run_episode(world, [Person("human"), robot], "H", np.random.default_rng(0))
    assert robot.record[:5] == expected


class _StartAgnostic(FullAteRobot):
    """The full robot that does not know which start the person left from (Appendix B):
    its first belief covers both start cells."""

    def begin(self, world, body, rng) -> None:
        """Both starts are possible."""
        super().begin(world, body, rng)
        self.whereabouts = Whereabouts.standing_on(world.layout.start_names, 1, world.behaviours)


def _start_agnostic(banks, location: bool) -> list[tuple[int, str, bool]]:
    """Twenty Two-Starts episodes of the start-agnostic full D robot (b_partial)."""
    layout = layouts.load("two-starts")
    bank = banks("two-starts", bank_name("D", True, location))
    verdicts: list[tuple[int, str, bool]] = []
    for episode in range(20):
        setup = np.random.default_rng([0, episode, 0])
        start = layout.start_names[int(setup.integers(len(layout.start_names)))]
        world = World(layout, behaviours("two-starts"), list(layout.tasks), arranged=False)
        robot = _StartAgnostic("robot", bank, "partial", location)
        run_episode(world, [Person("human"), robot], start, np.random.default_rng([0, episode, 1]))
        verdicts += _judge(world, robot.indications)
    return verdicts


def test_two_starts_location_observations_tell_the_starts_apart(banks) -> None:
    """Appendix B: H1->A and H2->C are both `left left collect` (as are H1->B and H2->D).
    Without locations the start-agnostic robot, which acts only when certain, can never
    name the intention of such a pair; with (move, cell) observations it can, and it is
    never wrong either way."""
    b = behaviours("two-starts")
    assert b.of("H1", "A").moves == b.of("H2", "C").moves
    assert b.of("H1", "B").moves == b.of("H2", "D").moves
    without = _start_agnostic(banks, location=False)
    with_locations = _start_agnostic(banks, location=True)
    assert without and with_locations
    assert all(right for _, _, right in without)
    assert all(right for _, _, right in with_locations)
    assert len(with_locations) > len(without)


def test_location_observations_are_deterministic(banks) -> None:
    """The same seed gives identical frames; another seed's arranged orders differ."""
    a = _simulate(banks, "two-starts", "ate-d-full", "partial", order="arranged", seed=3)
    b = _simulate(banks, "two-starts", "ate-d-full", "partial", order="arranged", seed=3)
    c = _simulate(banks, "two-starts", "ate-d-full", "partial", order="arranged", seed=4)
    pd.testing.assert_frame_equal(a, b)
    assert list(a["order_of_tasks"]) != list(c["order_of_tasks"])


def test_option_off_leaves_the_frame_alone(banks) -> None:
    """Without the option the frame has no location column; with it, only that column
    is new."""
    off = _simulate(banks, "sample", "ate-d", "partial", location=False, episodes=2)
    on = _simulate(banks, "sample", "ate-d", "partial", location=True, episodes=2)
    assert "location_observations" not in off.columns
    assert set(on.columns) - set(off.columns) == {"location_observations"}


def test_a_bank_that_disagrees_is_refused(banks) -> None:
    """A robot with location observations and a bank built without them (or the other way
    round) is a SimulationError, as is the option on a team without a model."""
    for location in (True, False):
        team = make_team(
            "ate-d",
            behaviours("sample"),
            policies=lambda name, loc=location: banks("sample", bank_name("D", False, not loc)),
            location_observations=location,
        )
        world = World(layouts.load("sample"), behaviours("sample"), ["A", "B", "C", "D"], False)
        with pytest.raises(SimulationError, match="location observations"):
            run_episode(world, team, "H", np.random.default_rng(0))
    with pytest.raises(SimulationError, match="ATE teams only"):
        simulate("sample", team="distance", episodes=1, location_observations=True)


def test_true_task_from_the_events() -> None:
    """The person's task at an indication: its claim before that step; a claim made in
    the step itself counts only when there is no earlier one."""
    world = World(layouts.load("sample"), behaviours("sample"), ["A", "B", "C", "D"], False)
    world.events = [
        (1, "human", "claim", "D"),
        (1, "robot", "claim", "A"),
        (5, "human", "complete", "D"),
        (6, "human", "claim", "B"),
    ]
    assert true_task(world, "human", 1) == "D"
    assert true_task(world, "human", 4) == "D"
    assert true_task(world, "human", 6) == "D"
    assert true_task(world, "human", 7) == "B"
    assert true_task(world, "robot", 0) is None


def test_bank_names() -> None:
    """The names make_team asks a policies callable for, and the banks they make."""
    assert bank_name("D", False, False) == "D"
    assert bank_name("S", True, False) == "S-full"
    assert bank_name("D", False, True) == "D-loc"
    assert bank_name("S", True, True) == "S-full-loc"
    b = behaviours("sample")
    for name, cls, variant, location in [
        ("D", AtePolicies, "D", False),
        ("S-full", FullAtePolicies, "S", False),
        ("D-loc", AtePolicies, "D", True),
        ("S-full-loc", FullAtePolicies, "S", True),
    ]:
        bank = bank_for(b, name, solve=lambda m: None)
        assert type(bank) is cls
        assert (bank.variant, bank.location_observations) == (variant, location)
    with pytest.raises(AteError, match="unknown policy bank"):
        bank_for(b, "D-fast")


def test_location_study_on_sample(solver_binary, tmp_path) -> None:
    """The study's frame: one row per configuration and option, D (b_partial) never
    wrong, the location models with more observations than the move-only ones."""
    frame = location_study(["sample"], episodes=3, cache=str(tmp_path), binary=str(solver_binary))
    assert len(frame) == 6
    assert set(frame["location_observations"]) == {False, True}
    partial = frame[(frame["team"] == "ate-d") & (frame["belief"] == "partial")]
    assert (partial["wrong"] == 0).all()
    assert (partial["correct"] == 1.0).all()
    by_option = frame.groupby("location_observations")["observations"].max()
    assert by_option[True] > by_option[False]
    assert (frame["models"] > 0).all()
