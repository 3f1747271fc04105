"""What the full-model robot knows of the person while it does not watch.

`Whereabouts` is checked against step counts worked out by hand from Sample's geometry
(Manhattan distance + 1 moves per trajectory) and against the simulated person itself.
The full teams' promise, no resets while the person keeps to the modelled behaviours, is
checked on every shipped layout with a simple certainty policy in place of the solved one:
resets depend only on whether the belief keeps the person's true state, not on how good
the policy is, and solving 6x6's and 7x7's full models would not fit in a test.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import shipped_behaviours

from atepomdp import layouts
from atepomdp.ate import AteModel, build_full_ate_model
from atepomdp.behaviours import Behaviours
from atepomdp.gridworld import manhattan
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import run_episode
from atepomdp.simulation.people import Person
from atepomdp.simulation.whereabouts import Whereabouts
from atepomdp.simulation.world import World


@pytest.fixture(scope="module")
def sample_full(sample) -> tuple[AteModel, Behaviours]:
    """Sample's full D model and its behaviours."""
    return build_full_ate_model(sample.behaviours, "D"), sample.behaviours


def _point(model: AteModel, *states: tuple[str, str, int]) -> np.ndarray:
    """A uniform belief over (perspective, task, k) states."""
    b = np.zeros(model.pomdp.n_states)
    for perspective, task, k in states:
        b[model.state(task, k, perspective)] = 1.0 / len(states)
    return b


def test_moves_left_give_the_completion_step(sample_full) -> None:
    """H→A is 4 moves + collect. One move in, before step 3's move: moves at steps 3–6,
    collected at 6; from A the shortest trajectory is 5 long (to B or C), so a further
    object can be collected at 6 + 1 (think) + 5 = 12 at the earliest."""
    model, behaviours = sample_full
    cells = behaviours.layout.objects
    assert manhattan(cells["A"], cells["B"]) + 1 == 5
    w = Whereabouts.from_belief(model, _point(model, ("H", "A", 1)), 3, behaviours)
    assert (w.way, w.ends) == ((("H", "A"),), ("A",))
    assert (w.first_done, w.last_done, w.next_done) == (6, 6, 12)
    assert w.at(6).on_the_way and not w.at(6).at_an_end
    assert not w.at(7).on_the_way and w.at(7).at_an_end and not w.at(7).beyond
    assert not w.at(12).beyond and w.at(13).beyond


def test_k_zero_may_still_be_thinking(sample_full) -> None:
    """At k = 0 the person may make its first move now or think first: one step later."""
    model, behaviours = sample_full
    w = Whereabouts.from_belief(model, _point(model, ("H", "A", 0)), 1, behaviours)
    assert (w.first_done, w.last_done) == (5, 6)
    assert w.at(6).on_the_way and w.at(6).at_an_end


def test_several_trajectories_span_the_earliest_and_latest(sample_full) -> None:
    """H→A at k = 3 (2 left) and A→D at k = 1 (8 left), before step 10's move."""
    model, behaviours = sample_full
    b = _point(model, ("H", "A", 3), ("A", "D", 1))
    w = Whereabouts.from_belief(model, b, 10, behaviours)
    assert w.ends == ("A", "D")
    assert (w.first_done, w.last_done) == (11, 17)
    # the shortest trajectory from A or D is 5 long
    assert w.next_done == 11 + 1 + 5


def test_a_collision_delays_everything(sample_full) -> None:
    """c warning steps shift every step by c."""
    model, behaviours = sample_full
    w = Whereabouts.from_belief(model, _point(model, ("H", "A", 1)), 3, behaviours).delayed(2)
    assert (w.first_done, w.last_done, w.next_done) == (8, 8, 14)


def test_standing_on_an_object(sample_full) -> None:
    """Collected before step t: it thinks at t, so it can be past another object after
    t + 5 (think at t, five moves, collect at t + 5)."""
    _model, behaviours = sample_full
    w = Whereabouts.standing_on(["A"], 7, behaviours)
    assert not w.at(7).on_the_way and w.at(7).at_an_end
    assert not w.at(12).beyond and w.at(13).beyond


def test_the_simulated_person_keeps_to_the_count(sample_full) -> None:
    """A person alone on Sample thinks at step 1 and makes its first trajectory's moves
    (distance + 1 with `collect`) at steps 2, 3, …: the world's events show the collect at
    1 + length, and `standing_on` the start at step 1 says it may be past another object
    from the next step on, not before (the bound is tight)."""
    _model, behaviours = sample_full
    layout = behaviours.layout
    world = World(layout, behaviours, list(layout.tasks), arranged=True)
    run_episode(world, [Person("human")], "H", np.random.default_rng(0))
    first = next(e for e in world.events if e[2] == "complete")
    length = manhattan(layout.cell_of("H"), layout.objects[first[3]]) + 1
    assert first[0] == 1 + length
    w = Whereabouts.standing_on(["H"], 1, behaviours)
    assert w.next_done == first[0]
    assert not w.at(first[0]).beyond and w.at(first[0] + 1).beyond


# --------------------------------------------------------------------------- no resets


class CertaintyPolicy:
    """D: name the most likely task once it holds at least ``level`` of the belief (so it
    also names tasks it is unsure of), else wait. S: then assist the least likely task of
    the model (ties by name), so the robot often does a task the person might be on."""

    def __init__(self, model: AteModel, level: float) -> None:
        self.model = model
        self.level = level

    def action(self, b: np.ndarray) -> int:
        """The action at belief b."""
        mass = dict.fromkeys(self.model.tasks, 0.0)
        for s in np.flatnonzero(b > 0):
            where = self.model.state_of(int(s))
            if where is not None:
                mass[where[1]] += float(b[s])
        likely = min(mass, key=lambda t: (-mass[t], t))
        if mass[likely] < self.level:
            return AteModel.WAIT
        if self.model.variant == "S":
            likely = min(mass, key=lambda t: (mass[t], t))
        return self.model.action_of(likely)


class CertaintyBank:
    """A policy bank of `CertaintyPolicy` on the real full models (no solver)."""

    def __init__(self, behaviours: Behaviours, variant: str, level: float) -> None:
        self.behaviours = behaviours
        self.variant = variant
        self.level = level
        self.models: dict[tuple[str, ...] | None, AteModel] = {}

    def get(self, tasks=None):
        """The full model (of ``tasks`` for S) and its certainty policy."""
        key = None if self.variant == "D" or tasks is None else tuple(sorted(set(tasks)))
        if key not in self.models:
            self.models[key] = build_full_ate_model(self.behaviours, self.variant, tasks=key)
        model = self.models[key]
        return model, CertaintyPolicy(model, self.level)


CASES = [
    ("ate-d-full", "random"),
    ("ate-d-full", "arranged"),
    ("ate-s-full", "random"),
]


def certainty_runs(name: str, episodes: int, seed: int, costs: tuple[int, ...] = (1,)):
    """Simulate every full team, order, belief, collision cost and certainty level on one
    layout with `CertaintyBank`s; yields (label, layout, frame) per run."""
    layout = layouts.load(name)
    behaviours = shipped_behaviours(name)
    for level in (1.0, 0.5):
        banks = {v: CertaintyBank(behaviours, v, level) for v in ("D", "S")}
        for team, order in CASES:
            for belief in ("partial", "full"):
                for cost in costs:
                    frame = simulate(
                        layout,
                        team=team,
                        belief=belief,
                        order=order,
                        episodes=episodes,
                        seed=seed,
                        collision_cost=cost,
                        behaviours=behaviours,
                        policies=lambda key, banks=banks: banks[key[0]],
                    )
                    label = f"{name} {team} {order} {belief} c={cost} level={level}"
                    yield label, layout, frame


@pytest.mark.parametrize("name", ["sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7", "two-starts"])
def test_no_resets_while_the_person_keeps_to_the_models(name: str) -> None:
    """Every layout, both beliefs, collision costs 1 and 3, sure and unsure policies:
    every task is done once and the robot never meets an observation it cannot explain."""
    for label, layout, frame in certainty_runs(name, episodes=6, seed=11, costs=(1, 3)):
        assert (frame["resets"] == 0).all(), label
        for _, episode in frame.groupby("episode"):
            done = sorted(t for c in episode["completed"] if c for t in c.split(","))
            assert done == layout.tasks, label


@pytest.mark.parametrize("name", ["5x5c", pytest.param("6x6", marks=pytest.mark.slow)])
def test_every_initial_belief_is_a_grid_seed_on_larger_layouts(name: str, monkeypatch) -> None:
    """Whatever the phase (start, on the way, at an end, past it, after a collision), the
    robot starts only from beliefs `runtime_beliefs` seeds the grid with, so the
    solved policy is exact where it is used (Sample is checked with solved policies in
    test_simulation_full.py)."""
    from atepomdp.ate.beliefs import runtime_beliefs
    from atepomdp.simulation.robots import FullAteRobot

    started: list[tuple[AteModel, np.ndarray]] = []
    for method in ("_believe", "_watch_the_way"):
        real = getattr(FullAteRobot, method)

        def recording(self, *args, real=real):
            """Record every initial belief the robot sets."""
            ok = real(self, *args)
            if ok:
                started.append((self.model, self.b.copy()))
            return ok

        monkeypatch.setattr(FullAteRobot, method, recording)
    assert len(list(certainty_runs(name, episodes=4, seed=3))) == 2 * len(CASES) * 2
    assert len(started) > 50
    seeds: dict[int, np.ndarray] = {}
    for model, b in started:
        rows = seeds.setdefault(id(model), runtime_beliefs(model))
        assert np.isclose(rows, b, atol=1e-12).all(axis=1).any()
