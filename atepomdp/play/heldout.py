"""Models of the paths people took against the Q-learned ones, on recordings they were not
learned from.

The recordings are split in two: the first episodes teach the observed paths
(`learn_paths`), the rest are held out. Every task a person did in a held-out episode is a
segment (perspective, task, moves). Two ATE-POMDPs (D) of the segment's perspective watch
its moves, as a robot does from the step the person picks the task: the dissertation's,
one Q-learned trajectory per (perspective, task) (``q-learned``), and the robust model of
every observed path with its frequency, the Q-learned trajectory where nobody walked the
pair (``observed``). For each the comparison notes whether its belief became certain of a
task before the moves ran out (an indication), whether that task was the person's
(right), how many moves it watched first (thinking time), and whether a move was one the
model holds impossible (the robot would have to reset).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import pandas as pd

from atepomdp.ate.beliefs import b_partial
from atepomdp.ate.build import PathDistribution, robust_ate_model
from atepomdp.ate.model import AteModel, RobustAteModel
from atepomdp.behaviours import Behaviours, path_distribution
from atepomdp.errors import AtepomdpError, ImpossibleObservation
from atepomdp.intervals import mean_interval, wilson_interval
from atepomdp.play.observed import ObservedBehaviours, Pair, paths_of
from atepomdp.pomdp.belief import DiscreteUpdater

MODELS = ("q-learned", "observed")
#: a task's share of the belief at which the robot is certain of it
CERTAIN = 1.0 - 1e-9
COMPARISON_COLUMNS = (
    "episode",
    "perspective",
    "task",
    "moves",
    "model",
    "indicated",
    "right",
    "thinking",
    "lost",
)

Segment = tuple[str, str, tuple[str, ...]]  # (perspective, task, move labels)


@dataclass(frozen=True)
class Watched:
    """What one model made of one segment's moves."""

    indicated: bool  # the belief became certain of one task before the moves ran out
    right: bool  # ... and it was the person's task
    thinking: float  # the moves watched until certainty (NaN: never certain)
    lost: bool  # a move the model holds impossible (a reset)


def split_records(
    records: Sequence[dict[str, Any]], held_out: float
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The episodes to learn from (the first) and those held out (the last
    ``held_out`` share, at least one); an `AtepomdpError` when either would be empty."""
    if not 0.0 < held_out < 1.0:
        raise AtepomdpError(f"the held-out share must lie between 0 and 1, not {held_out}")
    n = len(records)
    kept = n - max(1, math.ceil(held_out * n))
    if kept < 1:
        raise AtepomdpError(
            f"{n} episode(s) cannot be split into episodes to learn from and episodes "
            "held out: record at least two"
        )
    return list(records[:kept]), list(records[kept:])


def observed_distribution(
    observed: ObservedBehaviours, fallback: Behaviours
) -> tuple[PathDistribution, list[Pair]]:
    """Per (perspective, task), the observed paths with their frequencies, the
    ``fallback``'s (Q-learned) trajectory with probability 1 where nobody walked the pair;
    and the pairs taken from the fallback."""
    out: dict[Pair, list[tuple[tuple[str, ...], float]]] = {}
    from_fallback: list[Pair] = []
    for trajectory in fallback:
        pair = (trajectory.perspective, trajectory.task)
        if pair in observed.counts:
            out[pair] = observed.distribution(*pair)
        else:
            out[pair] = [(tuple(m.label for m in trajectory.moves), 1.0)]
            from_fallback.append(pair)
    return out, from_fallback


def watch(model: RobustAteModel, task: str, moves: Sequence[str]) -> Watched:
    """Filter ``moves`` from the start of a task with ``model`` (its robot waiting), until
    it is certain of a task, the moves run out, or a move is impossible under it."""
    update = DiscreteUpdater(model.pomdp)
    b = b_partial(model, 0)
    for k, move in enumerate(moves, start=1):
        if move not in model.pomdp.observations:
            return Watched(False, False, math.nan, True)
        try:
            b = update.update(b, AteModel.WAIT, move)
        except ImpossibleObservation:
            return Watched(False, False, math.nan, True)
        mass = model.task_mass(b)
        best = max(mass, key=lambda t: mass[t])
        if mass[best] >= CERTAIN and k < len(moves):
            return Watched(True, best == task, float(k), False)
    return Watched(False, False, math.nan, False)


def compare_held_out(
    q_learned: Behaviours, training: ObservedBehaviours, held_out: Sequence[dict[str, Any]]
) -> pd.DataFrame:
    """One row per (held-out segment, model), `COMPARISON_COLUMNS`."""
    layout = q_learned.layout
    distributions = {
        "q-learned": path_distribution(q_learned),
        "observed": observed_distribution(training, q_learned)[0],
    }
    models: dict[tuple[str, str], RobustAteModel] = {}
    rows = []
    for episode, record in enumerate(held_out):
        for perspective, task, moves in paths_of(record):
            for name in MODELS:
                key = (name, perspective)
                if key not in models:
                    models[key] = robust_ate_model(layout, distributions[name], perspective)
                seen = watch(models[key], task, moves)
                rows.append(
                    dict(
                        episode=episode,
                        perspective=perspective,
                        task=task,
                        moves=" ".join(moves),
                        model=name,
                        indicated=seen.indicated,
                        right=seen.right,
                        thinking=seen.thinking,
                        lost=seen.lost,
                    )
                )
    if not rows:
        raise AtepomdpError("the held-out episodes hold no finished task")
    return pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))


def summarise_comparison(frame: pd.DataFrame) -> pd.DataFrame:
    """Per model: segments, the shares indicated, right and lost with their Wilson 95%
    intervals, and the mean thinking time of the indicated ones with its 95% interval."""
    rows = []
    for name in MODELS:
        part = frame[frame["model"] == name]
        n = len(part)
        row: dict[str, Any] = {"model": name, "segments": n}
        for share in ("indicated", "right", "lost"):
            held = int(part[share].sum())
            low, high = wilson_interval(held, n)
            row |= {share: held / n if n else math.nan, f"{share}_low": low, f"{share}_high": high}
        mean, low, high = mean_interval(part.loc[part["indicated"], "thinking"])
        row |= {"thinking": mean, "thinking_low": low, "thinking_high": high}
        rows.append(row)
    return pd.DataFrame(rows)
