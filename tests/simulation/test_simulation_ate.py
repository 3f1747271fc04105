"""The ATE-POMDP robots with policies solved by the vendored pomdp-solve, on Sample only.

The models are solved once per module (exact incprune, horizon = longest trajectory + 2)
into a cache folder the module's tests share.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import shipped_behaviours

from atepomdp import layouts
from atepomdp.ate import build_ate_model
from atepomdp.ate.bank import AtePolicies
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.planning import grid, incprune
from atepomdp.behaviours import learn_behaviours
from atepomdp.gridworld import Move
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.studies import true_task
from atepomdp.simulation.world import World


@pytest.fixture(scope="module")
def banks(sample, solver_binary, tmp_path_factory):
    """One solved-policy bank per variant, shared by every test of this module."""
    _, behaviours = sample
    cache = tmp_path_factory.mktemp("solutions")
    solve = incprune(cache=cache, binary=str(solver_binary))
    return {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}


def _episode(sample, banks, team_name, belief, order, episode, seed=0):
    layout, behaviours = sample
    team = make_team(team_name, behaviours, belief, policies=lambda v: banks[v])
    setup = np.random.default_rng([seed, episode, 0])
    world = World(
        layout,
        behaviours,
        [str(x) for x in setup.permutation(layout.tasks)],
        arranged=order == "arranged",
    )
    rows = run_episode(world, team, "H", np.random.default_rng([seed, episode, 1]))
    return world, team[1], rows


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_d_partial_indicates_only_when_certain_and_is_never_wrong(sample, banks, order):
    layout, _ = sample
    for episode in range(20):
        world, robot, _rows = _episode(sample, banks, "ate-d", "partial", order, episode)
        assert sorted(world.completed) == layout.tasks
        assert robot.indications
        for t, task, _, mass, seen in robot.indications:
            assert mass == pytest.approx(1.0)  # the default rewards: D indicates when certain
            if seen:
                assert task == true_task(world, "human", t)
        # certain indications plus the idle rule for the last task: it never collides
        assert not [event for event in world.events if event[2] == "collision"]


@pytest.mark.parametrize(
    ("team", "belief", "order"),
    [
        ("ate-d", "full", "random"),
        ("ate-d", "full", "arranged"),
        ("ate-s", "partial", "random"),
        ("ate-s", "full", "random"),
    ],
)
def test_ate_teams_complete_every_task_exactly_once(sample, banks, team, belief, order):
    layout, behaviours = sample
    frame = simulate(
        layout,
        team=team,
        belief=belief,
        order=order,
        episodes=12,
        behaviours=behaviours,
        policies=lambda v: banks[v],
    )
    for _, episode in frame.groupby("episode"):
        done = [t for c in episode["completed"] if c for t in c.split(",")]
        assert sorted(done) == layout.tasks
    assert (frame.loc[frame["teammate"] == "robot", "tasks"] > 0).any()


def test_s_policy_assists_before_d_indicates(sample, banks):
    """S needs only to rule a task out, D to single one in: S never thinks longer here."""
    _layout, _behaviours = sample
    s_first, d_first = [], []
    for episode in range(10):
        _, s_robot, _ = _episode(sample, banks, "ate-s", "partial", "random", episode)
        _, d_robot, _ = _episode(sample, banks, "ate-d", "partial", "random", episode)
        s_first.append(s_robot.indications[0][0])
        d_first.append(d_robot.indications[0][0])
    assert all(s <= d for s, d in zip(s_first, d_first, strict=True))
    assert sum(s_first) < sum(d_first)


def test_ate_runs_are_reproducible(sample, banks):
    layout, behaviours = sample
    runs = [
        simulate(
            layout,
            team="ate-d",
            belief="full",
            episodes=6,
            seed=3,
            behaviours=behaviours,
            policies=lambda v: banks[v],
        ).to_csv(index=False)
        for _ in range(2)
    ]
    assert runs[0] == runs[1]


@pytest.fixture(scope="module")
def grid_banks(sample, solver_binary, tmp_path_factory):
    """Banks solved by the grid method at the run-time beliefs."""
    _, behaviours = sample
    cache = tmp_path_factory.mktemp("grid-solutions")
    solve = grid(cache=cache, binary=str(solver_binary))
    return {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}


@pytest.mark.parametrize("variant", ["D", "S"])
def test_grid_is_exact_at_the_run_time_beliefs(sample, banks, grid_banks, variant):
    """incprune's value function is the truth; grid must agree wherever a robot starts."""
    _, behaviours = sample
    for perspective in ("H", "A", "D"):
        exact = banks[variant].get(perspective)[1]
        points = grid_banks[variant].get(perspective)[1]
        model = build_ate_model(behaviours, perspective, variant)
        beliefs = runtime_beliefs(model)
        assert np.allclose(points.value(beliefs), exact.value(beliefs), atol=1e-9)
        assert len(points) < len(exact)


@pytest.mark.parametrize(
    ("team", "belief"),
    [("ate-d", "partial"), ("ate-d", "full"), ("ate-s", "partial"), ("ate-s", "full")],
)
def test_grid_and_incprune_teams_behave_identically(sample, banks, grid_banks, team, belief):
    layout, behaviours = sample
    frames = [
        simulate(
            layout,
            team=team,
            belief=belief,
            episodes=10,
            seed=7,
            behaviours=behaviours,
            policies=lambda v, chosen=chosen: chosen[v],
        ).to_csv(index=False)
        for chosen in (banks, grid_banks)
    ]
    assert frames[0] == frames[1]


@pytest.fixture(scope="module")
def grid_solve(solver_binary, tmp_path_factory):
    cache = tmp_path_factory.mktemp("grid-all")
    return grid(cache=cache, binary=str(solver_binary))


@pytest.mark.parametrize("name", layouts.names())
@pytest.mark.parametrize(
    ("team", "order"), [("ate-d", "random"), ("ate-d", "arranged"), ("ate-s", "random")]
)
def test_ate_teams_run_on_every_layout(name, team, order, grid_solve):
    """Every layout and order an ATE team supports, with the fast grid solves."""
    layout = layouts.load(name)
    behaviours = shipped_behaviours(name)
    banks = {v: AtePolicies(behaviours, v, solve=grid_solve) for v in ("D", "S")}
    for belief in ("partial", "full"):
        frame = simulate(
            layout,
            team=team,
            belief=belief,
            order=order,
            episodes=3,
            behaviours=behaviours,
            policies=lambda v: banks[v],
        )
        for _, episode in frame.groupby("episode"):
            done = [t for c in episode["completed"] if c for t in c.split(",")]
            assert sorted(done) == layout.tasks


def test_d_waits_for_the_person_to_collect_the_task_it_inferred(solver_binary, tmp_path):
    """D's next model is of the trajectories from the object X it indicated: done with its
    own short task first, it waits while the person walks on to X, and starts that model
    in the step the person thinks at X, with none of the moves towards X in its belief."""
    layout = layouts.parse("name: corridor\nC....A..HB\n.........D\n", source="corridor")
    behaviours = learn_behaviours(layout)
    solve = grid(cache=tmp_path, binary=str(solver_binary))
    banks = {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}
    team = make_team("ate-d", behaviours, "partial", policies=lambda v: banks[v])
    world = World(layout, behaviours, ["C", "B", "A", "D"], arranged=True)
    trace: list[str] = []
    run_episode(world, team, "H", np.random.default_rng(0), trace=trace)
    robot = team[1]

    to_c = behaviours.of("H", "C")
    # the person thinks in step 1 and walks from step 2; only C's way is 4 lefts long
    assert to_c.moves[:4] == (*behaviours.of("H", "A").moves[:3], Move.LEFT)
    collected_c = 1 + len(to_c)  # step 10: after the robot has done B (steps 7 and 8)
    first, second = robot.indications
    assert first[:3] == (5, "C", "C")
    for t in range(9, collected_c + 1):
        assert f"the person collects C in step {collected_c}" in trace[t - 1]
    # from C, the first move that tells A's way from D's
    c_a, c_d = behaviours.of("C", "A").moves, behaviours.of("C", "D").moves
    parts = next(i for i, (a, d) in enumerate(zip(c_a, c_d, strict=False)) if a != d)
    # the person thinks at C in step collected_c + 1 and moves from the step after
    assert second[:3] == (collected_c + 2 + parts, "A", "A")
    assert robot.resets == 0
    assert not [event for event in world.events if event[2] == "collision"]
    assert world.completed == {"B": "robot", "C": "human", "A": "human", "D": "robot"}


def _warned_after(sample, banks, inferred: str, person_did: str | None):
    """D on Sample in arranged order B, A, C, D, warned after picking D: it had inferred
    ``inferred`` and taken it off its list; the person is on A from H, two moves made
    (the second in this step), and completed ``person_did`` before (None: nothing)."""
    from atepomdp.simulation.world import Body, View

    layout, behaviours = sample
    _, robot = make_team("ate-d", behaviours, "partial", policies=lambda v: banks[v])
    world = World(layout, behaviours, ["B", "A", "C", "D"], arranged=True)
    robot.begin(world, Body("robot", layout.cell_of("H"), "H"), np.random.default_rng(0))
    human = Body("human", layout.cell_of("H"), "H")
    if person_did is not None:
        world.completed[person_did] = "human"
    world.claim(human, "A")
    robot.inferred = inferred
    robot.todo.remove(inferred)
    robot.todo.remove("D")
    to_a = behaviours.of("H", "A").moves
    start = layout.cell_of("H")
    view = View(3, world, robot.body, to_a[1].label, start, start, "H", 1)
    robot.warned("D", view)
    return robot, behaviours


def test_d_warned_after_a_wrong_inference_reinitialises_the_correct_model(sample, banks):
    """A warning after D inferred C, which the person neither did nor does: the task goes
    back on its list and D thinks again with the model of the person's true perspective
    (a reset) from the person's two moves, picking nothing blind (dissertation §4.1.2: the
    warning "will re-initialise the correct model if the previous intention was
    incorrect")."""
    robot, behaviours = _warned_after(sample, banks, inferred="C", person_did=None)
    assert robot.resets == 1 and not robot.repick and "C" in robot.todo
    assert robot.perspective == "H"
    seen = behaviours.of("H", "A").moves[:2]
    agree = {t for t in "ABCD" if behaviours.of("H", t).moves[:2] == seen}
    mass = robot.task_belief()
    assert {t for t, m in mass.items() if m > 0} == agree
    assert all(m == pytest.approx(1 / len(agree)) for t, m in mass.items() if t in agree)


def test_d_warned_after_a_right_inference_picks_again(sample, banks):
    """The person did the task D inferred (it collided for another reason): no reset, and
    it picks again in the warning step as before."""
    robot, _ = _warned_after(sample, banks, inferred="B", person_did="B")
    assert robot.resets == 0 and robot.repick and "B" not in robot.todo


def _crowd_warned_after(sample, banks, inferred: str):
    """The several-people D robot on Sample, warned after picking D: it had inferred
    ``inferred`` for the human and A for person2 (both off its list); person2 walks to A,
    the human is on B from H, two moves made (the second in this step)."""
    from atepomdp.simulation.robots import FactoredAteRobot
    from atepomdp.simulation.robots.factored import Tracker
    from atepomdp.simulation.world import Body, Sight, View

    layout, behaviours = sample
    robot = FactoredAteRobot("robot", banks["D"], "partial")
    world = World(layout, behaviours, ["A", "B", "C", "D"], arranged=False)
    start = layout.cell_of("H")
    robot.begin(world, Body("robot", start, "H"), np.random.default_rng(0))
    world.claim(Body("human", start, "H"), "B")
    world.claim(Body("person2", start, "H"), "A")
    for task in (inferred, "A", "D"):
        if task in robot.todo:
            robot.todo.remove(task)
    robot.trackers = {
        "human": Tracker("H", inferred=inferred),
        "person2": Tracker("H", inferred="A"),
    }
    to_b = behaviours.of("H", "B").moves
    sights = (
        Sight("human", to_b[1].label, start, start, "H", 1),
        Sight("person2", None, start, start, "H", 0),
    )
    robot.warned("D", View(3, world, robot.body, to_b[1].label, start, start, "H", 1, sights))
    return robot, behaviours


def test_the_crowd_robot_warned_after_a_wrong_inference_reinitialises_that_person(sample, banks):
    """Inferred C for the human, who walks to B: C goes back on its list, the human's
    belief restarts from its true perspective with its two moves, and the robot thinks
    again; person2's rightly inferred A is left as it was."""
    robot, behaviours = _crowd_warned_after(sample, banks, inferred="C")
    assert robot.resets == 1 and not robot.repick
    assert "C" in robot.todo and "A" not in robot.todo
    human, other = robot.trackers["human"], robot.trackers["person2"]
    assert human.inferred is None and human.perspective == "H" and human.b is not None
    assert other.inferred == "A" and other.b is None
    seen = behaviours.of("H", "B").moves[:2]
    agree = {t for t in "ABCD" if behaviours.of("H", t).moves[:2] == seen}
    assert human.model is not None
    mass = human.model.task_mass(human.b)
    assert {t for t, m in mass.items() if m > 1e-12} == agree
    assert all(m == pytest.approx(1 / len(agree)) for t, m in mass.items() if t in agree)


def test_the_crowd_robot_warned_after_right_inferences_picks_again(sample, banks):
    robot, _ = _crowd_warned_after(sample, banks, inferred="B")
    assert robot.resets == 0 and robot.repick and "B" not in robot.todo
