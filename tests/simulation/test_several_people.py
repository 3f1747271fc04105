"""Teams of several people and one robot: the shared list, the factored ATE robot."""

from __future__ import annotations

import pytest

from atepomdp.errors import SimulationError
from atepomdp.simulation import simulate, teams
from atepomdp.simulation.loop import SimulationConfig
from atepomdp.simulation.robots import FactoredAteRobot
from atepomdp.simulation.studies import true_task
from atepomdp.simulation.world import World

CROWDS = [t.name for t in teams.teams(lambda t: t.crowd)]


def test_the_teams_of_several_people():
    assert CROWDS == ["none", "human", "random", "distance", "ate-d"]


@pytest.mark.parametrize("team", CROWDS)
@pytest.mark.parametrize("people", [2, 3])
def test_every_task_is_done_once_and_people_never_collide(team, people):
    events: list[list[tuple[int, str, str, str]]] = []
    frame = simulate(
        "7x7",
        SimulationConfig(team=team, people=people, episodes=6, seed=9),
        after_episode=lambda e, world, mates: events.append(list(world.events)),
    )
    names = ["human", *(f"person{i}" for i in range(2, people + 1))]
    assert list(frame[frame["episode"] == 0]["teammate"])[:people] == names
    assert (frame["people"] == people).all()
    for episode, log in enumerate(events):
        done = [(who, task) for _, who, kind, task in log if kind == "complete"]
        assert sorted(task for _, task in done) == sorted("ABCDEF")
        part = frame[frame["episode"] == episode]
        assert part["tasks"].sum() == 6
        for who in set(part["teammate"]):
            assert part[part["teammate"] == who]["tasks"].iloc[0] == sum(w == who for w, _ in done)
        # a collision is always the robot's: people see the list
        assert all(who == "robot" for _, who, kind, _ in log if kind == "collision")


def test_the_factored_robot_names_each_persons_true_task():
    judged = []

    def judge(episode: int, world: World, mates: list) -> None:
        robot = next(m for m in mates if isinstance(m, FactoredAteRobot))
        for who, t, task, mass, _seen in robot.indications:
            judged.append((task == true_task(world, who, t), mass))

    frame = simulate(
        "sample",
        SimulationConfig(team="ate-d", people=2, episodes=20, seed=3),
        after_episode=judge,
    )
    assert len(judged) >= 20
    # with the learned people the D robot indicates only when certain, and so rightly
    assert all(right for right, _ in judged) and all(m == pytest.approx(1.0) for _, m in judged)
    assert frame["collisions"].sum() == 0 and frame["uncertain"].sum() == 0


def test_the_factored_robot_uses_robust_models_too():
    frame = simulate(
        "sample",
        SimulationConfig(team="ate-d", people=2, episodes=8, seed=3, person="any-shortest"),
        robust=True,
    )
    assert frame["resets"].sum() == 0 and frame["collisions"].sum() == 0


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (SimulationConfig(team="ate-s", people=2), "one person only"),
        (SimulationConfig(team="ate-d-full", people=2), "one person only"),
        (SimulationConfig(team="ate-d", people=2, order="arranged"), "random order only"),
        (SimulationConfig(team="none", people=0), "at least 1"),
        (SimulationConfig(team="ate-d", people=2, timing="next-step"), "timing only"),
    ],
)
def test_what_several_people_cannot_do_is_refused(config, message):
    with pytest.raises(SimulationError, match=message):
        config.check()


def test_people_only_may_keep_an_arranged_order():
    frame = simulate(
        "sample", SimulationConfig(team="none", people=2, order="arranged", episodes=4)
    )
    assert (frame.groupby("episode")["tasks"].sum() == 4).all()


def test_the_factored_robot_starts_no_model_of_x_while_the_person_walks_to_x(monkeypatch):
    """A person's tracker moves on to the model of the object X indicated for it; done with
    its own task first, the robot waits until that person has collected X (on 6x6 it is
    often done first), so no belief from X is started with the moves towards X."""
    early: list[tuple[int, str, str]] = []
    start = FactoredAteRobot._start

    def spy(self, tracker, sight, perspective, reset):
        walking_to = [
            task
            for task, who in self.world.claims.items()
            if who == sight.name and task not in self.world.completed
        ]
        if not reset and walking_to == [perspective] and sight.place != perspective:
            early.append((self.world.t, sight.name, perspective))
        return start(self, tracker, sight, perspective, reset)

    monkeypatch.setattr(FactoredAteRobot, "_start", spy)
    frame = simulate(
        "6x6", SimulationConfig(team="ate-d", people=2, episodes=20, seed=0, method="grid")
    )
    assert early == []
    assert frame["resets"].sum() == 0 and frame["collisions"].sum() == 0
