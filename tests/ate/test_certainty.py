"""The dissertation's robots indicate (D) and assist (S) only with certainty (l. 486, 759,
1129), under b_full as well as b_partial. Checked on Sample's per-perspective models,
solved by the vendored pomdp-solve into a temporary cache: at every belief reachable from
b_full and from each b_partial(k), the solved policy takes a task action only when every
state of the belief makes it right, and takes it as soon as that holds; and in simulated
episodes every D indication names the person's true task and every S assist is the task
the dissertation's rule gives for it. "Right" is read here from the state names and the
preference by name, not from the model's rewards."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.bank import AtePolicies
from atepomdp.ate.beliefs import b_full, b_partial
from atepomdp.ate.build import build_ate_model
from atepomdp.ate.planning import incprune
from atepomdp.behaviours import learn_behaviours
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.simulation import simulate
from atepomdp.simulation.studies import true_task


@pytest.fixture(scope="module")
def solve(solver_binary, tmp_path_factory):
    """Exact incremental pruning through a cache shared by this module."""
    cache = os.environ.get("ATEPOMDP_CACHE") or tmp_path_factory.mktemp("certainty")
    return incprune(cache=cache, binary=str(solver_binary))


def _task_of(state_name: str) -> str | None:
    """`t2_B_3` -> `B`; terminal -> None."""
    parts = state_name.split("_")
    return parts[1] if len(parts) == 3 else None


def _right(variant: str, tasks: list[str], person: str) -> str:
    """The task action that is right while the person is on ``person``: D names it; S
    assists its first preference by name, or its second when the person is on the first."""
    if variant == "D":
        return person
    return next(t for t in sorted(tasks) if t != person)


def _reachable(model, start: np.ndarray) -> list[np.ndarray]:
    """Every belief reached from ``start`` by waiting (each observation of nonzero
    probability), the start included."""
    updater = DiscreteUpdater(model.pomdp)
    found, frontier = [start], [start]
    for _ in range(model.horizon):
        following = []
        for b in frontier:
            reach = b @ model.pomdp.T[model.WAIT]
            for z in range(model.pomdp.n_observations):
                if reach @ model.pomdp.O[model.WAIT, :, z] > 1e-12:
                    following.append(updater.update(b, model.WAIT, z))
        found += following
        frontier = following
    return found


CASES = [
    (variant, perspective, tasks)
    for variant in ("D", "S")
    for perspective in ("H", "A", "D")
    for tasks in ([None] if variant == "D" else [None, ("B", "C")])
    if not (tasks and perspective in tasks)
]


@pytest.mark.parametrize("variant,perspective,tasks", CASES)
def test_policy_acts_only_and_at_once_with_certainty(solve, variant, perspective, tasks) -> None:
    behaviours = learn_behaviours(layouts.load("sample"))
    model = build_ate_model(behaviours, perspective, variant, tasks=tasks)
    policy = solve(model)
    names = model.pomdp.states
    longest = max(len(t) for t in model.trajectories)
    starts = [b_full(model)] + [b_partial(model, k) for k in range(longest + 1)]
    subsets = [c for r in (1, 2) for c in itertools.combinations(model.tasks, r)]
    if variant == "D":  # a robot's list may hold fewer tasks
        starts += [b_full(model, s) for s in subsets] + [b_partial(model, 2, s) for s in subsets]
    checked = acted = 0
    for start in starts:
        for b in _reachable(model, start):
            held = {_task_of(names[s]) for s in np.flatnonzero(b > 1e-12)}
            if None in held:
                continue  # the person has finished: the belief is on terminal alone
            answers = {_right(variant, model.tasks, person) for person in held}
            action = int(policy.action(b))
            checked += 1
            if action == model.WAIT:
                assert len(answers) > 1, f"waits though {answers} is right in {held}"
            else:
                acted += 1
                assert answers == {model.task_of(action)}, f"acts on {held}"
    assert checked > 0 and acted > 0


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_robots_under_b_full_never_act_before_certainty(solve, order) -> None:
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    banks = {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}
    for team in ("ate-d", "ate-s"):
        if team == "ate-s" and order == "arranged":
            continue
        verdicts: list[bool] = []

        def judge(episode, world, mates, team: str = team, verdicts=verdicts) -> None:
            """D names the person's true task; S assists a task the person is not on."""
            for t, task, _person, _mass, _seen in mates[-1].indications:
                truth = true_task(world, "human", t)
                verdicts.append(task == truth if team == "ate-d" else task != truth)

        frame = simulate(
            layout,
            team=team,
            belief="full",
            order=order,
            episodes=20,
            seed=4,
            behaviours=behaviours,
            policies=lambda v: banks[v],
            after_episode=judge,
        )
        assert verdicts and all(verdicts)
        assert (frame["uncertain"] == 0).all()
