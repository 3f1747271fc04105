"""Several people at once: one ATE belief per person, each updated by that person's own
moves, and what one person's certain task says of the others.

People share the task list, so no two do the same task: once one person's belief holds
a single task, that task's states leave every other person's belief (renormalised),
which may make another belief certain in turn. For two people this gives exactly the
tasks the joint model (the product of their models, restricted to different tasks)
holds possible for each, and the same certainties; and the belief over the pair (task
of one, task of the other) is exactly the product of the two beliefs over tasks with
the pairs of one task taken out (`pair_belief`), the joint model's own
(tests/ate/test_factored_beliefs.py checks both against the joint filter).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from atepomdp.ate.model import AteModel

_HELD = 1e-12  # mass below this is no mass


def held_tasks(model: AteModel, b: np.ndarray) -> list[str]:
    """The tasks ``b`` gives any mass, in name order."""
    return [task for task, mass in model.task_mass(b).items() if mass > _HELD]


def exclude_certain(
    beliefs: Sequence[tuple[AteModel, np.ndarray] | None],
) -> list[np.ndarray | None]:
    """Each person's belief once the tasks others are certain of are taken out of it.

    Args:
        beliefs: per person, its model and belief, or None (not tracked now).

    Returns:
        The beliefs (new arrays), None where none was given. A belief that would lose
        all its mass is left as it was: its person is not where its model says, which
        its own observations will show.
    """
    out: list[np.ndarray | None] = [None if x is None else x[1].copy() for x in beliefs]
    changed = True
    while changed:
        changed = False
        for i, part in enumerate(beliefs):
            b = out[i]
            if part is None or b is None:
                continue
            held = held_tasks(part[0], b)
            if len(held) != 1:
                continue
            for j, other in enumerate(beliefs):
                c = out[j]
                if j == i or other is None or c is None:
                    continue
                states = other[0].states_of(held[0]) if held[0] in other[0].tasks else []
                lost = float(c[states].sum()) if states else 0.0
                if lost <= _HELD or lost >= float(c.sum()) - _HELD:
                    continue
                c = c.copy()
                c[states] = 0.0
                out[j] = c / c.sum()
                changed = True
    return out


def pair_belief(
    first: tuple[AteModel, np.ndarray], second: tuple[AteModel, np.ndarray]
) -> dict[tuple[str, str], float]:
    """The belief over (task of the first person, task of the second) that two factored
    beliefs stand for: the product of their task masses, pairs of one task left out,
    normalised (the people never do the same task)."""
    a, b = first[0].task_mass(first[1]), second[0].task_mass(second[1])
    pairs = {(x, y): a[x] * b[y] for x in a for y in b if x != y and a[x] * b[y] > 0}
    total = sum(pairs.values())
    return {pair: mass / total for pair, mass in pairs.items()}
