"""Factored beliefs of two people against the joint model: the product of their two
models, restricted to pairs of different tasks, filtered as one POMDP."""

from __future__ import annotations

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.beliefs import b_partial
from atepomdp.ate.build import build_ate_model, robust_ate_model
from atepomdp.ate.factored import exclude_certain, held_tasks, pair_belief
from atepomdp.ate.model import AteModel
from atepomdp.behaviours import learn_behaviours, path_distribution
from atepomdp.pomdp.belief import DiscreteUpdater


def _task_of_states(model: AteModel) -> np.ndarray:
    """The task of every state (terminal: '')."""
    out = np.array([""] * model.pomdp.n_states, dtype=object)
    for task in model.tasks:
        out[model.states_of(task)] = task
    return out


def _joint_update(joint: np.ndarray, model: AteModel, axis: int, z: str) -> np.ndarray:
    """The joint belief after person ``axis``'s move ``z`` (the other stands as it is)."""
    p = model.pomdp
    T, O = p.T[AteModel.WAIT], p.O[AteModel.WAIT][:, p.observations.index(z)]  # noqa: E741
    moved = np.tensordot(T, joint, axes=([0], [axis]))  # new state of `axis` first
    moved = moved * O[:, None]
    moved = moved if axis == 0 else moved.T
    assert moved.sum() > 0
    return moved / moved.sum()


def _joint_pairs(joint: np.ndarray, maps: list[np.ndarray]) -> dict[tuple[str, str], float]:
    """The joint filter's belief over (task of person 1, task of person 2)."""
    out: dict[tuple[str, str], float] = {}
    for s1, s2 in zip(*np.nonzero(joint > 0), strict=True):
        key = (maps[0][s1], maps[1][s2])
        out[key] = out.get(key, 0.0) + float(joint[s1, s2])
    return out


def _marginal_tasks(joint: np.ndarray, tasks: np.ndarray, axis: int) -> list[str]:
    mass = joint.sum(axis=1 - axis)
    return sorted({tasks[s] for s in np.flatnonzero(mass > 1e-12)})


def _models(kind: str, layout, perspectives):
    behaviours = learn_behaviours(layout)
    if kind == "learned":
        return [build_ate_model(behaviours, p) for p in perspectives], None
    paths = path_distribution(behaviours, every_shortest=True)
    return [robust_ate_model(layout, paths, p) for p in perspectives], paths


@pytest.mark.parametrize("kind", ["learned", "every shortest path"])
@pytest.mark.parametrize(
    ("name", "perspectives"), [("sample", ("H", "H")), ("5x5a", ("H", "A")), ("7x7", ("B", "H"))]
)
def test_factored_beliefs_agree_with_the_joint_model(kind, name, perspectives):
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
    models, paths = _models(kind, layout, perspectives)
    rng = np.random.default_rng(11)
    updaters = [DiscreteUpdater(m.pomdp) for m in models]
    task_maps = [_task_of_states(m) for m in models]
    checked = 0
    for _ in range(25):
        available = [t for t in layout.tasks if t not in perspectives]
        first, second = rng.choice(len(available), size=2, replace=False)
        tasks = (available[int(first)], available[int(second)])
        walks = []
        for p, task in zip(perspectives, tasks, strict=True):
            if paths is None:
                walks.append(behaviours.of(p, task).moves)
            else:
                options = paths[(p, task)]
                walks.append(options[int(rng.integers(len(options)))][0])
        delay = int(rng.integers(3))
        beliefs = [b_partial(m, 0, available) for m in models]
        joint = np.outer(beliefs[0], beliefs[1])
        joint *= task_maps[0][:, None] != task_maps[1][None, :]
        joint /= joint.sum()
        for t in range(max(len(walks[0]), len(walks[1]) + delay)):
            for i, start in enumerate((0, delay)):
                k = t - start
                if 0 <= k < len(walks[i]):
                    z = walks[i][k].label
                    beliefs[i] = updaters[i].update(beliefs[i], AteModel.WAIT, z)
                    joint = _joint_update(joint, models[i], i, z)
            shared = exclude_certain(list(zip(models, beliefs, strict=True)))
            pairs = pair_belief((models[0], beliefs[0]), (models[1], beliefs[1]))
            truth = _joint_pairs(joint, task_maps)
            assert pairs.keys() == truth.keys()
            for pair, mass in truth.items():
                assert pairs[pair] == pytest.approx(mass, abs=1e-12)
            for i in range(2):
                b = shared[i]
                assert b is not None
                assert held_tasks(models[i], b) == _marginal_tasks(joint, task_maps[i], i)
                checked += 1
            beliefs = [b for b in shared if b is not None]
        for i in range(2):  # at the end each one's task is known, as the joint model knows
            assert held_tasks(models[i], beliefs[i]) == [tasks[i]]
    assert checked > 200


def test_certainty_of_one_person_makes_the_other_certain():
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    model = build_ate_model(behaviours, "H")
    update = DiscreteUpdater(model.pomdp)
    a = b_partial(model, 0, ["A", "B"])
    b = b_partial(model, 0, ["A", "B"])
    for z in behaviours.of("H", "A").labels[:-1]:
        a = update.update(a, AteModel.WAIT, z)
    assert held_tasks(model, a) == ["A"] and held_tasks(model, b) == ["A", "B"]
    shared = exclude_certain([(model, a), (model, b)])
    assert shared[1] is not None and held_tasks(model, shared[1]) == ["B"]
    assert shared[1].sum() == pytest.approx(1.0)
