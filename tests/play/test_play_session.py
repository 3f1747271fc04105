"""The play session against the simulation: a participant who does what the simulated
person did meets the same robot, step for step (the trace lines) and in its results.

The truth is `simulate` with its own `Person`; the session seats a `Participant` given
the actions read off the simulation's trace, so only the person's source of choices
differs. The models are solved once per module into a cache folder of its own.
"""

from __future__ import annotations

import pytest
from helpers import finish, person_actions

from atepomdp.ate.bank import AtePolicies
from atepomdp.ate.planning import incprune
from atepomdp.errors import PlayError, SimulationError
from atepomdp.play.session import PlaySession, playable_teams
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import SimulationConfig

EPISODE_FIELDS = ("teammate", "tasks", "thinking", "acting", "warning", "idle", "total_time")


@pytest.fixture(scope="module")
def banks(sample, solver_binary, tmp_path_factory):
    """One solved-policy bank per variant, shared by every test of this module."""
    _, behaviours = sample
    solve = incprune(cache=tmp_path_factory.mktemp("solutions"), binary=str(solver_binary))
    return {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}


def _simulated(sample, banks, config):
    """The simulation's trace and result rows of the first episode of ``config``."""
    layout, behaviours = sample
    trace: list[str] = []
    frame = simulate(layout, config, behaviours=behaviours, policies=banks.get, trace=trace)
    return trace, frame[frame.episode == 0].to_dict("records")


def _play(sample, banks, config, actions):
    """A session of ``config`` whose first episode is played with ``actions``."""
    layout, behaviours = sample
    session = PlaySession(layout, config, behaviours, policies=banks.get)
    steps = [session.act(action, session.episode.t) for action in actions]
    return session, steps


@pytest.mark.parametrize(
    ("team", "belief", "order"),
    [
        ("ate-d", "partial", "random"),
        ("ate-d", "full", "arranged"),
        ("ate-s", "partial", "random"),
        ("distance", None, "random"),
        ("distance", None, "arranged"),
        ("random", None, "arranged"),  # the person draws nothing in arranged order
    ],
)
@pytest.mark.parametrize("seed", [0, 7])
def test_a_participant_doing_what_the_person_did_meets_the_simulated_robot(
    sample, banks, team, belief, order, seed
):
    config = SimulationConfig(team=team, belief=belief, order=order, episodes=1, seed=seed)
    trace, rows = _simulated(sample, banks, config)
    session, steps = _play(sample, banks, config, person_actions(trace))
    assert [step["trace"] for step in steps] == trace[:-1]
    assert session.episode.closing_line == trace[-1]
    recorded = session.records[0]["metrics"]
    assert [{k: r[k] for k in EPISODE_FIELDS} for r in recorded] == [
        {k: r[k] for k in EPISODE_FIELDS} for r in rows
    ]
    assert session.records[0]["start"] == rows[0]["start"]
    assert ",".join(session.records[0]["order_of_tasks"]) == rows[0]["order_of_tasks"]


def test_the_ate_robot_shows_its_belief_over_tasks_and_its_indications(sample, banks):
    config = SimulationConfig(team="ate-d", episodes=1, seed=0)
    trace, _ = _simulated(sample, banks, config)
    _, steps = _play(sample, banks, config, person_actions(trace))
    first = steps[0]["belief"]  # nothing seen yet: b_partial over the four tasks
    assert first == pytest.approx({"A": 0.25, "B": 0.25, "C": 0.25, "D": 0.25})
    for step in steps:
        if step["belief"] is not None:
            assert sum(step["belief"].values()) == pytest.approx(1.0)
    indicated = [s for s in steps if s["indication"] is not None]
    assert indicated, "the D robot indicates the person's task"
    for step in indicated:
        person_task = step["indication"]["person"]
        assert step["belief"][person_task] == pytest.approx(1.0)  # certain, as it acted
        assert f"human_{person_task}" in step["trace"]


def test_a_participant_off_the_learned_path_makes_the_robot_reset(sample, banks):
    layout, behaviours = sample
    config = SimulationConfig(team="ate-d", order="arranged", episodes=1, seed=0)
    session = PlaySession(layout, config, behaviours, policies=banks.get)
    first = session.options()[0]  # the next task of the order
    session.act(first)
    learned = behaviours.of("H", first).labels
    # walk the vertical leg first: the learned path goes horizontally first
    detour = [m for m in learned if m in ("up", "down")] + [
        m for m in learned if m in ("left", "right")
    ]
    assert detour != learned[:-1]
    for move in detour:
        session.act(move)
    session.act("collect")
    finish(session)
    assert session.records[0]["metrics"][0]["resets"] >= 1
    assert sorted(session.world.completed) == layout.tasks


def test_refused_actions_leave_the_episode_where_it_was(sample, banks):
    layout, behaviours = sample
    session = PlaySession(
        layout, SimulationConfig(team="distance", order="arranged", episodes=2, seed=0), behaviours
    )
    order = session.world.order
    with pytest.raises(PlayError, match=f"the next task of the order first: {order[0]}"):
        session.act(order[1])
    with pytest.raises(PlayError, match="select"):
        session.act("up")
    session.act(order[0], 0)
    with pytest.raises(PlayError, match="the page shows step 0"):
        session.act("up", 0)  # sent twice
    with pytest.raises(PlayError, match="not on it"):
        session.act("collect")
    with pytest.raises(PlayError, match="unknown action"):
        session.act("jump")
    with pytest.raises(PlayError, match="not over"):
        session.next_episode()
    assert session.episode.t == 1
    assert [s["action"] for s in session.steps] == [order[0]]


def test_a_session_plays_its_episodes_in_a_row_then_stops(sample):
    layout, behaviours = sample
    session = PlaySession(layout, SimulationConfig(team="distance", episodes=2), behaviours)
    for episode in range(2):
        finish(session)
        assert session.state()["done"]
        if episode == 0:
            session.next_episode()
    assert session.finished
    assert [r["episode"] for r in session.records] == [0, 1]
    with pytest.raises(PlayError, match="all 2 episodes are played"):
        session.next_episode()
    with pytest.raises(PlayError, match="over"):
        session.act("up")


def test_only_teams_with_a_robot_and_one_person_are_playable(sample):
    layout, behaviours = sample
    assert "none" not in playable_teams() and "human" not in playable_teams()
    assert {"ate-d", "ate-s", "distance", "random"} <= set(playable_teams())
    with pytest.raises(PlayError, match="no robot"):
        PlaySession(layout, SimulationConfig(team="none"), behaviours)
    with pytest.raises(SimulationError, match="unknown team"):
        PlaySession(layout, SimulationConfig(team="robot-x"), behaviours)


def test_prepare_solves_every_model_a_d_robot_thinks_with_before_the_study(
    sample, solver_binary, tmp_path
):
    layout, behaviours = sample
    solve = incprune(cache=tmp_path / "solutions", binary=str(solver_binary))
    bank = AtePolicies(behaviours, "D", solve=solve)
    config = SimulationConfig(team="ate-d", episodes=2, seed=3)
    session = PlaySession(layout, config, behaviours, policies={"D": bank}.get)
    assert session.prepare() == len(layout.perspectives()) == len(bank) == 5
    for episode in range(2):
        finish(session)
        if episode == 0:
            session.next_episode()
    assert len(bank) == 5  # nothing solved while the person played
    distance = PlaySession(layout, SimulationConfig(team="distance"), behaviours)
    assert distance.prepare() == 0
