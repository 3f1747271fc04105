"""The paths people took, learned from play recordings, and behaviours made of them.

Each recorded episode gives the person's paths: from the step it selected task X, standing
on perspective P (its start, or the object it collected last), every move it made up to
and including ``collect`` at X. `learn_paths` counts them per (perspective, task) over
the recordings of one layout; `write_observed` / `read_observed` keep them in a
behaviours file; `most_frequent_behaviours` makes the dissertation's single trajectory
per (perspective, task) of them: the path taken most often.

The behaviours file (JSON, ``format`` ``atepomdp-observed-behaviours/1``)::

    {"format": "atepomdp-observed-behaviours/1",
     "layout": "sample", "layout_text": "<the layout file's text>",
     "recordings": ["day1.jsonl", ...], "episodes": 12,
     "behaviours": [
       {"perspective": "H", "task": "A", "total": 5,
        "paths": [{"moves": ["left", "left", "up", "collect"], "count": 3, "probability": 0.6},
                  {"moves": ["up", "left", "left", "collect"], "count": 2, "probability": 0.4}]},
       ...]}

``behaviours`` lists the observed (perspective, task) pairs in the layout's order
(perspectives starts first, then tasks by name); ``paths`` the distinct paths, most
frequent first (ties: the shorter, then by the moves' names), each path its move labels
ending with ``collect``, ``probability = count / total``: per pair exactly the list of
(path, probability) a model of several trajectories per task is built from.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from atepomdp import _io
from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import AtepomdpError, MoveError, ObservedBehavioursError
from atepomdp.gridworld import Cell, Move, step
from atepomdp.layouts import Layout
from atepomdp.layouts.parser import format_layout, parse
from atepomdp.play.record import record_layout

OBSERVED_FORMAT = "atepomdp-observed-behaviours/1"

Pair = tuple[str, str]  # (perspective, task)
Moves = tuple[str, ...]  # a path's move labels, the last "collect"


def paths_of(record: dict[str, Any]) -> list[tuple[str, str, Moves]]:
    """The (perspective, task, moves) of every task the person completed in a record."""
    place = str(record["start"])
    found: list[tuple[str, str, Moves]] = []
    task: str | None = None
    moves: list[str] = []
    for recorded in record["steps"]:
        turn = recorded["turns"][0]
        if turn["kind"] == "think" and turn["task"] is not None:
            task, moves = str(turn["task"]), []
        elif turn["kind"] == "act" and task is not None:
            moves.append(str(turn["move"]))
            if turn["move"] == Move.COLLECT.label:
                found.append((place, task, tuple(moves)))
                place, task = task, None
    return found


def _rank(path: Moves, count: int) -> tuple[int, int, Moves]:
    """Most frequent first, then the shorter, then by the moves' names."""
    return (-count, len(path), path)


@dataclass
class ObservedBehaviours:
    """Per (perspective, task) the distinct paths people took and how often, on one layout."""

    layout: Layout
    counts: dict[Pair, Counter[Moves]]
    recordings: list[str]
    episodes: int

    def pairs(self) -> list[Pair]:
        """The observed pairs, in the layout's order (perspectives, then tasks)."""
        order = {p: i for i, p in enumerate(self.layout.perspectives())}
        return sorted(self.counts, key=lambda pair: (order[pair[0]], pair[1]))

    def paths(self, perspective: str, task: str) -> list[tuple[Moves, int]]:
        """The pair's distinct paths with their counts, most frequent first."""
        counted = self.counts.get((perspective, task), Counter())
        return sorted(counted.items(), key=lambda item: _rank(*item))

    def distribution(self, perspective: str, task: str) -> list[tuple[Moves, float]]:
        """The pair's (path, probability) list: count / total, most frequent first."""
        paths = self.paths(perspective, task)
        total = sum(count for _, count in paths)
        return [(path, count / total) for path, count in paths]

    def most_frequent(self, perspective: str, task: str) -> Moves:
        """The path taken most often (ties: the shorter, then by the moves' names)."""
        return self.paths(perspective, task)[0][0]

    def to_json(self) -> dict[str, Any]:
        """The behaviours file's content (see the module)."""
        entries = []
        for perspective, task in self.pairs():
            paths = self.paths(perspective, task)
            total = sum(count for _, count in paths)
            entries.append(
                {
                    "perspective": perspective,
                    "task": task,
                    "total": total,
                    "paths": [
                        {"moves": list(path), "count": count, "probability": count / total}
                        for path, count in paths
                    ],
                }
            )
        return {
            "format": OBSERVED_FORMAT,
            "layout": self.layout.name,
            "layout_text": format_layout(self.layout),
            "recordings": self.recordings,
            "episodes": self.episodes,
            "behaviours": entries,
        }


def learn_paths(records: list[dict[str, Any]], recordings: list[str]) -> ObservedBehaviours:
    """Count the paths of every record (all of one layout); an `AtepomdpError` for
    recordings of several layouts or none."""
    if not records:
        raise AtepomdpError("the recordings hold no episode")
    layout = record_layout(records[0])
    text = records[0]["layout_text"]
    counts: dict[Pair, Counter[Moves]] = {}
    for record in records:
        if record["layout_text"] != text:
            source, line = record.get("_source", ("<record>", 0))
            raise AtepomdpError(
                f"{source}:{line}: an episode on layout {record['layout']!r}, the first was "
                f"on {records[0]['layout']!r}: learn from the recordings of one layout"
            )
        for perspective, task, moves in paths_of(record):
            counts.setdefault((perspective, task), Counter())[moves] += 1
    return ObservedBehaviours(layout, counts, recordings, len(records))


def write_observed(path: str | os.PathLike[str], observed: ObservedBehaviours) -> Path:
    """Write the behaviours file atomically."""
    return _io.write_text(path, json.dumps(observed.to_json(), indent=2) + "\n")


def read_observed(path: str | os.PathLike[str]) -> ObservedBehaviours:
    """Read a behaviours file; `ObservedBehavioursError` naming the file and what is wrong."""
    source = str(path)

    def bad(message: str) -> ObservedBehavioursError:
        return ObservedBehavioursError(message, source)

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise bad("no such behaviours file") from None
    except json.JSONDecodeError as exc:
        raise ObservedBehavioursError(
            f"not JSON: {exc.msg}", source, exc.lineno, exc.colno
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise bad(f"cannot read the file: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != OBSERVED_FORMAT:
        raise bad(f"not a behaviours file of observed paths (format {OBSERVED_FORMAT})")
    try:
        layout = parse(str(data["layout_text"]), source=f"<{data['layout']}>")
        counts: dict[Pair, Counter[Moves]] = {}
        for entry in data["behaviours"]:
            pair = (str(entry["perspective"]), str(entry["task"]))
            if pair[0] not in layout.perspectives() or pair[1] not in layout.tasks:
                raise bad(f"the layout has no pair {pair[0]} -> {pair[1]}")
            counted: Counter[Moves] = Counter()
            for walked in entry["paths"]:
                moves = tuple(Move.parse(str(m)).label for m in walked["moves"])
                count = int(walked["count"])
                if count < 1:
                    raise bad(f"{pair[0]} -> {pair[1]}: a path's count must be at least 1")
                counted[moves] += count
            for moves in counted:
                try:
                    walk(layout, *pair, moves)
                except ObservedBehavioursError as exc:
                    raise bad(exc.message) from None
            counts[pair] = counted
        return ObservedBehaviours(
            layout, counts, [str(r) for r in data["recordings"]], int(data["episodes"])
        )
    except (KeyError, TypeError, ValueError, MoveError) as exc:
        raise bad(f"malformed behaviours file: {exc!r}") from None


def trajectory_of(
    layout: Layout, perspective: str, task: str, observed: ObservedBehaviours
) -> Trajectory:
    """The most frequent path of a pair as a `Trajectory`."""
    return walk(layout, perspective, task, observed.most_frequent(perspective, task))


def walk(layout: Layout, perspective: str, task: str, labels: Moves) -> Trajectory:
    """A path's moves walked from the perspective as a `Trajectory`;
    `ObservedBehavioursError` for one that does not end with ``collect`` on the task's
    object (and collect nowhere before)."""
    moves = tuple(Move.parse(m) for m in labels)
    cells: list[Cell] = []
    cell = layout.cell_of(perspective)
    for move in moves:
        cells.append(cell)
        cell = step(cell, move, layout.n_rows, layout.n_cols)
    ends_well = moves and moves[-1] == Move.COLLECT and Move.COLLECT not in moves[:-1]
    if not ends_well or cells[-1] != layout.objects[task]:
        raise ObservedBehavioursError(
            f"the path {perspective} -> {task} ({' '.join(labels)}) does not end with "
            f"collect on {task}"
        )
    return Trajectory(perspective, task, moves, tuple(cells))


def most_frequent_behaviours(
    observed: ObservedBehaviours, fallback: Behaviours
) -> tuple[Behaviours, list[Pair]]:
    """Behaviours of the most frequent path per observed pair, the ``fallback``'s (the
    Q-learned) trajectory for every pair nobody walked; and the pairs taken from it."""
    layout = fallback.layout
    if format_layout(layout) != format_layout(observed.layout):
        raise AtepomdpError(
            f"the behaviours were observed on layout {observed.layout.name!r}, which is not "
            f"the layout {layout.name!r} given"
        )
    trajectories: dict[Pair, Trajectory] = {}
    learned: list[Pair] = []
    for trajectory in fallback:
        pair = (trajectory.perspective, trajectory.task)
        if pair in observed.counts:
            trajectories[pair] = trajectory_of(layout, *pair, observed)
        else:
            trajectories[pair] = trajectory
            learned.append(pair)
    return Behaviours(layout, fallback.config, trajectories), learned
