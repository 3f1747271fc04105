"""The Distance robot on Sample against the arithmetic of tables 4.1 and 4.2.

Arranged order (table 4.2: thinking 6.6 ± 1.96, total 18.2 ± 3.92, no collisions, 2/2):
the robot infers the person's first task X once the person is within distance 1 (step
4: thinking 4), does the order's second task (5 steps), and infers the person's next
task Z in the first step the person is within 1 of it. Z is a neighbour of X (the person
is 3 moves in when the robot looks: 1 step) or X's diagonal (8 moves: 5 steps), so
thinking is 5 or 9 and the robot's last task, from its first task's corner, is then a
neighbour (total 15) or the diagonal (total 23). Random order (table 4.1: thinking
4.00 ± 0.00 with 0.35 collisions): 3 steps to infer the first task at distance 2, 1 step
for the second, and a re-pick after a warning is not thinking.
"""

from __future__ import annotations

import itertools

import numpy as np

from atepomdp import layouts
from atepomdp.behaviours import learn_behaviours
from atepomdp.gridworld import manhattan
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.world import World


def test_arranged_order_on_sample_thinks_5_or_9_and_takes_15_or_23() -> None:
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    cells = layout.objects
    seen = set()
    for order in itertools.permutations(layout.tasks):
        world = World(layout, behaviours, list(order), arranged=True)
        rows = run_episode(world, make_team("distance", behaviours), "H", np.random.default_rng(0))
        human, robot = rows
        diagonal = manhattan(cells[order[0]], cells[order[2]]) == 8
        assert (robot["thinking"], robot["total_time"]) == ((9, 23) if diagonal else (5, 15))
        assert robot["collisions"] == 0 and human["tasks"] == robot["tasks"] == 2
        seen.add(diagonal)
    assert seen == {True, False}


def test_random_order_on_sample_thinks_4_and_repicks_for_free() -> None:
    layout = layouts.load("sample")
    frame = simulate(
        layout, team="distance", episodes=80, seed=2, behaviours=learn_behaviours(layout)
    )
    robot = frame[frame["teammate"] == "robot"]
    assert (robot["thinking"] == 4).all()
    assert (robot["warning"] == robot["collisions"]).all()  # the re-pick: its warning step
    assert robot["collisions"].sum() > 0
    assert ((robot["collisions"] == 0) | (robot["collisions"] == 1)).all()
