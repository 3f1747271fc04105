"""The Random robot picks from every task with replacement (dissertation l. 697, 755):
every thinking step is either a task it does or a collision, so robot thinking = robot
tasks + collisions in every episode, the identity of the dissertation's arranged tables
(table 4.2: 9.5 = 2 + 7.5)."""

from __future__ import annotations

import pytest

from atepomdp import layouts
from atepomdp.behaviours import learn_behaviours
from atepomdp.report.data import load_dissertation_tables
from atepomdp.simulation import simulate


@pytest.mark.parametrize("name", layouts.CHAPTER_4)
@pytest.mark.parametrize("order", ["random", "arranged"])
def test_thinking_is_tasks_plus_collisions_in_every_episode(name: str, order: str) -> None:
    layout = layouts.load(name)
    frame = simulate(
        layout, team="random", order=order, episodes=60, seed=3, behaviours=learn_behaviours(layout)
    )
    robot = frame[frame["teammate"] == "robot"]
    assert (robot["thinking"] == robot["tasks"] + robot["collisions"]).all()
    assert (robot["warning"] == 0).all()  # every re-pick after a warning is a thinking step
    person = frame[frame["teammate"] == "human"]
    assert (person["warning"].to_numpy() == robot["collisions"].to_numpy()).all()


def test_dissertations_arranged_tables_have_the_identity() -> None:
    """The identity read off the transcribed arranged tables (within their rounding)."""
    tables = load_dissertation_tables()
    means = tables[(tables["statistic"] == "mean") & (tables["order"] == "arranged")]
    rnd = means[means["team"] == "random"]
    for layout in layouts.CHAPTER_4:
        here = rnd[rnd["layout"] == layout].set_index(["teammate", "metric"])["value"]
        thinking = here[("robot", "thinking")]
        assert thinking == pytest.approx(here[("robot", "tasks")] + here[("", "collisions")])


def test_it_picks_tasks_already_done() -> None:
    """With replacement it keeps picking completed tasks: over many Sample episodes some
    collisions are on a task the robot or the person had already completed."""
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    done_picks = 0

    def count(episode, world, team) -> None:
        nonlocal done_picks
        completed: set[str] = set()
        for _t, _who, kind, task in world.events:
            if kind == "complete":
                completed.add(task)
            elif kind == "collision" and task in completed:
                done_picks += 1

    simulate(layout, team="random", episodes=40, seed=1, behaviours=behaviours, after_episode=count)
    assert done_picks > 0
